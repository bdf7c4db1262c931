// Interreflection cost: bake time for B = 0 .. 4 bounces, as ratios to B = 0, and the peak
// memory of each bake (each runs in its own child process, so ru_maxrss is that bake's peak),
// on the homework scene (Mary) and on a ~70k-triangle mesh (the Stanford bunny); then the
// gather alone (compute::Engine::gather on resident hits) as hits per second beside the
// machine's memory bandwidth, measured in the same run by a STREAM-like copy.
// Usage: bench_interreflect [samples] [mesh...]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "child.hpp"
#include "compute/engine.hpp"
#include "context/context.hpp"
#include "prt.h"

namespace {

struct Run {
  double seconds = 0;
  long peak_kb = 0;
};

// In a child: load, commit, bake with B bounces; its time and peak RSS.
Run run_child(const std::string& mesh, int bounces, uint32_t samples) {
  Run r;
  const bool ok = prt_bench::in_child(
      [&] {
        prt_context* ctx = nullptr;
        prt_scene* scene = nullptr;
        if (prt_context_create(nullptr, &ctx) != PRT_OK || prt_scene_create(ctx, &scene) != PRT_OK ||
            prt_scene_load_mesh(scene, mesh.c_str(), nullptr) != PRT_OK || prt_scene_commit(scene) != PRT_OK) {
          std::fprintf(stderr, "bench_interreflect: %s\n", prt_last_error(ctx));
          _exit(1);
        }
        prt_bake_desc d = {sizeof d};
        d.order = 2;
        d.type = PRT_TRANSPORT_INTERREFLECTED;
        d.bounces = bounces;
        d.samples = samples;
        d.albedo[0] = d.albedo[1] = d.albedo[2] = 0.8f;
        prt_transport* t = nullptr;
        const auto t0 = std::chrono::steady_clock::now();
        if (prt_bake(scene, &d, &t) != PRT_OK) {
          std::fprintf(stderr, "bench_interreflect: %s\n", prt_last_error(ctx));
          _exit(1);
        }
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      },
      &r.seconds, &r.peak_kb);
  if (!ok) std::exit(1);
  return r;
}

// A STREAM-like copy on every core: GB/s of bytes read plus bytes written, best of 5.
double copy_bandwidth() {
  const size_t n = size_t(64) << 20;  // 256 MiB of floats each way
  std::vector<float> a(n, 1.0f), b(n, 0.0f);
  const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  double best = 1e30;
  for (int rep = 0; rep < 5; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < threads; ++t)
      pool.emplace_back([&, t] {
        const size_t lo = n * t / threads, hi = n * (t + 1) / threads;
        for (size_t i = lo; i < hi; ++i) b[i] = a[i];
      });
    for (auto& th : pool) th.join();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  if (b[n / 2] != 1.0f) std::exit(1);
  return 2.0 * double(n * sizeof(float)) / best / 1e9;
}

// The gather alone, on the context's engine: `hits` first hits over rows of 1024, their triangles
// random among a sphere-sized mesh's, a row of `row` values per vertex. Best of 3 after a warm-up
// (the kernel build).
void gather_against_bandwidth(size_t hits, int row) {
  prt_context* ctx = nullptr;
  if (prt_context_create(nullptr, &ctx) != PRT_OK) std::exit(1);
  const prt::compute::Engine& engine = ctx->engine();
  const size_t vertices = 9453, triangles = 18632, per_row = 1024, rows = hits / per_row;
  std::mt19937 rng(3);
  std::vector<uint32_t> tri(3 * triangles), offsets(rows + 1);
  for (auto& t : tri) t = uint32_t(rng() % vertices);
  std::vector<float> prev(vertices * size_t(row));
  for (auto& p : prev) p = float(rng() % 1000) / 1000.0f;
  std::vector<prt::compute::GatherHit> h(rows * per_row);
  for (size_t i = 0; i < h.size(); ++i) {
    const float u = float(rng() % 1000) / 2000.0f, v = float(rng() % 1000) / 2000.0f;
    h[i] = {uint32_t(rng() % triangles), u, v, 0.5f};
  }
  for (size_t r = 0; r <= rows; ++r) offsets[r] = uint32_t(r * per_row);
  const auto res = engine.resident(prt::compute::GatherInput{offsets.data(), h.data(), rows});
  const auto rt = engine.resident(tri.data(), tri.size());
  const auto rp = engine.resident(prev.data(), prev.size());
  double best = 1e30;
  for (int rep = 0; rep < 4; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<double> out = engine.gather(*res, 0, rows, *rt, *rp, row);
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (rep > 0) best = std::min(best, t);
    if (out.size() != rows * size_t(row)) std::exit(1);
  }
  const double bandwidth = copy_bandwidth();
  const double bytes = double(h.size()) * sizeof(prt::compute::GatherHit);  // the stream a bounce must read
  std::printf("| %s | %d | %.1f M | %.3f | %.0f M | %.2f | %.2f | %.0f%% |\n", engine.info().device_name, row,
              double(h.size()) / 1e6, best, double(h.size()) / best / 1e6, bytes / best / 1e9, bandwidth,
              100.0 * (bytes / bandwidth / 1e9) / best);
  prt_context_destroy(ctx);
}

}  // namespace

int main(int argc, char** argv) {
  const uint32_t samples = argc > 1 ? uint32_t(std::atoi(argv[1])) : 1024;
  std::vector<std::string> meshes;
  for (int i = 2; i < argc; ++i) meshes.push_back(argv[i]);
  if (meshes.empty()) meshes = {PRT_SOURCE_DIR "/tests/data/games202/mary.obj", PRT_SOURCE_DIR "/data/meshes/bunny.obj"};
  std::printf("Interreflection at order 2, %u samples per vertex, albedo 0.8, each bake in its own process, fastest of 3\n\n", samples);
  std::printf("| mesh | B | time (s) | time / time(B=0) | peak RSS (MiB) |\n|---|---|---|---|---|\n");
  for (const std::string& mesh : meshes) {
    double base = 0;
    for (int b = 0; b <= 4; ++b) {
      // The fastest of 3 runs: these 2 cores are shared and noisy, and the minimum is the
      // run least disturbed.
      Run r = run_child(mesh, b, samples);
      for (int rep = 1; rep < 3; ++rep) {
        const Run again = run_child(mesh, b, samples);
        r.seconds = std::min(r.seconds, again.seconds);
        r.peak_kb = std::max(r.peak_kb, again.peak_kb);
      }
      if (b == 0) base = r.seconds;
      const std::string name = mesh.substr(mesh.find_last_of('/') + 1);
      std::printf("| %s | %d | %.3f | %.2f | %.0f |\n", name.c_str(), b, r.seconds, r.seconds / base, r.peak_kb / 1024.0);
      std::fflush(stdout);
    }
  }
  std::printf("\nThe gather alone (one bounce's: each stored hit, 16 bytes, read once with every value of its row; "
              "the previous bounce's rows stay in cache), against a STREAM-like copy of the same run "
              "(GB/s read + written, every core). The limit is the hits' bytes over that bandwidth: "
              "the %% column is how close a bounce comes to it.\n\n");
  std::printf("| device | row | hits | seconds | hits/s | hit stream GB/s | copy GB/s | of the limit |\n"
              "|---|---|---|---|---|---|---|---|\n");
  for (int row : {9, 27}) gather_against_bandwidth(size_t(32) << 20, row);
  return 0;
}
