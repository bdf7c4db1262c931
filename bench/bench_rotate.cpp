// bench_rotate: the cost of rotating one environment's SH (3 channels) by prt_sh_rotate, at
// orders 2, 8 and 32, against google/spherical-harmonics' Rotation::Create + Apply measured in
// the same run when it is built in (cmake -DPRT_GOOGLE_SH_DIR=<checkout of
// github.com/google/spherical-harmonics>; Eigen 3 from libeigen3-dev). Reports the median
// nanoseconds per call over repeated batches and the page faults per call (a per-call
// allocation of a large scratch shows there).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "prt.h"

#ifdef PRT_HAVE_GOOGLE_SH
#include "sh/spherical_harmonics.h"
#endif

namespace {

long minor_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

template <class F>
double median_ns(F&& f, int calls) {
  std::vector<double> batches;
  for (int b = 0; b < 15; ++b) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < calls; ++i) f(i);
    batches.push_back(std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / calls);
  }
  std::sort(batches.begin(), batches.end());
  return batches[batches.size() / 2];
}

volatile double g_sink = 0;

}  // namespace

int main() {
  std::printf("# bench_rotate: one environment's SH (3 channels), rotated by a new rotation each call\n\n");
#ifdef PRT_HAVE_GOOGLE_SH
  std::printf("| order | prt_sh_rotate ns | faults/call | whole matrix (a vector per call) + apply ns | faults/call | google Create+Apply(Array3f) ns | google Create+3 Apply(double) ns | prt / google (Array3f) |\n|---|---|---|---|---|---|---|---|\n");
#else
  std::printf("| order | prt_sh_rotate ns | faults/call | whole matrix (a vector per call) + apply ns | faults/call |\n|---|---|---|---|---|\n");
#endif
  for (int order : {2, 8, 32}) {
    const int n = prt_sh_count(order);
    const int calls = order == 2 ? 20000 : order == 8 ? 2000 : 40;
    std::vector<double> in(3 * size_t(n)), out(in.size());
    for (size_t i = 0; i < in.size(); ++i) in[i] = std::sin(double(i) * 0.7) / double(1 + i / 3);
    std::vector<double> rotations;
    for (int i = 0; i < 64; ++i) {
      double r[9];
      prt_rotation_axis_angle(std::sin(i * 1.3), std::cos(i * 0.7), 0.5, 7.0 * i + 3.0, r);
      rotations.insert(rotations.end(), r, r + 9);
    }
    const long f0 = minor_faults();
    const double ours = median_ns(
        [&](int i) {
          prt_sh_rotate(order, 3, &rotations[9 * size_t(i % 64)], in.data(), out.data());
          g_sink = g_sink + out[0];
        },
        calls);
    const double faults = double(minor_faults() - f0) / (15.0 * calls);
    // What prt_sh_rotate did before this change: the whole matrix into a vector allocated per call,
    // then applied band by band.
    const long f1 = minor_faults();
    const double matrix = median_ns(
        [&](int i) {
          std::vector<double> blocks(size_t(prt_sh_rotation_size(order)));
          prt_sh_rotation_matrix(order, &rotations[9 * size_t(i % 64)], blocks.data());
          size_t off = 0;
          for (int l = 0; l <= order; ++l) {
            const size_t n = size_t(2 * l + 1), k0 = size_t(l) * size_t(l);
            for (size_t a = 0; a < n; ++a)
              for (size_t c = 0; c < 3; ++c) {
                double sum = 0.0;
                for (size_t b = 0; b < n; ++b) sum += blocks[off + a * n + b] * in[3 * (k0 + b) + c];
                out[3 * (k0 + a) + c] = sum;
              }
            off += n * n;
          }
          g_sink = g_sink + out[0];
        },
        calls);
    const double matrix_faults = double(minor_faults() - f1) / (15.0 * calls);
#ifdef PRT_HAVE_GOOGLE_SH
    std::vector<Eigen::Quaterniond> quats;
    for (int i = 0; i < 64; ++i) {
      const double* r = &rotations[9 * size_t(i)];
      Eigen::Matrix3d m;
      m << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
      quats.emplace_back(m);
    }
    std::vector<Eigen::Array3f> g3(static_cast<size_t>(n)), g3out;
    std::vector<double> gc[3], gcout(static_cast<size_t>(n));
    for (size_t k = 0; k < size_t(n); ++k) {
      g3[k] = Eigen::Array3f(float(in[3 * k]), float(in[3 * k + 1]), float(in[3 * k + 2]));
      for (int c = 0; c < 3; ++c) gc[c].push_back(in[3 * k + size_t(c)]);
    }
    const double google3 = median_ns(
        [&](int i) {
          auto rot = sh::Rotation::Create(order, quats[size_t(i % 64)]);
          rot->Apply(g3, &g3out);
          g_sink = g_sink + g3out[0](0);
        },
        calls);
    const double googled = median_ns(
        [&](int i) {
          auto rot = sh::Rotation::Create(order, quats[size_t(i % 64)]);
          for (int c = 0; c < 3; ++c) rot->Apply(gc[c], &gcout);
          g_sink = g_sink + gcout[0];
        },
        calls);
    std::printf("| %d | %.0f | %.2f | %.0f | %.2f | %.0f | %.0f | %.2f |\n", order, ours, faults, matrix, matrix_faults, google3,
                googled, ours / google3);
#else
    std::printf("| %d | %.0f | %.2f | %.0f | %.2f |\n", order, ours, faults, matrix, matrix_faults);
#endif
  }
  return 0;
}
