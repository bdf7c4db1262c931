// A scene: meshes flattened into one vertex array (the rows of a bake) and their BVH (lib/trace).
#pragma once

#include <cstdint>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "mesh/texture.hpp"
#include "prt.h"
#include "trace/trace.hpp"

struct prt_scene {
  explicit prt_scene(prt_context* owner) : ctx(owner) {}
  ~prt_scene() = default;
  prt_scene(const prt_scene&) = delete;
  prt_scene& operator=(const prt_scene&) = delete;

  prt_context* ctx;
  // Made by scene_commit; shared with the copies a texel atlas traces with (lib/bake/atlas.cpp),
  // which hold it while they live (the context must outlive them).
  std::shared_ptr<const prt::trace::Scene> bvh;
  bool committed = false;

  // Per vertex over all meshes, in the order they were added.
  std::vector<float> positions;        // 3 per vertex
  std::vector<float> normals;          // 3 per vertex, unit (or 0,0,1 for a vertex on no triangle)
  std::vector<float> albedo;           // 3 per vertex; meaningful where has_albedo
  std::vector<uint8_t> has_albedo;     // 1 per vertex
  // Triangles that can be hit (global vertex indices), grouped by mesh; the BVH geometry
  // of mesh i holds triangles [mesh_first_triangle[i], mesh_first_triangle[i+1]).
  std::vector<uint32_t> triangles;
  std::vector<size_t> mesh_first_triangle = {0};
  std::vector<uint32_t> mesh_first_vertex;
  // Per mesh: the file it was loaded from (absolute), or empty (prt_mesh_desc).
  std::vector<std::string> mesh_sources;
  // Per mesh: the asset_root it was loaded with ("" for the file's folder), for reading it again.
  std::vector<std::string> mesh_asset_roots;
  // Every triangle as given or as in the file (degenerate ones too), global indices: the
  // corner order of the homework's transport.txt.
  std::vector<uint32_t> file_corners;
  // Per triangle of file_corners: 1 when it is traced (in `triangles`), 0 when degenerate.
  std::vector<uint8_t> file_traced;
  // UV sets 0 and 1 per corner of file_corners (2 floats, v up), NaN for a corner without one;
  // empty when no mesh has that set. What a texel bake rasterises (lib/bake/texels.cpp).
  std::vector<float> corner_uv[2];
  // glTF baseColorTextures per corner of file_corners, as MeshData has them (all empty when no
  // mesh has one): the texture (into textures; -1: none), its UV (glTF's, v down) and the albedo
  // without it. A texel bake samples them at its points (lib/bake/texels.cpp).
  std::vector<std::shared_ptr<const prt::AlbedoTexture>> textures;
  std::vector<int32_t> corner_texture;
  std::vector<float> corner_texture_uv;
  std::vector<float> corner_base_albedo;
  float bbox_min[3] = {0, 0, 0}, bbox_max[3] = {0, 0, 0};
  // The vertices [0, geometry_vertices) are the points of the scene's geometry for the
  // open-hemisphere test (lib/bake/open_hemisphere.hpp): all of them, but in a texel bake's copy
  // of the scene (lib/bake/atlas.cpp) the scene's own, its texel points after them lying on
  // its triangles.
  size_t geometry_vertices = SIZE_MAX;
  // A one-process texel bake's copy of the scene (lib/bake/atlas.cpp): the rows its Baker's
  // output arrays reserve room for (the atlas's texels), so that the finish spreads the points'
  // rows into the image in place instead of into a second array (0: no reserve). Reserved pages
  // are not resident until the image touches them.
  size_t reserve_rows = 0;
  // Denoise's neighbours beside the triangles' edges (pairs of global vertex indices): a texel
  // bake's points are on no triangle, and are neighbours across the atlas (lib/bake/atlas.cpp).
  std::vector<uint32_t> neighbour_edges;
  // The meshes' loader warnings, each prefixed with its mesh's name (prt_scene_warning).
  std::vector<std::string> warnings;

  size_t vertex_count() const { return positions.size() / 3; }
  double diagonal() const;
};

namespace prt {

struct MeshData;

// Validates and appends a mesh (the positions/normals/albedo/triangles of MeshData layout).
// `name` names it in errors. Returns the first vertex's index.
uint32_t scene_add(prt_scene& scene, const MeshData& mesh, const std::string& name);

// Builds the BVH over all meshes (trace::Scene).
void scene_commit(prt_scene& scene);

}  // namespace prt
