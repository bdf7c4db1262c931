// The transport bake's trade and throughput (issue: transport bake), in one run:
//  1. error against time: RMS error of shadowed transport (order 2) against a converged
//     reference (2^18 samples, fibonacci + control variate, double) for every sampler x
//     estimator (and float/double for the default pair) at N = 64 .. 65536, with the time of
//     each bake; written to bench/results/bake_trade.csv (plot: bench/plot_trade.py);
//  2. the self-hit offset: the occluded fraction against the ray offset;
//  3. throughput: the bake's rays per second against Embree's raw rtcOccluded1M on the same
//     rays, both on all cores;
//  4. the homework scene (tests/data/games202/prt.xml) at PRTSampleCount 100 and 4096.
// Usage: bench_bake [mesh] [results-dir]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "bake/sampler.hpp"
#include "context/context.hpp"
#include "prt.hpp"
#include "scene/scene.hpp"
#include "shadowed_bake.hpp"
#include "trace/embree.hpp"

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

using prt::check;  // prt.hpp: throws prt::Error, reported by main()

using bench::Result;

Result bake(prt_context* ctx, prt_scene* scene, prt_sampler sampler, prt_estimator est, uint32_t n,
            prt_precision precision, float offset = 0, uint64_t seed = 1) {
  bench::Options o;
  o.sampler = sampler, o.estimator = est, o.samples = n, o.precision = precision, o.ray_offset = offset, o.seed = seed;
  return bench::bake_shadowed(ctx, scene, o);
}

double rms(const std::vector<float>& a, const std::vector<float>& ref) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (double(a[i]) - ref[i]) * (double(a[i]) - ref[i]);
  return std::sqrt(s / double(a.size()));
}

// Embree alone on the rays a shadowed bake of n samples with `sampler` casts (same directions,
// offsets and cosine test), on all cores: the ceiling for the bake's ray throughput.
double raw_embree(const prt_scene& s, prt_sampler sampler, uint32_t n, size_t* rays_out) {
  const size_t verts = s.vertex_count();
  const double offset = 1e-5 * s.diagonal();  // the bake's default
  std::vector<std::vector<RTCRay>> rays(verts);
  size_t total = 0;
  std::vector<float> x(n), y(n), z(n), c(n);
  for (size_t v = 0; v < verts; ++v) {
    const float* p = &s.positions[3 * v];
    const float* nn = &s.normals[3 * v];
    if (prt::hemisphere_sampler(sampler)) prt::hemisphere_directions(sampler, n, 1, v, nn, x.data(), y.data(), z.data(), c.data());
    else prt::sample_directions(sampler, n, 1, v, x.data(), y.data(), z.data());
    for (uint32_t k = 0; k < n; ++k) {
      if (!(nn[0] * x[k] + nn[1] * y[k] + nn[2] * z[k] > 0)) continue;
      RTCRay r{};
      r.org_x = float(p[0] + offset * nn[0]), r.org_y = float(p[1] + offset * nn[1]), r.org_z = float(p[2] + offset * nn[2]);
      r.dir_x = x[k], r.dir_y = y[k], r.dir_z = z[k];
      r.tfar = INFINITY;
      r.mask = ~0u;
      rays[v].push_back(r);
    }
    total += rays[v].size();
  }
  *rays_out = total;
  const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  const auto t0 = Clock::now();
  std::vector<std::thread> pool;
  for (unsigned i = 0; i < threads; ++i)
    pool.emplace_back([&, i] {
      RTCIntersectContext ictx;
      rtcInitIntersectContext(&ictx);
      ictx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
      for (size_t v = i; v < verts; v += threads)
        rtcOccluded1M(prt::trace::embree_scene(*s.bvh), &ictx, rays[v].data(), unsigned(rays[v].size()), sizeof(RTCRay));
    });
  for (auto& t : pool) t.join();
  return since(t0);
}

}  // namespace

int main(int argc, char** argv) try {
  const std::string mesh = argc > 1 ? argv[1] : PRT_SOURCE_DIR "/tests/data/meshes/bunny_5k.obj";
  const std::string out = argc > 2 ? argv[2] : PRT_SOURCE_DIR "/bench/results";
  prt_context* ctx = nullptr;
  check(prt_context_create(nullptr, &ctx), nullptr);
  prt_scene* scene = nullptr;
  check(prt_scene_create(ctx, &scene), ctx);
  check(prt_scene_load_mesh(scene, mesh.c_str(), nullptr), ctx);
  check(prt_scene_commit(scene), ctx);
  size_t verts = 0;
  prt_scene_vertex_count(scene, &verts);
  std::printf("mesh: %s (%zu vertices), shadowed transport at order 2\n\n", mesh.c_str(), verts);

  // PRT_BENCH_THROUGHPUT=1: section 3 alone (while working on the ray path).
  const bool only_throughput = std::getenv("PRT_BENCH_THROUGHPUT") != nullptr;
  // 1. The trade.
  if (!only_throughput) {
  const uint32_t ref_n = 1u << 18;
  const Result ref = bake(ctx, scene, PRT_SAMPLER_FIBONACCI, PRT_ESTIMATOR_CONTROL_VARIATE, ref_n, PRT_PRECISION_DOUBLE, 0, 99);
  double ref_scale = 0;
  for (float v : ref.t) ref_scale += double(v) * v;
  ref_scale = std::sqrt(ref_scale / double(ref.t.size()));
  std::printf("reference: %u samples per vertex (fibonacci, control variate, double), %.1f s; RMS of T = %.4f\n\n",
              ref_n, ref.seconds, ref_scale);
  struct Config {
    const char* name;
    prt_sampler sampler;
    prt_estimator est;
    prt_precision precision;
  };
  const Config configs[] = {
      {"random/plain/float", PRT_SAMPLER_RANDOM, PRT_ESTIMATOR_PLAIN, PRT_PRECISION_FLOAT},
      {"random/cv/float", PRT_SAMPLER_RANDOM, PRT_ESTIMATOR_CONTROL_VARIATE, PRT_PRECISION_FLOAT},
      {"stratified/plain/float", PRT_SAMPLER_STRATIFIED, PRT_ESTIMATOR_PLAIN, PRT_PRECISION_FLOAT},
      {"stratified/cv/float", PRT_SAMPLER_STRATIFIED, PRT_ESTIMATOR_CONTROL_VARIATE, PRT_PRECISION_FLOAT},
      {"fibonacci/plain/float", PRT_SAMPLER_FIBONACCI, PRT_ESTIMATOR_PLAIN, PRT_PRECISION_FLOAT},
      {"fibonacci/cv/float", PRT_SAMPLER_FIBONACCI, PRT_ESTIMATOR_CONTROL_VARIATE, PRT_PRECISION_FLOAT},
      {"fibonacci/cv/double", PRT_SAMPLER_FIBONACCI, PRT_ESTIMATOR_CONTROL_VARIATE, PRT_PRECISION_DOUBLE},
  };
  FILE* csv = std::fopen((out + "/bake_trade.csv").c_str(), "w");
  if (!csv) {
    std::fprintf(stderr, "bench_bake: cannot write %s/bake_trade.csv\n", out.c_str());
    return 1;
  }
  std::fprintf(csv, "config,samples,seconds,rms_error,relative_rms_error\n");
  std::printf("| config | N | time (s) | RMS error | relative | error x sqrt(time) |\n|---|---|---|---|---|---|\n");
  for (const Config& c : configs)
    for (uint32_t n : {64u, 256u, 1024u, 4096u, 16384u, 65536u}) {
      const Result r = bake(ctx, scene, c.sampler, c.est, n, c.precision);
      const double e = rms(r.t, ref.t);
      std::fprintf(csv, "%s,%u,%.6f,%.6e,%.6e\n", c.name, n, r.seconds, e, e / ref_scale);
      std::printf("| %s | %u | %.3f | %.3e | %.2e | %.2e |\n", c.name, n, r.seconds, e, e / ref_scale,
                  e * std::sqrt(r.seconds));
      std::fflush(stdout);
    }
  std::fclose(csv);

  // 2. The self-hit offset: occluded fraction (1 - G00 / closed form) against the offset.
  std::printf("\n| ray offset (x diagonal) | mean occluded fraction |\n|---|---|\n");
  for (float off : {1e-9f, 1e-7f, 1e-6f, 1e-5f, 1e-4f, 1e-3f, 1e-2f}) {
    const Result r = bake(ctx, scene, PRT_SAMPLER_FIBONACCI, PRT_ESTIMATOR_PLAIN, 1024, PRT_PRECISION_FLOAT, off);
    double occluded = 0;
    for (size_t v = 0; v < verts; ++v) occluded += 1.0 - r.t[9 * v] / (3.14159265358979 * 0.28209479177387814);
    std::printf("| %.0e | %.5f |\n", double(off), occluded / double(verts));
  }

  }  // sections 1 and 2

  // 3. Throughput against Embree alone: the default bake (cosine hemisphere, control variate)
  // and the plain estimator on prt 0.2's sphere sampler (which sums every unoccluded sample).
  const uint32_t tn = 4096;
  bake(ctx, scene, PRT_SAMPLER_COSINE, PRT_ESTIMATOR_CONTROL_VARIATE, 8, PRT_PRECISION_FLOAT);  // the engine is made
  for (const auto& [label, sampler, est] : {std::tuple{"default (cosine hemisphere, control variate)", PRT_SAMPLER_COSINE, PRT_ESTIMATOR_CONTROL_VARIATE},
                                           std::tuple{"sphere fibonacci, plain", PRT_SAMPLER_FIBONACCI, PRT_ESTIMATOR_PLAIN}}) {
    size_t rays = 0;
    const double t_raw = raw_embree(*scene, sampler, tn, &rays);
    const Result r = bake(ctx, scene, sampler, est, tn, PRT_PRECISION_FLOAT);
    // The bake casts no rays from exact vertices: its rate is of the rays it cast.
    const double raw_rate = rays / t_raw, bake_rate = double(r.stats.rays) / r.seconds;
    std::printf("\nthroughput at %u samples, %s: Embree rtcOccluded1M alone %zu rays in %.3f s (%.1f Mrays/s); "
                "whole bake %llu rays in %.3f s (%.1f Mrays/s, %.0f%% of Embree's rate)\n",
                tn, label, rays, t_raw, raw_rate / 1e6, (unsigned long long)r.stats.rays, r.seconds, bake_rate / 1e6,
                100.0 * bake_rate / raw_rate);
  }
  prt_scene_destroy(scene);
  if (only_throughput) {
    prt_context_destroy(ctx);
    return 0;
  }

  // 4. The homework scene, as `prt bake prt.xml` does it (minus writing files).
  prt_homework_scene hs = {sizeof hs};
  check(prt_homework_scene_read(ctx, PRT_SOURCE_DIR "/tests/data/games202/prt.xml", &hs), ctx);
  for (uint32_t n : {100u, 4096u}) {
    const auto t0 = Clock::now();
    prt_project_desc p = {sizeof p};
    p.order = 2;
    p.layout = PRT_LAYOUT_GAMES202;
    p.ldr = PRT_LDR_GAMMA22;
    double light[27];
    check(prt_env_project_file(ctx, hs.cubemap, &p, light), ctx);
    check(prt_scene_create(ctx, &scene), ctx);
    check(prt_scene_load_mesh(scene, hs.mesh, nullptr), ctx);
    check(prt_scene_commit(scene), ctx);
    const Result hr = bake(ctx, scene, PRT_SAMPLER_STRATIFIED, PRT_ESTIMATOR_DEFAULT, n, PRT_PRECISION_FLOAT);
    prt_scene_destroy(scene);
    std::printf("homework scene (mary.obj), PRTSampleCount %u: %.3f s in all (bake %.3f s)\n", n, since(t0), hr.seconds);
  }
  prt_context_destroy(ctx);
  return 0;
} catch (const prt::Error& e) {
  std::fprintf(stderr, "bench_bake: %s\n", e.what());
  return 1;
}
