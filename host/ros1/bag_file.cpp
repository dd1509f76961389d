// rosbag files: host/ros1/bag_file.hpp. C++17 (host/ros1/ros_messages.hpp).
#include "ros1/bag_file.hpp"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>

#include <algorithm>
#include <set>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>

#include "ros1/message_conversion.hpp"

namespace adhuc::rosio {

namespace {

// ---- the structure, checked before librosbag reads it ----------------------
// librosbag trusts a bag's lengths (a chunk claiming 4 GiB is allocated as
// such) and loads the encryption plugin a bag header names; so every record
// is walked first: each header and data length within the file, each field
// within its header, a chunk's uncompressed size bounded, the index
// position within the file, no encryptor (docs/reliability.md).

constexpr std::uint64_t kMaxChunkBytes = std::uint64_t{1} << 30;

std::uint32_t le32(const unsigned char* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

std::map<std::string, std::string> headerFields(const unsigned char* p, std::uint32_t len,
                                                const std::string& where) {
  std::map<std::string, std::string> fields;
  for (std::uint32_t at = 0; at < len;) {
    if (len - at < 4) throw BagFileError{where + ": a header field's length is cut off"};
    const std::uint32_t n = le32(p + at);
    at += 4;
    if (n > len - at) throw BagFileError{where + ": a header field of " + std::to_string(n) +
                                         " bytes runs past its header"};
    const std::string field(reinterpret_cast<const char*>(p + at), n);
    const std::size_t eq = field.find('=');
    if (eq == std::string::npos) throw BagFileError{where + ": a header field without '='"};
    fields[field.substr(0, eq)] = field.substr(eq + 1);
    at += n;
  }
  return fields;
}

std::uint64_t fieldNumber(const std::map<std::string, std::string>& f, const std::string& name,
                          std::size_t bytes, const std::string& where) {
  const auto it = f.find(name);
  if (it == f.end()) throw BagFileError{where + ": no '" + name + "' field"};
  if (it->second.size() != bytes)
    throw BagFileError{where + ": field '" + name + "' has " + std::to_string(it->second.size()) +
                       " bytes, not " + std::to_string(bytes)};
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < bytes; ++i) v |= std::uint64_t(static_cast<unsigned char>(it->second[i])) << (8 * i);
  return v;
}

// Reads n bytes at `pos` of the file; false if the file ends first.
bool readAt(std::ifstream& in, std::uint64_t pos, void* out, std::size_t n) {
  in.clear();
  in.seekg(std::streamoff(pos));
  in.read(static_cast<char*>(out), std::streamsize(n));
  return in.gcount() == std::streamsize(n);
}

constexpr std::uint32_t kMaxHeaderBytes = 16u << 20;  // a connection header holds a message definition

// What the walk saw, for the cross-checks librosbag does not make: an index
// entry's connection and offset, a chunk info's chunk, the index position.
struct Layout {
  std::set<std::uint64_t> outer, chunks;  // file offsets of top-level records, of chunks
  std::set<std::uint32_t> connections;
  std::vector<std::pair<std::uint32_t, std::string>> indexConnections;  // (id, where)
  // The chunk an index record belongs to (the last one before it).
  std::uint64_t chunkRaw = 0;
  bool chunkWalked = false;
  std::set<std::uint64_t> chunkRecords;  // offsets inside it, when uncompressed
};

void checkIndexRecord(std::ifstream& in, const std::map<std::string, std::string>& fields, std::uint64_t data,
                      std::uint32_t dlen, Layout& layout, const std::string& where) {
  if (fieldNumber(fields, "ver", 4, where) != 1) throw BagFileError{where + ": an index record of version other than 1"};
  const std::uint64_t count = fieldNumber(fields, "count", 4, where);
  if (count * 12 != dlen)
    throw BagFileError{where + ": an index of " + std::to_string(count) + " entries in " + std::to_string(dlen) + " bytes"};
  layout.indexConnections.emplace_back(std::uint32_t(fieldNumber(fields, "conn", 4, where)), where);
  std::vector<unsigned char> entries(dlen);
  if (!readAt(in, data, entries.data(), dlen)) throw BagFileError{where + ": its entries are cut off"};
  for (std::uint64_t k = 0; k < count; ++k) {
    const std::uint32_t offset = le32(entries.data() + 12 * k + 8);
    const bool ok = layout.chunkWalked ? layout.chunkRecords.count(offset) > 0 : offset < layout.chunkRaw;
    if (!ok) throw BagFileError{where + ": index entry " + std::to_string(k) + " points at byte " +
                                std::to_string(offset) + " of its chunk, where no record starts"};
  }
}

// Walks the records from `pos` to `end`; `outer`: the file's own level (the
// bag header, chunks, index records), else a chunk's inside.
void walkRecords(std::ifstream& in, std::uint64_t pos, std::uint64_t end, bool outer, Layout& layout) {
  std::vector<unsigned char> header;
  for (std::uint64_t at = pos; at < end;) {
    const std::uint64_t start = at;
    const std::string where = "record at byte " + std::to_string(at);
    unsigned char len[4];
    if (end - at < 4 || !readAt(in, at, len, 4)) throw BagFileError{where + ": its header length is cut off"};
    const std::uint32_t hlen = le32(len);
    if (hlen > end - at - 4 || hlen > kMaxHeaderBytes)
      throw BagFileError{where + ": its header of " + std::to_string(hlen) + " bytes runs past the end"};
    header.resize(hlen);
    if (!readAt(in, at + 4, header.data(), hlen)) throw BagFileError{where + ": its header is cut off"};
    const auto fields = headerFields(header.data(), hlen, where);
    at += 4 + std::uint64_t(hlen);
    if (end - at < 4 || !readAt(in, at, len, 4)) throw BagFileError{where + ": its data length is cut off"};
    const std::uint32_t dlen = le32(len);
    at += 4;
    if (dlen > end - at) throw BagFileError{where + ": its data of " + std::to_string(dlen) +
                                            " bytes runs past the end"};
    const std::uint64_t op = fieldNumber(fields, "op", 1, where);
    if (fields.count("encryptor"))
      throw BagFileError{where + ": an encrypted bag (the engine does not load encryption plugins)"};
    if (outer) layout.outer.insert(start);
    if (!outer) layout.chunkRecords.insert(start - pos);
    if (op == 0x07) layout.connections.insert(std::uint32_t(fieldNumber(fields, "conn", 4, where)));
    if (outer && op == 0x05) {  // a chunk
      layout.chunks.insert(start);
      const auto c = fields.find("compression");
      if (c == fields.end()) throw BagFileError{where + ": a chunk without 'compression'"};
      const std::uint64_t raw = fieldNumber(fields, "size", 4, where);
      layout.chunkRaw = raw;
      layout.chunkRecords.clear();
      layout.chunkWalked = c->second == "none";
      if (c->second == "none") {
        if (raw != dlen) throw BagFileError{where + ": an uncompressed chunk of " + std::to_string(dlen) +
                                            " bytes says it holds " + std::to_string(raw)};
        walkRecords(in, at, at + dlen, false, layout);
      } else if (c->second == "lz4" || c->second == "bz2") {
        if (raw > kMaxChunkBytes) throw BagFileError{where + ": a chunk of " + std::to_string(raw) +
                                                     " bytes uncompressed (at most 1 GiB)"};
      } else {
        throw BagFileError{where + ": chunk compression '" + c->second + "' (none, lz4 or bz2)"};
      }
    } else if (outer && op == 0x04) {
      checkIndexRecord(in, fields, at, dlen, layout, where);
    } else if (outer && op == 0x06) {  // chunk info
      const std::uint64_t chunk = fieldNumber(fields, "chunk_pos", 8, where);
      if (!layout.chunks.count(chunk))
        throw BagFileError{where + ": chunk info for byte " + std::to_string(chunk) + ", where no chunk starts"};
      if (fieldNumber(fields, "count", 4, where) * 8 != dlen) throw BagFileError{where + ": a chunk info of the wrong size"};
    }
    at += dlen;
  }
}

void checkStructure(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BagFileError{"cannot open it"};
  in.seekg(0, std::ios::end);
  const std::uint64_t size = std::uint64_t(in.tellg());
  static const std::string magic = "#ROSBAG V2.0\n";
  std::string head(magic.size(), '\0');
  if (size < magic.size() || !readAt(in, 0, head.data(), head.size()) || head != magic)
    throw BagFileError{"not a ROS bag of version 2.0 (no '#ROSBAG V2.0' line)"};
  Layout layout;
  walkRecords(in, magic.size(), size, true, layout);
  for (const auto& [id, where] : layout.indexConnections)
    if (!layout.connections.count(id))
      throw BagFileError{where + ": an index for connection " + std::to_string(id) + ", which the bag never defines"};
  // The bag header is the first record; its index must start a record.
  unsigned char len[4];
  if (!readAt(in, magic.size(), len, 4)) throw BagFileError{"no bag header"};
  std::vector<unsigned char> header(le32(len));
  readAt(in, magic.size() + 4, header.data(), header.size());
  const auto fields = headerFields(header.data(), std::uint32_t(header.size()), "the bag header");
  if (fieldNumber(fields, "op", 1, "the bag header") != 0x03)
    throw BagFileError{"the first record is not a bag header"};
  const std::uint64_t index = fieldNumber(fields, "index_pos", 8, "the bag header");
  if (index != 0 && !layout.outer.count(index))
    throw BagFileError{"the bag header's index position " + std::to_string(index) + " does not start a record"};
}

// ---- messages, checked before ROS deserializes them -------------------------
// ROS's deserializer resizes a vector to the length a message states before
// it checks that the bytes are there (a 100-byte Image can ask for 4 GiB), so
// every string's and vector's length is checked against the message's own
// bytes first.

struct Cursor {
  const std::uint8_t* p;
  std::size_t n, at = 0;
  const std::string& where;
  void skip(std::uint64_t bytes, const char* field) {
    if (bytes > n - at) throw BagFileError{where + ": field " + field + " runs past the message's " +
                                           std::to_string(n) + " bytes"};
    at += std::size_t(bytes);
  }
  std::uint32_t u32(const char* field) {
    skip(4, field);
    return le32(p + at - 4);
  }
  void array(std::uint64_t elementBytes, const char* field) { skip(elementBytes * u32(field), field); }
  void header() {
    skip(12, "header.seq/stamp");
    array(1, "header.frame_id");
  }
};

void checkLayout(const std::string& type, const std::vector<std::uint8_t>& raw, const std::string& where) {
  Cursor c{raw.data(), raw.size(), 0, where};
  c.header();
  if (type == kImageType) {
    c.skip(8, "height/width");
    c.array(1, "encoding");
    c.skip(5, "is_bigendian/step");
    c.array(1, "data");
  } else if (type == kCompressedImageType) {
    c.array(1, "format");
    c.array(1, "data");
  } else {  // CameraInfo
    c.skip(8, "height/width");
    c.array(1, "distortion_model");
    c.array(8, "D");
    c.skip(8 * (9 + 9 + 12) + 8 + 17, "K/R/P/binning/roi");
  }
}

template <class M>
M deserialized(const rosbag::MessageInstance& m, const std::string& where) {
  const std::string md5 = m.getMD5Sum();
  if (md5 != "*" && md5 != ros::message_traits::md5sum<M>())
    throw BagFileError{where + ": a " + m.getDataType() + " of another definition (md5sum " + md5 + ")"};
  std::vector<std::uint8_t> raw(m.size());
  ros::serialization::OStream out(raw.data(), std::uint32_t(raw.size()));
  m.write(out);
  checkLayout(m.getDataType(), raw, where);
  M msg;
  ros::serialization::IStream in(raw.data(), std::uint32_t(raw.size()));
  ros::serialization::deserialize(in, msg);
  return msg;
}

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
  checkStructure(path);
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
    const std::string where = "topic " + out.topic + " message " + std::to_string(out.index);
    if (type == kImageType)
      out.msg = fromMessage(deserialized<sensor_msgs::Image>(m, where));
    else if (type == kCompressedImageType)
      out.msg = fromMessage(deserialized<sensor_msgs::CompressedImage>(m, where));
    else if (type == kCameraInfoType)
      out.msg = fromMessage(deserialized<sensor_msgs::CameraInfo>(m, where));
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
