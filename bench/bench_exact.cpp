// open_hemisphere_vertices (lib/bake/open_hemisphere.hpp): the time to find the vertices with nothing above
// their tangent plane (eps = offset / 2 = 0.5e-5 x the bounding-box diagonal, the bake's default),
// on bunny_5k, the Cornell box and ~1M-vertex synthetic surfaces, on 1 and 2 threads; and the
// O(V^2) brute force on bunny_5k. Wall and process CPU time, the median of several runs.
// Usage: bench_exact [runs]   (markdown on stdout: bench/results/exact.md)
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bake/open_hemisphere.hpp"
#include "prt.h"

namespace {

const double kPi = 3.14159265358979323846;

struct Mesh {
  std::string name;
  std::vector<float> p, n;
  size_t size() const { return p.size() / 3; }
  void add(double x, double y, double z, double nx, double ny, double nz) {
    const double l = std::sqrt(nx * nx + ny * ny + nz * nz);
    p.insert(p.end(), {float(x), float(y), float(z)});
    n.insert(n.end(), {float(nx / l), float(ny / l), float(nz / l)});
  }
};

double diagonal(const std::vector<float>& p) {
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (size_t i = 0; i < p.size(); ++i) lo[i % 3] = std::min(lo[i % 3], double(p[i])), hi[i % 3] = std::max(hi[i % 3], double(p[i]));
  double d2 = 0;
  for (int a = 0; a < 3; ++a) d2 += (hi[a] - lo[a]) * (hi[a] - lo[a]);
  return std::sqrt(d2);
}

bool load(prt_context* ctx, const char* rel, Mesh& m) {
  prt_scene* s = nullptr;
  const std::string path = std::string(PRT_SOURCE_DIR) + "/tests/data/" + rel;
  if (prt_scene_create(ctx, &s) || prt_scene_load_mesh(s, path.c_str(), nullptr) || prt_scene_commit(s)) {
    std::fprintf(stderr, "%s: %s\n", path.c_str(), prt_last_error(ctx));
    prt_scene_destroy(s);
    return false;
  }
  prt_scene_data d = {sizeof d};
  prt_scene_get_data(s, &d);
  m.name = rel;
  m.p.assign(d.positions, d.positions + 3 * d.vertex_count);
  m.n.assign(d.normals, d.normals + 3 * d.vertex_count);
  prt_scene_destroy(s);
  return true;
}

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

struct Timing {
  double wall_ms, cpu_ms;
  size_t exact;
};

template <class F>
Timing time_median(int runs, const F& f) {
  std::vector<double> wall, cpu;
  size_t exact = 0;
  for (int r = 0; r < runs; ++r) {
    const double c0 = cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    exact = f();
    wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    cpu.push_back(1e3 * (cpu_seconds() - c0));
  }
  std::sort(wall.begin(), wall.end()), std::sort(cpu.begin(), cpu.end());
  return {wall[wall.size() / 2], cpu[cpu.size() / 2], exact};
}

size_t count_exact(const Mesh& m, unsigned threads, size_t count) {
  const auto f = prt::open_hemisphere_vertices(m.p, m.n, 0, count, 0.5e-5 * diagonal(m.p), threads);
  size_t c = 0;
  for (uint8_t x : f) c += x;
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  const int runs = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  prt_context* ctx = nullptr;
  if (prt_context_create(nullptr, &ctx)) {
    std::fprintf(stderr, "%s\n", prt_last_error(nullptr));
    return 1;
  }
  std::vector<Mesh> meshes(2);
  if (!load(ctx, "meshes/bunny_5k.obj", meshes[0]) || !load(ctx, "meshes/cornell_box.obj", meshes[1])) return 1;
  prt_context_destroy(ctx);

  const int R = 1000, S = 1000;
  Mesh sphere{"UV sphere r 2 (1000 x 1000 + poles)"};
  sphere.add(0, 0, 2, 0, 0, 1), sphere.add(0, 0, -2, 0, 0, -1);
  for (int i = 1; i <= R; ++i)
    for (int j = 0; j < S; ++j) {
      const double t = kPi * i / (R + 1), f = 2 * kPi * j / S;
      const double x = std::sin(t) * std::cos(f), y = std::sin(t) * std::sin(f), z = std::cos(t);
      sphere.add(2 * x, 2 * y, 2 * z, x, y, z);
    }
  Mesh ell{"ellipsoid 3 x 2 x 1"};
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < S; ++j) {
      const double t = kPi * (i + 0.5) / R, f = 2 * kPi * j / S;
      const double x = 3 * std::sin(t) * std::cos(f), y = 2 * std::sin(t) * std::sin(f), z = std::cos(t);
      ell.add(x, y, z, x / 9, y / 4, z);
    }
  Mesh cyl{"open cylinder r 1, length 4"};
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < S; ++j) {
      const double z = -2 + 4.0 * i / (R - 1), f = 2 * kPi * j / S;
      cyl.add(std::cos(f), std::sin(f), z, std::cos(f), std::sin(f), 0);
    }
  Mesh torus{"torus 2 / 0.7"};
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < S; ++j) {
      const double t = 2 * kPi * i / R, f = 2 * kPi * j / S;
      torus.add((2 + 0.7 * std::cos(f)) * std::cos(t), (2 + 0.7 * std::cos(f)) * std::sin(t), 0.7 * std::sin(f),
                std::cos(f) * std::cos(t), std::cos(f) * std::sin(t), std::sin(f));
    }
  // bench_memory's height field: y = 0.2 sin 3x cos 2z on a 1000 x 1000 grid of step 0.01.
  Mesh field{"height field (bench_memory's)"};
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < S; ++j) {
      const double x = i * 0.01, z = j * 0.01;
      const double dx = 0.6 * std::cos(x * 3) * std::cos(z * 2), dz = -0.4 * std::sin(x * 3) * std::sin(z * 2);
      field.add(x, 0.2 * std::sin(x * 3) * std::cos(z * 2), z, -dx, 1, -dz);
    }
  for (Mesh* m : {&sphere, &ell, &cyl, &torus, &field}) meshes.push_back(std::move(*m));

  std::printf("# bench_exact: open_hemisphere_vertices, eps = 0.5e-5 x diagonal (median of %d runs)\n\n", runs);
  std::printf("| mesh | vertices | exact | 1 thread wall ms | CPU ms | 2 threads wall ms | CPU ms | of which the BVH (2 threads, 1 query) ms |\n|---|---|---|---|---|---|---|---|\n");
  for (const Mesh& m : meshes) {
    const int r = m.size() > 100000 ? std::max(1, (runs + 1) / 2) : runs;
    const Timing t1 = time_median(r, [&] { return count_exact(m, 1, m.size()); });
    const Timing t2 = time_median(r, [&] { return count_exact(m, 2, m.size()); });
    const Timing tb = time_median(r, [&] { return count_exact(m, 2, 1); });
    std::printf("| %s | %zu | %zu | %.2f | %.2f | %.2f | %.2f | %.2f |\n", m.name.c_str(), m.size(), t1.exact, t1.wall_ms,
                t1.cpu_ms, t2.wall_ms, t2.cpu_ms, tb.wall_ms);
    std::fflush(stdout);
  }
  const Mesh& bunny = meshes[0];
  const double eps = 0.5e-5 * diagonal(bunny.p);
  const Timing bf = time_median(runs, [&] {
    size_t c = 0;
    for (size_t i = 0; i < bunny.size(); ++i) {
      bool ok = true;
      for (size_t j = 0; j < bunny.size() && ok; ++j) ok = prt::exact_height(&bunny.p[3 * j], &bunny.p[3 * i], &bunny.n[3 * i]) <= eps;
      c += ok;
    }
    return c;
  });
  std::printf("\nBrute force O(V^2) on %s: %zu exact, %.2f ms (1 thread).\n", bunny.name.c_str(), bf.exact, bf.wall_ms);
  return 0;
}
