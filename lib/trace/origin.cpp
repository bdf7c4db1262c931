// The faces a ray origin lies on (origin.hpp). Built with -ffp-contract=off as trace.cpp is: the
// decisions are the same bits on every x86-64 CPU.
#include "trace/origin.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace prt::trace {

// Faces the origin lies on (docs/conventions.md, "Faces at the origin"). A vertex's rays start
// at p + offset n, moved along its own normal only; where faces meet at a concave crease or
// corner without sharing vertices (the Cornell box's walls, floor and blocks: separate quads at
// right angles), the origin stays on the adjacent faces, on their planes and edges. Embree then
// reported every ray from it, whichever way it went, as a hit at t = 0 on one of them (on its
// back for the rays into the room): the vertex was fully shadowed and gathered all of each
// bounce from the co-located vertex of the adjacent face, which gathered all of its own from the
// first, a closed loop of weight 1 that an albedo of 1 never let decay. So the faces within half
// the ray offset of the origin (the exact vertices' tolerance, open_hemisphere.cpp; it also
// takes an origin that rounding, a slightly acute corner or a vertex normal tilted over 60
// degrees from a face of its own puts just behind a face) are decided here, in double from the
// float ray and vertices, not by Embree's hits at t = 0, which at an edge follow its ISA
// (Cornell: 33 of test_isa's rays hit under SSE4.2 and missed under AVX2 when only the back-face
// hits were dropped): blocked_at_origin, and Embree's hits on those faces passed over
// (closest_past_faces; a context filter would do the same, but the scene flag it needs slows
// every ray of every scene by 10-15%, while these origins are a few vertices of a few scenes).

namespace {

// The point of triangle p nearest o, as barycentrics (u, v) (Ericson, Real-Time Collision
// Detection 5.1.5), in double.
void nearest_on_triangle(const double o[3], const float* const p[3], double& u, double& v) {
  double ab[3], ac[3], ap[3], bp[3], cp[3];
  for (int k = 0; k < 3; ++k) {
    ab[k] = double(p[1][k]) - p[0][k], ac[k] = double(p[2][k]) - p[0][k];
    ap[k] = o[k] - p[0][k], bp[k] = o[k] - p[1][k], cp[k] = o[k] - p[2][k];
  }
  auto dot = [](const double* x, const double* y) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; };
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) { u = 0, v = 0; return; }
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) { u = 1, v = 0; return; }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) { u = d1 / (d1 - d3), v = 0; return; }
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) { u = 0, v = 1; return; }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) { u = 0, v = d2 / (d2 - d6); return; }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    u = 1 - w, v = w;
    return;
  }
  const double denom = va + vb + vc;
  u = vb / denom, v = vc / denom;
}

struct OnQuery {
  const Scene::Impl* im;
  double o[3];
  double tol;
  std::vector<uint32_t>* out;
};

// rtcPointQuery's callback: every triangle whose bounds meet the query's sphere (twice the
// tolerance, so Embree's float box test loses none), kept when prt's distance is within it.
bool on_query(RTCPointQueryFunctionArguments* args) {
  const OnQuery& q = *static_cast<const OnQuery*>(args->userPtr);
  const uint32_t t = uint32_t(q.im->mesh_first_triangle[args->geomID] + args->primID);
  uint32_t gv[3];
  const float* p[3];
  q.im->corners(t, gv, p);
  double u, v;
  nearest_on_triangle(q.o, p, u, v);
  double x[3];
  for (int a = 0; a < 3; ++a) x[a] = (1.0 - u - v) * p[0][a] + u * p[1][a] + v * p[2][a];
  const double d2 = (x[0] - q.o[0]) * (x[0] - q.o[0]) + (x[1] - q.o[1]) * (x[1] - q.o[1]) + (x[2] - q.o[2]) * (x[2] - q.o[2]);
  if (d2 <= q.tol * q.tol) q.out->push_back(t);
  return false;
}

}  // namespace

bool on_face(const Scene::Impl& im, const OnFaces& on, const RTCHit& hit) {
  const uint32_t t = uint32_t(im.mesh_first_triangle[hit.geomID] + hit.primID);
  return std::binary_search(on.triangles.begin(), on.triangles.end(), t);
}

void closest_past_faces(const Scene::Impl& im, const OnFaces& on, RTCIntersectContext* ctx, RTCRayHit& rh) {
  while (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID && on_face(im, on, rh.hit)) {
    rh.ray.tnear = std::nextafter(rh.ray.tfar, std::numeric_limits<float>::infinity());
    rh.ray.tfar = std::numeric_limits<float>::infinity();
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(im.scene, ctx, &rh);
  }
}

// Barycentrics (u, v) of point y in face f's plane.
void face_barycentrics(const OnFaces::Face& f, const double y[3], double& u, double& v) {
  const double w[3] = {y[0] - f.p0[0], y[1] - f.p0[1], y[2] - f.p0[2]};
  const double d20 = w[0] * f.e1[0] + w[1] * f.e1[1] + w[2] * f.e1[2];
  const double d21 = w[0] * f.e2[0] + w[1] * f.e2[1] + w[2] * f.e2[2];
  u = (f.d11 * d20 - f.d01 * d21) / f.det;
  v = (f.d00 * d21 - f.d01 * d20) / f.det;
}

// Whether direction d is blocked at the origin by the faces it lies on, and where. The ray is
// blocked by a face it goes behind (d . n < 0) where its line crosses the face's plane inside
// the face; that point is first moved the tolerance further along d's part in the plane, so that
// a ray from an edge or a corner that goes behind the plane but away from the face (over a
// ridge, past an open boundary) is not. One that goes behind two faces of different planes
// leaves through the edge they share, behind both (out of a concave corner, into a convex
// ridge): blocked too. *face and crossing: the first face it goes behind (ascending) and where.
bool blocked_at_origin(const OnFaces& on, float dx, float dy, float dz, size_t* face, double crossing[3]) {
  const double d[3] = {dx, dy, dz};
  int first = -1;  // the first face the ray goes behind
  double first_y[3] = {0, 0, 0};
  bool blocked = false;
  for (size_t k = 0; k < on.triangles.size() && !blocked; ++k) {
    const OnFaces::Face& f = on.faces[k];
    const double dn = d[0] * f.n[0] + d[1] * f.n[1] + d[2] * f.n[2];
    if (!(dn < 0)) continue;
    const double h = (on.origin[0] - f.p0[0]) * f.n[0] + (on.origin[1] - f.p0[1]) * f.n[1] + (on.origin[2] - f.p0[2]) * f.n[2];
    const double t = h / -dn;  // where the line crosses the plane (behind the origin when h < 0)
    double y[3], dp[3];
    for (int a = 0; a < 3; ++a) y[a] = on.origin[a] + t * d[a], dp[a] = d[a] - dn * f.n[a];
    if (first >= 0) {
      const double* n0 = on.faces[size_t(first)].n;
      const double c[3] = {n0[1] * f.n[2] - n0[2] * f.n[1], n0[2] * f.n[0] - n0[0] * f.n[2], n0[0] * f.n[1] - n0[1] * f.n[0]};
      if (c[0] * c[0] + c[1] * c[1] + c[2] * c[2] > 1e-12) blocked = true;  // behind two planes
      continue;
    }
    const double lp = std::sqrt(dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2]);
    double ye[3];
    for (int a = 0; a < 3; ++a) ye[a] = lp > 0 ? y[a] + on.tol * dp[a] / lp : y[a];
    double u, v;
    face_barycentrics(f, ye, u, v);
    first = int(k);
    for (int a = 0; a < 3; ++a) first_y[a] = y[a];
    if (u >= 0 && v >= 0 && u + v <= 1) blocked = true;
  }
  // A face after the first one the ray goes behind may hold the crossing: look at them too.
  if (!blocked && first >= 0) {
    for (size_t k = size_t(first) + 1; k < on.triangles.size(); ++k) {
      const OnFaces::Face& f = on.faces[k];
      const double dn = d[0] * f.n[0] + d[1] * f.n[1] + d[2] * f.n[2];
      if (!(dn < 0)) continue;
      const double h = (on.origin[0] - f.p0[0]) * f.n[0] + (on.origin[1] - f.p0[1]) * f.n[1] + (on.origin[2] - f.p0[2]) * f.n[2];
      const double t = h / -dn;
      double ye[3], dp[3];
      for (int a = 0; a < 3; ++a) dp[a] = d[a] - dn * f.n[a];
      const double lp = std::sqrt(dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2]);
      for (int a = 0; a < 3; ++a) ye[a] = on.origin[a] + t * d[a] + (lp > 0 ? on.tol * dp[a] / lp : 0.0);
      double u, v;
      face_barycentrics(f, ye, u, v);
      if (u >= 0 && v >= 0 && u + v <= 1) {
        first = int(k), blocked = true;
        for (int a = 0; a < 3; ++a) first_y[a] = on.origin[a] + t * d[a];
        break;
      }
    }
  }
  if (!blocked) return false;
  *face = size_t(first);
  for (int a = 0; a < 3; ++a) crossing[a] = first_y[a];
  return true;
}

// The faces within half the offset of the ray origin (the float one the rays start from).
void faces_at(const Scene::Impl& im, const float origin[3], double offset, OnFaces& on) {
  on.triangles.clear(), on.faces.clear();
  on.tol = 0.5 * offset;
  for (int k = 0; k < 3; ++k) on.origin[k] = origin[k];
  if (!(on.tol > 0)) return;
  OnQuery q{&im, {origin[0], origin[1], origin[2]}, on.tol, &on.triangles};
  RTCPointQuery pq;
  pq.x = origin[0], pq.y = origin[1], pq.z = origin[2], pq.time = 0.0f;
  pq.radius = float(2 * on.tol);
  RTCPointQueryContext pc;
  rtcInitPointQueryContext(&pc);
  rtcPointQuery(im.scene, &pq, &pc, on_query, &q);
  std::sort(on.triangles.begin(), on.triangles.end());  // the BVH may report a triangle twice
  on.triangles.erase(std::unique(on.triangles.begin(), on.triangles.end()), on.triangles.end());
  for (uint32_t t : on.triangles) {
    uint32_t gv[3];
    const float* p[3];
    im.corners(t, gv, p);
    OnFaces::Face f;
    for (int k = 0; k < 3; ++k) f.p0[k] = p[0][k], f.e1[k] = double(p[1][k]) - p[0][k], f.e2[k] = double(p[2][k]) - p[0][k];
    const double n[3] = {f.e1[1] * f.e2[2] - f.e1[2] * f.e2[1], f.e1[2] * f.e2[0] - f.e1[0] * f.e2[2],
                         f.e1[0] * f.e2[1] - f.e1[1] * f.e2[0]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int k = 0; k < 3; ++k) f.n[k] = n[k] / len;
    f.d00 = f.e1[0] * f.e1[0] + f.e1[1] * f.e1[1] + f.e1[2] * f.e1[2];
    f.d01 = f.e1[0] * f.e2[0] + f.e1[1] * f.e2[1] + f.e1[2] * f.e2[2];
    f.d11 = f.e2[0] * f.e2[0] + f.e2[1] * f.e2[1] + f.e2[2] * f.e2[2];
    f.det = f.d00 * f.d11 - f.d01 * f.d01;
    on.faces.push_back(f);
  }
}

}  // namespace prt::trace
