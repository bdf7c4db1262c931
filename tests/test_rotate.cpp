// SH rotation (docs/rotation.md): the public API's Ivanic-Ruedenberg matrices against exact
// quadrature of rotated band-limited maps, the group properties, orthogonality at orders 32 and
// 64, the homework's projection method (internal, lib/sh/rotate.hpp), the sign convention
// L'(w) = L(R^-1 w), misuse, and `prt rotate`.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "prt.h"
#include "sh/rotate.hpp"
#include "support.hpp"

using prt_test::parse_light;
using prt_test::run_cli;

namespace {

using Mat3 = std::array<double, 9>;
constexpr double kPi = 3.14159265358979323846;

Mat3 axis_angle(double x, double y, double z, double degrees) {
  Mat3 r{};
  INFO(prt_last_error(nullptr));
  REQUIRE(prt_rotation_axis_angle(x, y, z, degrees, r.data()) == PRT_OK);
  return r;
}

Mat3 random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  std::uniform_real_distribution<double> u(0.0, 360.0);
  return axis_angle(n(rng), n(rng), n(rng), u(rng));
}

Mat3 mul(const Mat3& a, const Mat3& b) {
  Mat3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r[3 * i + j] += a[3 * i + k] * b[3 * k + j];
  return r;
}

Mat3 transpose(const Mat3& a) {
  Mat3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r[3 * i + j] = a[3 * j + i];
  return r;
}

std::array<double, 3> rot_vec(const Mat3& r, const std::array<double, 3>& w) {
  return {r[0] * w[0] + r[1] * w[1] + r[2] * w[2], r[3] * w[0] + r[4] * w[1] + r[5] * w[2],
          r[6] * w[0] + r[7] * w[1] + r[8] * w[2]};
}

std::vector<double> blocks(int order, const Mat3& r) {
  std::vector<double> m(size_t(prt_sh_rotation_size(order)));
  INFO(prt_last_error(nullptr));
  REQUIRE(prt_sh_rotation_matrix(order, r.data(), m.data()) == PRT_OK);
  return m;
}

std::vector<double> rotate(int order, int channels, const Mat3& r, const std::vector<double>& in) {
  std::vector<double> out(in.size());
  INFO(prt_last_error(nullptr));
  REQUIRE(prt_sh_rotate(order, channels, r.data(), in.data(), out.data()) == PRT_OK);
  return out;
}

std::vector<double> eval(int order, const std::array<double, 3>& w) {
  std::vector<double> y(size_t(prt_sh_count(order)));
  REQUIRE(prt_sh_eval(order, w[0], w[1], w[2], y.data()) == PRT_OK);
  return y;
}

std::vector<double> random_coefficients(std::mt19937_64& rng, size_t n) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> v(n);
  for (double& x : v) x = u(rng);
  return v;
}

const double* block(const std::vector<double>& m, int l) { return m.data() + (l * (2 * l - 1) * (2 * l + 1)) / 3; }

// max |M M^T - I| over the blocks of bands 0..order.
double orthogonality_error(const std::vector<double>& m, int order) {
  double e = 0.0;
  for (int l = 0; l <= order; ++l) {
    const int n = 2 * l + 1;
    const double* b = block(m, l);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        double s = 0.0;
        for (int k = 0; k < n; ++k) s += b[i * n + k] * b[j * n + k];
        e = std::max(e, std::abs(s - (i == j ? 1.0 : 0.0)));
      }
  }
  return e;
}

double max_diff(const std::vector<double>& a, const std::vector<double>& b) {
  REQUIRE(a.size() == b.size());
  double e = 0.0;
  for (size_t i = 0; i < a.size(); ++i) e = std::max(e, std::abs(a[i] - b[i]));
  return e;
}

// Gauss-Legendre nodes and weights on [-1, 1], by Newton's method on P_n.
void gauss_legendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.assign(size_t(n), 0.0);
  w.assign(size_t(n), 0.0);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(kPi * (i + 0.75) / (n + 0.5)), dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
        p0 = p1, p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1.0);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    x[size_t(i)] = z;
    w[size_t(i)] = 2.0 / ((1.0 - z * z) * dp * dp);
  }
}

// The exact coefficients of w -> f(R^-1 w) for f = sum_k f[C k + c] Y_k: the integrand
// f(R^T w) Y_k(w) has degree <= 2L, so L+2 Gauss-Legendre nodes in cos(theta) (exact to degree
// 2L+3) times 2L+2 uniform azimuths (exact for trigonometric degree <= 2L+1) integrate it exactly.
std::vector<double> quadrature_rotated(int order, int channels, const Mat3& r, const std::vector<double>& f) {
  std::vector<double> zs, ws;
  gauss_legendre(order + 2, zs, ws);
  const int nphi = 2 * order + 2, count = prt_sh_count(order);
  const Mat3 rt = transpose(r);
  std::vector<double> out(f.size(), 0.0), fu(static_cast<size_t>(channels));
  for (size_t i = 0; i < zs.size(); ++i) {
    const double z = zs[i], s = std::sqrt(1.0 - z * z);
    for (int j = 0; j < nphi; ++j) {
      const double phi = 2.0 * kPi * (j + 0.5) / nphi, weight = ws[i] * 2.0 * kPi / nphi;
      const std::array<double, 3> w{s * std::cos(phi), s * std::sin(phi), z};
      const std::vector<double> yu = eval(order, rot_vec(rt, w)), yw = eval(order, w);
      std::fill(fu.begin(), fu.end(), 0.0);
      for (int k = 0; k < count; ++k)
        for (int c = 0; c < channels; ++c) fu[size_t(c)] += f[size_t(channels * k + c)] * yu[size_t(k)];
      for (int k = 0; k < count; ++k)
        for (int c = 0; c < channels; ++c)
          out[size_t(channels * k + c)] += weight * fu[size_t(c)] * yw[size_t(k)];
    }
  }
  return out;
}

std::vector<double> flatten(const std::vector<std::vector<double>>& rows) {
  std::vector<double> v;
  for (const auto& r : rows) {
    REQUIRE(r.size() == 3);
    v.insert(v.end(), r.begin(), r.end());
  }
  return v;
}

bool one_error_line(const std::string& err) {
  return err.rfind("prt: error: ", 0) == 0 && std::count(err.begin(), err.end(), '\n') == 1 && err.back() == '\n';
}

}  // namespace

TEST_CASE("rotation matches the exact projection of rotated band-limited maps at orders 2, 6, 16", "[rotate]") {
  // Tolerance 1e-12: the quadrature sums (L+2)(2L+2) terms of size |f| |Y| <= ~10 (coefficients
  // in [-1, 1]) with weights summing to 4 pi, so its rounding is ~1e-14; the recurrence's own error
  // up to order 16 is ~1e-14 (see the orthogonality test). The measured worst is 8.2e-15.
  std::mt19937_64 rng(20240601);
  for (int order : {2, 6, 16}) {
    const std::vector<double> f = random_coefficients(rng, 3 * size_t(prt_sh_count(order)));
    // The quadrature itself: with R = I it reproduces f.
    const Mat3 id = axis_angle(0, 0, 1, 0);
    CHECK(max_diff(quadrature_rotated(order, 3, id, f), f) < 1e-13);
    double worst = 0.0;
    for (int t = 0; t < 3; ++t) {
      const Mat3 r = random_rotation(rng);
      worst = std::max(worst, max_diff(rotate(order, 3, r, f), quadrature_rotated(order, 3, r, f)));
    }
    INFO("order " << order << ": max |M f - quadrature| = " << worst);
    CHECK(worst < 1e-12);
  }
}

TEST_CASE("rotation matrices carry the basis: Y(R w) = M(R) Y(w)", "[rotate]") {
  // The check of the Condon-Shortley sign mapping (lib/sh/rotate.cpp), over all orders' bands.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n;
  for (int order : {1, 2, 3, 16, 64}) {
    double worst = 0.0;
    for (int t = 0; t < 5; ++t) {
      const Mat3 r = random_rotation(rng);
      const std::array<double, 3> w{n(rng), n(rng), n(rng)};
      const double len = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
      const std::array<double, 3> u{w[0] / len, w[1] / len, w[2] / len};
      worst = std::max(worst, max_diff(rotate(order, 1, r, eval(order, u)), eval(order, rot_vec(r, u))));
    }
    INFO("order " << order << ": max |M Y(w) - Y(R w)| = " << worst);
    CHECK(worst < (order <= 16 ? 1e-13 : 1e-9));
  }
}

TEST_CASE("rotation composes, inverts by the transpose, and the identity is the identity", "[rotate]") {
  std::mt19937_64 rng(99);
  const int order = 16;
  for (int t = 0; t < 5; ++t) {
    const Mat3 r1 = random_rotation(rng), r2 = random_rotation(rng);
    const std::vector<double> m1 = blocks(order, r1), m2 = blocks(order, r2), m12 = blocks(order, mul(r1, r2)),
                              mt = blocks(order, transpose(r1));
    double comp = 0.0, inv = 0.0;
    for (int l = 0; l <= order; ++l) {
      const int n = 2 * l + 1;
      const double *a = block(m1, l), *b = block(m2, l), *ab = block(m12, l), *at = block(mt, l);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          double s = 0.0;
          for (int k = 0; k < n; ++k) s += a[i * n + k] * b[k * n + j];
          comp = std::max(comp, std::abs(s - ab[i * n + j]));
          inv = std::max(inv, std::abs(at[i * n + j] - a[j * n + i]));
        }
    }
    INFO("order 16: max |M(R1) M(R2) - M(R1 R2)| = " << comp << ", max |M(R^T) - M(R)^T| = " << inv);
    CHECK(comp < 1e-13);
    CHECK(inv < 1e-13);
    // On vectors, 3 channels: rotate by R2 then R1 = rotate by R1 R2; R then R^T = nothing.
    const std::vector<double> f = random_coefficients(rng, 3 * size_t(prt_sh_count(order)));
    CHECK(max_diff(rotate(order, 3, r1, rotate(order, 3, r2, f)), rotate(order, 3, mul(r1, r2), f)) < 1e-13);
    CHECK(max_diff(rotate(order, 3, transpose(r1), rotate(order, 3, r1, f)), f) < 1e-13);
  }
  // The identity (and a zero angle about any axis) gives exactly the identity.
  for (const Mat3& id : {Mat3{1, 0, 0, 0, 1, 0, 0, 0, 1}, axis_angle(1, 2, 3, 0), axis_angle(0, 0, 1, 360)}) {
    const std::vector<double> m = blocks(32, id);
    for (int l = 0; l <= 32; ++l) {
      const int n = 2 * l + 1;
      for (int i = 0; i < n * n; ++i) REQUIRE(block(m, l)[i] == (i % (n + 1) == 0 ? 1.0 : 0.0));
    }
    const std::vector<double> f = random_coefficients(rng, 5 * size_t(prt_sh_count(8)));
    CHECK(rotate(8, 5, id, f) == f);
  }
}

TEST_CASE("channels are independent and rotation in place equals out of place", "[rotate]") {
  std::mt19937_64 rng(3);
  const int order = 6, count = prt_sh_count(order);
  const Mat3 r = random_rotation(rng);
  for (int channels : {1, 2, 3, 7}) {
    const std::vector<double> f = random_coefficients(rng, size_t(channels) * size_t(count));
    const std::vector<double> g = rotate(order, channels, r, f);
    std::vector<double> inplace = f;
    REQUIRE(prt_sh_rotate(order, channels, r.data(), inplace.data(), inplace.data()) == PRT_OK);
    CHECK(inplace == g);
    for (int c = 0; c < channels; ++c) {
      std::vector<double> one(static_cast<size_t>(count));
      for (int k = 0; k < count; ++k) one[size_t(k)] = f[size_t(channels * k + c)];
      const std::vector<double> rot = rotate(order, 1, r, one);
      for (int k = 0; k < count; ++k) REQUIRE(rot[size_t(k)] == g[size_t(channels * k + c)]);
    }
  }
}

TEST_CASE("rotation matrices stay orthogonal at orders 32 and 64", "[rotate]") {
  // Measured worst over 1000 random rotations (lib/sh/rotate.cpp's recurrence, x86-64 double):
  // 5.6e-14 at order 32 and 3.7e-11 at order 64 (the issue quotes 2.5e-14 and 2.5e-11 for
  // google/spherical-harmonics' implementation of the same recurrence). The error grows with l: slowly
  // to l ~ 28, then about 2x every 4 bands, as rounding is amplified through the recurrence's
  // chain of bands. The bounds are ~10x the worst measured: a regression in the recurrence or
  // the sign mapping gives O(1) errors, not a factor of 10.
  std::mt19937_64 rng(64);
  std::vector<Mat3> rs{axis_angle(1, 0, 0, 45), axis_angle(0, 1, 0, 90), axis_angle(1, 1, 1, 179)};
  for (int t = 0; t < 12; ++t) rs.push_back(random_rotation(rng));
  double e32 = 0.0, e64 = 0.0;
  for (const Mat3& r : rs) {
    e32 = std::max(e32, orthogonality_error(blocks(32, r), 32));
    e64 = std::max(e64, orthogonality_error(blocks(64, r), 64));
  }
  std::printf("[rotate] orthogonality max|M M^T - I| over %zu rotations: order 32 %.2e, order 64 %.2e\n", rs.size(),
              e32, e64);
  CHECK(e32 < 5e-13);
  CHECK(e64 < 5e-10);
}

TEST_CASE("Ivanic-Ruedenberg and the homework's projection method agree on bands 1 and 2", "[rotate]") {
  // The directions are well conditioned: cond(A) = 1 for band 1 (the axes), 1.5478 for band 2
  // (the optimum on a cone, docs/rotation.md), so the projection is accurate to a few ulps.
  CHECK(prt::sh_projection_condition(1) == Approx(1.0).margin(1e-12));
  CHECK(prt::sh_projection_condition(2) == Approx(1.5477867823892).epsilon(1e-9));
  std::mt19937_64 rng(12);
  std::vector<Mat3> rs{axis_angle(0, 0, 1, 0), axis_angle(1, 0, 0, 90), axis_angle(0, 1, 0, 180),
                       axis_angle(1, -2, 0.5, 123.4)};
  for (int t = 0; t < 50; ++t) rs.push_back(random_rotation(rng));
  double worst = 0.0;
  for (const Mat3& r : rs) {
    const std::vector<double> m = blocks(2, r);
    for (int l = 1; l <= 2; ++l) {
      double p[25];
      prt::sh_rotation_band_projection(l, r.data(), p);
      for (int i = 0; i < (2 * l + 1) * (2 * l + 1); ++i) worst = std::max(worst, std::abs(p[i] - block(m, l)[i]));
    }
  }
  INFO("max |M_IR - M_projection| = " << worst);
  CHECK(worst < 1e-12);
  CHECK_THROWS(prt::sh_rotation_band_projection(3, rs[0].data(), nullptr));
}

TEST_CASE("rotating the environment by R moves what was at w to R w: 90 degrees about +x takes +z to -y", "[rotate]") {
  // A lobe at +z: f_k = Y_k(+z), f(w) = sum_l (2l+1)/(4 pi) P_l(w.z): 49/(4 pi) at +z, 7/(4 pi)
  // at -z for order 6.
  const int order = 6;
  const std::vector<double> f = eval(order, {0, 0, 1});
  const Mat3 r = axis_angle(1, 0, 0, 90);
  CHECK(r == Mat3{1, 0, 0, 0, 0, -1, 0, 1, 0});  // right-handed, exact at 90 degrees
  const std::vector<double> g = rotate(order, 1, r, f);
  auto value = [&](const std::array<double, 3>& w) {
    const std::vector<double> y = eval(order, w);
    double s = 0.0;
    for (size_t k = 0; k < y.size(); ++k) s += g[k] * y[k];
    return s;
  };
  const double peak = 49.0 / (4.0 * kPi), antipode = 7.0 / (4.0 * kPi);
  CHECK(value({0, -1, 0}) == Approx(peak).margin(1e-13));
  CHECK(value({0, 1, 0}) == Approx(antipode).margin(1e-13));
  for (const std::array<double, 3>& w : {std::array<double, 3>{1, 0, 0}, {-1, 0, 0}, {0, 0, 1}, {0, 0, -1}})
    CHECK(value(w) < peak - 1.0);
  // L'(w) = L(R^-1 w) at arbitrary w.
  for (const std::array<double, 3>& w : {std::array<double, 3>{0.6, 0, 0.8}, {0, 0.28, -0.96}}) {
    const std::vector<double> y = eval(order, rot_vec(transpose(r), w));
    double s = 0.0;
    for (size_t k = 0; k < y.size(); ++k) s += f[k] * y[k];
    CHECK(value(w) == Approx(s).margin(1e-13));
  }
}

TEST_CASE("rotation API misuse is INVALID_ARGUMENT with a message", "[rotate]") {
  const Mat3 id{1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::vector<double> in(3 * 9, 1.0), out(3 * 9), m(35);
  auto expect = [](prt_status s, const char* needle) {
    CHECK(s == PRT_ERROR_INVALID_ARGUMENT);
    const std::string msg = prt_last_error(nullptr);
    INFO(msg);
    CHECK(msg.find(needle) != std::string::npos);
  };
  const Mat3 stretched{1, 0, 0, 0, 1, 0, 0, 0, 1.001};
  expect(prt_sh_rotate(2, 3, stretched.data(), in.data(), out.data()), "not orthonormal");
  expect(prt_sh_rotation_matrix(2, stretched.data(), m.data()), "= 0.002 (allowed 1e-6)");
  const Mat3 mirror{1, 0, 0, 0, 1, 0, 0, 0, -1};
  expect(prt_sh_rotate(2, 3, mirror.data(), in.data(), out.data()), "determinant -1");
  const Mat3 bad{1, 0, 0, 0, NAN, 0, 0, 0, 1};
  expect(prt_sh_rotate(2, 3, bad.data(), in.data(), out.data()), "not finite");
  expect(prt_sh_rotate(65, 3, id.data(), in.data(), out.data()), "order 65");
  expect(prt_sh_rotation_matrix(-1, id.data(), m.data()), "order -1");
  expect(prt_sh_rotate(2, 0, id.data(), in.data(), out.data()), "channels is 0");
  expect(prt_sh_rotate(2, 3, nullptr, in.data(), out.data()), "rotation is NULL");
  expect(prt_sh_rotate(2, 3, id.data(), nullptr, out.data()), "in is NULL");
  expect(prt_sh_rotate(2, 3, id.data(), in.data(), nullptr), "out is NULL");
  expect(prt_sh_rotation_matrix(2, id.data(), nullptr), "out is NULL");
  double r[9];
  expect(prt_rotation_axis_angle(0, 0, 0, 90, r), "axis is zero");
  expect(prt_rotation_axis_angle(0, 0, 1, INFINITY, r), "angle must be finite");
  expect(prt_rotation_axis_angle(0, NAN, 1, 9, r), "axis must be finite");
  expect(prt_rotation_axis_angle(0, 0, 1, 9, nullptr), "out is NULL");
  CHECK(prt_sh_rotation_size(2) == 35);
  CHECK(prt_sh_rotation_size(64) == 366145);
  CHECK(prt_sh_rotation_size(65) == 0);
  CHECK(prt_sh_rotation_size(-1) == 0);

  // Within 1e-6 of a rotation is accepted and snapped to the nearest rotation.
  std::mt19937_64 rng(5);
  Mat3 rough = random_rotation(rng);
  for (double& v : rough) v = double(float(v));  // a float-accurate matrix, ~6e-8 off
  const std::vector<double> mr = blocks(32, rough);
  CHECK(orthogonality_error(mr, 32) < 5e-13);
  CHECK(prt_last_error(nullptr) == std::string());
}

TEST_CASE("prt_light_read reads what prt_light_write wrote", "[rotate]") {
  prt_test::TempDir dir("rotate-light");
  const std::string path = dir.file("light.txt");
  std::mt19937_64 rng(8);
  const std::vector<double> rgb = random_coefficients(rng, 3 * 16);
  REQUIRE(prt_light_write(nullptr, rgb.data(), 3, path.c_str()) == PRT_OK);
  int order = -1;
  REQUIRE(prt_light_read(nullptr, path.c_str(), nullptr, 0, &order) == PRT_OK);
  CHECK(order == 3);
  std::vector<double> back(48);
  order = -1;
  CHECK(prt_light_read(nullptr, path.c_str(), back.data(), 47, &order) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(order == 3);
  CHECK(std::string(prt_last_error(nullptr)).find("capacity 47") != std::string::npos);
  REQUIRE(prt_light_read(nullptr, path.c_str(), back.data(), back.size(), &order) == PRT_OK);
  for (size_t i = 0; i < rgb.size(); ++i) CHECK(std::abs(back[i] - rgb[i]) <= 5e-9 * std::abs(rgb[i]));
  CHECK(prt_light_read(nullptr, nullptr, back.data(), back.size(), &order) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(prt_light_read(nullptr, path.c_str(), back.data(), back.size(), nullptr) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(prt_light_read(nullptr, dir.file("missing.txt").c_str(), back.data(), back.size(), &order) == PRT_ERROR_IO);
  prt_test::write_file(dir.file("five.txt"), "1 2 3\n1 2 3\n1 2 3\n1 2 3\n1 2 3\n");
  CHECK(prt_light_read(nullptr, dir.file("five.txt").c_str(), back.data(), back.size(), &order) ==
        PRT_ERROR_BAD_INPUT);
  CHECK(std::string(prt_last_error(nullptr)).find("five.txt") != std::string::npos);
}

TEST_CASE("prt rotate: 90 then -90 degrees gives back the light within 9-digit rounding", "[rotate][cli]") {
  prt_test::TempDir dir("cli-rotate");
  const std::string orig = dir.file("light.txt"), a = dir.file("a.txt"), b = dir.file("b.txt");
  const int order = 4, count = prt_sh_count(order);
  std::mt19937_64 rng(4);
  REQUIRE(prt_light_write(nullptr, random_coefficients(rng, 3 * size_t(count)).data(), order, orig.c_str()) == PRT_OK);
  const std::vector<double> o = flatten(parse_light(prt_test::read_file(orig)));

  auto r = run_cli({"rotate", orig, "--axis", "1,2,3", "--angle", "90", "-o", a});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.empty());
  CHECK(r.err.empty());
  r = run_cli({"rotate", a, "--axis", "1,2,3", "--angle", "-90", "-o", b});
  REQUIRE(r.exit_code == 0);
  const std::vector<double> back = flatten(parse_light(prt_test::read_file(b)));
  REQUIRE(back.size() == o.size());
  // a.txt rounds each value to 9 digits (relative 5e-9); rotating back preserves the 2-norm of
  // that error within each band, and b.txt rounds once more: per band,
  // |b - o| <= 5e-9 (|o_band|_2 + |b|) <= 1e-8 |o_band|_2 for each channel.
  for (int l = 0; l <= order; ++l)
    for (int c = 0; c < 3; ++c) {
      double norm = 0.0;
      for (int k = l * l; k < (l + 1) * (l + 1); ++k) norm += o[size_t(3 * k + c)] * o[size_t(3 * k + c)];
      norm = std::sqrt(norm);
      for (int k = l * l; k < (l + 1) * (l + 1); ++k)
        CHECK(std::abs(back[size_t(3 * k + c)] - o[size_t(3 * k + c)]) <= 1e-8 * norm);
    }

  // Without -o the rotated light goes to stdout, as prt_sh_rotate computes it.
  r = run_cli({"rotate", orig, "--axis", "0,0,2", "--angle", "30"});
  REQUIRE(r.exit_code == 0);
  const std::vector<double> printed = flatten(parse_light(r.out));
  const std::vector<double> expected = rotate(order, 3, axis_angle(0, 0, 1, 30), o);
  REQUIRE(printed.size() == expected.size());
  for (size_t i = 0; i < printed.size(); ++i) CHECK(std::abs(printed[i] - expected[i]) <= 5e-9 * std::abs(expected[i]) + 1e-300);
}

TEST_CASE("prt rotate errors: one line, exit 1, no output file", "[rotate][cli]") {
  prt_test::TempDir dir("cli-rotate-err");
  const std::string light = dir.file("light.txt"), out = dir.file("out.txt");
  prt_test::write_file(light, "1 2 3\n0.1 0.2 0.3\n0.4 0.5 0.6\n0.7 0.8 0.9\n");
  prt_test::write_file(dir.file("five.txt"), "1 2 3\n1 2 3\n1 2 3\n1 2 3\n1 2 3\n");
  struct Case {
    std::vector<std::string> args;
    std::string needle;
  };
  const std::vector<Case> cases{
      {{"rotate", dir.file("missing.txt"), "--axis", "0,0,1", "--angle", "90", "-o", out}, "missing.txt"},
      {{"rotate", light, "--axis", "1,2", "--angle", "90", "-o", out}, "--axis '1,2'"},
      {{"rotate", light, "--axis", "1,2,3,4", "--angle", "90", "-o", out}, "--axis"},
      {{"rotate", light, "--axis", "1,x,3", "--angle", "90", "-o", out}, "--axis"},
      {{"rotate", light, "--axis", "0,0,0", "--angle", "90", "-o", out}, "axis is zero"},
      {{"rotate", dir.file("five.txt"), "--axis", "0,0,1", "--angle", "90", "-o", out}, "5 lines"},
      {{"rotate", light, "--axis", "0,0,1", "--angle", "ninety", "-o", out}, "--angle"},
      {{"rotate", light, "--angle", "90", "-o", out}, "--axis"},
      {{"rotate", light, "--axis", "0,0,1", "-o", out}, "--angle"},
  };
  for (const Case& c : cases) {
    const auto r = run_cli(c.args);
    INFO(c.args[1] << " " << c.args[3] << ": " << r.err);
    CHECK(r.exit_code == 1);
    CHECK(one_error_line(r.err));
    CHECK(r.err.find(c.needle) != std::string::npos);
    CHECK(r.out.empty());
    CHECK_FALSE(prt_test::file_exists(out));
  }
}
