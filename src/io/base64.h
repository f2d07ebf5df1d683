// Private to the io module: base64 (RFC 4648) for the data URIs of .gltf files, written by
// gltf_export.cc and read back by gltf_reader.cc.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>

namespace gausshand::io_internal {

constexpr char kBase64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

inline std::string Base64Encode(const std::string& in) {
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8) | uint8_t(in[i + 2]);
    for (int k = 3; k >= 0; --k) out.push_back(kBase64[(v >> (6 * k)) & 63]);
  }
  if (i < in.size()) {
    uint32_t v = uint8_t(in[i]) << 16;
    if (i + 1 < in.size()) v |= uint8_t(in[i + 1]) << 8;
    out.push_back(kBase64[(v >> 18) & 63]);
    out.push_back(kBase64[(v >> 12) & 63]);
    out.push_back(i + 1 < in.size() ? kBase64[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

inline bool Base64Decode(const std::string& in, size_t begin, std::string* out) {
  int table[256];
  std::fill(table, table + 256, -1);
  for (int k = 0; k < 64; ++k) table[uint8_t(kBase64[k])] = k;
  out->clear();
  uint32_t acc = 0;
  int bits = 0;
  for (size_t i = begin; i < in.size(); ++i) {
    const char c = in[i];
    if (c == '=') break;
    const int v = table[uint8_t(c)];
    if (v < 0) return false;
    acc = (acc << 6) | uint32_t(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out->push_back(char((acc >> bits) & 0xFF));
    }
  }
  return true;
}

}  // namespace gausshand::io_internal
