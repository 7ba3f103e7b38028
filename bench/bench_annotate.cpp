// The annotate page's speed (issue 25 item 6), over HTTP against `skelseg annotate`'s
// server in process, on the 265k-voxel toy (synthetic humanoid, girth 1.55, 640x480)
// scanned by 48 cameras:
//   - open: what a browser fetches to show the page (/, annotate.js, annotate.css,
//     /api/scan, the first frame, every thumbnail), one request after another on one
//     connection each (a browser fetches in parallel; the server answers one at a time),
//     measured once the server's background thumbnails are done (open_ms) and at once on
//     start-up while they are being made (open_cold_ms);
//   - the first live run (cold cache: fusion and all) from POST /api/run until its report
//     is fetched;
//   - a radius change (l_elbow x1.2, then x0.9, x1.1): POST /api/run until /api/status
//     says done and report.html is fetched (radius_edit_ms, each), with the stages it
//     recomputed and the last edit's stages over 20 ms.
// No peer: no tool annotates an RGB-D scan for a skeleton pipeline (the paper's prototype
// took 10-20 s per edit). Prints one JSON line.
// Usage: bench_annotate [work_dir=/tmp/skelseg-bench-annotate] [threads=2]
#include <tbb/global_control.h>

#include <cmath>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "skelseg/annotate/run_annotate_server.h"
#include "skelseg/core/log.h"
#include "skelseg/synth/synth_scan.h"
#include "../tests/support/annotate_server_thread.h"
#include "../tests/support/http_client.h"

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

// The body of a 2xx answer; anything else ends the benchmark with its status and body.
std::string http(int port, const std::string& method, const std::string& path, const std::string& body = "") {
  const skelseg::testing::HttpAnswer a = skelseg::testing::http_request(port, method, path, body);
  if (a.status / 100 != 2)
    throw std::runtime_error(method + " " + path + ": " + std::to_string(a.status) + " " + a.body.substr(0, 300));
  return a.body;
}

double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

double open_page(int port, size_t frames) {
  const auto t0 = Clock::now();
  for (const char* p : {"/", "/annotate.js", "/annotate.css", "/api/scan", "/api/frame/0"}) http(port, "GET", p);
  for (size_t f = 0; f < frames; ++f) http(port, "GET", "/api/thumb/" + std::to_string(f));
  return ms_since(t0);
}

// POST /api/run, wait for the run, fetch its report: the time and the run's record.
std::pair<double, json> live_run(int port, const json& annotations) {
  const auto t0 = Clock::now();
  const int before = json::parse(http(port, "GET", "/api/status"))["finished"];
  http(port, "POST", "/api/run", annotations.dump());
  for (;;) {
    const json s = json::parse(http(port, "GET", "/api/status"));
    if (s["finished"].get<int>() > before && s["state"] != "running" && s["state"] != "queued") {
      if (!s["last"]["ok"].get<bool>()) throw std::runtime_error("the run failed: " + s["last"].dump());
      http(port, "GET", "/api/result/report.html");
      return {ms_since(t0), s["last"]};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path work = argc > 1 ? fs::path(argv[1]) : fs::path("/tmp/skelseg-bench-annotate");
  const int threads = argc > 2 ? std::atoi(argv[2]) : 2;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
  skelseg::setup_logging(skelseg::LogFormat::kHuman, skelseg::LogLevel::kWarn);
  fs::remove_all(work);
  skelseg::SynthOptions o;
  o.toy = "humanoid";
  o.seed = 7;
  o.girth = 1.55;
  o.cameras = 48;
  o.rings = 3;
  const skelseg::SynthResult scan = skelseg::synth_scan(o, work / "scan");
  std::ifstream in(scan.annotations);
  json annotations = json::parse(in);
  fs::rename(scan.annotations, work / "generated.json");

  skelseg::AnnotateServerOptions server;
  server.settings.scan = scan.scan_dir;
  server.settings.out = work / "live";
  const auto started = Clock::now();
  json out;
  try {
    const skelseg::testing::AnnotateServerThread running(server);
    const int port = running.port();
    out["server_start_ms"] = ms_since(started);
    out["open_cold_ms"] = open_page(port, size_t(o.cameras));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    out["open_ms"] = open_page(port, size_t(o.cameras));
    out["frames"] = o.cameras;
    const auto [cold_ms, cold] = live_run(port, annotations);
    out["first_run_ms"] = cold_ms;
    json edits = json::array(), recomputed, slow;
    const double r0 = annotations["skeleton"]["nodes"]["l_elbow"]["radius"].get<double>();
    for (double scale : {1.2, 0.9, 1.1}) {
      annotations["skeleton"]["nodes"]["l_elbow"]["radius"] = r0 * scale;
      const auto [ms, last] = live_run(port, annotations);
      edits.push_back(ms);
      recomputed = last["recomputed"];
      slow = json::object();
      for (const auto& st : last["stages"])
        if (st["wall_s"].get<double>() > 0.02)
          slow[st["item"].is_null() ? st["name"].get<std::string>() : st["name"].get<std::string>() + " " + st["item"].get<std::string>()] =
              std::round(st["wall_s"].get<double>() * 1000);
    }
    out["radius_edit_ms"] = edits;
    out["radius_edit_recomputed"] = recomputed;
    out["radius_edit_stages_over_20ms"] = slow;  // the last edit's, ms
  } catch (const std::exception& e) {
    out["error"] = e.what();
  }
  std::printf("%s\n", out.dump().c_str());
  return out.contains("error") ? 1 : 0;
}
