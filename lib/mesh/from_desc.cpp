// A caller's prt_mesh_desc as MeshData (prt_scene_add_mesh), every field validated.
#include <cmath>
#include <limits>

#include "core/checked.hpp"
#include "core/error.hpp"
#include "mesh/mesh.hpp"

namespace prt {

namespace {

const float* at(const float* base, size_t stride, size_t i) {
  return reinterpret_cast<const float*>(reinterpret_cast<const char*>(base) + i * stride);
}

}  // namespace

MeshData mesh_from_desc(const prt_mesh_desc& d) {
  auto bad = [](const std::string& m) { fail(PRT_ERROR_INVALID_ARGUMENT, "prt_mesh_desc: " + m); };
  if (!d.positions) bad("positions is NULL");
  if (!d.indices) bad("indices is NULL");
  if (d.vertex_count == 0) bad("vertex_count is 0");
  if (d.triangle_count == 0) bad("triangle_count is 0");
  if (d.vertex_count > std::numeric_limits<uint32_t>::max())
    bad("vertex_count " + std::to_string(d.vertex_count) + " exceeds 2^32 - 1");
  const size_t ps = d.position_stride ? d.position_stride : 3 * sizeof(float);
  const size_t ns = d.normal_stride ? d.normal_stride : 3 * sizeof(float);
  const size_t as = d.albedo_stride ? d.albedo_stride : 3 * sizeof(float);
  if (ps < 3 * sizeof(float) || ns < 3 * sizeof(float) || as < 3 * sizeof(float))
    bad("a stride is smaller than 3 floats");
  // Each row is read as floats, which must be aligned: a stride that is not a whole number of
  // floats would make every other row a misaligned read.
  const struct { size_t stride; const void* ptr; const char* field; } strides[3] = {
      {ps, d.positions, "position_stride"}, {ns, d.normals, "normal_stride"}, {as, d.albedo, "albedo_stride"}};
  for (const auto& s : strides)
    if (s.ptr && s.stride % sizeof(float) != 0)
      bad(std::string(s.field) + " is " + std::to_string(s.stride) + ", not a multiple of " +
          std::to_string(sizeof(float)) + " (the size of a float)");
  // The last vertex's byte offset, (vertex_count - 1) * stride, must be a size_t: otherwise the
  // arrays could not exist and at() would wrap around instead of reading past them.
  checked_mul(d.vertex_count - 1, ps, "prt_mesh_desc.position_stride");
  if (d.normals) checked_mul(d.vertex_count - 1, ns, "prt_mesh_desc.normal_stride");
  if (d.albedo) checked_mul(d.vertex_count - 1, as, "prt_mesh_desc.albedo_stride");
  MeshData m;
  m.positions.resize(checked_mul(d.vertex_count, 3, "prt_mesh_desc.vertex_count"));
  for (size_t v = 0; v < d.vertex_count; ++v) {
    const float* p = at(d.positions, ps, v);
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(p[i])) bad("vertex " + std::to_string(v) + " has a non-finite position");
      m.positions[3 * v + i] = p[i];
    }
  }
  m.file_corners.assign(d.indices, d.indices + checked_mul(d.triangle_count, 3, "prt_mesh_desc.triangle_count"));
  for (size_t i = 0; i < m.file_corners.size(); ++i)
    if (m.file_corners[i] >= d.vertex_count)
      bad("index " + std::to_string(m.file_corners[i]) + " of triangle " + std::to_string(i / 3) +
          " is not below vertex_count " + std::to_string(d.vertex_count));
  // The degenerate-triangle rule of mesh files (traceable_triangles, lib/mesh/mesh.hpp).
  const std::vector<uint8_t> ok =
      traceable_triangles(m.positions.data(), m.file_corners.data(), d.triangle_count);
  for (size_t t = 0; t < d.triangle_count; ++t) {
    if (!ok[t]) {
      ++m.degenerate_triangles;
      continue;
    }
    m.triangles.insert(m.triangles.end(), &m.file_corners[3 * t], &m.file_corners[3 * t] + 3);
  }
  if (d.normals) {
    m.normals.resize(m.positions.size());
    for (size_t v = 0; v < d.vertex_count; ++v) {
      const float* n = at(d.normals, ns, v);
      const double len = std::sqrt(double(n[0]) * n[0] + double(n[1]) * n[1] + double(n[2]) * n[2]);
      if (!std::isfinite(len) || len == 0) bad("vertex " + std::to_string(v) + " has a zero or non-finite normal");
      // Unit normals are kept bit for bit, so a scene's own data fed back reproduces it.
      const bool unit = std::abs(len - 1.0) <= 1e-6;
      for (int i = 0; i < 3; ++i) m.normals[3 * v + i] = unit ? n[i] : float(n[i] / len);
    }
  } else {
    m.normals = area_weighted_normals(m.positions, m.triangles);
    m.normals_computed = true;
  }
  if (d.albedo) {
    m.albedo.resize(m.positions.size());
    for (size_t v = 0; v < d.vertex_count; ++v) {
      const float* a = at(d.albedo, as, v);
      for (int i = 0; i < 3; ++i) {
        if (!(a[i] >= 0.0f && a[i] <= 1.0f))
          bad("vertex " + std::to_string(v) + " has albedo " + std::to_string(a[i]) + " outside [0, 1]");
        m.albedo[3 * v + i] = a[i];
      }
    }
  }
  if (d.uv) {
    // Texture coordinates (UV set 0), per vertex: each corner gets its vertex's.
    const size_t us = d.uv_stride ? d.uv_stride : 2 * sizeof(float);
    if (us < 2 * sizeof(float)) bad("uv_stride " + std::to_string(us) + " is smaller than 2 floats");
    if (us % sizeof(float) != 0)
      bad("uv_stride is " + std::to_string(us) + ", not a multiple of " + std::to_string(sizeof(float)) +
          " (the size of a float)");
    checked_mul(d.vertex_count - 1, us, "prt_mesh_desc.uv_stride");
    std::vector<float> uv(2 * d.vertex_count);
    for (size_t v = 0; v < d.vertex_count; ++v) {
      const float* t = at(d.uv, us, v);
      if (!std::isfinite(t[0]) || !std::isfinite(t[1])) bad("vertex " + std::to_string(v) + " has a non-finite uv");
      uv[2 * v] = t[0], uv[2 * v + 1] = t[1];
    }
    m.corner_uv[0].reserve(2 * m.file_corners.size());
    for (uint32_t v : m.file_corners) m.corner_uv[0].insert(m.corner_uv[0].end(), &uv[2 * size_t(v)], &uv[2 * size_t(v)] + 2);
  }
  return m;
}

}  // namespace prt
