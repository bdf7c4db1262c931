// The faces a ray origin lies on (docs/conventions.md, "Faces at the origin"): found by a point
// query within half the ray offset, decided in double here rather than by Embree's hits at
// t = 0 (which at an edge follow its ISA), and Embree's hits on them passed over.
// Private to lib/trace.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "trace/scene_impl.hpp"

namespace prt::trace {

// Whether Embree's hit is on one of the faces at the origin.
bool on_face(const Scene::Impl& im, const OnFaces& on, const RTCHit& hit);

// The ray's closest hit past the faces at the origin: while Embree's hit is on one of them, the
// ray is traced again from just beyond it (a ray crosses the plane of such a face once, at the
// origin: what lies behind it is blocked_at_origin's to decide).
void closest_past_faces(const Scene::Impl& im, const OnFaces& on, RTCIntersectContext* ctx, RTCRayHit& rh);

// Barycentrics (u, v) of point y in face f's plane.
void face_barycentrics(const OnFaces::Face& f, const double y[3], double& u, double& v);

// Whether direction d is blocked at the origin by the faces it lies on; if so, *face (an index
// into on.triangles) and crossing, where on that face.
bool blocked_at_origin(const OnFaces& on, float dx, float dy, float dz, size_t* face, double crossing[3]);

// The faces within half the offset of the ray origin (the float one the rays start from).
void faces_at(const Scene::Impl& im, const float origin[3], double offset, OnFaces& on);

}  // namespace prt::trace
