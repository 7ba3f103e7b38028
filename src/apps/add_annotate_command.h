// `skelseg annotate`: the browser annotation page for one scan (issue 25). Wiring only:
// the server is skelseg/annotate/run_annotate_server.h. SIGTERM or SIGINT stops it (a
// live run in progress finishes first); exit 0 then, 2 for bad input before serving.
#pragma once

#include <signal.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "skelseg/annotate/run_annotate_server.h"

namespace skelseg {

inline std::atomic<bool> g_annotate_stop{false};
extern "C" inline void request_annotate_stop(int) { g_annotate_stop.store(true); }

inline void add_annotate_command(CLI::App& app, int* result, const std::function<int(const std::function<int()>&)>& guarded) {
  auto opts = std::make_shared<AnnotateServerOptions>();
  auto scan = std::make_shared<std::string>(), annotations = std::make_shared<std::string>(),
       out = std::make_shared<std::string>(), cache = std::make_shared<std::string>(),
       config = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand(
      "annotate",
      "Serve a page for annotating one scan in a browser: ground and node clicks in the colour frames, node sizes, "
      "save to annotations.json, and the pipeline's result live (loopback only unless --allow-remote).");
  sub->add_option("--scan", *scan, "Scan folder: skelseg-scan/1, TUM RGB-D or 7-Scenes layout")->required();
  sub->add_option("--annotations", *annotations, "The annotations file saved and resumed (default: SCAN/annotations.json)");
  sub->add_option("--listen", opts->listen, "HOST:PORT to serve on (port 0: any free port, logged)")->capture_default_str();
  sub->add_flag("--allow-remote", opts->allow_remote, "Serve on a non-loopback address");
  sub->add_option("--out", *out, "Folder for the live runs' results (default: a new temporary folder)");
  sub->add_option("--cache", *cache, "Stage cache for the live runs (default: OUT/cache; created if absent)");
  sub->add_option("--config", *config, "Options JSON for the live runs, as skelseg run --config");
  sub->callback([=] {
    *result = guarded([=] {
      opts->settings.scan = *scan;
      opts->settings.annotations = *annotations;
      opts->settings.out = *out;
      if (!cache->empty()) opts->settings.cache = *cache;
      if (!config->empty()) opts->settings.config = *config;
      struct sigaction action {};
      action.sa_handler = request_annotate_stop;
      sigemptyset(&action.sa_mask);
      sigaction(SIGTERM, &action, nullptr);
      sigaction(SIGINT, &action, nullptr);
      signal(SIGPIPE, SIG_IGN);  // a browser closing a connection must not kill the server
      return run_annotate_server(*opts, g_annotate_stop);
    });
  });
}

}  // namespace skelseg
