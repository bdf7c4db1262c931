// The faces a ray origin lies on (docs/conventions.md, "Faces at the origin"): found by a point
// query within half the ray offset, decided in double here rather than by Embree's hits at
// t = 0 (which at an edge follow its ISA), and the filter that rejects Embree's hits on them.
// Private to lib/trace.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "trace/scene_impl.hpp"

namespace prt::trace {

// The intersect context of one call's rays, with the faces the filter rejects. Embree passes
// the address of `ictx` to the filter, which is that of the whole struct.
struct FilterContext {
  RTCIntersectContext ictx;
  const Scene::Impl* im;
  const OnFaces* on;
};

// The intersect context of one call's rays: incoherent, with the filter when `on` holds faces.
FilterContext incoherent(const Scene::Impl& im, const OnFaces& on);

// Barycentrics (u, v) of point y in face f's plane.
void face_barycentrics(const OnFaces::Face& f, const double y[3], double& u, double& v);

// Whether direction d is blocked at the origin by the faces it lies on; if so, *face (an index
// into on.triangles) and crossing, where on that face.
bool blocked_at_origin(const OnFaces& on, float dx, float dy, float dz, size_t* face, double crossing[3]);

// The faces within half the offset of the ray origin (the float one the rays start from).
void faces_at(const Scene::Impl& im, const float origin[3], double offset, OnFaces& on);

}  // namespace prt::trace
