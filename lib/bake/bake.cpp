// The bake's orchestration (conventions section 3): the closed form where one exists; else,
// chunk by chunk, samples and rays (samples.cpp, lib/trace), the transport sums on the compute
// engine, the control variate, and for interreflection the bounces' gathers.
#include "bake/bake.hpp"

#include <algorithm>
#include <atomic>
#include <thread>

#include "bake/albedo.hpp"
#include "bake/options.hpp"
#include "bake/samples.hpp"
#include "compute/engine.hpp"
#include "common/checked.hpp"
#include "core/context.hpp"
#include "core/error.hpp"
#include "scene/scene.hpp"
#include "sh/sh.hpp"
#include "common/math.hpp"

namespace prt {

namespace {


void report(const BakeOptions& o, double fraction) {
  if (o.progress && o.progress(o.progress_user, fraction) != 0)
    fail(PRT_ERROR_CANCELLED, "the bake was cancelled by its progress callback");
}

// A test hook (set_hit_budget_for_tests); atomic, so a test may set it while other contexts bake.
std::atomic<size_t> g_hit_budget{kMaxStoredHitBytes};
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

}  // namespace

std::unique_ptr<prt_transport> bake(prt_scene& s, const prt_bake_desc& d) {
  const BakeOptions o = validate_bake(s, d);
  bool grey = true;
  const std::vector<float> albedo = vertex_albedo(s, o.albedo, &grey);
  auto t = new_transport(s, o.order, o.units, grey, o.type);
  for (int c = 0; c < 3; ++c) t->albedo[c] = o.albedo[c];
  const size_t coeffs = size_t(sh_count(o.order));
  auto store = [&](size_t v, const std::vector<double>& g) { store_vertex(*t, albedo, v, g.data()); };

  std::vector<double> y(coeffs), g(coeffs);
  report(o, 0.0);
  if (o.closed_form_only()) {
    for (size_t v = 0; v < t->vertex_count; ++v) {  // no rays where a closed form exists
      closed_form(s, v, o.order, y, g);
      store(v, g);
    }
    report(o, 1.0);
    return t;
  }

  const compute::Engine& engine = s.ctx->engine();
  Chunk c;
  c.stride = int((o.samples + 7) & ~7u);
  const size_t per_chunk = std::max<size_t>(1, std::min<size_t>(65536, kMaxChunkSamples / size_t(c.stride)));
  const unsigned threads = std::max(1u, s.ctx->threads ? unsigned(s.ctx->threads) : std::thread::hardware_concurrency());
  const double weight = 4.0 * kPi / o.samples;  // uniform density on the sphere
  const bool cv = o.type != PRT_TRANSPORT_UNSHADOWED && o.estimator == PRT_ESTIMATOR_CONTROL_VARIATE;
  const size_t chunks = (t->vertex_count + per_chunk - 1) / per_chunk;
  const double passes = 1.0 + o.bounces;

  // Bounces gather from T_{b-1} of every vertex, per channel: prev[v][c][k], T in radiance
  // units (rho/pi applied), whatever the output's units.
  const int nch = grey ? 1 : 3;
  const size_t row = size_t(nch) * coeffs;
  std::vector<float> prev;
  if (o.bounces > 0) prev.resize(checked_mul(t->vertex_count, row, "interreflection"));
  // Hits are kept for the bounces while they fit in kMaxStoredHitBytes; past that each bounce
  // traces its chunk again, with the same seeds, so it gets the same hits.
  std::vector<ChunkHits> stored;
  bool keep_hits = o.bounces > 0;
  size_t stored_bytes = 0;

  for (size_t ci = 0; ci < chunks; ++ci) {
    trace_chunk(s, o, c, ci * per_chunk, std::min(per_chunk, t->vertex_count - ci * per_chunk), threads);
    // S_k(v) = sum over the packed samples of w Y_k(d), in double.
    const std::vector<double> sums = engine.transport_sums(c.input(), o.order, o.dbl);
    for (size_t i = 0; i < c.count; ++i) {
      const size_t v = c.first + i;
      if (cv) {
        closed_form(s, v, o.order, y, g);
        for (size_t k = 0; k < coeffs; ++k) g[k] -= weight * sums[i * coeffs + k];
      } else {
        for (size_t k = 0; k < coeffs; ++k) g[k] = weight * sums[i * coeffs + k];
      }
      store(v, g);
      for (int ch = 0; ch < nch && o.bounces > 0; ++ch)
        for (size_t k = 0; k < coeffs; ++k) prev[v * row + size_t(ch) * coeffs + k] = float(albedo[3 * v + size_t(ch)] / kPi * g[k]);
    }
    if (keep_hits) {
      stored.push_back(flatten(c));
      stored_bytes += stored.back().bytes();
      if (stored_bytes > hit_budget()) keep_hits = false, stored.clear(), stored.shrink_to_fit();
    }
    report(o, double(ci + 1) / double(chunks) / passes);
  }

  if (o.bounces > 0) {
    const std::unique_ptr<compute::Resident> tri = engine.resident(s.triangles.data(), s.triangles.size());
    std::vector<float> next(prev.size());
    for (int b = 1; b <= o.bounces; ++b) {
      const std::unique_ptr<compute::Resident> prev_buf = engine.resident(prev.data(), prev.size());
      for (size_t ci = 0; ci < chunks; ++ci) {
        const size_t first = ci * per_chunk, count = std::min(per_chunk, t->vertex_count - first);
        ChunkHits traced;
        if (!keep_hits) {
          trace_chunk(s, o, c, first, count, threads);
          traced = flatten(c);
        }
        const ChunkHits& h = keep_hits ? stored[ci] : traced;
        // One bounce's gather: sum of w * interpolated T_prev per vertex.
        const std::vector<double> gathered = engine.gather(h.input(), *tri, *prev_buf, int(row));
        for (size_t i = 0; i < count; ++i) {
          const size_t v = first + i;
          for (int ch = 0; ch < nch; ++ch) {
            const double rho = albedo[3 * v + size_t(ch)];
            for (size_t k = 0; k < coeffs; ++k) {
              const double hk = weight * gathered[i * row + size_t(ch) * coeffs + k];  // H_b
              const double tb = rho / kPi * hk;                                       // T_b
              next[v * row + size_t(ch) * coeffs + k] = float(tb);
              float& out = t->data[(v * size_t(t->channels) + size_t(ch)) * coeffs + k];
              out = float(double(out) + (t->units == PRT_UNITS_GEOMETRIC ? hk : tb));
            }
          }
        }
        report(o, (b + double(ci + 1) / double(chunks)) / passes);
      }
      prev.swap(next);
    }
  }
  return t;
}

void set_hit_budget_for_tests(size_t bytes) {
  g_hit_budget.store(bytes ? bytes : kMaxStoredHitBytes, std::memory_order_relaxed);
}

}  // namespace prt
