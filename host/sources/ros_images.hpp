#pragma once
// ROS images and camera_info (host/ros1/ros_messages.hpp) as the engine's
// images and intrinsics: what bag: sources and adhuc_node read. Every
// DataError starts with `where` ("FILE: TOPIC message N", "topic T").
#include <string>
#include <utility>

#include "adhuc/frame.hpp"
#include "adhuc/image.hpp"
#include "ros1/ros_messages.hpp"

namespace adhuc::rosio {

bool isDepthEncoding(const std::string& encoding);  // 16UC1, mono16, 32FC1
bool isColorEncoding(const std::string& encoding);  // rgb8, bgr8, rgba8, bgra8
bool isCompressedDepth(const std::string& format);  // compressed_depth_image_transport's

// 16UC1/mono16 millimetres, or 32FC1 metres (NaN, inf, <= 0: no reading).
Image<float> depthFromImage(const ImageMsg& m, const std::string& where);
// "16UC1; compressedDepth png" or "32FC1; compressedDepth png" ("png" may
// be missing: older transports). The encoded image's declared size must be
// `expected` (width, height), checked before it is decoded.
Image<float> depthFromCompressed(const CompressedImageMsg& m, std::pair<int, int> expected,
                                 const std::string& where);
Image<Rgb8> colorFromImage(const ImageMsg& m, const std::string& where);
Image<Rgb8> colorFromCompressed(const CompressedImageMsg& m, std::pair<int, int> expected,
                                const std::string& where);
// K's fx, fy, cx, cy and the size; fps is the caller's. DataError for an
// uncalibrated camera (fx or fy 0) or an impossible size.
CameraIntrinsics intrinsicsOf(const CameraInfoMsg& m, const std::string& where);

}  // namespace adhuc::rosio
