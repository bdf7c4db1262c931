#include "trace/trace.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <mutex>
#include <string>

#include "core/error.hpp"
#include "trace/embree.hpp"
#include "trace/origin.hpp"
#include "trace/scene_impl.hpp"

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

// PRT_EMBREE_ISA (tests only): the Embree ISA to force, as rtcNewDevice's "isa=" config; empty
// or unset lets Embree pick the best the CPU has. An ISA this CPU lacks is refused here, since
// Embree would either fall back silently or execute instructions the CPU does not have.
std::string forced_isa() {
  const char* env = std::getenv("PRT_EMBREE_ISA");
  if (!env || !*env) return {};
  const std::string isa = env;
  bool supported = false;
  __builtin_cpu_init();
  if (isa == "sse4.2")
    supported = __builtin_cpu_supports("sse4.2");
  else if (isa == "avx2")
    supported = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  else if (isa == "avx512")  // Embree's avx512 is Skylake-X's set
    supported = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
                __builtin_cpu_supports("avx512cd");
  else
    fail(PRT_ERROR_INVALID_ARGUMENT, "PRT_EMBREE_ISA: '" + isa + "' is not sse4.2, avx2 or avx512");
  if (!supported) fail(PRT_ERROR_UNSUPPORTED, "PRT_EMBREE_ISA: this CPU has no " + isa);
  return isa;
}

}  // namespace

std::string forced_embree_isa() { return forced_isa(); }

Device::Device(int threads) : impl_(std::make_unique<Impl>()) {
  std::string config = threads > 0 ? "threads=" + std::to_string(threads) : std::string();
  if (const std::string isa = forced_isa(); !isa.empty()) config += (config.empty() ? "isa=" : ",isa=") + isa;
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
  OnFaces on;  // faces_at's
};

Stream::Stream() : impl_(std::make_unique<Impl>()) {}
Stream::~Stream() = default;

namespace {
std::atomic<bool> g_fail_next_build{false};
}  // namespace

void fail_next_build_for_tests(bool fail) { g_fail_next_build.store(fail); }


Scene::Scene(Device& device, const std::vector<float>& positions, const std::vector<uint32_t>& triangles,
             const std::vector<size_t>& mesh_first_triangle, const std::vector<uint32_t>& mesh_first_vertex)
    : impl_(std::make_unique<Impl>()) {
  // impl_ releases the scene (with the geometries already attached) if the build throws.
  const RTCDevice dev = device.impl().device;
  const size_t vertex_count = positions.size() / 3;
  impl_->mesh_first_triangle = mesh_first_triangle;
  impl_->mesh_first_vertex = mesh_first_vertex;
  impl_->vertex_end = vertex_count;
  // The snapping distance: ~170 float spacings of the scene's largest coordinate or size, far
  // above the last-bit disagreements of Embree's ISAs and far below any feature of a mesh.
  double extent = 0;
  for (float c : positions) extent = std::max(extent, std::abs(double(c)));
  impl_->snap = 1e-5 * extent;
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
    impl_->vertices.push_back(vb);
    impl_->indices.push_back(ib);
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

void Scene::Impl::build_adjacency() {
  const size_t geometries = vertices.size();
  size_t vertex_total = 0;
  std::vector<size_t> counts(geometries);
  for (size_t g = 0; g < geometries; ++g) {
    // A geometry's vertices run to the next one's first (or to the end, see the constructor).
    const size_t end = g + 1 < geometries ? mesh_first_vertex[g + 1] : vertex_end;
    counts[g] = end - mesh_first_vertex[g];
    vertex_total = std::max(vertex_total, end);
  }
  // Vertices sorted by position (by value: -0 and +0 are one point), one id per distinct one.
  std::vector<uint32_t> order;
  std::vector<const float*> at(vertex_total, nullptr);
  for (size_t g = 0; g < geometries; ++g)
    for (size_t i = 0; i < counts[g]; ++i) at[mesh_first_vertex[g] + i] = vertices[g] + 3 * i;
  for (uint32_t v = 0; v < vertex_total; ++v)
    if (at[v]) order.push_back(v);
  auto less = [&](uint32_t a, uint32_t b) {
    const float *p = at[a], *q = at[b];
    if (p[0] != q[0]) return p[0] < q[0];
    if (p[1] != q[1]) return p[1] < q[1];
    if (p[2] != q[2]) return p[2] < q[2];
    return a < b;
  };
  std::sort(order.begin(), order.end(), less);
  position.assign(vertex_total, 0);
  uint32_t ids = 0;
  for (size_t i = 0; i < order.size(); ++i) {
    const float *p = at[order[i]], *q = i ? at[order[i - 1]] : nullptr;
    if (i && !(p[0] == q[0] && p[1] == q[1] && p[2] == q[2])) ++ids;
    position[order[i]] = ids;
  }
  const uint32_t id_count = order.empty() ? 0 : ids + 1;
  // Triangles per position, ascending (a counting sort over the triangles in order).
  const uint32_t triangle_count = uint32_t(mesh_first_triangle.back());
  incident_first.assign(size_t(id_count) + 1, 0);
  uint32_t v[3];
  const float* p[3];
  for (uint32_t t = 0; t < triangle_count; ++t) {
    corners(t, v, p);
    for (int k = 0; k < 3; ++k) ++incident_first[position[v[k]] + 1];
  }
  for (size_t i = 0; i < id_count; ++i) incident_first[i + 1] += incident_first[i];
  incident.assign(incident_first.back(), 0);
  std::vector<uint32_t> fill(incident_first.begin(), incident_first.end() - 1);
  for (uint32_t t = 0; t < triangle_count; ++t) {
    corners(t, v, p);
    for (int k = 0; k < 3; ++k) incident[fill[position[v[k]]]++] = t;
  }
}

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

// The barycentrics (u, v) of the point where the ray org + t dir meets the plane of triangle
// (p0, p1, p2), P = (1-u-v) p0 + u p1 + v p2, unclamped. Embree's own u, v come from its
// ISA-specific intersector (SSE, AVX2, AVX-512 round differently in the last bits); these come
// from the float inputs alone, in double (Moller-Trumbore), with no fused multiply-add
// (trace.cpp is built with -ffp-contract=off), so every x86-64 CPU gets the same bits.
void plane_barycentrics(const RTCRay& r, const float* const p[3], double& u, double& v) {
  const float *p0 = p[0], *p1 = p[1], *p2 = p[2];
  const double e1[3] = {double(p1[0]) - p0[0], double(p1[1]) - p0[1], double(p1[2]) - p0[2]};
  const double e2[3] = {double(p2[0]) - p0[0], double(p2[1]) - p0[1], double(p2[2]) - p0[2]};
  const double d[3] = {r.dir_x, r.dir_y, r.dir_z};
  const double s[3] = {double(r.org_x) - p0[0], double(r.org_y) - p0[1], double(r.org_z) - p0[2]};
  const double pv[3] = {d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2], d[0] * e2[1] - d[1] * e2[0]};
  const double det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
  const double qv[3] = {s[1] * e1[2] - s[2] * e1[1], s[2] * e1[0] - s[0] * e1[2], s[0] * e1[1] - s[1] * e1[0]};
  u = v = 1.0 / 3.0;  // a ray in the triangle's plane (det 0): its centre
  if (det != 0.0 && std::isfinite(det)) {
    const double uu = (s[0] * pv[0] + s[1] * pv[1] + s[2] * pv[2]) / det;
    const double vv = (d[0] * qv[0] + d[1] * qv[1] + d[2] * qv[2]) / det;
    if (std::isfinite(uu) && std::isfinite(vv)) u = uu, v = vv;
  }
}

double dist2(const double a[3], const float* b) {
  const double x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
  return x * x + y * y + z * z;
}

// The parameter s in [0, 1] of the point of segment a->b nearest to the ray's line: where a
// ray crosses an edge, the same number whichever of the edge's triangles Embree reported.
double edge_parameter(const RTCRay& r, const float* a, const float* b) {
  const double d[3] = {r.dir_x, r.dir_y, r.dir_z};
  const double e[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
  const double w[3] = {double(r.org_x) - a[0], double(r.org_y) - a[1], double(r.org_z) - a[2]};
  const double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2], de = d[0] * e[0] + d[1] * e[1] + d[2] * e[2];
  const double ee = e[0] * e[0] + e[1] * e[1] + e[2] * e[2], dw = d[0] * w[0] + d[1] * w[1] + d[2] * w[2];
  const double ew = e[0] * w[0] + e[1] * w[1] + e[2] * w[2];
  const double denom = dd * ee - de * de;
  double s = 0.5;
  if (denom > 1e-12 * dd * ee)
    s = (dd * ew - de * dw) / denom;
  else if (ee > 0)  // the ray runs along the edge: the point nearest its origin
    s = ew / ee;
  if (!(s > 0.0)) s = 0.0;  // NaN too
  return s < 1.0 ? s : 1.0;
}

// The hit at barycentrics (u, v) of `triangle` (corners gv, positions p) as prt's Hit: snapped to
// the canonical triangle of a vertex or an edge it is within `snap` of (Scene::resolve), the
// edge's weights from edge_parameter(a, b), else (u, v) clamped into the triangle.
template <typename EdgeParameter>
void snap_hit(Scene::Impl& im, uint32_t triangle, const uint32_t gv[3], const float* const p[3], double u, double v,
              EdgeParameter&& edge_parameter, Hit& out) {
  if (im.snap > 0) {
    std::call_once(im.adjacency_once, [&im] { im.build_adjacency(); });
    double x[3];
    for (int a = 0; a < 3; ++a) x[a] = (1.0 - u - v) * p[0][a] + u * p[1][a] + v * p[2][a];
    const double limit = im.snap * im.snap;
    int vertex = -1;
    double best = limit;
    for (int k = 0; k < 3; ++k)
      if (const double d2 = dist2(x, p[k]); d2 <= best) vertex = k, best = d2;
    if (vertex >= 0) {
      const uint32_t pid = im.position[gv[vertex]];
      const uint32_t c = im.incident[im.incident_first[pid]];
      uint32_t cv[3];
      const float* cp[3];
      im.corners(c, cv, cp);
      out.triangle = c;
      out.u = im.position[cv[1]] == pid ? 1.0f : 0.0f;
      out.v = im.position[cv[2]] == pid ? 1.0f : 0.0f;
      return;
    }
    int edge = -1;
    best = limit;
    for (int k = 0; k < 3; ++k) {
      const float *a = p[k], *b = p[(k + 1) % 3];
      const double e[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
      const double ee = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
      double t = ee > 0 ? ((x[0] - a[0]) * e[0] + (x[1] - a[1]) * e[1] + (x[2] - a[2]) * e[2]) / ee : 0.0;
      t = t < 0 ? 0 : (t > 1 ? 1 : t);
      const double q[3] = {a[0] + t * e[0], a[1] + t * e[1], a[2] + t * e[2]};
      const double d2 = (x[0] - q[0]) * (x[0] - q[0]) + (x[1] - q[1]) * (x[1] - q[1]) + (x[2] - q[2]) * (x[2] - q[2]);
      if (d2 <= best) edge = k, best = d2;
    }
    if (edge >= 0) {
      int ka = edge, kb = (edge + 1) % 3;
      uint32_t pa = im.position[gv[ka]], pb = im.position[gv[kb]];
      if (pb < pa) std::swap(pa, pb), std::swap(ka, kb);
      // The lowest triangle touching both positions (both lists ascend; the reported one is
      // in both, so the walk ends).
      const uint32_t *i = &im.incident[im.incident_first[pa]], *ie = &im.incident[im.incident_first[pa + 1]];
      const uint32_t *j = &im.incident[im.incident_first[pb]], *je = &im.incident[im.incident_first[pb + 1]];
      uint32_t c = triangle;
      while (i < ie && j < je) {
        if (*i == *j) {
          c = *i;
          break;
        }
        if (*i < *j) ++i; else ++j;
      }
      const double s = edge_parameter(p[ka], p[kb]);
      uint32_t cv[3];
      const float* cp[3];
      im.corners(c, cv, cp);
      double w[3] = {0, 0, 0};
      for (int k = 0; k < 3; ++k) {
        if (im.position[cv[k]] == pa) w[k] = 1.0 - s;
        if (im.position[cv[k]] == pb) w[k] = s;
      }
      out.triangle = c;
      out.u = float(w[1]);
      out.v = float(w[2]);
      return;
    }
  }
  // Embree decided the ray hits this triangle; where double places the point a rounding
  // outside it, take the nearest weights inside.
  u = u < 0.0 ? 0.0 : u;
  v = v < 0.0 ? 0.0 : v;
  if (u + v > 1.0) {
    const double sum = u + v;
    u /= sum;
    v /= sum;
  }
  out.triangle = triangle;
  out.u = float(u);
  out.v = float(v);
}

}  // namespace

// Embree's closest hit on `triangle`, as prt's hit. Inside the triangle, prt's barycentrics of
// the point. Within `snap` of one of its vertices or edges, the hit goes to the canonical
// triangle of that vertex or edge (the lowest-numbered traced triangle touching its
// position(s): the two sides of a seam or a mirror plane, the faces of a crease, a fan), with
// weights that depend on the ray and the edge alone: so when Embree's ISAs break the tie
// differently (docs/reliability.md: 8.6% of the Cornell box's hits from its corner vertices,
// 40 of Mary's 256,529), the bytes do not follow.
void Scene::resolve(const void* ray, uint32_t triangle, Hit& out) const {
  const RTCRay& r = *static_cast<const RTCRay*>(ray);
  uint32_t gv[3];
  const float* p[3];
  impl_->corners(triangle, gv, p);
  double u, v;
  plane_barycentrics(r, p, u, v);
  snap_hit(*impl_, triangle, gv, p, u, v, [&r](const float* a, const float* b) { return edge_parameter(r, a, b); }, out);
}

namespace {

// A ray blocked at its origin (origin.hpp): its hit at the crossing on face `face` of `on`,
// snapped as resolve() snaps (on an edge, the weights of the crossing's projection on it).
void origin_hit(Scene::Impl& im, const OnFaces& on, size_t face, const double y[3], Hit& out) {
  const size_t k = face;
  uint32_t gv[3];
  const float* p[3];
  im.corners(on.triangles[k], gv, p);
  double u, v;
  face_barycentrics(on.faces[k], y, u, v);
  // On an edge, the weights of the crossing's projection on it.
  auto along = [&y](const float* a, const float* b) {
    const double e[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
    const double ee = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    double s = ee > 0 ? ((y[0] - a[0]) * e[0] + (y[1] - a[1]) * e[1] + (y[2] - a[2]) * e[2]) / ee : 0.0;
    if (!(s > 0.0)) s = 0.0;
    return s < 1.0 ? s : 1.0;
  };
  snap_hit(im, on.triangles[k], gv, p, u, v, along, out);
}

}  // namespace

void Scene::occluded(const Origin& o, const float* x, const float* y, const float* z, const uint32_t* which,
                     size_t count, Stream& stream, uint8_t* blocked) const {
  if (count == 0) return;
  std::vector<RTCRay>& rays = stream.impl().rays;
  rays.resize(count);
  make_rays(o, x, y, z, which, count, [&](size_t i) -> RTCRay& { return rays[i]; });
  const float org[3] = {rays[0].org_x, rays[0].org_y, rays[0].org_z};
  const OnFaces& on = stream.impl().on;
  faces_at(*impl_, org, o.offset, stream.impl().on);
  RTCIntersectContext ictx;
  rtcInitIntersectContext(&ictx);
  ictx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  if (on.triangles.empty()) {
    rtcOccluded1M(impl_->scene, &ictx, rays.data(), unsigned(count), sizeof(RTCRay));
    for (size_t i = 0; i < count; ++i) blocked[i] = rays[i].tfar < 0.0f ? 1 : 0;  // tfar = -inf on a hit
    return;
  }
  // The origin lies on faces (origin.hpp): blocked by them as blocked_at_origin decides, else by
  // the closest hit past them.
  for (size_t i = 0; i < count; ++i) {
    size_t face = 0;
    double crossing[3];
    if (blocked_at_origin(on, rays[i].dir_x, rays[i].dir_y, rays[i].dir_z, &face, crossing)) {
      blocked[i] = 1;
      continue;
    }
    RTCRayHit rh;
    rh.ray = rays[i];
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(impl_->scene, &ictx, &rh);
    closest_past_faces(*impl_, on, &ictx, rh);
    blocked[i] = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID ? 1 : 0;
  }
}

void Scene::closest(const Origin& o, const float* x, const float* y, const float* z, const uint32_t* which,
                    size_t count, Stream& stream, Hit* hits) const {
  if (count == 0) return;
  std::vector<RTCRayHit>& rh = stream.impl().hits;
  rh.resize(count);
  make_rays(o, x, y, z, which, count, [&](size_t i) -> RTCRay& { return rh[i].ray; });
  const float org[3] = {rh[0].ray.org_x, rh[0].ray.org_y, rh[0].ray.org_z};
  const OnFaces& on = stream.impl().on;
  faces_at(*impl_, org, o.offset, stream.impl().on);
  for (size_t i = 0; i < count; ++i) {
    rh[i].hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh[i].hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext ictx;
  rtcInitIntersectContext(&ictx);
  ictx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  rtcIntersect1M(impl_->scene, &ictx, rh.data(), unsigned(count), sizeof(RTCRayHit));
  if (!on.triangles.empty())  // Embree's hits on the faces at the origin passed over (origin.hpp)
    for (size_t i = 0; i < count; ++i) closest_past_faces(*impl_, on, &ictx, rh[i]);
  // resolve() waits on memory, not arithmetic: the hit triangle's corner indices and then their
  // positions are random in the mesh (Embree's leaves hold their own copy). So they are fetched
  // ahead: the indices kAhead hits on, the positions kAhead / 2 on (their indices by then in
  // cache). A prefetch changes no result.
  constexpr size_t kAhead = 16;
  const Impl& im = *impl_;
  auto triangle_of = [&](size_t i) { return uint32_t(im.mesh_first_triangle[rh[i].hit.geomID] + rh[i].hit.primID); };
  auto hit = [&](size_t i) { return i < count && rh[i].hit.geomID != RTC_INVALID_GEOMETRY_ID; };
  for (size_t i = 0; i < count; ++i) {
    if (hit(i + kAhead)) {
      const uint32_t t = triangle_of(i + kAhead);
      const size_t g = rh[i + kAhead].hit.geomID;
      __builtin_prefetch(im.indices[g] + 3 * (size_t(t) - im.mesh_first_triangle[g]));
    }
    if (hit(i + kAhead / 2)) {
      const size_t g = rh[i + kAhead / 2].hit.geomID;
      const uint32_t* tri = im.indices[g] + 3 * size_t(rh[i + kAhead / 2].hit.primID);
      for (int k = 0; k < 3; ++k) __builtin_prefetch(im.vertices[g] + 3 * size_t(tri[k]));
    }
    size_t face = 0;
    double crossing[3];
    if (!on.triangles.empty() && blocked_at_origin(on, rh[i].ray.dir_x, rh[i].ray.dir_y, rh[i].ray.dir_z, &face, crossing)) {
      origin_hit(*impl_, on, face, crossing, hits[i]);
      continue;
    }
    if (!hit(i)) {
      hits[i] = Hit{kMissed, 0.0f, 0.0f};
      continue;
    }
    resolve(&rh[i].ray, triangle_of(i), hits[i]);
  }
}

}  // namespace prt::trace
