// A build without ROS (ADHUC_WITH_ROS=OFF, or Debian's ROS packages absent):
// include/adhuc/sources/rosbag.hpp's classes say so when used, naming what
// the build needs; nothing is read or written.
#include "adhuc/error.hpp"
#include "adhuc/sources/rosbag.hpp"

namespace adhuc::bag {

namespace {
[[noreturn]] void noRos(const std::string& what) {
  throw InvalidArgument(what + ": this build of the engine has no ROS support (install Debian's "
                        "librosbag-dev and configure with -DADHUC_WITH_ROS=ON; docs/ros.md)");
}
}  // namespace

bool available() noexcept { return false; }

struct BagSource::Impl {};
BagSource::BagSource(const BagSpec& spec) { noRos("source 'bag:" + spec.file.string() + "'"); }
BagSource::~BagSource() = default;
std::string BagSource::name() const { return {}; }
const CameraIntrinsics& BagSource::camera() const { noRos("bag source"); }
const BagTopics& BagSource::topics() const noexcept { std::terminate(); }
std::int64_t BagSource::unpairedFrames() const noexcept { return 0; }
std::int64_t BagSource::depthMessages() const noexcept { return 0; }
std::optional<RgbdFrame> BagSource::read() { noRos("bag source"); }

struct BagWriter::Impl {};
BagWriter::BagWriter(std::filesystem::path path, BagWriterOptions) { noRos(path.string()); }
BagWriter::~BagWriter() = default;
void BagWriter::write(const RgbdFrame&) { noRos("bag writer"); }
std::int64_t BagWriter::framesWritten() const noexcept { return 0; }
void BagWriter::finish() { noRos("bag writer"); }

}  // namespace adhuc::bag
