// Extremes: orders 0 and PRT_MAX_ORDER, 1 and 10^7 samples, a one-triangle mesh, radiance 1e6,
// an environment whose energy is all in one texel, float against double projection at orders
// 2, 8 and 16 within prt.h's bounds. Each case stays under a few seconds on two cores.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <half.h>

#include "prt.h"
#include "support.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;
const double kSqrtPi = std::sqrt(kPi);

std::vector<float> bake(prt_context* ctx, prt_scene* s, const prt_bake_desc& d, int* channels = nullptr) {
  return prt_test::bake_floats(ctx, s, d, channels);
}

// Clamped-cosine band factors A_l (conventions section 3).
double band_factor(int l) {
  if (l == 0) return kPi;
  if (l == 1) return 2 * kPi / 3;
  if (l % 2) return 0;
  double binom = 1;  // C(l, l/2) / 2^l
  for (int i = 1; i <= l / 2; ++i) binom *= double(l / 2 + i) / double(i) / 4.0;
  return 2 * kPi * ((l / 2 - 1) % 2 ? -1.0 : 1.0) / double((l + 2) * (l - 1)) * binom;
}

std::vector<double> project_latlong(prt_context* ctx, const std::vector<float>& px, int w, int h, int channels,
                                    int order, prt_precision p = PRT_PRECISION_FLOAT) {
  prt_image img = {px.data(), w, h, channels, 0};
  prt_project_desc d = {sizeof d};
  d.order = order;
  d.precision = p;
  std::vector<double> out(3 * size_t(prt_sh_count(order)), NAN);
  const prt_status s = prt_env_project_latlong(ctx, &img, &d, out.data());
  INFO(prt_last_error(ctx));
  REQUIRE(s == PRT_OK);
  return out;
}

bool has_fp64(prt_context* ctx) {
  prt_device_info info = {sizeof info};
  REQUIRE(prt_context_device(ctx, &info) == PRT_OK);
  return info.has_fp64 != 0;
}

}  // namespace

TEST_CASE("extremes: a constant sun of 1e6 projects to L00 exactly, at order 0 and PRT_MAX_ORDER", "[extremes]") {
  prt_test::Context ctx;
  const float sun = 1e6f;
  const int w = 128, h = 64;
  const std::vector<float> px(size_t(w) * h, sun);  // one channel: grey
  for (int order : {0, PRT_MAX_ORDER}) {
    INFO("order " << order);
    const std::vector<double> c = project_latlong(ctx, px, w, h, 1, order);
    REQUIRE(c.size() == 3 * size_t(prt_sh_count(order)));
    // L00 = 1e6 * integral of Y00 = 1e6 * 4 pi / (2 sqrt(pi)) = 1e6 * 2 sqrt(pi).
    for (int ch = 0; ch < 3; ++ch) CHECK(std::abs(c[size_t(ch)] / (sun * 2 * kSqrtPi) - 1) < 1e-6);
    for (double v : c) CHECK(std::isfinite(v));
    // The other coefficients of a constant map are quadrature error of the 128 x 64 grid (its
    // poles are +-Y, the SH axis is z): the same in double, to the float basis' accuracy
    // (prt.h: 1.2e-4 absolute up to PRT_MAX_ORDER, per unit radiance and solid angle).
    if (has_fp64(ctx)) {
      const std::vector<double> e = project_latlong(ctx, px, w, h, 1, order, PRT_PRECISION_DOUBLE);
      double worst = 0;
      for (size_t i = 0; i < c.size(); ++i) worst = std::max(worst, std::abs(c[i] - e[i]));
      INFO("float - double: " << worst / (4 * kPi * sun) << " per unit L and solid angle");
      CHECK(worst <= 1.2e-4 * 4 * kPi * sun);
      // In double the row solid angles (host double, to ~1e-16) sum to 4 pi and the 8192
      // texels are summed in double: L00 is exact to rounding, ~1e-16 x sqrt(8192) ~ 1e-14.
      CHECK(std::abs(e[0] / (sun * 2 * kSqrtPi) - 1) < 1e-13);
    }
  }
  // The same as a cube map of six 1e6 faces.
  const std::vector<float> face(16 * 16, sun);
  prt_image faces[6];
  for (auto& f : faces) f = {face.data(), 16, 16, 1, 0};
  prt_project_desc d = {sizeof d};
  d.order = 0;
  double c[3];
  REQUIRE(prt_env_project_cube(ctx, faces, &d, c) == PRT_OK);
  CHECK(std::abs(c[0] / (sun * 2 * kSqrtPi) - 1) < 1e-6);
}

TEST_CASE("extremes: all the energy in one lat-long texel gives Y_k(dir) L dOmega", "[extremes]") {
  prt_test::Context ctx;
  const int w = 64, h = 32, col = 41, row = 9;
  const float L = 1e6f;
  std::vector<float> px(size_t(w) * h * 3, 0.0f);
  for (int c = 0; c < 3; ++c) px[(size_t(row) * w + col) * 3 + c] = L * float(c + 1);  // R, 2R, 3R
  // Conventions section 2.2.
  const double s = (col + 0.5) / w, q = (row + 0.5) / h;
  const double phi = 2 * kPi * (s - 0.5), elev = kPi * (0.5 - q);
  const double dir[3] = {std::cos(elev) * std::cos(phi), std::sin(elev), std::cos(elev) * std::sin(phi)};
  const double e_top = kPi * (0.5 - double(row) / h), e_bottom = kPi * (0.5 - double(row + 1) / h);
  const double domega = (2 * kPi / w) * (std::sin(e_top) - std::sin(e_bottom));
  struct Case {
    int order;
    prt_precision p;
    // Per unit of L dOmega: prt.h's basis bounds (float: 1.2e-4 up to order 64; double:
    // 1e-12). The double kernel gets the solid angles and computes the direction in double too,
    // so nothing else rounds at float precision.
    double bound;
  };
  std::vector<Case> cases = {{0, PRT_PRECISION_FLOAT, 1e-6},   {2, PRT_PRECISION_FLOAT, 2e-5},
                             {8, PRT_PRECISION_FLOAT, 2e-5},   {16, PRT_PRECISION_FLOAT, 2e-5},
                             {PRT_MAX_ORDER, PRT_PRECISION_FLOAT, 1.2e-4}};
  if (has_fp64(ctx)) {
    cases.push_back({8, PRT_PRECISION_DOUBLE, 1e-12});
    cases.push_back({PRT_MAX_ORDER, PRT_PRECISION_DOUBLE, 1e-12});
  }
  for (const Case& k : cases) {
    INFO("order " << k.order << (k.p == PRT_PRECISION_DOUBLE ? " double" : " float"));
    const std::vector<double> c = project_latlong(ctx, px, w, h, 3, k.order, k.p);
    std::vector<double> y(size_t(prt_sh_count(k.order)));
    REQUIRE(prt_sh_eval(k.order, dir[0], dir[1], dir[2], y.data()) == PRT_OK);
    double worst = 0;
    for (size_t i = 0; i < y.size(); ++i)
      for (int ch = 0; ch < 3; ++ch) {
        const double expect = y[i] * double(L) * (ch + 1) * domega;
        worst = std::max(worst, std::abs(c[3 * i + size_t(ch)] - expect) / (double(L) * (ch + 1) * domega));
      }
    INFO("worst error per unit L dOmega: " << worst);
    CHECK(worst <= k.bound);
  }
}

TEST_CASE("extremes: all the energy in one cube texel gives Y_k(dir) L dOmega", "[extremes]") {
  prt_test::Context ctx;
  const int w = 8, x = 2, yy = 5, face = PRT_FACE_NEGY;
  const float L = 1e6f;
  std::vector<float> zero(size_t(w) * w, 0.0f), bright(size_t(w) * w, 0.0f);
  bright[size_t(yy) * w + x] = L;
  prt_image faces[6];
  for (int f = 0; f < 6; ++f) faces[f] = {(f == face ? bright : zero).data(), w, w, 1, 0};
  // Conventions section 2.1, layout gl: negy = (u, -1, -v).
  const double u = 2 * (x + 0.5) / w - 1, v = 2 * (yy + 0.5) / w - 1;
  double dir[3] = {u, -1, -v};
  auto F = [](double a, double b) { return std::atan2(a * b, std::sqrt(a * a + b * b + 1)); };
  const double u0 = u - 1.0 / w, u1 = u + 1.0 / w, v0 = v - 1.0 / w, v1 = v + 1.0 / w;
  const double domega = F(u0, v0) - F(u0, v1) - F(u1, v0) + F(u1, v1);
  // Per unit L dOmega: prt.h's float basis bound up to order 16 (with float directions), and
  // its double basis bound, 1e-12 (the double kernel also gets the solid angles in double).
  struct Case {
    int order;
    prt_precision p;
    double bound;
  };
  std::vector<Case> cases = {{1, PRT_PRECISION_FLOAT, 2e-5}, {8, PRT_PRECISION_FLOAT, 2e-5},
                             {16, PRT_PRECISION_FLOAT, 2e-5}};
  if (has_fp64(ctx)) {
    cases.push_back({16, PRT_PRECISION_DOUBLE, 1e-12});
    cases.push_back({PRT_MAX_ORDER, PRT_PRECISION_DOUBLE, 1e-12});
  }
  for (const Case& k : cases) {
    INFO("order " << k.order << (k.p == PRT_PRECISION_DOUBLE ? " double" : " float"));
    prt_project_desc d = {sizeof d};
    d.order = k.order;
    d.precision = k.p;
    std::vector<double> c(3 * size_t(prt_sh_count(k.order)));
    REQUIRE(prt_env_project_cube(ctx, faces, &d, c.data()) == PRT_OK);
    std::vector<double> y(size_t(prt_sh_count(k.order)));
    REQUIRE(prt_sh_eval(k.order, dir[0], dir[1], dir[2], y.data()) == PRT_OK);
    double worst = 0;
    for (size_t i = 0; i < y.size(); ++i)
      for (int ch = 0; ch < 3; ++ch) worst = std::max(worst, std::abs(c[3 * i + size_t(ch)] - y[i] * L * domega));
    INFO("worst error per unit L dOmega: " << worst / (L * domega));
    CHECK(worst <= k.bound * L * domega);
  }
}

TEST_CASE("extremes: float and double projection agree within prt.h's bounds at orders 2, 8 and 16", "[extremes]") {
  prt_test::Context ctx;
  if (!has_fp64(ctx)) {
    WARN("the device has no fp64: nothing to compare");
    return;
  }
  prt_project_desc d = {sizeof d};
  const std::string path = prt_test::data_path("env/forest_posx.hdr");
  for (int order : {2, 8, 16}) {
    INFO("order " << order);
    std::vector<double> f(3 * size_t(prt_sh_count(order))), g(f.size());
    d.order = order;
    d.precision = PRT_PRECISION_FLOAT;
    REQUIRE(prt_env_project_file(ctx, path.c_str(), &d, f.data()) == PRT_OK);
    d.precision = PRT_PRECISION_DOUBLE;
    REQUIRE(prt_env_project_file(ctx, path.c_str(), &d, g.data()) == PRT_OK);
    // |c_float - c_double| <= (basis error) * integral of L: the basis error bound is prt.h's
    // (6.5e-6 up to order 16, 1.2e-4 up to 64), plus float rounding of the directions and solid
    // angles (~1e-6 relative at these orders); integral of L = L00 / Y00 (L >= 0).
    for (int ch = 0; ch < 3; ++ch) {
      const double energy = g[size_t(ch)] * 2 * kSqrtPi;
      REQUIRE(energy > 0);
      double worst = 0;
      for (size_t k = 0; k < f.size() / 3; ++k)
        worst = std::max(worst, std::abs(f[3 * k + size_t(ch)] - g[3 * k + size_t(ch)]));
      INFO("channel " << ch << ": worst " << worst / energy << " of the energy");
      CHECK(worst <= (6.5e-6 + 2e-6) * energy);
    }
  }
}

TEST_CASE("extremes: bakes at order 0 and PRT_MAX_ORDER, 1 sample, a one-triangle mesh", "[extremes]") {
  prt_test::Context ctx;
  prt_scene* s = prt_test::triangle_scene(ctx);
  prt_bake_desc d = {sizeof d};
  d.units = PRT_UNITS_GEOMETRIC;
  for (int order : {0, PRT_MAX_ORDER}) {
    INFO("order " << order);
    d.order = order;
    d.type = PRT_TRANSPORT_UNSHADOWED;
    const std::vector<float> u = bake(ctx, s, d);
    const size_t coeffs = size_t(prt_sh_count(order));
    REQUIRE(u.size() == 3 * coeffs);
    // The closed form: G_k = A_l Y_k(n), n = +z, so only m = 0 terms.
    std::vector<double> y(coeffs);
    REQUIRE(prt_sh_eval(order, 0, 0, 1, y.data()) == PRT_OK);
    for (int v = 0; v < 3; ++v)
      for (int l = 0; l <= order; ++l)
        for (int m = -l; m <= l; ++m) {
          const size_t k = size_t(l * (l + 1) + m);
          const double expect = band_factor(l) * y[k];
          CHECK(std::abs(u[size_t(v) * coeffs + k] - expect) <= 1e-6 * (1 + std::abs(expect)));
        }
    CHECK(std::abs(u[0] - kSqrtPi / 2) < 1e-6);  // G_00 = pi Y00
    // Nothing occludes the triangle: shadowed (control variate) = unshadowed exactly.
    d.type = PRT_TRANSPORT_SHADOWED;
    d.samples = 64;
    CHECK(bake(ctx, s, d) == u);
    d.type = PRT_TRANSPORT_INTERREFLECTED;
    d.bounces = 3;
    CHECK(bake(ctx, s, d) == u);  // no hits: nothing to gather
    d.bounces = 0;
  }
  // One sample per vertex: finite, and the plain estimator is 0 or 4 pi max(n.w, 0) Y00.
  d.order = 2;
  d.type = PRT_TRANSPORT_SHADOWED;
  d.estimator = PRT_ESTIMATOR_PLAIN;
  for (prt_sampler sampler : {PRT_SAMPLER_RANDOM, PRT_SAMPLER_STRATIFIED, PRT_SAMPLER_FIBONACCI}) {
    d.sampler = sampler;
    d.samples = 1;
    const std::vector<float> one = bake(ctx, s, d);
    REQUIRE(one.size() == 27);
    for (float x : one) CHECK(std::isfinite(x));
    for (int v = 0; v < 3; ++v) {
      const double g00 = one[size_t(v) * 9];
      CHECK(g00 >= 0);
      CHECK(g00 <= 4 * kPi * 0.5 / kSqrtPi * 1.000001);
    }
  }
  prt_scene_destroy(s);
}

TEST_CASE("extremes: 10^7 samples on a one-triangle mesh, shadowed = unshadowed within the estimator's error", "[extremes]") {
  prt_test::Context ctx;
  prt_scene* s = prt_test::triangle_scene(ctx);
  prt_bake_desc d = {sizeof d};
  d.order = 2;
  d.units = PRT_UNITS_GEOMETRIC;
  const std::vector<float> closed = bake(ctx, s, d);
  d.type = PRT_TRANSPORT_SHADOWED;
  d.estimator = PRT_ESTIMATOR_PLAIN;  // a real Monte Carlo estimate (the control variate is exact here)
  d.sampler = PRT_SAMPLER_RANDOM;
  d.samples = 10000000;
  d.seed = 3;
  const std::vector<float> mc = bake(ctx, s, d);
  REQUIRE(mc.size() == closed.size());
  // The plain estimator of G_k = E[4 pi max(n.w, 0) Y_k(w)] has a standard deviation below
  // 4 pi sqrt(E[max(n.w,0)^2 Y_k^2]) <= 4 pi sqrt(1/6) max|Y_k|; five of them over sqrt(N).
  std::vector<double> ymax = {0.282095, 0.488603, 0.488603, 0.488603, 1.092548, 1.092548, 0.630783, 1.092548, 0.546274};
  for (size_t i = 0; i < mc.size(); ++i) {
    const double sigma = 4 * kPi * std::sqrt(1.0 / 6.0) * ymax[i % 9] / std::sqrt(double(d.samples));
    INFO("coefficient " << i << ": " << mc[i] << " vs " << closed[i]);
    CHECK(std::abs(mc[i] - closed[i]) <= 5 * sigma);
  }
  // The default sampler (randomly rotated Fibonacci) does far better than that.
  d.sampler = PRT_SAMPLER_DEFAULT;
  const std::vector<float> fib = bake(ctx, s, d);
  for (size_t i = 0; i < fib.size(); ++i) CHECK(std::abs(fib[i] - closed[i]) <= 1e-4);
  prt_scene_destroy(s);
}

// ---------------------------------------------------------------------------------------------
// Issue 14 section 4: scale, radiance, order, samples and geometry extremes.
// ---------------------------------------------------------------------------------------------

namespace {

struct Baked {
  std::vector<float> data, err;
  prt_bake_stats stats{};
  std::vector<std::string> warnings;
};

Baked bake_full(prt_context* ctx, prt_scene* s, const prt_bake_desc& d) {
  prt_transport* t = nullptr;
  const prt_status st = prt_bake(s, &d, &t);
  INFO(prt_last_error(ctx));
  REQUIRE(st == PRT_OK);
  Baked b;
  size_t nw = 0;
  REQUIRE(prt_context_warning_count(ctx, &nw) == PRT_OK);
  for (size_t i = 0; i < nw; ++i) {
    const char* m = nullptr;
    REQUIRE(prt_context_warning(ctx, i, &m) == PRT_OK);
    b.warnings.push_back(m);
  }
  prt_transport_info info = {sizeof info};
  REQUIRE(prt_transport_get(t, &info) == PRT_OK);
  const size_t n = info.vertex_count * size_t(info.channels) * size_t(prt_sh_count(info.order));
  b.data.assign(info.data, info.data + n);
  if (info.std_error) b.err.assign(info.std_error, info.std_error + n);
  b.stats.size = sizeof b.stats;
  REQUIRE(prt_transport_stats(t, &b.stats) == PRT_OK);
  prt_transport_destroy(t);
  return b;
}

bool any_contains(const std::vector<std::string>& v, const std::string& what) {
  for (const std::string& s : v)
    if (s.find(what) != std::string::npos) return true;
  return false;
}

// A fixed, generic rotation (about (1, 2, 3) by 0.7 rad): no coordinate of the test scenes stays
// on a round float.
void rotate_generic(double v[3]) {
  const double a[3] = {1 / std::sqrt(14.0), 2 / std::sqrt(14.0), 3 / std::sqrt(14.0)}, c = std::cos(0.7),
               s = std::sin(0.7);
  const double d = a[0] * v[0] + a[1] * v[1] + a[2] * v[2];
  const double x[3] = {a[1] * v[2] - a[2] * v[1], a[2] * v[0] - a[0] * v[2], a[0] * v[1] - a[1] * v[0]};
  for (int i = 0; i < 3; ++i) v[i] = v[i] * c + x[i] * s + a[i] * d * (1 - c);
}

// A ground grid (n x n vertices over [-1, 1]^2, normal +z) under an occluder square at height
// 0.5 over [-0.5, 0.5]^2 (normal -z), rotated generically, then scaled by `scale` and moved by
// `shift` along (1, 1, 1). Vertices 0 .. n^2 - 1 are the ground's.
prt_scene* occluded_scene(prt_context* ctx, double scale, double shift, int n = 6) {
  prt_test::Builder ground, top;
  auto put = [&](prt_test::Builder& b, double x, double y, double z, double nz) {
    double p[3] = {x, y, z}, m[3] = {0, 0, nz};
    rotate_generic(p), rotate_generic(m);
    return b.vertex(p[0] * scale + shift, p[1] * scale + shift, p[2] * scale + shift, m[0], m[1], m[2]);
  };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) put(ground, -1 + 2.0 * j / (n - 1), -1 + 2.0 * i / (n - 1), 0, 1);
  for (int i = 0; i + 1 < n; ++i)
    for (int j = 0; j + 1 < n; ++j) {
      const uint32_t a = uint32_t(i * n + j);
      ground.tri(a, a + 1, a + uint32_t(n) + 1);
      ground.tri(a, a + uint32_t(n) + 1, a + uint32_t(n));
    }
  const uint32_t q0 = put(top, -0.5, -0.5, 0.5, -1), q1 = put(top, 0.5, -0.5, 0.5, -1),
                 q2 = put(top, 0.5, 0.5, 0.5, -1), q3 = put(top, -0.5, 0.5, 0.5, -1);
  top.tri(q0, q2, q1);
  top.tri(q0, q3, q2);
  return prt_test::scene_of(ctx, {&ground, &top});
}

double max_abs_diff(const std::vector<float>& a, const std::vector<float>& b, size_t count) {
  double w = 0;
  for (size_t i = 0; i < count; ++i) w = std::max(w, std::abs(double(a[i]) - double(b[i])));
  return w;
}

}  // namespace

// One ray that flips between blocked and free changes G_k by (pi/N) |Y_k| with the cosine
// sampler (N = 256): at most pi/256 x 1.0926 (max |Y_k| at order 2) = 0.0134. Two of them are
// allowed for rounding at the occluder's edges; self-occlusion moves G00 by ~0.9.
constexpr double kTwoFlips = 2 * kPi / 256 * 1.0926;

prt_bake_desc occluded_desc() {
  prt_bake_desc d = {sizeof d};
  d.order = 2;
  d.type = PRT_TRANSPORT_SHADOWED;
  d.units = PRT_UNITS_GEOMETRIC;
  d.samples = 256;
  d.seed = 5;
  return d;
}

TEST_CASE("extremes: a scene scaled by 1e-6 and 1e6 bakes as at scale 1 and out of 1e-13..1e13 warns", "[extremes]") {
  prt_test::Context ctx;
  const prt_bake_desc d = occluded_desc();
  prt_scene* s = occluded_scene(ctx, 1, 0);
  const Baked ref = bake_full(ctx, s, d);
  prt_scene_destroy(s);
  CHECK(ref.warnings.empty());
  const size_t ground = 36 * 9;
  // Measured: bit for bit the same as scale 1 (max difference 0) from 1e-13 to 1e13; 0.81 and
  // 0.46 off at 1e-14 and 1e14 (Embree's float ray-triangle tests under- or overflow).
  for (double scale : {1e-6, 1e6, 1e-13, 1e13, 1e-14, 1e14, 1e-30, 1e30}) {
    INFO("scale " << scale);
    s = occluded_scene(ctx, scale, 0);
    const Baked b = bake_full(ctx, s, d);
    prt_scene_destroy(s);
    for (float x : b.data) REQUIRE(std::isfinite(x));
    const double diff = max_abs_diff(b.data, ref.data, ground);
    std::printf("[extremes] scale %g: max |G - G(scale 1)| over the ground %.3g, %zu warnings\n", scale, diff,
                b.warnings.size());
    const bool in_range = scale >= 1e-13 && scale <= 1e13;
    if (in_range) CHECK(diff <= kTwoFlips);
    // The diagonal warning outside [1e-12, 1e12] (the diagonal is 3.97 x scale): at 1e+-13 the
    // bake is still right, warned with a factor 40 to spare; never wrong without it.
    const bool quiet = scale >= 1e-6 && scale <= 1e6;
    CHECK(b.warnings.empty() == quiet);
    if (!quiet) CHECK(any_contains(b.warnings, "bounding-box diagonal"));
  }
}

TEST_CASE("extremes: translation by 10^k up to 10^7 departs where the ray offset is under the float spacing and warns before", "[extremes]") {
  prt_test::Context ctx;
  const prt_bake_desc d = occluded_desc();
  prt_scene* s = occluded_scene(ctx, 1, 0);
  const Baked ref = bake_full(ctx, s, d);
  prt_scene_destroy(s);
  const size_t ground = 36 * 9;
  // A closed convex sphere: every vertex exact at the origin (nothing above its tangent plane).
  prt_test::Builder sph0 = prt_test::sphere(12, 24);
  prt_scene* s0 = prt_test::scene_of(ctx, {&sph0});
  const Baked sref = bake_full(ctx, s0, d);
  prt_scene_destroy(s0);
  REQUIRE(sref.stats.exact_vertices == sref.stats.vertices);
  // The occluder scene's diagonal is 3.97: offset 3.97e-5. Measured (10^(k/4), k = 0..28): the
  // ground is bit for bit right up to 10^3 (float spacing 6.1e-5 at |x| ~ 1000) and wrong from
  // 10^3.25 (spacing 1.2e-4, G00 off by 0.93); the sphere's vertices stay exact (and right) up
  // to 10^5, then lose their exactness (304/312 at 10^5.25, 112/312 at 10^7) and the traced ones
  // hit their own surface (G00 off by 0.99). The warning comes from 10^2.5 (offset < 2 spacings).
  for (double k : {0.0, 2.0, 2.25, 2.5, 3.0, 3.25, 4.0, 5.0, 5.25, 7.0}) {
    const double t = std::pow(10.0, k);
    INFO("shift 10^" << k);
    s = occluded_scene(ctx, 1, t);
    const Baked b = bake_full(ctx, s, d);
    prt_scene_destroy(s);
    prt_test::Builder sph = prt_test::sphere(12, 24);
    for (float& x : sph.p) x = float(double(x) + t);
    prt_scene* ss = prt_test::scene_of(ctx, {&sph});
    const Baked sb = bake_full(ctx, ss, d);
    prt_scene_destroy(ss);
    for (float x : b.data) REQUIRE(std::isfinite(x));
    for (float x : sb.data) REQUIRE(std::isfinite(x));
    const double dg = max_abs_diff(b.data, ref.data, ground), ds = max_abs_diff(sb.data, sref.data, sref.data.size());
    std::printf("[extremes] shift 10^%.2f: ground max|dG| %.3g (%zu warnings); sphere exact %zu/%zu, max|dG| %.3g (%zu warnings)\n",
                k, dg, b.warnings.size(), sb.stats.exact_vertices, sb.stats.vertices, ds, sb.warnings.size());
    if (k <= 3) CHECK(dg <= kTwoFlips);   // measured 0
    if (k <= 5) CHECK(ds <= kTwoFlips);   // measured 0 (all exact: the closed form)
    // Never wrong without a warning, and the warning before it goes wrong.
    if (dg > kTwoFlips) CHECK(!b.warnings.empty());
    if (ds > kTwoFlips) CHECK(!sb.warnings.empty());
    CHECK(b.warnings.empty() == (k <= 2.25));
    if (k >= 2.5) {
      CHECK(any_contains(b.warnings, "largest |coordinate|"));
      CHECK(any_contains(b.warnings, "float spacing"));
      CHECK(any_contains(b.warnings, "ray offset"));
    }
    // Exact vertices never become wrong: an exact vertex gets the closed form, which is right on
    // the sphere (nothing occludes it); the wrong ones are the traced ones.
    CHECK(sb.stats.exact_vertices <= sb.stats.vertices);
  }
  // Unshadowed bakes cast no rays: no warning however far.
  prt_bake_desc u = d;
  u.type = PRT_TRANSPORT_UNSHADOWED;
  s = occluded_scene(ctx, 1, 1e7);
  CHECK(bake_full(ctx, s, u).warnings.empty());
  prt_scene_destroy(s);
}

TEST_CASE("extremes: samples 1 2 3 with every sampler and estimator, target_error with min_samples 1", "[extremes]") {
  prt_test::Context ctx;
  prt_scene* s = occluded_scene(ctx, 1, 0, 4);
  prt_bake_desc d = {sizeof d};
  d.order = 2;
  d.type = PRT_TRANSPORT_SHADOWED;
  d.units = PRT_UNITS_GEOMETRIC;
  for (prt_sampler sm : {PRT_SAMPLER_RANDOM, PRT_SAMPLER_STRATIFIED, PRT_SAMPLER_FIBONACCI, PRT_SAMPLER_HEMISPHERE,
                         PRT_SAMPLER_COSINE})
    for (prt_estimator e : {PRT_ESTIMATOR_PLAIN, PRT_ESTIMATOR_CONTROL_VARIATE})
      for (uint32_t n : {1u, 2u, 3u}) {
        INFO("sampler " << int(sm) << " estimator " << int(e) << " samples " << n);
        d.sampler = sm;
        d.estimator = e;
        d.samples = n;
        d.target_error = 0;
        d.min_samples = 0;
        const Baked b = bake_full(ctx, s, d);
        for (float x : b.data) REQUIRE(std::isfinite(x));
        for (float x : b.err) REQUIRE(std::isfinite(x));
        CHECK(std::isfinite(b.stats.estimated_error));
        // What a request of 1..3 becomes: the hemisphere samplers round up to their 4 independent
        // randomisations, stratified down to floor(sqrt n)^2 = 1 cell, the others take n.
        const bool hemi = sm == PRT_SAMPLER_HEMISPHERE || sm == PRT_SAMPLER_COSINE;
        const uint32_t expect = hemi ? 4 : sm == PRT_SAMPLER_STRATIFIED ? 1 : n;
        CHECK(b.stats.samples_max == expect);
        CHECK((b.stats.samples_min == expect || b.stats.exact_vertices == b.stats.vertices));
        // Any estimate of G00 = (1/pi) integral V max(n.w, 0) Y00 x pi is within [0, pi Y00]
        // for the plain estimator only per sample; with 1..4 samples it is bounded by the
        // largest weight: 4 pi Y00 (sphere samplers), 2 pi Y00 (hemisphere), pi Y00 (cosine).
        // The control variate (closed form minus the occluded part) by the same, below pi Y00.
        const double y00 = 0.5 / kSqrtPi, w = sm == PRT_SAMPLER_COSINE ? kPi : hemi ? 2 * kPi : 4 * kPi;
        for (size_t v = 0; v < 16; ++v) {
          const double g00 = b.data[9 * v];
          if (e == PRT_ESTIMATOR_PLAIN) CHECK((g00 >= 0 && g00 <= w * y00 * (1 + 1e-6)));
          else CHECK((g00 <= kPi * y00 * (1 + 1e-6) && g00 >= kPi * y00 - w * y00 * (1 + 1e-6)));
        }
        d.target_error = 0.05;
        d.min_samples = 1;
        d.samples = 64;
        const Baked a = bake_full(ctx, s, d);
        for (float x : a.data) REQUIRE(std::isfinite(x));
        for (float x : a.err) REQUIRE(std::isfinite(x));
        CHECK(std::isfinite(a.stats.estimated_error));
        CHECK(a.stats.samples_max <= 64);
        CHECK(a.stats.samples_min >= 1);
        // Such a pilot can see no occluder and stop the bake at once: always warned.
        size_t pilot_warnings = 0;
        for (const std::string& w : a.warnings) pilot_warnings += w.find("(min_samples) can miss every occluder") != std::string::npos;
        CHECK(pilot_warnings == 1);
      }
  d.target_error = 0;
  d.min_samples = 0;
  for (uint32_t n : {uint32_t(1) << 26 | 1u, uint32_t(INT32_MAX), UINT32_MAX}) {
    d.samples = n;
    prt_transport* t = nullptr;
    CHECK(prt_bake(s, &d, &t) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK(t == nullptr);
    // Caught before any count or offset is formed: the field, the value and the limit.
    const std::string m = prt_last_error(ctx);
    CHECK(m.find("prt_bake_desc.samples " + std::to_string(n)) != std::string::npos);
    CHECK(m.find("exceeds 67108864") != std::string::npos);
    d.samples = 64;
    d.target_error = 0.05;
    d.min_samples = n;
    CHECK(prt_bake(s, &d, &t) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK(std::string(prt_last_error(ctx)).find("prt_bake_desc.min_samples " + std::to_string(n)) != std::string::npos);
    d.target_error = 0;
    d.min_samples = 0;
  }
  prt_scene_destroy(s);
}

namespace {

// A grey half-float EXR (Y channel) of w x h pixels, through OpenEXR.
void write_half_exr(const std::string& path, int w, int h, const std::vector<float>& grey) {
  Imath::Box2i win(Imath::V2i(0, 0), Imath::V2i(w - 1, h - 1));
  Imf::Header header(win, win);
  header.channels().insert("Y", Imf::Channel(Imf::HALF));
  std::vector<half> px(grey.begin(), grey.end());  // > 65504 becomes +inf, as any writer does
  Imf::FrameBuffer fb;
  fb.insert("Y", Imf::Slice::Make(Imf::HALF, px.data(), win, sizeof(half), sizeof(half) * size_t(w)));
  Imf::OutputFile file(path.c_str(), header);
  file.setFrameBuffer(fb);
  file.writePixels(h);
}

}  // namespace

TEST_CASE("extremes: radiance 1e-30 1e-40 1e30 and 3e38 project finite and to scale", "[extremes]") {
  prt_test::Context ctx;
  const int w = 32, h = 16;
  for (float L : {1e-30f, 1e-40f, 1e30f, 3e38f}) {
    INFO("L = " << L);
    const std::vector<float> px(size_t(w) * h, L);
    for (prt_precision p : {PRT_PRECISION_FLOAT, PRT_PRECISION_DOUBLE}) {
      if (p == PRT_PRECISION_DOUBLE && !has_fp64(ctx)) continue;
      const std::vector<double> c = project_latlong(ctx, px, w, h, 1, 2, p);
      for (double v : c) REQUIRE(std::isfinite(v));
      const double rel = c[0] / (double(L) * 2 * kSqrtPi) - 1;
      std::printf("[extremes] radiance %g (%s): L00 relative error %.3g\n", double(L), p ? "double" : "float", rel);
      // As the constant 1e6 map: the grid's solid angles sum to 4 pi to ~1e-7 in float. But
      // 1e-40 is a float denormal: the float kernel's products L Y dOmega (~5e-43) are rounded
      // to the denormal spacing 1.4e-45, up to ~2 roundings x 512 texels = 1.4e-42 of L00 =
      // 3.5e-40, 4e-3 relative (measured 8.0e-5; not flushed to zero). Double is exact.
      const bool denormal = p == PRT_PRECISION_FLOAT && L < 1e-38f;
      CHECK(std::abs(rel) < (denormal ? 4e-3 : 1e-6));
    }
  }
}

TEST_CASE("extremes: a sun of 1e9 in one texel next to a sky of 1e-3 matches the host double oracle", "[extremes]") {
  prt_test::Context ctx;
  const int w = 64, h = 32, order = 4, col = 20, row = 7;
  std::vector<float> px(size_t(w) * h, 1e-3f);
  px[size_t(row) * w + col] = 1e9f;
  // The oracle: sum over texels of L Y_k(centre) dOmega in double (conventions 2.2), as the
  // kernels discretise it.
  const size_t n = size_t(prt_sh_count(order));
  std::vector<double> sun(n, 0.0), sky(n, 0.0), y(n);
  for (int r = 0; r < h; ++r) {
    const double e = kPi * (0.5 - (r + 0.5) / h);
    const double dom = (2 * kPi / w) * (std::sin(kPi * (0.5 - double(r) / h)) - std::sin(kPi * (0.5 - double(r + 1) / h)));
    for (int c = 0; c < w; ++c) {
      const double ph = 2 * kPi * ((c + 0.5) / w - 0.5);
      REQUIRE(prt_sh_eval(order, std::cos(e) * std::cos(ph), std::sin(e), std::cos(e) * std::sin(ph), y.data()) == PRT_OK);
      for (size_t k = 0; k < n; ++k) (r == row && c == col ? sun : sky)[k] += double(px[size_t(r) * w + c]) * y[k] * dom;
    }
  }
  const double sun_energy = sun[0] * 2 * kSqrtPi;  // integral of the sun's L, ~5e6
  for (prt_precision p : {PRT_PRECISION_FLOAT, PRT_PRECISION_DOUBLE}) {
    if (p == PRT_PRECISION_DOUBLE && !has_fp64(ctx)) continue;
    const std::vector<double> c = project_latlong(ctx, px, w, h, 1, order, p);
    double worst = 0, sky_max = 0;
    for (size_t k = 0; k < n; ++k) {
      REQUIRE(std::isfinite(c[3 * k]));
      worst = std::max(worst, std::abs(c[3 * k] - (sun[k] + sky[k])));
      sky_max = std::max(sky_max, std::abs(sky[k]));
    }
    std::printf("[extremes] sun 1e9 + sky 1e-3 (%s): worst |c - oracle| %.3g (%.3g of the sun's energy; the sky's largest coefficient %.3g)\n",
                p ? "double" : "float", worst, worst / sun_energy, sky_max);
    // prt.h's basis bounds per unit energy: 2e-5 (float, order <= 16; it hides the sky, whose
    // coefficients are ~4e-3) and 1e-12 (double: the sky's 1e-3 survives next to the 1e9 sun,
    // the bound being 5e-6 absolute).
    CHECK(worst <= (p ? 1e-12 : 2e-5) * sun_energy);
    if (p == PRT_PRECISION_DOUBLE) CHECK(worst < 1e-3 * sky_max);
  }
}

TEST_CASE("extremes: a half EXR holds at most 65504 and a larger value is an error naming the file and pixel", "[extremes]") {
  prt_test::Context ctx;
  prt_test::TempDir dir("extremes-half");
  const int w = 16, h = 8;
  prt_project_desc d = {sizeof d};
  d.order = 0;
  double c[3];
  std::vector<float> px(size_t(w) * h, 65504.0f);  // half's largest finite value
  const std::string ok = dir.file("max.exr");
  write_half_exr(ok, w, h, px);
  REQUIRE(prt_env_project_file(ctx, ok.c_str(), &d, c) == PRT_OK);
  CHECK(std::abs(c[0] / (65504.0 * 2 * kSqrtPi) - 1) < 1e-6);  // as the constant maps above
  px[size_t(3) * w + 5] = 70000.0f;  // rounds to +inf in half
  const std::string bad = dir.file("over.exr");
  write_half_exr(bad, w, h, px);
  CHECK(prt_env_project_file(ctx, bad.c_str(), &d, c) == PRT_ERROR_BAD_INPUT);
  const std::string m = prt_last_error(ctx);
  std::printf("[extremes] half EXR with 70000: %s\n", m.c_str());
  CHECK(m.find("over.exr") != std::string::npos);
  CHECK((m.find("inf") != std::string::npos || m.find("Inf") != std::string::npos));
}

TEST_CASE("extremes: rotation at order 0 and PRT_MAX_ORDER against the host double basis", "[extremes]") {
  // R: 0.9 rad about (2, -1, 2)/3, row-major; S: 2.1 rad about +y.
  auto axis_angle = [](const double a[3], double t, double m[9]) {
    const double c = std::cos(t), s = std::sin(t), k = 1 - c;
    const double x = a[0], y = a[1], z = a[2];
    const double r[9] = {c + x * x * k,     x * y * k - z * s, x * z * k + y * s, y * x * k + z * s, c + y * y * k,
                         y * z * k - x * s, z * x * k - y * s, z * y * k + x * s, c + z * z * k};
    std::copy(r, r + 9, m);
  };
  const double ax[3] = {2.0 / 3, -1.0 / 3, 2.0 / 3}, ay[3] = {0, 1, 0};
  double R[9], S[9], RS[9];
  axis_angle(ax, 0.9, R);
  axis_angle(ay, 2.1, S);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) RS[3 * i + j] = R[3 * i] * S[j] + R[3 * i + 1] * S[3 + j] + R[3 * i + 2] * S[6 + j];
  const double w[3] = {0.48, -0.6, 0.64};  // unit
  const double rw[3] = {R[0] * w[0] + R[1] * w[1] + R[2] * w[2], R[3] * w[0] + R[4] * w[1] + R[5] * w[2],
                        R[6] * w[0] + R[7] * w[1] + R[8] * w[2]};
  for (int order : {0, PRT_MAX_ORDER}) {
    INFO("order " << order);
    const size_t n = size_t(prt_sh_count(order));
    std::vector<double> y(n), yr(n), out(n), two(n), once(n);
    REQUIRE(prt_sh_eval(order, w[0], w[1], w[2], y.data()) == PRT_OK);
    REQUIRE(prt_sh_eval(order, rw[0], rw[1], rw[2], yr.data()) == PRT_OK);
    REQUIRE(prt_sh_rotate(order, 1, R, y.data(), out.data()) == PRT_OK);
    double worst = 0;
    for (size_t k = 0; k < n; ++k) worst = std::max(worst, std::abs(out[k] - yr[k]));
    // M(R) Y(w) = Y(R w): test_rotate's bound at order 64, 1e-9 (measured orthogonality error
    // 3.7e-11 there); order 0 is the identity (M_0 = 1), exactly.
    std::printf("[extremes] rotation order %d: max |M Y(w) - Y(R w)| %.3g\n", order, worst);
    CHECK(worst <= (order == 0 ? 0.0 : 1e-9));
    // Composition: M(R) M(S) = M(RS), to the same bound.
    REQUIRE(prt_sh_rotate(order, 1, S, y.data(), two.data()) == PRT_OK);
    REQUIRE(prt_sh_rotate(order, 1, R, two.data(), two.data()) == PRT_OK);
    REQUIRE(prt_sh_rotate(order, 1, RS, y.data(), once.data()) == PRT_OK);
    worst = 0;
    for (size_t k = 0; k < n; ++k) worst = std::max(worst, std::abs(two[k] - once[k]));
    std::printf("[extremes] rotation order %d: max |M(R) M(S) Y - M(RS) Y| %.3g\n", order, worst);
    CHECK(worst <= (order == 0 ? 0.0 : 1e-9));
    // The identity is the identity to rounding.
    const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    REQUIRE(prt_sh_rotate(order, 1, I, y.data(), out.data()) == PRT_OK);
    worst = 0;
    for (size_t k = 0; k < n; ++k) worst = std::max(worst, std::abs(out[k] - y[k]));
    std::printf("[extremes] rotation order %d: identity max error %.3g\n", order, worst);
    CHECK(worst <= 1e-12);
  }
}

TEST_CASE("extremes: double-precision bakes at order 0 and PRT_MAX_ORDER agree with float within prt.h's bound", "[extremes]") {
  prt_test::Context ctx;
  if (!has_fp64(ctx)) {
    WARN("the device has no fp64: nothing to compare");
    return;
  }
  prt_scene* s = occluded_scene(ctx, 1, 0, 3);
  prt_bake_desc d = occluded_desc();
  d.samples = 64;
  d.estimator = PRT_ESTIMATOR_PLAIN;
  d.sampler = PRT_SAMPLER_COSINE;
  d.vertex_count = 4;  // ground vertices 0..3
  for (int order : {0, PRT_MAX_ORDER}) {
    INFO("order " << order);
    d.order = order;
    d.precision = PRT_PRECISION_FLOAT;
    const Baked f = bake_full(ctx, s, d);
    d.precision = PRT_PRECISION_DOUBLE;
    const Baked g = bake_full(ctx, s, d);
    REQUIRE(f.data.size() == g.data.size());
    const size_t n = 4 * size_t(prt_sh_count(order));  // the baked rows
    double worst = 0;
    for (size_t i = 0; i < n; ++i) {
      REQUIRE(std::isfinite(g.data[i]));
      worst = std::max(worst, std::abs(double(f.data[i]) - g.data[i]));
    }
    std::printf("[extremes] bake order %d float vs double: max |dG| %.3g\n", order, worst);
    // Cosine sampler, plain: G_k = (pi/N) sum V Y_k(w_i), so |dG_k| <= pi x the float basis
    // error (prt.h: 1.2e-4 absolute up to order 64; 1e-6 at order 0), plus the float rounding
    // of the output (|G| <= pi x max|Y|, ~1e-7 relative).
    CHECK(worst <= kPi * (order == 0 ? 1e-6 : 1.2e-4) + 1e-6);
  }
  prt_scene_destroy(s);
}

TEST_CASE("extremes: sliver needle zero-area duplicate fan and flipped-normal geometry", "[extremes]") {
  prt_test::Context ctx;
  prt_bake_desc d = {sizeof d};
  d.order = 2;
  d.units = PRT_UNITS_GEOMETRIC;
  // The closed form A_l Y_k(n) at n = +-z.
  auto closed = [](double nz) {
    std::vector<double> y(9), g(9);
    REQUIRE(prt_sh_eval(2, 0, 0, nz, y.data()) == PRT_OK);
    for (int l = 0; l <= 2; ++l)
      for (int m = -l; m <= l; ++m) g[size_t(l * (l + 1) + m)] = band_factor(l) * y[size_t(l * (l + 1) + m)];
    return g;
  };
  const std::vector<double> up = closed(1), down = closed(-1);
  auto rows_match = [](const std::vector<float>& t, size_t first, size_t count, const std::vector<double>& g, double tol) {
    double worst = 0;
    for (size_t v = first; v < first + count; ++v)
      for (size_t k = 0; k < 9; ++k) worst = std::max(worst, std::abs(double(t[9 * v + k]) - g[k]));
    return worst <= tol ? 0.0 : worst;
  };
  // Sliver (an angle near 180 degrees) and needle (one near 0), normals computed from the area:
  // +z to float rounding. Unshadowed is the closed form; shadowed too (all vertices exact: the
  // mesh is planar).
  for (const std::array<float, 9>& tri : {std::array<float, 9>{0, 0, 0, 1, 0, 0, 0.5f, 1e-5f, 0},
                                           std::array<float, 9>{0, 0, 0, 1, 0, 0, 1, 1e-6f, 0}}) {
    const uint32_t idx[3] = {0, 1, 2};
    prt_mesh_desc m = {sizeof m};
    m.positions = tri.data();
    m.vertex_count = 3;
    m.indices = idx;
    m.triangle_count = 1;
    prt_scene* s = nullptr;
    REQUIRE(prt_scene_create(ctx, &s) == PRT_OK);
    REQUIRE(prt_scene_add_mesh(s, &m, nullptr) == PRT_OK);
    REQUIRE(prt_scene_commit(s) == PRT_OK);
    size_t nw = 1;
    REQUIRE(prt_scene_warning_count(s, &nw) == PRT_OK);
    CHECK(nw == 0);  // area 5e-6 and 5e-7 of d^2: above the 1e-12 d^2 of a degenerate one
    d.type = PRT_TRANSPORT_UNSHADOWED;
    const std::vector<float> u = bake(ctx, s, d);
    CHECK(rows_match(u, 0, 3, up, 1e-6) == 0.0);  // float output of values ~1: 1e-6
    d.type = PRT_TRANSPORT_SHADOWED;
    CHECK(bake(ctx, s, d) == u);
    prt_scene_destroy(s);
  }
  // Zero-area faces (collinear, and a repeated index) beside a good triangle: a scene warning,
  // not traced, finite rows for every vertex.
  {
    const float p[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0, 3, 0, 0};
    const float nrm[] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    const uint32_t idx[] = {0, 1, 2, 1, 3, 4, 0, 0, 2};
    prt_mesh_desc m = {sizeof m};
    m.positions = p;
    m.normals = nrm;
    m.vertex_count = 5;
    m.indices = idx;
    m.triangle_count = 3;
    prt_scene* s = nullptr;
    REQUIRE(prt_scene_create(ctx, &s) == PRT_OK);
    REQUIRE(prt_scene_add_mesh(s, &m, nullptr) == PRT_OK);
    REQUIRE(prt_scene_commit(s) == PRT_OK);
    size_t nw = 0;
    REQUIRE(prt_scene_warning_count(s, &nw) == PRT_OK);
    REQUIRE(nw == 1);
    const char* msg = nullptr;
    REQUIRE(prt_scene_warning(s, 0, &msg) == PRT_OK);
    std::printf("[extremes] zero-area faces: %s\n", msg);
    CHECK(std::string(msg).find("2 degenerate triangles") != std::string::npos);
    prt_scene_data sd = {sizeof sd};
    REQUIRE(prt_scene_get_data(s, &sd) == PRT_OK);
    CHECK(sd.triangle_count == 1);
    CHECK(sd.corner_triangle_count == 3);
    d.type = PRT_TRANSPORT_SHADOWED;
    const std::vector<float> t = bake(ctx, s, d);
    for (float x : t) REQUIRE(std::isfinite(x));
    CHECK(rows_match(t, 0, 5, up, 1e-6) == 0.0);  // a plane: every vertex exact, the closed form
    prt_scene_destroy(s);
  }
  // Coincident duplicate occluders (z-fighting): the ground's rows are those with one occluder,
  // bit for bit (a ray blocked by one copy is blocked by both).
  {
    const prt_bake_desc od = occluded_desc();
    prt_scene* one = occluded_scene(ctx, 1, 0);
    const Baked a = bake_full(ctx, one, od);
    prt_scene_destroy(one);
    prt_test::Builder ground, top;
    prt_scene_data sd = {sizeof sd};
    one = occluded_scene(ctx, 1, 0);
    REQUIRE(prt_scene_get_data(one, &sd) == PRT_OK);
    // Rebuild it with the occluder (vertices 36..39, triangles 50, 51) twice.
    prt_test::Builder g2, t2, t3;
    for (size_t v = 0; v < 40; ++v) {
      prt_test::Builder& b = v < 36 ? g2 : t2;
      b.vertex(sd.positions[3 * v], sd.positions[3 * v + 1], sd.positions[3 * v + 2], sd.normals[3 * v],
               sd.normals[3 * v + 1], sd.normals[3 * v + 2]);
    }
    for (size_t i = 0; i < sd.triangle_count; ++i) {
      const uint32_t* tr = &sd.triangles[3 * i];
      if (tr[0] < 36) g2.tri(tr[0], tr[1], tr[2]);
      else t2.tri(tr[0] - 36, tr[1] - 36, tr[2] - 36);
    }
    t3 = t2;
    prt_scene_destroy(one);
    prt_scene* two = prt_test::scene_of(ctx, {&g2, &t2, &t3});
    const Baked b = bake_full(ctx, two, od);
    prt_scene_destroy(two);
    CHECK(max_abs_diff(a.data, b.data, 36 * 9) == 0.0);
  }
  // A vertex shared by 10^5 triangles: a shallow cone (apex 0 at the origin, rim at z = -0.1),
  // normals computed from the areas: the apex's is +z by symmetry, to the rounding of 10^5
  // summed face normals (~1e-7 x sqrt(10^5) relative on a component ~1: under 1e-4). Its
  // unshadowed and shadowed rows are the closed form (nothing is above its tangent plane).
  {
    const int rim = 100000;
    std::vector<float> p = {0, 0, 0};
    std::vector<uint32_t> idx;
    for (int i = 0; i < rim; ++i) {
      const double a = 2 * kPi * i / rim;
      p.insert(p.end(), {float(std::cos(a)), float(std::sin(a)), -0.1f});
      idx.insert(idx.end(), {0u, uint32_t(1 + i), uint32_t(1 + (i + 1) % rim)});
    }
    prt_mesh_desc m = {sizeof m};
    m.positions = p.data();
    m.vertex_count = p.size() / 3;
    m.indices = idx.data();
    m.triangle_count = idx.size() / 3;
    prt_scene* s = nullptr;
    REQUIRE(prt_scene_create(ctx, &s) == PRT_OK);
    REQUIRE(prt_scene_add_mesh(s, &m, nullptr) == PRT_OK);
    REQUIRE(prt_scene_commit(s) == PRT_OK);
    prt_scene_data sd = {sizeof sd};
    REQUIRE(prt_scene_get_data(s, &sd) == PRT_OK);
    std::printf("[extremes] fan of 1e5: apex normal (%.3g, %.3g, %.9g)\n", sd.normals[0], sd.normals[1], sd.normals[2]);
    CHECK(std::abs(sd.normals[2] - 1) < 1e-6);
    d.vertex_count = 1;  // the apex only
    d.type = PRT_TRANSPORT_UNSHADOWED;
    const std::vector<float> u = bake(ctx, s, d);
    CHECK(rows_match(u, 0, 1, up, 1e-4) == 0.0);
    d.type = PRT_TRANSPORT_SHADOWED;
    const Baked b = bake_full(ctx, s, d);
    CHECK(b.stats.exact_vertices == 1);
    CHECK(rows_match(b.data, 0, 1, up, 1e-4) == 0.0);
    d.vertex_count = 0;
    prt_scene_destroy(s);
  }
  // An OBJ whose vn points against the winding (counter-clockwise seen from +z: the winding's
  // normal is +z, vn is -z): prt uses the file's normal (conventions section 5), no warning.
  {
    prt_test::TempDir dir("extremes-flip");
    const std::string path = dir.file("flip.obj");
    prt_test::write_file(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 -1\nf 1//1 2//1 3//1\n");
    prt_scene* s = nullptr;
    REQUIRE(prt_scene_create(ctx, &s) == PRT_OK);
    REQUIRE(prt_scene_load_mesh(s, path.c_str(), nullptr) == PRT_OK);
    REQUIRE(prt_scene_commit(s) == PRT_OK);
    size_t nw = 1;
    REQUIRE(prt_scene_warning_count(s, &nw) == PRT_OK);
    CHECK(nw == 0);
    prt_scene_data sd = {sizeof sd};
    REQUIRE(prt_scene_get_data(s, &sd) == PRT_OK);
    CHECK(sd.normals[2] == -1.0f);
    d.type = PRT_TRANSPORT_UNSHADOWED;
    CHECK(rows_match(bake(ctx, s, d), 0, 3, down, 1e-6) == 0.0);
    d.type = PRT_TRANSPORT_SHADOWED;  // the triangle is in its own tangent plane: exact
    CHECK(rows_match(bake(ctx, s, d), 0, 3, down, 1e-6) == 0.0);
    prt_scene_destroy(s);
  }
}
