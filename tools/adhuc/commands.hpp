#pragma once
// Shared helpers of the adhuc program's commands.
#include <cstdint>
#include <string>
#include <vector>

#include "adhuc/device.hpp"
#include "adhuc/sources/rosbag.hpp"

namespace cv {
class Mat;
}

namespace adhuc::cli {

[[noreturn]] void usageError(const std::string& message);
// An integer from lo to hi (digits only), else a usage error naming the
// option, its range and the value: never clamped, never wrapped.
constexpr std::uint64_t kNoLimit = ~std::uint64_t{0};
constexpr std::uint64_t kMaxFrames = std::uint64_t{1} << 53;  // exact in a double and an int64
std::uint64_t parseNumber(const std::string& option, const std::string& value, std::uint64_t lo,
                          std::uint64_t hi);
double parseReal(const std::string& option, const std::string& value);  // finite
// "a,b,,c" -> {"a", "b", "", "c"}; "" -> {""}: every piece, empty ones
// included, so that the caller's parser names a missing item.
std::vector<std::string> splitList(const std::string& value);

// Before any work (tools/adhuc/arguments.cpp): a usage error (exit 64) for an
// argument that is not UTF-8, naming it; and for an output (--out, -o, --json,
// --video, --draw, ... and the last `positionalOutputs` positional arguments)
// that resolves to one of the inputs (symlinks, "..", hard links), lies inside
// an input folder, or is a folder holding an input.
void checkArgumentsAreUtf8(const std::vector<std::string>& args);
// Also before any work: a usage error for an empty output name, a picture
// name OpenCV cannot write, '-' for a folder, or two outputs on '-';
// returns whether one output is '-' (standard output), where the command's
// report then goes to standard error instead.
bool checkOutputNames(const std::string& command, const std::vector<std::string>& args,
                      std::size_t positionalOutputs = 0);
void refuseOutputsOverInputs(const std::string& command, const std::vector<std::string>& args,
                             std::size_t positionalOutputs = 0);

// A picture in the format its name's extension says (checked by
// checkOutputNames before any work; '-': PNG on standard output), written
// as writeFileAtomically writes.
void writePicture(const std::string& name, const cv::Mat& img);

// Up to maxFrames of `source` to a bag (convert, sim --bag); prints the
// summary line; returns the frames written.
std::int64_t writeBag(FrameSource& source, const std::string& out, const bag::BagWriterOptions& options,
                      std::uint64_t maxFrames);
int cmdSim(const std::vector<std::string>& args);
int cmdConvert(const std::vector<std::string>& args);
int cmdTrack(const std::vector<std::string>& args);
int cmdEvalTracking(const std::vector<std::string>& args);
int cmdTrainRejector(const std::vector<std::string>& args);
int cmdTrainBaseline(const std::vector<std::string>& args);
int cmdFeatures(const std::vector<std::string>& args, const DeviceSelection& device);
// `features ... --representation NAME --out DIR`: a feature cache (docs/cluster.md).
int cmdFeatureCache(const std::vector<std::string>& args, const DeviceSelection& device);
int cmdTrain(const std::vector<std::string>& args, const DeviceSelection& device);
int cmdEval(const std::vector<std::string>& args, const DeviceSelection& device);
int cmdCompare(const std::vector<std::string>& args, const DeviceSelection& device);
int cmdPaired(const std::vector<std::string>& args);
int cmdRun(const std::vector<std::string>& args, const DeviceSelection& device);
int cmdDemo(const std::vector<std::string>& args, const DeviceSelection& device);

}  // namespace adhuc::cli
