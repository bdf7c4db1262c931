// The filter and its cross-validated error (denoise.hpp; docs/accuracy.md section 7), and the
// Baker's side of it (Baker::store_replicates, Baker::denoise_now).
//
// Per vertex i and candidate c, the filter is the normalised weights w_ij over i's neighbourhood,
// applied to the residual (the Monte Carlo part of the transport): linear, w_ij = a_ij
// exp(-d_ij^2 / (2 h^2)) (a_ij the normal weight, h = kDenoiseBandwidth[c] x the vertex's mean
// edge length), or ranged, that times a weight of how far j's value is from i's. With the bake's
// 4 independent replicates per vertex split into halves X and Y (3 splits, each both ways), F(X)
// a function of X alone (a ranged filter's weights come from X's values too) and Y unbiased give
//
//   E |F(X)_i - Y_i|^2 = E |F(X)_i - T_i|^2 + var(Y_i) = bias_i^2 + V_i(X) + var(Y_i),
//
// V_i(X) = sum_j w_ij^2 var(X_j). A half has twice the full estimate's variance var_j, so the
// filter applied to the full estimate, F(T^)_i, has the same bias and half that variance:
//
//   E |F(T^)_i - T_i|^2 = E |F(X)_i - Y_i|^2 - 2 var_i - sum_j w_ij^2 var_j  (risk_i(c)),
//
// with var_j the replicates' unbiased variance of the mean. risk_i is unbiased for every linear
// candidate, and at h = 0 it is var_i, the raw estimate's own. A ranged filter filters the full
// estimate with the mean of its 6 halves' weights: its bias is then about theirs, and the
// translation approximate, and conservative: a half's weights favour the neighbours whose noise is
// like its own, a bias the mean weights carry less of. On the synthetic step of
// tests/test_denoise.cpp the ranged candidates' estimates are 1.26-1.31x their true errors (at
// 1.00 for the linear ones), the chosen mix's 1.24x; on the bakes of bench/denoise.py 0.95-1.06.
// (The other full estimate, the mean of the 6 filtered halves, had 1.9x this one's true error
// there, and its estimate read 0.68 of it.)
#include "bake/denoise.hpp"

#include "bake/baker.hpp"

#include <algorithm>
#include <cmath>
#include <thread>
#include <tuple>
#include "core/pmath.hpp"

namespace prt::bake_detail {

// The candidates: no filter, 5 linear bandwidths 2^(-k/2) edge lengths (k = kDenoisePower: the
// spatial weight is the neighbour's kept g = exp(-d^2 / (8 s^2)), its weight at 2 edge lengths,
// to the power 2^(k + 2), by squaring or square roots: no exp), and 2 ranged ones. A ranged weight
// is (1 - t)^2 for t = (d^2 - v^2) / (kRange v^2) clamped to [0, 1], d^2 the squared distance of
// the two X half means (over k), v^2 its expected value were they equal (their variances' sum):
// neighbours as far as their noise are kept whole, and past (1 + kRange) v^2, none. Measured
// (bench/denoise.py's scenes): kRange 4 against 1, 2 and 8, 1-3% less error than 1 and 2, and 8
// read 0.90 of its true error at 64 samples on the texel scene.
constexpr double kRange = 4.0;
const double kDenoiseBandwidth[kDenoiseCandidates] = {0.0, 0.5, 0.70710678118654752, 1.0, 1.4142135623730950, 2.0, 2.0, 4.0};
const int kDenoisePower[kDenoiseCandidates] = {0, 2, 1, 0, -1, -2, -2, -4};
const double kDenoiseRange[kDenoiseCandidates] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, kRange, kRange};

DenoiseResult Denoiser::apply(const DenoiseInput& in) const {
  const size_t K = in.coeffs, R = in.replicates, C = kDenoiseCandidates;
  DenoiseResult out;
  out.residual.assign(count_ * K, 0.0);
  out.error2.assign(count_ * K, 0.0);
  out.choice.assign(count_, 0);
  // The full estimate (the replicates' mean) and its variance, per value.
  std::vector<double> mean(count_ * K), var(count_ * K);
  for (size_t i = 0; i < count_; ++i)
    for (size_t k = 0; k < K; ++k) {
      double m = 0;
      for (size_t r = 0; r < R; ++r) m += in.rep[(i * R + r) * K + k];
      m /= double(R);
      double s = 0;
      for (size_t r = 0; r < R; ++r) s += (in.rep[(i * R + r) * K + k] - m) * (in.rep[(i * R + r) * K + k] - m);
      mean[i * K + k] = m;
      var[i * K + k] = in.exact[i] ? 0.0 : s / double(R * (R - 1));
    }
  // The halves: replicates {0,1 | 2,3}, {0,2 | 1,3}, {0,3 | 1,2}, each both ways (4 replicates;
  // with another count the first half against the second): ways[w] = (X, Y).
  std::vector<std::pair<std::vector<size_t>, std::vector<size_t>>> ways;
  if (R == 4) {
    for (auto [x, y] : std::vector<std::pair<std::vector<size_t>, std::vector<size_t>>>{
             {{0, 1}, {2, 3}}, {{0, 2}, {1, 3}}, {{0, 3}, {1, 2}}})
      ways.push_back({x, y}), ways.push_back({y, x});
  } else {
    std::vector<size_t> a, b;
    for (size_t r = 0; r < R; ++r) (r < R / 2 ? a : b).push_back(r);
    ways = {{a, b}, {b, a}};
  }
  const size_t W = ways.size();
  const double hx = double(ways[0].first.size()), hy = double(ways[0].second.size()), rr = double(R);
  // One vertex's filter at candidate c (filter() below): for every way, the weights from X alone,
  // normalised, and their cross-validated squared difference against Y; wbar, the ways' mean
  // weights, is the full estimate's filter (the file's top).
  // The halves' replicate indices, flat: way wy's X is xs[wy * nx ...], its Y ys[wy * ny ...].
  const size_t nx = ways[0].first.size(), ny = ways[0].second.size();
  std::vector<size_t> xs, ys;
  for (const auto& [x, y] : ways) xs.insert(xs.end(), x.begin(), x.end()), ys.insert(ys.end(), y.begin(), y.end());
  std::vector<double> vsum_of(count_, 0.0);  // [j]: var_j summed over k
  for (size_t j = 0; j < count_; ++j)
    for (size_t k = 0; k < K; ++k) vsum_of[j] += var[j * K + k];
  struct Scratch {
    size_t i = SIZE_MAX;
    bool ranged = false;
    std::vector<float> hi;       // [way][k]: the vertex's own X half mean
    std::vector<float> hm;       // [q][way][k]: the neighbours' X half means
    std::vector<double> dd, vv;  // [way][q]: the half means' squared distance, its value if equal
    double kappa2 = -1;
    std::vector<double> rho;     // [way][q]: the range weights at kappa2
    std::vector<double> vs;      // [q]: the neighbour's variance summed over k
    std::vector<double> yh;      // [way][k]: the vertex's own Y half mean
    std::vector<double> sp, wbar, ws, vw;  // spatial weights [q], the full estimate's [q], sums [way]
    std::vector<float> acc;      // accumulators: [r][k] (linear) or [way][k] (range)
  };
  // The replicate rows are contiguous per vertex, rep[j R K ...]: each loop below runs along one.
  auto prepare = [&](size_t i, Scratch& sc) {  // the neighbours' variances, once per vertex
    if (sc.i == i) return;
    sc.i = i, sc.kappa2 = -1, sc.ranged = false;
    const size_t b = first_[i], nq = first_[i + 1] - b;
    sc.vs.resize(nq);
    for (size_t q = 0; q < nq; ++q) sc.vs[q] = vsum_of[nb_[b + q].j];
    sc.yh.resize(W * K);
    for (size_t wy = 0; wy < W; ++wy)
      for (size_t k = 0; k < K; ++k) {
        double yy = 0;
        for (size_t t = 0; t < ny; ++t) yy += in.rep[(i * R + ys[wy * ny + t]) * K + k];
        sc.yh[wy * K + k] = yy / hy;
      }
  };
  auto prepare_range = [&](size_t i, Scratch& sc) {  // the half distances, once per vertex
    if (sc.ranged) return;
    sc.ranged = true;
    const size_t b = first_[i], nq = first_[i + 1] - b;
    sc.dd.resize(W * nq), sc.vv.resize(nq), sc.hi.resize(W * K);
    const float* ri = &in.rep[i * R * K];
    for (size_t wy = 0; wy < W; ++wy)
      for (size_t k = 0; k < K; ++k) {
        float m = 0;
        for (size_t t = 0; t < nx; ++t) m += ri[xs[wy * nx + t] * K + k];
        sc.hi[wy * K + k] = m / float(hx);
      }
    sc.hm.resize(nq * W * K);
    for (size_t q = 0; q < nq; ++q) sc.vv[q] = rr / hx * (vsum_of[i] + sc.vs[q]);  // the same for every way
    for (size_t q = 0; q < nq; ++q) {
      const float* __restrict rj = &in.rep[nb_[b + q].j * R * K];
      float* __restrict m = &sc.hm[q * W * K];
      for (size_t wy = 0; wy < W; ++wy) {
        for (size_t k = 0; k < K; ++k) m[wy * K + k] = rj[xs[wy * nx] * K + k];
        for (size_t t = 1; t < nx; ++t)
          for (size_t k = 0; k < K; ++k) m[wy * K + k] += rj[xs[wy * nx + t] * K + k];
      }
      // The squared distances, the ways side by side (independent sums, not one long chain).
      float d2[6] = {};  // W <= 6: 4 replicates' 3 splits both ways, else 2
      const float* __restrict h = sc.hi.data();
      for (size_t k = 0; k < K; ++k)
        for (size_t wy = 0; wy < W; ++wy) {
          const float v = m[wy * K + k] /= float(hx);
          const float d = v - h[wy * K + k];
          d2[wy] += d * d;
        }
      for (size_t wy = 0; wy < W; ++wy) sc.dd[wy * nq + q] = d2[wy];
    }
  };
  // g^(2^(k + 2)): the spatial weight at bandwidth 2^(-k/2) edge lengths (g: at 2).
  auto spatial = [](double e, int k) {
    for (k += 2; k > 0; --k) e *= e;
    for (; k < 0; ++k) e = std::sqrt(e);
    return e;
  };
  // |F(X)_i - Y_i|^2 for way wy, F(X)_i = fx(k) (the filtered X half at i; sc.yh: Y_i).
  auto cv_of = [&](const Scratch& sc, size_t wy, const auto& fx) {
    double c2 = 0;
    for (size_t k = 0; k < K; ++k) {
      const double d = fx(k) - sc.yh[wy * K + k];
      c2 += d * d;
    }
    return c2;
  };
  auto filter = [&](size_t i, size_t c, Scratch& sc, double& cv, double& vx) {
    const size_t b = first_[i], nq = first_[i + 1] - b;
    const double kappa2 = kDenoiseRange[c];
    cv = 0, vx = 0;
    const bool none = c == 0 || scale_[i] <= 0 || in.exact[i] || nq == 1;
    if (!in.exact[i]) prepare(i, sc);
    if (none) {  // no filter: F(X) = X
      sc.wbar.assign(nq, 0.0);
      sc.wbar[0] = 1;
      const float* ri = &in.rep[i * R * K];
      for (size_t wy = 0; wy < W; ++wy)
        cv += cv_of(sc, wy, [&](size_t k) {
          double m = 0;
          for (size_t t = 0; t < nx; ++t) m += ri[xs[wy * nx + t] * K + k];
          return m / hx;
        });
      cv /= double(W), vx = rr / hx * vsum_of[i];
      return;
    }
    sc.sp.resize(nq);
    for (size_t q = 0; q < nq; ++q) sc.sp[q] = nb_[b + q].a * spatial(nb_[b + q].g, kDenoisePower[c]);
    if (kappa2 <= 0) {
      // Linear: the same weights for every half, F(X) = sum_j w_j X_j: the replicates filtered.
      double sum = 0;
      for (size_t q = 0; q < nq; ++q) sum += sc.sp[q];
      sc.acc.assign(R * K, 0.0f);
      float* __restrict f = sc.acc.data();
      const size_t rk = R * K;
      for (size_t q = 0; q < nq; ++q) {
        const float* __restrict rep = &in.rep[nb_[b + q].j * rk];
        const float w = float(sc.sp[q] / sum);
        for (size_t t = 0; t < rk; ++t) f[t] += w * rep[t];
        vx += sc.sp[q] * sc.sp[q] * sc.vs[q];
      }
      for (size_t wy = 0; wy < W; ++wy)
        cv += cv_of(sc, wy, [&](size_t k) {
          double m = 0;
          for (size_t t = 0; t < nx; ++t) m += f[xs[wy * nx + t] * K + k];
          return m / hx;
        });
      sc.wbar.resize(nq);
      for (size_t q = 0; q < nq; ++q) sc.wbar[q] = sc.sp[q] / sum;
      cv /= double(W), vx *= rr / hx / (sum * sum);
      return;
    }
    // Range: for every way, the weights from X alone (the spatial weight times the range weight
    // of X's half means), normalised; wbar, the ways' mean weights, filters the full estimate.
    prepare_range(i, sc);
    if (sc.kappa2 != kappa2) {
      sc.kappa2 = kappa2;
      sc.rho.resize(W * nq);
      for (size_t q = 0; q < nq; ++q) {
        const double v = sc.vv[q], inv = v > 0 ? 1 / (kappa2 * v) : 0.0;
        for (size_t wy = 0; wy < W; ++wy) {
          const double t = q == 0 ? 0.0 : std::min(1.0, std::max(0.0, (sc.dd[wy * nq + q] - v) * inv));
          sc.rho[wy * nq + q] = (1 - t) * (1 - t);
        }
      }
    }
    sc.ws.assign(W, 0.0), sc.vw.assign(W, 0.0);
    double* vw = sc.vw.data();
    sc.acc.assign(W * K, 0.0f);
    float* __restrict f = sc.acc.data();
    for (size_t q = 0; q < nq; ++q)
      for (size_t wy = 0; wy < W; ++wy) {
        const double wq = sc.rho[wy * nq + q] * sc.sp[q];
        sc.ws[wy] += wq, vw[wy] += wq * wq * sc.vs[q];
        const float w = float(wq);
        const float* __restrict m = &sc.hm[(q * W + wy) * K];
        float* __restrict fw = f + wy * K;
        for (size_t k = 0; k < K; ++k) fw[k] += w * m[k];
      }
    sc.wbar.assign(nq, 0.0);
    for (size_t wy = 0; wy < W; ++wy) {
      const double inv = 1 / (sc.ws[wy] * double(W));
      for (size_t q = 0; q < nq; ++q) sc.wbar[q] += sc.rho[wy * nq + q] * sc.sp[q] * inv;
    }
    for (size_t wy = 0; wy < W; ++wy) {
      cv += cv_of(sc, wy, [&](size_t k) { return double(f[wy * K + k]) / sc.ws[wy]; });
      vx += vw[wy] / (sc.ws[wy] * sc.ws[wy]);
    }
    cv /= double(W), vx *= rr / hx / double(W);
  };
  // risk[i C + c] (output units: times weight_i) and the filtered variance's sum vf[i C + c]:
  // E|F(X) - Y|^2 - var(Y) - V(X) + V(full), V(X) = sum w_X^2 var_X, V(full) = sum wbar^2 var.
  std::vector<double> risk(count_ * C, 0.0), vf(count_ * C, 0.0);
  denoise_parallel_for(count_, threads_, [&](size_t lo, size_t hi) {
    Scratch sc;
    for (size_t i = lo; i < hi; ++i) {
      if (in.exact[i]) continue;
      prepare(i, sc);
      double vi = 0;
      for (size_t k = 0; k < K; ++k) vi += var[i * K + k];
      for (size_t c = 0; c < C; ++c) {
        if (kDenoiseRange[c] > 0 && !range_) {  // not tried: never chosen
          risk[i * C + c] = INFINITY;
          continue;
        }
        double cv, vx;
        filter(i, c, sc, cv, vx);
        double vsum = 0;
        for (size_t q = 0; q < sc.wbar.size(); ++q)
          if (sc.wbar[q] != 0) vsum += sc.wbar[q] * sc.wbar[q] * sc.vs[q];
        risk[i * C + c] = in.weight[i] * (cv - rr / hy * vi - vx + vsum);
        vf[i * C + c] = in.weight[i] * vsum;
      }
    }
  });
  // The choice: the candidate of least risk summed over the neighbours (its own side of any
  // crease), the vertex's own risk left out: with it the choice follows the noise of the very
  // term it is then judged by, and the sum of the chosen risks came out 28% low on a synthetic
  // grid (tests/test_denoise.cpp); without, within 3%. Then the filtered full estimate.
  std::vector<double> bias(count_, 0.0);
  denoise_parallel_for(count_, threads_, [&](size_t lo, size_t hi) {
    std::vector<double> sum(C);
    Scratch sc;
    for (size_t i = lo; i < hi; ++i) {
      if (in.exact[i]) {
        for (size_t k = 0; k < K; ++k) out.residual[i * K + k] = mean[i * K + k];
        continue;
      }
      const size_t b = first_[i], e = first_[i + 1];
      std::fill(sum.begin(), sum.end(), 0.0);
      for (size_t q = b + (e - b > 1 ? 1 : 0); q < e; ++q)
        for (size_t c = 0; c < C; ++c) sum[c] += risk[nb_[q].j * C + c];
      size_t best = 0;
      for (size_t c = 1; c < C; ++c)
        if (sum[c] < sum[best]) best = c;
      if (in.force >= 0) best = size_t(std::min<int>(in.force, int(C) - 1));
      out.choice[i] = uint8_t(best);
      double cv, vx;
      filter(i, best, sc, cv, vx);
      for (size_t q = b; q < e; ++q) {
        const size_t j = nb_[q].j;
        const double wq = sc.wbar[q - b];
        for (size_t k = 0; k < K; ++k) {
          out.residual[i * K + k] += wq * mean[j * K + k];
          out.error2[i * K + k] += wq * wq * var[j * K + k];  // the variance part
        }
      }
      bias[i] = risk[i * C + best] - vf[i * C + best];
    }
  });
  // The error: the cross-validated sum (unbiased), floored at the variance part alone; its bias
  // part spread over the vertices by their neighbourhood's mean bias estimate (where positive).
  double total_bias = 0, total_var = 0, total_risk = 0, raw = 0;
  for (size_t i = 0; i < count_; ++i) {
    if (in.exact[i]) continue;
    total_bias += bias[i];
    total_var += vf[i * C + out.choice[i]];
    total_risk += risk[i * C + out.choice[i]];
    for (size_t k = 0; k < K; ++k) raw += in.weight[i] * var[i * K + k];
  }
  std::vector<double> local(count_, 0.0);
  double local_sum = 0;
  for (size_t i = 0; i < count_; ++i) {
    if (in.exact[i]) continue;
    double s = 0;
    size_t m = 0;
    for (size_t q = first_[i]; q < first_[i + 1]; ++q)
      if (!in.exact[nb_[q].j]) s += bias[nb_[q].j], ++m;
    local[i] = std::max(0.0, s / double(m));
    local_sum += local[i];
  }
  const double spread = std::max(0.0, total_bias);
  for (size_t i = 0; i < count_ && spread > 0; ++i) {
    if (in.exact[i]) continue;
    // weight_i error2 gets spread * local_i / local_sum in output units (else in proportion to
    // the variance part).
    for (size_t k = 0; k < K; ++k) {
      if (local_sum > 0) {
        if (in.weight[i] > 0) out.error2[i * K + k] += spread * local[i] / local_sum / in.weight[i] / double(K);
      } else if (total_var > 0) {
        out.error2[i * K + k] *= 1 + spread / total_var;
      }
    }
  }
  out.raw_error2 = raw;
  out.cv_error2 = total_risk;
  out.variance2 = total_var;
  out.error2_sum = total_var + spread;
  return out;
}

// The Baker's side (baker.hpp): its replicates in, the filtered rows out.

void Baker::store_replicates(size_t v, const double* est, const double* closed, bool cv) {
  dn_stale_ = true;
  float* out = &rep_[(v - base_) * kReplicates * coeffs_];
  for (size_t r = 0; r < kReplicates; ++r)
    for (size_t k = 0; k < coeffs_; ++k) {
      const double g = cv ? closed[k] - est[r * coeffs_ + k] : est[r * coeffs_ + k];  // replicate r's g_k
      out[r * coeffs_ + k] = float(g - closed[k]);
    }
}

// Denoise: the passes stop on the filtered estimate's error, and the allocation aims the raw error
// at the target times the filter's gain (raw / filtered estimated error, at most 8). The gain falls
// as the samples grow (the variance falls, the bias stays), so a pass may fall short of the
// target: the next pass then adds the samples that are missing (passes add samples, section 3).
// Measured against a model that keeps the bias fixed (aim^2 - B over V_f): that one overshot
// (5e-3 on the floor and box landed at 3.2e-3 in 2.24 M rays, against 4.5e-3 in 1.92 M here) and
// gained nothing on bunny_5k (1.00x the raw target bake's rays, against 1.08-1.33x here).
double Baker::pass_error() {
  if (!o_.denoise) return estimated_error();
  const double f = denoise_now(), raw = estimated_error();
  alloc_gain_ = f > 0 && raw > f ? std::min(8.0, raw / f) : 1.0;
  return f;
}

double Baker::denoise_now() {
  dn_stale_ = false;
  if (!denoiser_) denoiser_ = std::make_unique<Denoiser>(s_, base_, count_, threads_);
  std::vector<uint8_t> exact(count_);
  std::vector<double> weight(count_);
  for (size_t i = 0; i < count_; ++i) {
    exact[i] = samples_[i] == 0;
    double w = 0;
    for (size_t c = 0; c < channels_; ++c) w += scale(base_ + i, int(c)) * scale(base_ + i, int(c));
    weight[i] = w;
  }
  DenoiseInput in;
  in.count = count_, in.coeffs = coeffs_, in.replicates = kReplicates;
  in.rep = rep_.data(), in.exact = exact.data(), in.weight = weight.data();
  dn_ = denoiser_->apply(in);
  // The rows: sc (U + F(R)), their variances sc^2 error2 (an exact vertex keeps its own row).
  fdata_ = data_, fvar_ = var_;
  std::vector<double> y(coeffs_), closed(coeffs_);
  double sq = 0, err = 0;
  for (size_t i = 0; i < count_; ++i) {
    if (!exact[i]) {
      closed_form(s_, base_ + i, o_.order, y, closed);
      for (size_t c = 0; c < channels_; ++c) {
        const double sc = scale(base_ + i, int(c));
        for (size_t k = 0; k < coeffs_; ++k) {
          fdata_[(i * channels_ + c) * coeffs_ + k] = float(sc * (closed[k] + dn_.residual[i * coeffs_ + k]));
          fvar_[(i * channels_ + c) * coeffs_ + k] = float(sc * sc * dn_.error2[i * coeffs_ + k]);
        }
      }
    }
    for (size_t j = i * channels_ * coeffs_; j < (i + 1) * channels_ * coeffs_; ++j)
      sq += double(fdata_[j]) * fdata_[j], err += double(fvar_[j]);
  }
  return sq > 0 ? std::sqrt(err / sq) : (err > 0 ? INFINITY : 0.0);
}

}  // namespace prt::bake_detail
