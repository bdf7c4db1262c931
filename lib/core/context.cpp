#include "core/context.hpp"

#include <cstdlib>

#include "core/error.hpp"

namespace {

prt::cl::DeviceRef pick_device(const prt_context_desc& desc) {
  if (desc.device && *desc.device) return prt::cl::select_device(desc.device, "device");
  const char* env = std::getenv("PRT_DEVICE");
  return prt::cl::select_device(env ? env : "", "PRT_DEVICE");
}

void on_embree_error(void* user, RTCError code, const char* message) {
  auto* ctx = static_cast<prt_context*>(user);
  std::lock_guard<std::mutex> lock(ctx->embree_error_mutex);
  ctx->embree_error = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
}

}  // namespace

prt_context::prt_context(const prt_context_desc& desc) : runtime(pick_device(desc)) {
  device_info.size = sizeof device_info;
  threads = desc.threads;
  prt::cl::describe(runtime.device(), &device_info);
  const std::string config =
      desc.threads > 0 ? "threads=" + std::to_string(desc.threads) : std::string();
  embree = rtcNewDevice(config.c_str());
  if (!embree)
    prt::fail(PRT_ERROR_EMBREE, "rtcNewDevice failed: Embree error " +
                                    std::to_string(int(rtcGetDeviceError(nullptr))));
  rtcSetDeviceErrorFunction(embree, on_embree_error, this);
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
