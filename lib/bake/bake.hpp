// Per-vertex transport (conventions section 3): the closed form where one exists, Monte Carlo
// where not, with visibility rays from lib/trace and the sums on the context's compute engine
// (lib/compute). Files: options.cpp (validation), samples.cpp (samples and rays of a chunk),
// albedo.cpp (each vertex's albedo, apply_albedo), baker.cpp (one bake's state),
// open_hemisphere.cpp (the vertices that need no rays), bake.cpp (orchestration), texels.cpp
// and atlas.cpp (per texel: the atlas, its points baked as vertices, the image). The transport
// itself is lib/transport's.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "prt.h"
#include "transport/transport.hpp"

// prt_bake_shard_*: what the C API holds; the state is lib/bake/bake.cpp's.
struct prt_bake_shard {
  virtual ~prt_bake_shard() = default;
  prt_context* ctx = nullptr;  // the scene's: where the calls' messages go
};

namespace prt {

std::unique_ptr<prt_transport> bake(prt_scene& scene, const prt_bake_desc& desc);

// A sharded bake (prt.h, prt_bake_shard_create): the direct part of desc's vertex range, and
// for interreflection its bounces one at a time, each from every vertex's previous bounce.
std::unique_ptr<prt_bake_shard> shard_create(prt_scene& scene, const prt_bake_desc& desc);
// T_(b-1) of the shard's range (rho/pi applied): vertex_count x shard_row_floats floats.
const std::vector<float>& shard_source(const prt_bake_shard& shard);
// Floats per vertex of the bounce rows: (1 or 3 channels) x (order+1)^2.
size_t shard_row_floats(const prt_bake_shard& shard);
void shard_bounce(prt_bake_shard& shard, const float* prev, size_t floats);
// The range's transport, once every bounce is done; a second call fails.
std::unique_ptr<prt_transport> shard_finish(prt_bake_shard& shard);

// T = rho/pi * G for a geometric transport (prt_transport_apply_albedo): any albedo for an
// unshadowed or shadowed one, the bake's for an interreflected one (checked where some vertex
// has no albedo of its own); a 3-channel G of unknown type (version-1 file) is refused.
std::unique_ptr<prt_transport> apply_albedo(const prt_transport& geometric, const prt_scene& scene,
                                            const float albedo[3]);

// Peak host bytes of the per-chunk sample buffers (for docs and tests): chunks hold at most
// this many samples.
constexpr size_t kMaxChunkSamples = size_t(1) << 22;
// And at most this many vertices: at a few samples per vertex (a texel bake's atlas) a chunk of
// 64 k vertices made its buffers (the rows' sums: 4 rows x (order+1)^2 doubles a vertex) fresh
// pages every time, costing more than its rays (bench/results/texels.md); the rows do not
// depend on the chunks.
constexpr size_t kMaxChunkVertices = 4096;

// Interreflection keeps every first hit (16 bytes) across bounces while they fit in this
// budget, and re-traces each chunk per bounce (deterministically: the same seeds give the same
// hits) when they do not.
constexpr size_t kMaxStoredHitBytes = size_t(1) << 30;

// Tests force the re-trace path with a small budget; 0 restores the default.
void set_hit_budget_for_tests(size_t bytes);
// Whether a whole interreflected bake with target_error gives the direct term and the bounces
// separate budgets (the default, true); false: the single set of closest-hit samples of 0.3.0
// (a test hook, for the comparison of the two).
void set_split_budgets_for_tests(bool on);
// A target-error bake's passes add samples to each vertex's earlier ones (docs/accuracy.md),
// keeping 8 bytes per replicate and coefficient, and one, per vertex, while these fit this
// budget; a larger bake (millions of texels at a high order) redraws each pass, as before.
constexpr size_t kMaxPassSumBytes = size_t(1) << 30;
// A test and bench hook: true makes a target-error bake's passes redraw (the bake before passes
// added samples); false restores the default.
void set_passes_redraw_for_tests(bool on);

}  // namespace prt
