#include "bake/samples.hpp"

#include <algorithm>
#include <exception>
#include <thread>

#include "bake/bake.hpp"
#include "bake/sampler.hpp"
#include "context/context.hpp"
#include "core/error.hpp"
#include "core/math.hpp"
#include "scene/scene.hpp"
#include "trace/trace.hpp"

namespace prt {

namespace {

int round8(uint32_t n) { return int((n + 7) & ~7u); }


struct Scratch {
  std::vector<float> sx, sy, sz, cosine;
  std::vector<uint32_t> ray_sample;
  std::vector<uint8_t> blocked;
  std::vector<trace::Hit> hits;
  std::vector<Packed> batch;
  trace::Stream stream;
};

// Casts `rays` rays from vertex v, toward the samples `which` lists (NULL: samples 0 ..
// rays): blocked[r] (and, for interreflection, hits[r]) per ray.
void cast(const prt_scene& s, const BakeOptions& o, size_t v, Scratch& w, const uint32_t* which, size_t rays,
          bool closest) {
  const trace::Origin origin{&s.positions[3 * v], &s.normals[3 * v], o.offset};
  w.blocked.resize(rays);
  if (rays == 0) return;
  if (closest) {
    w.hits.resize(rays);
    s.bvh->closest(origin, w.sx.data(), w.sy.data(), w.sz.data(), which, rays, w.stream, w.hits.data());
    for (size_t r = 0; r < rays; ++r) w.blocked[r] = w.hits[r].triangle != trace::kMissed;
  } else {
    s.bvh->occluded(origin, w.sx.data(), w.sy.data(), w.sz.data(), which, rays, w.stream, w.blocked.data());
  }
}

// Samples vertices [begin, end) of the chunk and packs their weights into `main` and
// `batches` (this thread's part of the chunk's).
void sample_vertices(const prt_scene& s, const BakeOptions& o, Chunk& c, size_t begin, size_t end, Packed& main,
                     Packed& batches) {
  Scratch w;
  const uint32_t most = c.samples;
  w.sx.resize(most), w.sy.resize(most), w.sz.resize(most), w.cosine.resize(most);
  w.ray_sample.reserve(most);
  const bool trace = o.type != PRT_TRANSPORT_UNSHADOWED;
  const bool occluded_part = trace && o.estimator == PRT_ESTIMATOR_CONTROL_VARIATE;
  const bool closest = trace && o.bounces > 0;
  const bool hemi = hemisphere_sampler(o.sampler);
  const int rows = rows_per_vertex(o);
  for (size_t i = begin; i < end; ++i) {
    const size_t v = c.vertex[i];
    const uint32_t n = c.counts.empty() ? c.samples : c.counts[i];
    const float* nn = &s.normals[3 * v];
    w.ray_sample.clear();
    // The samples that count (weight > 0), and which of them are rays: over the hemisphere,
    // every direction.
    size_t rays = 0;
    if (hemi) {
      hemisphere_directions(o.sampler, n, o.seed, v, nn, w.sx.data(), w.sy.data(), w.sz.data(), w.cosine.data(), c.pass);
      rays = trace ? n : 0;
    } else {
      sample_directions(o.sampler, n, o.seed, v, w.sx.data(), w.sy.data(), w.sz.data(), c.pass);
      for (uint32_t k = 0; k < n; ++k) {
        w.cosine[k] = nn[0] * w.sx[k] + nn[1] * w.sy[k] + nn[2] * w.sz[k];
        if (!(w.cosine[k] > 0.0f)) w.cosine[k] = 0.0f;  // rays only where the cosine is positive
        else if (trace) w.ray_sample.push_back(k);
      }
      rays = w.ray_sample.size();
    }
    cast(s, o, v, w, hemi ? nullptr : w.ray_sample.data(), rays, closest);
    c.rays[i] = uint32_t(rays);
    // A sample is packed when it is in the part the estimator sums: the occluded part (control
    // variate), the unoccluded part (plain), or every sample (no rays). Its weight is the
    // cosine, but 1 for the cosine-weighted sampler (its density carries the cosine).
    const bool unit = o.sampler == PRT_SAMPLER_COSINE;
    auto weight = [&](uint32_t k) { return unit ? 1.0f : w.cosine[k]; };
    VertexHits* vh = closest ? &c.hits[i] : nullptr;
    if (vh) vh->hits.clear(), vh->row_end.assign(size_t(rows), 0);
    if (hemi) {
      const uint32_t m = n / kReplicates;
      for (int r = 0; r < rows; ++r) {
        for (uint32_t k = uint32_t(r) * m; k < uint32_t(r + 1) * m; ++k) {
          const bool blocked = trace && w.blocked[k];
          if (vh && blocked) vh->hits.push_back({w.hits[k].triangle, w.hits[k].u, w.hits[k].v, weight(k)});
          if (!trace || blocked == occluded_part) main.add(w.sx[k], w.sy[k], w.sz[k], weight(k));
        }
        main.end_row();
        if (vh) vh->row_end[size_t(r)] = uint32_t(vh->hits.size());
      }
    } else {
      size_t r = 0;  // the next ray
      w.batch.resize(kReplicates);
      for (Packed& b : w.batch) b.clear();
      for (uint32_t k = 0; k < n; ++k) {
        if (!(w.cosine[k] > 0.0f)) continue;
        bool blocked = false;
        if (trace) {
          blocked = w.blocked[r] != 0;
          if (vh && blocked) vh->hits.push_back({w.hits[r].triangle, w.hits[r].u, w.hits[r].v, w.cosine[k]});
          ++r;
        }
        if (trace && blocked != occluded_part) continue;
        main.add(w.sx[k], w.sy[k], w.sz[k], w.cosine[k]);
        w.batch[k % kReplicates].add(w.sx[k], w.sy[k], w.sz[k], w.cosine[k]);
      }
      main.end_row();
      for (Packed& b : w.batch) b.end_row(), batches.append(b);
      if (vh) vh->row_end[0] = uint32_t(vh->hits.size());
    }
  }
}

}  // namespace

void Packed::clear() {
  x.clear(), y.clear(), z.clear(), w.clear(), used.clear();
  offsets.assign(1, 0);
}

void Packed::end_row() {
  const size_t begin = offsets.back(), n = x.size() - begin;
  used.push_back(int(n));
  const size_t padded = begin + ((n + 7) & ~size_t(7));
  x.resize(padded, 0.0f), y.resize(padded, 0.0f), z.resize(padded, 1.0f), w.resize(padded, 0.0f);
  offsets.push_back(uint32_t(padded));
}

void Packed::append(const Packed& p) {
  const uint32_t base = offsets.back();
  x.insert(x.end(), p.x.begin(), p.x.end()), y.insert(y.end(), p.y.begin(), p.y.end());
  z.insert(z.end(), p.z.begin(), p.z.end()), w.insert(w.end(), p.w.begin(), p.w.end());
  used.insert(used.end(), p.used.begin(), p.used.end());
  for (size_t i = 1; i < p.offsets.size(); ++i) offsets.push_back(base + p.offsets[i]);
}

int rows_per_vertex(const BakeOptions& o) { return hemisphere_sampler(o.sampler) ? int(kReplicates) : 1; }

double row_scale(const BakeOptions& o, uint32_t n) {
  switch (o.sampler) {
    case PRT_SAMPLER_COSINE: return kPi / (n / kReplicates);      // density cos/pi; w = 1
    case PRT_SAMPLER_HEMISPHERE: return 2 * kPi / (n / kReplicates);  // density 1/(2 pi); w = cos
    default: return 4 * kPi / n;                                   // density 1/(4 pi); w = cos
  }
}

void ChunkHits::append(const VertexHits& vh) {
  if (hits.size() + vh.hits.size() > UINT32_MAX) fail(PRT_ERROR_OVERFLOW, "interreflection: more than 2^32 stored hits");
  const uint32_t base = uint32_t(hits.size());
  hits.insert(hits.end(), vh.hits.begin(), vh.hits.end());
  for (uint32_t end : vh.row_end) offsets.push_back(base + end);
}

ChunkHits flatten(const std::vector<const VertexHits*>& vertices) {
  ChunkHits h;
  size_t n = 0, rows = 0;
  for (const VertexHits* vh : vertices) n += vh->hits.size(), rows += vh->row_end.size();
  h.hits.reserve(n);
  h.offsets.reserve(rows + 1);
  for (const VertexHits* vh : vertices) h.append(*vh);
  return h;
}

size_t chunk_slots(const BakeOptions& o, uint32_t n) {
  const size_t rows = size_t(rows_per_vertex(o));
  return hemisphere_sampler(o.sampler) ? rows * size_t(round8(n / kReplicates))
                                       : size_t(round8(n)) + kReplicates * size_t(round8((n + kReplicates - 1) / kReplicates));
}

size_t chunk_capacity(const BakeOptions& o, uint32_t n) {
  return std::max<size_t>(1, std::min<size_t>(kMaxChunkVertices, kMaxChunkSamples / chunk_slots(o, n)));
}

void trace_chunk(const prt_scene& s, const BakeOptions& o, Chunk& c, unsigned threads) {
  const size_t count = c.vertex.size();
  c.main.clear();
  c.batches.clear();
  c.hits.assign(o.bounces > 0 ? count : 0, {});
  c.rays.assign(count, 0);
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(threads);
  std::vector<Packed>& main = c.part_main;
  std::vector<Packed>& batches = c.part_batches;
  main.resize(threads), batches.resize(threads);
  for (unsigned i = 0; i < threads; ++i) main[i].clear(), batches[i].clear();
  const size_t step = (count + threads - 1) / threads;
  for (unsigned i = 0; i < threads && i * step < count; ++i)
    pool.emplace_back([&, i] {
      try {
        sample_vertices(s, o, c, i * step, std::min(count, (i + 1) * step), main[i], batches[i]);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    });
  for (auto& th : pool) th.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
  // The threads' parts in vertex order: the same rows whatever the thread count.
  for (unsigned i = 0; i < threads; ++i) c.main.append(main[i]), c.batches.append(batches[i]);
  s.ctx->tracer->check("rtcIntersect1M/rtcOccluded1M");
}

}  // namespace prt
