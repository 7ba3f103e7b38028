#include "skelseg/core/digest.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <vector>
#define XXH_INLINE_ALL
#include <xxhash.h>

#include "skelseg/core/error.h"

namespace skelseg {

Digest::Digest() : state_(XXH3_createState()) { XXH3_128bits_reset(static_cast<XXH3_state_t*>(state_)); }
Digest::~Digest() { XXH3_freeState(static_cast<XXH3_state_t*>(state_)); }

Digest& Digest::bytes(const void* data, size_t size) {
  XXH3_128bits_update(static_cast<XXH3_state_t*>(state_), data, size);
  return *this;
}

Digest& Digest::text(const std::string& s) {
  u64(s.size());
  return bytes(s.data(), s.size());
}

Digest& Digest::u64(uint64_t v) {
  unsigned char b[8];
  for (int i = 0; i < 8; ++i) b[i] = static_cast<unsigned char>(v >> (8 * i));
  return bytes(b, 8);
}

Digest& Digest::f64(double v) {
  uint64_t u;
  std::memcpy(&u, &v, 8);
  return u64(u);
}

Digest& Digest::file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "file cannot be read");
  std::vector<char> buf(1 << 20);
  uint64_t total = 0;
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    std::streamsize n = in.gcount();
    if (n > 0) {
      bytes(buf.data(), static_cast<size_t>(n));
      total += static_cast<uint64_t>(n);
    }
  }
  return u64(total);
}

std::string Digest::hex() const {
  XXH128_hash_t h = XXH3_128bits_digest(static_cast<XXH3_state_t*>(state_));
  char out[33];
  std::snprintf(out, sizeof out, "%016llx%016llx", static_cast<unsigned long long>(h.high64),
                static_cast<unsigned long long>(h.low64));
  return out;
}

std::string digest_of(const void* data, size_t size) {
  Digest d;
  d.bytes(data, size);
  return d.hex();
}

std::string digest_of(const std::string& bytes) { return digest_of(bytes.data(), bytes.size()); }

}  // namespace skelseg
