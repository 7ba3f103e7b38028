// `skelseg annotate`'s server on a free loopback port, in a thread of this process, for
// the tests and the benchmark: constructed listening (the port known), stopped and joined
// when destroyed. A start-up refusal (an InputError) is rethrown by the constructor; an
// error after start-up ends the server (the test's requests then get no answer).
#pragma once

#include <atomic>
#include <exception>
#include <future>
#include <thread>

#include "skelseg/annotate/run_annotate_server.h"

namespace skelseg::testing {

class AnnotateServerThread {
 public:
  explicit AnnotateServerThread(AnnotateServerOptions options) {
    options.listen = "127.0.0.1:0";
    auto listening = port_promise_.get_future();
    thread_ = std::thread([this, options] {
      bool reported = false;
      try {
        run_annotate_server(options, stop_, [&](int p) {
          port_promise_.set_value(p);
          reported = true;
        });
      } catch (...) {
        // After start-up the promise is spent: the server has ended, which the test's
        // requests then see.
        if (!reported) port_promise_.set_exception(std::current_exception());
      }
    });
    try {
      port_ = listening.get();
    } catch (...) {
      thread_.join();
      throw;
    }
  }
  ~AnnotateServerThread() {
    stop_.store(true);
    thread_.join();
  }
  AnnotateServerThread(const AnnotateServerThread&) = delete;
  AnnotateServerThread& operator=(const AnnotateServerThread&) = delete;
  int port() const { return port_; }

 private:
  std::promise<int> port_promise_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  int port_ = 0;
};

}  // namespace skelseg::testing
