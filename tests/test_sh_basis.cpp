// The real SH basis of docs/conventions.md §1 (and the clamped-cosine weights of §3), through the
// public prt_sh_eval / prt_sh_count unless a test says otherwise.
//
// Reference values come from tests/data/sh_oracle.txt, written by tests/tools/make_sh_oracle.py
// from scipy.special.sph_harm_y (independent of prt; regenerate with the command in the
// script's docstring). Everything else is checked against exact identities: closed forms,
// orthonormality under a quadrature that is exact for the products, Funk-Hecke.
//
// Error scale used throughout: |Y_lm| <= s_l = sqrt((2l+1)/(4 pi)) for every m (the addition
// theorem: sum_m Y_lm(w)^2 = s_l^2), so errors are measured relative to the band scale s_l.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cfloat>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "prt.h"
#include "sh/sh.hpp"

#ifndef PRT_TEST_DATA
#error "PRT_TEST_DATA (the tests/data folder, as a string) must be defined by the build"
#endif

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = std::numeric_limits<double>::epsilon();  // 2.2e-16

int idx(int l, int m) { return l * (l + 1) + m; }
double band_scale(int l) { return std::sqrt((2.0 * l + 1.0) / (4.0 * kPi)); }

// Per-value tolerance against the oracle, and between two evaluations of the same ray:
//   value_tol(l, w) = s_l * (1e-14 + eps/2 * c(l, w)),  c = min(l(l+1)/2, (l+1)/sin(theta)),
// with c = 0 on the exact z axis (x = y = 0: any normalisation is exact there).
// - 1e-14 s_l covers the two evaluation errors. Measured against mpmath (30 digits) over the
//   oracle's directions: prt's recurrence <= 3.6e-15 s_l (2.8e-15 at the exact poles), scipy's
//   <= 7.6e-15 s_l (l = 32, m = 0 at the exact poles; <= 5.8e-15 at order 64).
// - The second term is the conditioning of the input, not an evaluation error: a normalised
//   direction in double is off the true ray by up to ~1 ulp per component, and one ulp of z
//   (eps/2 near |z| = 1) moves Y_lm by eps/2 |dY_lm/dz|, where |dY_lm/dz| <= l(l+1)/2 s_l
//   (Markov; attained by m = 0 at the poles) and <= (l+1)/sin(theta) s_l (Bernstein). It
//   matters near the poles: at polar angle 1e-6 z = 1 - 5e-13, one ulp of z is a 2e-4 relative
//   change of theta^2, and no z-based evaluation can be nearer than half an ulp of z, up to
//   2.9e-14 s_l at l = 32 (prt, with the stand-in normalisation: 1.5e-14 s_l off mpmath).
// Measured |prt - oracle| / s_l (max): 4.4e-15 at the random and equator directions of order
// 32; 5.1e-15 at the exact poles (l = 32, m = 0: scipy's own error); 1.46e-14 at the near
// poles (l = 32, m = 0: the conditioning above); 7.3e-15 at order 64 (l = 62, m = 62).
// Largest |prt - oracle| / value_tol: 0.24 (order 32 random), 0.51 (exact poles), 0.27 (near
// poles, l = 15, m = 0), 0.44 (order 64, l = 52, m = 52): the tolerance is 2x..4x the measured
// error, while a sign or normalisation slip in any (l, m) is O(s_l) at most of the directions.
double value_tol(int l, double x, double y, double z) {
  double c = 0.0;
  if (x != 0.0 || y != 0.0) {
    const double sin_theta = std::hypot(x, y) / std::hypot(std::hypot(x, y), z);
    c = std::fmin(0.5 * l * (l + 1.0), (l + 1.0) / sin_theta);
  }
  return band_scale(l) * (1e-14 + 0.5 * kEps * c);
}

struct OracleBlock {
  int order = 0;
  double x = 0, y = 0, z = 0;
  std::vector<double> values;
};

std::vector<OracleBlock> read_oracle(const std::string& path) {
  std::ifstream in(path);
  INFO("oracle file: " << path);
  REQUIRE(in.good());
  std::vector<OracleBlock> blocks;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string tag;
    OracleBlock b;
    ls >> tag >> b.order >> b.x >> b.y >> b.z;
    INFO("line: " << line);
    REQUIRE(tag == "dir");
    REQUIRE(!ls.fail());
    REQUIRE(b.order >= 0);
    REQUIRE(b.order <= PRT_MAX_ORDER);
    const int n = (b.order + 1) * (b.order + 1);
    b.values.resize(size_t(n));
    for (int k = 0; k < n; ++k) {
      REQUIRE(std::getline(in, line));
      char* end = nullptr;
      b.values[size_t(k)] = std::strtod(line.c_str(), &end);
      INFO("value line " << k << ": " << line);
      REQUIRE(end != line.c_str());
    }
    blocks.push_back(std::move(b));
  }
  return blocks;
}

// P_n(t) and P_n'(t) by the three-term recurrence (n >= 1, |t| < 1).
void legendre_and_derivative(int n, double t, double& pn, double& dpn) {
  double p0 = 1.0, p1 = t;  // P_{k-1}, P_k
  for (int k = 2; k <= n; ++k) {
    const double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
    p0 = p1;
    p1 = p2;
  }
  pn = p1;
  dpn = n * (t * p1 - p0) / (t * t - 1.0);
}

// Gauss-Legendre rule with n nodes on [-1, 1] (exact for polynomials of degree <= 2n - 1):
// Newton's method on P_n from the usual cosine guesses, weights 2 / ((1 - x^2) P_n'(x)^2).
void gauss_legendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.assign(size_t(n), 0.0);
  w.assign(size_t(n), 0.0);
  for (int i = 0; i < n; ++i) {
    double t = std::cos(kPi * (i + 0.75) / (n + 0.5)), p = 0.0, dp = 1.0;
    for (int it = 0; it < 100; ++it) {  // quadratic convergence: 3 to 5 steps
      legendre_and_derivative(n, t, p, dp);
      const double dt = p / dp;
      t -= dt;
      if (std::fabs(dt) <= 2.0 * kEps) break;
    }
    legendre_and_derivative(n, t, p, dp);
    x[size_t(i)] = t;
    w[size_t(i)] = 2.0 / ((1.0 - t) * (1.0 + t) * dp * dp);
  }
}

// The rule itself must be right, or the identities below prove nothing.
void check_gauss_legendre(int n, const std::vector<double>& x, const std::vector<double>& w) {
  INFO("Gauss-Legendre n = " << n);
  for (int d = 0; d <= 2 * n - 1; ++d) {
    double s = 0.0;
    for (int i = 0; i < n; ++i) s += w[size_t(i)] * std::pow(x[size_t(i)], d);
    const double exact = (d % 2 == 1) ? 0.0 : 2.0 / (d + 1.0);
    INFO("degree " << d);
    REQUIRE(std::fabs(s - exact) < 1e-14);
  }
}

// Quadrature nodes on the sphere: n Gauss-Legendre rings in z = cos(theta), each with na
// uniform azimuths. Integrates a polynomial of degree <= 2n - 1 in z times a trigonometric
// polynomial of degree < na in the azimuth exactly. Node (i, j) is x[i*na + j], ...; its weight
// is ring_w[i] (Gauss weight times 2 pi / na).
//
// Sums over the rule are taken in two levels, over each ring's na azimuths and then over the n
// rings: naive accumulation of all n*na same-sign terms in one variable costs ~sqrt(n na) eps
// (measured: the L = 64 Gram diagonal came out 6e-14 off with one level, against ~1e-14 with
// two), which would hide the basis' own error.
struct SphereRule {
  int n = 0, na = 0;
  std::vector<double> x, y, z, ring_w;
};

SphereRule sphere_rule(int n, int na) {
  std::vector<double> gz, gw;
  gauss_legendre(n, gz, gw);
  check_gauss_legendre(n, gz, gw);
  SphereRule r;
  r.n = n;
  r.na = na;
  for (int i = 0; i < n; ++i) {
    const double zi = gz[size_t(i)];
    const double s = std::sqrt((1.0 - zi) * (1.0 + zi));
    for (int j = 0; j < na; ++j) {
      const double p = 0.3 + 2.0 * kPi * j / na;  // any offset: the rule is exact for all
      r.x.push_back(s * std::cos(p));
      r.y.push_back(s * std::sin(p));
      r.z.push_back(zi);
    }
    r.ring_w.push_back(gw[size_t(i)] * 2.0 * kPi / na);
  }
  return r;
}

std::vector<double> eval(int order, double x, double y, double z) {
  std::vector<double> v(size_t((order + 1) * (order + 1)), std::nan(""));
  const prt_status s = prt_sh_eval(order, x, y, z, v.data());
  INFO("prt_sh_eval(" << order << ", " << x << ", " << y << ", " << z << ")");
  REQUIRE(s == PRT_OK);
  return v;
}

// max over k of |a_k - b_k| / value_tol(l(k), dir); <= 1 passes. Reports the worst index.
double worst_ratio(int order, const std::vector<double>& a, const std::vector<double>& b,
                   const std::vector<double>& dir, int* worst_k = nullptr) {
  double worst = 0.0;
  for (int l = 0; l <= order; ++l) {
    for (int m = -l; m <= l; ++m) {
      const int k = idx(l, m);
      double r = std::fabs(a[size_t(k)] - b[size_t(k)]) / value_tol(l, dir[0], dir[1], dir[2]);
      if (std::isnan(r)) r = std::numeric_limits<double>::infinity();
      if (r > worst) {
        worst = r;
        if (worst_k) *worst_k = k;
      }
    }
  }
  return worst;
}

std::vector<double> random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  for (;;) {
    const double x = g(rng), y = g(rng), z = g(rng);
    const double n = std::sqrt(x * x + y * y + z * z);
    if (n > 1e-3) return {x / n, y / n, z / n};
  }
}

}  // namespace

TEST_CASE("SH basis matches the scipy oracle up to order 64 including the poles", "[sh]") {
  const std::vector<OracleBlock> blocks = read_oracle(PRT_TEST_DATA "/sh_oracle.txt");
  // The golden file's shape (tests/tools/make_sh_oracle.py): 25 directions at order 32
  // (20 random, 2 poles, 2 near-poles, 1 equator) and 4 at order 64.
  int n32 = 0, n64 = 0, poles = 0, near_poles = 0, equator = 0;
  for (const OracleBlock& b : blocks) {
    n32 += b.order == 32;
    n64 += b.order == 64;
    if (b.x == 0.0 && b.y == 0.0) ++poles;
    if (b.x != 0.0 && std::fabs(b.z) > 0.999999999999) ++near_poles;
    if (b.z == 0.0) ++equator;
  }
  REQUIRE(n32 == 25);
  REQUIRE(n64 == 4);
  REQUIRE(poles == 2);
  REQUIRE(near_poles == 2);
  REQUIRE(equator == 1);

  for (const OracleBlock& b : blocks) {
    REQUIRE(prt_sh_count(b.order) == int(b.values.size()));
    const std::vector<double> v = eval(b.order, b.x, b.y, b.z);
    int k = 0;
    const double r = worst_ratio(b.order, v, b.values, {b.x, b.y, b.z}, &k);
    const int l = int(std::sqrt(double(k)));
    INFO("direction (" << b.x << ", " << b.y << ", " << b.z << "), order " << b.order);
    INFO("worst at k = " << k << " (l = " << l << ", m = " << k - l * (l + 1) << "): prt "
                         << v[size_t(k)] << ", oracle " << b.values[size_t(k)] << ", tolerance "
                         << value_tol(l, b.x, b.y, b.z));
    CHECK(r <= 1.0);
  }
}

TEST_CASE("SH bands 0..2 equal the Cartesian forms of conventions section 1", "[sh]") {
  const double c0 = 0.5 / std::sqrt(kPi);                // sqrt(1/(4 pi))
  const double c1 = std::sqrt(3.0 / (4.0 * kPi));        // 0.488603
  const double c2 = std::sqrt(15.0 / (4.0 * kPi));       // 1.092548
  const double c20 = std::sqrt(5.0 / (16.0 * kPi));      // 0.315392
  const double c22 = std::sqrt(15.0 / (16.0 * kPi));     // 0.546274
  std::mt19937_64 rng(202);
  std::vector<std::vector<double>> dirs = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0},
                                           {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int i = 0; i < 200; ++i) dirs.push_back(random_unit(rng));
  for (const std::vector<double>& d : dirs) {
    const double x = d[0], y = d[1], z = d[2];
    const double want[9] = {c0,
                            -c1 * y, c1 * z, -c1 * x,
                            c2 * x * y, -c2 * y * z, c20 * (3.0 * z * z - 1.0), -c2 * x * z,
                            c22 * (x * x - y * y)};
    const std::vector<double> v = eval(2, x, y, z);
    const std::vector<double> hi = eval(PRT_MAX_ORDER, x, y, z);  // a prefix of higher orders
    INFO("direction (" << x << ", " << y << ", " << z << ")");
    for (int k = 0; k < 9; ++k) {
      INFO("k = " << k << ": prt " << v[size_t(k)] << ", formula " << want[k]);
      CHECK(std::fabs(v[size_t(k)] - want[k]) <= 1e-15);
      CHECK(std::fabs(hi[size_t(k)] - want[k]) <= 1e-15);
    }
  }
}

TEST_CASE("prt_sh_eval normalises its direction and validates its arguments", "[sh]") {
  SECTION("prt_sh_count") {
    CHECK(prt_sh_count(0) == 1);
    CHECK(prt_sh_count(2) == 9);
    CHECK(prt_sh_count(PRT_MAX_ORDER) == (PRT_MAX_ORDER + 1) * (PRT_MAX_ORDER + 1));
    CHECK(prt_sh_count(-1) == 0);
    CHECK(prt_sh_count(PRT_MAX_ORDER + 1) == 0);
    CHECK(prt_sh_count(INT_MIN) == 0);
    CHECK(prt_sh_count(INT_MAX) == 0);
  }

  SECTION("non-normalised directions give the values of the normalised one") {
    std::mt19937_64 rng(303);
    const double scales[] = {1e-3, 0.5, 0.9999, 1.0001, 2.75, 1234.5, 1e6};
    for (int i = 0; i < 20; ++i) {
      const std::vector<double> d = random_unit(rng);
      const std::vector<double> ref = eval(PRT_MAX_ORDER, d[0], d[1], d[2]);
      for (double s : scales) {
        const std::vector<double> v = eval(PRT_MAX_ORDER, s * d[0], s * d[1], s * d[2]);
        INFO("direction (" << d[0] << ", " << d[1] << ", " << d[2] << ") times " << s);
        CHECK(worst_ratio(PRT_MAX_ORDER, v, ref, d) <= 1.0);
      }
    }
    // Axis directions of any length, and lower orders as prefixes of higher ones.
    const std::vector<double> zpole = eval(PRT_MAX_ORDER, 0, 0, 1);
    CHECK(worst_ratio(PRT_MAX_ORDER, eval(PRT_MAX_ORDER, 0, 0, 7.5), zpole, {0, 0, 1}) <= 1.0);
    const std::vector<double> low = eval(17, 0.3, -0.4, 0.5);
    const std::vector<double> high = eval(PRT_MAX_ORDER, 0.3, -0.4, 0.5);
    CHECK(worst_ratio(17, low, high, {0.3, -0.4, 0.5}) <= 1.0);
  }

  SECTION("invalid arguments") {
    std::vector<double> out(size_t((PRT_MAX_ORDER + 2) * (PRT_MAX_ORDER + 2)), 0.0);
    const double inf = std::numeric_limits<double>::infinity();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    CHECK(prt_sh_eval(2, 0.0, 0.0, 0.0, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK(prt_sh_eval(2, -0.0, -0.0, -0.0, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
    const double bad[] = {nan, inf, -inf};
    for (double b : bad) {
      INFO("non-finite component " << b);
      CHECK(prt_sh_eval(2, b, 0.0, 1.0, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
      CHECK(prt_sh_eval(2, 0.0, b, 1.0, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
      CHECK(prt_sh_eval(2, 1.0, 0.0, b, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
      CHECK(prt_sh_eval(2, b, b, b, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
    }
    CHECK(prt_sh_eval(-1, 0.0, 0.0, 1.0, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK(prt_sh_eval(PRT_MAX_ORDER + 1, 0.0, 0.0, 1.0, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK(prt_sh_eval(INT_MIN, 0.0, 0.0, 1.0, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK(prt_sh_eval(INT_MAX, 0.0, 0.0, 1.0, out.data()) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK(prt_sh_eval(2, 0.0, 0.0, 1.0, nullptr) == PRT_ERROR_INVALID_ARGUMENT);
    // The boundaries themselves are valid.
    CHECK(prt_sh_eval(0, 0.0, 0.0, 1.0, out.data()) == PRT_OK);
    CHECK(out[0] == Approx(0.5 / std::sqrt(kPi)).epsilon(1e-15));
    CHECK(prt_sh_eval(PRT_MAX_ORDER, 0.0, 0.0, 1.0, out.data()) == PRT_OK);
  }
}

// prt.h: the direction "need not be normalised but must be non-zero and finite", so every
// finite non-zero double triple is valid, including those whose squared length overflows or
// underflows in double (a naive sqrt(x*x + y*y + z*z) returns inf or 0 there). The scalings
// below are exact (powers of two, or the same multiple of each component), so the reference
// is the same ray.
TEST_CASE("prt_sh_eval accepts directions of any finite non-zero length", "[sh]") {
  const int L = PRT_MAX_ORDER;
  const double big = std::ldexp(1.0, 1000), small = std::ldexp(1.0, -1000);
  const std::vector<double> d = {0.48, -0.6, 0.64};
  const std::vector<double> ref = eval(L, d[0], d[1], d[2]);
  CHECK(worst_ratio(L, eval(L, big * d[0], big * d[1], big * d[2]), ref, d) <= 1.0);
  CHECK(worst_ratio(L, eval(L, small * d[0], small * d[1], small * d[2]), ref, d) <= 1.0);
  CHECK(worst_ratio(L, eval(L, DBL_MAX, DBL_MAX, -DBL_MAX), eval(L, 1, 1, -1), {1, 1, -1}) <= 1.0);
  CHECK(worst_ratio(L, eval(L, DBL_MIN, -DBL_MIN, DBL_MIN), eval(L, 1, -1, 1), {1, -1, 1}) <= 1.0);
  CHECK(worst_ratio(L, eval(L, DBL_TRUE_MIN, 0, 0), eval(L, 1, 0, 0), {1, 0, 0}) <= 1.0);
  CHECK(worst_ratio(L, eval(L, 0, 2 * DBL_TRUE_MIN, -DBL_TRUE_MIN), eval(L, 0, 2, -1),
                    {0, 2, -1}) <= 1.0);
}

// Orthonormality by quadrature. Y_a Y_b is, per ring, a polynomial of degree <= 2L in
// z = cos(theta) times a trigonometric polynomial of degree <= 2L in the azimuth (when
// |m_a| + |m_b| is odd it carries a sqrt(1 - z^2), but then |m_a| != |m_b| and its azimuthal
// part, of frequencies |m_a| +- |m_b| in 1..2L, sums to exactly zero). Gauss-Legendre with
// L + 1 nodes (exact to degree 2L + 1) times 2L + 1 uniform azimuths (exact below frequency
// 2L + 1) therefore integrates every product exactly: the Gram matrix is I up to rounding.
//
// Rounding bound: by Cauchy-Schwarz sum_n w_n |Y_a Y_b| <= 1, so G_ab carries (relative errors
// of the values, ~3e-15 at l = 64) x 2 + (summation: two-level sums, ~(sqrt(na) + sqrt(n)) eps)
// + (input conditioning: prt_sh_eval renormalises each node direction, moving z by up to an
// ulp, which near the poles moves the zonal Y_l0 by up to l(l+1)/2 ulp; see value_tol).
// Measured max |G - I| through prt_sh_eval (gcc 12 -O2, x86-64; -O3 -march=native in brackets):
//   L = 16: 4.2e-15 [6.4e-15] (full 289 x 289 matrix, 17 x 33 nodes)
//   L = 32: 1.3e-14 [1.1e-14] (full 1089 x 1089 matrix, 33 x 65 nodes)
//   L = 64: 1.3e-14 [1.3e-14] (the 4225 diagonal entries and 2000 pairs, 1000 uniform and 1000
//           with equal m, where orthogonality rests on the z integral alone; 65 x 129 nodes)
// The largest entries are zonal / near-zonal pairs: with prt::sh_eval_unit on the same
// (already unit) nodes, skipping the renormalisation, they drop to 3.1e-15, 6.0e-15 and
// 9.1e-15. Bound asserted: 1.5e-14 at L = 16, 3e-14 at L = 32 and 64
// (2.3x..3.5x the measured maximum, room for a different but correct normalisation). A wrong
// normalisation of one (l, m) moves its diagonal entry by far more; a wrong recurrence constant
// breaks orthogonality within an m column.
namespace {

double gram_full_max_deviation(int L) {
  const SphereRule r = sphere_rule(L + 1, 2 * L + 1);
  const size_t nn = r.x.size(), na = size_t(r.na);
  const int K = (L + 1) * (L + 1);
  const int Kp = (K + 3) / 4 * 4;  // rows padded with zeros to the 4 x 2 blocking below
  // A[a][n] = Y_a(node n), function-major so that each G_ab is a sum of contiguous products.
  std::vector<double> A(size_t(Kp) * nn, 0.0);
  std::vector<double> v(static_cast<size_t>(K));
  int failures = 0;
  for (size_t n = 0; n < nn; ++n) {
    failures += prt_sh_eval(L, r.x[n], r.y[n], r.z[n], v.data()) != PRT_OK;
    for (int a = 0; a < K; ++a) A[size_t(a) * nn + n] = v[size_t(a)];
  }
  REQUIRE(failures == 0);
  // G = sum_rings ring_w * (sum over the ring of Y_a Y_b), lower triangle in 4 x 2 blocks:
  // eight independent accumulators per pass (about 1.3e9 products at L = 32, ~0.4 s at -O2).
  double worst = 0.0;
  for (int a = 0; a < Kp; a += 4) {
    const double* a0 = &A[size_t(a) * nn];
    const double* a1 = a0 + nn;
    const double* a2 = a1 + nn;
    const double* a3 = a2 + nn;
    for (int b = 0; b < a + 4; b += 2) {
      const double* b0 = &A[size_t(b) * nn];
      const double* b1 = b0 + nn;
      double g[4][2] = {{0, 0}, {0, 0}, {0, 0}, {0, 0}};
      for (int i = 0; i < r.n; ++i) {
        double s00 = 0, s01 = 0, s10 = 0, s11 = 0, s20 = 0, s21 = 0, s30 = 0, s31 = 0;
        for (size_t n = size_t(i) * na, e = n + na; n < e; ++n) {
          const double x0 = b0[n], x1 = b1[n];
          s00 += a0[n] * x0;
          s01 += a0[n] * x1;
          s10 += a1[n] * x0;
          s11 += a1[n] * x1;
          s20 += a2[n] * x0;
          s21 += a2[n] * x1;
          s30 += a3[n] * x0;
          s31 += a3[n] * x1;
        }
        const double w = r.ring_w[size_t(i)];
        g[0][0] += w * s00;
        g[0][1] += w * s01;
        g[1][0] += w * s10;
        g[1][1] += w * s11;
        g[2][0] += w * s20;
        g[2][1] += w * s21;
        g[3][0] += w * s30;
        g[3][1] += w * s31;
      }
      for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 2; ++j) {
          const int ra = a + i, rb = b + j;
          if (ra >= K || rb >= K) continue;
          const double dev = std::fabs(g[i][j] - (ra == rb ? 1.0 : 0.0));
          if (!(dev <= worst)) worst = std::isnan(dev) ? HUGE_VAL : dev;
        }
      }
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("SH basis is orthonormal under an exact quadrature at orders 16 32 and 64", "[sh]") {
  SECTION("L = 16, full Gram matrix") { CHECK(gram_full_max_deviation(16) < 1.5e-14); }
  SECTION("L = 32, full Gram matrix") { CHECK(gram_full_max_deviation(32) < 3e-14); }
  SECTION("L = 64, diagonal and 2000 pairs") {
    const int L = 64, K = (L + 1) * (L + 1);
    std::mt19937_64 rng(404);
    std::uniform_int_distribution<int> any(0, K - 1);
    std::vector<std::pair<int, int>> pairs;
    while (pairs.size() < 1000) {  // uniform pairs: mostly orthogonal through the azimuth
      const int a = any(rng), b = any(rng);
      if (a != b) pairs.emplace_back(a, b);
    }
    std::uniform_int_distribution<int> mdist(-L, L);
    while (pairs.size() < 2000) {  // equal m, different l: orthogonal through the z integral
      const int m = mdist(rng);
      std::uniform_int_distribution<int> ldist(std::abs(m), L);
      const int la = ldist(rng), lb = ldist(rng);
      if (la != lb) pairs.emplace_back(idx(la, m), idx(lb, m));
    }
    const SphereRule r = sphere_rule(L + 1, 2 * L + 1);
    std::vector<double> diag(size_t(K), 0.0), off(pairs.size(), 0.0), v(static_cast<size_t>(K));
    std::vector<double> ring_diag(static_cast<size_t>(K)), ring_off(pairs.size());
    int failures = 0;
    for (int i = 0; i < r.n; ++i) {
      std::fill(ring_diag.begin(), ring_diag.end(), 0.0);
      std::fill(ring_off.begin(), ring_off.end(), 0.0);
      for (int j = 0; j < r.na; ++j) {
        const size_t n = size_t(i) * size_t(r.na) + size_t(j);
        failures += prt_sh_eval(L, r.x[n], r.y[n], r.z[n], v.data()) != PRT_OK;
        for (int a = 0; a < K; ++a) ring_diag[size_t(a)] += v[size_t(a)] * v[size_t(a)];
        for (size_t p = 0; p < pairs.size(); ++p)
          ring_off[p] += v[size_t(pairs[p].first)] * v[size_t(pairs[p].second)];
      }
      const double w = r.ring_w[size_t(i)];
      for (int a = 0; a < K; ++a) diag[size_t(a)] += w * ring_diag[size_t(a)];
      for (size_t p = 0; p < pairs.size(); ++p) off[p] += w * ring_off[p];
    }
    REQUIRE(failures == 0);
    double worst = 0.0;
    for (double g : diag) worst = std::fmax(worst, std::isnan(g) ? HUGE_VAL : std::fabs(g - 1.0));
    for (double g : off) worst = std::fmax(worst, std::isnan(g) ? HUGE_VAL : std::fabs(g));
    CHECK(worst < 3e-14);
  }
}

// Clamped cosine (conventions §3): prt::clamped_cosine_band(l) = A_l with
// integral max(n.w, 0) Y_lm(w) dw = A_l Y_lm(n).
TEST_CASE("Clamped-cosine band weights A_l", "[sh]") {
  SECTION("A_0..A_10, exact values") {
    const double want[11] = {kPi,       2.0 * kPi / 3.0, kPi / 4.0, 0.0, -kPi / 24.0,
                             0.0,       kPi / 64.0,      0.0,       -kPi / 128.0,
                             0.0,       7.0 * kPi / 1536.0};
    for (int l = 0; l <= 10; ++l) {
      INFO("l = " << l << ": prt " << prt::clamped_cosine_band(l) << ", exact " << want[l]);
      // Relative 1e-15; the zero weights must be exactly zero.
      CHECK(std::fabs(prt::clamped_cosine_band(l) - want[l]) <= 1e-15 * std::fabs(want[l]));
    }
  }

  SECTION("A_l = 2 pi integral_0^1 t P_l(t) dt for l = 0..64") {
    // t P_l(t) has degree <= 65: Gauss-Legendre with 40 nodes, mapped to [0, 1], is exact.
    std::vector<double> gx, gw;
    gauss_legendre(40, gx, gw);
    check_gauss_legendre(40, gx, gw);
    std::vector<double> integral(PRT_MAX_ORDER + 1, 0.0);
    for (size_t i = 0; i < gx.size(); ++i) {
      const double t = 0.5 * (gx[i] + 1.0), w = 0.5 * gw[i];
      double p0 = 1.0, p1 = t;  // P_0, P_1
      for (int l = 0; l <= PRT_MAX_ORDER; ++l) {
        const double pl = (l == 0) ? 1.0 : p1;
        integral[size_t(l)] += w * t * pl;
        if (l >= 1) {
          const double p2 = ((2.0 * l + 1.0) * t * p1 - l * p0) / (l + 1.0);
          p0 = p1;
          p1 = p2;
        }
      }
    }
    // The quadrature sum cancels (t P_l oscillates; |A_l| falls to 1.5e-4 at l = 64 and is 0
    // for odd l > 1), so its own error is absolute, ~1e-16 x 2 pi. Measured max
    // |A_l - closed form| = 8.9e-16 (l = 0, 3e-16 relative; 6e-16 for the odd zeros). Bound:
    // 1e-13 absolute, as specified; a real defect (a sign, a factor, an off-by-one in l) is
    // >= 1e-5.
    for (int l = 0; l <= PRT_MAX_ORDER; ++l) {
      const double closed = 2.0 * kPi * integral[size_t(l)];
      INFO("l = " << l << ": prt " << prt::clamped_cosine_band(l) << ", quadrature " << closed);
      CHECK(std::fabs(prt::clamped_cosine_band(l) - closed) <= 1e-13);
    }
  }

  SECTION("Funk-Hecke through prt_sh_eval: integral max(n.w 0) Y_lm(w) dw = A_l Y_lm(n)") {
    // On the hemisphere around n, with w = u n + sqrt(1-u^2)(cos p t1 + sin p t2), the
    // integrand u Y_lm(w) is u times a polynomial of degree <= l in (u, sqrt(1-u^2) cos p,
    // sqrt(1-u^2) sin p); after the azimuth sum (exact below frequency na = L + 2) only even
    // powers of sqrt(1-u^2) survive, leaving a polynomial of degree <= L + 1 in u, which 33
    // Gauss-Legendre nodes on [0, 1] integrate exactly. No error but rounding.
    // Measured max |integral - A_l Y_lm(n)| / s_l over all 4225 (l, m) at L = 64: 2.8e-15
    // (k = 0; two-level sums again); bound 1e-14 s_l.
    const int L = PRT_MAX_ORDER, K = (L + 1) * (L + 1), nu = (L + 2 + 1) / 2, na = L + 2;
    std::vector<double> gx, gw;
    gauss_legendre(nu, gx, gw);
    std::mt19937_64 rng(505);
    std::vector<std::vector<double>> normals = {{0, 0, 1}, {0, 0, -1}, {-1, 0, 0}};
    normals.push_back(random_unit(rng));
    normals.push_back(random_unit(rng));
    std::vector<double> v(static_cast<size_t>(K));
    for (const std::vector<double>& nv : normals) {
      const double nx = nv[0], ny = nv[1], nz = nv[2];
      // t1, t2: any orthonormal pair perpendicular to n.
      double ax = 1, ay = 0, az = 0;
      if (std::fabs(nx) > 0.9) ax = 0, ay = 1;
      double t1x = ay * nz - az * ny, t1y = az * nx - ax * nz, t1z = ax * ny - ay * nx;
      const double t1n = std::sqrt(t1x * t1x + t1y * t1y + t1z * t1z);
      t1x /= t1n, t1y /= t1n, t1z /= t1n;
      const double t2x = ny * t1z - nz * t1y, t2y = nz * t1x - nx * t1z, t2z = nx * t1y - ny * t1x;
      std::vector<double> integral(size_t(K), 0.0), ring(static_cast<size_t>(K));
      int failures = 0;
      for (int i = 0; i < nu; ++i) {  // two-level sums, as for SphereRule
        const double u = 0.5 * (gx[size_t(i)] + 1.0);
        const double s = std::sqrt((1.0 - u) * (1.0 + u));
        std::fill(ring.begin(), ring.end(), 0.0);
        for (int j = 0; j < na; ++j) {
          const double p = 0.7 + 2.0 * kPi * j / na, c = s * std::cos(p), sn = s * std::sin(p);
          failures += prt_sh_eval(L, u * nx + c * t1x + sn * t2x, u * ny + c * t1y + sn * t2y,
                                  u * nz + c * t1z + sn * t2z, v.data()) != PRT_OK;
          for (int k = 0; k < K; ++k) ring[size_t(k)] += v[size_t(k)];
        }
        const double wu = 0.5 * gw[size_t(i)] * 2.0 * kPi / na * u;
        for (int k = 0; k < K; ++k) integral[size_t(k)] += wu * ring[size_t(k)];
      }
      REQUIRE(failures == 0);
      const std::vector<double> yn = eval(L, nx, ny, nz);
      double worst = 0.0;
      int worst_k = 0;
      for (int l = 0; l <= L; ++l) {
        for (int m = -l; m <= l; ++m) {
          const int k = idx(l, m);
          const double want = prt::clamped_cosine_band(l) * yn[size_t(k)];
          const double e = std::fabs(integral[size_t(k)] - want) / band_scale(l);
          if (!(e <= worst)) {  // NaN included
            worst = std::isnan(e) ? HUGE_VAL : e;
            worst_k = k;
          }
        }
      }
      INFO("normal (" << nx << ", " << ny << ", " << nz << "), worst k = " << worst_k);
      CHECK(worst <= 1e-14);
    }
  }
}
