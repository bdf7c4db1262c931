// The Baker: one bake's state over a range of vertices, and what it does with it (baker.cpp):
// the exact vertices, the sampling passes (the target-error allocation among them) and the
// bounces' gathers. bake.cpp drives it for prt_bake and for the shards of a sharded bake.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <thread>
#include <utility>
#include <vector>

#include "bake/bake.hpp"
#include "bake/denoise.hpp"
#include "bake/sampler.hpp"
#include "bake/options.hpp"
#include "bake/sampler.hpp"
#include "bake/samples.hpp"
#include "compute/engine.hpp"
#include "context/context.hpp"
#include "core/checked.hpp"
#include "core/error.hpp"
#include "core/math.hpp"
#include "scene/scene.hpp"
#include "sh/sh.hpp"
#include "core/pmath.hpp"

namespace prt::bake_detail {

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The kept hits' budget (kMaxStoredHitBytes, or set_hit_budget_for_tests's).
size_t hit_budget();

// Separate budgets: the bounce hits' streams (the direct passes use 0 .. 5), and the cost of a
// bounce sample against a direct one: a closest-hit ray costs about two occlusion rays, and the
// gathers over its hit are cheap beside it (bench_enclosure). A constant, not a measured time:
// the split, so the bytes, must not depend on the machine.
constexpr uint32_t kBouncePass = 64;
constexpr double kBounceSampleCost = 2.0;
// The bounces' variance against N_b, var ~ N_b^-alpha, from the pilot to the first pass (the
// direct passes' first rate); later passes fit it. At most kMaxBouncePasses bounce-hit passes
// after the pilot.
constexpr double kBounceAlpha = 1.6;
constexpr int kMaxBouncePasses = 3;
// Passes that add samples: a block of m lattice points per replicate weighs m^1.5, the inverse of
// its variance (the lattices' var ~ m^-1.5, docs/accuracy.md), a constant so the bytes are fixed.
constexpr double kBlockWeightAlpha = 1.5;

// The unbiased variance of the mean of R values x[0], x[stride], ...: sum (x - mean)^2 / (R ).
inline double variance_of_mean(const double* x, size_t stride, size_t r) {
  double mean = 0;
  for (size_t i = 0; i < r; ++i) mean += x[i * stride];
  mean /= double(r);
  double s = 0;
  for (size_t i = 0; i < r; ++i) s += (x[i * stride] - mean) * (x[i * stride] - mean);
  return s / (double(r) * double(r - 1));
}


// The rate alpha of var ~ n^-alpha between two passes: the root in [0.5, 2.5] of
// sum_j before_j ratio_j^alpha = after (before_j a variance at the earlier count, ratio_j that
// count over the later one, after the later variances' sum), or `fallback` where it has none.
inline double fit_rate(const std::vector<double>& before, const std::vector<double>& ratio, double after,
                       double fallback) {
  auto predicted = [&](double a) {
    double p = 0;
    for (size_t j = 0; j < before.size(); ++j) p += before[j] * pm::pow(ratio[j], a);
    return p;
  };
  double lo = 0.5, hi = 2.5;
  if (!(after > 0 && predicted(lo) > after && predicted(hi) < after)) return fallback;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (predicted(mid) > after ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// The closed form of the geometric unshadowed transport of vertex v, A_l Y_k(n), in double
// (y: scratch of (order+1)^2).
void closed_form(const prt_scene& s, size_t v, int order, std::vector<double>& y, std::vector<double>& out);

// One bake's state over the vertices it samples, [base, base + count) of the scene.
class Baker {
 public:
  Baker(prt_scene& s, const BakeOptions& o, const std::vector<float>& albedo, bool grey, size_t base, size_t count,
        prt_transport& t)
      : s_(s), o_(o), base_(base), count_(count), t_(t), albedo_(albedo), grey_(grey) {
    coeffs_ = size_t(sh_count(o.order));
    channels_ = size_t(t.channels);
    // Bounces are interreflection's only, whose transport has a channel per albedo channel: the
    // bounce rows (src_) have as many as the output rows.
    if (o.bounces > 0 && channels_ != (grey_ ? 1u : 3u))
      fail(PRT_ERROR_INTERNAL, "an interreflected transport of " + std::to_string(channels_) + " channels for " +
                                   (grey_ ? "a grey" : "a coloured") + " albedo");
    if (s.reserve_rows > count) {  // a texel bake's rows, to be spread into its image in place
      data_.reserve(s.reserve_rows * channels_ * coeffs_);
      var_.reserve(s.reserve_rows * channels_ * coeffs_);
    }
    data_.assign(count * channels_ * coeffs_, 0.0f);
    var_.assign(data_.size(), 0.0f);
    samples_.assign(count, 0);
    pass_.assign(count, 0);
    rays_.assign(count, 0);
    const unsigned hw = std::thread::hardware_concurrency();
    threads_ = std::max(1u, s.ctx->threads ? unsigned(s.ctx->threads) : hw);
    if (o.bounces > 0) src_.assign(checked_mul(count, channels_ * coeffs_, "interreflection"), 0.0f);
    if (o.denoise) rep_.assign(checked_mul(count, kReplicates * coeffs_, "denoise"), 0.0f);
    direct_o_ = o, direct_o_.bounces = 0;  // occlusion rays, as a shadowed bake's
    bounce_o_ = o, bounce_o_.sampler = PRT_SAMPLER_COSINE;
  }

  // Separate budgets (a whole interreflected bake with target_error; bake.cpp): the direct term
  // from occlusion rays as a shadowed bake samples it, the bounces from their own closest-hit
  // rays, N_b cosine directions per vertex chosen from the bounces' own variance (run(),
  // bounce_pilot()). Call before run().
  void set_split(bool on) { split_ = on && o_.bounces > 0 && o_.target_error > 0; }

  // The direct part: exact vertices, the sampling passes.
  void run();
  // Interreflection: all o.bounces bounces, each gathering from src_ (the Baker covers every
  // vertex), with the auto-bounce stop and the tail from the sums over them.
  void bounces();
  // The levels to gather, the triangles on the engine, and whether a bounce can add anything
  // (some first hit in the range, some albedo).
  void begin_bounces();
  // Bounce b's gather for the range from `prev`, T_(b-1) of every vertex of the scene (rho/pi
  // applied): adds it into data_ (and var_), and leaves T_b of the range in src_. Returns the
  // sum of squares of what it added. Per vertex, it does what the whole bake does for it: a
  // shard's rows are the whole bake's.
  double bounce(const float* prev, int b);
  bool gathering() const { return gathering_; }
  void report_done() { report(1.0); }
  // A shard's bounce gathered (bake.cpp): the bounces its stats count.
  void set_bounces_done(int n) { bounces_done_ = n; }

  // What the bake's rows and stats are made of (bake.cpp, finish).
  const std::vector<float>& data() const { return data_; }  // [vertex - base][channel][k]
  const std::vector<float>& var() const { return var_; }    // the same layout, output units squared
  // The rows and their variances, moved out (finish: the Baker is done with them).
  std::vector<float> take_data() { return std::move(data_); }
  std::vector<float> take_var() { return std::move(var_); }
  const std::vector<uint32_t>& samples() const { return samples_; }  // per vertex; 0 = exact
  const std::vector<uint64_t>& rays() const { return rays_; }        // per vertex, all passes
  uint64_t bounce_rays() const { return bounce_rays_; }
  // The direct term's variances (var_ before the bounces added theirs), and the two terms' times.
  const std::vector<float>& direct_var() const { return dvar_.empty() ? var_ : dvar_; }
  double direct_seconds() const { return direct_seconds_; }
  double bounce_seconds() const { return bounce_seconds_; }
  int passes() const { return passes_; }
  int bounces_done() const { return bounces_done_; }
  double bounce_tail() const { return bounce_tail_; }
  // Denoise (docs/accuracy.md section 7): the filtered rows and their variances (the layout of
  // data() and var()), the raw estimate staying in data() and var(); after run().
  bool denoised() const { return !fdata_.empty(); }
  // Denoise: the final samples' filtered rows (the passes' last filter saw them unless they ended
  // on the pass count or the cap); whether there are any.
  bool denoise_final() {
    if (o_.denoise && dn_stale_) denoise_now();
    return denoised();
  }
  // The filtered rows and variances as data() and var() (bake.cpp, finish; the raw ones kept).
  void use_filtered() { data_.swap(fdata_), var_.swap(fvar_); }
  const std::vector<float>& filtered_data() const { return fdata_; }
  const std::vector<float>& filtered_var() const { return fvar_; }
  const DenoiseResult& denoise_result() const { return dn_; }
  // Interreflection: T_(b-1) of the range, rho/pi applied (a shard's prt_bake_shard_source).
  const std::vector<float>& source() const { return src_; }

 private:
  void report(double fraction) {
    fraction = std::max(fraction, last_progress_);
    last_progress_ = fraction;
    if (o_.progress && o_.progress(o_.progress_user, fraction) != 0)
      fail(PRT_ERROR_CANCELLED, "the bake was cancelled by its progress callback");
  }
  // The output scale of channel c of vertex v: 1 in geometric units, rho/pi in radiance units.
  double scale(size_t v, int c) const {
    return t_.units == PRT_UNITS_GEOMETRIC ? 1.0 : albedo_[3 * v + size_t(c)] / kPi;
  }
  // Stores geometric transport g and its per-coefficient variance of vertex v.
  void store(size_t v, const double* g, const double* var) {
    const size_t i = v - base_;
    for (size_t c = 0; c < channels_; ++c) {
      const double sc = scale(v, int(c));
      for (size_t k = 0; k < coeffs_; ++k) {
        data_[(i * channels_ + c) * coeffs_ + k] = float(sc * g[k]);
        var_[(i * channels_ + c) * coeffs_ + k] = float(sc * sc * var[k]);
      }
    }
    for (size_t c = 0; c < channels_ && o_.bounces > 0; ++c)
      for (size_t k = 0; k < coeffs_; ++k)
        src_[i * channels_ * coeffs_ + c * coeffs_ + k] = float(albedo_[3 * v + c] / kPi * g[k]);
  }
  // Samples the vertices of `plan` (vertex, samples), grouped by sample count.
  void sample(const std::vector<std::pair<uint32_t, uint32_t>>& plan, uint32_t pass, double p0, double p1);
  // The sum of the variances of vertex i's values (output units).
  double vertex_variance(size_t i) const {
    double v = 0;
    for (size_t j = 0; j < channels_ * coeffs_; ++j) v += double(var_[i * channels_ * coeffs_ + j]);
    return v;
  }
  // The samples of one lattice with vertex i's variance: its count, or when passes add samples
  // the count whose lattice weighs as much as its blocks (kReplicates (sum m_j^1.5)^(1/1.5)).
  double effective_count(size_t i) const {
    return adding_ && wsum_[i] > 0 ? kReplicates * pm::pow(wsum_[i], 1 / kBlockWeightAlpha) : double(samples_[i]);
  }
  // The estimated relative RMS error over the sampled vertices.
  double estimated_error() const;
  // Denoise: the filter of the current samples into fdata_ and fvar_, and their estimated
  // relative RMS error.
  double denoise_now();
  // The replicates' residual (geometric, the closed form subtracted) of vertex v: est[r K + k]
  // is replicate r's estimate of the summed part (closed minus it with the control variate cv).
  void store_replicates(size_t v, const double* est, const double* closed, bool cv);
  // The passes' stopping error: estimated_error(), or with denoise the filtered estimate's,
  // setting the allocation's aim (alloc_gain_; denoise.cpp).
  double pass_error();
  // Separate budgets: the bounce hits of the sampled vertices, n[i] cosine directions for vertex
  // base + i from stream `pass` (kept as the direct pass keeps its own otherwise), then
  // begin_bounces().
  void trace_bounce_hits(const std::vector<uint32_t>& n, uint32_t pass);
  // The pilot of the bounces (min_samples directions) from the pilot's direct term: their
  // variance and sum choose N_b and the direct term's share of the target (direct_target_).
  void bounce_pilot();
  // The bounces' series (b = 1, 2, ...) with the auto-bounce stop; pilot: the stop on the tail
  // alone, against the room the target leaves it.
  void series(bool pilot);
  // Separate budgets: the sum of the variances of the bounces' sum so far (output units), from
  // each vertex's replicate sums over the bounces (bacc_): their covariance included.
  double bounce_variance() const;
  std::vector<uint32_t> allocate(double alpha) const;
  // Separate budgets: each vertex's N_b for the bounces' variance share, from their variances v
  // at n directions and the rate alpha (at least n, at most the cap, within the kept hits' budget).
  std::vector<uint32_t> allocate_bounces(const std::vector<double>& v, const std::vector<uint32_t>& n,
                                         double alpha) const;
  // Separate budgets: each vertex's variance of the bounces' sum so far (bacc_).
  std::vector<double> vertex_bounce_variances() const;

  prt_scene& s_;
  const BakeOptions& o_;
  size_t base_, count_;
  prt_transport& t_;
  const std::vector<float>& albedo_;  // 3 per scene vertex
  bool grey_;
  size_t coeffs_ = 0;
  size_t channels_ = 1;  // the transport's (t.channels): of the output rows, var_ and src_
  unsigned threads_ = 1;
  double last_progress_ = 0;
  std::vector<float> data_, var_;  // [vertex - base][channel][k]; var in output units squared
  std::vector<uint32_t> samples_;  // 0 = exact
  std::vector<uint32_t> pass_;     // the pass that sampled the vertex last
  std::vector<uint64_t> rays_;     // per vertex, all passes
  std::vector<float> src_;         // interreflection: T_{b-1} of the range, rho/pi applied
  // Interreflection: the kept first hits, while they fit. The passes store each vertex's latest
  // hits into large blocks in the order they come (a vertex sampled again leaves its old ones
  // behind); at the bounces' start the live ones go onto the engine in that order, each block
  // freed as soon as it is copied, so the resident copy replaces them.
  struct HitSpan {
    uint32_t block = 0;
    size_t offset = 0;
    uint32_t count = 0;
    std::vector<uint32_t> row_end;  // as VertexHits'
  };
  std::vector<HitSpan> spans_;                         // per vertex of the range
  std::vector<std::unique_ptr<FirstHit[]>> blocks_;    // the stored hits
  std::vector<size_t> block_used_, block_size_;
  void keep(HitSpan& s, const VertexHits& h);
  void drop_hits();
  bool keep_hits_ = false;
  size_t hit_bytes_ = 0;
  uint64_t bounce_rays_ = 0;
  size_t exact_ = 0;
  int passes_ = 0;
  std::vector<uint32_t> hit_count_;  // interreflection: first hits per sampled vertex
  int bounces_done_ = 0;
  double bounce_tail_ = -1;
  std::map<std::pair<uint32_t, uint32_t>, std::vector<uint32_t>> levels_;  // (samples, pass) -> vertices
  std::unique_ptr<compute::Resident> tri_;
  // The kept hits on the engine, uploaded once at the bounces' start (their rows in gather
  // order: levels_, then chunks, then vertices).
  std::unique_ptr<compute::Resident> hits_res_;
  bool gathering_ = false;
  std::vector<float> next_;
  // Denoise: [vertex - base][replicate][k], the geometric residual of each replicate; the filter
  // (made at the first use) and its last result in output units.
  std::vector<float> rep_;
  std::unique_ptr<Denoiser> denoiser_;
  DenoiseResult dn_;
  std::vector<float> fdata_, fvar_;
  bool dn_stale_ = true;  // samples drawn since the last filter
  double alloc_gain_ = 1;  // the allocation's aim: target x raw / filtered error (denoise)

  // The aim of the whole bake's sampling error: the target, less room for the bounces' tail
  // when they are chosen.
  double sampling_target() const { return o_.auto_bounces ? 0.8 * o_.target_error : o_.target_error; }
  // The sampling passes' aim (relative to the direct term's sum under separate budgets).
  double direct_target() const { return direct_target_set_ ? direct_target_ : sampling_target(); }

  bool split_ = false;
  BakeOptions direct_o_, bounce_o_;  // separate budgets: the direct rays' and the bounce rays' options
  bool direct_target_set_ = false;
  double direct_target_ = 0;
  // Separate budgets: the kept hits' directions per vertex and stream; N_b, the pilot's choice;
  // the bounces' share of the variance budget.
  std::vector<uint32_t> bounce_ns_, bounce_final_ns_;
  uint32_t bounce_pass_ = 0;
  double bounce_share_ = 0;
  int bounce_passes_ = 0;                    // separate budgets: bounce-hit passes after the pilot
  std::vector<double> bacc_;  // separate budgets: [vertex - base][replicate][row] sums over the bounces
  // Passes that add samples (run(): a target-error bake of a hemisphere sampler whose direct
  // term is occlusion rays): a pass draws, per replicate, a lattice of the vertex's new samples
  // from its own stream, and each replicate's estimate is the mean of its blocks' weighted by
  // (points per replicate)^kBlockWeightAlpha. acc_: the weighted sums [vertex - base][replicate][k]
  // of the blocks' estimates; wsum_: the weights' sum per vertex.
  bool adding_ = false;
  std::vector<double> acc_, wsum_;
  std::vector<float> dvar_;   // var_ of the direct term alone
  double direct_seconds_ = 0, bounce_seconds_ = 0;
};

}  // namespace prt::bake_detail
