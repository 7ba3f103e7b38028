// CacheWriter (pipeline/cache_writer.h): entries queued to the background thread are all
// on disk, whole and checked, once wait() returns or the writer is destroyed; an entry
// above the memory bound is written by its producer before store() returns; index records
// queued with remember() are what StageCache::previous reads back.
#include <gtest/gtest.h>

#include <string>

#include "skelseg/core/digest.h"
#include "skelseg/pipeline/cache.h"
#include "skelseg/pipeline/cache_writer.h"
#include "support/testing.h"

namespace {

using namespace skelseg;

std::string key_of(int i) {
  std::string k = std::to_string(i);
  return std::string(32 - k.size(), '0') + k;
}

CacheEntry entry_of(const std::string& data) {
  CacheEntry e;
  e.type = "bytes";
  e.data = data;
  e.output_digest = digest_of(data);
  e.counts = {{"bytes", data.size()}};
  return e;
}

TEST(CacheWriter, QueuedEntriesAreWholeOnDiskAfterWait) {
  skelseg::testing::ScratchDir dir("cache_writer_wait");
  StageCache cache(dir.path());
  CacheWriter writer(cache);
  for (int i = 0; i < 200; ++i) writer.store(key_of(i), entry_of(std::string(size_t(1000 + i), char('a' + i % 26))));
  CacheKey key{"stage", 3, "{}", {"d1"}, "item", ""};
  writer.remember("scope", "node", "item", key);
  writer.wait();
  for (int i = 0; i < 200; ++i) {
    const CacheLookup found = cache.load(key_of(i));
    ASSERT_EQ(found.status, CacheLookup::Status::hit) << i << ": " << found.problem;
    EXPECT_EQ(found.entry.data, std::string(size_t(1000 + i), char('a' + i % 26))) << i;
    EXPECT_EQ(found.entry.counts["bytes"], 1000 + i);
  }
  EXPECT_EQ(cache.previous("scope", "node", "item"), key.index_record());
}

TEST(CacheWriter, DestroyingTheWriterWaitsForItsQueue) {
  skelseg::testing::ScratchDir dir("cache_writer_destroy");
  StageCache cache(dir.path());
  {
    CacheWriter writer(cache);
    for (int i = 0; i < 50; ++i) writer.store(key_of(i), entry_of(std::string(size_t(4096), char('0' + i % 10))));
  }
  for (int i = 0; i < 50; ++i) EXPECT_EQ(cache.load(key_of(i)).status, CacheLookup::Status::hit) << i;
}

TEST(CacheWriter, AnEntryAboveTheBoundIsWrittenBeforeStoreReturns) {
  skelseg::testing::ScratchDir dir("cache_writer_bound");
  StageCache cache(dir.path());
  CacheWriterOptions options;
  options.max_queued_bytes = 1 << 16;
  CacheWriter writer(cache, options);
  writer.store(key_of(1), entry_of(std::string(size_t(1) << 17, 'x')));  // twice the bound
  const CacheLookup found = cache.load(key_of(1));  // no wait(): the producer wrote it
  ASSERT_EQ(found.status, CacheLookup::Status::hit) << found.problem;
  EXPECT_EQ(found.entry.data.size(), size_t(1) << 17);
  // Below the bound, entries still queue; more than the bound in all still all arrive.
  for (int i = 2; i < 40; ++i) writer.store(key_of(i), entry_of(std::string(size_t(1) << 14, 'y')));
  writer.wait();
  for (int i = 2; i < 40; ++i) EXPECT_EQ(cache.load(key_of(i)).status, CacheLookup::Status::hit) << i;
}

}  // namespace
