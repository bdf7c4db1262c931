// prt_homework_bake_desc as the bake's Settings (bake.hpp): the descriptor's own checks (its set
// bits, the ranges of its numbers, its enums read as ints), then the same Settings every front
// end makes.
#include <cmath>
#include <cstring>
#include <string>

#include "homework/bake.hpp"
#include "homework/failure.hpp"

namespace prt::homework {

namespace {

// An enum field as an int: a C caller may store any int there, and loading a value outside the
// enumerators' range through the C++ enum type is undefined behaviour.
template <typename E>
int as_int(const E& field) {
  static_assert(sizeof(E) == sizeof(int), "prt.h's enums are int-sized");
  int v;
  std::memcpy(&v, &field, sizeof v);
  return v;
}

template <typename E>
E checked(const E& field, int last, const char* field_name, const char* type) {
  const int v = as_int(field);
  require(v >= 0 && v <= last, std::string("prt_homework_bake_desc.") + field_name + " " + std::to_string(v) +
                                   " is not a " + type);
  return E(v);
}

}  // namespace

void settings_of_desc(const prt_homework_bake_desc& in, Settings& s, Hooks& h) {
  s.spelling = Spelling::kFields;
  auto given = [&](Opt o) { s.given |= uint64_t(1) << o; };
  require(in.set < 2 * PRT_HOMEWORK_SET_MIN_SAMPLES,
          "prt_homework_bake_desc.set " + std::to_string(in.set) + " has bits that are no PRT_HOMEWORK_SET_");
  require(in.order == PRT_ORDER_AUTO || prt_sh_count(in.order) > 0,
          "prt_homework_bake_desc.order " + std::to_string(in.order) + " is outside 0.." +
              std::to_string(PRT_MAX_ORDER) + " (or PRT_ORDER_AUTO, -1)");
  require(in.max_order >= 0 && in.max_order <= PRT_MAX_ORDER,
          "prt_homework_bake_desc.max_order " + std::to_string(in.max_order) + " is outside 0.." +
              std::to_string(PRT_MAX_ORDER) + " (0 = " + std::to_string(kDefaultMaxOrder) + ")");
  s.order = in.order;
  s.max_order = in.max_order;
  s.window = checked(in.window, PRT_WINDOW_NONNEG, "window", "prt_window");
  require(std::isfinite(in.window_width) && in.window_width >= 0,
          "prt_homework_bake_desc.window_width is " + std::to_string(in.window_width) +
              " (expected a finite width >= 0; 0: the order)");
  s.window_width = in.window_width;
  s.texel_width = in.texel_width, s.texel_height = in.texel_height;
  s.uv_set = in.uv_set, s.gutter = in.gutter;
  if (in.scene_xml) s.scene_xml = in.scene_xml, given(kScene);
  if (in.mesh) s.mesh = in.mesh, given(kMesh);
  if (in.env) s.env = in.env, given(kEnv);
  if (in.output_dir) s.output_dir = in.output_dir, given(kOutput);
  if (in.asset_root) s.asset_root = in.asset_root, given(kAssetRoot);
  const uint32_t set = in.set;
  if (set & PRT_HOMEWORK_SET_TYPE) s.type = checked(in.type, PRT_TRANSPORT_INTERREFLECTED, "type", "prt_transport_type"), given(kType);
  if (set & PRT_HOMEWORK_SET_BOUNCES) s.bounces = in.bounces, given(kBounces);
  if (set & PRT_HOMEWORK_SET_SAMPLES) s.samples = in.samples, given(kSamples);
  // Read as ints and passed on: prt_bake checks them, naming prt_bake_desc's field.
  if (set & PRT_HOMEWORK_SET_SAMPLER) std::memcpy(&s.sampler, &in.sampler, sizeof s.sampler), given(kSampler);
  if (set & PRT_HOMEWORK_SET_ESTIMATOR) std::memcpy(&s.estimator, &in.estimator, sizeof s.estimator), given(kEstimator);
  if (set & PRT_HOMEWORK_SET_SEED) s.seed = in.seed, given(kSeed);
  if (set & PRT_HOMEWORK_SET_TARGET_ERROR) {
    require(std::isfinite(in.target_error) && in.target_error > 0,
            "prt_homework_bake_desc.target_error " + std::to_string(in.target_error) + " is not a finite number > 0");
    s.target_error = in.target_error, given(kTargetError);
  }
  if (set & PRT_HOMEWORK_SET_MIN_SAMPLES) {
    require(in.min_samples >= 1, "prt_homework_bake_desc.min_samples is 0, not >= 1");
    s.min_samples = in.min_samples, given(kMinSamples);
  }
  if (as_int(in.denoise) != PRT_DENOISE_OFF) {
    require(as_int(in.denoise) == PRT_DENOISE_AUTO,
            "prt_homework_bake_desc.denoise " + std::to_string(as_int(in.denoise)) + " is not a prt_denoise");
    s.denoise = in.denoise, given(kDenoise);
  }
  require(in.error_map == 0 || in.error_map == 1,
          "prt_homework_bake_desc.error_map " + std::to_string(in.error_map) + " is not 0 or 1");
  s.error_map = in.error_map == 1;
  if (set & PRT_HOMEWORK_SET_ALBEDO) {
    for (int c = 0; c < 3; ++c) s.albedo[c] = in.albedo[c];
    given(kAlbedo);
  }
  if (set & PRT_HOMEWORK_SET_LAYOUT) std::memcpy(&s.layout, &in.layout, sizeof s.layout), given(kLayout);
  if (set & PRT_HOMEWORK_SET_LDR) std::memcpy(&s.ldr, &in.ldr, sizeof s.ldr), given(kLdr);
  std::memcpy(&s.precision, &in.precision, sizeof s.precision);
  std::memcpy(&s.transport_precision, &in.transport_precision, sizeof s.transport_precision);

  h.progress = in.progress, h.progress_user = in.progress_user;
  h.message = in.message, h.message_user = in.message_user;
  h.bake = in.bake, h.bake_user = in.bake_user;
  h.bake_texels = in.bake_texels, h.bake_texels_user = in.bake_texels_user;
  h.outputs = in.outputs, h.outputs_user = in.outputs_user;
  h.light = in.light;
  h.keep = in.keep != 0;
}

}  // namespace prt::homework
