// Content digests for the stage cache: XXH3-128, printed as 32 hex characters.
// Streaming: feed bytes, strings and numbers, then hex(). Numbers are fed in their
// little-endian byte form, strings with their length, so concatenations are unambiguous.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

namespace skelseg {

class Digest {
 public:
  Digest();
  ~Digest();
  Digest(const Digest&) = delete;
  Digest& operator=(const Digest&) = delete;

  Digest& bytes(const void* data, size_t size);
  Digest& text(const std::string& s);  // length-prefixed
  Digest& u64(uint64_t v);
  Digest& f64(double v);
  Digest& file(const std::filesystem::path& path);  // the file's bytes; InputError if unreadable
  std::string hex() const;

 private:
  void* state_;
};

// One-shot helpers.
std::string digest_of(const void* data, size_t size);
std::string digest_of(const std::string& bytes);

}  // namespace skelseg
