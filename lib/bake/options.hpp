// The options of one bake: prt_bake_desc validated, defaults resolved, the ray offset made
// absolute.
#pragma once

#include <cstdint>
#include <string>

#include "prt.h"

namespace prt {

struct BakeOptions {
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
  double target_error;  // 0 = none; else samples is the cap
  bool auto_bounces;    // PRT_BOUNCES_AUTO: bounces is the most that may be done
  uint32_t min_samples; // the pilot (effective), with target_error
  bool denoise;         // PRT_DENOISE_AUTO (docs/accuracy.md section 7)
  size_t first_vertex, vertex_count;  // the output rows (resolved: vertex_count > 0 unless the scene is empty)

  // Whether the transport is the closed form alone (no rays, no device).
  bool closed_form_only() const { return type == PRT_TRANSPORT_UNSHADOWED && !mc_unshadowed; }
};

// Throws PRT_ERROR_INVALID_ARGUMENT naming the bad field; PRT_ERROR_UNSUPPORTED for double on
// an engine without fp64 (which asks the context for its engine only when rays are needed).
BakeOptions validate_bake(prt_scene& scene, const prt_bake_desc& desc);

// The context warning for a scene whose diagonal is outside [1e-12, 1e12] (float ray tests
// under- or overflow) or whose ray offset is under 2 float spacings of its largest |coordinate|
// (the scene far from the origin for its size); "" when neither.
// `fraction` is prt_bake_desc.ray_offset as used (the default when 0).
std::string ray_offset_warning(const prt_scene& scene, double offset, double fraction);

}  // namespace prt
