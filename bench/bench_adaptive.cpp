// Accuracy as the knob (issue: target error), in one run per mesh: the relative RMS error of
// shadowed transport (order 2, geometric units) against a converged reference, and the bake
// time, for
//   - the homework's method: stratified sampler, plain estimator, N = 256 .. 16384;
//   - prt 0.2's default: spherical Fibonacci over the sphere with the control variate;
//   - the hemisphere samplers (uniform, cosine) with the control variate, fixed N;
//   - --target-error E (the default sampler) for E = 3e-2 .. 1e-3;
// with each bake's own estimated error (is the estimate honest?), its rays and exact
// vertices. Writes bench/results/adaptive.csv (plot: bench/plot_adaptive.py) and prints the
// time each method needs to reach 1e-2, 3e-3 and 1e-3 (log-log interpolation between
// measured points) and the ratios against the homework's method.
//
// The reference: 2^18 samples per vertex (cosine, control variate, double, another seed),
// cached in the build folder (bench-cache/) since it takes minutes; its own estimated error
// is printed (it must be far below the errors measured).
//
// Usage: bench_adaptive [mesh ...] [--out DIR] [--quick]
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "prt.hpp"
#include "shadowed_bake.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using prt::check;

using bench::Result;

Result bake(prt_context* ctx, prt_scene* scene, prt_sampler sampler, prt_estimator est, uint32_t n, double target,
            uint64_t seed = 1, prt_precision precision = PRT_PRECISION_FLOAT) {
  bench::Options o;
  o.sampler = sampler, o.estimator = est, o.samples = n, o.target_error = target, o.seed = seed, o.precision = precision;
  return bench::bake_shadowed(ctx, scene, o);
}

double rel_error(const std::vector<float>& a, const std::vector<float>& ref) {
  double e = 0, n = 0;
  for (size_t i = 0; i < a.size(); ++i) e += (double(a[i]) - ref[i]) * (double(a[i]) - ref[i]), n += double(ref[i]) * ref[i];
  return std::sqrt(e / n);
}

std::string base_name(const std::string& p) {
  std::string b = p.substr(p.find_last_of('/') + 1);
  return b.substr(0, b.find('.'));
}

struct Point {
  double seconds, error;
};

// The time to reach `e` on a curve of (time, error) points: log-log interpolation between the
// two points around it; NaN when the curve does not reach it.
double time_to(std::vector<Point> pts, double e) {
  std::sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) { return a.seconds < b.seconds; });
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    const Point &a = pts[i], &b = pts[i + 1];
    if (a.error >= e && b.error <= e && a.error > b.error) {
      const double f = std::log(a.error / e) / std::log(a.error / b.error);
      return std::exp(std::log(a.seconds) + f * std::log(b.seconds / a.seconds));
    }
  }
  for (const Point& p : pts)
    if (p.error <= e) return p.seconds;  // the first point is already below (an upper bound)
  return NAN;
}

}  // namespace

int main(int argc, char** argv) try {
  std::vector<std::string> meshes;
  std::string out = PRT_SOURCE_DIR "/bench/results";
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--out") && i + 1 < argc) out = argv[++i];
    else if (!std::strcmp(argv[i], "--quick")) quick = true;
    else meshes.push_back(argv[i]);
  }
  if (meshes.empty())
    meshes = {PRT_SOURCE_DIR "/tests/data/meshes/bunny_5k.obj", PRT_SOURCE_DIR "/tests/data/games202/mary.obj",
              PRT_SOURCE_DIR "/tests/data/meshes/cornell_box_tess.obj", PRT_SOURCE_DIR "/tests/data/meshes/teapot_1k.obj"};
  std::printf("# bench_adaptive: accuracy as the knob\n\n"
              "Written by `make bench` (bench/bench_adaptive.cpp; plot: bench/results/adaptive.png, data: adaptive.csv).\n"
              "Shadowed transport, order 2, geometric units, on this project's 2-core machine (PoCL CPU device). True\n"
              "error: relative RMS against a 2^18-sample reference (cosine, control variate, double, another seed).\n"
              "Estimated: the bake's own estimate (prt_bake_stats.estimated_error). Rays: all passes. Exact: vertices\n"
              "solved without rays. The times to an error are log-log interpolated between measured points; the\n"
              "last column is the homework method's time over this method's, measured in the same run. The ideal\n"
              "allocation gain is what a perfect per-vertex allocation could save over equal counts, from a fixed\n"
              "1024-sample bake's per-vertex variances (docs/accuracy.md).\n");
  prt_context* ctx = nullptr;
  check(prt_context_create(nullptr, &ctx), nullptr);
  std::FILE* csv = std::fopen((out + "/adaptive.csv").c_str(), "w");
  if (!csv) {
    std::fprintf(stderr, "bench_adaptive: cannot write %s/adaptive.csv\n", out.c_str());
    return 1;
  }
  std::fprintf(csv, "mesh,method,samples,target_error,seconds,relative_error,estimated_error,rays,exact_vertices,samples_mean,passes\n");
  mkdir("bench-cache", 0755);
  for (const std::string& mesh : meshes) {
    prt_scene* scene = nullptr;
    check(prt_scene_create(ctx, &scene), ctx);
    check(prt_scene_load_mesh(scene, mesh.c_str(), nullptr), ctx);
    check(prt_scene_commit(scene), ctx);
    size_t verts = 0;
    prt_scene_vertex_count(scene, &verts);
    const std::string name = base_name(mesh);
    const uint32_t ref_n = quick ? 1u << 15 : 1u << 18;
    const std::string cache = "bench-cache/" + name + ".ref" + std::to_string(ref_n) + ".f32";
    std::vector<float> ref(verts * 9);
    {
      std::ifstream f(cache, std::ios::binary);
      if (!f || !f.read(reinterpret_cast<char*>(ref.data()), std::streamsize(ref.size() * 4))) {
        const Result r = bake(ctx, scene, PRT_SAMPLER_COSINE, PRT_ESTIMATOR_CONTROL_VARIATE, ref_n, 0, 99, PRT_PRECISION_DOUBLE);
        ref = r.t;
        std::ofstream(cache, std::ios::binary).write(reinterpret_cast<const char*>(ref.data()), std::streamsize(ref.size() * 4));
        std::printf("reference %s: %u samples, %.1f s, estimated error %.2e\n", name.c_str(), ref_n, r.seconds,
                    r.stats.estimated_error);
      }
    }
    std::printf("\n## %s (%zu vertices), shadowed, order 2\n\n", name.c_str(), verts);
    std::printf("| method | N or E | time (s) | true error | estimated | est/true | rays | exact | mean N | passes |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
    std::map<std::string, std::vector<Point>> curves;
    auto row = [&](const char* method, uint32_t n, double target, const Result& r) {
      const double e = rel_error(r.t, ref);
      curves[method].push_back({r.seconds, e});
      std::fprintf(csv, "%s,%s,%u,%g,%.6f,%.6e,%.6e,%llu,%zu,%.1f,%d\n", name.c_str(), method, n, target, r.seconds, e,
                   r.stats.estimated_error, (unsigned long long)r.stats.rays, r.stats.exact_vertices, r.stats.samples_mean,
                   r.stats.passes);
      std::printf("| %s | %s | %.3f | %.2e | %.2e | %.2f | %.2f M | %zu | %.0f | %d |\n", method,
                  target > 0 ? (std::to_string(target).substr(0, 6)).c_str() : std::to_string(n).c_str(), r.seconds, e,
                  r.stats.estimated_error, r.stats.estimated_error / e, r.stats.rays / 1e6, r.stats.exact_vertices,
                  r.stats.samples_mean, r.stats.passes);
      std::fflush(stdout);
    };
    const std::vector<uint32_t> ns = quick ? std::vector<uint32_t>{256, 1024, 4096} : std::vector<uint32_t>{256, 1024, 4096, 16384};
    std::vector<uint32_t> hw = ns;
    if (!quick) hw.push_back(65536);  // the homework needs more to reach 1e-3
    for (uint32_t n : hw) row("homework: stratified/plain", n, 0, bake(ctx, scene, PRT_SAMPLER_STRATIFIED, PRT_ESTIMATOR_PLAIN, n, 0));
    for (uint32_t n : ns) row("prt 0.2: sphere fibonacci/cv", n, 0, bake(ctx, scene, PRT_SAMPLER_FIBONACCI, PRT_ESTIMATOR_CONTROL_VARIATE, n, 0));
    for (uint32_t n : ns) row("hemisphere fibonacci/cv", n, 0, bake(ctx, scene, PRT_SAMPLER_HEMISPHERE, PRT_ESTIMATOR_CONTROL_VARIATE, n, 0));
    for (uint32_t n : ns) row("cosine fibonacci/cv", n, 0, bake(ctx, scene, PRT_SAMPLER_COSINE, PRT_ESTIMATOR_CONTROL_VARIATE, n, 0));
    {
      // What a perfect allocation could save over equal counts, from a fixed bake's per-vertex
      // variances a_v n^-alpha: V (sum a)^(1/alpha) / (sum a^(1/(1+alpha)))^((1+alpha)/alpha).
      const Result r = bake(ctx, scene, PRT_SAMPLER_COSINE, PRT_ESTIMATOR_CONTROL_VARIATE, 1024, 0);
      for (double alpha : {1.0, 1.5}) {
        double sa = 0, sr = 0;
        size_t v_count = 0;
        for (size_t v = 0; v < verts; ++v) {
          double a = 0;
          for (int k = 0; k < 9; ++k) a += double(r.se[9 * v + k]) * r.se[9 * v + k];
          if (a <= 0) continue;
          ++v_count, sa += a, sr += std::pow(a, 1 / (1 + alpha));
        }
        std::printf("| ideal allocation gain (alpha %.1f, %zu vertices with variance) | %.2fx |\n", alpha, v_count,
                    double(v_count) * std::pow(sa, 1 / alpha) / std::pow(sr, (1 + alpha) / alpha));
      }
    }
    for (double e : {3e-2, 1e-2, 3e-3, 1e-3})
      row("target error (default)", 0, e, bake(ctx, scene, PRT_SAMPLER_DEFAULT, PRT_ESTIMATOR_DEFAULT, 0, e));
    std::printf("\n| method | time to 1e-2 (s) | time to 3e-3 (s) | time to 1e-3 (s) | homework / this at 3e-3 |\n|---|---|---|---|---|\n");
    const double hw3 = time_to(curves["homework: stratified/plain"], 3e-3);
    for (const auto& [method, pts] : curves) {
      const double a = time_to(pts, 1e-2), b = time_to(pts, 3e-3), c = time_to(pts, 1e-3);
      std::printf("| %s | %.3f | %.3f | %.3f | %.1fx |\n", method.c_str(), a, b, c, hw3 / b);
    }
    prt_scene_destroy(scene);
  }
  std::fclose(csv);
  prt_context_destroy(ctx);
  return 0;
} catch (const prt::Error& e) {
  std::fprintf(stderr, "bench_adaptive: %s\n", e.what());
  return 1;
}
