#include "bake/options.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "bake/sampler.hpp"
#include "compute/engine.hpp"
#include "context/context.hpp"
#include "core/error.hpp"
#include "scene/scene.hpp"

namespace prt {

namespace {

// Measured on bunny_5k (bench_bake): below ~1e-8 x diagonal rays hit their own surface (93%
// occluded at 1e-9); 1e-7 .. 1e-5 agree to 5e-5; by 1e-3 real occluders are skipped.
constexpr float kDefaultRayOffset = 1e-5f;
// The sampler with the lowest error per second (bench/results/adaptive.md).
constexpr prt_sampler kDefaultSampler = PRT_SAMPLER_COSINE;
constexpr uint32_t kDefaultSamples = 1024;
constexpr int kMaxBounces = 64;               // and the most PRT_BOUNCES_AUTO does
constexpr uint32_t kDefaultCap = 65536;       // samples per vertex with target_error
constexpr uint32_t kDefaultMinSamples = 64;   // the pilot
constexpr uint32_t kMaxSamples = uint32_t(1) << 26;

// Ray origins are p + offset n rounded to float: when the offset is under half the float spacing
// of the coordinates the origin stays on the surface and rays hit it. Measured
// (tests/test_extremes.cpp, an occluder over a ground translated by 10^(k/4)): right while the
// offset is >= 0.65 of the spacing of the largest |coordinate|, every occluded ground vertex wrong
// (G00 off by up to 0.93 of 0.89) at 0.33; a convex sphere's exact vertices (eps = offset/2 over float-rounded
// neighbours) start to fail later, at ~0.002. The warning, under 2 spacings, leaves a factor 3 to spare.
constexpr double kMinOffsetSpacings = 2;
// Embree's ray-triangle tests are in float: the same occluded scene scaled by 10^k bakes bit for
// bit as at scale 1 for |k| <= 13 (diagonal 4e-13 .. 4e13) and wrong at |k| = 14 (products of
// edges under- or overflow). The warning leaves a factor 40 to spare.
constexpr double kMinDiagonal = 1e-12, kMaxDiagonal = 1e12;

}  // namespace

std::string ray_offset_warning(const prt_scene& s, double offset, double fraction) {
  const double diag = s.diagonal();
  if (std::isfinite(diag) && (diag < kMinDiagonal || diag > kMaxDiagonal)) {
    char b[256];
    std::snprintf(b, sizeof b,
                  "prt_bake: the scene's bounding-box diagonal %.3g is outside [%.0e, %.0e], where the float "
                  "ray-triangle tests are measured right: visibility may be wrong. Rescale the scene",
                  diag, kMinDiagonal, kMaxDiagonal);
    return b;
  }
  float big = 0;
  for (int i = 0; i < 3; ++i) big = std::max({big, std::abs(s.bbox_min[i]), std::abs(s.bbox_max[i])});
  if (!std::isfinite(big)) return {};
  const double spacing = double(std::nextafter(big, INFINITY)) - double(big);
  if (offset >= kMinOffsetSpacings * spacing) return {};
  auto g = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return std::string(b);
  };
  return "prt_bake: the scene's largest |coordinate| " + g(big) + " has a float spacing of " + g(spacing) +
         "; the ray offset " + g(offset) + " (ray_offset " + g(fraction) + " x the bounding-box diagonal " +
         g(s.diagonal()) + ") is under " + g(kMinOffsetSpacings) +
         " of them: rays may hit their own surface (false self-shadowing) and exact vertices go unfound. Move the "
         "scene near the origin or raise ray_offset";
}

// The smallest pilot that does not warn: an occluder covering an eighth of the hemisphere is
// missed by all 16 cosine directions with probability (7/8)^16 = 12% per vertex at worst.
constexpr uint32_t kMinSafePilot = 16;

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
  o.auto_bounces = d.bounces == PRT_BOUNCES_AUTO;
  if (o.auto_bounces && !(d.type == PRT_TRANSPORT_INTERREFLECTED && d.target_error > 0))
    bad("bounces PRT_BOUNCES_AUTO needs type interreflected and a target_error (the error that chooses them)");
  if (!o.auto_bounces && (d.bounces < 0 || d.bounces > kMaxBounces))
    bad("bounces " + std::to_string(d.bounces) + " is outside [0, " + std::to_string(kMaxBounces) +
        "] (or PRT_BOUNCES_AUTO, -1)");
  o.bounces = d.type == PRT_TRANSPORT_INTERREFLECTED ? (o.auto_bounces ? kMaxBounces : d.bounces) : 0;
  if (d.samples > kMaxSamples)
    bad("samples " + std::to_string(d.samples) + " exceeds " + std::to_string(kMaxSamples));
  if (d.sampler < PRT_SAMPLER_DEFAULT || d.sampler > PRT_SAMPLER_COSINE)
    bad("sampler " + std::to_string(int(d.sampler)) + " is not a prt_sampler");
  o.sampler = d.sampler == PRT_SAMPLER_DEFAULT ? kDefaultSampler : d.sampler;
  if (!(d.target_error >= 0) || !std::isfinite(d.target_error) || d.target_error >= 1)
    bad("target_error " + std::to_string(d.target_error) + " must be 0 (none) or in (0, 1)");
  o.target_error = d.target_error;
  const bool adaptive = d.target_error > 0;
  if (adaptive && d.type == PRT_TRANSPORT_UNSHADOWED && !d.monte_carlo_unshadowed)
    bad("target_error applies to shadowed and interreflected bakes (the unshadowed closed form is exact)");
  if (!adaptive && d.min_samples) bad("min_samples applies with target_error only");
  o.samples = effective_samples(o.sampler, d.samples ? d.samples : adaptive ? kDefaultCap : kDefaultSamples);
  if (o.samples == 0) bad("samples " + std::to_string(d.samples) + " gives no stratified cell");
  if (d.min_samples > kMaxSamples) bad("min_samples " + std::to_string(d.min_samples) + " exceeds " + std::to_string(kMaxSamples));
  o.min_samples = effective_samples(o.sampler, d.min_samples ? d.min_samples : kDefaultMinSamples);
  if (o.min_samples == 0) bad("min_samples " + std::to_string(d.min_samples) + " gives no stratified cell");
  if (adaptive && o.min_samples > o.samples)
    bad("min_samples " + std::to_string(d.min_samples) + " exceeds samples (the cap) " + std::to_string(o.samples));
  const size_t verts = s.vertex_count();
  if (d.first_vertex > verts || (d.first_vertex == verts && verts > 0))
    bad("first_vertex " + std::to_string(d.first_vertex) + " is past the scene's " + std::to_string(verts) + " vertices");
  o.first_vertex = d.first_vertex;
  o.vertex_count = d.vertex_count ? d.vertex_count : verts - d.first_vertex;
  if (o.vertex_count > verts - d.first_vertex)
    bad("vertex_count " + std::to_string(d.vertex_count) + " from first_vertex " + std::to_string(d.first_vertex) +
        " is past the scene's " + std::to_string(verts) + " vertices");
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
  // Any int may come from C, and prt_denoise's range is 0 .. 1: read as an int, never loaded as
  // the enum before it is checked (UBSan's -fsanitize=enum).
  int denoise = 0;
  std::memcpy(&denoise, &d.denoise, sizeof denoise);
  if (denoise != PRT_DENOISE_OFF && denoise != PRT_DENOISE_AUTO)
    bad("denoise " + std::to_string(denoise) + " is not a prt_denoise");
  o.denoise = denoise == PRT_DENOISE_AUTO && !o.closed_form_only();  // the closed form has no noise
  if (o.denoise && o.type == PRT_TRANSPORT_INTERREFLECTED)
    fail(PRT_ERROR_UNSUPPORTED, "prt_bake_desc.denoise: PRT_DENOISE_AUTO filters shadowed bakes (and unshadowed "
                                "with monte_carlo_unshadowed); interreflection is not done yet (its bounces gather "
                                "the other vertices' noise, so halves of the replicates are not independent)");
  if (o.denoise && (o.sampler == PRT_SAMPLER_STRATIFIED || o.sampler == PRT_SAMPLER_FIBONACCI))
    bad("denoise: PRT_DENOISE_AUTO needs a sampler with independent replicates (hemisphere, cosine or random): "
        "the batches of the " + std::string(o.sampler == PRT_SAMPLER_STRATIFIED ? "stratified" : "fibonacci") +
        " sampler are not independent, so their halves cannot cross-validate the filter");
  o.progress = d.progress;
  o.progress_user = d.progress_user;
  // A pilot of a few directions can miss every occluder of a vertex: its variance, and so the
  // estimated error that stops the bake, is then 0 (docs/reliability.md section 8).
  if (adaptive && o.min_samples < kMinSafePilot)
    s.ctx->warnings.emplace_back("prt_bake: a pilot of " + std::to_string(o.min_samples) +
                              " directions per vertex (min_samples) can miss every occluder of a vertex, whose "
                              "estimated error is then 0 and stops the bake early; use " +
                              std::to_string(kMinSafePilot) + " or more (default " +
                              std::to_string(kDefaultMinSamples) + ")",
                              PRT_WARNING_PILOT);
  if (o.type != PRT_TRANSPORT_UNSHADOWED) {  // the rays that need the offset
    const std::string w = ray_offset_warning(s, o.offset, d.ray_offset > 0 ? d.ray_offset : kDefaultRayOffset);
    if (!w.empty()) s.ctx->warnings.push_back({w, PRT_WARNING_RAY_OFFSET});
  }
  return o;
}

}  // namespace prt
