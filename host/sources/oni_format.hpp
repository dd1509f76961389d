#pragma once
// OpenNI's .oni file format, the constants the writer (openni2.cpp) and the
// check and reader (oni_file.cpp) share: OpenNI2's DataRecords.h and
// XnCodecIDs.h (docs/formats.md).
#include <cstdint>

namespace adhuc::openni2::format {

inline constexpr std::uint32_t kRecordMagic = 0x0052494E;  // "NIR\0"
enum : std::uint32_t {
  kNodeAdded1004 = 0x02,
  kIntProperty = 0x03,
  kRealProperty = 0x04,
  kStringProperty = 0x05,
  kGeneralProperty = 0x06,
  kNodeRemoved = 0x07,
  kNodeDataBegin = 0x08,
  kNodeStateReady = 0x09,
  kNewData = 0x0A,
  kEnd = 0x0B,
  kNodeAdded1005 = 0x0C,
  kNodeAdded = 0x0D,
  kSeekTable = 0x0E,
};

// A codec's four characters as the file stores them (little-endian u32).
constexpr std::uint32_t fourCc(const char* c) {
  return std::uint32_t(std::uint8_t(c[0])) | std::uint32_t(std::uint8_t(c[1])) << 8 |
         std::uint32_t(std::uint8_t(c[2])) << 16 | std::uint32_t(std::uint8_t(c[3])) << 24;
}
inline constexpr std::uint32_t kCodecUncompressed = fourCc("NONE");
inline constexpr std::uint32_t kCodec16z = fourCc("16zP");
inline constexpr std::uint32_t kCodec16zTable = fourCc("16zT");

}  // namespace adhuc::openni2::format
