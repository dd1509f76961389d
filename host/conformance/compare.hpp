#pragma once
// Byte-for-byte comparison of two outputs, with a message a person can act on.
#include <bit>
#include <cstring>
#include <optional>
#include <sstream>
#include <string>

#include "adhuc/image.hpp"

namespace adhuc::conformance {

template <class T>
std::string describeValue(const T& v) {
  std::ostringstream s;
  if constexpr (std::is_floating_point_v<T>) {
    using Bits = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
    s.precision(9);
    s << v << " (bits 0x" << std::hex << std::bit_cast<Bits>(v) << ")";
  } else {
    s << +v;
  }
  return s.str();
}

// Empty if `device` has the same size and the same bytes as `reference`; else
// the size difference or the first differing index, its (x, y) and both values.
template <class T>
std::optional<std::string> firstDifference(const Image<T>& reference, const Image<T>& device) {
  if (reference.width() != device.width() || reference.height() != device.height())
    return "sizes differ: reference " + std::to_string(reference.width()) + "x" +
           std::to_string(reference.height()) + ", device " + std::to_string(device.width()) + "x" +
           std::to_string(device.height());
  if (reference.sizeBytes() == 0 ||
      std::memcmp(reference.data(), device.data(), reference.sizeBytes()) == 0)
    return std::nullopt;
  for (std::size_t i = 0; i < reference.pixelCount(); ++i) {
    if (std::memcmp(&reference.data()[i], &device.data()[i], sizeof(T)) != 0) {
      const int w = std::max(reference.width(), 1);
      return "first difference at index " + std::to_string(i) +
             " (x=" + std::to_string(int(i) % w) + " y=" + std::to_string(int(i) / w) +
             "): reference " + describeValue(reference.data()[i]) + ", device " +
             describeValue(device.data()[i]);
    }
  }
  return std::nullopt;
}

}  // namespace adhuc::conformance
