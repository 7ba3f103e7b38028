#include "skelseg/annotate/run_annotate_server.h"

#include <pthread.h>
#include <signal.h>
#include <stdlib.h>

#include <tbb/parallel_for.h>

#include <chrono>
#include <thread>

#include "skelseg/annotate/answer_annotate_request.h"
#include "skelseg/annotate/run_annotate_worker.h"
#include "skelseg/core/error.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/core/log.h"
#include "skelseg/io/read_annotations.h"
#include "skelseg/io/read_scan.h"
#include "skelseg/job/run_job.h"
#include "skelseg/service/http_listener.h"

namespace skelseg {

namespace fs = std::filesystem;

namespace {

void make_folder(const fs::path& dir, const std::string& option) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec))
    throw InputError(option, "", "cannot create the folder " + dir.string() + (ec ? ": " + ec.message() : ""));
}

}  // namespace

int run_annotate_server(AnnotateServerOptions options, const std::atomic<bool>& stop,
                        const std::function<void(int port)>& on_listening) {
  AnnotateSession session;
  AnnotateSettings& s = options.settings;
  session.scan = read_scan(s.scan);
  if (s.annotations.empty()) s.annotations = session.scan.root / "annotations.json";
  std::error_code ec;
  if (fs::exists(s.annotations, ec)) {  // resumed: whole, or refused before anything is served
    check_annotations_against_scan(read_annotations(s.annotations), session.scan);
  } else if (!fs::is_directory(s.annotations.parent_path().empty() ? fs::path(".") : s.annotations.parent_path(), ec)) {
    throw InputError("--annotations", "", "the folder of " + s.annotations.string() + " does not exist");
  }
  if (!options.allow_remote && !is_loopback_address(options.listen))
    throw InputError("--listen", "", options.listen + " is not a loopback address (127.x.x.x); pass --allow-remote to serve it");
  if (s.out.empty()) {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = (fs::path(tmp && *tmp ? tmp : "/tmp") / "skelseg-annotate-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) throw InputError("--out", "", "cannot create a temporary folder " + pattern);
    s.out = pattern;
  }
  if (s.config) {  // checked now, as `skelseg run` would; and the click limit its runs apply
    check_config_file(*s.config);
    const nlohmann::json config = read_json_file(*s.config);
    const JsonRef j(config, s.config->string());
    if (j.has("skeleton") && j["skeleton"].has("max_reprojection_px"))
      s.max_reprojection_px = j["skeleton"]["max_reprojection_px"].positive();
    if (j.has("skin") && j["skin"].has("harmonic_tolerance")) s.preview_patch["skin"].erase("harmonic_tolerance");
  }
  make_folder(s.out, "--out");
  if (s.cache) make_folder(*s.cache, "--cache");
  s.allow_remote = options.allow_remote;
  session.settings = s;

  const int fd = open_http_listener(options.listen);
  struct Close {
    int fd;
    ~Close() { close_http_listener(fd); }
  } close{fd};
  // Thumbnails for the frame strip, made once, in the background, before the page asks.
  // Joined on every way out (an exception past here included).
  struct Joined {
    std::thread t;
    ~Joined() {
      if (t.joinable()) t.join();
    }
  } thumbnails{std::thread([&session] {
    try {
      tbb::parallel_for(size_t(0), session.scan.frames.size(), [&](size_t f) { cache_thumbnail(session, f); });
    } catch (const std::exception& e) {
      log_warn("annotate_thumbnails", std::string("thumbnails not made ahead: ") + e.what());
    }
  })};
  const int port = bound_port(fd);
  const std::string address = options.listen.substr(0, options.listen.rfind(':')) + ":" + std::to_string(port);
  log_info("annotate_listening", "annotate page at http://" + address + "/",
           {{"listen", address}, {"scan", s.scan.string()}, {"annotations", s.annotations.string()},
            {"out", s.out.string()}, {"frames", session.scan.frames.size()}});
  if (on_listening) on_listening(port);

  // The worker never takes SIGTERM/SIGINT (as the daemon's workers): a run's I/O is not
  // interrupted; the main loop sees `stop`.
  sigset_t stop_signals, previous_mask;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, &previous_mask);
  std::thread worker([&] { run_annotate_worker(session); });
  pthread_sigmask(SIG_SETMASK, &previous_mask, nullptr);

  const HttpLimits limits;
  while (!stop.load()) {
    answer_http_requests(fd, 200, limits, [&](const HttpRequest& request) {
      const auto t0 = std::chrono::steady_clock::now();
      HttpReply reply = answer_annotate_request(session, request);
      log_info("annotate_request", request.method + " " + request.path,
               {{"method", request.method}, {"path", request.path}, {"status", reply.status},
                {"ms", std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count()}});
      return reply;
    });
  }
  {
    std::lock_guard<std::mutex> lock(session.mutex);
    session.run.stopping = true;
    session.run.pending.reset();
    session.wake.notify_all();
  }
  worker.join();
  log_info("annotate_stopped", "annotate server stopped", {{"runs", session.run.finished}});
  return 0;
}

}  // namespace skelseg
