// The samples of one chunk of vertices: directions from the sampler, rays cast through
// lib/trace where visibility matters, and the samples with a non-zero weight packed per vertex
// for compute::Engine::transport_sums; for interreflection, each vertex's first hits.
#pragma once

#include <cstdint>
#include <vector>

#include "bake/options.hpp"
#include "compute/engine.hpp"

namespace prt {

struct FirstHit {
  uint32_t triangle;  // global triangle index (prt_scene::triangles)
  float u, v;         // barycentrics: P = (1-u-v) P0 + u P1 + v P2
  float w;            // the cosine at the vertex the ray left
};

// Samples packed per vertex: only non-zero weights, padded with zero weights to a multiple of
// 8, in segments of `stride`.
struct Chunk {
  size_t first = 0, count = 0;
  int stride = 0;
  std::vector<float> x, y, z, w;
  std::vector<int> used;
  std::vector<std::vector<FirstHit>> hits;  // per vertex, interreflection only

  compute::TransportInput input() const {
    return {x.data(), y.data(), z.data(), w.data(), used.data(), count, stride};
  }
};

// The first hits of a chunk's occluded rays in CSR form: vertex i has hits
// [offsets[i], offsets[i+1]).
struct ChunkHits {
  std::vector<uint32_t> offsets, triangle;
  std::vector<float> u, v, w;
  size_t bytes() const { return 4 * (offsets.size() + triangle.size() + u.size() + v.size() + w.size()); }
  compute::GatherInput input() const {
    return {offsets.data(), triangle.data(), u.data(), v.data(), w.data(), offsets.size() - 1};
  }
};

ChunkHits flatten(const Chunk& c);

// Samples vertices [first, first + count) on `threads` threads: the ranges are fixed, each
// thread writes only its own vertices' slots, so the result does not depend on the count.
void trace_chunk(const prt_scene& s, const BakeOptions& o, Chunk& c, size_t first, size_t count, unsigned threads);

}  // namespace prt
