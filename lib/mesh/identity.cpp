// From a file's data (FileMesh) to MeshData.
//
// VERTEX IDENTITY RULE. Every corner of every face gets a (position, normal, albedo) triple:
//   position: the file vertex's position;
//   normal:   the file's normal for that corner (OBJ `vn` per corner, PLY/OFF per vertex),
//             renormalised; where the file has none, or a zero/non-finite one, the
//             area-weighted normal of the file vertex (below);
//   albedo:   the corner's face material Kd (OBJ, usemtl + mtllib; a face without one gets 1,
//             with a warning), times the OBJ vertex colour (`v x y z r g b`) where the file has
//             them, or the vertex colour (PLY, COFF; 8-bit values / 255), clamped to [0, 1]; or
//             none at all (albedo empty) when the file has no colour.
// The corners of ONE file vertex (one `v` line, one PLY/OFF vertex) with the same normal and
// albedo (exact float equality, -0 == +0) are one prt vertex; each other (normal, albedo) it is
// used with is a split vertex. Two file vertices are never merged, not even when their triples
// are identical (a file that repeats a `v` line along a seam keeps both): the file's indices are
// the scene's. So hard edges (`f 1//1 2//1 ...` with a different vn per face) and material
// boundaries keep their own normals and albedo, and a smooth mesh that shares its `v` lines
// stays one vertex per `v`. Where normals are computed, they are computed per file vertex, so
// the file's own sharing decides what is smooth: a cube written with 8 shared `v` has 8
// vertices with diagonal normals, the Cornell box (every wall lists its own `v`) stays flat.
//
// VERTEX ORDER: vertex i is file vertex i for every i below the file's vertex count, always,
// with the (normal, albedo) of its first corner (first in the order the fan triangles, in face
// order, use corners). Then the split vertices (a file vertex used with a second normal or
// albedo), numbered from the file's vertex count up in order of first use by those corners.
// STL has no shared vertices: OpenMesh's reader merges equal points, so its vertices are the
// distinct points in order of first appearance in the file (points of a dropped facet
// included); their normals are computed per point and STL has no colour, so there are no split
// vertices.
//
// AREA-WEIGHTED NORMALS (files without normals): each polygon adds its vector area (the sum of
// the cross products of its non-degenerate fan triangles) to each of its distinct vertices, so
// the triangulation of a polygon does not bias the result (a cube's corners get exactly the
// diagonal). A vertex with no non-degenerate triangle gets (0, 0, 1). area_weighted_normals()
// (geometry.cpp) does the same with each triangle as its own polygon.
//
// DEGENERATE TRIANGLES: whether a fan triangle is degenerate is decided by traceable_triangles()
// (mesh.hpp, where the rule is written; prt_mesh_desc uses it too), with the file's vertex
// indices. Degenerate triangles are kept in file_corners (the homework's transport.txt has a line
// per corner of them) and left out of `triangles`; degenerate_triangles counts them. Faces with fewer than 3 corners
// have no triangle at all: they are skipped, with a warning.
//
// UNUSED VERTICES: file vertices on no face of 3 or more corners are kept in their place
// (counted in unused_vertices, for a warning), so that the indices of the others hold. They are
// in no triangle, so they are never hit and never change another vertex's normal. Each gets the
// file's own vertex normal where it has one (PLY, OFF; renormalised), else (0, 0, 1) (what
// area_weighted_normals and prt_mesh_desc give a vertex on no triangle); and, when the mesh has
// albedo, the file's vertex colour (PLY, COFF), else 1. A bake gives them a row like any vertex.
#include <algorithm>
#include <array>
#include <cstring>
#include <unordered_map>

#include "core/error.hpp"
#include "mesh/internal.hpp"

namespace prt::mesh_detail {
namespace {

struct KeyHash {
  size_t operator()(const std::array<uint32_t, 7>& k) const noexcept {
    uint64_t h = 1469598103934665603ull;
    for (uint32_t x : k) {
      h ^= x;
      h *= 1099511628211ull;
      h ^= h >> 29;
    }
    return size_t(h);
  }
};

uint32_t float_key(float x) {
  if (x == 0.0f) x = 0.0f;  // -0 == +0
  uint32_t u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}

}  // namespace

MeshData build(const std::string& path, FileMesh& m, std::vector<std::string> warnings) {
  MeshData out;
  const size_t nv = m.points.size() / 3;
  const size_t n_faces = m.face_start.size() - 1;

  // Non-finite positions, any vertex (the OBJ scan has named them already, with the line).
  for (size_t i = 0; i < nv; ++i)
    if (!std::isfinite(m.points[3 * i]) || !std::isfinite(m.points[3 * i + 1]) ||
        !std::isfinite(m.points[3 * i + 2]))
      fail(PRT_ERROR_BAD_INPUT, path + ": vertex " + std::to_string(i + size_t(m.vertex_base)) +
                                    " has a non-finite position");

  // Faces with fewer than 3 corners have no triangle.
  size_t short_faces = 0, n_tris = 0;
  for (size_t f = 0; f < n_faces; ++f) {
    const uint32_t n = m.face_start[f + 1] - m.face_start[f];
    if (n < 3) ++short_faces;
    else n_tris += n - 2;
  }
  if (short_faces)
    warnings.push_back(std::to_string(short_faces) +
                       " faces with fewer than 3 corners skipped");
  if (n_tris == 0) fail(PRT_ERROR_BAD_INPUT, path + ": the mesh has no faces");
  if (3 * n_tris > std::numeric_limits<uint32_t>::max())
    fail(PRT_ERROR_OVERFLOW, path + ": too many triangles");

  // Fan triangles as corner triples, and which vertices they use.
  std::vector<uint32_t> tri_corner;
  tri_corner.reserve(3 * n_tris);
  std::vector<uint8_t> used(nv, 0);
  for (size_t f = 0; f < n_faces; ++f) {
    const uint32_t b = m.face_start[f], e = m.face_start[f + 1];
    if (e - b < 3) continue;
    for (uint32_t k = b + 1; k + 1 < e; ++k) {
      tri_corner.push_back(b);
      tri_corner.push_back(k);
      tri_corner.push_back(k + 1);
    }
    for (uint32_t k = b; k < e; ++k) used[m.corner_vertex[k]] = 1;
  }

  // Degenerate triangles (the rule is traceable_triangles', shared with prt_mesh_desc).
  const float* p = m.points.data();
  std::vector<uint8_t> tri_ok;
  {
    std::vector<uint32_t> tri_vertex(tri_corner.size());
    for (size_t i = 0; i < tri_corner.size(); ++i) tri_vertex[i] = m.corner_vertex[tri_corner[i]];
    tri_ok = traceable_triangles(p, tri_vertex.data(), n_tris);
  }
  size_t good = 0;
  for (uint8_t ok : tri_ok) good += ok;
  out.degenerate_triangles = n_tris - good;
  if (good == 0)
    fail(PRT_ERROR_BAD_INPUT, path + ": all " + std::to_string(n_tris) +
                                  " triangles are degenerate (zero area or a repeated vertex)");

  // Area-weighted normals per file vertex, computed only where some corner needs one.
  const bool file_normals = !m.corner_normal.empty();
  const size_t n_corners = m.corner_vertex.size();
  std::vector<float> corner_n(3 * n_corners);
  std::vector<double> sums;
  auto computed = [&](uint32_t v, float* dst) {
    if (sums.empty()) sums = polygon_normal_sums(m.points, nv, m.face_start, m.corner_vertex, &tri_ok);
    if (!unit(&sums[3 * size_t(v)], dst)) {
      dst[0] = 0.0f;
      dst[1] = 0.0f;
      dst[2] = 1.0f;
    }
  };
  size_t repaired = 0;
  for (size_t c = 0; c < n_corners; ++c) {
    const uint32_t v = m.corner_vertex[c];
    if (!used[v]) continue;  // a corner of a face with < 3 corners
    float* dst = &corner_n[3 * c];
    if (file_normals && m.corner_has_normal[c]) {
      const double s[3] = {m.corner_normal[3 * c], m.corner_normal[3 * c + 1],
                           m.corner_normal[3 * c + 2]};
      if (unit(s, dst)) continue;
    }
    if (file_normals) ++repaired;
    computed(v, dst);
  }
  out.normals_computed = !file_normals;
  if (repaired)
    warnings.push_back(std::to_string(repaired) +
                       " corners have a zero, non-finite or missing normal in the file: "
                       "area-weighted normal used");

  // The identity rule, numbered in file order (see VERTEX ORDER above). The key is (file vertex,
  // normal, albedo): corners of one file vertex with equal normal and albedo share a vertex, two
  // file vertices never do.
  const bool has_albedo = !m.corner_albedo.empty();
  std::unordered_map<std::array<uint32_t, 7>, uint32_t, KeyHash> index;
  index.reserve(nv + n_corners / 4);
  std::array<uint32_t, 7> key{};
  auto number = [&](uint32_t v, const float* nrm, const float* alb) {
    key[0] = v;
    for (int i = 0; i < 3; ++i) {
      key[size_t(1 + i)] = float_key(nrm[i]);
      key[size_t(4 + i)] = alb ? float_key(alb[i]) : 0u;
    }
    auto ins = index.emplace(key, uint32_t(out.positions.size() / 3));
    if (ins.second) {
      const float* pos = &p[3 * size_t(v)];
      out.positions.insert(out.positions.end(), pos, pos + 3);
      out.normals.insert(out.normals.end(), nrm, nrm + 3);
      if (alb) out.albedo.insert(out.albedo.end(), alb, alb + 3);
    }
    return ins.first->second;
  };
  const uint32_t kNone = std::numeric_limits<uint32_t>::max();
  // Each file vertex's first corner, in the order the fan triangles use corners.
  std::vector<uint32_t> first_corner(nv, kNone);
  for (uint32_t c : tri_corner)
    if (first_corner[m.corner_vertex[c]] == kNone) first_corner[m.corner_vertex[c]] = c;
  std::vector<uint32_t> corner_out(n_corners, kNone);
  // 1. The file's vertices in file order: file vertex v is vertex v, always.
  const float kUp[3] = {0.0f, 0.0f, 1.0f}, kWhite[3] = {1.0f, 1.0f, 1.0f};
  for (size_t v = 0; v < nv; ++v) {
    const uint32_t c = first_corner[v];
    if (c != kNone) {
      corner_out[c] = number(uint32_t(v), &corner_n[3 * size_t(c)],
                             has_albedo ? &m.corner_albedo[3 * size_t(c)] : nullptr);
      continue;
    }
    // On no face: the file's vertex normal and colour where it has them.
    float nrm[3] = {kUp[0], kUp[1], kUp[2]};
    if (!m.vertex_normal.empty() && m.vertex_has_normal[v]) {
      const double s3[3] = {m.vertex_normal[3 * v], m.vertex_normal[3 * v + 1],
                            m.vertex_normal[3 * v + 2]};
      if (!unit(s3, nrm)) std::copy(kUp, kUp + 3, nrm);
    }
    const float* alb = nullptr;
    if (has_albedo)
      alb = !m.vertex_albedo.empty() && m.vertex_has_albedo[v] ? &m.vertex_albedo[3 * v] : kWhite;
    number(uint32_t(v), nrm, alb);
  }
  // 2. The other triples (split vertices), in order of first use by the triangles' corners.
  out.file_corners.reserve(3 * n_tris);
  out.triangles.reserve(3 * good);
  for (size_t t = 0; t < n_tris; ++t) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t c = tri_corner[3 * t + size_t(k)];
      if (corner_out[c] == kNone)
        corner_out[c] = number(m.corner_vertex[c], &corner_n[3 * size_t(c)],
                               has_albedo ? &m.corner_albedo[3 * size_t(c)] : nullptr);
      out.file_corners.push_back(corner_out[c]);
      for (int set = 0; set < 2; ++set)
        if (!m.corner_uv[set].empty())
          out.corner_uv[set].insert(out.corner_uv[set].end(), &m.corner_uv[set][2 * size_t(c)],
                                    &m.corner_uv[set][2 * size_t(c)] + 2);
      if (!m.corner_texture.empty()) {
        out.corner_texture.push_back(m.corner_texture[c]);
        out.corner_texture_uv.insert(out.corner_texture_uv.end(), &m.corner_texture_uv[2 * size_t(c)],
                                     &m.corner_texture_uv[2 * size_t(c)] + 2);
        out.corner_base_albedo.insert(out.corner_base_albedo.end(), &m.corner_base_albedo[3 * size_t(c)],
                                      &m.corner_base_albedo[3 * size_t(c)] + 3);
      }
    }
    if (tri_ok[t])
      out.triangles.insert(out.triangles.end(), out.file_corners.end() - 3, out.file_corners.end());
  }
  size_t n_used = 0;
  for (uint8_t u : used) n_used += u;
  out.unused_vertices = nv - n_used;
  out.textures = m.textures;
  out.warnings = std::move(warnings);
  return out;
}

}  // namespace prt::mesh_detail
