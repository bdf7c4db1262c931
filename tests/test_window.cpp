// Band windows against ringing, the ringing warning and the band energies (docs/lighting.md),
// through the public API, and `prt light --window/--bands/--order auto/--report`.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstddef>
#include <cstring>
#include <string>
#include <vector>

#include "prt.h"
#include "support.hpp"

using prt_test::Context;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A 2h x h lat-long image (conventions 2.2) of a "sun": radiance `sun` inside a
// cap of angular radius `radius` about the unit direction d, `sky` elsewhere.
std::vector<float> sun_latlong(int h, const double d[3], double radius, float sun, float sky) {
  const int w = 2 * h;
  std::vector<float> rgb(size_t(w) * h * 3);
  for (int row = 0; row < h; ++row)
    for (int col = 0; col < w; ++col) {
      const double phi = 2 * kPi * ((col + 0.5) / w - 0.5), elev = kPi * (0.5 - (row + 0.5) / h);
      const double x = std::cos(elev) * std::cos(phi), y = std::sin(elev), z = std::cos(elev) * std::sin(phi);
      const float v = x * d[0] + y * d[1] + z * d[2] > std::cos(radius) ? sun : sky;
      for (int c = 0; c < 3; ++c) rgb[(size_t(row) * w + col) * 3 + c] = v * (c == 0 ? 1.0f : c == 1 ? 0.8f : 0.5f);
    }
  return rgb;
}

const double kSunDir[3] = {0.48, 0.6, 0.64};  // unit: 0.2304 + 0.36 + 0.4096 = 1

struct Projection {
  std::vector<double> rgb;
  std::vector<std::string> warnings;
};

Projection project(prt_context* ctx, const std::vector<float>& pixels, int h, int order, prt_window window,
                   double width = 0, size_t size = sizeof(prt_project_desc)) {
  prt_image img = {pixels.data(), 2 * h, h, 3, 0};
  prt_project_desc d;
  std::memset(&d, 0, sizeof d);
  d.size = size;
  d.order = order;
  d.window = window;
  d.window_width = width;
  Projection p;
  p.rgb.assign(3 * size_t(prt_sh_count(order)), 0.0);
  REQUIRE(prt_env_project_latlong(ctx, &img, &d, p.rgb.data()) == PRT_OK);
  size_t n = 0;
  REQUIRE(prt_context_warning_count(ctx, &n) == PRT_OK);
  for (size_t i = 0; i < n; ++i) {
    const char* m = nullptr;
    REQUIRE(prt_context_warning(ctx, i, &m) == PRT_OK);
    p.warnings.push_back(m);
  }
  return p;
}

// The worst min_c / max_c of the reconstruction on the check grid.
double worst_ratio(int order, const std::vector<double>& rgb) {
  double lo[3], hi[3];
  REQUIRE(prt_light_range(order, rgb.data(), lo, hi) == PRT_OK);
  double worst = 1e300;
  for (int c = 0; c < 3; ++c) {
    REQUIRE(hi[c] > 0);
    worst = std::min(worst, lo[c] / hi[c]);
  }
  return worst;
}

std::vector<double> weighted(std::vector<double> rgb, int order, const std::vector<double>& w) {
  for (int l = 0; l <= order; ++l)
    for (int k = l * l; k < (l + 1) * (l + 1); ++k)
      for (int c = 0; c < 3; ++c) rgb[3 * k + c] *= w[l];
  return rgb;
}

}  // namespace

TEST_CASE("A sun rings without a window, and the warning names the window that removes it", "[window]") {
  Context ctx;
  const int h = 128;
  const std::vector<float> img = sun_latlong(h, kSunDir, 0.06, 2000.0f, 0.0f);
  for (int order : {4, 8, 16}) {
    INFO("order " << order);
    const Projection p = project(ctx, img, h, order, PRT_WINDOW_NONE);
    // A truncated delta-like source: the Gibbs lobes reach several percent of the peak.
    CHECK(worst_ratio(order, p.rgb) < -0.01);
    REQUIRE(p.warnings.size() == 1);
    CHECK(p.warnings[0].rfind("ringing: ", 0) == 0);
    CHECK(p.warnings[0].find("order-" + std::to_string(order)) != std::string::npos);
    CHECK(p.warnings[0].find("window nonneg removes it") != std::string::npos);
  }
  // A constant sky does not ring: no warning.
  const std::vector<float> sky = sun_latlong(32, kSunDir, 0.06, 1.0f, 1.0f);
  CHECK(project(ctx, sky, 32, 8, PRT_WINDOW_NONE).warnings.empty());
}

TEST_CASE("nonneg is the weakest heat-kernel window that leaves the sun non-negative", "[window]") {
  Context ctx;
  const int h = 128;
  const std::vector<float> img = sun_latlong(h, kSunDir, 0.06, 2000.0f, 0.0f);
  for (int order : {4, 8, 16}) {
    INFO("order " << order);
    const Projection raw = project(ctx, img, h, order, PRT_WINDOW_NONE);
    const Projection nn = project(ctx, img, h, order, PRT_WINDOW_NONNEG);
    CHECK(nn.warnings.empty());
    // prt.h's tolerance: min >= -1e-6 max per channel on the check grid.
    CHECK(worst_ratio(order, nn.rgb) >= -1e-6);
    // The same window from the raw light: its weights are exp(-t l(l+1)), and applying them
    // gives the projection's bits (one code path).
    std::vector<double> light = raw.rgb, w(order + 1);
    double t = 0;
    REQUIRE(prt_light_window(ctx, order, PRT_WINDOW_NONNEG, 0, light.data(), w.data(), &t) == PRT_OK);
    REQUIRE(t > 0);
    for (int l = 0; l <= order; ++l) CHECK(w[l] == Approx(std::exp(-t * l * (l + 1.0))).epsilon(1e-14));
    CHECK(std::memcmp(light.data(), nn.rgb.data(), light.size() * sizeof(double)) == 0);
    // Weakest: 2% less smoothing goes negative beyond the tolerance. (The bisection stops at a
    // relative 1e-7 of t, far inside 2%.)
    std::vector<double> weaker(order + 1);
    for (int l = 0; l <= order; ++l) weaker[l] = std::exp(-0.98 * t * l * (l + 1.0));
    CHECK(worst_ratio(order, weighted(raw.rgb, order, weaker)) < -1e-6);
    // L00 is the light's mean: no window changes it (w_0 = exp(0) = 1 exactly).
    for (int c = 0; c < 3; ++c) CHECK(nn.rgb[c] == raw.rgb[c]);
  }
}

TEST_CASE("hann and lanczos weights are their formulas, and no window changes L00", "[window]") {
  Context ctx;
  const int h = 64, order = 8;
  const std::vector<float> img = sun_latlong(h, kSunDir, 0.1, 500.0f, 1.0f);
  const Projection raw = project(ctx, img, h, order, PRT_WINDOW_NONE);
  for (double width : {0.0, 5.0, 12.5}) {
    const double W = width == 0 ? order : width;
    for (prt_window win : {PRT_WINDOW_HANN, PRT_WINDOW_LANCZOS}) {
      INFO("window " << int(win) << " width " << width);
      std::vector<double> light = raw.rgb, w(order + 1);
      double param = 0;
      REQUIRE(prt_light_window(ctx, order, win, width, light.data(), w.data(), &param) == PRT_OK);
      CHECK(param == W);
      for (int l = 0; l <= order; ++l) {
        const double x = kPi * l / (W + 1);
        const double expect = l > W ? 0.0 : win == PRT_WINDOW_HANN ? 0.5 * (1 + std::cos(x)) : l == 0 ? 1.0 : std::sin(x) / x;
        CHECK(w[l] == Approx(expect).margin(1e-15));
      }
      const Projection p = project(ctx, img, h, order, win, width);
      CHECK(std::memcmp(light.data(), p.rgb.data(), light.size() * sizeof(double)) == 0);
      for (int c = 0; c < 3; ++c) CHECK(p.rgb[c] == raw.rgb[c]);
      CHECK(p.warnings.empty());
    }
  }
}

TEST_CASE("window none is the projection of an old-size descriptor, bit for bit", "[window]") {
  Context ctx;
  const int h = 64;
  const std::vector<float> img = sun_latlong(h, kSunDir, 0.1, 500.0f, 1.0f);
  const size_t old_size = offsetof(prt_project_desc, window);  // prt.h before the window fields
  for (int order : {2, 8}) {
    const Projection now = project(ctx, img, h, order, PRT_WINDOW_NONE);
    const Projection old = project(ctx, img, h, order, PRT_WINDOW_NONE, 0, old_size);
    CHECK(std::memcmp(now.rgb.data(), old.rgb.data(), now.rgb.size() * sizeof(double)) == 0);
    // A window set beyond an old caller's size is not read.
    const Projection ignored = project(ctx, img, h, order, PRT_WINDOW_HANN, 0, old_size);
    CHECK(std::memcmp(now.rgb.data(), ignored.rgb.data(), now.rgb.size() * sizeof(double)) == 0);
  }
}

TEST_CASE("window arguments are checked, naming the field and value", "[window]") {
  Context ctx;
  std::vector<float> img(8 * 4 * 3, 1.0f);
  prt_image im = {img.data(), 8, 4, 3, 0};
  std::vector<double> out(9 * 3);
  prt_project_desc d = {sizeof d};
  d.order = 2;
  d.window = prt_window(7);
  CHECK(prt_env_project_latlong(ctx, &im, &d, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(std::string(prt_last_error(ctx)) == "window 7 is not a prt_window");
  d.window = PRT_WINDOW_NONE;
  d.window_width = 3;
  CHECK(prt_env_project_latlong(ctx, &im, &d, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(std::string(prt_last_error(ctx)).find("window_width is 3") != std::string::npos);
  d.window = PRT_WINDOW_HANN;
  d.window_width = -1;
  CHECK(prt_env_project_latlong(ctx, &im, &d, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(std::string(prt_last_error(ctx)).find("window_width is -1") != std::string::npos);
  d.window_width = NAN;
  CHECK(prt_env_project_latlong(ctx, &im, &d, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(prt_light_window(nullptr, 2, PRT_WINDOW_NONE, 0, out.data(), nullptr, nullptr) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(prt_light_window(ctx, 2, PRT_WINDOW_NONNEG, 0, nullptr, nullptr, nullptr) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(prt_light_bands(-1, out.data(), nullptr, nullptr) == PRT_ERROR_INVALID_ARGUMENT);
}

TEST_CASE("band energies: a constant sky is all band 0, and irradiance has no odd band >= 3", "[window]") {
  Context ctx;
  const int order = 6;
  const std::vector<float> sky = sun_latlong(64, kSunDir, 0.06, 2.0f, 2.0f);
  const Projection p = project(ctx, sky, 64, order, PRT_WINDOW_NONE);
  std::vector<double> e(3 * (order + 1)), irr(e.size());
  REQUIRE(prt_light_bands(order, p.rgb.data(), e.data(), irr.data()) == PRT_OK);
  for (int c = 0; c < 3; ++c) {
    const double v = 2.0 * (c == 0 ? 1.0 : c == 1 ? 0.8 : 0.5);
    // L00 = v sqrt(4 pi): energy 4 pi v^2 (float SH evaluation: 1e-6 relative).
    CHECK(e[c] == Approx(4 * kPi * v * v).epsilon(1e-5));
    CHECK(irr[c] == Approx(kPi * kPi * 4 * kPi * v * v).epsilon(1e-5));  // A_0 = pi
    // The other bands hold only quadrature error: texel-centre Y_l0 over 64 rows leaves the even
    // zonal bands up to 1.3e-7 of the energy on the host engine (measured); 1e-6 bounds it.
    for (int l = 1; l <= order; ++l) CHECK(e[3 * l + c] < 1e-6 * e[c]);
  }
  const std::vector<float> sun = sun_latlong(64, kSunDir, 0.1, 500.0f, 1.0f);
  const Projection s = project(ctx, sun, 64, order, PRT_WINDOW_NONE);
  REQUIRE(prt_light_bands(order, s.rgb.data(), e.data(), irr.data()) == PRT_OK);
  for (int l = 3; l <= order; l += 2)
    for (int c = 0; c < 3; ++c) {
      CHECK(e[3 * l + c] > 0);
      CHECK(irr[3 * l + c] == 0.0);  // A_l = 0 exactly for odd l >= 3
    }
}

TEST_CASE("prt light --bands, --window, --order auto and --report", "[window][cli]") {
  prt_test::TempDir dir("window_cli");
  // 1 + z on a lat-long map (z = cos(elev) sin(phi)): order 1 exactly, up to the midpoint rule
  // over 128 rows and RGBE rounding: the bands above 1 hold 5.1e-4 of its L2 norm (measured;
  // 1.2e-3 at 64 rows), so E = 1e-3 picks 1, and order 0 misses by 0.5 (band 1 is a quarter of
  // the energy).
  const int w = 256, h = 128;
  std::vector<float> rgb(size_t(w) * h * 3);
  for (int row = 0; row < h; ++row)
    for (int col = 0; col < w; ++col) {
      const double phi = 2 * kPi * ((col + 0.5) / w - 0.5), elev = kPi * (0.5 - (row + 0.5) / h);
      for (int c = 0; c < 3; ++c) rgb[(size_t(row) * w + col) * 3 + c] = float(1.0 + std::cos(elev) * std::sin(phi));
    }
  const std::string env = dir.file("linear.hdr");
  prt_test::write_hdr(env, w, h, rgb);
  const std::string report = dir.file("r.json");
  const auto r = prt_test::run_cli({"light", env, "--order", "auto", "--target-error", "1e-3", "--report", report,
                                    "-o", dir.file("light.txt")});
  REQUIRE(r.exit_code == 0);
  INFO(r.err);
  CHECK(r.err.find("prt: light order 1 (auto)") != std::string::npos);
  size_t coefficients = 0;
  for (const auto& row : prt_test::parse_light(prt_test::read_file(dir.file("light.txt")))) coefficients += row.size() == 3;
  CHECK(coefficients == 4);
  const std::string json = prt_test::read_file(report);
  CHECK(json.find("\"order\": 1,") != std::string::npos);
  CHECK(json.find("\"window\": \"none\"") != std::string::npos);
  CHECK(json.find("\"truncation_error\": ") != std::string::npos);

  // --bands: band 1 holds a quarter of the energy (|1|^2 4pi vs |z|^2 4pi/3), the cumulative
  // fraction ends at 1.
  const auto b = prt_test::run_cli({"light", env, "--order", "3", "--bands"});
  REQUIRE(b.exit_code == 0);
  const auto rows = prt_test::parse_light(b.out);  // the # lines parse as no numbers
  std::vector<std::vector<double>> table;
  for (const auto& row : rows)
    if (row.size() == 9) table.push_back(row);
  REQUIRE(table.size() == 4);
  CHECK(table[0][4] == Approx(0.75).epsilon(2e-3));
  CHECK(table[1][4] == Approx(1.0).epsilon(2e-3));
  CHECK(table[3][4] == 1.0);
  CHECK(table[3][8] == 1.0);
  CHECK(table[3][5] == 0.0);  // irradiance of band 3

  // Errors name the option.
  const auto e1 = prt_test::run_cli({"light", env, "--order", "auto"});
  CHECK(e1.exit_code == 1);
  CHECK(e1.err.find("--target-error") != std::string::npos);
  const auto e2 = prt_test::run_cli({"light", env, "--window-width", "3"});
  CHECK(e2.exit_code == 1);
  CHECK(e2.err.find("--window-width") != std::string::npos);
}
