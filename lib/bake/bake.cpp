// The bake's orchestration (conventions section 3, docs/accuracy.md): the closed form where one
// exists (unshadowed, and vertices whose normal half-space holds no geometry), else a Baker
// (baker.hpp) over the output's vertices (every vertex for interreflection, whose bounces gather
// from all); the output rows and stats from it; and the shards of a sharded bake
// (prt_bake_shard_*), whose Bakers gather their bounces from rows their caller gives.
#include "bake/bake.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>

#include "bake/albedo.hpp"
#include "bake/baker.hpp"
#include "bake/options.hpp"
#include "context/context.hpp"
#include "core/error.hpp"
#include "scene/scene.hpp"
#include "sh/sh.hpp"

namespace prt {

namespace {

using bake_detail::Baker;
using bake_detail::closed_form;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_split{true};  // set_split_budgets_for_tests

// The transport of a bake's output rows, before the Baker fills it; the stats known up front.
// rows = false: data and std_error left empty, for finish to move the Baker's in.
std::unique_ptr<prt_transport> start_transport(const BakeOptions& o, bool grey, bool rows = true) {
  auto t = new_transport(rows ? o.vertex_count : 0, o.order, o.units, grey, o.type);
  t->vertex_count = o.vertex_count;
  for (int c = 0; c < 3; ++c) t->albedo[c] = o.albedo[c];
  t->std_error.assign(t->data.size(), 0.0f);
  prt_bake_stats& st = t->stats;
  st.type = o.type;
  st.order = o.order;
  st.vertices = o.vertex_count;
  st.target_error = o.target_error;
  st.bounces = o.bounces;
  st.bounce_tail = -1;
  st.passes = 1;
  return t;
}

// The closed form of every output row (no rays, no device).
void closed_form_rows(prt_scene& s, const BakeOptions& o, const std::vector<float>& albedo, prt_transport& t) {
  const size_t coeffs = size_t(sh_count(o.order));
  std::vector<double> y(coeffs), g(coeffs);
  if (o.progress && o.progress(o.progress_user, 0.0) != 0) fail(PRT_ERROR_CANCELLED, "the bake was cancelled by its progress callback");
  for (size_t i = 0; i < o.vertex_count; ++i) {
    closed_form(s, o.first_vertex + i, o.order, y, g);
    store_vertex(t, albedo, i, o.first_vertex + i, g.data());
  }
  if (o.progress && o.progress(o.progress_user, 1.0) != 0) fail(PRT_ERROR_CANCELLED, "the bake was cancelled by its progress callback");
  t.stats.exact_vertices = o.vertex_count;
  t.stats.estimated_error = 0;
}

// Copies the output rows, [first_vertex, first_vertex + vertex_count) of the scene, out of a
// Baker over [base, base + count), with their standard errors and the stats.
// When the Baker's range is the output's, its arrays become the output's (moved, not copied: a
// texel bake's millions of rows would otherwise be held twice over).
void finish(prt_scene& s, const BakeOptions& o, Baker& b, size_t base, size_t count, prt_transport& t) {
  const size_t row = size_t(t.channels) * size_t(sh_count(o.order));
  prt_bake_stats& st = t.stats;
  const size_t off = (o.first_vertex - base) * row;
  const size_t n_out = o.vertex_count * row;
  const bool whole = off == 0 && b.data().size() == n_out;
  double dvar = 0;
  if (o.bounces > 0)
    for (size_t j = 0; j < n_out; ++j) dvar += b.direct_var()[off + j];
  // Denoise: the raw estimate's error, then the filtered rows and variances in the raw ones' place.
  if (b.denoise_final()) {
    double rv = 0, rs = 0;
    for (size_t j = 0; j < n_out; ++j) rv += double(b.var()[off + j]), rs += double(b.data()[off + j]) * b.data()[off + j];
    st.estimated_error_raw = rs > 0 ? std::sqrt(rv / rs) : 0.0;
    b.use_filtered();
  }
  if (whole) {
    t.data = b.take_data();
  } else {
    std::copy(b.data().begin() + long(off), b.data().begin() + long(off + n_out), t.data.begin());
  }
  double var = 0, sq = 0;
  if (whole) {
    t.std_error = b.take_var();  // variances, then their square roots in place
    for (size_t j = 0; j < n_out; ++j) {
      const double v = t.std_error[j];
      var += v;
      sq += double(t.data[j]) * t.data[j];
      t.std_error[j] = float(std::sqrt(v));
    }
  } else {
    for (size_t j = 0; j < n_out; ++j) {
      const double v = b.var()[off + j];
      var += v;
      sq += double(t.data[j]) * t.data[j];
      t.std_error[j] = float(std::sqrt(v));
    }
  }
  // From the values stored (float data and std_error), as prt_transport_join, a .prtt read with
  // its error map and prt_transport_decode compute it: a sharded bake's joined parts, on one
  // machine or a cluster, then give the whole bake's estimated_error to the last bit.
  st.estimated_error = std::max(0.0, estimated_error_of(t.data, t.std_error));
  if (!b.denoised()) st.estimated_error_raw = st.estimated_error;
  uint64_t rays = b.bounce_rays(), total = 0;
  uint32_t lo = 0, hi = 0;
  size_t drawn = 0;
  for (size_t i = 0; i < count; ++i) rays += b.rays()[i];
  for (size_t i = o.first_vertex - base; i < o.first_vertex - base + o.vertex_count; ++i) {
    const uint32_t n = b.samples()[i];
    if (n == 0) {
      ++st.exact_vertices;
      continue;
    }
    lo = drawn ? std::min(lo, n) : n, hi = std::max(hi, n), total += n, ++drawn;
  }
  st.rays = rays;
  st.direct_rays = rays - b.bounce_rays();
  st.bounce_rays = b.bounce_rays();
  if (o.bounces > 0) {
    st.direct_error = sq > 0 ? std::sqrt(dvar / sq) : 0.0;
    st.bounce_error = sq > 0 ? std::sqrt(std::max(0.0, var - dvar) / sq) : 0.0;
  } else {
    st.direct_error = st.estimated_error;
  }
  st.direct_seconds = b.direct_seconds();
  st.bounce_seconds = b.bounce_seconds();
  st.samples_min = lo, st.samples_max = hi;
  st.samples_mean = drawn ? double(total) / double(drawn) : 0.0;
  st.passes = b.passes();
  st.bounces = b.bounces_done();
  st.bounce_tail = std::isfinite(b.bounce_tail()) ? b.bounce_tail() : -1;
  if (o.auto_bounces && b.bounces_done() == o.bounces && !(b.bounce_tail() + st.estimated_error <= o.target_error))
    s.ctx->warnings.push_back({"prt_bake: after " + std::to_string(o.bounces) +
                                   " bounces (the most PRT_BOUNCES_AUTO does) the estimated tail " +
                                   std::to_string(b.bounce_tail()) + " plus the sampling error is above target_error " +
                                   std::to_string(o.target_error),
                               PRT_WARNING_TARGET_ERROR});
  if (o.target_error > 0 && st.estimated_error > o.target_error)
    s.ctx->warnings.push_back({"prt_bake: the estimated error " + std::to_string(st.estimated_error) +
                                   " is above target_error " + std::to_string(o.target_error) +
                                   " with every vertex at " + std::to_string(o.samples) +
                                   " samples (the cap, prt_bake_desc.samples): raise it",
                               PRT_WARNING_TARGET_ERROR});
}

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// prt_bake_shard: an interreflected bake of a vertex range whose bounces gather from the rows
// its caller gives (every shard's, joined); any other bake is done whole at create.
struct Shard final : prt_bake_shard {
  Shard(prt_scene& scene, const prt_bake_desc& d) : s(scene), o(validate_bake(scene, d)) { ctx = scene.ctx; }
  prt_scene& s;
  const BakeOptions o;  // the Baker holds references to o and albedo: they live as long
  bool grey = true;
  std::vector<float> albedo;
  std::unique_ptr<prt_transport> t;
  std::unique_ptr<Baker> b;
  int done = 0;        // bounces done
  double seconds = 0;  // the calls' own time
};

}  // namespace

namespace {

std::unique_ptr<prt_transport> bake_validated(prt_scene& s, const BakeOptions& o, Clock::time_point t0) {
  bool grey = true;
  const std::vector<float> albedo = vertex_albedo(s, o.albedo, &grey);
  // The vertices sampled are all of them for interreflection (the bounces gather from every
  // vertex), else the output's.
  const bool all = o.bounces > 0;
  const size_t base = all ? 0 : o.first_vertex, count = all ? s.vertex_count() : o.vertex_count;
  const bool moved = !o.closed_form_only() && base == o.first_vertex && count == o.vertex_count;
  auto t = start_transport(o, grey, !moved);
  if (o.closed_form_only()) {
    closed_form_rows(s, o, albedo, *t);  // no rays where a closed form exists
    t->stats.bake_seconds = seconds_since(t0);
    return t;
  }
  Baker b(s, o, albedo, grey, base, count, *t);
  b.set_split(g_split.load(std::memory_order_relaxed));
  b.run();
  if (o.bounces > 0) b.bounces();
  b.report_done();
  finish(s, o, b, base, count, *t);
  t->stats.bake_seconds = seconds_since(t0);
  return t;
}

}  // namespace

void set_split_budgets_for_tests(bool on) { g_split.store(on, std::memory_order_relaxed); }

std::unique_ptr<prt_transport> bake(prt_scene& s, const prt_bake_desc& d) {
  const auto t0 = Clock::now();
  return bake_validated(s, validate_bake(s, d), t0);
}

std::unique_ptr<prt_bake_shard> shard_create(prt_scene& s, const prt_bake_desc& d) {
  const auto t0 = Clock::now();
  if (d.bounces == PRT_BOUNCES_AUTO && d.type == PRT_TRANSPORT_INTERREFLECTED)
    fail(PRT_ERROR_INVALID_ARGUMENT,
         "prt_bake_desc.bounces PRT_BOUNCES_AUTO: a shard's bounces must be given (the stop is decided from the sums "
         "over every vertex, which no shard has)");
  auto sh = std::make_unique<Shard>(s, d);
  const BakeOptions& o = sh->o;
  sh->albedo = vertex_albedo(s, o.albedo, &sh->grey);
  if (o.bounces == 0) {  // nothing to exchange: prt_bake's rows of the range
    sh->t = bake_validated(s, o, t0);
    sh->seconds = sh->t->stats.bake_seconds;
    return sh;
  }
  sh->t = start_transport(o, sh->grey);
  sh->b = std::make_unique<Baker>(s, o, sh->albedo, sh->grey, o.first_vertex, o.vertex_count, *sh->t);
  sh->b->run();
  sh->b->begin_bounces();
  sh->seconds = seconds_since(t0);
  return sh;
}

const std::vector<float>& shard_source(const prt_bake_shard& shard) {
  const Shard& sh = static_cast<const Shard&>(shard);
  if (!sh.b)
    fail(PRT_ERROR_INVALID_ARGUMENT, "prt_bake_shard_source: the shard has no bounces to gather (an interreflected "
                                     "prt_bake_desc with bounces > 0 has)");
  return sh.b->source();
}

size_t shard_row_floats(const prt_bake_shard& shard) {
  const Shard& sh = static_cast<const Shard&>(shard);
  return size_t(sh.grey ? 1 : 3) * size_t(sh_count(sh.o.order));
}

void shard_bounce(prt_bake_shard& shard, const float* prev, size_t floats) {
  const auto t0 = Clock::now();
  Shard& sh = static_cast<Shard&>(shard);
  if (!sh.b || sh.done >= sh.o.bounces)
    fail(PRT_ERROR_INVALID_ARGUMENT, "prt_bake_shard_bounce: the shard's " + std::to_string(sh.o.bounces) +
                                         " bounces (prt_bake_desc.bounces) are done");
  const size_t want = sh.s.vertex_count() * shard_row_floats(shard);
  if (floats != want)
    fail(PRT_ERROR_INVALID_ARGUMENT, "prt_bake_shard_bounce: floats " + std::to_string(floats) + " is not the " +
                                         std::to_string(want) + " of every vertex's rows (" +
                                         std::to_string(sh.s.vertex_count()) + " vertices x " +
                                         std::to_string(shard_row_floats(shard)) + ")");
  for (size_t i = 0; i < floats; ++i)
    if (!std::isfinite(prev[i]))
      fail(PRT_ERROR_INVALID_ARGUMENT, "prt_bake_shard_bounce: prev[" + std::to_string(i) + "] is not finite");
  sh.b->bounce(prev, sh.done + 1);
  ++sh.done;
  // A range without first hits gathers nothing, as the whole bake of a scene without any.
  if (sh.b->gathering()) sh.b->set_bounces_done(sh.done);
  sh.seconds += seconds_since(t0);
}

std::unique_ptr<prt_transport> shard_finish(prt_bake_shard& shard) {
  Shard& sh = static_cast<Shard&>(shard);
  if (!sh.t)
    fail(PRT_ERROR_INVALID_ARGUMENT, "prt_bake_shard_finish: the shard's transport was taken by an earlier call");
  if (sh.b) {
    if (sh.done < sh.o.bounces)
      fail(PRT_ERROR_INVALID_ARGUMENT, "prt_bake_shard_finish: " + std::to_string(sh.done) + " of the shard's " +
                                           std::to_string(sh.o.bounces) + " bounces (prt_bake_desc.bounces) are done");
    sh.b->report_done();
    finish(sh.s, sh.o, *sh.b, sh.o.first_vertex, sh.o.vertex_count, *sh.t);
    sh.t->stats.bounce_tail = -1;  // extrapolated from sums over every vertex: not a range's to know
  }
  sh.t->stats.bake_seconds = sh.seconds;
  return std::move(sh.t);
}

}  // namespace prt
