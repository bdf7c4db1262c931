// The bounces' series over the kept hits (Baker::bounces) and separate budgets (baker.hpp,
// set_split): the bounce hits of their own rays, the pilot of the bounces that chooses each
// vertex's N_b and the direct term's share of the target, the bounces' variance from their
// replicate sums, and the passes of more bounce hits while that variance is above its share.
#include <algorithm>
#include <cmath>
#include <map>

#include "bake/baker.hpp"

#include "bake/sampler.hpp"
#include "core/pmath.hpp"

namespace prt::bake_detail {

void Baker::trace_bounce_hits(const std::vector<uint32_t>& n, uint32_t pass) {
  const auto t0 = Clock::now();
  hits_res_.reset();
  drop_hits();
  keep_hits_ = true;
  spans_.resize(count_);
  hit_bytes_ = count_ * sizeof(HitSpan);
  hit_count_.assign(count_, 0);
  bounce_ns_ = n, bounce_pass_ = pass;
  std::map<uint32_t, std::vector<uint32_t>> groups;  // N_b -> vertices, in vertex order
  for (size_t i = 0; i < count_; ++i)
    if (samples_[i] > 0) groups[n[i]].push_back(uint32_t(base_ + i));
  Chunk c;
  for (const auto& [samples, vertices] : groups) {
    const size_t cap = chunk_capacity(bounce_o_, samples);
    for (size_t first = 0; first < vertices.size(); first += cap) {
      c.vertex.assign(vertices.begin() + long(first), vertices.begin() + long(std::min(vertices.size(), first + cap)));
      c.samples = samples;
      c.pass = pass;
      trace_chunk(s_, bounce_o_, c, threads_);
      for (size_t i = 0; i < c.vertex.size(); ++i) {
        const size_t li = c.vertex[i] - base_;
        hit_count_[li] = uint32_t(c.hits[i].hits.size());
        bounce_rays_ += c.rays[i];
        if (keep_hits_) keep(spans_[li], c.hits[i]);
      }
      if (keep_hits_ && hit_bytes_ > hit_budget()) {
        keep_hits_ = false;  // the bounces trace each chunk again, with the same seeds
        drop_hits();
      }
    }
  }
  bounce_seconds_ += seconds_since(t0);
  begin_bounces();
}

std::vector<double> Baker::vertex_bounce_variances() const {
  const size_t row = channels_ * coeffs_, rows = size_t(rows_per_vertex(bounce_o_));
  std::vector<double> v(count_, 0.0);
  for (size_t i = 0; i < count_; ++i)
    for (size_t j = 0; j < row; ++j) v[i] += variance_of_mean(&bacc_[i * rows * row + j], row, rows);
  return v;
}

double Baker::bounce_variance() const {
  double v = 0;
  for (double x : vertex_bounce_variances()) v += x;
  return v;
}

void Baker::bounce_pilot() {
  // The pilot's direct term: its variance, sum of squares and rays.
  double vd = 0, t2d = 0;
  for (size_t j = 0; j < data_.size(); ++j) vd += double(var_[j]), t2d += double(data_[j]) * data_[j];
  uint64_t rd = 0;
  for (uint64_t r : rays_) rd += r;
  const std::vector<float> data = data_, var = var_, src = src_;
  const uint32_t n0 = effective_samples(bounce_o_.sampler, o_.min_samples);
  const uint64_t rays0 = bounce_rays_;
  std::vector<uint32_t> pilot_n(count_, 0);
  for (size_t i = 0; i < count_; ++i)
    if (samples_[i] > 0) pilot_n[i] = n0;
  trace_bounce_hits(pilot_n, kBouncePass);
  const uint64_t rb = bounce_rays_ - rays0;
  double vb = 0, t2 = t2d;
  std::vector<double> vbi(count_, 0.0);
  if (gathering_) {
    series(true);
    vbi = vertex_bounce_variances();
    for (double x : vbi) vb += x;
    t2 = 0;
    for (float d : data_) t2 += double(d) * d;
  }
  data_ = data, var_ = var, src_ = src;  // the bounces are redone from the final direct term
  bounces_done_ = 0, bounce_tail_ = -1;
  // The cheapest split of the variance budget V = E^2 sum T^2 between the terms: with
  // var_i = sigma_i^2 / N_i (sigma_i^2 the variance of one ray's worth) and cost c_i per ray,
  // sum c_i N_i is least at N_i ~ sigma_i / sqrt(c_i), so that var_i ~ sigma_i sqrt(c_i).
  const double v = sampling_target() * sampling_target() * t2;
  const double sd = std::sqrt(vd * double(rd)), sb = std::sqrt(vb * double(rb) * kBounceSampleCost);
  const double vd_share = sd + sb > 0 ? v * sd / (sd + sb) : v;
  const double vb_share = v - vd_share;
  direct_target_ = t2d > 0 ? std::sqrt(vd_share / t2d) : 0.0;
  direct_target_set_ = true;
  // Each vertex's N_b from the pilot's variances at n0: the allocation of the direct passes
  // (allocate()), over the bounces' share, with var ~ N^-alpha at the direct passes' first rate
  // (1.6: the bounce integrand, T_(b-1) at the hits and 0 through the openings, has the
  // visibility's edges; bounces() fits the rate if another pass is needed).
  bounce_share_ = vb_share;
  bounce_final_ns_ = allocate_bounces(vbi, pilot_n, kBounceAlpha);
}

std::vector<uint32_t> Baker::allocate_bounces(const std::vector<double>& v, const std::vector<uint32_t>& n,
                                              double alpha) const {
  // Minimise sum N_i subject to sum a_i N_i^-alpha <= 0.81 share (10% below, as allocate()
  // aims), a_i = v_i n_i^alpha: N_i ~ a_i^(1 / (1 + alpha)), each at least its n_i, at most
  // the cap (samples). A vertex without bounce variance (no hit, or no albedo) keeps n_i.
  std::vector<double> a(count_, 0.0);
  for (size_t i = 0; i < count_; ++i)
    if (n[i] > 0 && v[i] > 0) a[i] = v[i] * pm::pow(double(n[i]), alpha);
  const double hi_n = double(o_.samples);
  auto n_of = [&](size_t i, double log_mu) {
    if (a[i] == 0) return double(n[i]);
    return std::clamp(pm::exp(log_mu + pm::log(a[i]) / (1 + alpha)), double(n[i]), hi_n);
  };
  auto variance = [&](double log_mu) {
    double s = 0;
    for (size_t i = 0; i < count_; ++i)
      if (a[i] > 0) s += a[i] * pm::pow(n_of(i, log_mu), -alpha);
    return s;
  };
  // The kept hits must fit their budget (kMaxStoredHitBytes, not the test hook: the same N_b
  // with kept or re-traced hits), else every bounce would trace its rays again: each vertex's
  // hits per direction from its last pass, 90% of the budget (row ends, rounding).
  auto bytes = [&](double log_mu) {
    double s = 0;
    for (size_t i = 0; i < count_; ++i)
      if (n[i] > 0) s += n_of(i, log_mu) * double(hit_count_[i]) / double(n[i]) * double(sizeof(FirstHit));
    return s;
  };
  const double budget = 0.81 * bounce_share_, room = 0.9 * double(kMaxStoredHitBytes);
  double lo = -60, hi = 60;  // log mu, to 120 / 2^50
  for (int it = 0; it < 50; ++it) {
    const double mid = 0.5 * (lo + hi);
    (variance(mid) > budget ? lo : hi) = mid;
  }
  if (bytes(hi) > room) {
    double blo = -60, bhi = hi;
    for (int it = 0; it < 50; ++it) {
      const double mid = 0.5 * (blo + bhi);
      (bytes(mid) > room ? bhi : blo) = mid;
    }
    hi = blo;
  }
  std::vector<uint32_t> out(count_, 0);
  const uint64_t granule = 8 * kReplicates;
  for (size_t i = 0; i < count_; ++i) {
    if (n[i] == 0) continue;
    uint64_t q = (uint64_t(std::ceil(n_of(i, hi) - 1e-9)) + granule - 1) / granule * granule;
    q = std::min<uint64_t>(q, o_.samples);
    out[i] = std::max(n[i], effective_samples(bounce_o_.sampler, uint32_t(q)));
    if (out[i] > o_.samples) out[i] = n[i];
  }
  return out;
}

void Baker::bounces() {
  if (!split_) {
    begin_bounces();
  } else {
    // The first bounce-hit pass, at the N_b the pilot chose, from another stream.
    if (bounce_final_ns_ != bounce_ns_) trace_bounce_hits(bounce_final_ns_, kBouncePass + 1), bounce_passes_ = 1;
    dvar_ = var_;
  }
  if (!gathering_) {
    bounce_tail_ = 0;
    return;
  }
  if (!split_) {
    series(false);
    return;
  }
  // Separate budgets: the series, and while the bounces' variance is above its share (and the
  // target not met), a pass of more directions where their variance is (from the next stream;
  // the rate fitted to the last two passes as run() fits the direct one), the series redone
  // from the direct term.
  const std::vector<float> direct = data_, direct_src = src_;
  std::vector<double> last_v;
  std::vector<uint32_t> last_n;
  for (;;) {
    series(false);
    const std::vector<double> vbi = vertex_bounce_variances();
    double vb = 0, total = 0, vd = 0;
    for (double x : vbi) vb += x;
    for (size_t j = 0; j < data_.size(); ++j) total += double(data_[j]) * data_[j], vd += double(var_[j]);
    const double error = total > 0 ? std::sqrt((vd + vb) / total) : 0.0;
    if (error + bounce_tail_ <= o_.target_error || vb <= bounce_share_ || bounce_passes_ >= kMaxBouncePasses) break;
    double alpha = kBounceAlpha;
    if (!last_n.empty()) {  // fitted over the vertices whose N_b grew
      std::vector<double> before, ratio;
      double after = 0;
      for (size_t i = 0; i < count_; ++i)
        if (bounce_ns_[i] > last_n[i])
          before.push_back(last_v[i]), ratio.push_back(double(last_n[i]) / bounce_ns_[i]), after += vbi[i];
      alpha = fit_rate(before, ratio, after, alpha);
    }
    const std::vector<uint32_t> n = allocate_bounces(vbi, bounce_ns_, alpha);
    if (n == bounce_ns_) break;  // every vertex at the cap (samples, or the kept hits' budget)
    last_v = vbi, last_n = bounce_ns_;
    data_ = direct, src_ = direct_src;
    bounces_done_ = 0, bounce_tail_ = -1;
    trace_bounce_hits(n, kBouncePass + 1 + uint32_t(bounce_passes_));
    ++bounce_passes_;
  }
  // The bounces' variance, independent of the direct term's (their rays are others).
  const size_t row = channels_ * coeffs_, rows = size_t(rows_per_vertex(bounce_o_));
  for (size_t i = 0; i < count_; ++i)
    for (size_t j = 0; j < row; ++j)
      var_[i * row + j] += float(variance_of_mean(&bacc_[i * rows * row + j], row, rows));
  std::vector<double>().swap(bacc_);
}

}  // namespace prt::bake_detail
