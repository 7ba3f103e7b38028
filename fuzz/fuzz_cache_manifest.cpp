// A stage-cache entry on disk as StageCache reads it: the input is three parts
// (split_parts): the entry's manifest, its data file and the index record of the node
// (an empty part = the file is absent). cache.h promises that a bad entry is a miss
// ("corrupt"), never an exception, so nothing is caught here; explain_miss reads the
// index record and must not throw either.
#include "fuzz_support.h"
#include "skelseg/pipeline/cache.h"

namespace skelseg::fuzz {

int fuzz_cache_manifest(const uint8_t* data, size_t size) {
  static const CacheKey key{"fuse", 1, R"({"truncation":4})", {"0123456789abcdef0123456789abcdef"}, "", ""};
  // A fixed key (fuzz/make_corpora.sh writes it into the seeds' manifests).
  static const std::string hex = "00112233445566778899aabbccddeeff";
  const std::filesystem::path dir = scratch_dir() / "cache";
  static const StageCache cache = [&] {
    std::filesystem::create_directories(dir);
    return StageCache(dir);
  }();
  const auto parts = split_parts(data, size, 3);
  std::error_code ec;
  std::filesystem::remove(cache.manifest_path(hex), ec);
  std::filesystem::remove(cache.data_path(hex), ec);
  std::filesystem::remove(cache.index_path("scope", "fuse", ""), ec);
  auto relative = [&](const std::filesystem::path& p) { return p.lexically_relative(scratch_dir()).string(); };
  if (!parts[0].empty()) write_scratch(relative(cache.manifest_path(hex)), parts[0]);
  if (!parts[1].empty()) write_scratch(relative(cache.data_path(hex)), parts[1]);
  if (!parts[2].empty()) write_scratch(relative(cache.index_path("scope", "fuse", "")), parts[2]);
  CacheLookup lookup = cache.load(hex, /*with_data=*/false);
  if (lookup.status == CacheLookup::Status::hit) {
    std::string problem;
    cache.load_data(hex, lookup.entry, problem);
  }
  cache.load(hex, /*with_data=*/true);
  explain_miss(cache.previous("scope", "fuse", ""), key);
  return 0;
}

}  // namespace skelseg::fuzz
