// Mesh files through OpenMesh and tinygltf: OBJ (negative indices, polygons fan-triangulated, usemtl groups
// whose MTL Kd becomes the albedo), PLY (vertex colours as albedo), OFF, STL, glTF 2.0 (lib/mesh/gltf.cpp).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mesh/texture.hpp"
#include "prt.h"

namespace prt {

struct MeshData {
  // Per vertex (see the identity rule and the vertex order in lib/mesh/identity.cpp and
  // docs/conventions.md section 5: file vertex i is vertex i, always; split vertices follow the
  // file's):
  std::vector<float> positions;  // 3 floats per vertex
  std::vector<float> normals;    // 3 floats per vertex, unit length
  std::vector<float> albedo;     // 3 floats per vertex (linear RGB in [0,1]), or empty: none in the file
  // The triangles to trace and bake: 3 vertex indices each. Degenerate triangles (zero area,
  // repeated index) are not here: they cannot be hit and have no normal.
  std::vector<uint32_t> triangles;
  // Every triangle of the file in its face order (polygons fan-triangulated, degenerate ones
  // included): 3 vertex indices each. The homework's transport.txt has one line per corner of
  // these (conventions section 4).
  std::vector<uint32_t> file_corners;
  // Texture coordinates of UV sets 0 and 1 per corner of file_corners: 2 floats each, (u, v)
  // with v up (docs/conventions.md section 5), NaN for a corner without; empty when the file
  // has none of that set. Texel bakes rasterise these (lib/bake/texels.cpp); they never split
  // a vertex.
  std::vector<float> corner_uv[2];
  // A glTF baseColorTexture, per corner of file_corners (all empty when no triangle has one):
  // the texture (an index into textures; -1: none), its UV there (glTF's: v down, of the
  // texture's texCoord) and the albedo without it (baseColorFactor x COLOR_0). The vertex albedo
  // above has the texture sampled at the vertex; a texel bake samples it at each texel's point.
  std::vector<std::shared_ptr<const AlbedoTexture>> textures;
  std::vector<int32_t> corner_texture;
  std::vector<float> corner_texture_uv;   // 2 per corner
  std::vector<float> corner_base_albedo;  // 3 per corner
  // What the loader dropped or repaired, for a warning: degenerate triangles, vertices on no
  // face (kept in place), normals computed because the file had none.
  size_t degenerate_triangles = 0;
  size_t unused_vertices = 0;
  bool normals_computed = false;
  std::vector<std::string> warnings;  // e.g. "mtllib Marry.mtl not found: no albedo"
};

// Loads a mesh file (format by extension: .obj .ply .off .stl .gltf .glb, case-insensitive).
// Throws prt::Error: PRT_ERROR_IO (cannot open), PRT_ERROR_BAD_INPUT (malformed, NaN/Inf
// position naming the vertex, no triangles, index out of range), PRT_ERROR_UNSUPPORTED
// (unknown extension). Every message starts with the file path. The files the mesh file names
// (a glTF's buffers and images, an OBJ's mtllib) are read only inside `asset_root` (empty: the
// file's own folder; common/asset_path.hpp): any other is PRT_ERROR_BAD_INPUT naming it.
MeshData load_mesh(const std::string& path, const std::string& asset_root = std::string());

// Copies a caller's prt_mesh_desc into MeshData form, validating every field
// (PRT_ERROR_INVALID_ARGUMENT "prt_mesh_desc: ..."); normals computed with
// area_weighted_normals where it has none (lib/mesh/from_desc.cpp).
MeshData mesh_from_desc(const prt_mesh_desc& desc);

// THE DEGENERATE-TRIANGLE RULE, one for files (load_mesh) and prt_mesh_desc (mesh_from_desc):
// triangle t, the vertex indices corners[3t .. 3t+2] into positions (3 floats per vertex), is
// degenerate when two of its indices are equal, or when its area |e1 x e2| / 2, computed in
// double, is <= 1e-12 * d^2, d being the diagonal of the bounding box of the vertices the
// triangles use (scale-free: 1e-12 d^2 is the area of a triangle with sides of about 1.4e-6 d,
// a few float ulps of the mesh size; an exactly flat triangle always is). Returns 1 for each
// triangle to trace, 0 for each degenerate one. Indices must be valid.
std::vector<uint8_t> traceable_triangles(const float* positions, const uint32_t* corners,
                                         size_t triangle_count);

// Area-weighted vertex normals of a triangle list; a vertex with no non-degenerate triangle
// gets (0, 0, 1).
std::vector<float> area_weighted_normals(const std::vector<float>& positions,
                                         const std::vector<uint32_t>& triangles);

}  // namespace prt
