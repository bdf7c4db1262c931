// Mesh loading (lib/mesh/, load_mesh, through OpenMesh): the first byte picks the extension
// (.obj .ply .off .stl), the rest is the file.
#include "fuzz_common.hpp"
#include "mesh/mesh.hpp"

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
  });
  return 0;
}
