// Ray casting over a scene: the Embree device of a context, the BVH of a scene, and the two ray
// streams the bake casts (occlusion, and closest hits for interreflection), with the ray-offset
// rule. This folder is the only code of prt that includes or calls Embree. It is written against
// Embree 3 (Debian 12 ships 3.13); a move to Embree 4's API (rtcIntersect1M/rtcOccluded1M and
// RTCIntersectContext replaced by rtcIntersect1/rtcOccluded1 with RTCIntersectArguments, no
// rtcSetDeviceMemoryMonitorFunction change) touches only lib/trace/. This header names no
// Embree type: embree.hpp gives the raw handles to tests and benchmarks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace prt::trace {

// The Embree ISA that PRT_EMBREE_ISA forces ("sse4.2", "avx2", "avx512"), empty when unset;
// throws PRT_ERROR_INVALID_ARGUMENT for another name and PRT_ERROR_UNSUPPORTED for an ISA this
// CPU lacks. A test-only switch: results are the same bytes under every ISA (the golden tests
// run under each one the machine has).
std::string forced_embree_isa();

// One per prt_context: the ray tracer's device, with `threads` worker threads (0 = all cores),
// and the ISA PRT_EMBREE_ISA forces, if any.
class Device {
 public:
  explicit Device(int threads);
  ~Device();
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  // Throws PRT_ERROR_EMBREE "<call> failed: <message>" when the device recorded an error since
  // the last check (its error callback may be called from tracing threads at once).
  void check(const char* call);

  struct Impl;
  Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// The origin of a vertex's rays: p + offset * n, per coordinate in double then rounded to float
// (the ray-offset rule; offset is absolute). Rays start at t = 0 and are unbounded.
struct Origin {
  const float* p;  // 3
  const float* n;  // 3, unit
  double offset;
};

// A closest hit: the global triangle index (kMissed for none) and the barycentrics of the hit
// point, P = (1-u-v) P0 + u P1 + v P2, computed by prt from the ray and the triangle in double
// (not Embree's, which depend on the ISA it picked), in [0, 1] with u + v <= 1.
struct Hit {
  uint32_t triangle;
  float u, v;
};
constexpr uint32_t kMissed = 0xffffffffu;

// Per-thread scratch of the ray streams (reused across vertices).
class Stream {
 public:
  Stream();
  ~Stream();
  struct Impl;
  Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// The BVH over a scene's triangles. Mesh i holds triangles [mesh_first_triangle[i],
// mesh_first_triangle[i+1]) of `triangles` (3 global vertex indices each) and vertices
// [mesh_first_vertex[i], mesh_first_vertex[i+1] or the end) of `positions`; a hit maps back to
// its global triangle index. Throws (PRT_ERROR_EMBREE, PRT_ERROR_OUT_OF_MEMORY) and leaves
// nothing behind when the build fails.
class Scene {
 public:
  Scene(Device& device, const std::vector<float>& positions, const std::vector<uint32_t>& triangles,
        const std::vector<size_t>& mesh_first_triangle, const std::vector<uint32_t>& mesh_first_vertex);
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  // Rays from `o` toward (x[k], y[k], z[k]) for k = which[0 .. count) (which NULL: k = 0 ..
  // count), incoherent, in that order: blocked[i] = 1 when ray i hits anything, else 0. Thread-safe (one Stream per thread);
  // errors are recorded on the device (Device::check).
  void occluded(const Origin& o, const float* x, const float* y, const float* z, const uint32_t* which,
                size_t count, Stream& stream, uint8_t* blocked) const;
  // The same rays' closest hits.
  void closest(const Origin& o, const float* x, const float* y, const float* z, const uint32_t* which,
               size_t count, Stream& stream, Hit* hits) const;

  struct Impl;
  Impl& impl() const { return *impl_; }

 private:
  // Embree's hit (ray: an RTCRay) on a global triangle, as prt's Hit (see trace.cpp).
  void resolve(const void* ray, uint32_t triangle, Hit& out) const;
  std::unique_ptr<Impl> impl_;
};

// Tests: when set, the next Scene build fails (PRT_ERROR_EMBREE) after its first mesh is in the
// Embree scene, to check that a failed build leaves nothing behind (tests/test_api.cpp). Failing
// Embree itself (a memory monitor refusing allocations) exercises Embree 3.13's own error paths,
// which keep allocations of rtcNewDevice alive (LeakSanitizer), so the tests fail it here instead.
void fail_next_build_for_tests(bool fail);

}  // namespace prt::trace
