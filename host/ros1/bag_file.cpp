// rosbag files: host/ros1/bag_file.hpp. C++17 (host/ros1/ros_messages.hpp).
#include "ros1/bag_file.hpp"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>

#include <algorithm>
#include <map>
#include <optional>

#include "ros1/message_conversion.hpp"

namespace adhuc::rosio {

namespace {

ros::Time toRos(Stamp s) { return ros::Time(s.sec, s.nsec); }
Stamp fromRos(const ros::Time& t) { return {t.sec, t.nsec}; }

}  // namespace

struct BagFileReader::Impl {
  rosbag::Bag bag;
  std::optional<rosbag::View> view;
  rosbag::View::iterator it;
  std::map<std::string, std::int64_t> counts;
};

BagFileReader::BagFileReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  try {
    impl_->bag.open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    throw BagFileError{e.what()};
  }
}

BagFileReader::~BagFileReader() = default;
BagFileReader::BagFileReader(BagFileReader&&) noexcept = default;

std::vector<TopicInfo> BagFileReader::topics() const {
  std::map<std::string, TopicInfo> byTopic;
  try {
    rosbag::View all(impl_->bag);
    for (const rosbag::ConnectionInfo* c : all.getConnections()) {
      TopicInfo& t = byTopic[c->topic];
      t.topic = c->topic;
      t.dataType = c->datatype;
    }
    for (auto& [name, t] : byTopic) t.messages = rosbag::View(impl_->bag, rosbag::TopicQuery(name)).size();
  } catch (const std::exception& e) {
    throw BagFileError{e.what()};
  }
  std::vector<TopicInfo> out;
  for (auto& [name, t] : byTopic) out.push_back(t);
  return out;
}

void BagFileReader::select(const std::vector<std::string>& topics) {
  try {
    impl_->view.emplace(impl_->bag, rosbag::TopicQuery(topics));
    impl_->it = impl_->view->begin();
    impl_->counts.clear();
  } catch (const std::exception& e) {
    throw BagFileError{e.what()};
  }
}

bool BagFileReader::next(BagMessage& out) {
  if (!impl_->view) return false;
  try {
    if (impl_->it == impl_->view->end()) return false;
    const rosbag::MessageInstance& m = *impl_->it;
    out.topic = m.getTopic();
    out.index = impl_->counts[out.topic]++;
    out.received = fromRos(m.getTime());
    const std::string& type = m.getDataType();
    if (type == kImageType)
      out.msg = fromMessage(std::move(*m.instantiate<sensor_msgs::Image>()));
    else if (type == kCompressedImageType)
      out.msg = fromMessage(std::move(*m.instantiate<sensor_msgs::CompressedImage>()));
    else if (type == kCameraInfoType)
      out.msg = fromMessage(*m.instantiate<sensor_msgs::CameraInfo>());
    else
      throw BagFileError{"topic " + out.topic + " carries " + type +
                         ", not an image or camera_info"};
    ++impl_->it;
    return true;
  } catch (const BagFileError&) {
    throw;
  } catch (const std::exception& e) {
    throw BagFileError{e.what()};
  }
}

std::vector<Stamp> BagFileReader::times(const std::string& topic) const {
  std::vector<Stamp> out;
  try {
    rosbag::View v(impl_->bag, rosbag::TopicQuery(topic));
    for (const rosbag::MessageInstance& m : v) out.push_back(fromRos(m.getTime()));
  } catch (const std::exception& e) {
    throw BagFileError{e.what()};
  }
  return out;
}

struct BagFileWriter::Impl {
  rosbag::Bag bag;
  template <class M>
  void write(const std::string& topic, Stamp received, const M& m) {
    try {
      bag.write(topic, toRos(received), m);
    } catch (const std::exception& e) {
      throw BagFileError{e.what()};
    }
  }
};

BagFileWriter::BagFileWriter(const std::string& path, BagCompression compression)
    : impl_(std::make_unique<Impl>()) {
  try {
    impl_->bag.open(path, rosbag::bagmode::Write);
    impl_->bag.setCompression(compression == BagCompression::Lz4   ? rosbag::compression::LZ4
                              : compression == BagCompression::Bz2 ? rosbag::compression::BZ2
                                                                   : rosbag::compression::Uncompressed);
  } catch (const std::exception& e) {
    throw BagFileError{e.what()};
  }
}

BagFileWriter::~BagFileWriter() = default;

void BagFileWriter::write(const std::string& topic, Stamp received, const ImageMsg& m) {
  impl_->write(topic, received, toMessage(m));
}
void BagFileWriter::write(const std::string& topic, Stamp received, const CompressedImageMsg& m) {
  impl_->write(topic, received, toMessage(m));
}
void BagFileWriter::write(const std::string& topic, Stamp received, const CameraInfoMsg& m) {
  impl_->write(topic, received, toMessage(m));
}

void BagFileWriter::close() {
  try {
    impl_->bag.close();
  } catch (const std::exception& e) {
    throw BagFileError{e.what()};
  }
}

}  // namespace adhuc::rosio
