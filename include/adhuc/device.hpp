#pragma once
// Which backend runs: the user's choice (--device, ADHUC_DEVICE) and the
// OpenCL devices this machine has.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace adhuc {

// "cpu"        the CPU reference path
// "opencl"     the first OpenCL GPU, else OpenCL device 0
// "opencl:N"   OpenCL device N of the flat list that `adhuc devices` prints
// "auto"       OpenCL where a device exists, else the CPU reference (reported)
//
// What happens when the OpenCL device fails mid-run (a program that does not
// build, an enqueue error, a lost device): Fail (the default) throws the
// OpenClError naming the call and the error; UseCpu says so once (stderr, or
// makeBackend's callback) and goes on with the CPU reference, which gives the
// same results (--on-device-error cpu, ADHUC_ON_DEVICE_ERROR=cpu).
enum class DeviceErrorPolicy { Fail, UseCpu };

struct DeviceSelection {
  enum class Kind { Auto, Cpu, OpenCl };
  Kind kind = Kind::Auto;
  std::optional<int> index;  // only with Kind::OpenCl
  DeviceErrorPolicy onDeviceError = DeviceErrorPolicy::Fail;

  static constexpr const char* kOnDeviceErrorVariable = "ADHUC_ON_DEVICE_ERROR";
  // "fail" or "cpu"; InvalidArgument naming the text otherwise.
  static DeviceErrorPolicy parsePolicy(std::string_view text);

  static constexpr const char* kEnvironmentVariable = "ADHUC_DEVICE";

  // Throws InvalidArgument naming the text and the accepted forms.
  static DeviceSelection parse(std::string_view text);
  // ADHUC_DEVICE if set (and valid), else Auto.
  static DeviceSelection fromEnvironment();
  std::string toString() const;
  bool operator==(const DeviceSelection&) const = default;
};

struct OpenClDeviceInfo {
  int index = 0;  // position in the flat list, across platforms
  std::string platform;
  std::string platformVersion;
  std::string name;
  std::string version;
  std::string driverVersion;
  std::string type;  // "CPU", "GPU", "accelerator", ...
  unsigned computeUnits = 0;
  unsigned long long globalMemoryBytes = 0;

  std::string label() const;  // "Portable Computing Language / pthread-..."
};

struct DeviceListing {
  std::vector<OpenClDeviceInfo> devices;
  // Why the list is empty or incomplete ("no OpenCL platform (clGetPlatformIDs:
  // CL_PLATFORM_NOT_FOUND_KHR (-1001))", "built without OpenCL"); empty if none.
  std::string problem;
};

// Never throws: a machine without OpenCL gets an empty list and a reason.
DeviceListing listOpenClDevices();

}  // namespace adhuc
