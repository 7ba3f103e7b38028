#include "skelseg/io/read_image_size.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <fstream>

namespace skelseg {

namespace {

uint32_t big_endian(const unsigned char* p, int bytes) {
  uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | p[i];
  return v;
}

std::optional<ImageSize> png_size(std::ifstream& in) {
  // 8-byte signature, then the IHDR chunk: length (4), "IHDR", width (4), height (4).
  std::array<unsigned char, 24> h{};
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(h.data()), h.size())) return std::nullopt;
  if (h[12] != 'I' || h[13] != 'H' || h[14] != 'D' || h[15] != 'R') return std::nullopt;
  const uint32_t w = big_endian(&h[16], 4), ht = big_endian(&h[20], 4);
  if (w == 0 || ht == 0 || w > 0x7fffffffu || ht > 0x7fffffffu) return std::nullopt;
  return ImageSize{static_cast<int>(w), static_cast<int>(ht)};
}

std::optional<ImageSize> jpeg_size(std::ifstream& in) {
  // Markers follow SOI (FF D8): FF xx, then (for most) a 2-byte length including itself.
  in.seekg(2);
  for (int markers = 0; markers < 4096; ++markers) {
    unsigned char m[2];
    if (!in.read(reinterpret_cast<char*>(m), 2) || m[0] != 0xFF) return std::nullopt;
    while (m[1] == 0xFF)  // fill bytes
      if (!in.read(reinterpret_cast<char*>(&m[1]), 1)) return std::nullopt;
    const unsigned char code = m[1];
    if (code == 0xD8 || code == 0x01 || (code >= 0xD0 && code <= 0xD7)) continue;  // no length
    if (code == 0xD9 || code == 0xDA) return std::nullopt;  // end, or scan data before any frame header
    unsigned char len[2];
    if (!in.read(reinterpret_cast<char*>(len), 2)) return std::nullopt;
    const uint32_t length = big_endian(len, 2);
    if (length < 2) return std::nullopt;
    const bool start_of_frame = code >= 0xC0 && code <= 0xCF && code != 0xC4 && code != 0xC8 && code != 0xCC;
    if (start_of_frame) {
      unsigned char f[5];  // precision, height (2), width (2)
      if (length < 7 || !in.read(reinterpret_cast<char*>(f), 5)) return std::nullopt;
      const uint32_t ht = big_endian(&f[1], 2), w = big_endian(&f[3], 2);
      if (w == 0 || ht == 0) return std::nullopt;  // height 0: defined later by a DNL marker
      return ImageSize{static_cast<int>(w), static_cast<int>(ht)};
    }
    in.seekg(length - 2, std::ios::cur);
  }
  return std::nullopt;
}

}  // namespace

std::optional<ImageSize> read_image_size(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char magic[8];
  if (!in.read(reinterpret_cast<char*>(magic), 8)) return std::nullopt;
  static const unsigned char png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (std::equal(magic, magic + 8, png)) return png_size(in);
  if (magic[0] == 0xFF && magic[1] == 0xD8) return jpeg_size(in);
  return std::nullopt;
}

}  // namespace skelseg
