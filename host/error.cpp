#include "adhuc/error.hpp"

#include "adhuc/image.hpp"

namespace adhuc {

namespace {
std::string openClMessage(const std::string& call, int code, const std::string& detail) {
  std::string m = call + ": " + openClErrorName(code) + " (" + std::to_string(code) + ")";
  if (!detail.empty()) m += ": " + detail;
  return m;
}
}  // namespace

OpenClError::OpenClError(std::string call, int code, const std::string& detail)
    : Error(openClMessage(call, code, detail)), call_(std::move(call)), code_(code) {}

ProgramBuildError::ProgramBuildError(const std::string& program, const std::string& device,
                                     int code, std::string log)
    : OpenClError(
          "clBuildProgram", code,
          "program '" + program + "' failed to build for '" + device + "'; build log:\n" + log),
      log_(std::move(log)) {}

std::string Rect::toString() const {
  return "(x=" + std::to_string(x) + " y=" + std::to_string(y) + " w=" + std::to_string(width) +
         " h=" + std::to_string(height) + ")";
}

}  // namespace adhuc
