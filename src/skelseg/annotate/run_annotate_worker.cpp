#include "skelseg/annotate/run_annotate_worker.h"

#include <chrono>

#include "skelseg/core/error.h"
#include "skelseg/core/log.h"
#include "skelseg/io/write_file_atomically.h"
#include "skelseg/job/run_job.h"

namespace skelseg {

namespace {

nlohmann::json error_json(const std::string& file, const std::string& field, const std::string& message,
                          const std::string& text) {
  return {{"file", file}, {"field", field}, {"message", message}, {"text", text}};
}

}  // namespace

void run_annotate_worker(AnnotateSession& session) {
  const AnnotateSettings& s = session.settings;
  for (;;) {
    std::string annotations;
    int run = 0;
    {
      std::unique_lock<std::mutex> lock(session.mutex);
      session.wake.wait(lock, [&] { return session.run.pending.has_value() || session.run.stopping; });
      if (session.run.stopping) return;
      annotations = std::move(*session.run.pending);
      session.run.pending.reset();
      session.run.state = "running";
      run = ++session.run.started;
    }
    nlohmann::json last = {{"run", run}};
    const auto t0 = std::chrono::steady_clock::now();
    try {
      const std::filesystem::path file = s.out / "run-annotations.json";
      write_file_atomically(file.string(), annotations);
      JobSpec spec;
      spec.scan = s.scan;
      spec.annotations = file;
      spec.out = s.out / "result";
      spec.cache = s.cache ? *s.cache : s.out / "cache";
      spec.config = s.config;
      spec.config_patch = s.preview_patch;
      spec.log_fields = {{"annotate_run", run}};
      const JobResult result = run_job(spec);
      nlohmann::json stages = nlohmann::json::array(), recomputed = nlohmann::json::array();
      for (const auto& st : result.report.at("stages")) {
        stages.push_back({{"name", st.at("name")}, {"item", st.at("item")}, {"cache", st.at("cache")}, {"wall_s", st.at("wall_s")}});
        if (st.at("cache") != "hit")
          recomputed.push_back(st.at("item").is_null() ? st.at("name").get<std::string>()
                                                       : st.at("name").get<std::string>() + " " + st.at("item").get<std::string>());
      }
      last["ok"] = true;
      last["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      last["stages"] = stages;
      last["recomputed"] = recomputed;
      last["report"] = "/api/result/report.html?run=" + std::to_string(run);
      nlohmann::json radii = nlohmann::json::object();  // for the page's "estimate"
      for (const auto& [name, node] : result.report.at("nodes").items())
        radii[name] = {{"radius", node.at("radius")}, {"radius_from", node.at("radius_from")}};
      last["nodes"] = radii;
      log_info("annotate_run_done", "live run " + std::to_string(run) + " done",
               {{"run", run}, {"wall_s", last["wall_s"]}, {"recomputed", recomputed.size()}});
    } catch (const InputError& e) {
      last["ok"] = false;
      last["error"] = error_json(e.file(), e.field(), e.message(), e.what());
      log_warn("annotate_run_failed", e.what(), {{"run", run}});
    } catch (const std::exception& e) {
      last["ok"] = false;
      last["error"] = error_json("", "", e.what(), e.what());
      log_error("annotate_run_failed", e.what(), {{"run", run}});
    }
    std::lock_guard<std::mutex> lock(session.mutex);
    session.run.last = last;
    session.run.finished = run;
    session.run.state = session.run.pending ? "queued" : last["ok"].get<bool>() ? "done" : "failed";
  }
}

}  // namespace skelseg
