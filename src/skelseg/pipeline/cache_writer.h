// Writes stage cache entries on a background thread, so that a stage's consumers start
// while its entry is written. On this machine the fsyncs of a one-node edit rerun (about
// 70 of them, when cache entries were still fsynced, before issue 26 item 7) waited 0.26 s
// on the disk, all of it on the critical path before this.
//
// In : entries (key + CacheEntry with its serialized data) and index records, for one
//      StageCache. Out: the same files StageCache::store / remember write, in the order
//      given; a refused write is a warning in the log, as it is for StageCache::store.
// wait(): returns once every queued write is done. run_pipeline waits before it returns,
//   so a finished run's entries are on disk, as before; a run killed meanwhile leaves the
//   queued entries absent (the manifest is still the commit point: never one that is
//   trusted but wrong).
// Memory stays bounded: at most `max_queued_bytes` of entry data waits in memory; a
//   producer whose entry would exceed it waits for the queue to drain, and an entry larger
//   than the bound is written by its producer directly (a 256^3 TSDF is not held twice).
// A plain std::thread, not a TBB task: it blocks in write() and rename(), and a blocked TBB
// worker is a core taken from the stages.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "skelseg/pipeline/cache.h"

namespace skelseg {

struct CacheWriterOptions {
  size_t max_queued_bytes = size_t(64) << 20;  // entry data waiting in memory, at most (bytes)
};

class CacheWriter {
 public:
  explicit CacheWriter(const StageCache& cache, CacheWriterOptions options = {});
  ~CacheWriter();  // waits for the queue, then stops the thread
  CacheWriter(const CacheWriter&) = delete;
  CacheWriter& operator=(const CacheWriter&) = delete;

  void store(std::string key, CacheEntry entry);
  void remember(std::string scope, std::string node, std::string item, CacheKey key);
  void wait();

 private:
  struct Job {
    std::function<void()> write;
    size_t bytes = 0;
  };
  void submit(Job job);
  void loop();

  const StageCache cache_;  // a copy: a StageCache is a path, and the writer may outlive the caller's
  const CacheWriterOptions options_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Job> queue_;
  size_t queued_bytes_ = 0;
  bool busy_ = false;  // the thread is writing a job it has taken off the queue
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace skelseg
