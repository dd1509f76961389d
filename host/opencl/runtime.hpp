#pragma once
// A thin, owning layer over the OpenCL C API: discovery, one context + queue
// per device, programs built from the embedded sources with the one set of
// build options and cached per context, and every failing call turned into an
// OpenClError naming the call and the error.
#include <CL/cl.h>

#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "adhuc/device.hpp"
#include "adhuc/error.hpp"

namespace adhuc::opencl {

// Fault injection, so that tests can make a device fail mid-run the ways real
// ones do (tests/test_faults.cpp). Set by setFault() or, for whole programs,
// by ADHUC_OPENCL_FAULT (read when the first Context is made):
//   "build"      every program build fails (CL_BUILD_PROGRAM_FAILURE)
//   "enqueue:N"  the N-th enqueue from now fails once (CL_OUT_OF_RESOURCES)
//   "lost:N"     the N-th and every later enqueue fail (CL_DEVICE_NOT_AVAILABLE),
//                as after a GPU reset
// Off by default; when off it costs one relaxed atomic load per enqueue.
struct Fault {
  enum class Kind { None, Build, Enqueue, Lost };
  Kind kind = Kind::None;
  long at = 0;  // 1-based enqueue count
  // Parses the forms above; InvalidArgument naming the text otherwise.
  static Fault parse(std::string_view text);
};
inline constexpr const char* kFaultVariable = "ADHUC_OPENCL_FAULT";
void setFault(const Fault& fault);  // also restarts the enqueue count
// The error an enqueue that succeeded should report instead, or CL_SUCCESS.
cl_int injectedEnqueueError() noexcept;
bool buildFaultInjected() noexcept;

// Throws OpenClError(call, err) unless err == CL_SUCCESS. Calls named
// clEnqueue* pass through the fault injection above.
inline void check(cl_int err, const char* call) {
  if (err == CL_SUCCESS && std::string_view(call).starts_with("clEnqueue"))
    err = injectedEnqueueError();
  if (err != CL_SUCCESS) throw OpenClError(call, err);
}

// Owning handle for any OpenCL object with a clRelease* function.
template <class T, cl_int (*Release)(T)>
class Handle {
 public:
  Handle() = default;
  explicit Handle(T h) : h_(h) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : h_(o.h_) { o.h_ = nullptr; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      h_ = o.h_;
      o.h_ = nullptr;
    }
    return *this;
  }
  ~Handle() { reset(); }
  void reset() {
    if (h_) Release(h_);
    h_ = nullptr;
  }
  T get() const noexcept { return h_; }
  explicit operator bool() const noexcept { return h_ != nullptr; }

 private:
  T h_ = nullptr;
};

using ContextHandle = Handle<cl_context, clReleaseContext>;
using QueueHandle = Handle<cl_command_queue, clReleaseCommandQueue>;
using ProgramHandle = Handle<cl_program, clReleaseProgram>;
using KernelHandle = Handle<cl_kernel, clReleaseKernel>;
using BufferHandle = Handle<cl_mem, clReleaseMemObject>;

struct DeviceEntry {
  cl_platform_id platform = nullptr;
  cl_device_id device = nullptr;
  OpenClDeviceInfo info;
};

// Every device of every platform, in platform order then device order. Never
// throws: problems (no ICD, no platform, a platform that fails) go to `problem`.
std::vector<DeviceEntry> enumerateDevices(std::string& problem);

// One device, its context and an in-order queue. Programs and kernels are
// built once per context and kept.
class Context {
 public:
  explicit Context(const DeviceEntry& entry);
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  const OpenClDeviceInfo& info() const noexcept { return info_; }
  cl_context context() const noexcept { return context_.get(); }
  cl_command_queue queue() const noexcept { return queue_.get(); }
  cl_device_id device() const noexcept { return device_; }
  std::size_t maxWorkGroupSize() const noexcept { return maxWorkGroupSize_; }
  // True when the device does not report correctly rounded divide/sqrt and
  // kAssumeCorrectRoundingVariable told us to accept it (build_options.hpp).
  bool roundingAssumed() const noexcept { return roundingAssumed_; }

  // The kernel `kernel` of the embedded program `program` (a kernels/*.cl stem).
  cl_kernel kernel(std::string_view program, std::string_view kernel);
  // Builds (or returns the cached) program from source; ProgramBuildError on failure.
  cl_program program(std::string_view name, std::string_view source);
  // The embedded program by name; Error if there is none.
  cl_program embeddedProgram(std::string_view name);
  std::size_t cachedProgramCount() const noexcept { return programs_.size(); }

 private:
  OpenClDeviceInfo info_;
  cl_device_id device_ = nullptr;
  ContextHandle context_;
  QueueHandle queue_;
  std::size_t maxWorkGroupSize_ = 1;
  bool roundingAssumed_ = false;
  std::map<std::string, ProgramHandle, std::less<>> programs_;
  std::map<std::string, KernelHandle, std::less<>> kernels_;  // key "program/kernel"
};

// A device buffer that grows to the largest size asked of it and is reused.
class ScratchBuffer {
 public:
  explicit ScratchBuffer(cl_mem_flags flags) : flags_(flags) {}
  cl_mem get(Context& ctx, std::size_t bytes);

 private:
  cl_mem_flags flags_;
  std::size_t capacity_ = 0;
  BufferHandle buffer_;
};

}  // namespace adhuc::opencl
