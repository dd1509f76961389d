#pragma once
// Every failure the library reports is an adhuc::Error (or a subclass), whose
// message names what was wrong: the argument or field, the OpenCL call and
// error, the device asked for.
#include <stdexcept>
#include <string>

namespace adhuc {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A caller passed a value outside the operation's contract. The message names
// the field, e.g. "spatial filter: region (x=3 y=0 w=9 h=2) leaves the 8x8 frame".
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

// The device the user asked for does not exist; the message lists those that do.
class DeviceNotFound : public Error {
 public:
  using Error::Error;
};

// An OpenCL call failed. what() reads "clBuildProgram: CL_BUILD_PROGRAM_FAILURE (-11) ...".
class OpenClError : public Error {
 public:
  OpenClError(std::string call, int code, const std::string& detail = {});
  const std::string& call() const noexcept { return call_; }
  int code() const noexcept { return code_; }

 private:
  std::string call_;
  int code_;
};

// A program failed to build; buildLog() is the compiler's own log (also in what()).
class ProgramBuildError : public OpenClError {
 public:
  ProgramBuildError(const std::string& program, const std::string& device, int code,
                    std::string log);
  const std::string& buildLog() const noexcept { return log_; }

 private:
  std::string log_;
};

// The name of an OpenCL error code ("CL_INVALID_VALUE"), or "unknown OpenCL error".
const char* openClErrorName(int code) noexcept;

}  // namespace adhuc
