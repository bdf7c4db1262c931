// lib/mesh's internals, shared by its files (none of this leaves lib/mesh):
//   load.cpp           load_mesh: the file checks and the format by extension
//   obj.cpp            OBJ: the scan, the MTL Kd, and the check against OpenMesh's reading
//   layout_check.cpp   OFF/PLY: the layout checks made before OpenMesh reads a file
//   ply_off_stl.cpp    PLY/OFF/STL through OpenMesh
//   gltf.cpp           glTF 2.0 (.gltf, .glb) through tinygltf (tinygltf_impl.cpp): the scene walk
//   gltf_access.*      its checked accessors and baseColorTexture, the extensionsRequired check
//   gltf_files.*       the files tinygltf may read: the checked buffer and image URIs only
//   openmesh_import.*  the OpenMesh reader driver (Recorder) and its log capture
//   identity.cpp       the vertex identity rule and the vertex order (FileMesh -> MeshData)
//   geometry.cpp       traceable_triangles, the area-weighted normals
//   from_desc.cpp      mesh_from_desc (prt_mesh_desc -> MeshData)
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "common/asset_path.hpp"
#include "mesh/mesh.hpp"

namespace prt::mesh_detail {

// What a file says, in file order, before the identity rule.
struct FileMesh {
  std::vector<float> points;            // 3 per file vertex
  std::vector<uint32_t> face_start;     // face f has corners [face_start[f], face_start[f+1])
  std::vector<uint32_t> corner_vertex;  // file vertex of each corner (validated)
  std::vector<float> corner_normal;     // 3 per corner, or empty: the file has no normals
  std::vector<uint8_t> corner_has_normal;
  std::vector<float> corner_albedo;     // 3 per corner, or empty: no colour in the file
  std::vector<uint8_t> corner_has_albedo;
  // Texture coordinates of UV sets 0 and 1: 2 per corner, (u, v) with v up (OBJ's; glTF's v is
  // flipped on reading), NaN for a corner without; empty when the file has none of that set.
  std::vector<float> corner_uv[2];
  // A baseColorTexture per corner, as MeshData's (empty when none).
  std::vector<std::shared_ptr<const AlbedoTexture>> textures;
  std::vector<int32_t> corner_texture;
  std::vector<float> corner_texture_uv;   // 2 per corner
  std::vector<float> corner_base_albedo;  // 3 per corner
  // Per file vertex, for the vertices on no face (which have no corner): the file's own vertex
  // normal and colour (PLY, OFF), or empty.
  std::vector<float> vertex_normal;     // 3 per file vertex
  std::vector<uint8_t> vertex_has_normal;
  std::vector<float> vertex_albedo;     // 3 per file vertex, clamped to [0, 1]
  std::vector<uint8_t> vertex_has_albedo;
  int vertex_base = 0;                  // how the file numbers vertices (OBJ 1, others 0)
};

// ------------------------------------------------------------------------------------------
// Token helpers of the OBJ scan, the MTL reader and the layout checks (inline: the OBJ scan
// calls them per token).

inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// Splits a line into whitespace-separated tokens (views into the line).
inline void tokenize(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_blank(line[i])) ++i;
    const size_t a = i;
    while (i < line.size() && !is_blank(line[i])) ++i;
    if (i > a) out.push_back(line.substr(a, i - a));
  }
}

// A float token, the whole token. Out of float range counts as non-finite.
inline bool parse_float(std::string_view t, float& v) {
  if (!t.empty() && t[0] == '+') {  // from_chars takes no '+'
    t.remove_prefix(1);
    if (t.empty() || t[0] == '-' || t[0] == '+') return false;
  }
  if (t.empty()) return false;
  const char* end = t.data() + t.size();
  auto r = std::from_chars(t.data(), end, v);
  if (r.ptr != end) return false;
  if (r.ec == std::errc::result_out_of_range) {
    // Overflow (1e99) or underflow (1e-99): decide which by parsing as double.
    double d = 0;
    auto rd = std::from_chars(t.data(), end, d);
    v = (rd.ec == std::errc() && std::fabs(d) < 1.0) ? 0.0f
                                                    : std::numeric_limits<float>::infinity();
    return true;
  }
  return r.ec == std::errc();
}

inline bool parse_int(std::string_view t, long long& v) {
  if (t.empty()) return false;
  const char* end = t.data() + t.size();
  auto r = std::from_chars(t.data(), end, v);
  return r.ec == std::errc() && r.ptr == end;
}

// Unit float normal from a double sum; false when the sum has no direction.
inline bool unit(const double* s, float* out) {
  const double len = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
  if (!(len > 0) || !std::isfinite(len)) return false;
  for (int i = 0; i < 3; ++i) out[i] = float(s[i] / len);
  return true;
}

// ------------------------------------------------------------------------------------------
// The jobs.

// OBJ (obj.cpp). `warnings` gets the MTL's and the materials' warnings.
// Its mtllib files are read only inside `root` (common/asset_path.hpp).
FileMesh load_obj(const std::string& path, const AssetRoot& root, std::vector<std::string>& warnings);

// OFF/PLY layout checks on the file's bytes (layout_check.cpp): a PRT_ERROR_BAD_INPUT (or
// UNSUPPORTED) error for a layout OpenMesh's reader would loop on, read past the end of, or
// read as garbage; anything else is left to OpenMesh.
void check_off(const std::string& path, const std::string& text);
void check_ply(const std::string& path, const std::string& text);

// PLY, OFF and STL through OpenMesh (ply_off_stl.cpp); ext is ".ply", ".off" or ".stl".
FileMesh load_ply_off_stl(const std::string& path, const std::string& ext,
                          std::vector<std::string>& warnings);

// glTF 2.0, .gltf or .glb (gltf.cpp): every triangle primitive of the default scene in world
// space, one face per triangle; `warnings` gets the skipped primitives and computed normals.
// Its buffer and image files are read only inside `root` (gltf_files.hpp).
FileMesh load_gltf(const std::string& path, const AssetRoot& root, std::vector<std::string>& warnings);

// Each polygon (corner lists, as vertex indices) adds its vector area to each of its distinct
// vertices. `tri_ok` says which fan triangles count (nullptr: all). (geometry.cpp)
std::vector<double> polygon_normal_sums(const std::vector<float>& p, size_t nv,
                                        const std::vector<uint32_t>& face_start,
                                        const std::vector<uint32_t>& corner_vertex,
                                        const std::vector<uint8_t>* tri_ok);

// The identity rule and the vertex order (identity.cpp): a file's data as MeshData.
MeshData build(const std::string& path, FileMesh& m, std::vector<std::string> warnings);

}  // namespace prt::mesh_detail
