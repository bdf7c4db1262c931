#include "context/context.hpp"

#include <cstdlib>

prt_context::prt_context(const prt_context_desc& desc) {
  threads = desc.threads;
  if (desc.device && *desc.device) {
    device_spec_ = desc.device;
    device_source_ = "device";
  } else if (const char* env = std::getenv("PRT_DEVICE")) {
    device_spec_ = env;
    device_source_ = "PRT_DEVICE";
  }
  // A device that was asked for by name must exist: that is checked now. The default device
  // (none named) is looked for when the first call needs one.
  if (!device_spec_.empty()) resolve_device();
  tracer = std::make_unique<prt::trace::Device>(desc.threads);
}

void prt_context::resolve_device() {
  if (!backend_) backend_ = prt::compute::select_backend(device_spec_, device_source_);
}

const prt_device_info& prt_context::device() {
  resolve_device();
  return backend_->info();
}

prt::compute::Engine& prt_context::engine() {
  if (!engine_) {
    resolve_device();
    engine_ = backend_->make(threads);
  }
  return *engine_;
}

prt_context::~prt_context() = default;
