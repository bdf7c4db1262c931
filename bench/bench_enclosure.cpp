// A bright enclosure, where interreflection matters most: a closed diffuse sphere (normals
// inward) with a port of 10% of its area, under a constant environment, order 2. Each bake runs
// in a child process (its own time and peak RSS). Only prt.h's public calls, so the same file
// builds against an older libprt for a before/after table in one run.
// Usage: bench_enclosure [samples] [rings]   (default 2048 directions, 68 rings: 9,453 vertices)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "child.hpp"
#include "prt.h"

namespace {

struct Mesh {
  std::vector<float> positions, normals;
  std::vector<uint32_t> indices;
};

// A UV sphere of `rings` rings (and 2 rings + 1 longitudes), normals inward, without the
// triangles whose centroid is above z = 0.8: a cap of (1 - 0.8) / 2 = 10% of the area.
Mesh enclosure(int rings) {
  Mesh m;
  const int lon = 2 * rings + 1;
  const double pi = 3.14159265358979323846;
  for (int i = 0; i <= rings; ++i)
    for (int j = 0; j < lon; ++j) {
      const double th = pi * i / rings, ph = 2 * pi * j / lon;
      const double p[3] = {std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)};
      for (int k = 0; k < 3; ++k) m.positions.push_back(float(p[k])), m.normals.push_back(float(-p[k]));
    }
  auto at = [&](int i, int j) { return uint32_t(i * lon + (j % lon)); };
  auto cz = [&](uint32_t a, uint32_t b, uint32_t c) {
    return (m.positions[3 * a + 2] + m.positions[3 * b + 2] + m.positions[3 * c + 2]) / 3.0f;
  };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < lon; ++j) {
      const uint32_t a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      // Wound so that the inward normal is the triangle's front (the order does not change PRT).
      if (cz(a, c, b) <= 0.8f) m.indices.insert(m.indices.end(), {a, c, b});
      if (cz(a, d, c) <= 0.8f) m.indices.insert(m.indices.end(), {a, d, c});
    }
  return m;
}

struct Bake {
  const char* label;
  prt_transport_type type;
  uint32_t samples;
  int bounces;  // PRT_BOUNCES_AUTO for auto
  float albedo;
  double target_error;
};

struct Result {
  double seconds = 0, error = 0, tail = 0;
  uint64_t rays = 0;
  int bounces = 0;
  long peak_kb = 0;
  bool ok = false;
};

Result run_child(const Mesh& m, const Bake& b) {
  Result r;
  long peak_kb = 0;
  r.ok = prt_bench::in_child(
      [&] {
        prt_context* ctx = nullptr;
        prt_scene* scene = nullptr;
        prt_mesh_desc md = {sizeof md};
        md.positions = m.positions.data();
        md.normals = m.normals.data();
        md.vertex_count = m.positions.size() / 3;
        md.indices = m.indices.data();
        md.triangle_count = m.indices.size() / 3;
        if (prt_context_create(nullptr, &ctx) != PRT_OK || prt_scene_create(ctx, &scene) != PRT_OK ||
            prt_scene_add_mesh(scene, &md, nullptr) != PRT_OK || prt_scene_commit(scene) != PRT_OK) {
          std::fprintf(stderr, "bench_enclosure: %s\n", prt_last_error(ctx));
          _exit(1);
        }
        prt_bake_desc d = {sizeof d};
        d.order = 2;
        d.type = b.type;
        d.samples = b.samples;
        d.bounces = b.bounces;
        d.target_error = b.target_error;
        d.seed = 1;
        d.albedo[0] = d.albedo[1] = d.albedo[2] = b.albedo;
        prt_transport* t = nullptr;
        const auto t0 = std::chrono::steady_clock::now();
        if (prt_bake(scene, &d, &t) != PRT_OK) {
          std::fprintf(stderr, "bench_enclosure: %s: %s\n", b.label, prt_last_error(ctx));
          _exit(1);
        }
        Result c;
        c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        prt_bake_stats s = {sizeof s};
        prt_transport_stats(t, &s);
        c.error = s.estimated_error, c.tail = s.bounce_tail, c.rays = s.rays, c.bounces = s.bounces;
        c.ok = true;
        return c;
      },
      &r, &peak_kb);
  r.peak_kb = peak_kb;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const uint32_t samples = argc > 1 ? uint32_t(std::atoi(argv[1])) : 2048;
  const int rings = argc > 2 ? std::atoi(argv[2]) : 68;
  const Mesh m = enclosure(rings);
  std::printf("# bench_enclosure: prt %s, a closed sphere of %zu vertices and %zu triangles (normals inward) with a "
              "port of 10%% of its area, constant environment, order 2, seed 1\n\n",
              prt_version(), m.positions.size() / 3, m.indices.size() / 3);
  const Bake bakes[] = {
      {"shadowed, fixed samples", PRT_TRANSPORT_SHADOWED, samples, 0, 0.5f, 0},
      {"interreflected, fixed samples, --bounces 1", PRT_TRANSPORT_INTERREFLECTED, samples, 1, 0.5f, 0},
      {"interreflected, fixed samples, --bounces 4", PRT_TRANSPORT_INTERREFLECTED, samples, 4, 0.5f, 0},
      {"shadowed, --target-error 1e-2", PRT_TRANSPORT_SHADOWED, 0, 0, 0.5f, 1e-2},
      {"--bounces auto --target-error 1e-2, albedo 0.5", PRT_TRANSPORT_INTERREFLECTED, 0, PRT_BOUNCES_AUTO, 0.5f, 1e-2},
      {"--bounces auto --target-error 1e-2, albedo 0.9", PRT_TRANSPORT_INTERREFLECTED, 0, PRT_BOUNCES_AUTO, 0.9f, 1e-2},
      {"shadowed --target-error 3e-3", PRT_TRANSPORT_SHADOWED, 0, 0, 0.5f, 3e-3},
      {"--bounces auto --target-error 3e-3, albedo 0.9", PRT_TRANSPORT_INTERREFLECTED, 0, PRT_BOUNCES_AUTO, 0.9f, 3e-3},
  };
  std::printf("| bake | samples | rays | bounces | estimated error | bounce tail | time (s) | peak RSS (MiB) |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  std::vector<Result> results;
  for (const Bake& b : bakes) {
    const Result r = run_child(m, b);
    results.push_back(r);
    if (!r.ok) {
      const char* cap = std::getenv("PRT_BENCH_CHILD_SECONDS");
      if (cap)
        std::printf("| %s | not done in %s s (PRT_BENCH_CHILD_SECONDS) |\n", b.label, cap);
      else
        std::printf("| %s | failed |\n", b.label);
      continue;
    }
    std::printf("| %s | %s | %.1f M | %d | %.2e | %s | %.2f | %ld |\n", b.label,
                b.samples ? std::to_string(b.samples).c_str() : "adaptive", double(r.rays) / 1e6, r.bounces, r.error,
                r.tail >= 0 ? (std::to_string(r.tail).substr(0, 8)).c_str() : "-", r.seconds, r.peak_kb / 1024);
    std::fflush(stdout);
  }
  if (results[1].ok && results[2].ok)
    std::printf("\nper bounce (B = 4 against B = 1, / 3): %.3f s; the direct pass with closest hits (B = 1 "
                "against shadowed, less one bounce): %.2f s\n",
                (results[2].seconds - results[1].seconds) / 3,
                results[1].seconds - results[0].seconds - (results[2].seconds - results[1].seconds) / 3);
  return 0;
}
