// Little helpers to write and read flat binary artifacts (cache bytes): a magic tag,
// a JSON header, then raw arrays, each length-prefixed. Readers throw InputError
// (file = `source`) on truncated or mismatched bytes; the cache turns that into a miss.
#pragma once

#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "skelseg/core/error.h"

namespace skelseg {

class ByteWriter {
 public:
  explicit ByteWriter(const std::string& magic) { bytes_ = magic; }
  void json(const nlohmann::json& j) { blob(j.dump()); }
  template <class T>
  void array(const std::vector<T>& v) {
    u64(v.size());
    append(v.data(), v.size() * sizeof(T));
  }
  void blob(const std::string& s) { blob(s.data(), s.size()); }
  void blob(const void* data, size_t bytes) {
    u64(bytes);
    append(data, bytes);
  }
  std::string take() { return std::move(bytes_); }
  // Room for `n` more bytes: a writer that knows its size copies its arrays once (a
  // growing string copies them again at every doubling, into memory never touched yet).
  void reserve(size_t n) { bytes_.reserve(bytes_.size() + n); }

 private:
  void u64(uint64_t n) { append(&n, sizeof n); }
  void append(const void* p, size_t n) { bytes_.append(static_cast<const char*>(p), n); }
  std::string bytes_;
};

class ByteReader {
 public:
  ByteReader(const std::string& bytes, const std::string& magic, std::string source)
      : bytes_(bytes), source_(std::move(source)) {
    if (bytes_.compare(0, magic.size(), magic) != 0) fail("not a " + magic + " artifact");
    at_ = magic.size();
  }
  nlohmann::json json() {
    try {
      return nlohmann::json::parse(blob());
    } catch (const nlohmann::json::exception& e) {
      fail(std::string("bad header: ") + e.what());
    }
  }
  template <class T>
  std::vector<T> array(size_t expected_count) {
    uint64_t n = u64();
    if (n != expected_count) fail("array of the wrong length");
    // Before allocating: a corrupt length must not allocate more than the bytes hold.
    if (n > remaining() / sizeof(T)) fail("truncated");
    std::vector<T> v(n);
    take(v.data(), n * sizeof(T));
    return v;
  }
  std::string blob() {
    uint64_t n = u64();
    if (n > remaining()) fail("truncated");
    std::string s(n, '\0');
    take(s.data(), n);
    return s;
  }
  // A blob written as raw T values (blob(v.data(), v.size() * sizeof(T))), read straight
  // into a vector; `what` is failed when its size is not a whole number of T.
  template <class T>
  std::vector<T> blob_array(const std::string& what) {
    uint64_t n = u64();
    if (n > remaining()) fail("truncated");
    if (n % sizeof(T) != 0) fail(what);
    std::vector<T> v(n / sizeof(T));
    take(v.data(), n);
    return v;
  }
  void finish() {
    if (at_ != bytes_.size()) fail("trailing bytes");
  }

 private:
  size_t remaining() const { return bytes_.size() - at_; }
  [[noreturn]] void fail(const std::string& why) { throw InputError(source_, "", why); }
  uint64_t u64() {
    uint64_t n = 0;
    take(&n, sizeof n);
    return n;
  }
  void take(void* p, size_t n) {
    if (bytes_.size() - at_ < n) fail("truncated");
    if (n) std::memcpy(p, bytes_.data() + at_, n);
    at_ += n;
  }
  const std::string& bytes_;
  std::string source_;
  size_t at_ = 0;
};

}  // namespace skelseg
