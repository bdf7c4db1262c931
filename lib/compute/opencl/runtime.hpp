// The OpenCL layer of the OpenCL engine (engine.hpp): device enumeration and selection
// (device.cpp), one checked path for every OpenCL call, RAII holders, and the runtime of one
// engine: context, queue and the program cache (the embedded kernels, built once, and per SH
// order specialised builds). Nothing here leaks out of lib/compute/opencl/.
#pragma once

#define CL_TARGET_OPENCL_VERSION 120
#include <CL/cl.h>

#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "prt.h"

namespace prt::cl {

// "CL_OUT_OF_RESOURCES" for -5, ...
const char* error_name(cl_int code);

// Throws prt::Error when code != CL_SUCCESS: "clEnqueueNDRangeKernel failed: CL_OUT_OF_RESOURCES
// (-5)". Allocation failures map to PRT_ERROR_OUT_OF_MEMORY, everything else to
// PRT_ERROR_DEVICE.
void check(cl_int code, const char* call);

struct DeviceRef {
  cl_platform_id platform = nullptr;
  cl_device_id device = nullptr;
  int platform_index = 0;
  int device_index = 0;
};

// Every device of every platform, in platform order. Empty when no OpenCL runtime is installed.
std::vector<DeviceRef> list_devices();

void describe(const DeviceRef& ref, prt_device_info* info);

// Picks a device by the rules of prt_context_desc::device (spec NULL or "" = default).
// `source` names where the spec came from, for the error message.
DeviceRef select_device(const std::string& spec, const std::string& source);

// A move-only owner of one OpenCL object.
template <typename T, cl_int (*Release)(T)>
class Handle {
 public:
  Handle() = default;
  explicit Handle(T h) : h_(h) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : h_(std::exchange(o.h_, nullptr)) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      h_ = std::exchange(o.h_, nullptr);
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  T get() const { return h_; }
  void reset() {
    if (h_) Release(h_);
    h_ = nullptr;
  }

 private:
  T h_ = nullptr;
};

using Context = Handle<cl_context, clReleaseContext>;
using Queue = Handle<cl_command_queue, clReleaseCommandQueue>;
using Program = Handle<cl_program, clReleaseProgram>;
using Kernel = Handle<cl_kernel, clReleaseKernel>;
using Mem = Handle<cl_mem, clReleaseMemObject>;

// Everything one engine needs from OpenCL: a context and an in-order queue on one device, and
// the program built from the embedded kernel sources. use_fp64 = false builds the program as
// for a device without cl_khr_fp64 (tests of the compensated float sums).
class Runtime {
 public:
  explicit Runtime(const DeviceRef& device, bool use_fp64 = true);

  const DeviceRef& device() const { return device_; }
  bool has_fp64() const { return has_fp64_; }
  bool is_cpu() const { return is_cpu_; }
  cl_context context() const { return context_.get(); }
  cl_command_queue queue() const { return queue_.get(); }

  // A new kernel object from the program (kernel objects hold arguments, so each use site
  // owns its own). With an SH order up to kMaxSpecialisedOrder, from a program specialised for
  // that order (built on first use, then kept).
  Kernel kernel(const char* name) const;
  Kernel kernel(const char* name, int order) const;
  static constexpr int kMaxSpecialisedOrder = 16;

  // Device buffers. `host` (may be NULL) is copied in at creation.
  Mem buffer(cl_mem_flags flags, size_t bytes, const void* host = nullptr) const;
  void write(const Mem& mem, size_t bytes, const void* src) const;  // blocking
  void read(const Mem& mem, size_t bytes, void* dst) const;
  // The buffer's first `bytes` mapped for writing (blocking), and unmapped again (then finished).
  void* map_write(const Mem& mem, size_t bytes) const;
  void unmap(const Mem& mem, void* mapped) const;
  void run(const Kernel& k, size_t global, size_t local = 0) const;
  void finish() const;

 private:
  DeviceRef device_;
  bool has_fp64_ = false;
  bool is_cpu_ = false;
  Context context_;
  Queue queue_;
  Program program_;
  mutable std::mutex mutex_;
  mutable std::map<int, Program> specialised_;

  Program build(const std::string& defines) const;
};

template <typename T>
void set_arg(const Kernel& k, cl_uint index, const T& value) {
  check(clSetKernelArg(k.get(), index, sizeof(T), &value), "clSetKernelArg");
}
inline void set_arg(const Kernel& k, cl_uint index, const Mem& mem) {
  cl_mem m = mem.get();
  check(clSetKernelArg(k.get(), index, sizeof(cl_mem), &m), "clSetKernelArg");
}

}  // namespace prt::cl
