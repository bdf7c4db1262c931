// Environment projection (conventions section 2) against closed forms, through the public API.
#include <catch2/catch.hpp>

#include <array>
#include <cstdio>
#include <cstring>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include "prt.h"
#include "support.hpp"

using prt_test::Context;

namespace {

constexpr double kPi = 3.14159265358979323846;
using Dir = std::array<double, 3>;
using Radiance = std::function<std::array<double, 3>(const Dir&)>;

// The cube tables transcribed from docs/conventions.md section 2.1 (independent of
// lib/env/cube.cpp): face (in prt_face order) -> direction before normalising.
Dir gl_direction(int face, double u, double v) {
  switch (face) {
    case PRT_FACE_POSX: return {1, -v, -u};
    case PRT_FACE_NEGX: return {-1, -v, u};
    case PRT_FACE_POSY: return {u, 1, v};
    case PRT_FACE_NEGY: return {u, -1, -v};
    case PRT_FACE_POSZ: return {u, -v, 1};
    default: return {-u, -v, -1};
  }
}

Dir games202_direction(int face, double u, double v) {
  // Rows of the conventions table (file name -> X, Y, Z), direction = X u + Y v + Z.
  static const double t[6][9] = {
      {0, 0, 1, 0, -1, 0, 1, 0, 0},    // posx
      {0, 0, 1, 0, -1, 0, -1, 0, 0},   // negx
      {1, 0, 0, 0, 0, -1, 0, -1, 0},   // posy
      {1, 0, 0, 0, 0, 1, 0, 1, 0},     // negy
      {-1, 0, 0, 0, -1, 0, 0, 0, -1},  // posz
      {1, 0, 0, 0, -1, 0, 0, 0, 1},    // negz
  };
  const double* a = t[face];
  return {a[0] * u + a[3] * v + a[6], a[1] * u + a[4] * v + a[7], a[2] * u + a[5] * v + a[8]};
}

Dir normalise(Dir d) {
  const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  return {d[0] / n, d[1] / n, d[2] / n};
}

struct Cube {
  int w;
  std::vector<float> pix[6];
  prt_image faces[6];
};

void make_views(Cube& c) {
  for (int f = 0; f < 6; ++f) c.faces[f] = {c.pix[f].data(), c.w, c.w, 3, 0};
}

Cube sample_cube(int w, prt_cube_layout layout, const Radiance& L) {
  Cube c;
  c.w = w;
  for (int f = 0; f < 6; ++f) {
    c.pix[f].resize(size_t(w) * w * 3);
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x) {
        const double u = 2.0 * (x + 0.5) / w - 1.0, v = 2.0 * (y + 0.5) / w - 1.0;
        const Dir d = normalise(layout == PRT_LAYOUT_GL ? gl_direction(f, u, v) : games202_direction(f, u, v));
        const auto rgb = L(d);
        for (int ch = 0; ch < 3; ++ch) c.pix[f][(size_t(y) * w + x) * 3 + ch] = float(rgb[ch]);
      }
  }
  make_views(c);
  return c;
}

std::vector<float> sample_latlong(int W, int H, const Radiance& L) {
  std::vector<float> img(size_t(W) * H * 3);
  for (int row = 0; row < H; ++row)
    for (int col = 0; col < W; ++col) {
      const double phi = 2 * kPi * ((col + 0.5) / W - 0.5), elev = kPi * (0.5 - (row + 0.5) / H);
      const Dir d = {std::cos(elev) * std::cos(phi), std::sin(elev), std::cos(elev) * std::sin(phi)};
      const auto rgb = L(d);
      for (int ch = 0; ch < 3; ++ch) img[(size_t(row) * W + col) * 3 + ch] = float(rgb[ch]);
    }
  return img;
}

prt_project_desc desc_for(int order, prt_cube_layout layout = PRT_LAYOUT_GL,
                          prt_precision precision = PRT_PRECISION_FLOAT) {
  prt_project_desc d = {sizeof d};
  d.order = order;
  d.layout = layout;
  d.precision = precision;
  return d;
}

std::vector<double> project(prt_context* ctx, const Cube& c, const prt_project_desc& d) {
  std::vector<double> out(3 * size_t(prt_sh_count(d.order)));
  const prt_status s = prt_env_project_cube(ctx, c.faces, &d, out.data());
  INFO(prt_last_error(ctx));
  REQUIRE(s == PRT_OK);
  return out;
}

std::vector<double> project_ll(prt_context* ctx, const std::vector<float>& img, int W, int H,
                               const prt_project_desc& d) {
  std::vector<double> out(3 * size_t(prt_sh_count(d.order)));
  const prt_image view = {img.data(), W, H, 3, 0};
  const prt_status s = prt_env_project_latlong(ctx, &view, &d, out.data());
  INFO(prt_last_error(ctx));
  REQUIRE(s == PRT_OK);
  return out;
}

// A band-limited map: per channel 1 + sum_k c_k Y_k up to band 3, with small random c_k so
// that it stays positive (the projection clamps negatives). Its exact coefficients are known.
struct BandLimited {
  static constexpr int kOrder = 3;
  std::vector<double> coeffs;  // 3 * 16, [3k + ch]
  BandLimited() {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-0.05, 0.05);
    coeffs.resize(3 * 16);
    for (double& c : coeffs) c = u(rng);
    for (int ch = 0; ch < 3; ++ch) coeffs[ch] = 2.0 * std::sqrt(kPi) * (1.0 + 0.25 * ch);
  }
  std::array<double, 3> operator()(const Dir& d) const {
    double y[16];
    REQUIRE(prt_sh_eval(kOrder, d[0], d[1], d[2], y) == PRT_OK);
    std::array<double, 3> rgb{0, 0, 0};
    for (int k = 0; k < 16; ++k)
      for (int ch = 0; ch < 3; ++ch) rgb[ch] += coeffs[3 * k + ch] * y[k];
    return rgb;
  }
  double exact(int k, int ch) const { return k < 16 ? coeffs[3 * k + ch] : 0.0; }
};

// Midpoint quadrature over texels with exact solid angles converges as h^2, so the error of
// the finer run is about |I_n - I_2n| / 3; we allow half the difference (1.5x the model) plus
// a floor for the input itself: the map is stored as float pixels, each off by up to
// 2^-24 |f|, which moves a coefficient by at most 2^-24 max|f| * integral |Y| <= that times
// sqrt(4 pi) (Cauchy-Schwarz).
void check_converges(const std::vector<double>& coarse, const std::vector<double>& fine,
                     const BandLimited& f) {
  const double max_f = 2.5;  // 1 + 0.25*2 + |sum of 15 terms of 0.05 * |Y| <= 0.75|
  const double floor = std::ldexp(1.0, -24) * max_f * std::sqrt(4 * kPi);
  for (size_t i = 0; i < fine.size(); ++i) {
    const int k = int(i / 3), ch = int(i % 3);
    const double err = std::abs(fine[i] - f.exact(k, ch));
    const double bound = 0.5 * std::abs(coarse[i] - fine[i]) + floor;
    INFO("k = " << k << " channel " << ch << " fine " << fine[i] << " exact " << f.exact(k, ch));
    CHECK(err <= bound);
  }
  // And the convergence is real: halving the texel size divides the worst error by ~4.
  double worst_coarse = 0, worst_fine = 0;
  for (size_t i = 0; i < fine.size(); ++i) {
    worst_coarse = std::max(worst_coarse, std::abs(coarse[i] - f.exact(int(i / 3), int(i % 3))));
    worst_fine = std::max(worst_fine, std::abs(fine[i] - f.exact(int(i / 3), int(i % 3))));
  }
  CHECK(worst_coarse / worst_fine > 3.0);
  CHECK(worst_coarse / worst_fine < 5.0);
}

}  // namespace

TEST_CASE("constant cube map gives only L00 = 2 sqrt(pi) c (6 x 1024^2, float)", "[project]") {
  Context ctx;
  const double c = 0.75;
  Cube cube = sample_cube(1024, PRT_LAYOUT_GL, [&](const Dir&) { return std::array<double, 3>{c, c, c}; });
  const auto L = project(ctx, cube, desc_for(2));
  // The bar: L00 within 1e-6 relative on 6M texels (summing in float loses ~1e-4).
  for (int ch = 0; ch < 3; ++ch) CHECK(std::abs(L[ch] / (2 * std::sqrt(kPi) * c) - 1) < 1e-6);
  // Every other coefficient cancels by the cube's symmetry; left over is float rounding of
  // the basis (~6e-8 relative per term) over a sum of magnitude |L00|.
  for (size_t i = 3; i < L.size(); ++i) CHECK(std::abs(L[i]) < 1e-6 * L[0]);
}

TEST_CASE("constant lat-long map gives only L00", "[project]") {
  Context ctx;
  const int W = 512, H = 256;
  const auto img = sample_latlong(W, H, [](const Dir&) { return std::array<double, 3>{1, 2, 3}; });
  const auto L = project_ll(ctx, img, W, H, desc_for(4));
  // The row solid angles sum to 4 pi exactly, so L00 is exact to rounding. (The other
  // coefficients carry the rows' h^2 quadrature error: the band-limited test bounds that.)
  for (int ch = 0; ch < 3; ++ch) CHECK(std::abs(L[ch] / (2 * std::sqrt(kPi) * (ch + 1)) - 1) < 1e-6);
}

TEST_CASE("band-limited map recovers its coefficients through both cube layouts", "[project]") {
  Context ctx;
  const BandLimited f;
  for (prt_cube_layout layout : {PRT_LAYOUT_GL, PRT_LAYOUT_GAMES202}) {
    INFO("layout " << int(layout));
    const auto d = desc_for(6, layout, PRT_PRECISION_DOUBLE);
    const auto coarse = project(ctx, sample_cube(64, layout, f), d);
    const auto fine = project(ctx, sample_cube(128, layout, f), d);
    check_converges(coarse, fine, f);
  }
}

TEST_CASE("band-limited map recovers its coefficients through a lat-long", "[project]") {
  Context ctx;
  const BandLimited f;
  const auto d = desc_for(6, PRT_LAYOUT_GL, PRT_PRECISION_DOUBLE);
  const auto coarse = project_ll(ctx, sample_latlong(256, 128, f), 256, 128, d);
  const auto fine = project_ll(ctx, sample_latlong(512, 256, f), 512, 256, d);
  check_converges(coarse, fine, f);
}

TEST_CASE("a cube map sampled with the wrong layout does not recover the map", "[project]") {
  // Guards the test above: if both layouts gave the same directions it would prove nothing.
  Context ctx;
  const BandLimited f;
  const auto L = project(ctx, sample_cube(64, PRT_LAYOUT_GL, f), desc_for(3, PRT_LAYOUT_GAMES202));
  double worst = 0;
  for (size_t i = 0; i < L.size(); ++i) worst = std::max(worst, std::abs(L[i] - f.exact(int(i / 3), int(i % 3))));
  CHECK(worst > 1e-2);
}

TEST_CASE("the two cube layouts relate texel for texel as the tables say", "[project]") {
  // Each games202 texel points where exactly one gl texel points: move every pixel to that gl
  // texel and the gl projection must equal the games202 one up to float summation order.
  Context ctx;
  const int w = 32;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Cube g;
  g.w = w;
  for (auto& p : g.pix) {
    p.resize(size_t(w) * w * 3);
    for (float& v : p) v = u(rng);
  }
  make_views(g);
  Cube moved;
  moved.w = w;
  for (auto& p : moved.pix) p.assign(size_t(w) * w * 3, -1.0f);
  for (int f = 0; f < 6; ++f)
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x) {
        const Dir d = games202_direction(f, 2.0 * (x + 0.5) / w - 1.0, 2.0 * (y + 0.5) / w - 1.0);
        bool found = false;
        for (int gf = 0; gf < 6 && !found; ++gf)
          for (int gy = 0; gy < w && !found; ++gy)
            for (int gx = 0; gx < w && !found; ++gx) {
              const Dir e = gl_direction(gf, 2.0 * (gx + 0.5) / w - 1.0, 2.0 * (gy + 0.5) / w - 1.0);
              if (std::abs(e[0] - d[0]) + std::abs(e[1] - d[1]) + std::abs(e[2] - d[2]) < 1e-12) {
                for (int ch = 0; ch < 3; ++ch)
                  moved.pix[gf][(size_t(gy) * w + gx) * 3 + ch] = g.pix[f][(size_t(y) * w + x) * 3 + ch];
                found = true;
              }
            }
        REQUIRE(found);
      }
  for (auto& p : moved.pix)
    for (float v : p) REQUIRE(v >= 0.0f);  // a bijection: every gl texel was filled
  make_views(moved);
  const auto a = project(ctx, g, desc_for(8, PRT_LAYOUT_GAMES202, PRT_PRECISION_DOUBLE));
  const auto b = project(ctx, moved, desc_for(8, PRT_LAYOUT_GL, PRT_PRECISION_DOUBLE));
  // Same terms, summed in another order, in double: rounding ~1e-16 * sum |terms| ~ 1e-14.
  for (size_t i = 0; i < a.size(); ++i) CHECK(std::abs(a[i] - b[i]) < 1e-12);
}

TEST_CASE("a bright +x spot lands on Y1,1 with the contract's sign", "[project]") {
  // posx centre texels under gl point along +x; Y11 = -sqrt(3/(4 pi)) x, so L11 < 0 and
  // L1-1, L10 vanish by symmetry. Under games202 posx also points along +x.
  Context ctx;
  for (prt_cube_layout layout : {PRT_LAYOUT_GL, PRT_LAYOUT_GAMES202}) {
    Cube c;
    c.w = 16;
    for (auto& p : c.pix) p.assign(16 * 16 * 3, 0.0f);
    for (int y = 7; y <= 8; ++y)
      for (int x = 7; x <= 8; ++x)
        for (int ch = 0; ch < 3; ++ch) c.pix[PRT_FACE_POSX][(y * 16 + x) * 3 + ch] = 1.0f;
    make_views(c);
    const auto L = project(ctx, c, desc_for(1, layout));
    CHECK(L[3 * 3] < 0);                              // L11
    CHECK(std::abs(L[3 * 1]) < 1e-6 * std::abs(L[9]));  // L1-1 (y)
    CHECK(std::abs(L[3 * 2]) < 1e-6 * std::abs(L[9]));  // L10 (z)
    CHECK(L[3 * 3] / L[0] == Approx(-std::sqrt(3.0)).epsilon(0.01));  // |x| ~ 1 in the spot
  }
}

TEST_CASE("float and double kernels agree - order 0 and the maximum order run", "[project]") {
  Context ctx;
  const BandLimited f;
  const Cube c = sample_cube(32, PRT_LAYOUT_GL, f);
  const auto a = project(ctx, c, desc_for(16, PRT_LAYOUT_GL, PRT_PRECISION_FLOAT));
  const auto b = project(ctx, c, desc_for(16, PRT_LAYOUT_GL, PRT_PRECISION_DOUBLE));
  // Float basis values carry ~1e-7 relative error (measured max 2e-6 absolute at l = 16 in
  // kernels/sh.cl, see the kernel basis test); summed over |f| <= 2.5 on 4 pi.
  for (size_t i = 0; i < a.size(); ++i) CHECK(std::abs(a[i] - b[i]) < 2e-5);

  const auto l0 = project(ctx, c, desc_for(0));
  CHECK(l0.size() == 3);
  CHECK(l0[0] == Approx(a[0]).epsilon(1e-7));
  const auto lmax = project(ctx, c, desc_for(PRT_MAX_ORDER));
  CHECK(lmax.size() == 3 * size_t(PRT_MAX_ORDER + 1) * (PRT_MAX_ORDER + 1));
  CHECK(lmax[0] == Approx(a[0]).epsilon(1e-7));
  for (double v : lmax) CHECK(std::isfinite(v));
}

TEST_CASE("negative pixels count as zero - NaN and Inf are errors naming the pixel", "[project][errors]") {
  Context ctx;
  Cube c = sample_cube(8, PRT_LAYOUT_GL, [](const Dir& d) { return std::array<double, 3>{-1, d[0], 1}; });
  auto L = project(ctx, c, desc_for(0));
  CHECK(L[0] == 0.0);                                   // all red values were negative
  CHECK(L[2] == Approx(2 * std::sqrt(kPi)).epsilon(1e-6));  // blue is the constant 1

  c.pix[PRT_FACE_NEGY][(3 * 8 + 5) * 3 + 1] = std::numeric_limits<float>::quiet_NaN();
  std::vector<double> out(3);
  auto d = desc_for(0);
  CHECK(prt_env_project_cube(ctx, c.faces, &d, out.data()) == PRT_ERROR_BAD_INPUT);
  const std::string msg = prt_last_error(ctx);
  CHECK_THAT(msg, Catch::Contains("negy") && Catch::Contains("(5, 3)") && Catch::Contains("NaN"));

  c.pix[PRT_FACE_NEGY][(3 * 8 + 5) * 3 + 1] = std::numeric_limits<float>::infinity();
  CHECK(prt_env_project_cube(ctx, c.faces, &d, out.data()) == PRT_ERROR_BAD_INPUT);
  CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains("Inf"));
}

TEST_CASE("cube faces must be square and equal", "[project][errors]") {
  Context ctx;
  Cube c = sample_cube(8, PRT_LAYOUT_GL, [](const Dir&) { return std::array<double, 3>{1, 1, 1}; });
  std::vector<double> out(27);
  auto d = desc_for(2);
  c.faces[PRT_FACE_POSZ].height = 4;
  CHECK(prt_env_project_cube(ctx, c.faces, &d, out.data()) == PRT_ERROR_BAD_INPUT);
  CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains("posz") && Catch::Contains("not square"));
  make_views(c);
  std::vector<float> small(4 * 4 * 3, 1.0f);
  c.faces[PRT_FACE_NEGX] = {small.data(), 4, 4, 3, 0};
  CHECK(prt_env_project_cube(ctx, c.faces, &d, out.data()) == PRT_ERROR_BAD_INPUT);
  CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains("negx") && Catch::Contains("4x4"));
}

TEST_CASE("projection arguments are validated", "[project][errors]") {
  Context ctx;
  Cube c = sample_cube(4, PRT_LAYOUT_GL, [](const Dir&) { return std::array<double, 3>{1, 1, 1}; });
  std::vector<double> out(3 * 66 * 66);
  auto d = desc_for(-1);
  CHECK(prt_env_project_cube(ctx, c.faces, &d, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains("order -1"));
  d = desc_for(PRT_MAX_ORDER + 1);
  CHECK(prt_env_project_cube(ctx, c.faces, &d, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
  d = desc_for(2);
  d.size = 4;
  CHECK(prt_env_project_cube(ctx, c.faces, &d, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains("prt_project_desc.size"));
  d = desc_for(2);
  d.layout = prt_cube_layout(7);
  CHECK(prt_env_project_cube(ctx, c.faces, &d, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
  d = desc_for(2);
  d.precision = prt_precision(9);
  CHECK(prt_env_project_cube(ctx, c.faces, &d, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
  d = desc_for(2);
  CHECK(prt_env_project_cube(nullptr, c.faces, &d, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK_THAT(std::string(prt_last_error(nullptr)), Catch::Contains("ctx is NULL"));
  CHECK(prt_env_project_cube(ctx, nullptr, &d, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(prt_env_project_cube(ctx, c.faces, &d, nullptr) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(prt_env_project_latlong(ctx, nullptr, &d, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(prt_env_project_file(ctx, nullptr, &d, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
  // A NULL descriptor means all defaults (order 2).
  CHECK(prt_env_project_cube(ctx, c.faces, nullptr, out.data()) == PRT_OK);
  CHECK(out[0] == Approx(2 * std::sqrt(kPi)).epsilon(1e-6));
  CHECK(std::string(prt_last_error(ctx)).empty());
}

TEST_CASE("cube-map folders and lat-long files project from disk", "[project][files]") {
  Context ctx;
  prt_test::TempDir dir("cube");
  // 1.0 is exact in RGBE, so the file path must give exactly the in-memory result.
  for (const char* face : {"posx", "negx", "posy", "negy", "posz", "negz"})
    prt_test::write_hdr(dir.file(std::string(face) + ".hdr"), 16, 16, std::vector<float>(16 * 16 * 3, 1.0f));
  auto d = desc_for(2);
  std::vector<double> out(27);
  REQUIRE(prt_env_project_file(ctx, dir.path.c_str(), &d, out.data()) == PRT_OK);
  CHECK(out[0] == Approx(2 * std::sqrt(kPi)).epsilon(1e-6));

  prt_test::write_hdr(dir.file("posx.exr.hdr"), 16, 16, std::vector<float>(16 * 16 * 3, 1.0f));  // not a face name
  REQUIRE(prt_env_project_file(ctx, dir.path.c_str(), &d, out.data()) == PRT_OK);

  prt_test::write_hdr(dir.file("posx.jpg"), 16, 16, std::vector<float>(16 * 16 * 3, 1.0f));
  CHECK(prt_env_project_file(ctx, dir.path.c_str(), &d, out.data()) == PRT_ERROR_BAD_INPUT);
  CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains("two images for face posx"));
  std::remove(dir.file("posx.jpg").c_str());

  std::remove(dir.file("negz.hdr").c_str());
  CHECK(prt_env_project_file(ctx, dir.path.c_str(), &d, out.data()) == PRT_ERROR_IO);
  CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains("no negz image"));

  prt_test::write_hdr(dir.file("negz.hdr"), 8, 8, std::vector<float>(8 * 8 * 3, 1.0f));
  CHECK(prt_env_project_file(ctx, dir.path.c_str(), &d, out.data()) == PRT_ERROR_BAD_INPUT);
  CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains("negz.hdr") && Catch::Contains("8x8"));

  prt_test::write_hdr(dir.file("ll.hdr"), 64, 32, std::vector<float>(64 * 32 * 3, 1.0f));
  REQUIRE(prt_env_project_file(ctx, dir.file("ll.hdr").c_str(), &d, out.data()) == PRT_OK);
  CHECK(out[0] == Approx(2 * std::sqrt(kPi)).epsilon(1e-6));

  CHECK(prt_env_project_file(ctx, dir.file("missing.exr").c_str(), &d, out.data()) == PRT_ERROR_IO);
  CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains("missing.exr"));
}

TEST_CASE("the same input gives the same bytes", "[project][determinism]") {
  Context ctx;
  const BandLimited f;
  const Cube c = sample_cube(48, PRT_LAYOUT_GL, f);
  const auto a = project(ctx, c, desc_for(8));
  const auto b = project(ctx, c, desc_for(8));
  Context other;
  const auto e = project(other, c, desc_for(8));
  CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
  CHECK(std::memcmp(a.data(), e.data(), a.size() * sizeof(double)) == 0);
}
