// The content-addressed stage cache on disk (safe to share over NFS by many processes).
//
// Key = XXH3-128 of (stage name, stage version, the stage's code identity
// (stage_code_digest.h), canonical JSON of the options the stage reads, its inputs'
// content digests (a fan-out item: each input's digest_for(item)), the item name). Keying on input content, not on upstream keys, gives early cut-off.
//
// Layout under DIR:
//   objects/<k0k1>/<key>.data            the serialized artifact
//   objects/<k0k1>/<key>.manifest.json   type, data size + digest, output digest, counts
//   index/<scope>/<node>/<item>.json     the last key's ingredients, to explain misses
//   tmp/<host>.<pid>.<random>            files being written
// Every file is written to tmp/ and renamed into place (not fsynced: a read re-checks the
// digest, so an entry torn by a crash is a miss, never a wrong result).
// The data goes first and the manifest last: the manifest is the commit point. A read
// re-checks the data's size and digest against the manifest; any mismatch, missing piece
// or unparsable manifest is reported as corrupt (a miss), never an exception. Entries are
// never rewritten in place; concurrent writers of one key are safe because renames are
// atomic and a reader trusts only data that matches the manifest it read.
//
// Miss reasons (explain_miss): "new", "stage version changed", "code changed", "options changed",
// "input changed" (compared with the index record of the same node and item), "corrupt"
// (the entry failed its check) and "evicted" (the same key ran before but its entry is gone).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace skelseg {

// The ingredients of one cache key.
struct CacheKey {
  std::string stage;                // stage name (not the pipeline id)
  int stage_version = 0;
  std::string options;              // canonical JSON (nlohmann dump: keys sorted)
  std::vector<std::string> inputs;  // content digests, in input order
  std::string item;                 // "" for a stage that runs once
  std::string code;                 // the stage's code identity ("" when it has none)

  std::string hex() const;             // the key: 32 hex characters
  std::string options_digest() const;  // of `options`
  nlohmann::json index_record() const;  // what the index stores for explain_miss
};

// Why a key missed, given the index record of the previous run of the same node and
// item (null when there is none or it could not be read).
std::string explain_miss(const nlohmann::json& previous, const CacheKey& now);

struct CacheEntry {
  std::string type;           // artifact type name
  std::string output_digest;  // the artifact's content digest
  nlohmann::json counts = nlohmann::json::object();
  std::string stage;          // informational
  std::string item;
  std::string data;           // serialized artifact (empty until loaded: see StageCache::load)
  std::string data_digest;    // the manifest's digest of `data`
  uint64_t data_size = 0;     // the manifest's size of `data`
};

struct CacheLookup {
  enum class Status { hit, absent, corrupt };
  Status status = Status::absent;
  std::string problem;  // for corrupt: what failed ("data digest mismatch", ...)
  CacheEntry entry;     // for hit
};

class StageCache {
 public:
  // Opens an existing, writable directory (creating objects/, index/, tmp/ inside).
  // A missing path, a non-directory or an unwritable one is an InputError naming it.
  explicit StageCache(std::filesystem::path dir);

  const std::filesystem::path& dir() const { return dir_; }

  // with_data false: reads and checks only the manifest (and the data file's size), for
  // a hit whose artifact may never be needed; load_data() fetches and checks it later.
  CacheLookup load(const std::string& key, bool with_data = true) const;
  // Reads entry.data of a manifest loaded by load(key, false) and checks its size and
  // digest; false with `problem` set ("data missing", "data digest mismatch", ...).
  bool load_data(const std::string& key, CacheEntry& entry, std::string& problem) const;
  // Commits an entry; false (and a warning in the log) when the disk refuses: a failed
  // store costs only a recomputation later.
  bool store(const std::string& key, const CacheEntry& entry) const;

  // The index record of (scope, node id, item); null when absent or unreadable.
  // `scope` separates jobs sharing a cache (e.g. the scan's name), "" for none.
  nlohmann::json previous(const std::string& scope, const std::string& node,
                          const std::string& item) const;
  // Records `key` as the latest for (scope, node, item) unless it already is.
  void remember(const std::string& scope, const std::string& node, const std::string& item,
                const CacheKey& key) const;

  std::filesystem::path data_path(const std::string& key) const;
  std::filesystem::path manifest_path(const std::string& key) const;
  std::filesystem::path index_path(const std::string& scope, const std::string& node,
                                   const std::string& item) const;

 private:
  // Writes `bytes` to tmp/ and renames it onto `target` (no fsync: see above).
  bool write_atomically(const std::filesystem::path& target, const std::string& bytes) const;
  std::filesystem::path dir_;
};

}  // namespace skelseg
