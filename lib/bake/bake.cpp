#include "bake/bake.hpp"

#include <algorithm>
#include <cstdio>
#include <atomic>
#include <cmath>
#include <string>
#include <thread>

#include "bake/sampler.hpp"
#include "core/checked.hpp"
#include "core/context.hpp"
#include "core/error.hpp"
#include "scene/scene.hpp"
#include "sh/sh.hpp"

namespace prt {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Measured on bunny_5k (bench_bake): below ~1e-8 x diagonal rays hit their own surface (93%
// occluded at 1e-9); 1e-7 .. 1e-5 agree to 5e-5; by 1e-3 real occluders are skipped.
constexpr float kDefaultRayOffset = 1e-5f;
constexpr uint32_t kDefaultSamples = 1024;
constexpr uint32_t kMaxSamples = uint32_t(1) << 26;

struct Options {
  int order;
  int bounces;
  prt_transport_type type;
  uint32_t samples;  // effective
  prt_sampler sampler;
  prt_estimator estimator;
  uint64_t seed;
  bool mc_unshadowed;
  float albedo[3];
  prt_units units;
  double offset;  // absolute
  bool dbl;
  prt_progress_fn progress;
  void* progress_user;
};

Options validate(const prt_scene& s, const prt_bake_desc& d) {
  auto bad = [](const std::string& m) { fail(PRT_ERROR_INVALID_ARGUMENT, "prt_bake_desc." + m); };
  if (!s.committed) fail(PRT_ERROR_INVALID_ARGUMENT, "the scene is not committed (prt_scene_commit)");
  Options o{};
  o.order = d.order;
  if (d.order < 0 || d.order > PRT_MAX_ORDER)
    bad("order " + std::to_string(d.order) + " is outside [0, " + std::to_string(PRT_MAX_ORDER) + "]");
  o.type = d.type;
  if (d.type != PRT_TRANSPORT_UNSHADOWED && d.type != PRT_TRANSPORT_SHADOWED && d.type != PRT_TRANSPORT_INTERREFLECTED)
    bad("type " + std::to_string(int(d.type)) + " is not a prt_transport_type");
  if (d.bounces < 0 || d.bounces > 64) bad("bounces " + std::to_string(d.bounces) + " is outside [0, 64]");
  o.bounces = d.type == PRT_TRANSPORT_INTERREFLECTED ? d.bounces : 0;
  if (d.samples > kMaxSamples)
    bad("samples " + std::to_string(d.samples) + " exceeds " + std::to_string(kMaxSamples));
  if (d.sampler < PRT_SAMPLER_DEFAULT || d.sampler > PRT_SAMPLER_FIBONACCI)
    bad("sampler " + std::to_string(int(d.sampler)) + " is not a prt_sampler");
  o.sampler = d.sampler == PRT_SAMPLER_DEFAULT ? PRT_SAMPLER_FIBONACCI : d.sampler;
  o.samples = effective_samples(o.sampler, d.samples ? d.samples : kDefaultSamples);
  if (o.samples == 0) bad("samples " + std::to_string(d.samples) + " gives no stratified cell");
  if (d.estimator < PRT_ESTIMATOR_DEFAULT || d.estimator > PRT_ESTIMATOR_CONTROL_VARIATE)
    bad("estimator " + std::to_string(int(d.estimator)) + " is not a prt_estimator");
  o.estimator = d.estimator == PRT_ESTIMATOR_DEFAULT ? PRT_ESTIMATOR_CONTROL_VARIATE : d.estimator;
  o.seed = d.seed;
  o.mc_unshadowed = d.monte_carlo_unshadowed != 0;
  const bool zero = d.albedo[0] == 0 && d.albedo[1] == 0 && d.albedo[2] == 0;
  for (int i = 0; i < 3; ++i) {
    o.albedo[i] = zero ? 1.0f : d.albedo[i];
    if (!(o.albedo[i] >= 0.0f && o.albedo[i] <= 1.0f))
      bad("albedo[" + std::to_string(i) + "] " + std::to_string(d.albedo[i]) + " is outside [0, 1]");
  }
  o.units = d.units;
  if (d.units != PRT_UNITS_RADIANCE && d.units != PRT_UNITS_GEOMETRIC)
    bad("units " + std::to_string(int(d.units)) + " is not a prt_units");
  if (!(d.ray_offset >= 0.0f) || !std::isfinite(d.ray_offset))
    bad("ray_offset " + std::to_string(d.ray_offset) + " must be finite and >= 0");
  o.offset = double(d.ray_offset > 0 ? d.ray_offset : kDefaultRayOffset) * std::max(s.diagonal(), 1e-30);
  if (d.precision != PRT_PRECISION_FLOAT && d.precision != PRT_PRECISION_DOUBLE)
    bad("precision " + std::to_string(int(d.precision)) + " is not a prt_precision");
  o.dbl = d.precision == PRT_PRECISION_DOUBLE;
  const bool closed_form_only = o.type == PRT_TRANSPORT_UNSHADOWED && !o.mc_unshadowed;  // needs no device
  if (o.dbl && !closed_form_only && !s.ctx->runtime().has_fp64())
    fail(PRT_ERROR_UNSUPPORTED, "prt_bake_desc.precision: double needs a device with cl_khr_fp64");
  o.progress = d.progress;
  o.progress_user = d.progress_user;
  return o;
}

// The albedo of each vertex (its own, else `fallback`) and whether every one is grey.
std::vector<float> vertex_albedo(const prt_scene& s, const float fallback[3], bool* grey) {
  std::vector<float> a(s.albedo.size());
  *grey = true;
  for (size_t v = 0; v < s.vertex_count(); ++v)
    for (int c = 0; c < 3; ++c) {
      a[3 * v + c] = s.has_albedo[v] ? s.albedo[3 * v + c] : fallback[c];
      if (a[3 * v + c] != a[3 * v]) *grey = false;
    }
  return a;
}

// Writes geometric transport g of vertex v into t, scaled by rho/pi per channel in radiance
// units.
void store_vertex(prt_transport& t, const std::vector<float>& albedo, size_t v, const double* g) {
  const size_t coeffs = size_t(sh_count(t.order));
  for (int c = 0; c < t.channels; ++c) {
    const double scale = t.units == PRT_UNITS_GEOMETRIC ? 1.0 : albedo[3 * v + c] / kPi;
    float* out = &t.data[(v * size_t(t.channels) + size_t(c)) * coeffs];
    for (size_t k = 0; k < coeffs; ++k) out[k] = float(scale * g[k]);
  }
}

std::unique_ptr<prt_transport> new_transport(const prt_scene& s, int order, prt_units units, bool grey,
                                             prt_transport_type type) {
  auto t = std::make_unique<prt_transport>();
  t->order = order;
  t->units = units;
  t->type = type;
  // Geometric units hold T * pi / rho: one channel, but for a coloured interreflection, where
  // each channel's bounces see that channel's albedo.
  t->channels = grey || (units == PRT_UNITS_GEOMETRIC && type != PRT_TRANSPORT_INTERREFLECTED) ? 1 : 3;
  t->vertex_count = s.vertex_count();
  t->data.resize(checked_mul(checked_mul(t->vertex_count, size_t(t->channels), "transport"),
                             size_t(sh_count(order)), "transport"));
  return t;
}

void report(const Options& o, double fraction) {
  if (o.progress && o.progress(o.progress_user, fraction) != 0)
    fail(PRT_ERROR_CANCELLED, "the bake was cancelled by its progress callback");
}

// A test hook (set_hit_budget_for_tests); atomic, so a test may set it while other contexts bake.
std::atomic<size_t> g_hit_budget{kMaxStoredHitBytes};
size_t hit_budget() { return g_hit_budget.load(std::memory_order_relaxed); }

// Samples of one chunk of vertices, packed per vertex: only non-zero weights, padded with
// zero weights to a multiple of 8, in segments of `stride`.
struct Hit {
  uint32_t triangle;  // global triangle index (prt_scene::triangles)
  float u, v;         // Embree's barycentrics: P = (1-u-v) P0 + u P1 + v P2
  float w;            // the cosine at the vertex the ray left
};

struct Chunk {
  size_t first = 0, count = 0;
  int stride = 0;
  std::vector<float> x, y, z, w;
  std::vector<int> used;
  std::vector<std::vector<Hit>> hits;  // per vertex, interreflection only
};

// The first hits of a chunk's occluded rays in CSR form: vertex i has hits
// [offsets[i], offsets[i+1]).
struct ChunkHits {
  std::vector<uint32_t> offsets, triangle;
  std::vector<float> u, v, w;
  size_t bytes() const { return 4 * (offsets.size() + triangle.size() + u.size() + v.size() + w.size()); }
};

ChunkHits flatten(const Chunk& c) {
  ChunkHits h;
  h.offsets.push_back(0);
  for (const auto& list : c.hits) {
    for (const Hit& x : list) {
      h.triangle.push_back(x.triangle);
      h.u.push_back(x.u);
      h.v.push_back(x.v);
      h.w.push_back(x.w);
    }
    h.offsets.push_back(uint32_t(h.triangle.size()));
  }
  return h;
}

// Casts the visibility rays of vertices [begin, end) of the chunk and packs their weights.
void trace_vertices(const prt_scene& s, const Options& o, Chunk& c, size_t begin, size_t end) {
  const uint32_t n = o.samples;
  std::vector<float> sx(n), sy(n), sz(n);
  std::vector<RTCRay> rays;
  std::vector<RTCRayHit> hits;
  std::vector<uint32_t> ray_sample;
  rays.reserve(n);
  ray_sample.reserve(n);
  RTCIntersectContext ictx;
  rtcInitIntersectContext(&ictx);
  ictx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  const bool trace = o.type != PRT_TRANSPORT_UNSHADOWED;
  const bool occluded_part = trace && o.estimator == PRT_ESTIMATOR_CONTROL_VARIATE;
  for (size_t i = begin; i < end; ++i) {
    const size_t v = c.first + i;
    sample_directions(o.sampler, n, o.seed, v, sx.data(), sy.data(), sz.data());
    const float* p = &s.positions[3 * v];
    const float* nn = &s.normals[3 * v];
    rays.clear();
    ray_sample.clear();
    const size_t base = i * size_t(c.stride);
    int used = 0;
    for (uint32_t k = 0; k < n; ++k) {
      const float cosine = nn[0] * sx[k] + nn[1] * sy[k] + nn[2] * sz[k];
      if (!(cosine > 0.0f)) continue;  // rays only where the cosine is positive
      if (!trace) {
        c.x[base + used] = sx[k], c.y[base + used] = sy[k], c.z[base + used] = sz[k];
        c.w[base + used] = cosine;
        ++used;
        continue;
      }
      RTCRay r{};
      r.org_x = float(p[0] + o.offset * nn[0]);
      r.org_y = float(p[1] + o.offset * nn[1]);
      r.org_z = float(p[2] + o.offset * nn[2]);
      r.dir_x = sx[k], r.dir_y = sy[k], r.dir_z = sz[k];
      r.tnear = 0.0f;
      r.tfar = std::numeric_limits<float>::infinity();
      r.mask = 0xffffffffu;
      r.flags = 0;
      rays.push_back(r);
      ray_sample.push_back(k);
    }
    if (trace && !rays.empty() && o.bounces > 0) {
      // Closest hits: occlusion for the direct term, and where the next bounce gathers from.
      hits.resize(rays.size());
      for (size_t r = 0; r < rays.size(); ++r) {
        hits[r].ray = rays[r];
        hits[r].hit.geomID = RTC_INVALID_GEOMETRY_ID;
        hits[r].hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect1M(s.rtc, &ictx, hits.data(), unsigned(hits.size()), sizeof(RTCRayHit));
      auto& list = c.hits[i];
      list.clear();
      for (size_t r = 0; r < hits.size(); ++r) {
        const bool blocked = hits[r].hit.geomID != RTC_INVALID_GEOMETRY_ID;
        const uint32_t k = ray_sample[r];
        const float cosine = nn[0] * sx[k] + nn[1] * sy[k] + nn[2] * sz[k];
        if (blocked)
          list.push_back({uint32_t(s.mesh_first_triangle[hits[r].hit.geomID] + hits[r].hit.primID),
                          hits[r].hit.u, hits[r].hit.v, cosine});
        if (blocked != occluded_part) continue;
        c.x[base + used] = sx[k], c.y[base + used] = sy[k], c.z[base + used] = sz[k];
        c.w[base + used] = cosine;
        ++used;
      }
    } else if (trace && !rays.empty()) {
      rtcOccluded1M(s.rtc, &ictx, rays.data(), unsigned(rays.size()), sizeof(RTCRay));
      for (size_t r = 0; r < rays.size(); ++r) {
        const bool blocked = rays[r].tfar < 0.0f;  // Embree sets tfar = -inf on a hit
        if (blocked != occluded_part) continue;
        const uint32_t k = ray_sample[r];
        c.x[base + used] = sx[k], c.y[base + used] = sy[k], c.z[base + used] = sz[k];
        c.w[base + used] = nn[0] * sx[k] + nn[1] * sy[k] + nn[2] * sz[k];
        ++used;
      }
    }
    for (int k = used; k < ((used + 7) & ~7); ++k) c.x[base + k] = 0, c.y[base + k] = 0, c.z[base + k] = 1, c.w[base + k] = 0;
    c.used[i] = used;
  }
}

// S_k(v) = sum over the packed samples of w Y_k(d), on the device, in double.
std::vector<double> device_sums(const cl::Runtime& rt, const Chunk& c, int order, bool dbl) {
  const size_t coeffs = size_t(sh_count(order));
  const size_t total = c.count * size_t(c.stride);
  cl::Mem bx = rt.buffer(CL_MEM_READ_ONLY, total * sizeof(float), c.x.data());
  cl::Mem by = rt.buffer(CL_MEM_READ_ONLY, total * sizeof(float), c.y.data());
  cl::Mem bz = rt.buffer(CL_MEM_READ_ONLY, total * sizeof(float), c.z.data());
  cl::Mem bw = rt.buffer(CL_MEM_READ_ONLY, total * sizeof(float), c.w.data());
  cl::Mem bu = rt.buffer(CL_MEM_READ_ONLY, c.count * sizeof(int), c.used.data());
  const std::vector<double> rec64 = sh_recurrence(order);
  const std::vector<float> rec32(rec64.begin(), rec64.end());
  cl::Mem brec = dbl ? rt.buffer(CL_MEM_READ_ONLY, rec64.size() * sizeof(double), rec64.data())
                     : rt.buffer(CL_MEM_READ_ONLY, rec32.size() * sizeof(float), rec32.data());
  const size_t slots = rt.has_fp64() ? 1 : 2;
  const size_t acc_bytes = rt.has_fp64() ? sizeof(double) : sizeof(float);
  const size_t sum_bytes = checked_mul(c.count, slots * coeffs * acc_bytes, "transport sums");
  cl::Mem sums = rt.buffer(CL_MEM_WRITE_ONLY, sum_bytes);
  cl::Kernel k = rt.kernel(dbl ? "transport_sum_d" : "transport_sum_f", order);
  cl::set_arg(k, 0, bx);
  cl::set_arg(k, 1, by);
  cl::set_arg(k, 2, bz);
  cl::set_arg(k, 3, bw);
  cl::set_arg(k, 4, bu);
  cl::set_arg(k, 5, cl_int(c.stride));
  cl::set_arg(k, 6, cl_int(order));
  cl::set_arg(k, 7, brec);
  cl::set_arg(k, 8, sums);
  rt.run(k, c.count, rt.is_cpu() ? 1 : 0);
  std::vector<double> out(c.count * coeffs);
  if (rt.has_fp64()) {
    rt.read(sums, sum_bytes, out.data());
  } else {
    std::vector<float> host(c.count * 2 * coeffs);
    rt.read(sums, sum_bytes, host.data());
    for (size_t v = 0; v < c.count; ++v)
      for (size_t j = 0; j < coeffs; ++j)
        out[v * coeffs + j] = double(host[v * 2 * coeffs + j]) - double(host[v * 2 * coeffs + coeffs + j]);
  }
  return out;
}

// Traces vertices [first, first + count) on `threads` threads: the ranges are fixed, each
// thread writes only its own vertices' slots, so the result does not depend on the count.
void trace_chunk(const prt_scene& s, const Options& o, Chunk& c, size_t first, size_t count, unsigned threads) {
  c.first = first;
  c.count = count;
  const size_t slots = c.count * size_t(c.stride);
  c.x.resize(slots), c.y.resize(slots), c.z.resize(slots), c.w.resize(slots);
  c.used.assign(c.count, 0);
  c.hits.assign(o.bounces > 0 ? c.count : 0, {});
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(threads);
  const size_t step = (c.count + threads - 1) / threads;
  for (unsigned i = 0; i < threads && i * step < c.count; ++i)
    pool.emplace_back([&, i] {
      try {
        trace_vertices(s, o, c, i * step, std::min(c.count, (i + 1) * step));
      } catch (...) {
        errors[i] = std::current_exception();
      }
    });
  for (auto& th : pool) th.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
  check_embree(*s.ctx, "rtcIntersect1M/rtcOccluded1M");
}

// One bounce's gather for a chunk on the device: sum of w * interpolated T_prev per vertex.
std::vector<double> gather(const cl::Runtime& rt, const ChunkHits& h, const cl::Mem& triangles,
                           const cl::Mem& prev, int row, size_t count) {
  const size_t n = h.triangle.size();
  cl::Mem off = rt.buffer(CL_MEM_READ_ONLY, h.offsets.size() * sizeof(uint32_t), h.offsets.data());
  cl::Mem tri = rt.buffer(CL_MEM_READ_ONLY, n * sizeof(uint32_t), n ? h.triangle.data() : nullptr);
  cl::Mem bu = rt.buffer(CL_MEM_READ_ONLY, n * sizeof(float), n ? h.u.data() : nullptr);
  cl::Mem bv = rt.buffer(CL_MEM_READ_ONLY, n * sizeof(float), n ? h.v.data() : nullptr);
  cl::Mem bw = rt.buffer(CL_MEM_READ_ONLY, n * sizeof(float), n ? h.w.data() : nullptr);
  const size_t acc_bytes = rt.has_fp64() ? sizeof(double) : sizeof(float);
  const size_t out_bytes = checked_mul(count * size_t(row), acc_bytes, "interreflection gather");
  cl::Mem out = rt.buffer(CL_MEM_WRITE_ONLY, out_bytes);
  cl::Kernel k = rt.kernel("interreflect_gather");
  cl::set_arg(k, 0, off);
  cl::set_arg(k, 1, tri);
  cl::set_arg(k, 2, bu);
  cl::set_arg(k, 3, bv);
  cl::set_arg(k, 4, bw);
  cl::set_arg(k, 5, triangles);
  cl::set_arg(k, 6, prev);
  cl::set_arg(k, 7, cl_int(row));
  cl::set_arg(k, 8, out);
  rt.run(k, count, rt.is_cpu() ? 1 : 0);
  std::vector<double> result(count * size_t(row));
  if (rt.has_fp64()) {
    rt.read(out, out_bytes, result.data());
  } else {
    std::vector<float> f(count * size_t(row));
    rt.read(out, out_bytes, f.data());
    std::copy(f.begin(), f.end(), result.begin());
  }
  return result;
}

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
  const Options o = validate(s, d);
  bool grey = true;
  const std::vector<float> albedo = vertex_albedo(s, o.albedo, &grey);
  auto t = new_transport(s, o.order, o.units, grey, o.type);
  for (int c = 0; c < 3; ++c) t->albedo[c] = o.albedo[c];
  const size_t coeffs = size_t(sh_count(o.order));
  auto store = [&](size_t v, const std::vector<double>& g) { store_vertex(*t, albedo, v, g.data()); };

  std::vector<double> y(coeffs), g(coeffs);
  report(o, 0.0);
  if (o.type == PRT_TRANSPORT_UNSHADOWED && !o.mc_unshadowed) {
    for (size_t v = 0; v < t->vertex_count; ++v) {  // no rays where a closed form exists
      closed_form(s, v, o.order, y, g);
      store(v, g);
    }
    report(o, 1.0);
    return t;
  }

  const cl::Runtime& rt = s.ctx->runtime();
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
    const std::vector<double> sums = device_sums(rt, c, o.order, o.dbl);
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
    cl::Mem tri = rt.buffer(CL_MEM_READ_ONLY, s.triangles.size() * sizeof(uint32_t), s.triangles.data());
    std::vector<float> next(prev.size());
    for (int b = 1; b <= o.bounces; ++b) {
      cl::Mem prev_buf = rt.buffer(CL_MEM_READ_ONLY, prev.size() * sizeof(float), prev.data());
      for (size_t ci = 0; ci < chunks; ++ci) {
        const size_t first = ci * per_chunk, count = std::min(per_chunk, t->vertex_count - first);
        ChunkHits traced;
        if (!keep_hits) {
          trace_chunk(s, o, c, first, count, threads);
          traced = flatten(c);
        }
        const ChunkHits& h = keep_hits ? stored[ci] : traced;
        const std::vector<double> gathered = gather(rt, h, tri, prev_buf, int(row), count);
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

std::unique_ptr<prt_transport> apply_albedo(const prt_transport& g, const prt_scene& s, const float albedo[3]) {
  const bool inter = g.type_known && g.type == PRT_TRANSPORT_INTERREFLECTED;
  if (g.units == PRT_UNITS_GEOMETRIC && g.channels != 1 && !g.type_known)
    fail(PRT_ERROR_INVALID_ARGUMENT,
         "the transport was read from a version 1 .prtt, which records neither its type nor the albedo it "
         "was baked with: a 3-channel geometric transport is interreflected, and the albedo given cannot be "
         "checked against the bake's (bake it again, or write it with this prt, version 2)");
  if (g.units != PRT_UNITS_GEOMETRIC || (g.channels != 1 && !inter))
    fail(PRT_ERROR_INVALID_ARGUMENT, "the transport is not geometric (PRT_UNITS_GEOMETRIC)");
  if (g.vertex_count != s.vertex_count())
    fail(PRT_ERROR_INVALID_ARGUMENT, "the transport has " + std::to_string(g.vertex_count) +
                                         " vertices but the scene " + std::to_string(s.vertex_count()));
  float fallback[3] = {1, 1, 1};
  if (albedo && (albedo[0] != 0 || albedo[1] != 0 || albedo[2] != 0))
    for (int c = 0; c < 3; ++c) {
      if (!(albedo[c] >= 0.0f && albedo[c] <= 1.0f))
        fail(PRT_ERROR_INVALID_ARGUMENT, "albedo[" + std::to_string(c) + "] " + std::to_string(albedo[c]) + " is outside [0, 1]");
      fallback[c] = albedo[c];
    }
  bool uses_fallback = false;  // some vertex has no albedo of its own
  for (size_t v = 0; v < s.vertex_count(); ++v) uses_fallback = uses_fallback || !s.has_albedo[v];
  if (inter && uses_fallback && (fallback[0] != g.albedo[0] || fallback[1] != g.albedo[1] || fallback[2] != g.albedo[2])) {
    const auto rgb = [](const float* c) {
      char b[96];
      std::snprintf(b, sizeof b, "(%.9g, %.9g, %.9g)", double(c[0]), double(c[1]), double(c[2]));
      return std::string(b);
    };
    fail(PRT_ERROR_INVALID_ARGUMENT, "the interreflected transport was baked with albedo " + rgb(g.albedo) +
                                         " but apply_albedo was given " + rgb(fallback) +
                                         ": its bounces saw the bake's albedo, so pass that one");
  }
  bool grey = true;
  const std::vector<float> a = vertex_albedo(s, fallback, &grey);
  if (inter && g.channels != (grey ? 1 : 3))
    fail(PRT_ERROR_INVALID_ARGUMENT, "an interreflected transport takes the albedo it was baked with (" +
                                         std::to_string(g.channels) + " channels)");
  auto t = new_transport(s, g.order, PRT_UNITS_RADIANCE, grey, g.type);
  std::copy(g.albedo, g.albedo + 3, t->albedo);
  t->type_known = g.type_known;
  const size_t coeffs = size_t(sh_count(g.order));
  for (size_t v = 0; v < g.vertex_count; ++v)
    for (int c = 0; c < t->channels; ++c) {
      const double scale = a[3 * v + size_t(c)] / kPi;
      const float* in = &g.data[(v * size_t(g.channels) + size_t(g.channels == 1 ? 0 : c)) * coeffs];
      float* out = &t->data[(v * size_t(t->channels) + size_t(c)) * coeffs];
      for (size_t k = 0; k < coeffs; ++k) out[k] = float(scale * in[k]);
    }
  return t;
}

void set_hit_budget_for_tests(size_t bytes) {
  g_hit_budget.store(bytes ? bytes : kMaxStoredHitBytes, std::memory_order_relaxed);
}

}  // namespace prt
