// Separate budgets (baker.hpp, set_split): the bounce hits of their own rays, the pilot of the
// bounces that chooses N_b and the direct term's share of the target, and the bounces' variance
// from their replicate sums.
#include <algorithm>
#include <cmath>

#include "bake/baker.hpp"

#include "bake/sampler.hpp"

namespace prt::bake_detail {

void Baker::trace_bounce_hits(uint32_t n, uint32_t pass) {
  const auto t0 = Clock::now();
  hits_res_.reset();
  drop_hits();
  keep_hits_ = true;
  spans_.resize(count_);
  hit_bytes_ = count_ * sizeof(HitSpan);
  hit_count_.assign(count_, 0);
  bounce_n_ = n, bounce_pass_ = pass;
  std::vector<uint32_t> vertices;
  for (size_t i = 0; i < count_; ++i)
    if (samples_[i] > 0) vertices.push_back(uint32_t(base_ + i));
  const size_t cap = chunk_capacity(bounce_o_, n);
  Chunk c;
  for (size_t first = 0; first < vertices.size(); first += cap) {
    c.vertex.assign(vertices.begin() + long(first), vertices.begin() + long(std::min(vertices.size(), first + cap)));
    c.samples = n;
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
  bounce_seconds_ += seconds_since(t0);
  begin_bounces();
}

double Baker::bounce_variance() const {
  const size_t row = channels_ * coeffs_, rows = size_t(rows_per_vertex(bounce_o_));
  double v = 0;
  for (size_t i = 0; i < count_; ++i)
    for (size_t j = 0; j < row; ++j) v += variance_of_mean(&bacc_[i * rows * row + j], row, rows);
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
  trace_bounce_hits(n0, kBouncePass);
  const uint64_t rb = bounce_rays_ - rays0;
  double vb = 0, t2 = t2d;
  if (gathering_) {
    series(true);
    vb = bounce_variance();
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
  // N_b from the pilot's variance at n0, var ~ N^-alpha with the direct passes' first rate
  // (1.6: the bounce integrand, T_(b-1) at the hits and 0 through the openings, has the
  // visibility's edges; bounces() fits the rate if a second pass is needed), aimed 10% below
  // the share as allocate() aims.
  bounce_share_ = vb_share;
  bounce_hits_per_sample_ = 0;
  size_t drawn = 0;
  uint64_t hits = 0;
  for (size_t i = 0; i < count_; ++i)
    if (samples_[i] > 0) ++drawn, hits += hit_count_[i];
  if (drawn > 0) bounce_hits_per_sample_ = double(hits) / (double(drawn) * double(n0));
  bounce_final_n_ = next_bounce_n(n0, vb, kBounceAlpha);
}

uint32_t Baker::next_bounce_n(uint32_t n, double v, double alpha) const {
  if (!(v > 0)) return n;
  double want = bounce_share_ > 0 ? double(n) * std::pow(v / (0.81 * bounce_share_), 1.0 / alpha) : double(o_.samples);
  want = std::min(want, double(o_.samples));
  // The kept hits must fit their budget (bake.hpp): past it every bounce would trace its rays
  // again. N_b stops where the pilot's hits per direction say they would not fit.
  const uint32_t cap = bounce_hit_cap();
  want = std::min(want, double(cap));
  const uint64_t granule = 8 * kReplicates;
  uint64_t q = (uint64_t(std::ceil(want - 1e-9)) + granule - 1) / granule * granule;
  q = std::min<uint64_t>(q, std::min<uint64_t>(o_.samples, cap));
  return std::max(n, effective_samples(bounce_o_.sampler, uint32_t(q)));
}

uint32_t Baker::bounce_hit_cap() const {
  size_t drawn = 0;
  for (size_t i = 0; i < count_; ++i) drawn += samples_[i] > 0;
  if (drawn == 0 || !(bounce_hits_per_sample_ > 0)) return o_.samples;
  // 90% of the budget, for the row ends and a vertex's share above the mean.
  const double per_direction = double(drawn) * bounce_hits_per_sample_ * double(sizeof(FirstHit));
  const double n = 0.9 * double(kMaxStoredHitBytes) / per_direction;  // not the test hook: the same N_b with kept or re-traced hits
  const uint64_t granule = 8 * kReplicates;
  const uint64_t q = std::max<uint64_t>(granule, uint64_t(n) / granule * granule);
  return uint32_t(std::min<uint64_t>(q, o_.samples));
}

}  // namespace prt::bake_detail
