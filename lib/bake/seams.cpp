// UV seams of a texel bake (texels.hpp, stitch_seams; docs/conventions.md section 6): the edges
// two charts share, their two sides made to agree by least squares over the texels bilinear
// filtering reads along them.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <vector>

#include "bake/texels.hpp"
#include "scene/scene.hpp"
#include "core/pmath.hpp"

namespace prt {

namespace {

using Key = std::array<uint32_t, 3>;  // a position's float bits

Key key_of(const float* p) {
  Key k;
  std::memcpy(k.data(), p, 12);
  return k;
}

struct Side {
  double a[2], b[2];  // the edge's ends in texel space, in the order of the sorted keys
  uint32_t va, vb;    // their vertices
};

// One sample of a seam: side A's bilinear taps minus side B's (texel index, weight).
struct Sample {
  std::vector<std::pair<uint32_t, double>> taps;
};

// The bilinear taps at texel-space point (x, y), over texels with coverage (renormalised).
void taps(double x, double y, uint32_t w, uint32_t h, const std::vector<float>& coverage, double sign,
          std::vector<std::pair<uint32_t, double>>& out) {
  const double X = x - 0.5, Y = y - 0.5;
  const double fx = std::floor(X), fy = std::floor(Y);
  const double ax = X - fx, ay = Y - fy;
  std::pair<uint32_t, double> t[4];
  int n = 0;
  double total = 0;
  for (int dy = 0; dy < 2; ++dy)
    for (int dx = 0; dx < 2; ++dx) {
      const long i = std::clamp(long(fx) + dx, 0L, long(w) - 1), j = std::clamp(long(fy) + dy, 0L, long(h) - 1);
      const uint32_t at = uint32_t(size_t(j) * w + size_t(i));
      const double wt = (dx ? ax : 1 - ax) * (dy ? ay : 1 - ay);
      if (coverage[at] == 0 || wt == 0) continue;
      t[n++] = {at, wt};
      total += wt;
    }
  for (int k = 0; k < n; ++k) out.push_back({t[k].first, sign * t[k].second / total});
}

}  // namespace

SeamStitch stitch_seams(const prt_scene& s, int uv_set, uint32_t w, uint32_t h, size_t row,
                        const std::vector<float>& coverage, std::vector<float>& values, const std::vector<size_t>& dc) {
  SeamStitch out;
  const std::vector<float>& uv = s.corner_uv[uv_set];
  if (uv.empty()) return out;
  // Every rasterised triangle's edges by their ends' positions.
  std::map<std::pair<Key, Key>, std::vector<Side>> edges;
  for (size_t t = 0; 3 * t < s.file_corners.size(); ++t) {
    if (!s.file_traced[t]) continue;
    const float* c = &uv[6 * t];
    bool finite = true;
    for (int i = 0; i < 6; ++i) finite = finite && std::isfinite(c[i]);
    if (!finite) continue;
    for (int e = 0; e < 3; ++e) {
      const uint32_t va = s.file_corners[3 * t + size_t(e)], vb = s.file_corners[3 * t + size_t((e + 1) % 3)];
      Key ka = key_of(&s.positions[3 * size_t(va)]), kb = key_of(&s.positions[3 * size_t(vb)]);
      double pa[2] = {double(c[2 * e]) * w, (1.0 - double(c[2 * e + 1])) * h};
      double pb[2] = {double(c[2 * ((e + 1) % 3)]) * w, (1.0 - double(c[2 * ((e + 1) % 3) + 1])) * h};
      uint32_t ia = va, ib = vb;
      if (kb < ka) std::swap(ka, kb), std::swap(pa, pb), std::swap(ia, ib);
      if (ka == kb) continue;
      edges[{ka, kb}].push_back(Side{{pa[0], pa[1]}, {pb[0], pb[1]}, ia, ib});
    }
  }
  // The seams: edges of exactly two triangles whose ends sit at different texels.
  std::vector<Sample> samples;
  for (const auto& [k, sides] : edges) {
    if (sides.size() != 2) continue;
    const Side &A = sides[0], &B = sides[1];
    auto far = [](const double* p, const double* q) { return std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]) > 1e-6; };
    if (!far(A.a, B.a) && !far(A.b, B.b)) continue;
    // One smooth surface split in two charts: the same normals at both ends on both sides. A
    // crease (a box's edge) is no seam: its two faces' light differs, and rightly.
    auto same = [&](uint32_t u, uint32_t v) {
      const float *p = &s.normals[3 * size_t(u)], *q = &s.normals[3 * size_t(v)];
      return double(p[0]) * q[0] + double(p[1]) * q[1] + double(p[2]) * q[2] > 0.9999;
    };
    if (!same(A.va, B.va) || !same(A.vb, B.vb)) continue;
    ++out.seams;
    auto length = [](const auto& e) {  // sqrt, not hypot: libm's hypot differs per CPU (pmath.hpp)
      const double dx = e.b[0] - e.a[0], dy = e.b[1] - e.a[1];
      return std::sqrt(dx * dx + dy * dy);
    };
    const double len = std::max(length(A), length(B));
    const int n = int(std::clamp(std::ceil(3 * len), 2.0, 1e5));
    for (int i = 0; i < n; ++i) {
      const double f = (i + 0.5) / n;
      Sample sm;
      taps(A.a[0] + f * (A.b[0] - A.a[0]), A.a[1] + f * (A.b[1] - A.a[1]), w, h, coverage, 1.0, sm.taps);
      const size_t na = sm.taps.size();
      taps(B.a[0] + f * (B.b[0] - B.a[0]), B.a[1] + f * (B.b[1] - B.a[1]), w, h, coverage, -1.0, sm.taps);
      if (na == 0 || sm.taps.size() == na) continue;  // a side on no texel with a value
      samples.push_back(std::move(sm));
    }
  }
  if (samples.empty()) return out;
  // The unknowns: the texels the samples read, in texel order.
  std::vector<uint32_t> texel;
  for (const Sample& sm : samples)
    for (const auto& [at, wt] : sm.taps) texel.push_back(at);
  std::sort(texel.begin(), texel.end());
  texel.erase(std::unique(texel.begin(), texel.end()), texel.end());
  auto id = [&](uint32_t at) { return size_t(std::lower_bound(texel.begin(), texel.end(), at) - texel.begin()); };
  for (Sample& sm : samples)
    for (auto& tp : sm.taps) tp.first = uint32_t(id(tp.first));
  const size_t n = texel.size();
  // The largest jump of the DC coefficients (each channel's T0) over the samples.
  auto jump = [&](const std::vector<double>& x) {
    double worst = 0;
    for (const Sample& sm : samples)
      for (size_t c : dc) {
        double d = 0;
        for (const auto& [i, wt] : sm.taps) d += wt * x[i * row + c];
        worst = std::max(worst, std::abs(d));
      }
    return worst;
  };
  std::vector<double> x0(n * row);
  for (size_t i = 0; i < n; ++i)
    for (size_t q = 0; q < row; ++q) x0[i * row + q] = values[size_t(texel[i]) * row + q];
  out.jump_before = jump(x0);
  // min sum_s (d_s . x)^2 + lambda |x - x0|^2: (D'D + lambda) x = lambda x0, by preconditioned
  // conjugate gradients (every column at once, a fixed order of sums: the same bits on any machine).
  // lambda small: the seam's sides agree to about lambda / (lambda + 1) of their jump.
  constexpr double kLambda = 1e-3;
  auto apply = [&](const std::vector<double>& v, std::vector<double>& r) {
    std::fill(r.begin(), r.end(), 0.0);
    std::vector<double> d(row);
    for (const Sample& sm : samples) {
      std::fill(d.begin(), d.end(), 0.0);
      for (const auto& [i, wt] : sm.taps)
        for (size_t q = 0; q < row; ++q) d[q] += wt * v[i * row + q];
      for (const auto& [i, wt] : sm.taps)
        for (size_t q = 0; q < row; ++q) r[i * row + q] += wt * d[q];
    }
    for (size_t k = 0; k < r.size(); ++k) r[k] += kLambda * v[k];
  };
  // Preconditioned by the diagonal (Jacobi: sum_s w_is^2 + lambda, the same for every column):
  // without it the 1/lambda spread of the spectrum left 200 iterations short of the tolerance
  // at 2048^2 (12,900 texels), serial time the texel bake paid at every size.
  std::vector<double> inv_diag(n, kLambda);
  for (const Sample& sm : samples)
    for (const auto& [i, wt] : sm.taps) inv_diag[i] += wt * wt;
  for (double& d : inv_diag) d = 1.0 / d;
  std::vector<double> x = x0, r(n * row), z(n * row), p, ap(n * row);
  apply(x, ap);
  for (size_t k = 0; k < r.size(); ++k) r[k] = kLambda * x0[k] - ap[k];
  auto sums = [&](const std::vector<double>& a, const std::vector<double>& b) {
    std::vector<double> out(row, 0.0);
    for (size_t i = 0; i < n; ++i)
      for (size_t q = 0; q < row; ++q) out[q] += a[i * row + q] * b[i * row + q];
    return out;
  };
  auto precondition = [&] {
    for (size_t i = 0; i < n; ++i)
      for (size_t q = 0; q < row; ++q) z[i * row + q] = inv_diag[i] * r[i * row + q];
  };
  precondition();
  p = z;
  std::vector<double> rz = sums(r, z);
  // Until every column's residual is 1e-6 of its first, or 64 iterations: the largest jump
  // after 50 is within 1% of its value after 200 (the demo's atlas at 256^2 and 2048^2), where
  // the tolerance is seldom reached (what is left is far below the bake's Monte Carlo error).
  const std::vector<double> rr0 = sums(r, r);
  for (int it = 0; it < 64; ++it) {
    apply(p, ap);
    const std::vector<double> pap = sums(p, ap);
    std::vector<double> alpha(row, 0.0);
    for (size_t q = 0; q < row; ++q) alpha[q] = pap[q] > 0 ? rz[q] / pap[q] : 0.0;
    for (size_t i = 0; i < n; ++i)
      for (size_t q = 0; q < row; ++q) {
        x[i * row + q] += alpha[q] * p[i * row + q];
        r[i * row + q] -= alpha[q] * ap[i * row + q];
      }
    const std::vector<double> rr = sums(r, r);
    bool done = true;
    for (size_t q = 0; q < row; ++q) done = done && !(rr[q] > 1e-12 * rr0[q]);
    if (done) break;
    precondition();
    const std::vector<double> rz2 = sums(r, z);
    for (size_t i = 0; i < n; ++i)
      for (size_t q = 0; q < row; ++q) p[i * row + q] = z[i * row + q] + (rz[q] > 0 ? rz2[q] / rz[q] : 0.0) * p[i * row + q];
    rz = rz2;
  }
  out.jump_after = jump(x);
  out.texels = n;
  for (size_t i = 0; i < n; ++i)
    for (size_t q = 0; q < row; ++q) values[size_t(texel[i]) * row + q] = float(x[i * row + q]);
  return out;
}

}  // namespace prt
