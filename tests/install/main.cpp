// The C++ consumer of the installed package: prt.hpp's RAII handles and exceptions.
#include <prt.hpp>

#include <cstdio>

int main() {
  try {
    prt::Context ctx;
    prt::Scene scene(ctx);
    const float positions[] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const uint32_t indices[] = {0, 1, 2};
    prt_mesh_desc mesh = {sizeof mesh};
    mesh.positions = positions;
    mesh.vertex_count = 3;
    mesh.indices = indices;
    mesh.triangle_count = 1;
    scene.add_mesh(mesh);
    scene.commit();
    prt_bake_desc d = {sizeof d};
    d.order = 1;
    d.type = PRT_TRANSPORT_UNSHADOWED;  // the closed form: no OpenCL device needed
    const prt::Transport t = scene.bake(d);
    if (t.vertex_count() != 3 || t.data().size() != 3 * 4) return 1;
    try {
      prt::Transport::read(ctx.get(), "/nonexistent/t.prtt");
      return 1;
    } catch (const prt::Error& e) {
      if (e.status() != PRT_ERROR_IO) return 1;
    }
    std::printf("prt %s from C++: %zu vertices\n", prt_version(), t.vertex_count());
    return 0;
  } catch (const prt::Error& e) {
    std::fprintf(stderr, "%s: %s\n", e.status_name(), e.what());
    return 1;
  }
}
