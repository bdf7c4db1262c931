// What a prt_context owns: the OpenCL runtime (device, queue, built program), the Embree
// device, and the last error's message.
#pragma once

#include <embree3/rtcore.h>

#include <mutex>
#include <string>

#include "cl/runtime.hpp"
#include "prt.h"

struct prt_context {
  explicit prt_context(const prt_context_desc& desc);
  ~prt_context();
  prt_context(const prt_context&) = delete;
  prt_context& operator=(const prt_context&) = delete;

  prt::cl::Runtime runtime;
  RTCDevice embree = nullptr;
  prt_device_info device_info{};
  int threads = 0;  // host threads for ray casting; 0 = all cores
  std::string last_error;
  // Set by Embree's error callback, which Embree may call from its tracing threads at once;
  // read and cleared by check_embree(). Both hold embree_error_mutex.
  std::mutex embree_error_mutex;
  std::string embree_error;
};

namespace prt {
// Throws PRT_ERROR_EMBREE with the message recorded by the device callback, if any.
void check_embree(prt_context& ctx, const char* call);
}  // namespace prt
