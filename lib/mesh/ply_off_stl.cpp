// PLY, OFF and STL through OpenMesh, after the layout checks (layout_check.cpp): the reader's
// vertices, per-vertex normals and colours, and faces, as a FileMesh.
#include <algorithm>
#include <cmath>

#include "common/read_file.hpp"
#include "core/error.hpp"
#include "mesh/internal.hpp"
#include "mesh/openmesh_import.hpp"

namespace prt::mesh_detail {

FileMesh load_ply_off_stl(const std::string& path, const std::string& ext,
                          std::vector<std::string>& warnings) {
  size_t file_size = 0;
  {
    const std::string text = read_whole_file(path);
    file_size = text.size();
    if (ext == ".off") check_off(path, text);
    if (ext == ".ply") check_ply(path, text);
  }
  Recorder rec;
  read_with_openmesh(path, rec,
                     OpenMesh::IO::Options::VertexNormal | OpenMesh::IO::Options::VertexColor,
                     file_size);
  if (rec.bad_handle)
    fail(PRT_ERROR_BAD_INPUT, path + ": cannot read mesh (OpenMesh set data on a vertex that "
                                     "does not exist)");
  FileMesh m;
  m.vertex_base = 0;
  const size_t nv = rec.n_vertices();
  for (size_t i = 0; i < rec.face_index.size(); ++i) {
    const int v = rec.face_index[i];
    if (v < 0 || size_t(v) >= nv) {
      const size_t f = size_t(std::upper_bound(rec.face_start.begin(), rec.face_start.end(),
                                               uint32_t(i)) -
                              rec.face_start.begin()) - 1;
      fail(PRT_ERROR_BAD_INPUT, path + ": face " + std::to_string(f) + " refers to vertex " +
                                    std::to_string(unsigned(v)) + ", but the file has " +
                                    std::to_string(nv) + " vertices");
    }
  }
  m.points = std::move(rec.points);
  m.face_start = std::move(rec.face_start);
  m.corner_vertex.assign(rec.face_index.begin(), rec.face_index.end());
  const size_t n_corners = m.corner_vertex.size();
  if (rec.any_vnormal) {
    m.corner_normal.resize(3 * n_corners);
    m.corner_has_normal.resize(n_corners);
    for (size_t c = 0; c < n_corners; ++c) {
      const uint32_t v = m.corner_vertex[c];
      std::copy(&rec.vnormal[3 * v], &rec.vnormal[3 * v] + 3, &m.corner_normal[3 * c]);
      m.corner_has_normal[c] = rec.has_vnormal[v];
    }
  }
  if (rec.any_vcolor) {
    m.corner_albedo.resize(3 * n_corners);
    m.corner_has_albedo.resize(n_corners);
    size_t without = 0;
    for (size_t c = 0; c < n_corners; ++c) {
      const uint32_t v = m.corner_vertex[c];
      std::copy(&rec.vcolor[3 * v], &rec.vcolor[3 * v] + 3, &m.corner_albedo[3 * c]);
      m.corner_has_albedo[c] = rec.has_vcolor[v];
      if (!rec.has_vcolor[v]) {
        std::fill(&m.corner_albedo[3 * c], &m.corner_albedo[3 * c] + 3, 1.0f);
        ++without;
      }
    }
    if (without) warnings.push_back(std::to_string(without) + " corners have no colour: albedo 1");
    // Colours as read (8-bit values / 255, or floats) are clamped to [0, 1].
    for (float& x : m.corner_albedo) x = std::isfinite(x) ? std::min(1.0f, std::max(0.0f, x)) : 1.0f;
    m.vertex_albedo = std::move(rec.vcolor);
    m.vertex_has_albedo = std::move(rec.has_vcolor);
    for (float& x : m.vertex_albedo) x = std::isfinite(x) ? std::min(1.0f, std::max(0.0f, x)) : 1.0f;
  }
  if (rec.any_vnormal) {
    m.vertex_normal = std::move(rec.vnormal);
    m.vertex_has_normal = std::move(rec.has_vnormal);
  }
  return m;
}

}  // namespace prt::mesh_detail
