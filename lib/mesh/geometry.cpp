// The geometry the loaders and mesh_from_desc share: the degenerate-triangle rule
// (traceable_triangles, written in mesh.hpp) and the area-weighted normals.
#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "mesh/internal.hpp"

namespace prt {
namespace mesh_detail {

// Each polygon (corner lists, as vertex indices) adds its vector area to each of its distinct
// vertices. `use` says which fan triangles count (nullptr: all).
std::vector<double> polygon_normal_sums(const std::vector<float>& p, size_t nv,
                                        const std::vector<uint32_t>& face_start,
                                        const std::vector<uint32_t>& corner_vertex,
                                        const std::vector<uint8_t>* tri_ok) {
  std::vector<double> acc(3 * nv, 0.0);
  size_t tri = 0;
  std::vector<uint32_t> distinct;
  for (size_t f = 0; f + 1 < face_start.size(); ++f) {
    const uint32_t b = face_start[f], e = face_start[f + 1];
    if (e - b < 3) continue;
    double s[3] = {0, 0, 0};
    const uint32_t v0 = corner_vertex[b];
    for (uint32_t k = b + 1; k + 1 < e; ++k, ++tri) {
      if (tri_ok && !(*tri_ok)[tri]) continue;
      const uint32_t v1 = corner_vertex[k], v2 = corner_vertex[k + 1];
      const double ax = double(p[3 * v1]) - p[3 * v0], ay = double(p[3 * v1 + 1]) - p[3 * v0 + 1],
                   az = double(p[3 * v1 + 2]) - p[3 * v0 + 2];
      const double bx = double(p[3 * v2]) - p[3 * v0], by = double(p[3 * v2 + 1]) - p[3 * v0 + 1],
                   bz = double(p[3 * v2 + 2]) - p[3 * v0 + 2];
      s[0] += ay * bz - az * by;
      s[1] += az * bx - ax * bz;
      s[2] += ax * by - ay * bx;
    }
    distinct.clear();
    for (uint32_t k = b; k < e; ++k)
      if (std::find(distinct.begin(), distinct.end(), corner_vertex[k]) == distinct.end())
        distinct.push_back(corner_vertex[k]);
    for (uint32_t v : distinct)
      for (int i = 0; i < 3; ++i) acc[3 * size_t(v) + size_t(i)] += s[i];
  }
  return acc;
}

}  // namespace mesh_detail

using mesh_detail::polygon_normal_sums;
using mesh_detail::unit;

std::vector<uint8_t> traceable_triangles(const float* p, const uint32_t* corners,
                                         size_t triangle_count) {
  // Scale: the bounding box of the vertices the triangles use.
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (size_t i = 0; i < 3 * triangle_count; ++i) {
    const float* v = p + 3 * size_t(corners[i]);
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], double(v[k]));
      hi[k] = std::max(hi[k], double(v[k]));
    }
  }
  const double d2 = triangle_count == 0 ? 0.0
                                        : (hi[0] - lo[0]) * (hi[0] - lo[0]) +
                                              (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                              (hi[2] - lo[2]) * (hi[2] - lo[2]);
  const double min_area = 1e-12 * d2;
  std::vector<uint8_t> ok(triangle_count, 0);
  for (size_t t = 0; t < triangle_count; ++t) {
    const uint32_t a = corners[3 * t], b = corners[3 * t + 1], c = corners[3 * t + 2];
    if (a == b || b == c || a == c) continue;
    const double ax = double(p[3 * b]) - p[3 * a], ay = double(p[3 * b + 1]) - p[3 * a + 1],
                 az = double(p[3 * b + 2]) - p[3 * a + 2];
    const double bx = double(p[3 * c]) - p[3 * a], by = double(p[3 * c + 1]) - p[3 * a + 1],
                 bz = double(p[3 * c + 2]) - p[3 * a + 2];
    const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
    const double area = 0.5 * std::sqrt(cx * cx + cy * cy + cz * cz);
    ok[t] = area > min_area ? 1 : 0;
  }
  return ok;
}

std::vector<float> area_weighted_normals(const std::vector<float>& positions,
                                         const std::vector<uint32_t>& triangles) {
  if (positions.size() % 3 != 0 || triangles.size() % 3 != 0)
    fail(PRT_ERROR_INVALID_ARGUMENT, "area_weighted_normals: array sizes are not multiples of 3");
  const size_t nv = positions.size() / 3;
  for (uint32_t v : triangles)
    if (v >= nv)
      fail(PRT_ERROR_INVALID_ARGUMENT, "area_weighted_normals: triangle index " +
                                           std::to_string(v) + " out of range (" +
                                           std::to_string(nv) + " vertices)");
  std::vector<uint32_t> face_start(triangles.size() / 3 + 1);
  for (size_t f = 0; f < face_start.size(); ++f) face_start[f] = uint32_t(3 * f);
  const std::vector<double> sums = polygon_normal_sums(positions, nv, face_start, triangles, nullptr);
  std::vector<float> n(3 * nv);
  for (size_t v = 0; v < nv; ++v) {
    if (!unit(&sums[3 * v], &n[3 * v])) {
      n[3 * v] = 0.0f;
      n[3 * v + 1] = 0.0f;
      n[3 * v + 2] = 1.0f;
    }
  }
  return n;
}

}  // namespace prt
