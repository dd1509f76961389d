#pragma once
// sensor_msgs <-> the plain structs of ros_messages.hpp, for the C++17
// translation units that include ROS (the bag files and the node).
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>

#include <algorithm>
#include <utility>

#include "ros1/ros_messages.hpp"

namespace adhuc::rosio {

// A stamp as it is (ros::Time's constructor normalizes, and throws for
// nanoseconds past the 32-bit seconds).
inline ros::Time rosTime(const Stamp& s) {
  ros::Time t;
  t.sec = s.sec;
  t.nsec = s.nsec;
  return t;
}

// By value: a caller with a message of its own moves it in, and the pixels
// are taken over, not copied.
inline ImageMsg fromMessage(sensor_msgs::Image m) {
  return {{m.header.stamp.sec, m.header.stamp.nsec}, std::move(m.header.frame_id), m.width, m.height,
          m.step, std::move(m.encoding), m.is_bigendian != 0, std::move(m.data)};
}

inline CompressedImageMsg fromMessage(sensor_msgs::CompressedImage m) {
  return {{m.header.stamp.sec, m.header.stamp.nsec}, std::move(m.header.frame_id), std::move(m.format),
          std::move(m.data)};
}

inline CameraInfoMsg fromMessage(const sensor_msgs::CameraInfo& m) {
  CameraInfoMsg c;
  c.stamp = {m.header.stamp.sec, m.header.stamp.nsec};
  c.frameId = m.header.frame_id;
  c.width = m.width;
  c.height = m.height;
  c.distortionModel = m.distortion_model;
  c.d = m.D;
  std::copy(m.K.begin(), m.K.end(), c.k.begin());
  std::copy(m.R.begin(), m.R.end(), c.r.begin());
  std::copy(m.P.begin(), m.P.end(), c.p.begin());
  return c;
}

inline sensor_msgs::Image toMessage(const ImageMsg& i) {
  sensor_msgs::Image m;
  m.header.stamp = rosTime(i.stamp);
  m.header.frame_id = i.frameId;
  m.width = i.width;
  m.height = i.height;
  m.step = i.step;
  m.encoding = i.encoding;
  m.is_bigendian = i.bigEndian ? 1 : 0;
  m.data = i.data;
  return m;
}

inline sensor_msgs::CompressedImage toMessage(const CompressedImageMsg& i) {
  sensor_msgs::CompressedImage m;
  m.header.stamp = rosTime(i.stamp);
  m.header.frame_id = i.frameId;
  m.format = i.format;
  m.data = i.data;
  return m;
}

inline sensor_msgs::CameraInfo toMessage(const CameraInfoMsg& c) {
  sensor_msgs::CameraInfo m;
  m.header.stamp = rosTime(c.stamp);
  m.header.frame_id = c.frameId;
  m.width = c.width;
  m.height = c.height;
  m.distortion_model = c.distortionModel;
  m.D = c.d;
  std::copy(c.k.begin(), c.k.end(), m.K.begin());
  std::copy(c.r.begin(), c.r.end(), m.R.begin());
  std::copy(c.p.begin(), c.p.end(), m.P.begin());
  return m;
}

}  // namespace adhuc::rosio
