#include "trace/trace.hpp"

#include <atomic>
#include <cstring>
#include <limits>
#include <mutex>
#include <string>

#include "core/error.hpp"
#include "trace/embree.hpp"

namespace prt::trace {

struct Device::Impl {
  RTCDevice device = nullptr;
  // Set by Embree's error callback, which Embree may call from its tracing threads at once;
  // read and cleared by check(). Both hold `mutex`.
  std::mutex mutex;
  std::string error;
};

namespace {

void on_error(void* user, RTCError code, const char* message) {
  auto* d = static_cast<Device::Impl*>(user);
  std::lock_guard<std::mutex> lock(d->mutex);
  d->error = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
}

}  // namespace

Device::Device(int threads) : impl_(std::make_unique<Impl>()) {
  const std::string config = threads > 0 ? "threads=" + std::to_string(threads) : std::string();
  impl_->device = rtcNewDevice(config.c_str());
  if (!impl_->device)
    fail(PRT_ERROR_EMBREE, "rtcNewDevice failed: Embree error " + std::to_string(int(rtcGetDeviceError(nullptr))));
  rtcSetDeviceErrorFunction(impl_->device, on_error, impl_.get());
}

Device::~Device() {
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

void Device::check(const char* call) {
  const RTCError code = rtcGetDeviceError(impl_->device);
  std::string recorded;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    recorded.swap(impl_->error);
  }
  if (recorded.empty() && code == RTC_ERROR_NONE) return;
  if (recorded.empty()) recorded = "Embree error " + std::to_string(int(code));
  fail(PRT_ERROR_EMBREE, std::string(call) + " failed: " + recorded);
}

RTCDevice embree_device(const Device& device) { return device.impl().device; }

struct Stream::Impl {
  std::vector<RTCRay> rays;
  std::vector<RTCRayHit> hits;
};

Stream::Stream() : impl_(std::make_unique<Impl>()) {}
Stream::~Stream() = default;

namespace {
std::atomic<bool> g_fail_next_build{false};
}  // namespace

void fail_next_build_for_tests(bool fail) { g_fail_next_build.store(fail); }

struct Scene::Impl {
  RTCScene scene = nullptr;
  std::vector<size_t> mesh_first_triangle;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
  }
};

Scene::Scene(Device& device, const std::vector<float>& positions, const std::vector<uint32_t>& triangles,
             const std::vector<size_t>& mesh_first_triangle, const std::vector<uint32_t>& mesh_first_vertex)
    : impl_(std::make_unique<Impl>()) {
  // impl_ releases the scene (with the geometries already attached) if the build throws.
  const RTCDevice dev = device.impl().device;
  const size_t vertex_count = positions.size() / 3;
  impl_->mesh_first_triangle = mesh_first_triangle;
  impl_->scene = rtcNewScene(dev);
  device.check("rtcNewScene");
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  for (size_t m = 0; m < mesh_first_vertex.size(); ++m) {
    const size_t t0 = mesh_first_triangle[m], t1 = mesh_first_triangle[m + 1];
    // Each geometry holds its own mesh's vertices; a hit (geomID, primID) maps back to the
    // global triangle mesh_first_triangle[geomID] + primID.
    const size_t v0 = mesh_first_vertex[m];
    const size_t v1 = m + 1 < mesh_first_vertex.size() ? mesh_first_vertex[m + 1] : vertex_count;
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    device.check("rtcNewGeometry");
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), v1 - v0));
    auto* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(uint32_t), t1 - t0));
    if (!vb || !ib) {
      rtcReleaseGeometry(g);
      device.check("rtcSetNewGeometryBuffer");
      fail(PRT_ERROR_OUT_OF_MEMORY, "rtcSetNewGeometryBuffer failed");
    }
    std::memcpy(vb, positions.data() + 3 * v0, 3 * (v1 - v0) * sizeof(float));
    for (size_t i = 3 * t0; i < 3 * t1; ++i) ib[i - 3 * t0] = uint32_t(triangles[i] - v0);
    rtcCommitGeometry(g);
    rtcAttachGeometryByID(impl_->scene, g, unsigned(m));
    rtcReleaseGeometry(g);
    device.check("rtcAttachGeometry");
    if (m == 0 && g_fail_next_build.exchange(false)) fail(PRT_ERROR_EMBREE, "rtcCommitScene failed: test hook");
  }
  rtcCommitScene(impl_->scene);
  device.check("rtcCommitScene");
}

Scene::~Scene() = default;

RTCScene embree_scene(const Scene& scene) { return scene.impl().scene; }

namespace {

// Writes ray i into at(i) for i < count.
template <typename At>
void make_rays(const Origin& o, const float* x, const float* y, const float* z, const uint32_t* which,
               size_t count, At&& at) {
  const float ox = float(o.p[0] + o.offset * o.n[0]);
  const float oy = float(o.p[1] + o.offset * o.n[1]);
  const float oz = float(o.p[2] + o.offset * o.n[2]);
  for (size_t i = 0; i < count; ++i) {
    RTCRay& r = at(i);
    r = RTCRay{};
    r.org_x = ox, r.org_y = oy, r.org_z = oz;
    const uint32_t k = which ? which[i] : uint32_t(i);
    r.dir_x = x[k], r.dir_y = y[k], r.dir_z = z[k];
    r.tnear = 0.0f;
    r.tfar = std::numeric_limits<float>::infinity();
    r.mask = 0xffffffffu;
    r.flags = 0;
  }
}

RTCIntersectContext incoherent() {
  RTCIntersectContext ictx;
  rtcInitIntersectContext(&ictx);
  ictx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  return ictx;
}

}  // namespace

void Scene::occluded(const Origin& o, const float* x, const float* y, const float* z, const uint32_t* which,
                     size_t count, Stream& stream, uint8_t* blocked) const {
  if (count == 0) return;
  std::vector<RTCRay>& rays = stream.impl().rays;
  rays.resize(count);
  make_rays(o, x, y, z, which, count, [&](size_t i) -> RTCRay& { return rays[i]; });
  RTCIntersectContext ictx = incoherent();
  rtcOccluded1M(impl_->scene, &ictx, rays.data(), unsigned(count), sizeof(RTCRay));
  for (size_t i = 0; i < count; ++i) blocked[i] = rays[i].tfar < 0.0f ? 1 : 0;  // tfar = -inf on a hit
}

void Scene::closest(const Origin& o, const float* x, const float* y, const float* z, const uint32_t* which,
                    size_t count, Stream& stream, Hit* hits) const {
  if (count == 0) return;
  std::vector<RTCRayHit>& rh = stream.impl().hits;
  rh.resize(count);
  make_rays(o, x, y, z, which, count, [&](size_t i) -> RTCRay& { return rh[i].ray; });
  for (size_t i = 0; i < count; ++i) {
    rh[i].hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh[i].hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext ictx = incoherent();
  rtcIntersect1M(impl_->scene, &ictx, rh.data(), unsigned(count), sizeof(RTCRayHit));
  for (size_t i = 0; i < count; ++i) {
    const RTCHit& h = rh[i].hit;
    hits[i] = h.geomID == RTC_INVALID_GEOMETRY_ID
                  ? Hit{kMissed, 0.0f, 0.0f}
                  : Hit{uint32_t(impl_->mesh_first_triangle[h.geomID] + h.primID), h.u, h.v};
  }
}

}  // namespace prt::trace
