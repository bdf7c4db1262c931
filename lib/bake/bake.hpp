// Per-vertex transport (conventions section 3): the closed form where one exists, Monte Carlo
// where not, with visibility rays from lib/trace and the sums on the context's compute engine
// (lib/compute). Files: options.cpp (validation), samples.cpp (samples and rays of a chunk),
// albedo.cpp (albedo, storage, apply_albedo), bake.cpp (orchestration).
#pragma once

#include <memory>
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

namespace prt {

std::unique_ptr<prt_transport> bake(prt_scene& scene, const prt_bake_desc& desc);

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
