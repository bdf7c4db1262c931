// The OpenCL basis (kernels/sh.cl) against the host's double recurrence, in float and double,
// up to PRT_MAX_ORDER: the measurement behind the accuracy PRT_MAX_ORDER promises (prt.h).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "context/context.hpp"
#include "sh/sh.hpp"
#include "support.hpp"

namespace {

// Evaluates the kernel basis (channel R of sh_accumulate_rgb with v = (1, 0, 0)) at dirs.
template <typename Real>
std::vector<double> kernel_basis(prt_context* ctx, int order, const std::vector<double>& dirs) {
  return ctx->engine().sh_basis(order, dirs, sizeof(Real) == sizeof(double));
}

std::vector<double> test_directions() {
  std::mt19937 rng(11);
  std::normal_distribution<double> g;
  std::vector<double> dirs = {0, 0, 1, 0, 0, -1, 1, 0, 0, std::sin(1e-4), 0, std::cos(1e-4)};
  for (int i = 0; i < 200; ++i) {
    double x = g(rng), y = g(rng), z = g(rng), n = std::sqrt(x * x + y * y + z * z);
    dirs.insert(dirs.end(), {x / n, y / n, z / n});
  }
  return dirs;
}

double max_error(const std::vector<double>& basis, const std::vector<double>& dirs, int order) {
  const size_t coeffs = size_t(prt::sh_count(order));
  std::vector<double> ref(coeffs);
  double worst = 0;
  for (size_t i = 0; i < dirs.size() / 3; ++i) {
    prt::sh_eval_unit(order, dirs[3 * i], dirs[3 * i + 1], dirs[3 * i + 2], ref.data());
    for (size_t c = 0; c < coeffs; ++c) worst = std::max(worst, std::abs(basis[i * coeffs + c] - ref[c]));
  }
  return worst;
}

}  // namespace

TEST_CASE("kernel SH basis matches the host recurrence up to PRT_MAX_ORDER", "[sh][kernel][opencl]") {
  prt_test::Context ctx;
  const auto dirs = test_directions();
  // The float recurrence loses accuracy slowly with l (each band multiplies in a few rounding
  // errors of 6e-8); measured maxima over these directions (PoCL, AVX-512):
  //   l = 16: 3.2e-6, l = 32: 8.8e-6, l = 64: 5.6e-5 (|Y_lm| reaches sqrt((2l+1)/4pi) = 3.2
  // at l = 64, so that is 2e-5 relative). Double on the device: 2.6e-15, 7.1e-15, 1.8e-14.
  // The bounds are about twice the measurements; prt.h states them.
  struct Case {
    int order;
    double float_bound;
  };
  for (const Case c : {Case{16, 6.5e-6}, Case{32, 1.8e-5}, Case{PRT_MAX_ORDER, 1.2e-4}}) {
    const double ef = max_error(kernel_basis<float>(ctx, c.order, dirs), dirs, c.order);
    INFO("order " << c.order << ": float kernel max error " << ef);
    CHECK(ef < c.float_bound);
    if (ctx.ctx->engine().has_fp64()) {
      const double ed = max_error(kernel_basis<double>(ctx, c.order, dirs), dirs, c.order);
      INFO("order " << c.order << ": double kernel max error " << ed);
      // The same recurrence in double on the device: equal to rounding (fused multiply-adds
      // may differ), ~1e-15 * l.
      CHECK(ed < 1e-12);
    }
  }
}
