#include "skelseg/pipeline/cache.h"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include "skelseg/core/digest.h"
#include "skelseg/core/error.h"
#include "skelseg/pipeline/make_cache_directory.h"

namespace fs = std::filesystem;

namespace skelseg {

namespace {

// nlohmann's value(key, default) throws when the key holds another type; cache files are
// outside data (other hosts, bit flips), so a field of the wrong type reads as absent.
std::string string_field(const nlohmann::json& j, const char* key) {
  auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}
long long integer_field(const nlohmann::json& j, const char* key, long long absent) {
  auto it = j.find(key);
  return it != j.end() && it->is_number_integer() ? it->get<long long>() : absent;
}

constexpr const char* kManifestFormat = "skelseg-cache-entry/1";
constexpr const char* kIndexFormat = "skelseg-cache-index/1";

// A file name for any string: [A-Za-z0-9_.-] kept, the rest %XX, with a prefix so
// "." and ".." and "" cannot occur.
std::string file_name_for(const std::string& prefix, const std::string& s) {
  static const char* hex = "0123456789abcdef";
  std::string out = prefix;
  for (unsigned char c : s) {
    if (std::isalnum(c) || c == '_' || c == '.' || c == '-') {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

std::string temp_name() {
  static std::atomic<uint64_t> counter{0};
  static const uint64_t seed = std::random_device{}();
  char host[256] = "host";
  if (gethostname(host, sizeof host - 1) != 0) std::strcpy(host, "host");
  host[sizeof host - 1] = 0;
  std::mt19937_64 rng(seed ^ (counter.fetch_add(1) * 0x9e3779b97f4a7c15ULL) ^ static_cast<uint64_t>(getpid()));
  std::ostringstream s;
  s << file_name_for("", host) << "." << getpid() << "." << std::hex << rng();
  return s.str();
}

// Reads a whole file into `out` with one allocation and one copy (a cached TSDF is tens
// of MB: growing a stream buffer and copying it out cost a third of a warm rerun);
// false when it cannot be opened or read whole.
bool read_file(const fs::path& path, std::string& out) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  struct stat st {};
  if (::fstat(fd, &st) != 0 || st.st_size < 0) {
    ::close(fd);
    return false;
  }
  out.resize(static_cast<size_t>(st.st_size));
  size_t done = 0;
  while (done < out.size()) {
    ssize_t n = ::read(fd, out.data() + done, out.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += static_cast<size_t>(n);
  }
  char extra;
  const bool whole = done == out.size() && ::read(fd, &extra, 1) == 0;  // not grown meanwhile
  ::close(fd);
  return whole;
}

}  // namespace

std::string CacheKey::options_digest() const { return digest_of(options); }

std::string CacheKey::hex() const {
  Digest d;
  d.text("skelseg-stage-key/1").text(stage).u64(static_cast<uint64_t>(stage_version)).text(options);
  d.u64(inputs.size());
  for (const auto& i : inputs) d.text(i);
  d.text(item).text(code);
  return d.hex();
}

nlohmann::json CacheKey::index_record() const {
  return {{"format", kIndexFormat}, {"key", hex()},          {"stage", stage},
          {"stage_version", stage_version}, {"options_digest", options_digest()},
          {"inputs", inputs}, {"item", item}, {"code", code}};
}

std::string explain_miss(const nlohmann::json& previous, const CacheKey& now) {
  if (!previous.is_object() || string_field(previous, "stage") != now.stage) return "new";
  if (string_field(previous, "key") == now.hex()) return "evicted";
  if (integer_field(previous, "stage_version", -1) != now.stage_version) return "stage version changed";
  if (string_field(previous, "code") != now.code) return "code changed";
  if (string_field(previous, "options_digest") != now.options_digest()) return "options changed";
  return "input changed";
}

StageCache::StageCache(fs::path dir) : dir_(std::move(dir)) {
  std::error_code ec;
  make_cache_directory(dir_);
  for (const char* sub : {"objects", "index", "tmp"}) {
    fs::create_directories(dir_ / sub, ec);
    if (ec) {
      throw InputError(dir_.string(), "", "cache directory cannot be written (" + ec.message() + ")");
    }
  }
  // Probe: a cache that cannot take a file must fail now, not mid-run.
  fs::path probe = dir_ / "tmp" / (temp_name() + ".probe");
  int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0) {
    throw InputError(dir_.string(), "", std::string("cache directory cannot be written (") +
                                            std::strerror(errno) + ")");
  }
  ::close(fd);
  fs::remove(probe, ec);
}

fs::path StageCache::data_path(const std::string& key) const {
  return dir_ / "objects" / key.substr(0, 2) / (key + ".data");
}

fs::path StageCache::manifest_path(const std::string& key) const {
  return dir_ / "objects" / key.substr(0, 2) / (key + ".manifest.json");
}

fs::path StageCache::index_path(const std::string& scope, const std::string& node,
                                const std::string& item) const {
  fs::path p = dir_ / "index";
  if (!scope.empty()) p /= file_name_for("scope-", scope);
  return p / file_name_for("node-", node) / (item.empty() ? std::string("once.json")
                                                          : file_name_for("item-", item) + ".json");
}

bool StageCache::write_atomically(const fs::path& target, const std::string& bytes) const {
  std::error_code ec;
  fs::create_directories(target.parent_path(), ec);
  fs::path tmp = dir_ / "tmp" / temp_name();
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0) {
    spdlog::warn("cache: cannot create {}: {}", tmp.string(), std::strerror(errno));
    return false;
  }
  const char* p = bytes.data();
  size_t left = bytes.size();
  bool ok = true;
  while (left > 0) {
    ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ok = false;
      break;
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  // No fsync (issue 26 item 7): a read re-checks the entry's digest, so an entry a crash
  // tore is a miss and is recomputed, never a wrong result (as ccache's are); the fsync was
  // most of an edit's I/O (77-86 ms with it, 26-31 ms without, for the same 77.5 MB). The
  // job's output folder, which nothing re-checks, keeps its fsync (write_file_atomically.h).
  int saved = errno;
  if (::close(fd) != 0) ok = false;
  if (ok && ::rename(tmp.c_str(), target.c_str()) != 0) {
    ok = false;
    saved = errno;
  }
  if (!ok) {
    spdlog::warn("cache: cannot write {}: {}", target.string(), std::strerror(saved));
    fs::remove(tmp, ec);
    return false;
  }
  return true;
}

bool StageCache::store(const std::string& key, const CacheEntry& entry) const {
  nlohmann::json manifest = {{"format", kManifestFormat},
                             {"key", key},
                             {"type", entry.type},
                             {"stage", entry.stage},
                             {"item", entry.item},
                             {"data_size", entry.data.size()},
                             {"data_digest", digest_of(entry.data)},
                             {"output_digest", entry.output_digest},
                             {"counts", entry.counts}};
  if (!write_atomically(data_path(key), entry.data)) return false;
  if (write_atomically(manifest_path(key), manifest.dump(1) + "\n")) return true;
  // The manifest did not fit (a full disk): take the data back, so the next run finds no
  // entry (a plain miss) rather than data without a manifest (reported corrupt). Another
  // writer of the same key may have published a manifest meanwhile: its entry stays.
  std::error_code ec;
  if (!fs::exists(manifest_path(key), ec)) fs::remove(data_path(key), ec);
  return false;
}

CacheLookup StageCache::load(const std::string& key, bool with_data) const {
  CacheLookup out;
  auto corrupt = [&](const std::string& why) {
    out.status = CacheLookup::Status::corrupt;
    out.problem = why;
    return out;
  };
  std::error_code ec;
  fs::path mpath = manifest_path(key), dpath = data_path(key);
  std::string text;
  if (!read_file(mpath, text)) {
    if (fs::exists(dpath, ec)) return corrupt("manifest missing");
    out.status = CacheLookup::Status::absent;
    return out;
  }
  nlohmann::json m = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  auto str = [&](const char* k) { return m.contains(k) && m[k].is_string(); };
  if (!m.is_object() || !str("format") || m["format"] != kManifestFormat || !str("key") || !str("type") ||
      !str("data_digest") || !str("output_digest") || !m.contains("data_size") ||
      !m["data_size"].is_number_unsigned() || !m.contains("counts") || !m["counts"].is_object()) {
    return corrupt("manifest unparsable");
  }
  if (m["key"] != key) return corrupt("manifest names another key");
  out.entry.type = m["type"];
  out.entry.output_digest = m["output_digest"];
  out.entry.data_digest = m["data_digest"];
  out.entry.data_size = m["data_size"].get<uint64_t>();
  out.entry.counts = m["counts"];
  out.entry.stage = string_field(m, "stage");
  out.entry.item = string_field(m, "item");
  if (with_data) {
    std::string problem;
    if (!load_data(key, out.entry, problem)) return corrupt(problem);
  } else {
    const auto size = fs::file_size(dpath, ec);
    if (ec) return corrupt("data missing");
    if (size != out.entry.data_size) {
      return corrupt("data size " + std::to_string(size) + " != manifest's " + std::to_string(out.entry.data_size));
    }
  }
  out.status = CacheLookup::Status::hit;
  return out;
}

bool StageCache::load_data(const std::string& key, CacheEntry& entry, std::string& problem) const {
  if (!read_file(data_path(key), entry.data)) {
    problem = "data missing";
    return false;
  }
  if (entry.data.size() != entry.data_size) {
    problem = "data size " + std::to_string(entry.data.size()) + " != manifest's " + std::to_string(entry.data_size);
    return false;
  }
  if (digest_of(entry.data) != entry.data_digest) {
    problem = "data digest mismatch";
    return false;
  }
  return true;
}

nlohmann::json StageCache::previous(const std::string& scope, const std::string& node,
                                    const std::string& item) const {
  std::string text;
  if (!read_file(index_path(scope, node, item), text)) return nullptr;
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (!j.is_object() || string_field(j, "format") != kIndexFormat) return nullptr;
  return j;
}

void StageCache::remember(const std::string& scope, const std::string& node, const std::string& item,
                          const CacheKey& key) const {
  nlohmann::json record = key.index_record();
  nlohmann::json old = previous(scope, node, item);
  if (old == record) return;
  write_atomically(index_path(scope, node, item), record.dump(1) + "\n");
}

}  // namespace skelseg
