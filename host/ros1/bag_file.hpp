#pragma once
// A rosbag file through Debian's librosbag_storage (C++17; ros_messages.hpp
// says why). Only the message types the engine uses are read or written.
#include <cstdint>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "ros1/ros_messages.hpp"

namespace adhuc::rosio {

struct TopicInfo {
  std::string topic, dataType;
  std::uint64_t messages = 0;
};

struct BagMessage {
  std::string topic;
  std::int64_t index = 0;  // position among the topic's messages, from 0
  Stamp received;          // the time the recorder stored with it
  std::variant<ImageMsg, CompressedImageMsg, CameraInfoMsg> msg;
};

// Failures carry the library's own message (a truncated or unindexed bag, a
// message that does not deserialize); the caller adds the file's name.
struct BagFileError {
  std::string message;
};

class BagFileReader {
 public:
  explicit BagFileReader(const std::string& path);  // throws BagFileError
  ~BagFileReader();
  BagFileReader(BagFileReader&&) noexcept;
  std::vector<TopicInfo> topics() const;
  // Reads `topics` (of the three types above) in recorded order.
  void select(const std::vector<std::string>& topics);
  // The next selected message; false at the end. Throws BagFileError.
  bool next(BagMessage& out);
  // The recorded times of a topic's messages, without reading them.
  std::vector<Stamp> times(const std::string& topic) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

enum class BagCompression { None, Lz4, Bz2 };

class BagFileWriter {
 public:
  // Creates (or truncates) `path`. Throws BagFileError.
  BagFileWriter(const std::string& path, BagCompression compression);
  ~BagFileWriter();
  void write(const std::string& topic, Stamp received, const ImageMsg& m);
  void write(const std::string& topic, Stamp received, const CompressedImageMsg& m);
  void write(const std::string& topic, Stamp received, const CameraInfoMsg& m);
  // Writes the index; a bag not closed has none (rosbag reindex mends it).
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace adhuc::rosio
