// What a prt_context owns: the OpenCL runtime (device, queue, built program; made on first
// use), the Embree device, the last error's message and the last call's warnings.
#pragma once

#include <embree3/rtcore.h>

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "cl/runtime.hpp"
#include "prt.h"

struct prt_context {
  explicit prt_context(const prt_context_desc& desc);
  ~prt_context();
  prt_context(const prt_context&) = delete;
  prt_context& operator=(const prt_context&) = delete;

  // The OpenCL runtime, made on first use: work that needs no device (closed-form unshadowed
  // transport, files, rotation) never touches OpenCL, so it runs where no device exists. Throws
  // the device error (PRT_ERROR_DEVICE naming what is missing) when there is no usable device.
  prt::cl::Runtime& runtime();
  // The device the context uses (resolving it on first call; no kernels are built).
  const prt_device_info& device();

  RTCDevice embree = nullptr;
  // Warnings of the last call on this context (prt_context_warning): cleared as each call starts.
  std::vector<std::string> warnings;
  int threads = 0;  // host threads for ray casting; 0 = all cores
  std::string last_error;
  // Set by Embree's error callback, which Embree may call from its tracing threads at once;
  // read and cleared by check_embree(). Both hold embree_error_mutex.
  std::mutex embree_error_mutex;
  std::string embree_error;

 private:
  void resolve_device();
  std::string device_spec_, device_source_;
  bool resolved_ = false;
  prt::cl::DeviceRef device_ref_;
  prt_device_info device_info_{};
  std::unique_ptr<prt::cl::Runtime> runtime_;
};

namespace prt {
// Throws PRT_ERROR_EMBREE with the message recorded by the device callback, if any.
void check_embree(prt_context& ctx, const char* call);
}  // namespace prt
