// Mesh loading (lib/mesh/, load_mesh, through OpenMesh): the first byte picks the extension
// (.obj .ply .off .stl), the rest is the file. A mesh with texture coordinates is then
// rasterised into a 16 x 16 texel atlas (lib/bake/texels.cpp), whatever its UVs are.
#include <cmath>

#include "bake/texels.hpp"
#include "fuzz_common.hpp"
#include "mesh/mesh.hpp"
#include "scene/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* const kExt[4] = {"in.obj", "in.ply", "in.off", "in.stl"};
  const std::string path = prt_fuzz::write_input(kExt[data[0] % 4], data + 1, size - 1);
  prt_fuzz::run([&] {
    const prt::MeshData m = prt::load_mesh(path);
    // What the loader promises: every index is in range.
    const size_t nv = m.positions.size() / 3;
    for (uint32_t v : m.triangles)
      if (v >= nv) std::abort();
    for (uint32_t v : m.file_corners)
      if (v >= nv) std::abort();
    if (m.normals.size() != m.positions.size()) std::abort();
    if (!m.corner_uv[0].empty() && m.corner_uv[0].size() != 2 * m.file_corners.size()) std::abort();
    if (m.corner_uv[0].empty()) return;
    prt_scene scene(nullptr);  // no context: scene_add and the rasteriser never use it
    prt::scene_add(scene, m, path);
    const prt::TexelPoints tp = prt::rasterize_texels(scene, 0, 16, 16);
    if (tp.positions.size() != 3 * tp.texel.size() || tp.texel.size() > 256) std::abort();
    for (size_t i = 0; i < tp.texel.size(); ++i)
      for (int a = 0; a < 3; ++a)
        if (!std::isfinite(tp.normals[3 * i + size_t(a)])) std::abort();
  });
  return 0;
}
