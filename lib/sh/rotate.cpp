// SH rotation matrices: the Ivanic-Ruedenberg recurrence and the homework's projection method
// (rotate.hpp, docs/rotation.md).
#include "sh/rotate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/math.hpp"
#include "sh/sh.hpp"
#include "core/pmath.hpp"

namespace prt {

namespace {

// The cofactor matrix of r: cof(r) = det(r) r^-T.
void cofactor3(const double r[9], double out[9]) {
  out[0] = r[4] * r[8] - r[5] * r[7];
  out[1] = r[5] * r[6] - r[3] * r[8];
  out[2] = r[3] * r[7] - r[4] * r[6];
  out[3] = r[2] * r[7] - r[1] * r[8];
  out[4] = r[0] * r[8] - r[2] * r[6];
  out[5] = r[1] * r[6] - r[0] * r[7];
  out[6] = r[1] * r[5] - r[2] * r[4];
  out[7] = r[2] * r[3] - r[0] * r[5];
  out[8] = r[0] * r[4] - r[1] * r[3];
}

// sin and cos of an angle in degrees, exact at multiples of 90: reduce to [-45, 45] first.
void sincos_degrees(double degrees, double* s, double* c) {
  double r = std::fmod(degrees, 360.0);  // exact
  if (r < 0) r += 360.0;
  if (r >= 360.0) r = 0.0;
  const int q = int(std::floor(r / 90.0 + 0.5));  // 0..4
  const double t = (r - 90.0 * q) * (kPi / 180.0);
  const double st = pm::sin(t), ct = pm::cos(t);
  switch (q % 4) {
    case 0: *s = st, *c = ct; break;
    case 1: *s = ct, *c = -st; break;
    case 2: *s = -st, *c = -ct; break;
    default: *s = -ct, *c = st; break;
  }
}

// ---------------------------------------------------------------------------------------------
// Ivanic-Ruedenberg. Their real harmonics carry no Condon-Shortley phase: band 1 is
// proportional to (y, z, x) for m = -1, 0, 1. With Y(R w) = M Y(w), band 1 of their basis is the
// permuted R: M1[m][m'] = R[p(m)][p(m')], p(-1) = y, p(0) = z, p(1) = x. The recurrence below
// (their Table 1 and 2, as corrected in 1998) builds band l of their basis; ours differs by the
// factor (-1)^m per function (conventions §1: Y1-1 = -c y, Y11 = -c x, Y2-1 = -c yz, ...), so our
// block is M_lm,m' (-1)^(m+m'). tests/test_rotate.cpp checks Y(R w) = M Y(w) in our basis.
// ---------------------------------------------------------------------------------------------

class Band {
 public:
  Band(double* data, int l) : d_(data), l_(l), n_(2 * l + 1) {}
  double& operator()(int m, int mp) const { return d_[(m + l_) * n_ + (mp + l_)]; }

 private:
  double* d_;
  int l_, n_;
};

// P of Ivanic-Ruedenberg: i in -1..1, a in -(l-1)..(l-1), b in -l..l.
inline double ir_p(const Band& r1, const Band& prev, int l, int i, int a, int b) {
  if (b == l) return r1(i, 1) * prev(a, l - 1) - r1(i, -1) * prev(a, -l + 1);
  if (b == -l) return r1(i, 1) * prev(a, -l + 1) + r1(i, -1) * prev(a, l - 1);
  return r1(i, 0) * prev(a, b);
}

// Band 1 in Ivanic-Ruedenberg's basis (y, z, x): the permuted R.
void ir_band1(const double r[9], double out[9]) {
  const int p[3] = {1, 2, 0};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out[3 * i + j] = r[3 * p[i] + p[j]];
}

void ir_band(const Band& r1, const Band& prev, int l, const Band& out) {
  for (int m = -l; m <= l; ++m) {
    const int am = std::abs(m);
    const bool d = m == 0;
    for (int n = -l; n <= l; ++n) {
      const double denom = std::abs(n) == l ? double(2 * l) * double(2 * l - 1) : double(l + n) * double(l - n);
      const double u = std::sqrt(double(l + m) * double(l - m) / denom);
      const double v = 0.5 * std::sqrt((d ? 2.0 : 1.0) * double(l + am - 1) * double(l + am) / denom) * (d ? -1.0 : 1.0);
      const double w = d ? 0.0 : -0.5 * std::sqrt(double(l - am - 1) * double(l - am) / denom);
      double sum = 0.0;
      if (u != 0.0) sum += u * ir_p(r1, prev, l, 0, m, n);
      if (v != 0.0) {
        double V;
        if (m == 0) {
          V = ir_p(r1, prev, l, 1, 1, n) + ir_p(r1, prev, l, -1, -1, n);
        } else if (m > 0) {
          V = m == 1 ? std::sqrt(2.0) * ir_p(r1, prev, l, 1, 0, n)
                     : ir_p(r1, prev, l, 1, m - 1, n) - ir_p(r1, prev, l, -1, -m + 1, n);
        } else {
          V = m == -1 ? std::sqrt(2.0) * ir_p(r1, prev, l, -1, 0, n)
                      : ir_p(r1, prev, l, 1, m + 1, n) + ir_p(r1, prev, l, -1, -m - 1, n);
        }
        sum += v * V;
      }
      if (w != 0.0) {
        const double W = m > 0 ? ir_p(r1, prev, l, 1, m + 1, n) + ir_p(r1, prev, l, -1, -m - 1, n)
                               : ir_p(r1, prev, l, 1, m - 1, n) - ir_p(r1, prev, l, -1, -m + 1, n);
        sum += w * W;
      }
      out(m, n) = sum;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The projection method.
// ---------------------------------------------------------------------------------------------

// Band 1: the three axes. A = c [signed permutation], condition number 1.
// Band 2: five directions on a cone about +z at azimuths 2 pi i / 5. Then A A^T is diagonal (the
// azimuth sums of cos(m p) cos(m' p) vanish off the diagonal for |m|, |m'| <= 2) with singular
// values sqrt5 K20 |3c^2 - 1|, sqrt(5/2) K21 s c (m = +-1) and sqrt(5/2) K22 s^2 (m = +-2),
// c = cos of the cone's half-angle. The smallest condition number is where the first two are
// equal, 1 - 3c^2 = sqrt6 s c, i.e. 15 c^4 - 12 c^2 + 1 = 0, c^2 = (6 - sqrt21) / 15: cond(A) =
// 1.5478. (A search over all 5-tuples of directions from 300 random starts found nothing lower;
// the homework's five directions give 2.7365, five icosahedron axes 2.4495.)
struct Directions {
  double band1[9];
  double band2[15];
  Directions() {
    const double axes[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    std::copy(axes, axes + 9, band1);
    const double c = std::sqrt((6.0 - std::sqrt(21.0)) / 15.0), s = std::sqrt((9.0 + std::sqrt(21.0)) / 15.0);
    for (int i = 0; i < 5; ++i) {
      band2[3 * i] = s * pm::cos(2.0 * kPi * i / 5.0);
      band2[3 * i + 1] = s * pm::sin(2.0 * kPi * i / 5.0);
      band2[3 * i + 2] = c;
    }
  }
};

const Directions& directions() {
  static const Directions d;
  return d;
}

// Band l of Y at unit direction n, 2l+1 values.
void band_values(int l, const double n[3], double* out) {
  std::vector<double> y(size_t(sh_count(l)));
  sh_eval_unit(l, n[0], n[1], n[2], y.data());
  std::copy(y.begin() + l * l, y.end(), out);
}

// A = [Y_l(n_i)], column i = direction i, row-major n x n.
std::vector<double> projection_matrix(int l) {
  const int n = 2 * l + 1;
  const double* dirs = sh_projection_directions(l);
  std::vector<double> a(size_t(n * n)), col(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    band_values(l, dirs + 3 * i, col.data());
    for (int r = 0; r < n; ++r) a[size_t(r * n + i)] = col[size_t(r)];
  }
  return a;
}

// Inverse of an n x n row-major matrix by Gauss-Jordan elimination with partial pivoting.
std::vector<double> invert(std::vector<double> a, int n) {
  std::vector<double> inv(size_t(n * n), 0.0);
  for (int i = 0; i < n; ++i) inv[size_t(i * n + i)] = 1.0;
  for (int col = 0; col < n; ++col) {
    int piv = col;
    for (int r = col + 1; r < n; ++r)
      if (std::abs(a[size_t(r * n + col)]) > std::abs(a[size_t(piv * n + col)])) piv = r;
    if (a[size_t(piv * n + col)] == 0.0) fail(PRT_ERROR_INTERNAL, "projection method: singular direction matrix");
    for (int j = 0; j < n; ++j) {
      std::swap(a[size_t(col * n + j)], a[size_t(piv * n + j)]);
      std::swap(inv[size_t(col * n + j)], inv[size_t(piv * n + j)]);
    }
    const double p = a[size_t(col * n + col)];
    for (int j = 0; j < n; ++j) a[size_t(col * n + j)] /= p, inv[size_t(col * n + j)] /= p;
    for (int r = 0; r < n; ++r) {
      if (r == col) continue;
      const double f = a[size_t(r * n + col)];
      if (f == 0.0) continue;
      for (int j = 0; j < n; ++j) {
        a[size_t(r * n + j)] -= f * a[size_t(col * n + j)];
        inv[size_t(r * n + j)] -= f * inv[size_t(col * n + j)];
      }
    }
  }
  return inv;
}

// Eigenvalues of a symmetric n x n matrix by cyclic Jacobi rotations.
std::vector<double> symmetric_eigenvalues(std::vector<double> a, int n) {
  for (int sweep = 0; sweep < 100; ++sweep) {
    double off = 0.0;
    for (int p = 0; p < n; ++p)
      for (int q = p + 1; q < n; ++q) off += a[size_t(p * n + q)] * a[size_t(p * n + q)];
    if (off < 1e-300) break;
    for (int p = 0; p < n; ++p)
      for (int q = p + 1; q < n; ++q) {
        const double apq = a[size_t(p * n + q)];
        if (apq == 0.0) continue;
        const double theta = (a[size_t(q * n + q)] - a[size_t(p * n + p)]) / (2.0 * apq);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        for (int k = 0; k < n; ++k) {  // columns p, q
          const double akp = a[size_t(k * n + p)], akq = a[size_t(k * n + q)];
          a[size_t(k * n + p)] = c * akp - s * akq;
          a[size_t(k * n + q)] = s * akp + c * akq;
        }
        for (int k = 0; k < n; ++k) {  // rows p, q
          const double apk = a[size_t(p * n + k)], aqk = a[size_t(q * n + k)];
          a[size_t(p * n + k)] = c * apk - s * aqk;
          a[size_t(q * n + k)] = s * apk + c * aqk;
        }
      }
  }
  std::vector<double> ev(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) ev[size_t(i)] = a[size_t(i * n + i)];
  return ev;
}

void check_projection_band(int l) {
  if (l != 1 && l != 2)
    fail(PRT_ERROR_INVALID_ARGUMENT, "projection method: band " + std::to_string(l) + " (only bands 1 and 2)");
}

}  // namespace

double rotation_orthogonality_error(const double r[9]) {
  double e = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const double d = r[3 * i] * r[3 * j] + r[3 * i + 1] * r[3 * j + 1] + r[3 * i + 2] * r[3 * j + 2];
      e = std::max(e, std::abs(d - (i == j ? 1.0 : 0.0)));
    }
  return e;
}

double rotation_determinant(const double r[9]) {
  return r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6]) + r[2] * (r[3] * r[7] - r[4] * r[6]);
}

void nearest_rotation(const double r[9], double out[9]) {
  double x[9], cof[9];
  std::copy(r, r + 9, x);
  for (int it = 0; it < 8; ++it) {
    cofactor3(x, cof);
    const double det = rotation_determinant(x);
    double change = 0.0;
    for (int i = 0; i < 9; ++i) {
      const double nx = 0.5 * (x[i] + cof[i] / det);
      change = std::max(change, std::abs(nx - x[i]));
      x[i] = nx;
    }
    if (change < 1e-17) break;
  }
  std::copy(x, x + 9, out);
}

void checked_rotation(const double* rotation, double out[9]) {
  // Messages are built only on failure: this runs once per prt_sh_rotate, whose whole cost at
  // order 2 is a few hundred nanoseconds (bench_rotate).
  const auto g = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return std::string(b);
  };
  if (!rotation) fail(PRT_ERROR_INVALID_ARGUMENT, "rotation is NULL");
  for (int i = 0; i < 9; ++i)
    if (!std::isfinite(rotation[i])) fail(PRT_ERROR_INVALID_ARGUMENT, "rotation[" + std::to_string(i) + "] is not finite");
  const double orth = rotation_orthogonality_error(rotation);
  if (!(orth <= 1e-6))
    fail(PRT_ERROR_INVALID_ARGUMENT, "rotation is not orthonormal: max |R R^T - I| = " + g(orth) + " (allowed 1e-6)");
  const double det = rotation_determinant(rotation);
  if (!(std::abs(det - 1.0) <= 1e-6))
    fail(PRT_ERROR_INVALID_ARGUMENT, "rotation has determinant " + g(det) + ", not +1 within 1e-6" +
                                         std::string(det < 0.0 ? " (a reflection, not a rotation)" : ""));
  nearest_rotation(rotation, out);
}

void rotation_axis_angle(double x, double y, double z, double degrees, double out[9]) {
  double s, c;
  sincos_degrees(degrees, &s, &c);
  const double t = 1.0 - c;
  out[0] = c + t * x * x, out[1] = t * x * y - s * z, out[2] = t * x * z + s * y;
  out[3] = t * x * y + s * z, out[4] = c + t * y * y, out[5] = t * y * z - s * x;
  out[6] = t * x * z - s * y, out[7] = t * y * z + s * x, out[8] = c + t * z * z;
}

void sh_rotation_ir(int order, const double r[9], double* out) {
  if (order < 0) return;
  out[0] = 1.0;
  if (order == 0) return;
  // Band 1 in Ivanic-Ruedenberg's basis (y, z, x), then bands 2..order from it.
  std::vector<double> ir(sh_rotation_size(order) - 1);  // bands 1..order, their basis
  double* ir1 = ir.data();
  ir_band1(r, ir1);
  const Band r1(ir1, 1);
  for (int l = 2; l <= order; ++l)
    ir_band(r1, Band(ir1 + sh_rotation_offset(l - 1) - 1, l - 1), l, Band(ir1 + sh_rotation_offset(l) - 1, l));
  // Our basis: (-1)^(m+m').
  for (int l = 1; l <= order; ++l) {
    const Band src(ir1 + sh_rotation_offset(l) - 1, l), dst(out + sh_rotation_offset(l), l);
    for (int m = -l; m <= l; ++m)
      for (int n = -l; n <= l; ++n) dst(m, n) = ((m + n) & 1) ? -src(m, n) : src(m, n);
  }
}

const double* sh_projection_directions(int l) {
  check_projection_band(l);
  return l == 1 ? directions().band1 : directions().band2;
}

double sh_projection_condition(int l) {
  check_projection_band(l);
  const int n = 2 * l + 1;
  const std::vector<double> a = projection_matrix(l);
  std::vector<double> ata(size_t(n * n), 0.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) ata[size_t(i * n + j)] += a[size_t(k * n + i)] * a[size_t(k * n + j)];
  const std::vector<double> ev = symmetric_eigenvalues(ata, n);
  const auto [lo, hi] = std::minmax_element(ev.begin(), ev.end());
  return std::sqrt(*hi / *lo);
}

void sh_rotation_band_projection(int l, const double r[9], double* out) {
  check_projection_band(l);
  const int n = 2 * l + 1;
  static const std::vector<double> inv1 = invert(projection_matrix(1), 3);
  static const std::vector<double> inv2 = invert(projection_matrix(2), 5);
  const std::vector<double>& inv = l == 1 ? inv1 : inv2;
  const double* dirs = sh_projection_directions(l);
  // S = [Y_l(R n_i)], then M = S A^-1.
  std::vector<double> s(size_t(n * n)), col(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double* d = dirs + 3 * i;
    double rn[3];
    for (int k = 0; k < 3; ++k) rn[k] = r[3 * k] * d[0] + r[3 * k + 1] * d[1] + r[3 * k + 2] * d[2];
    const double len = std::sqrt(rn[0] * rn[0] + rn[1] * rn[1] + rn[2] * rn[2]);
    for (double& v : rn) v /= len;
    band_values(l, rn, col.data());
    for (int k = 0; k < n; ++k) s[size_t(k * n + i)] = col[size_t(k)];
  }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      double sum = 0.0;
      for (int k = 0; k < n; ++k) sum += s[size_t(i * n + k)] * inv[size_t(k * n + j)];
      out[i * n + j] = sum;
    }
}

void sh_rotate(int order, int channels, const double* blocks, const double* in, double* out) {
  const size_t C = size_t(channels);
  std::vector<double> band(size_t(2 * order + 1) * C);
  for (int l = 0; l <= order; ++l) {
    const size_t n = size_t(2 * l + 1), k0 = size_t(l) * size_t(l);
    std::copy(in + C * k0, in + C * (k0 + n), band.begin());
    const double* m = blocks + sh_rotation_offset(l);
    for (size_t i = 0; i < n; ++i)
      for (size_t c = 0; c < C; ++c) {
        double sum = 0.0;
        for (size_t j = 0; j < n; ++j) sum += m[i * n + j] * band[j * C + c];
        out[C * (k0 + i) + c] = sum;
      }
  }
}

void sh_rotate_by(int order, int channels, const double r[9], const double* in, double* out) {
  const size_t C = size_t(channels);
  for (size_t c = 0; c < C; ++c) out[c] = in[c];  // band 0: M = 1
  if (order <= 0) return;
  // Band l of M needs only band 1 and band l-1: two bands of scratch, not the whole matrix, and
  // none allocated per call (on the stack up to order 4, else a per-thread buffer kept).
  const size_t n_max = size_t(2 * order + 1);
  const size_t need = 9 + 2 * n_max * n_max + n_max * C;
  double local[9 + 2 * 81 + 9 * 4];
  thread_local std::vector<double> kept;
  double* scratch = local;
  if (need > sizeof local / sizeof local[0]) {
    if (kept.size() < need) kept.resize(need);
    scratch = kept.data();
  }
  double* ir1 = scratch;
  double* prev = ir1 + 9;
  double* cur = prev + n_max * n_max;
  double* band = cur + n_max * n_max;
  ir_band1(r, ir1);
  const Band r1(ir1, 1);
  // out band l = M_l in band l, with M_l = (-1)^(m+m') times their block: the same products,
  // summed in the same order, as sh_rotation_ir followed by sh_rotate (the same bits).
  auto apply = [&](const double* ir_block, int l) {
    const size_t n = size_t(2 * l + 1), k0 = size_t(l) * size_t(l);
    std::copy(in + C * k0, in + C * (k0 + n), band);
    for (size_t i = 0; i < n; ++i)
      for (size_t c = 0; c < C; ++c) {
        double sum = 0.0;
        for (size_t j = 0; j < n; ++j) {
          const double m = ((i + j) & 1) ? -ir_block[i * n + j] : ir_block[i * n + j];
          sum += m * band[j * C + c];
        }
        out[C * (k0 + i) + c] = sum;
      }
  };
  apply(ir1, 1);
  const double* last = ir1;
  for (int l = 2; l <= order; ++l) {
    ir_band(r1, Band(const_cast<double*>(last), l - 1), l, Band(cur, l));
    apply(cur, l);
    last = cur;
    std::swap(prev, cur);
  }
}

}  // namespace prt
