#pragma once
// FNV-1a 64 (Fowler, Noll, Vo): the window trainer's per-sequence seeds and
// HogModel::fingerprint(). Not for security, only a stable digest.
#include <cstdint>
#include <string_view>

namespace adhuc::localization::detail {

struct Fnv1a {
  std::uint64_t h = 1469598103934665603ull;
  void byte(std::uint8_t b) { h = (h ^ b) * 1099511628211ull; }
  void bytes(std::string_view s) {
    for (unsigned char c : s) byte(c);
  }
  // Least significant byte first, so the digest is the same on any machine.
  void u32(std::uint32_t v) {
    for (int b = 0; b < 4; ++b) byte(std::uint8_t(v >> (8 * b)));
  }
};

}  // namespace adhuc::localization::detail
