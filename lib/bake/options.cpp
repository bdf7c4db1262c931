#include "bake/options.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "bake/sampler.hpp"
#include "compute/engine.hpp"
#include "core/context.hpp"
#include "core/error.hpp"
#include "scene/scene.hpp"

namespace prt {

namespace {

// Measured on bunny_5k (bench_bake): below ~1e-8 x diagonal rays hit their own surface (93%
// occluded at 1e-9); 1e-7 .. 1e-5 agree to 5e-5; by 1e-3 real occluders are skipped.
constexpr float kDefaultRayOffset = 1e-5f;
constexpr uint32_t kDefaultSamples = 1024;
constexpr uint32_t kMaxSamples = uint32_t(1) << 26;

}  // namespace

BakeOptions validate_bake(prt_scene& s, const prt_bake_desc& d) {
  auto bad = [](const std::string& m) { fail(PRT_ERROR_INVALID_ARGUMENT, "prt_bake_desc." + m); };
  if (!s.committed) fail(PRT_ERROR_INVALID_ARGUMENT, "the scene is not committed (prt_scene_commit)");
  BakeOptions o{};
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
  if (o.dbl && !o.closed_form_only() && !s.ctx->engine().has_fp64())
    fail(PRT_ERROR_UNSUPPORTED, "prt_bake_desc.precision: double needs a device with cl_khr_fp64");
  o.progress = d.progress;
  o.progress_user = d.progress_user;
  return o;
}

}  // namespace prt
