// `skelseg annotate`: serves the annotate page for one scan until `stop` is set (issue 25).
//
// In : AnnotateServerOptions (below); `stop`, set by the caller's SIGTERM/SIGINT handler;
//      on_listening, called once with the bound port (tests listen on port 0).
// Out: exit code 0 after a stop: the HTTP loop ends, a live run in progress finishes
//      (its outputs are whole), a pending one is dropped.
// Checks before serving, each an InputError naming the option: the scan (read_scan), an
//      existing annotations file (read_annotations and against the scan: a resumed file is
//      whole or refused), a --listen address that is not loopback without allow_remote,
//      the out and cache folders (created with their parents).
// One thread answers HTTP (answer_annotate_request.h), one runs the live runs
// (run_annotate_worker.h); log lines: annotate_listening, annotate_request (method, path,
// status, ms), annotate_run_done / annotate_run_failed.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "skelseg/annotate/annotate_session.h"

namespace skelseg {

struct AnnotateServerOptions {
  AnnotateSettings settings;          // settings.annotations empty: SCAN/annotations.json; out empty: a new temp folder
  std::string listen = "127.0.0.1:8765";
  bool allow_remote = false;          // serve a non-loopback --listen address
};

int run_annotate_server(AnnotateServerOptions options, const std::atomic<bool>& stop,
                        const std::function<void(int port)>& on_listening = {});

}  // namespace skelseg
