#include "bake/samples.hpp"

#include <algorithm>
#include <exception>
#include <thread>

#include "bake/sampler.hpp"
#include "core/context.hpp"
#include "scene/scene.hpp"
#include "trace/trace.hpp"

namespace prt {

namespace {

// Samples the vertices [begin, end) of the chunk and packs their weights.
void sample_vertices(const prt_scene& s, const BakeOptions& o, Chunk& c, size_t begin, size_t end) {
  const uint32_t n = o.samples;
  std::vector<float> sx(n), sy(n), sz(n);
  std::vector<uint32_t> ray_sample;
  std::vector<uint8_t> blocked;
  std::vector<trace::Hit> hits;
  ray_sample.reserve(n);
  trace::Stream stream;
  const bool trace = o.type != PRT_TRANSPORT_UNSHADOWED;
  const bool occluded_part = trace && o.estimator == PRT_ESTIMATOR_CONTROL_VARIATE;
  for (size_t i = begin; i < end; ++i) {
    const size_t v = c.first + i;
    sample_directions(o.sampler, n, o.seed, v, sx.data(), sy.data(), sz.data());
    const float* nn = &s.normals[3 * v];
    ray_sample.clear();
    const size_t base = i * size_t(c.stride);
    int used = 0;
    auto pack = [&](uint32_t k, float cosine) {
      c.x[base + used] = sx[k], c.y[base + used] = sy[k], c.z[base + used] = sz[k];
      c.w[base + used] = cosine;
      ++used;
    };
    for (uint32_t k = 0; k < n; ++k) {
      const float cosine = nn[0] * sx[k] + nn[1] * sy[k] + nn[2] * sz[k];
      if (!(cosine > 0.0f)) continue;  // rays only where the cosine is positive
      if (trace) ray_sample.push_back(k);
      else pack(k, cosine);
    }
    const trace::Origin origin{&s.positions[3 * v], nn, o.offset};
    const size_t rays = ray_sample.size();
    if (trace && rays > 0 && o.bounces > 0) {
      // Closest hits: occlusion for the direct term, and where the next bounce gathers from.
      hits.resize(rays);
      s.bvh->closest(origin, sx.data(), sy.data(), sz.data(), ray_sample.data(), rays, stream, hits.data());
      auto& list = c.hits[i];
      list.clear();
      for (size_t r = 0; r < rays; ++r) {
        const bool hit = hits[r].triangle != trace::kMissed;
        const uint32_t k = ray_sample[r];
        const float cosine = nn[0] * sx[k] + nn[1] * sy[k] + nn[2] * sz[k];
        if (hit) list.push_back({hits[r].triangle, hits[r].u, hits[r].v, cosine});
        if (hit == occluded_part) pack(k, cosine);
      }
    } else if (trace && rays > 0) {
      blocked.resize(rays);
      s.bvh->occluded(origin, sx.data(), sy.data(), sz.data(), ray_sample.data(), rays, stream, blocked.data());
      for (size_t r = 0; r < rays; ++r) {
        if ((blocked[r] != 0) != occluded_part) continue;
        const uint32_t k = ray_sample[r];
        pack(k, nn[0] * sx[k] + nn[1] * sy[k] + nn[2] * sz[k]);
      }
    }
    for (int k = used; k < ((used + 7) & ~7); ++k) c.x[base + k] = 0, c.y[base + k] = 0, c.z[base + k] = 1, c.w[base + k] = 0;
    c.used[i] = used;
  }
}

}  // namespace

ChunkHits flatten(const Chunk& c) {
  ChunkHits h;
  h.offsets.push_back(0);
  for (const auto& list : c.hits) {
    for (const FirstHit& x : list) {
      h.triangle.push_back(x.triangle);
      h.u.push_back(x.u);
      h.v.push_back(x.v);
      h.w.push_back(x.w);
    }
    h.offsets.push_back(uint32_t(h.triangle.size()));
  }
  return h;
}

void trace_chunk(const prt_scene& s, const BakeOptions& o, Chunk& c, size_t first, size_t count, unsigned threads) {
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
        sample_vertices(s, o, c, i * step, std::min(c.count, (i + 1) * step));
      } catch (...) {
        errors[i] = std::current_exception();
      }
    });
  for (auto& th : pool) th.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
  s.ctx->tracer->check("rtcIntersect1M/rtcOccluded1M");
}

}  // namespace prt
