// bag:FILE[:key=value]... (include/adhuc/sources/rosbag.hpp), with or without ROS.
#include <cstdlib>
#include <vector>

#include "adhuc/error.hpp"
#include "adhuc/sources/rosbag.hpp"

namespace adhuc::bag {

BagSpec BagSpec::parse(const std::string& afterPrefix) {
  const std::string spec = "bag:" + afterPrefix;
  std::vector<std::string> pieces;
  for (std::size_t start = 0;;) {
    const std::size_t colon = afterPrefix.find(':', start);
    pieces.push_back(afterPrefix.substr(start, colon - start));
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  BagSpec out;
  while (pieces.size() > 1) {
    const std::string& p = pieces.back();
    const std::size_t eq = p.find('=');
    if (eq == std::string::npos) break;
    const std::string key = p.substr(0, eq), value = p.substr(eq + 1);
    if (value.empty()) throw InvalidArgument("source '" + spec + "': " + key + "= needs a value");
    if (key == "depth") {
      out.topics.depth = value;
    } else if (key == "color") {
      if (value == "none")
        out.topics.noColor = true;
      else
        out.topics.color = value;
    } else if (key == "camera_info") {
      out.topics.cameraInfo = value;
    } else if (key == "sync_ms") {
      char* end = nullptr;
      const double ms = std::strtod(value.c_str(), &end);
      if (end != value.c_str() + value.size() || !(ms >= 0 && ms <= 1000))
        throw InvalidArgument("source '" + spec + "': sync_ms needs milliseconds from 0 to 1000, got '" +
                              value + "'");
      out.topics.syncToleranceS = ms / 1000.0;
    } else {
      throw InvalidArgument("source '" + spec + "': unknown key '" + key +
                            "' (depth, color, camera_info, sync_ms)");
    }
    pieces.pop_back();
  }
  std::string file;
  for (const auto& p : pieces) file += (file.empty() ? "" : ":") + p;
  if (file.empty()) throw InvalidArgument("source '" + spec + "': no bag file named");
  out.file = file;
  return out;
}

}  // namespace adhuc::bag
