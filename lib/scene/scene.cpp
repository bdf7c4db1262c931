#include "scene/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/checked.hpp"
#include "core/context.hpp"
#include "core/error.hpp"
#include "mesh/mesh.hpp"

double prt_scene::diagonal() const {
  double d2 = 0;
  for (int i = 0; i < 3; ++i) d2 += double(bbox_max[i] - bbox_min[i]) * (bbox_max[i] - bbox_min[i]);
  return std::sqrt(d2);
}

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
  return m;
}

uint32_t scene_add(prt_scene& s, const MeshData& m, const std::string& name) {
  if (s.committed) fail(PRT_ERROR_INVALID_ARGUMENT, name + ": the scene is already committed");
  if (m.triangles.empty())
    fail(PRT_ERROR_BAD_INPUT, name + ": no non-degenerate triangle to trace");
  const size_t first = s.vertex_count();
  const size_t n = m.positions.size() / 3;
  if (first + n > std::numeric_limits<uint32_t>::max())
    fail(PRT_ERROR_OVERFLOW, name + ": the scene would exceed 2^32 - 1 vertices");
  for (size_t i = 0; i < m.albedo.size(); ++i)
    if (!(m.albedo[i] >= 0.0f && m.albedo[i] <= 1.0f))
      fail(PRT_ERROR_BAD_INPUT, name + ": vertex " + std::to_string(i / 3) + " has albedo " +
                                    std::to_string(m.albedo[i]) + " outside [0, 1]");
  s.positions.insert(s.positions.end(), m.positions.begin(), m.positions.end());
  s.normals.insert(s.normals.end(), m.normals.begin(), m.normals.end());
  if (m.albedo.empty()) {
    s.albedo.insert(s.albedo.end(), 3 * n, 0.0f);
    s.has_albedo.insert(s.has_albedo.end(), n, 0);
  } else {
    s.albedo.insert(s.albedo.end(), m.albedo.begin(), m.albedo.end());
    s.has_albedo.insert(s.has_albedo.end(), n, 1);
  }
  for (uint32_t i : m.triangles) s.triangles.push_back(uint32_t(first + i));
  for (uint32_t i : m.file_corners) s.file_corners.push_back(uint32_t(first + i));
  s.mesh_first_triangle.push_back(s.triangles.size() / 3);
  s.mesh_first_vertex.push_back(uint32_t(first));
  for (const std::string& w : m.warnings) s.warnings.push_back(name + ": " + w);
  if (m.degenerate_triangles)
    s.warnings.push_back(name + ": " + std::to_string(m.degenerate_triangles) +
                         " degenerate triangles (zero area or a repeated index) are not traced");
  if (m.unused_vertices)
    s.warnings.push_back(name + ": " + std::to_string(m.unused_vertices) +
                         " vertices on no face are kept in place, not traced");
  return uint32_t(first);
}

void scene_commit(prt_scene& s) {
  if (s.committed) fail(PRT_ERROR_INVALID_ARGUMENT, "the scene is already committed");
  if (s.mesh_first_vertex.empty()) fail(PRT_ERROR_INVALID_ARGUMENT, "the scene has no mesh");
  prt_context& ctx = *s.ctx;
  for (int i = 0; i < 3; ++i) {
    s.bbox_min[i] = std::numeric_limits<float>::max();
    s.bbox_max[i] = -std::numeric_limits<float>::max();
  }
  for (size_t v = 0; v < s.vertex_count(); ++v)
    for (int i = 0; i < 3; ++i) {
      s.bbox_min[i] = std::min(s.bbox_min[i], s.positions[3 * v + i]);
      s.bbox_max[i] = std::max(s.bbox_max[i], s.positions[3 * v + i]);
    }
  // Built into a local and only kept on success: a failed commit leaves nothing behind, and a
  // later commit starts afresh.
  s.bvh = std::make_unique<trace::Scene>(*ctx.tracer, s.positions, s.triangles, s.mesh_first_triangle,
                                         s.mesh_first_vertex);
  s.committed = true;
}

}  // namespace prt
