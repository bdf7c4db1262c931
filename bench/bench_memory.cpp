// Peak memory of a 1M-vertex (1000 x 1000 height field, 2M triangles) shadowed bake at N
// samples (default 4096): the figure in the README. Usage: bench_memory [samples]
#include <sys/resource.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>
#include "prt.h"
int main(int argc, char** argv) {
  const int n = 1000; const unsigned samples = argc > 1 ? unsigned(atoi(argv[1])) : 4096;
  std::vector<float> p, nn; std::vector<uint32_t> idx;
  for (int i = 0; i < n; ++i) for (int j = 0; j < n; ++j) {
    float x = i * 0.01f, z = j * 0.01f, y = 0.2f * std::sin(x * 3) * std::cos(z * 2);
    p.insert(p.end(), {x, y, z});
    float dx = 0.6f * std::cos(x * 3) * std::cos(z * 2), dz = -0.4f * std::sin(x * 3) * std::sin(z * 2);
    float l = std::sqrt(dx * dx + 1 + dz * dz); nn.insert(nn.end(), {-dx / l, 1 / l, -dz / l});
  }
  for (int i = 0; i + 1 < n; ++i) for (int j = 0; j + 1 < n; ++j) { uint32_t a = i * n + j, b = a + 1, c = a + n + 1, d = a + n; idx.insert(idx.end(), {a, c, b, a, d, c}); }
  prt_context* ctx; prt_context_create(nullptr, &ctx); prt_scene* s; prt_scene_create(ctx, &s);
  prt_mesh_desc md = {sizeof md}; md.positions = p.data(); md.normals = nn.data(); md.vertex_count = p.size() / 3; md.indices = idx.data(); md.triangle_count = idx.size() / 3;
  if (prt_scene_add_mesh(s, &md, nullptr) || prt_scene_commit(s)) { printf("%s\n", prt_last_error(ctx)); return 1; }
  std::vector<float>().swap(p); std::vector<float>().swap(nn); std::vector<uint32_t>().swap(idx);
  rusage ru{}; getrusage(RUSAGE_SELF, &ru); printf("after commit: peak %.0f MiB\n", ru.ru_maxrss / 1024.0);
  prt_bake_desc d = {sizeof d}; d.order = 2; d.type = PRT_TRANSPORT_SHADOWED; d.samples = samples;
  auto t0 = std::chrono::steady_clock::now(); prt_transport* t = nullptr;
  if (prt_bake(s, &d, &t)) { printf("%s\n", prt_last_error(ctx)); return 1; }
  getrusage(RUSAGE_SELF, &ru);
  printf("1M vertices x %u samples: %.1f s, peak RSS %.0f MiB\n", samples, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), ru.ru_maxrss / 1024.0);
}
