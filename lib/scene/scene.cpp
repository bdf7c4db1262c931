#include "scene/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "context/context.hpp"
#include "core/error.hpp"
#include "mesh/mesh.hpp"

double prt_scene::diagonal() const {
  double d2 = 0;
  for (int i = 0; i < 3; ++i) d2 += double(bbox_max[i] - bbox_min[i]) * (bbox_max[i] - bbox_min[i]);
  return std::sqrt(d2);
}

namespace prt {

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
  // Which file triangles are traced: `triangles` is the file's list less the degenerate ones,
  // in order, so one walk pairs them.
  for (size_t t = 0, next = 0; 3 * t < m.file_corners.size(); ++t) {
    const bool traced = 3 * next < m.triangles.size() &&
                        std::equal(&m.file_corners[3 * t], &m.file_corners[3 * t] + 3, &m.triangles[3 * next]);
    s.file_traced.push_back(traced ? 1 : 0);
    next += traced;
  }
  // UV sets: NaN for the corners of meshes without one, from the first mesh that has it.
  const size_t corners_before = s.file_corners.size() - m.file_corners.size();
  for (int set = 0; set < 2; ++set) {
    std::vector<float>& uv = s.corner_uv[set];
    const float nan = std::numeric_limits<float>::quiet_NaN();
    if (m.corner_uv[set].empty() && uv.empty()) continue;
    uv.resize(2 * corners_before, nan);
    if (m.corner_uv[set].empty()) uv.resize(2 * s.file_corners.size(), nan);
    else uv.insert(uv.end(), m.corner_uv[set].begin(), m.corner_uv[set].end());
  }
  // Textures: -1 for the corners of meshes without one.
  if (!m.corner_texture.empty() || !s.corner_texture.empty()) {
    const int32_t offset = int32_t(s.textures.size());
    s.corner_texture.resize(corners_before, -1);
    s.corner_texture_uv.resize(2 * corners_before, 0.0f);
    s.corner_base_albedo.resize(3 * corners_before, 1.0f);
    if (m.corner_texture.empty()) {
      s.corner_texture.resize(s.file_corners.size(), -1);
      s.corner_texture_uv.resize(2 * s.file_corners.size(), 0.0f);
      s.corner_base_albedo.resize(3 * s.file_corners.size(), 1.0f);
    } else {
      for (int32_t t : m.corner_texture) s.corner_texture.push_back(t < 0 ? -1 : t + offset);
      s.corner_texture_uv.insert(s.corner_texture_uv.end(), m.corner_texture_uv.begin(), m.corner_texture_uv.end());
      s.corner_base_albedo.insert(s.corner_base_albedo.end(), m.corner_base_albedo.begin(), m.corner_base_albedo.end());
      s.textures.insert(s.textures.end(), m.textures.begin(), m.textures.end());
    }
  }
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
  s.bvh = std::make_shared<const trace::Scene>(*ctx.tracer, s.positions, s.triangles, s.mesh_first_triangle,
                                         s.mesh_first_vertex);
  s.committed = true;
}

}  // namespace prt
