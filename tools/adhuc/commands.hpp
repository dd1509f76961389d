#pragma once
// Shared helpers of the adhuc program's commands.
#include <cstdint>
#include <string>
#include <vector>

#include "adhuc/device.hpp"

namespace adhuc::cli {

[[noreturn]] void usageError(const std::string& message);
std::uint64_t parseNumber(const std::string& option, const std::string& value);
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
void refuseOutputsOverInputs(const std::string& command, const std::vector<std::string>& args,
                             std::size_t positionalOutputs = 0);

int cmdSim(const std::vector<std::string>& args);
int cmdTrack(const std::vector<std::string>& args);
int cmdEvalTracking(const std::vector<std::string>& args);
int cmdTrainRejector(const std::vector<std::string>& args);
int cmdTrainBaseline(const std::vector<std::string>& args);
int cmdFeatures(const std::vector<std::string>& args, const DeviceSelection& device);
int cmdTrain(const std::vector<std::string>& args, const DeviceSelection& device);
int cmdEval(const std::vector<std::string>& args, const DeviceSelection& device);
int cmdCompare(const std::vector<std::string>& args, const DeviceSelection& device);
int cmdPaired(const std::vector<std::string>& args);
int cmdRun(const std::vector<std::string>& args, const DeviceSelection& device);
int cmdDemo(const std::vector<std::string>& args, const DeviceSelection& device);

}  // namespace adhuc::cli
