#include "opencl/runtime.hpp"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <string_view>

#include "opencl/build_options.hpp"
#include "opencl/embedded_kernels.hpp"

namespace adhuc::opencl {

namespace {

std::string platformString(cl_platform_id p, cl_platform_info what) {
  std::size_t n = 0;
  check(clGetPlatformInfo(p, what, 0, nullptr, &n), "clGetPlatformInfo");
  std::string s(n, '\0');
  check(clGetPlatformInfo(p, what, n, s.data(), nullptr), "clGetPlatformInfo");
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

std::string deviceString(cl_device_id d, cl_device_info what) {
  std::size_t n = 0;
  check(clGetDeviceInfo(d, what, 0, nullptr, &n), "clGetDeviceInfo");
  std::string s(n, '\0');
  check(clGetDeviceInfo(d, what, n, s.data(), nullptr), "clGetDeviceInfo");
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

template <class T>
T deviceValue(cl_device_id d, cl_device_info what) {
  T v{};
  check(clGetDeviceInfo(d, what, sizeof v, &v, nullptr), "clGetDeviceInfo");
  return v;
}

std::string typeName(cl_device_type t) {
  if (t & CL_DEVICE_TYPE_GPU) return "GPU";
  if (t & CL_DEVICE_TYPE_CPU) return "CPU";
  if (t & CL_DEVICE_TYPE_ACCELERATOR) return "accelerator";
  return "other";
}

std::string programBuildLog(cl_program program, cl_device_id device) {
  std::size_t n = 0;
  if (clGetProgramBuildInfo(program, device, CL_PROGRAM_BUILD_LOG, 0, nullptr, &n) != CL_SUCCESS)
    return "(no build log available)";
  std::string log(n, '\0');
  if (clGetProgramBuildInfo(program, device, CL_PROGRAM_BUILD_LOG, n, log.data(), nullptr) !=
      CL_SUCCESS)
    return "(no build log available)";
  while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
  return log.empty() ? "(empty build log)" : log;
}

}  // namespace

std::vector<DeviceEntry> enumerateDevices(std::string& problem) {
  std::vector<DeviceEntry> out;
  problem.clear();
  cl_uint nplat = 0;
  cl_int err = clGetPlatformIDs(0, nullptr, &nplat);
  if (err != CL_SUCCESS || nplat == 0) {
    problem = "no OpenCL platform";
    if (err != CL_SUCCESS)
      problem += std::string(" (clGetPlatformIDs: ") + openClErrorName(err) + ")";
    problem += "; is an ICD installed in /etc/OpenCL/vendors (e.g. Debian's pocl-opencl-icd)?";
    return out;
  }
  std::vector<cl_platform_id> platforms(nplat);
  check(clGetPlatformIDs(nplat, platforms.data(), nullptr), "clGetPlatformIDs");
  for (cl_platform_id p : platforms) {
    try {
      const std::string pname = platformString(p, CL_PLATFORM_NAME);
      const std::string pver = platformString(p, CL_PLATFORM_VERSION);
      cl_uint ndev = 0;
      err = clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, 0, nullptr, &ndev);
      if (err == CL_DEVICE_NOT_FOUND || ndev == 0) continue;
      check(err, "clGetDeviceIDs");
      std::vector<cl_device_id> devices(ndev);
      check(clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, ndev, devices.data(), nullptr), "clGetDeviceIDs");
      for (cl_device_id d : devices) {
        DeviceEntry e;
        e.platform = p;
        e.device = d;
        e.info.index = int(out.size());
        e.info.platform = pname;
        e.info.platformVersion = pver;
        e.info.name = deviceString(d, CL_DEVICE_NAME);
        e.info.version = deviceString(d, CL_DEVICE_VERSION);
        e.info.driverVersion = deviceString(d, CL_DRIVER_VERSION);
        e.info.type = typeName(deviceValue<cl_device_type>(d, CL_DEVICE_TYPE));
        e.info.computeUnits = deviceValue<cl_uint>(d, CL_DEVICE_MAX_COMPUTE_UNITS);
        e.info.globalMemoryBytes = deviceValue<cl_ulong>(d, CL_DEVICE_GLOBAL_MEM_SIZE);
        out.push_back(std::move(e));
      }
    } catch (const OpenClError& e) {
      if (!problem.empty()) problem += "; ";
      problem += std::string("a platform could not be queried: ") + e.what();
    }
  }
  if (out.empty() && problem.empty()) problem = "OpenCL platforms exist but report no device";
  return out;
}

namespace {
std::atomic<int> faultKind{0};
std::atomic<long> faultAt{0}, enqueues{0};
}  // namespace

Fault Fault::parse(std::string_view text) {
  Fault f;
  auto count = [&](std::string_view digits) {
    long n = 0;
    if (digits.empty() || digits.size() > 9) n = -1;
    for (char c : digits) n = c >= '0' && c <= '9' && n >= 0 ? n * 10 + (c - '0') : -1;
    if (n < 1)
      throw InvalidArgument(std::string(kFaultVariable) + "='" + std::string(text) +
                            "': expected build, enqueue:N or lost:N with N >= 1");
    return n;
  };
  if (text == "build")
    f.kind = Kind::Build;
  else if (text.starts_with("enqueue:"))
    f.kind = Kind::Enqueue, f.at = count(text.substr(8));
  else if (text.starts_with("lost:"))
    f.kind = Kind::Lost, f.at = count(text.substr(5));
  else if (!text.empty() && text != "none")
    count("");  // throws with the accepted forms
  return f;
}

void setFault(const Fault& fault) {
  enqueues = 0;
  faultAt = fault.at;
  faultKind = int(fault.kind);
}

cl_int injectedEnqueueError() noexcept {
  const auto kind = Fault::Kind(faultKind.load(std::memory_order_relaxed));
  if (kind != Fault::Kind::Enqueue && kind != Fault::Kind::Lost) return CL_SUCCESS;
  const long n = ++enqueues;
  if (kind == Fault::Kind::Enqueue) return n == faultAt ? CL_OUT_OF_RESOURCES : CL_SUCCESS;
  return n >= faultAt ? CL_DEVICE_NOT_AVAILABLE : CL_SUCCESS;
}

bool buildFaultInjected() noexcept { return Fault::Kind(faultKind.load()) == Fault::Kind::Build; }

Context::Context(const DeviceEntry& entry) : info_(entry.info), device_(entry.device) {
  static const bool fromEnvironment = [] {
    if (const char* v = std::getenv(kFaultVariable)) setFault(Fault::parse(v));
    return true;
  }();
  (void)fromEnvironment;
  const auto fp = deviceValue<cl_device_fp_config>(device_, CL_DEVICE_SINGLE_FP_CONFIG);
  const char* assume = std::getenv(kAssumeCorrectRoundingVariable);
  roundingAssumed_ =
      !(fp & CL_FP_CORRECTLY_ROUNDED_DIVIDE_SQRT) && assume && std::string_view(assume) == "1";
  if (!(fp & CL_FP_CORRECTLY_ROUNDED_DIVIDE_SQRT) && !roundingAssumed_)
    throw Error("OpenCL device " + std::to_string(info_.index) + " (" + info_.label() +
                ") cannot round fp32 divide and sqrt correctly "
                "(CL_FP_CORRECTLY_ROUNDED_DIVIDE_SQRT), which bit-exact results need; "
                "use another device or --device cpu");
  cl_int err = CL_SUCCESS;
  const cl_context_properties props[] = {
      CL_CONTEXT_PLATFORM, reinterpret_cast<cl_context_properties>(entry.platform), 0};
  context_ = ContextHandle(clCreateContext(props, 1, &device_, nullptr, nullptr, &err));
  check(err, "clCreateContext");
  // clCreateCommandQueue is deprecated in 2.0 but is what 1.2 devices have.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
  queue_ = QueueHandle(clCreateCommandQueue(context_.get(), device_, 0, &err));
#pragma GCC diagnostic pop
  check(err, "clCreateCommandQueue");
  maxWorkGroupSize_ = deviceValue<std::size_t>(device_, CL_DEVICE_MAX_WORK_GROUP_SIZE);
}

cl_program Context::program(std::string_view name, std::string_view source) {
  if (auto it = programs_.find(name); it != programs_.end()) return it->second.get();
  const char* text = source.data();
  const std::size_t length = source.size();
  cl_int err = CL_SUCCESS;
  ProgramHandle prog(clCreateProgramWithSource(context_.get(), 1, &text, &length, &err));
  check(err, "clCreateProgramWithSource");
  if (buildFaultInjected())
    throw ProgramBuildError(std::string(name), info_.label(), CL_BUILD_PROGRAM_FAILURE,
                            std::string("(injected by ") + kFaultVariable + "=build)");
  err = clBuildProgram(prog.get(), 1, &device_, kProgramBuildOptions, nullptr, nullptr);
  if (err != CL_SUCCESS)
    throw ProgramBuildError(std::string(name), info_.label(), err,
                            programBuildLog(prog.get(), device_));
  cl_program raw = prog.get();
  programs_.emplace(std::string(name), std::move(prog));
  return raw;
}

cl_program Context::embeddedProgram(std::string_view name) {
  for (const auto& src : embeddedKernelSources())
    if (src.name == name) return program(name, src.source);
  throw Error("no embedded OpenCL program named '" + std::string(name) + "'");
}

cl_kernel Context::kernel(std::string_view programName, std::string_view kernelName) {
  std::string key = std::string(programName) + "/" + std::string(kernelName);
  if (auto it = kernels_.find(key); it != kernels_.end()) return it->second.get();
  cl_program prog = embeddedProgram(programName);
  cl_int err = CL_SUCCESS;
  const std::string kname(kernelName);
  KernelHandle k(clCreateKernel(prog, kname.c_str(), &err));
  if (err != CL_SUCCESS)
    throw OpenClError("clCreateKernel", err,
                      "kernel '" + kname + "' of program '" + std::string(programName) + "'");
  cl_kernel raw = k.get();
  kernels_.emplace(std::move(key), std::move(k));
  return raw;
}

cl_mem ScratchBuffer::get(Context& ctx, std::size_t bytes) {
  bytes = std::max<std::size_t>(bytes, 64);
  if (bytes > capacity_) {
    buffer_.reset();
    cl_int err = CL_SUCCESS;
    buffer_ = BufferHandle(clCreateBuffer(ctx.context(), flags_, bytes, nullptr, &err));
    check(err, "clCreateBuffer");
    capacity_ = bytes;
  }
  return buffer_.get();
}

}  // namespace adhuc::opencl
