#pragma once
// ROS 1 messages as plain structs, for the translation units that speak to
// ROS (host/ros1/*.cpp, tools/ros/*_ros.cpp). Those are compiled as C++17:
// ROS 1's generated messages use std::allocator<void>::rebind, which C++20
// removed, so they cannot be included where the engine's C++20 headers are.
// This header is the only thing both sides include: C++17, std only.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace adhuc::rosio {

// ros::Time: seconds and nanoseconds since the epoch.
struct Stamp {
  std::uint32_t sec = 0, nsec = 0;
  std::int64_t ns() const { return std::int64_t(sec) * 1000000000 + nsec; }
  static Stamp fromNs(std::int64_t ns) {
    return {std::uint32_t(ns / 1000000000), std::uint32_t(ns % 1000000000)};
  }
};

// sensor_msgs/Image.
struct ImageMsg {
  Stamp stamp;
  std::string frameId;
  std::uint32_t width = 0, height = 0, step = 0;
  std::string encoding;  // "16UC1", "32FC1", "rgb8", "bgr8", ...
  bool bigEndian = false;
  std::vector<std::uint8_t> data;
};

// sensor_msgs/CompressedImage.
struct CompressedImageMsg {
  Stamp stamp;
  std::string frameId;
  std::string format;  // "jpeg", "png", "rgb8; jpeg compressed bgr8", "16UC1; compressedDepth png"
  std::vector<std::uint8_t> data;
};

// sensor_msgs/CameraInfo (the fields the engine reads and writes).
struct CameraInfoMsg {
  Stamp stamp;
  std::string frameId;
  std::uint32_t width = 0, height = 0;
  std::string distortionModel;
  std::vector<double> d;
  std::array<double, 9> k{};   // fx 0 cx; 0 fy cy; 0 0 1
  std::array<double, 9> r{};   // identity for a monocular camera
  std::array<double, 12> p{};  // fx 0 cx 0; 0 fy cy 0; 0 0 1 0
};

// The ROS type names, as bags and topics carry them.
inline constexpr const char* kImageType = "sensor_msgs/Image";
inline constexpr const char* kCompressedImageType = "sensor_msgs/CompressedImage";
inline constexpr const char* kCameraInfoType = "sensor_msgs/CameraInfo";

}  // namespace adhuc::rosio
