// Per-vertex transport (conventions section 3): the closed form where one exists, Monte Carlo
// with Embree's visibility rays and the OpenCL transport_sum kernel where not.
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
  prt_transport_type type = PRT_TRANSPORT_UNSHADOWED;  // unknown (read from a file): unshadowed
};

namespace prt {

std::unique_ptr<prt_transport> bake(prt_scene& scene, const prt_bake_desc& desc);

// T = rho/pi * G for a geometric, non-interreflected transport (prt_transport_apply_albedo).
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
