// The samples of one chunk of vertices: directions from the sampler, rays cast through
// lib/trace where visibility matters, and the samples with a non-zero weight packed per row
// for compute::Engine::transport_sums; for interreflection, each vertex's first hits.
//
// Rows: a hemisphere sampler's vertex has kReplicates rows, one per randomisation (the error
// estimate is their spread); a sphere sampler's vertex has one row (the estimate, summed as in
// prt 0.2, so its bytes are kept) plus kReplicates batch rows (sample k in batch k mod R) for
// its error estimate.
#pragma once

#include <cstdint>
#include <vector>

#include "bake/options.hpp"
#include "compute/engine.hpp"

namespace prt {

// A sample's first hit, stored as the gather reads it (16 bytes): the global triangle index
// (prt_scene::triangles), barycentrics (P = (1-u-v) P0 + u P1 + v P2) and the sample's weight
// (the cosine at the vertex; 1 for COSINE).
using FirstHit = compute::GatherHit;

// One vertex's first hits, row by row: row r holds hits [row_end[r-1], row_end[r]).
struct VertexHits {
  std::vector<FirstHit> hits;
  std::vector<uint32_t> row_end;
  size_t bytes() const { return sizeof(FirstHit) * hits.size() + 4 * row_end.size() + sizeof *this; }
};

// Samples packed per row, back to back: only the samples the estimator sums, each row padded
// with zero weights to a multiple of 8 (row r holds slots [offsets[r], offsets[r+1])).
struct Packed {
  std::vector<float> x, y, z, w;
  std::vector<int> used;            // per row
  std::vector<uint32_t> offsets{0};  // rows + 1
  void clear();
  // Appends a row of n samples (padded), one sample at a time through add().
  void add(float dx, float dy, float dz, float dw) { x.push_back(dx), y.push_back(dy), z.push_back(dz), w.push_back(dw); }
  void end_row();
  void append(const Packed& p);  // p's rows after this one's
  compute::TransportInput input() const {
    return {x.data(), y.data(), z.data(), w.data(), used.data(), offsets.data(), used.size()};
  }
};

// A chunk: vertices that draw the same number of directions.
struct Chunk {
  std::vector<uint32_t> vertex;  // global vertex indices
  uint32_t samples = 0;          // directions per vertex (effective)
  std::vector<uint32_t> counts;  // per vertex when they differ (then samples is their largest)
  uint32_t pass = 0;             // the sampler's stream (a target-error bake's pass)
  Packed main;                   // rows_per_vertex(o) rows per vertex
  Packed batches;                // sphere samplers: kReplicates batch rows per vertex
  std::vector<VertexHits> hits;  // per vertex, interreflection only
  std::vector<uint32_t> rays;    // per vertex: rays cast
  // Each thread's part of main and batches, kept from chunk to chunk for their capacity (at a
  // few samples per vertex, growing them afresh for every chunk cost more than the rays).
  std::vector<Packed> part_main, part_batches;
};

// The rows of `main` per vertex.
int rows_per_vertex(const BakeOptions& o);
// The weight that turns a row sum into the row's estimate for a vertex of n directions
// (the sum over the row's samples of w Y_k): the solid angle per sample over the density.
double row_scale(const BakeOptions& o, uint32_t n);

// The first hits of a chunk's rows in CSR form: row i has hits [offsets[i], offsets[i+1]).
struct ChunkHits {
  std::vector<uint32_t> offsets{0};
  std::vector<FirstHit> hits;
  size_t bytes() const { return 4 * offsets.size() + sizeof(FirstHit) * hits.size(); }
  size_t rows() const { return offsets.size() - 1; }
  compute::GatherInput input() const { return {offsets.data(), hits.data(), rows()}; }
  // Appends a vertex's rows after the ones already there.
  void append(const VertexHits& vh);
};

ChunkHits flatten(const std::vector<const VertexHits*>& vertices);

// The largest chunk (vertices) for n directions per vertex, within kMaxChunkSamples.
size_t chunk_capacity(const BakeOptions& o, uint32_t n);
// The slots of `main` and `batches` a vertex of n directions takes (chunk_capacity's measure).
size_t chunk_slots(const BakeOptions& o, uint32_t n);

// Samples the chunk's vertices (c.vertex, c.samples set) on `threads` threads: the ranges are
// fixed, each thread writes only its own vertices' slots, so the result does not depend on the
// count.
void trace_chunk(const prt_scene& s, const BakeOptions& o, Chunk& c, unsigned threads);

}  // namespace prt
