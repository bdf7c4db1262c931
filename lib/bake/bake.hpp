// Per-vertex transport (conventions section 3): the closed form where one exists, Monte Carlo
// where not, with visibility rays from lib/trace and the sums on the context's compute engine
// (lib/compute). Files: options.cpp (validation), samples.cpp (samples and rays of a chunk),
// albedo.cpp (albedo, storage, apply_albedo), bake.cpp (orchestration).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "prt.h"

struct prt_transport {
  int order = 0;
  int channels = 1;
  prt_units units = PRT_UNITS_RADIANCE;
  size_t vertex_count = 0;
  std::vector<float> data;  // [vertex][channel][k]
  prt_transport_type type = PRT_TRANSPORT_UNSHADOWED;
  // The albedo the bake gave vertices without their own (prt_bake_desc.albedo, all 0 = 1): what
  // an interreflected G's bounces saw, so what apply_albedo must be given.
  float albedo[3] = {1, 1, 1};
  // false when read from a version-1 .prtt, which records neither type nor albedo.
  bool type_known = true;
  // The standard error of each value of data, same layout; empty when not known (read from a
  // file without an error map).
  std::vector<float> std_error;
  // What the bake did (prt_transport_stats); for a transport read from a file, what the file
  // records (estimated_error -1 when it has no error map).
  prt_bake_stats stats = {sizeof(prt_bake_stats)};
  // A texel bake (lib/bake/texels.cpp): the atlas (vertex_count = width * height rows, row
  // y * width + x), each texel's coverage (1 baked, 0.5 gutter, 0 empty), and how it was made;
  // width 0 for a per-vertex transport.
  uint32_t texel_width = 0, texel_height = 0;
  std::vector<float> coverage;
  int uv_set = 0, gutter = 0;
};

// prt_bake_shard_*: what the C API holds; the state is lib/bake/bake.cpp's.
struct prt_bake_shard {
  virtual ~prt_bake_shard() = default;
  prt_context* ctx = nullptr;  // the scene's: where the calls' messages go
};

namespace prt {

// "unshadowed", "shadowed" or "interreflected": the type as the files and messages name it.
inline const char* transport_type_name(prt_transport_type t) {
  return t == PRT_TRANSPORT_UNSHADOWED ? "unshadowed" : t == PRT_TRANSPORT_SHADOWED ? "shadowed" : "interreflected";
}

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

// Transports of consecutive vertex ranges as one (prt_transport_join), and a transport as bytes
// and back (prt_transport_encode / _decode: the .prtt file after the stats).
std::unique_ptr<prt_transport> join(const prt_transport* const* parts, size_t count);
std::string encode(const prt_transport& t);
std::unique_ptr<prt_transport> decode(const void* bytes, size_t length);

// T = rho/pi * G for a geometric transport (prt_transport_apply_albedo): any albedo for an
// unshadowed or shadowed one, the bake's for an interreflected one (checked where some vertex
// has no albedo of its own); a 3-channel G of unknown type (version-1 file) is refused.
std::unique_ptr<prt_transport> apply_albedo(const prt_transport& geometric, const prt_scene& scene,
                                            const float albedo[3]);

// Peak host bytes of the per-chunk sample buffers (for docs and tests): chunks hold at most
// this many samples.
constexpr size_t kMaxChunkSamples = size_t(1) << 22;

// Interreflection keeps every first hit (16 bytes) across bounces while they fit in this
// budget, and re-traces each chunk per bounce (deterministically: the same seeds give the same
// hits) when they do not.
constexpr size_t kMaxStoredHitBytes = size_t(1) << 30;

// Tests force the re-trace path with a small budget; 0 restores the default.
void set_hit_budget_for_tests(size_t bytes);

}  // namespace prt
