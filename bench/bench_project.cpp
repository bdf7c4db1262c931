// Projection throughput: prt_env_project_cube on the OpenCL device (PoCL by default) against a
// plain single-threaded C++ loop of the same math (the same SH recurrence, in double, summed
// in double), measured in the same run. Prints a Markdown table; `make bench` runs it.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "env/cube.hpp"
#include "prt.h"
#include "sh/sh.hpp"

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <typename F>
double median_time(int reps, F&& f) {
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(seconds_since(t0));
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// The baseline a user would write: per texel, direction, basis, accumulate.
std::vector<double> baseline(const std::vector<float> pix[6], int w, int order) {
  const int n = prt::sh_count(order);
  std::vector<double> out(3 * size_t(n), 0.0), y(n);
  const std::vector<double> sa = prt::cube_solid_angles(w);
  for (int f = 0; f < 6; ++f)
    for (int py = 0; py < w; ++py)
      for (int px = 0; px < w; ++px) {
        const auto d = prt::cube_texel_direction(PRT_LAYOUT_GL, f, px, py, w);
        prt::sh_eval_unit(order, d[0], d[1], d[2], y.data());
        const size_t t = size_t(py) * w + px;
        const float* c = pix[f].data() + 3 * t;
        for (int k = 0; k < n; ++k)
          for (int ch = 0; ch < 3; ++ch) out[3 * k + ch] += y[k] * double(c[ch]) * sa[t];
      }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const int w = argc > 1 ? std::atoi(argv[1]) : 512;
  prt_context* ctx = nullptr;
  if (prt_context_create(nullptr, &ctx) != PRT_OK) {
    std::fprintf(stderr, "bench_project: %s\n", prt_last_error(nullptr));
    return 1;
  }
  prt_device_info info = {sizeof info};
  prt_context_device(ctx, &info);

  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0.0f, 4.0f);
  std::vector<float> pix[6];
  prt_image faces[6];
  for (int f = 0; f < 6; ++f) {
    pix[f].resize(size_t(w) * w * 3);
    for (float& v : pix[f]) v = u(rng);
    faces[f] = {pix[f].data(), w, w, 3, 0};
  }

  std::printf("Projection of a 6 x %d^2 cube map (random RGB), median of 3 runs\n", w);
  std::printf("device: %s / %s (%d compute units)\n\n", info.platform_name, info.device_name, info.compute_units);
  std::printf("| order | prt (OpenCL, float basis) | prt (OpenCL, double basis) | C++ loop, 1 thread | speed-up (float) | max rel. diff (float) | max rel. diff (double) |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (int order : {2, 8, 16}) {
    const int n = prt_sh_count(order);
    std::vector<double> ours(3 * size_t(n)), ours_d(3 * size_t(n)), ref;
    prt_project_desc d = {sizeof d};
    d.order = order;
    prt_env_project_cube(ctx, faces, &d, ours.data());  // warm-up: kernel compile, caches
    const double t_f = median_time(3, [&] { prt_env_project_cube(ctx, faces, &d, ours.data()); });
    d.precision = PRT_PRECISION_DOUBLE;
    const double t_d = info.has_fp64 ? median_time(3, [&] { prt_env_project_cube(ctx, faces, &d, ours_d.data()); }) : 0.0;
    const double t_b = median_time(order >= 16 ? 1 : 3, [&] { ref = baseline(pix, w, order); });
    // Differences relative to L00 (the map's energy scale), against the double C++ loop.
    double diff = 0, diff_d = 0;
    for (size_t i = 0; i < ref.size(); ++i) {
      diff = std::max(diff, std::abs(ours[i] - ref[i]) / std::abs(ref[0]));
      diff_d = std::max(diff_d, std::abs(ours_d[i] - ref[i]) / std::abs(ref[0]));
    }
    char dd[32] = "-";
    if (info.has_fp64) std::snprintf(dd, sizeof dd, "%.1e", diff_d);
    std::printf("| %d | %.3f s | %.3f s | %.3f s | %.1fx | %.1e | %s |\n", order, t_f, t_d, t_b, t_b / t_f, diff, dd);
  }
  prt_context_destroy(ctx);
  return 0;
}
