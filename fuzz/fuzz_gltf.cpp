// glTF loading (lib/mesh/gltf.cpp through tinygltf, then the vertex identity rule): the first
// byte picks .gltf or .glb, the rest is the file. External URIs resolve beside the input, in the
// per-process folder (nothing else is there).
#include "fuzz_common.hpp"
#include "mesh/mesh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string path = prt_fuzz::write_input(data[0] % 2 ? "in.glb" : "in.gltf", data + 1, size - 1);
  prt_fuzz::run([&] {
    const prt::MeshData m = prt::load_mesh(path);
    // What the loader promises: every index is in range, one normal per vertex, albedo in [0, 1].
    const size_t nv = m.positions.size() / 3;
    for (uint32_t v : m.triangles)
      if (v >= nv) std::abort();
    for (uint32_t v : m.file_corners)
      if (v >= nv) std::abort();
    if (m.normals.size() != m.positions.size()) std::abort();
    if (!m.albedo.empty() && m.albedo.size() != m.positions.size()) std::abort();
    for (float a : m.albedo)
      if (!(a >= 0.0f && a <= 1.0f)) std::abort();
  });
  return 0;
}
