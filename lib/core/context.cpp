#include "core/context.hpp"

#include <cstdlib>

#include "core/error.hpp"

namespace {

void on_embree_error(void* user, RTCError code, const char* message) {
  auto* ctx = static_cast<prt_context*>(user);
  std::lock_guard<std::mutex> lock(ctx->embree_error_mutex);
  ctx->embree_error = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
}

}  // namespace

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
  const std::string config =
      desc.threads > 0 ? "threads=" + std::to_string(desc.threads) : std::string();
  embree = rtcNewDevice(config.c_str());
  if (!embree)
    prt::fail(PRT_ERROR_EMBREE, "rtcNewDevice failed: Embree error " +
                                    std::to_string(int(rtcGetDeviceError(nullptr))));
  rtcSetDeviceErrorFunction(embree, on_embree_error, this);
}

void prt_context::resolve_device() {
  if (resolved_) return;
  device_ref_ = prt::cl::select_device(device_spec_, device_source_);
  device_info_ = prt_device_info{};
  device_info_.size = sizeof device_info_;
  prt::cl::describe(device_ref_, &device_info_);
  resolved_ = true;
}

const prt_device_info& prt_context::device() {
  resolve_device();
  return device_info_;
}

prt::cl::Runtime& prt_context::runtime() {
  if (!runtime_) {
    resolve_device();
    runtime_ = std::make_unique<prt::cl::Runtime>(device_ref_);
  }
  return *runtime_;
}

prt_context::~prt_context() {
  if (embree) rtcReleaseDevice(embree);
}

namespace prt {
void check_embree(prt_context& ctx, const char* call) {
  const RTCError code = rtcGetDeviceError(ctx.embree);
  std::string recorded;
  {
    std::lock_guard<std::mutex> lock(ctx.embree_error_mutex);
    recorded.swap(ctx.embree_error);
  }
  if (recorded.empty() && code == RTC_ERROR_NONE) return;
  if (recorded.empty()) recorded = "Embree error " + std::to_string(int(code));
  fail(PRT_ERROR_EMBREE, std::string(call) + " failed: " + recorded);
}
}  // namespace prt
