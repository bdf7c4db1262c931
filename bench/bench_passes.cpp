// Issue 25 section 2: what a target-error bake costs against the fixed bake that reaches the same
// true error, with passes that redraw (before: set_passes_redraw_for_tests(true)) and passes that
// add samples (after, the default: docs/accuracy.md section 3), in one run per mesh.
//
// Shadowed transport, order 2, geometric units, the default sampler (cosine) and estimator. True
// error: relative RMS against a 2^16-sample reference (cosine, control variate, double, seed 99,
// cached in bench-cache/), its own estimated variance subtracted. The fixed bakes (the lattice,
// N = 256 .. 16384 in steps of sqrt 2) give cost against true error; a target bake's ratio is its
// rays (and time) over the fixed curve's, log-log interpolated at the target bake's true error
// (extrapolated from the last two points below the curve, marked "~").
//
// --bias S: the mean over S seeds of the target bake at 1e-2 (after) against the reference: the
// relative RMS of the mean's error against what S unbiased bakes would leave, and the signed
// relative bias of sum_v T_v,00 with its standard error over the seeds.
//
// Usage: bench_passes [mesh ...] [--bias S] [--repeat R]
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "bake/bake.hpp"
#include "prt.hpp"
#include "shadowed_bake.hpp"

namespace {

using bench::Result;

int g_repeat = 1;  // --repeat R: each bake's time is the least of R runs

Result bake(prt_context* ctx, prt_scene* scene, uint32_t n, double target, uint64_t seed = 1,
            prt_sampler sampler = PRT_SAMPLER_DEFAULT, prt_precision precision = PRT_PRECISION_FLOAT) {
  bench::Options o;
  o.sampler = sampler, o.samples = n, o.target_error = target, o.seed = seed, o.precision = precision;
  Result r = bench::bake_shadowed(ctx, scene, o);
  for (int i = 1; i < g_repeat; ++i) r.seconds = std::min(r.seconds, bench::bake_shadowed(ctx, scene, o).seconds);
  return r;
}

std::string base_name(const std::string& p) {
  std::string b = p.substr(p.find_last_of('/') + 1);
  return b.substr(0, b.find('.'));
}

struct Point {
  double cost, seconds, error;
};

// The cost (rays or seconds) of the fixed curve at error e: log-log interpolation; NaN outside.
double at(const std::vector<Point>& pts, double e, bool seconds) {
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    const Point &a = pts[i], &b = pts[i + 1];
    if (a.error >= e && b.error <= e && a.error > b.error) {
      const double f = std::log(a.error / e) / std::log(a.error / b.error);
      const double ca = seconds ? a.seconds : a.cost, cb = seconds ? b.seconds : b.cost;
      return std::exp(std::log(ca) + f * std::log(cb / ca));
    }
  }
  // Below the curve's last point: extrapolated from its last two (marked in the table).
  if (pts.size() >= 2 && e < pts.back().error) {
    const Point &a = pts[pts.size() - 2], &b = pts.back();
    const double f = std::log(a.error / e) / std::log(a.error / b.error);
    const double ca = seconds ? a.seconds : a.cost, cb = seconds ? b.seconds : b.cost;
    return -std::exp(std::log(ca) + f * std::log(cb / ca));  // negative: extrapolated
  }
  return NAN;
}

}  // namespace

int main(int argc, char** argv) try {
  std::vector<std::string> meshes;
  int bias_seeds = 0;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--bias") && i + 1 < argc) bias_seeds = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) g_repeat = std::max(1, std::atoi(argv[++i]));
    else meshes.push_back(argv[i]);
  }
  if (meshes.empty())
    meshes = {PRT_SOURCE_DIR "/tests/data/meshes/teapot_1k.obj", PRT_SOURCE_DIR "/tests/data/meshes/bunny_5k.obj"};
  if (bias_seeds > 0)
    std::printf("\nBias of the reused pilot (bench_passes --bias %d): the mean of %d target bakes at 1e-2 (seeds\n"
                "1000 ..) against the reference; \"expected without bias\" is one bake's mean squared true error\n"
                "over %d.\n",
                bias_seeds, bias_seeds, bias_seeds);
  else
    std::printf("\n# bench_passes: passes that add samples (issue 25 section 2)\n\n"
                "Written by `make bench` (bench/bench_passes.cpp, run from the build folder). Shadowed, order 2,\n"
                "geometric units, the default sampler (cosine) and estimator. True error: relative RMS against a\n"
                "2^16-sample reference (cosine, control variate, double, seed 99), its own estimated variance\n"
                "subtracted. A target bake's ratio is its rays (time) over the fixed lattice bake's at the target\n"
                "bake's true error, log-log interpolated on the fixed curve (N = 256 .. 16384 in steps of sqrt 2;\n"
                "`~`: extrapolated from its last two points). before: the passes redraw\n"
                "(set_passes_redraw_for_tests(true), the bake before they added samples, the same bytes); after:\n"
                "the passes add samples (the default). Times: the least of %d run(s).\n",
                g_repeat);
  prt_context* ctx = nullptr;
  prt::check(prt_context_create(nullptr, &ctx), nullptr);
  mkdir("bench-cache", 0755);
  for (const std::string& mesh : meshes) {
    prt_scene* scene = nullptr;
    prt::check(prt_scene_create(ctx, &scene), ctx);
    prt::check(prt_scene_load_mesh(scene, mesh.c_str(), nullptr), ctx);
    prt::check(prt_scene_commit(scene), ctx);
    size_t verts = 0;
    prt_scene_vertex_count(scene, &verts);
    const std::string name = base_name(mesh);
    const uint32_t ref_n = 1u << 16;
    const std::string cache = "bench-cache/" + name + ".ref" + std::to_string(ref_n) + ".f32";
    std::vector<float> ref(verts * 9), ref_se(verts * 9);
    {
      std::ifstream f(cache, std::ios::binary);
      if (!f || !f.read(reinterpret_cast<char*>(ref.data()), std::streamsize(ref.size() * 4)) ||
          !f.read(reinterpret_cast<char*>(ref_se.data()), std::streamsize(ref.size() * 4))) {
        const Result r = bake(ctx, scene, ref_n, 0, 99, PRT_SAMPLER_COSINE, PRT_PRECISION_DOUBLE);
        ref = r.t, ref_se = r.se;
        std::ofstream o(cache, std::ios::binary);
        o.write(reinterpret_cast<const char*>(ref.data()), std::streamsize(ref.size() * 4));
        o.write(reinterpret_cast<const char*>(ref_se.data()), std::streamsize(ref.size() * 4));
      }
    }
    double ref_t2 = 0, ref_v = 0;
    for (size_t i = 0; i < ref.size(); ++i) ref_t2 += double(ref[i]) * ref[i], ref_v += double(ref_se[i]) * ref_se[i];
    // The true relative RMS error, less the reference's own (estimated) variance.
    auto true_error = [&](const std::vector<float>& a) {
      double e = 0;
      for (size_t i = 0; i < a.size(); ++i) e += (double(a[i]) - ref[i]) * (double(a[i]) - ref[i]);
      return std::sqrt(std::max(0.0, e - ref_v) / ref_t2);
    };
    std::printf("\n## %s (%zu vertices), shadowed, order 2 (reference: %u samples, estimated error %.1e)\n\n",
                name.c_str(), verts, ref_n, std::sqrt(ref_v / ref_t2));
    if (bias_seeds > 0) {
      std::vector<double> mean(ref.size(), 0.0), s00;
      double e2 = 0, est2 = 0;
      for (int k = 0; k < bias_seeds; ++k) {
        const Result r = bake(ctx, scene, 0, 1e-2, uint64_t(1000 + k));
        double s = 0;
        for (size_t i = 0; i < ref.size(); ++i) mean[i] += r.t[i] / double(bias_seeds);
        for (size_t v = 0; v < verts; ++v) s += r.t[9 * v];
        s00.push_back(s);
        e2 += std::pow(true_error(r.t), 2) / bias_seeds, est2 += std::pow(r.stats.estimated_error, 2) / bias_seeds;
      }
      double e = 0, ref00 = 0, m00 = 0, v00 = 0;
      for (size_t i = 0; i < ref.size(); ++i) e += (mean[i] - ref[i]) * (mean[i] - ref[i]);
      for (size_t v = 0; v < verts; ++v) ref00 += ref[9 * v];
      for (double s : s00) m00 += s / bias_seeds;
      for (double s : s00) v00 += (s - m00) * (s - m00) / (bias_seeds - 1);
      const double mean_err = std::sqrt(std::max(0.0, e - ref_v) / ref_t2);
      std::printf("one bake's true error %.3e (estimated %.3e); the mean's %.3e against %.3e expected without bias "
                  "(ratio %.2f); sum_v T_00: relative bias %+.2e, standard error %.2e\n",
                  std::sqrt(e2), std::sqrt(est2), mean_err, std::sqrt(e2 / bias_seeds),
                  mean_err / std::sqrt(e2 / bias_seeds), (m00 - ref00) / ref00,
                  std::sqrt(v00 / bias_seeds) / std::abs(ref00));
      prt_scene_destroy(scene);
      continue;
    }
    std::printf("| bake | N or E | time (s) | rays | mean N | passes | true error | estimated | est/true | rays / fixed's | time / fixed's |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
    // A ratio over the fixed curve's cost; an extrapolated one (negative cost) marked "~".
    auto ratio = [](double r) {
      if (std::isnan(r)) return std::string();
      char b[32];
      std::snprintf(b, sizeof b, "%s%.2fx", r < 0 ? "~" : "", std::abs(r));
      return std::string(b);
    };
    auto line = [&](const char* what, const std::string& arg, const Result& r, double e, double rr, double tr) {
      std::printf("| %s | %s | %.3f | %.2f M | %.0f | %d | %.2e | %.2e | %.2f | %s | %s |\n", what, arg.c_str(), r.seconds,
                  r.stats.rays / 1e6, r.stats.samples_mean, r.stats.passes, e, r.stats.estimated_error,
                  r.stats.estimated_error / e, ratio(rr).c_str(), ratio(tr).c_str());
      std::fflush(stdout);
    };
    std::vector<Point> fixed;
    std::vector<uint32_t> ns;
    for (uint32_t n = 256; n <= 16384; n *= 2) ns.push_back(n), ns.push_back(uint32_t(std::lround(n * std::sqrt(2.0) / 32) * 32));
    ns.pop_back();
    for (uint32_t n : ns) {
      const Result r = bake(ctx, scene, n, 0);
      const double e = true_error(r.t);
      fixed.push_back({double(r.stats.rays), r.seconds, e});
      line("fixed (lattice)", std::to_string(n), r, e, NAN, NAN);
    }
    for (int mode : {-1, 0}) {
      prt::set_passes_redraw_for_tests(mode < 0);
      for (double target : {1e-2, 3e-3, 1e-3}) {
        const Result r = bake(ctx, scene, 0, target);
        const double e = true_error(r.t);
        char arg[32];
        std::snprintf(arg, sizeof arg, "%.0e", target);
        line(mode < 0 ? "target, passes redraw (before)" : "target, passes add (after)", arg, r, e,
             r.stats.rays / at(fixed, e, false), r.seconds / at(fixed, e, true));
      }
    }
    prt::set_passes_redraw_for_tests(false);
    prt_scene_destroy(scene);
  }
  prt_context_destroy(ctx);
  return 0;
} catch (const prt::Error& e) {
  std::fprintf(stderr, "bench_passes: %s\n", e.what());
  return 1;
}
