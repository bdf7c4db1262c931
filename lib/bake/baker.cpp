// The Baker's work (baker.hpp): chunk by chunk, samples and rays (samples.cpp, lib/trace), the
// transport sums on the compute engine, the control variate and the error estimate; with a
// target error, passes that add samples where the error is; for interreflection the bounces'
// gathers.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <thread>

#include "bake/baker.hpp"

#include "bake/open_hemisphere.hpp"
#include "bake/sampler.hpp"
#include "compute/engine.hpp"
#include "context/context.hpp"
#include "core/checked.hpp"
#include "core/error.hpp"
#include "core/math.hpp"
#include "scene/scene.hpp"
#include "sh/sh.hpp"
#include "core/pmath.hpp"

namespace prt {

namespace {

// A test hook (set_hit_budget_for_tests); atomic, so a test may set it while other contexts bake.
std::atomic<size_t> g_hit_budget{kMaxStoredHitBytes};
std::atomic<bool> g_redraw{false};  // set_passes_redraw_for_tests

}  // namespace

void set_passes_redraw_for_tests(bool on) { g_redraw.store(on, std::memory_order_relaxed); }

void set_hit_budget_for_tests(size_t bytes) {
  g_hit_budget.store(bytes ? bytes : kMaxStoredHitBytes, std::memory_order_relaxed);
}

namespace bake_detail {

size_t hit_budget() { return g_hit_budget.load(std::memory_order_relaxed); }

// The closed form of the geometric unshadowed transport, A_l Y_k(n), in double.
void closed_form(const prt_scene& s, size_t v, int order, std::vector<double>& y, std::vector<double>& out) {
  const float* n = &s.normals[3 * v];
  sh_eval_unit(order, n[0], n[1], n[2], y.data());
  for (int l = 0; l <= order; ++l) {
    const double a = clamped_cosine_band(l);
    for (int m = -l; m <= l; ++m) out[size_t(sh_index(l, m))] = a * y[size_t(sh_index(l, m))];
  }
}

void Baker::sample(const std::vector<std::pair<uint32_t, uint32_t>>& plan, uint32_t pass, double p0, double p1) {
  const compute::Engine& engine = s_.ctx->engine();
  // samples to draw -> vertices, in vertex order: when passes add samples, a vertex sampled
  // before draws only the difference between its new count and the count it has.
  std::map<uint32_t, std::vector<uint32_t>> levels;
  for (const auto& [v, n] : plan) levels[n - (adding_ ? samples_[v - base_] : 0)].push_back(v);
  size_t done = 0;
  std::vector<double> y(coeffs_), closed(coeffs_), g(coeffs_), var(coeffs_), est(kReplicates * coeffs_);
  const bool cv = o_.type != PRT_TRANSPORT_UNSHADOWED && o_.estimator == PRT_ESTIMATOR_CONTROL_VARIATE;
  const bool hemi = hemisphere_sampler(o_.sampler);
  const size_t rows = size_t(rows_per_vertex(o_));
  const BakeOptions& to = split_ ? direct_o_ : o_;  // separate budgets: occlusion rays
  // Chunks of the levels' vertices in order, as many as kMaxChunkSamples holds (<= 65536): a large
  // level gets chunk_capacity's, a pass's small levels share theirs (a chunk's threads and engine
  // calls once for many counts). A vertex's values do not depend on its chunk.
  std::vector<std::pair<uint32_t, uint32_t>> order;  // (vertex, samples to draw)
  for (const auto& [n, vertices] : levels) for (uint32_t v : vertices) order.emplace_back(v, n);
  Chunk c;
  for (size_t begin = 0, end = 0; begin < order.size(); begin = end) {
    c.vertex.clear(), c.counts.clear();
    for (size_t slots = 0; end < order.size() && end - begin < 65536; ++end) {
      slots += chunk_slots(o_, order[end].second);
      if (end > begin && slots > kMaxChunkSamples) break;
      c.vertex.push_back(order[end].first), c.counts.push_back(order[end].second);
    }
    {  // the chunk: vertices [begin, end) of the order
      c.samples = *std::max_element(c.counts.begin(), c.counts.end());
      c.pass = pass;
      trace_chunk(s_, to, c, threads_);
      // S_k(row) = sum over the row's packed samples of w Y_k(d), in double.
      const std::vector<double> sums = engine.transport_sums(c.main.input(), o_.order, o_.dbl);
      std::vector<double> bsums;
      if (!hemi) bsums = engine.transport_sums(c.batches.input(), o_.order, o_.dbl);
      for (size_t i = 0; i < c.vertex.size(); ++i) {
        const uint32_t n = c.counts[i];
        const double w = row_scale(o_, n);
        const size_t v = c.vertex[i];
        if (cv || o_.denoise) closed_form(s_, v, o_.order, y, closed);
        if (hemi) {
          // Each replicate's estimate of the summed part, their mean, and its variance.
          for (size_t r = 0; r < rows; ++r)
            for (size_t k = 0; k < coeffs_; ++k) est[r * coeffs_ + k] = w * sums[(i * rows + r) * coeffs_ + k];
          // Passes that add samples: each replicate's estimate is the weighted mean of its
          // blocks' (this pass's lattice and the earlier passes').
          const bool combined = adding_ && wsum_[v - base_] > 0;
          if (adding_) {
            const double bw = pm::pow(double(n / kReplicates), kBlockWeightAlpha);  // the block's weight
            double* a = &acc_[(v - base_) * rows * coeffs_];
            for (size_t j = 0; j < rows * coeffs_; ++j) a[j] += bw * est[j];
            wsum_[v - base_] += bw;
            if (combined)
              for (size_t j = 0; j < rows * coeffs_; ++j) est[j] = a[j] / wsum_[v - base_];
          }
          for (size_t k = 0; k < coeffs_; ++k) {
            double sum = 0;
            for (size_t r = 0; r < rows; ++r) sum += combined ? est[r * coeffs_ + k] : sums[(i * rows + r) * coeffs_ + k];
            const double part = (combined ? 1.0 : w) / double(rows) * sum;
            g[k] = cv ? closed[k] - part : part;
            var[k] = variance_of_mean(&est[k], coeffs_, rows);
          }
        } else {
          // As prt 0.2 summed it; the batches (sample k in batch k mod R) give the variance.
          for (size_t k = 0; k < coeffs_; ++k) g[k] = cv ? closed[k] - w * sums[i * coeffs_ + k] : w * sums[i * coeffs_ + k];
          for (uint32_t b = 0; b < kReplicates; ++b) {
            const uint32_t mb = n / kReplicates + (b < n % kReplicates ? 1 : 0);
            const double wb = mb ? w * double(n) / double(mb) : 0.0;
            for (size_t k = 0; k < coeffs_; ++k) est[b * coeffs_ + k] = wb * bsums[(i * kReplicates + b) * coeffs_ + k];
          }
          for (size_t k = 0; k < coeffs_; ++k) var[k] = variance_of_mean(&est[k], coeffs_, kReplicates);
        }
        if (o_.denoise) store_replicates(v, est.data(), closed.data(), cv);  // denoise.cpp
        store(v, g.data(), var.data());
        samples_[v - base_] = (adding_ ? samples_[v - base_] : 0) + n;
        pass_[v - base_] = pass;
        rays_[v - base_] += c.rays[i];
        if (o_.bounces > 0 && !split_) hit_count_[v - base_] = uint32_t(c.hits[i].hits.size());
        if (keep_hits_ && !split_) keep(spans_[v - base_], c.hits[i]);
      }
      if (keep_hits_ && !split_ && hit_bytes_ > hit_budget()) {
        keep_hits_ = false;  // the bounces trace each chunk again, with the same seeds
        drop_hits();
      }
      done += c.vertex.size();
      report(p0 + (p1 - p0) * double(done) / double(plan.size()));
    }
  }
}

double Baker::estimated_error() const {
  double v = 0, t = 0;
  for (size_t i = 0; i < data_.size(); ++i) v += double(var_[i]), t += double(data_[i]) * data_[i];
  return t > 0 ? std::sqrt(v / t) : (v > 0 ? INFINITY : 0.0);
}

// The next pass's samples per vertex: n_v = clamp(mu a_v^(1/(1+alpha))) with a_v = var_v
// n_v^alpha (the vertex's variance model var(n) = a_v n^-alpha), which minimises sum n_v
// subject to sum a_v n_v^-alpha = E^2 sum T^2; mu by bisection (clamping makes it a
// water-filling). Counts only grow, rounded up to the sampler's granularity.
std::vector<uint32_t> Baker::allocate(double alpha) const {
  double total = 0;
  for (float d : data_) total += double(d) * d;
  // Aimed 10% below the target, so that the variance model's error rarely costs a pass.
  const double budget = 0.81 * pm::pow(direct_target() * alloc_gain_, 2) * total;  // alloc_gain_: denoise
  std::vector<double> a(count_, 0.0);
  const bool hemi = hemisphere_sampler(o_.sampler);
  for (size_t i = 0; i < count_; ++i) {
    if (samples_[i] == 0) continue;
    double v = vertex_variance(i);
    if (v == 0) {
      // No sample of the vertex fell in the summed part (no ray was blocked, say): the
      // replicates agree, yet a part as small as one sample may have been missed. For the
      // allocation only (the estimate stays the replicates'), count it as one sample of
      // weight 1/2 in each value: (K/n)^2 / 4 each, K/n the weight of one sample.
      const double one = row_scale(o_, samples_[i]) / (hemi ? kReplicates : 1);
      double sc2 = 0;
      for (size_t c = 0; c < channels_; ++c) sc2 += scale(base_ + i, int(c)) * scale(base_ + i, int(c));
      v = sc2 * double(coeffs_) * one * one / 4;
    }
    a[i] = v * pm::pow(effective_count(i), alpha);
  }
  const double lo_n = double(o_.min_samples), hi_n = double(o_.samples);
  auto n_of = [&](size_t i, double log_mu) {
    const double n = a[i] > 0 ? pm::exp(log_mu + pm::log(a[i]) / (1 + alpha)) : lo_n;
    return std::clamp(n, std::max(lo_n, effective_count(i)), hi_n);
  };
  auto variance = [&](double log_mu) {
    double v = 0;
    for (size_t i = 0; i < count_; ++i)
      if (a[i] > 0) v += a[i] * pm::pow(n_of(i, log_mu), -alpha);
    return v;
  };
  double lo = -60, hi = 60;  // log mu, to 120 / 2^50 ~ 1e-13
  for (int it = 0; it < 50; ++it) {
    const double mid = 0.5 * (lo + hi);
    (variance(mid) > budget ? lo : hi) = mid;
  }
  std::vector<uint32_t> n(count_, 0);
  for (size_t i = 0; i < count_; ++i) {
    if (samples_[i] == 0) continue;
    double want = n_of(i, hi);
    // Passes that add samples: the new block that brings the effective count to `want`.
    if (adding_) {
      const double have = effective_count(i);
      const double more = pm::pow(want, kBlockWeightAlpha) - pm::pow(have, kBlockWeightAlpha);
      want = want <= have * (1 + 1e-9) ? double(samples_[i]) : samples_[i] + pm::pow(more, 1 / kBlockWeightAlpha);
    }
    const uint32_t granule = hemisphere_sampler(o_.sampler) ? 8 * kReplicates : 1;
    uint64_t q = (uint64_t(std::ceil(want - 1e-9)) + granule - 1) / granule * granule;
    q = std::min<uint64_t>(q, o_.samples);
    n[i] = std::max(samples_[i], effective_samples(o_.sampler, uint32_t(q)));
    if (n[i] > o_.samples) n[i] = samples_[i];
  }
  return n;
}

void Baker::begin_bounces() {
  const auto t0 = Clock::now();
  const compute::Engine& engine = s_.ctx->engine();
  levels_.clear();
  hits_res_.reset();
  if (!split_) dvar_ = var_;
  for (size_t i = 0; i < count_; ++i)
    if (samples_[i] > 0)
      levels_[{split_ ? bounce_ns_[i] : samples_[i], split_ ? bounce_pass_ : pass_[i]}].push_back(uint32_t(base_ + i));
  // Nothing to gather: no albedo anywhere, or no sample hit anything (a convex scene).
  uint64_t hits_total = 0;
  for (uint32_t h : hit_count_) hits_total += h;
  const bool dark = std::all_of(albedo_.begin(), albedo_.end(), [](float a) { return a == 0.0f; });
  gathering_ = hits_total > 0 && !dark;
  if (gathering_) tri_ = engine.resident(s_.triangles.data(), s_.triangles.size());
  if (gathering_ && keep_hits_) {
    // The live hits onto the engine, in the order they were stored (each block freed once copied),
    // and every row's range in the order bounce() gathers them.
    std::vector<uint32_t> by_position;
    size_t rows = 0;
    for (const auto& [level, vertices] : levels_)
      for (uint32_t v : vertices) by_position.push_back(v - base_), rows += spans_[v - base_].row_end.size();
    std::sort(by_position.begin(), by_position.end(), [&](uint32_t a, uint32_t b) {
      return std::make_pair(spans_[a].block, spans_[a].offset) < std::make_pair(spans_[b].block, spans_[b].offset);
    });
    std::vector<size_t> start(count_, 0);
    size_t live = 0;
    for (uint32_t li : by_position) start[li] = live, live += spans_[li].count;
    if (live > UINT32_MAX) fail(PRT_ERROR_OVERFLOW, "interreflection: more than 2^32 stored hits");
    hits_res_ = engine.resident(rows, live, [&](uint32_t* begin, uint32_t* end, FirstHit* hits) {
      size_t freed = 0;  // blocks [0, freed) are released
      for (uint32_t li : by_position) {
        const HitSpan& sp = spans_[li];
        if (sp.count == 0) continue;
        for (; freed < sp.block; ++freed) blocks_[freed].reset();
        std::copy(blocks_[sp.block].get() + sp.offset, blocks_[sp.block].get() + sp.offset + sp.count,
                  hits + start[li]);
      }
      size_t r = 0;
      for (const auto& [level, vertices] : levels_)
        for (uint32_t v : vertices) {
          uint32_t from = 0;
          for (uint32_t to : spans_[v - base_].row_end) {
            begin[r] = uint32_t(start[v - base_] + from), end[r] = uint32_t(start[v - base_] + to);
            from = to, ++r;
          }
        }
    });
    drop_hits();
  }
  next_.assign(src_.size(), 0.0f);
  bounce_seconds_ += seconds_since(t0);
}

void Baker::series(bool pilot) {
  const size_t row = channels_ * coeffs_, rows = size_t(rows_per_vertex(bounce_o_));
  if (split_) bacc_.assign(count_ * rows * row, 0.0);
  // The relative RMS of the previous two bounces' contributions.
  double last_change = 0, change_before = 0;
  for (int b = 1; b <= o_.bounces; ++b) {
    const double change = bounce(src_.data(), b);  // src_ is every vertex's: the Baker covers the scene
    bounces_done_ = b;
    // The series' tail, extrapolated geometrically: with the ratio r < 1 per bounce, the bounces
    // after b add about c_b r / (1 - r) (relative RMS). r is taken over the last two bounces,
    // r = sqrt(c_b / c_(b-2)), from the third on: two surfaces that light each other alternately
    // (a part seen only from another) make c_b / c_(b-1) swing about r, and one step's ratio
    // above 1 would call a converging series divergent.
    double total = 0, var = 0;
    for (size_t j = 0; j < data_.size(); ++j) total += double(data_[j]) * data_[j], var += double(var_[j]);
    const double c_b = total > 0 ? std::sqrt(change / total) : 0.0;
    if (b >= 2 && last_change > 0) {
      const double r = b >= 3 && change_before > 0 ? std::sqrt(c_b / change_before) : c_b / last_change;
      bounce_tail_ = r < 1 ? c_b * r / (1 - r) : INFINITY;
    }
    change_before = last_change, last_change = c_b;
    if (c_b == 0) {
      bounce_tail_ = 0;  // nothing more to carry
      if (o_.auto_bounces) break;
    }
    if (!o_.auto_bounces || b < 2) continue;
    if (pilot) {
      // The room left for the tail; at most 8 bounces: the later ones add little variance, and a
      // slow series (an albedo of 1 in a closed corner) must not inflate the pilot's sum.
      if (bounce_tail_ <= o_.target_error - sampling_target() || b >= 8) break;
    } else {
      if (split_) var += bounce_variance();
      const double error = split_ ? (total > 0 ? std::sqrt(var / total) : 0.0) : estimated_error();
      if (error + bounce_tail_ <= o_.target_error) break;
    }
  }
}

void Baker::keep(HitSpan& s, const VertexHits& h) {
  // Blocks of 2^22 hits (64 MiB: mapped apart by the allocator, so freeing one gives it back);
  // a vertex with more hits than that gets a block of its own.
  constexpr size_t kBlockHits = size_t(1) << 22;
  const size_t n = h.hits.size();
  if (blocks_.empty() || block_used_.back() + n > block_size_.back()) {
    const size_t size = std::max(kBlockHits, n);
    blocks_.emplace_back(new FirstHit[size]);
    block_used_.push_back(0);
    block_size_.push_back(size);
    hit_bytes_ += size * sizeof(FirstHit);
  }
  hit_bytes_ += 4 * (h.row_end.size() - s.row_end.size());
  s.block = uint32_t(blocks_.size() - 1);
  s.offset = block_used_.back();
  s.count = uint32_t(n);
  s.row_end = h.row_end;
  std::copy(h.hits.begin(), h.hits.end(), blocks_.back().get() + s.offset);
  block_used_.back() += n;
}

void Baker::drop_hits() {
  std::vector<HitSpan>().swap(spans_);
  std::vector<std::unique_ptr<FirstHit[]>>().swap(blocks_);
  block_used_.clear(), block_size_.clear();
}

double Baker::bounce(const float* prev, int b) {
  std::fill(next_.begin(), next_.end(), 0.0f);
  double change = 0;  // the sum of squares of this bounce's contribution
  if (!gathering_) {  // every gather of the range is 0: data_ stays, T_b is 0
    src_.swap(next_);
    return change;
  }
  const auto t0 = Clock::now();
  const compute::Engine& engine = s_.ctx->engine();
  const BakeOptions& bo = split_ ? bounce_o_ : o_;  // separate budgets: the bounce rays' sampler
  const size_t row = channels_ * coeffs_;
  const size_t rows = size_t(rows_per_vertex(bo));
  const bool hemi = hemisphere_sampler(bo.sampler);
  std::vector<double> h(kReplicates * row);
  Chunk c;
  const std::unique_ptr<compute::Resident> prev_buf = engine.resident(prev, s_.vertex_count() * row);
  size_t done = 0, first_row = 0;
  for (const auto& [level, vertices] : levels_) {
    const uint32_t n = level.first;
    const size_t cap = chunk_capacity(bo, n);
    for (size_t first = 0; first < vertices.size(); first += cap) {
      c.vertex.assign(vertices.begin() + long(first), vertices.begin() + long(std::min(vertices.size(), first + cap)));
      // One bounce's gather: per row, the sum of w * interpolated T_prev; the kept hits are on
      // the engine already, the others are traced again (the same seeds) and sent.
      std::vector<double> gathered;
      if (!keep_hits_) {
        c.samples = n;
        c.pass = level.second;
        trace_chunk(s_, bo, c, threads_);
        for (uint32_t r : c.rays) bounce_rays_ += r;
        std::vector<const VertexHits*> list;
        for (const VertexHits& vh : c.hits) list.push_back(&vh);
        const ChunkHits hits = flatten(list);
        gathered = engine.gather(*engine.resident(hits.input()), 0, hits.rows(), *tri_, *prev_buf, int(row));
      } else {
        gathered = engine.gather(*hits_res_, first_row, c.vertex.size() * rows, *tri_, *prev_buf, int(row));
        first_row += c.vertex.size() * rows;
      }
      const double w = row_scale(bo, n);
      for (size_t i = 0; i < c.vertex.size(); ++i) {
        const size_t v = c.vertex[i], li = v - base_;
        for (size_t r = 0; r < rows; ++r)
          for (size_t j = 0; j < row; ++j) h[r * row + j] = w * gathered[(i * rows + r) * row + j];
        for (size_t ch = 0; ch < channels_; ++ch) {
          const double rho = albedo_[3 * v + ch];
          for (size_t k = 0; k < coeffs_; ++k) {
            const size_t j = ch * coeffs_ + k;
            double hk = 0;  // H_b, the mean over the rows
            for (size_t r = 0; r < rows; ++r) hk += h[r * row + j];
            hk /= double(rows);
            const double tb = rho / kPi * hk;  // T_b
            next_[li * row + j] = float(tb);
            float& out = data_[(li * channels_ + ch) * coeffs_ + k];
            const bool geometric = t_.units == PRT_UNITS_GEOMETRIC;
            const double add = geometric ? hk : tb;
            out = float(double(out) + add);
            change += add * add;
            if (split_) {
              // Each replicate's sum over the bounces: the variance of their mean (bounces())
              // counts the bounces' covariance (one set of hits serves them all).
              const double sc = geometric ? 1.0 : rho / kPi;
              for (size_t r = 0; r < rows; ++r) bacc_[(li * rows + r) * row + j] += sc * h[r * row + j];
            } else if (hemi) {
              // The bounce's own sampling variance, added to the direct one's (their
              // covariance, negative as more occlusion lowers the direct term and raises the
              // bounce, is left out: the sum over-estimates).
              const double sc = geometric ? 1.0 : rho / kPi;
              var_[(li * channels_ + ch) * coeffs_ + k] += float(sc * sc * variance_of_mean(&h[j], row, rows));
            }
          }
        }
      }
      done += c.vertex.size();
      report((double(b) + double(done) / double(std::max<size_t>(1, count_ - exact_))) / (1.0 + o_.bounces));
    }
  }
  src_.swap(next_);  // after the gathers: prev may be src_ itself
  bounce_seconds_ += seconds_since(t0);
  return change;
}

void Baker::run() {
  const auto t0 = Clock::now();
  const double bounce_before = bounce_seconds_;
  std::vector<double> y(coeffs_), g(coeffs_), zero(coeffs_, 0.0);
  report(0.0);
  // Exact vertices: the closed form, no rays (the control variate's occluded part is empty).
  std::vector<uint8_t> exact;
  if (o_.type != PRT_TRANSPORT_UNSHADOWED && o_.estimator == PRT_ESTIMATOR_CONTROL_VARIATE)
    exact = open_hemisphere_vertices(s_.positions, s_.normals, base_, count_, 0.5 * o_.offset, threads_,
                                     s_.geometry_vertices);
  std::vector<std::pair<uint32_t, uint32_t>> plan;
  const bool adaptive = o_.target_error > 0;
  const uint32_t first_n = adaptive ? o_.min_samples : o_.samples;
  for (size_t i = 0; i < count_; ++i) {
    if (!exact.empty() && exact[i]) {
      closed_form(s_, base_ + i, o_.order, y, g);
      store(base_ + i, g.data(), zero.data());
      ++exact_;
    } else {
      plan.emplace_back(uint32_t(base_ + i), first_n);
    }
  }
  keep_hits_ = o_.bounces > 0 && !split_;
  // Passes add samples in a target-error bake of a hemisphere sampler whose direct term is occlusion
  // rays (not the single set: it keeps a pass's first hits and redraws), while the sums fit.
  adding_ = adaptive && hemisphere_sampler(o_.sampler) && (o_.bounces == 0 || split_) &&
            !g_redraw.load(std::memory_order_relaxed) &&
            count_ * (kReplicates * coeffs_ + 1) * sizeof(double) <= kMaxPassSumBytes;
  if (adding_) acc_.assign(count_ * kReplicates * coeffs_, 0.0), wsum_.assign(count_, 0.0);
  if (o_.bounces > 0) hit_count_.assign(count_, 0);
  if (keep_hits_) spans_.resize(count_), hit_bytes_ = count_ * sizeof(HitSpan);
  const double direct_share = 1.0 / (1.0 + o_.bounces);
  sample(plan, 0, 0.0, adaptive ? 0.5 * direct_share : direct_share);
  passes_ = 1;
  if (split_) bounce_pilot();  // N_b and the direct term's share of the target
  if (adaptive) {
    // Convergence of the variance with n, var ~ n^-alpha: 1 for independent samples; for the
    // QMC samplers 1.6 from the pilot to the next pass (measured on bunny_5k and Mary, whose
    // fixed-N bakes give 1.5 between 256 and 4096 samples and a little more from the pilot's
    // 64: bench/results/adaptive.md), then fitted to the passes.
    double alpha = o_.sampler == PRT_SAMPLER_RANDOM ? 1.0 : 1.6;
    constexpr int kMaxPasses = 6;
    while (passes_ < kMaxPasses && pass_error() > direct_target()) {
      const std::vector<uint32_t> n = allocate(alpha);
      // The vertices whose count grew draw their new samples, a block from this pass's stream
      // added to their earlier ones (adding_, docs/accuracy.md: the pilot's block stays). When
      // the passes redraw, the pass after the pilot samples every vertex again from an
      // independent stream and later passes the vertices whose count grew.
      std::vector<std::pair<uint32_t, uint32_t>> more;
      std::vector<double> before;
      std::vector<uint32_t> n_before;
      std::vector<double> eff_before;  // the effective counts (effective_count())
      for (size_t i = 0; i < count_; ++i)
        if (samples_[i] > 0 && ((passes_ == 1 && !adding_) || n[i] > samples_[i])) {
          more.emplace_back(uint32_t(base_ + i), n[i]);
          before.push_back(vertex_variance(i));
          n_before.push_back(samples_[i]);
          eff_before.push_back(effective_count(i));
        }
      if (more.empty()) break;  // every vertex at the cap
      const double f0 = 1.0 - pm::pow(0.5, passes_), f1 = 1.0 - pm::pow(0.5, passes_ + 1);
      sample(more, uint32_t(passes_), f0 * direct_share, f1 * direct_share);
      ++passes_;
      // Fit alpha: sum var_after = sum var_before (n_before / n_after)^alpha over the vertices
      // sampled again (with more samples), n the effective counts.
      double after = 0;
      std::vector<double> was, ratio;
      for (size_t j = 0; j < more.size(); ++j)
        if (more[j].second > n_before[j]) {
          after += vertex_variance(more[j].first - base_);
          was.push_back(before[j]), ratio.push_back(eff_before[j] / effective_count(more[j].first - base_));
        }
      alpha = fit_rate(was, ratio, after, alpha);
    }
  }
  direct_seconds_ += seconds_since(t0) - (bounce_seconds_ - bounce_before);
}

}  // namespace bake_detail

}  // namespace prt
