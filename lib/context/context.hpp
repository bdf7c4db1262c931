// What a prt_context owns: the compute engine (OpenCL device, queue, built program, or the host
// reference engine; made on first use), the ray tracer's device, the last error's message and
// the last call's warnings.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "compute/engine.hpp"
#include "core/warning.hpp"
#include "prt.h"
#include "trace/trace.hpp"

struct prt_context {
  explicit prt_context(const prt_context_desc& desc);
  ~prt_context();
  prt_context(const prt_context&) = delete;
  prt_context& operator=(const prt_context&) = delete;

  // The compute engine, made on first use: work that needs no device (closed-form unshadowed
  // transport, files, rotation) never touches OpenCL, so it runs where no device exists. Throws
  // the device error (PRT_ERROR_DEVICE naming what is missing) when there is no usable device.
  prt::compute::Engine& engine();
  // The device the context uses (resolving it on first call; no kernels are built).
  const prt_device_info& device();

  // The ray tracer's device (lib/trace), made with the context.
  std::unique_ptr<prt::trace::Device> tracer;
  // Warnings of the last call on this context (prt_context_warning): cleared as each call starts.
  std::vector<prt::Warning> warnings;
  int threads = 0;  // host threads for ray casting (and the host engine); 0 = all cores
  std::string last_error;

 private:
  void resolve_device();
  std::string device_spec_, device_source_;
  std::unique_ptr<prt::compute::Backend> backend_;
  std::unique_ptr<prt::compute::Engine> engine_;
};
