// adhuc convert: any source to a ROS 1 bag (docs/ros.md).
#include <chrono>
#include <iostream>

#include "adhuc/adhuc.hpp"
#include "tools/adhuc/commands.hpp"

namespace adhuc::cli {

std::int64_t writeBag(FrameSource& source, const std::string& out, const bag::BagWriterOptions& options,
                      std::uint64_t maxFrames) {
  bag::BagWriter writer(out, options);
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t n = 0;
  while (n < maxFrames) {
    auto f = source.next();
    if (!f) break;
    writer.write(*f);
    if (++n % 30 == 0) std::cerr << "\rwriting frame " << n << std::flush;
  }
  writer.finish();
  if (n >= 30) std::cerr << "\n";
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << out << ": " << n << " frames from " << source.name() << " in " << s << " s\n";
  return std::int64_t(n);
}

int cmdConvert(const std::vector<std::string>& args) {
  const char* usage =
      "usage: adhuc convert SOURCE OUT.bag [--frames N] [--depth-encoding 32FC1|16UC1] "
      "[--lz4] [--depth-topic T] [--color-topic T] [--camera-info-topic T] "
      "[--frame-id ID] [--start-stamp SECONDS]";
  std::vector<std::string> positional;
  bag::BagWriterOptions options;
  std::uint64_t frames = kMaxFrames;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) usageError("convert: " + a + " needs a value");
      return args[++i];
    };
    if (a == "--frames") {
      frames = parseNumber(a, value(), 1, kMaxFrames);
    } else if (a == "--depth-encoding") {
      const std::string v = value();
      if (v == "32FC1")
        options.depth = bag::DepthEncoding::Float32Metres;
      else if (v == "16UC1")
        options.depth = bag::DepthEncoding::Uint16Millimetres;
      else
        usageError("convert: --depth-encoding is 32FC1 (metres, exact) or 16UC1 (millimetres), got '" +
                   v + "'");
    } else if (a == "--lz4") {
      options.lz4 = true;
    } else if (a == "--depth-topic" || a == "--color-topic" || a == "--camera-info-topic") {
      const std::string v = value();
      if (v.empty() || v[0] != '/') usageError("convert: " + a + " needs a topic name from /, got '" + v + "'");
      (a == "--depth-topic" ? options.depthTopic
       : a == "--color-topic" ? options.colorTopic
                              : options.cameraInfoTopic) = v;
    } else if (a == "--frame-id") {
      options.frameId = value();
    } else if (a == "--start-stamp") {
      options.startStampNs = std::int64_t(parseNumber(a, value(), 1, 4000000000)) * 1000000000;
    } else if (a.starts_with("-") && a != "-") {
      usageError("convert: unknown option '" + a + "'\n" + usage);
    } else {
      positional.push_back(a);
    }
  }
  if (positional.size() != 2) usageError(usage);
  if (!bag::available())
    throw InvalidArgument("convert: this build of the engine has no ROS support (docs/ros.md)");
  const auto sequences = openSequences(positional[0]);
  if (sequences.size() != 1)
    throw InvalidArgument("convert: '" + positional[0] + "' holds " + std::to_string(sequences.size()) +
                          " sequences; a bag holds one (name one sequence)");
  const auto source = sequences[0].open();
  writeBag(*source, positional[1], options, frames);
  return 0;
}

}  // namespace adhuc::cli
