#include "skelseg/pipeline/cache_writer.h"

#include <spdlog/spdlog.h>

#include <exception>
#include <utility>

namespace skelseg {

CacheWriter::CacheWriter(const StageCache& cache, CacheWriterOptions options)
    : cache_(cache), options_(options), thread_([this] { loop(); }) {}

CacheWriter::~CacheWriter() {
  wait();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void CacheWriter::store(std::string key, CacheEntry entry) {
  const size_t bytes = entry.data.size();
  if (bytes > options_.max_queued_bytes) {  // too big to hold twice: the producer writes it
    cache_.store(key, entry);
    return;
  }
  auto shared = std::make_shared<CacheEntry>(std::move(entry));
  submit({[this, key = std::move(key), shared] { cache_.store(key, *shared); }, bytes});
}

void CacheWriter::remember(std::string scope, std::string node, std::string item, CacheKey key) {
  submit({[this, scope = std::move(scope), node = std::move(node), item = std::move(item),
           key = std::move(key)] { cache_.remember(scope, node, item, key); },
          0});
}

void CacheWriter::submit(Job job) {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return queue_.empty() || queued_bytes_ + job.bytes <= options_.max_queued_bytes; });
  queued_bytes_ += job.bytes;
  queue_.push_back(std::move(job));
  changed_.notify_all();
}

void CacheWriter::wait() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return queue_.empty() && !busy_; });
}

void CacheWriter::loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return stop_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stop_ with nothing left
    Job job = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    lock.unlock();
    try {
      job.write();
    } catch (const std::exception& e) {  // store/remember only warn; this is a last guard
      spdlog::warn("cache: a background write failed: {}", e.what());
    }
    job.write = nullptr;  // frees the entry's data before the lock is taken
    lock.lock();
    busy_ = false;
    queued_bytes_ -= job.bytes;
    changed_.notify_all();
  }
}

}  // namespace skelseg
