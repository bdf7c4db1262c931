// glTF's checked reading (lib/mesh/gltf.cpp's Loader is built on it): accessors as doubles
// (bufferView and buffer bounds, strides, component types per role, normalised integers,
// sparse substitution) and the baseColorTexture sampled at a UV (sRGB decode, wrap modes,
// bilinear or nearest); every error PRT_ERROR_BAD_INPUT starting with the file's path. Also the
// checks made before tinygltf reads the buffers. Internal to lib/mesh.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "mesh/texture.hpp"

namespace prt::mesh_detail {

struct Access {
  const std::string& path;
  const tinygltf::Model& model;
  std::vector<std::string>& warnings;

  [[noreturn]] void bad(const std::string& what) const;

  // Which (component type, normalized) pairs an attribute's role takes.
  using OkType = bool (*)(int component_type, bool normalized);

  static size_t component_size(int ct);
  static const char* component_name(int ct);
  static std::string type_name(int type);
  // One component; normalised integers map to [0, 1] or [-1, 1] (spec 3.11).
  static double component(const unsigned char* p, int ct, bool normalized);
  // The bytes of bufferView `index` within its buffer, checked; `what` names the user.
  const unsigned char* view_bytes(int index, const std::string& what, size_t& length) const;
  // Accessor `index` as doubles, its type's components per element, sparse substitution
  // applied; *count_out gets the element count.
  std::vector<double> read(int index, const std::string& where, const char* role, int type, OkType ok_type,
                           size_t* count_out = nullptr) const;

  struct Texture {
    const tinygltf::Image* image = nullptr;
    int wrap_s = TINYGLTF_TEXTURE_WRAP_REPEAT, wrap_t = TINYGLTF_TEXTURE_WRAP_REPEAT;
    bool nearest = false;
  };
  // Linear RGB of the texture at (u, v) (glTF's: v = 0 the image's top row).
  static void sample(const Texture& t, double u, double v, double* rgb);
  // The texture decoded to linear RGB for the scene to keep (sample() of it gives the same bits).
  static std::shared_ptr<AlbedoTexture> decode(const Texture& t);
  // The texture averaged over each vertex's area (docs/conventions.md section 5): over each of
  // its triangles' corner cells (the points whose barycentric weight of that corner is the
  // largest, a third of the triangle), weighted by world area, sampled at a point in each
  // sub-triangle of a regular m x m subdivision of the triangle (m = 4 sqrt(the texels it
  // covers), 8..64). uv: 2 per vertex (glTF's), world: 3 floats per vertex, list: 3 vertices per
  // triangle. 3 per vertex; a vertex on no triangle of area gets NaN.
  static std::vector<double> area_average(const Texture& t, const std::vector<double>& uv, const float* world,
                                          size_t nv, const std::vector<uint32_t>& list);
  // The material's baseColorTexture, checked; false when it has none (a warning when it has one
  // prt cannot read).
  bool base_color_texture(const std::string& where, int material, Texture& t) const;
};

// The JSON chunk of a GLB, or the whole text of a .gltf; "" when a GLB's header is too broken
// to find it (tinygltf then says why).
std::string json_text(const std::string& bytes, bool glb);

// extensionsRequired other than KHR_mesh_quantization: PRT_ERROR_UNSUPPORTED naming it.
void check_required_extensions(const std::string& path, const std::string& text);

}  // namespace prt::mesh_detail
