// The homework's bake, resolved: defaults, then prt.xml's values, then the settings given, and
// every setting the bake would not use refused by its name (bake.hpp).
#include <sys/stat.h>

#include <cmath>
#include <cstring>
#include <string>
#include <utility>

#include "homework/bake.hpp"
#include "homework/failure.hpp"
#include "homework/text.hpp"
#include "homework/xml.hpp"

namespace prt::homework {

namespace {

bool same_file(const std::string& a, const std::string& b) {
  const auto [fa, na] = split_path(a);
  const auto [fb, nb] = split_path(b);
  struct stat sa, sb;
  return na == nb && ::stat(fa.c_str(), &sa) == 0 && ::stat(fb.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev &&
         sa.st_ino == sb.st_ino;
}

// The PRT_HOMEWORK_SET_ bit of an option that has one (result.rejected), else 0.
uint32_t set_bit(Opt o) {
  switch (o) {
    case kBounces: return PRT_HOMEWORK_SET_BOUNCES;
    case kSamples: return PRT_HOMEWORK_SET_SAMPLES;
    case kSampler: return PRT_HOMEWORK_SET_SAMPLER;
    case kEstimator: return PRT_HOMEWORK_SET_ESTIMATOR;
    case kSeed: return PRT_HOMEWORK_SET_SEED;
    case kTargetError: return PRT_HOMEWORK_SET_TARGET_ERROR;
    case kMinSamples: return PRT_HOMEWORK_SET_MIN_SAMPLES;
    default: return 0;
  }
}

}  // namespace

Plan resolve(Job& job) {
  const Settings& s = job.settings;
  const Spelling sp = s.spelling;
  prt_homework_bake_result& r = *job.result;
  auto name = [&](Opt o) { return spell(sp, o); };
  auto refuse = [&](Opt o, const std::string& message) {
    job.rejected = o;
    r.rejected = set_bit(o);
    fail(PRT_ERROR_INVALID_ARGUMENT, message);
  };
  const char* head = sp == Spelling::kFields ? "prt_homework_bake_desc: " : "bake: ";
  Plan p;
  p.xml = s.has(kScene);
  if (p.xml && (s.has(kMesh) || s.has(kEnv)))
    refuse(kScene, head + pick(sp, "give scene_xml, or mesh and env, not both",
                               "give either SCENE.xml or --mesh and --env, not both",
                               "give either scene or mesh and env, not both"));
  if (!p.xml && !(s.has(kMesh) && s.has(kEnv)))
    refuse(s.has(kMesh) ? kEnv : kMesh, head + pick(sp, "give scene_xml, or both mesh and env",
                                                    "give SCENE.xml, or both --mesh FILE and --env ENV",
                                                    "give scene, or both mesh and env"));
  p.auto_order = s.order == PRT_ORDER_AUTO;
  if (p.auto_order && !s.has(kTargetError))
    refuse(kOrder, pick(sp,
                        "prt_homework_bake_desc.order PRT_ORDER_AUTO needs a target_error "
                        "(PRT_HOMEWORK_SET_TARGET_ERROR): the truncation error the order must meet",
                        "--order auto needs --target-error E (the relative truncation error allowed, e.g. 1e-3)",
                        "order='auto' needs target_error (the relative truncation error allowed, e.g. 1e-3)"));
  p.max_order = s.max_order ? s.max_order : kDefaultMaxOrder;
  p.measure = p.auto_order || (s.max_order > 0 && s.order < s.max_order);
  if (s.window_width != 0 && s.window != PRT_WINDOW_HANN && s.window != PRT_WINDOW_LANCZOS)
    refuse(kWindowWidth, pick(sp,
                              "prt_homework_bake_desc.window_width is " + std::to_string(s.window_width) +
                                  " but window " + window_name(s.window) +
                                  " takes no width (expected 0; only hann and lanczos have one)",
                              "--window-width is for --window hann or lanczos",
                              "window_width is for window='hann' or 'lanczos'"));

  // A texel bake's atlas, and the outputs it has not.
  p.texels = s.texel_width != 0 || s.texel_height != 0;
  if (!p.texels && (s.has(kUv) || s.has(kGutter)))
    refuse(s.has(kUv) ? kUv : kGutter, name(s.has(kUv) ? kUv : kGutter) + " applies with " + name(kTexels) + " only");
  if (p.texels) {
    p.texel.width = s.texel_width, p.texel.height = s.texel_height;
    p.texel.uv_set = s.uv_set, p.texel.gutter = s.gutter;
    if (sp == Spelling::kFields) {
      auto side = [&](uint32_t v, const char* field) {
        if (v < 1 || v > 16384)
          refuse(kTexels, std::string("prt_homework_bake_desc.") + field + " " + std::to_string(v) + " is outside 1..16384");
      };
      side(s.texel_width, "texel_width");
      side(s.texel_height, "texel_height");
      if (s.uv_set != 0 && s.uv_set != 1)
        refuse(kUv, "prt_homework_bake_desc.uv_set " + std::to_string(s.uv_set) + " is neither 0 nor 1");
      if (s.gutter != PRT_GUTTER_NONE && (s.gutter < 0 || s.gutter > 64))
        refuse(kGutter, "prt_homework_bake_desc.gutter " + std::to_string(s.gutter) +
                            " is outside 1..64 (0 = 4, PRT_GUTTER_NONE = none)");
    }
    if (job.hooks.bake && !job.hooks.bake_texels)
      fail(PRT_ERROR_INVALID_ARGUMENT, "prt_homework_bake_desc.bake replaces prt_bake, not prt_bake_texels: not with "
                                       "texel_width (bake_texels replaces prt_bake_texels)");
    if (s.error_map)
      refuse(kErrorMap, pick(sp,
                             "prt_homework_bake_desc.error_map: a texel bake writes transport_texels.exr, which "
                             "holds no error map",
                             "--error-map: transport_texels.exr holds no error map (not with --texels)",
                             "error_map: transport_texels.exr holds no error map (not with texels)"));
  }
  for (Opt o : {kReport, kGltf}) {
    if (!s.has(o)) continue;
    const std::string file = split_path(o == kReport ? s.report : s.gltf).second;
    if (file.empty() || file == "." || file == "..")
      refuse(o, name(o) + " '" + (o == kReport ? s.report : s.gltf) + "': expected a file name, not a folder");
  }
  if (s.has(kReport) && s.has(kGltf) && same_file(s.report, s.gltf))
    refuse(kGltf, name(kReport) + " and " + name(kGltf) + " name the same file " + s.gltf);

  // Defaults, then the homework's: prt.xml's values, its stratified sampler, its cube-map face
  // table and gamma 2.2, the outputs in the cube-map folder.
  prt_bake_desc& d = p.bake;
  d.order = s.order;
  d.type = PRT_TRANSPORT_SHADOWED;
  d.bounces = 1;
  d.units = PRT_UNITS_GEOMETRIC;
  float rho[3] = {1, 1, 1};
  p.project.precision = s.precision;
  p.project.window = PRT_WINDOW_NONE;  // applied after the projection (prt_light_window)
  if (p.xml) {
    const HomeworkScene hs = read_homework_scene(s.scene_xml);
    p.mesh = hs.mesh;
    p.env = hs.cubemap;
    d.type = homework_transport_type(hs.type);
    d.bounces = hs.bounce;
    d.samples = uint32_t(hs.sample_count);
    d.sampler = PRT_SAMPLER_STRATIFIED;
    p.project.layout = PRT_LAYOUT_GAMES202;
    p.project.ldr = PRT_LDR_GAMMA22;
    if (hs.has_albedo) rho[0] = hs.albedo[0], rho[1] = hs.albedo[1], rho[2] = hs.albedo[2];
    p.out_dir = p.env;
  } else {
    p.mesh = s.mesh;
    p.env = s.env;
    p.out_dir = ".";
  }
  if (s.has(kOutput)) p.out_dir = s.output_dir;
  if (p.out_dir.size() >= sizeof r.output_dir)
    refuse(kOutput, name(kOutput) + " is longer than " + std::to_string(sizeof r.output_dir - 1) + " bytes");
  if (s.has(kType)) d.type = s.type;
  if (s.has(kBounces)) d.bounces = s.bounces;
  if (s.has(kSamples)) d.samples = s.samples;
  if (s.has(kSampler)) d.sampler = s.sampler;
  if (s.has(kEstimator)) d.estimator = s.estimator;
  if (s.has(kSeed)) d.seed = s.seed;
  if (s.has(kTargetError)) {
    d.target_error = s.target_error;
    if (!s.has(kSamples)) d.samples = 0;  // the cap: prt_bake's, not PRTSampleCount
  }
  if (s.has(kMinSamples)) d.min_samples = s.min_samples;
  if (s.has(kDenoise)) d.denoise = s.denoise;
  if (s.has(kAlbedo)) rho[0] = s.albedo[0], rho[1] = s.albedo[1], rho[2] = s.albedo[2];
  if (s.has(kLayout)) p.project.layout = s.layout;
  if (s.has(kLdr)) p.project.ldr = s.ldr;
  d.precision = s.transport_precision;
  d.albedo[0] = rho[0], d.albedo[1] = rho[1], d.albedo[2] = rho[2];
  r.type = d.type;

  // Settings that the type would ignore are errors, not silently dropped.
  if (s.has(kBounces) && d.type != PRT_TRANSPORT_INTERREFLECTED)
    refuse(kBounces, pick(sp, "prt_homework_bake_desc.bounces applies to interreflected transport only",
                          "--bounces applies to --type interreflected only",
                          "bounces applies to type='interreflected' only") +
                         " (this bake is " + type_name(d.type) + ")");
  if (d.type == PRT_TRANSPORT_UNSHADOWED) {
    // An automatic order is what target_error chooses then; the closed form has no error to target.
    if (p.auto_order) d.target_error = 0;
    for (Opt o : {kSamples, kSampler, kEstimator, kSeed, kTargetError, kMinSamples}) {
      if (!s.has(o) || (o == kTargetError && p.auto_order)) continue;
      if (o == kTargetError)
        refuse(o, name(o) + " does not apply to unshadowed transport (its closed form is exact: there is no error to "
                            "target) unless " + name(kOrder) + " is auto");
      refuse(o, name(o) + " does not apply to unshadowed transport (its closed form casts no rays)");
    }
  }
  if (d.denoise == PRT_DENOISE_AUTO) {
    // What prt_bake's filter applies to (docs/accuracy.md section 7), named as this front end
    // names its options.
    if (d.type != PRT_TRANSPORT_SHADOWED)
      refuse(kDenoise, name(kDenoise) + " auto filters shadowed transport only (this bake is " + type_name(d.type) +
                           (d.type == PRT_TRANSPORT_UNSHADOWED ? ": its closed form has no noise)"
                                                                : ": interreflection is not done yet)"));
    if (d.sampler == PRT_SAMPLER_STRATIFIED || d.sampler == PRT_SAMPLER_FIBONACCI)
      refuse(kDenoise, name(kDenoise) + " auto needs a sampler with independent replicates (" + name(kSampler) +
                           " cosine, hemisphere or random): " +
                           (s.has(kSampler) ? std::string("the one given") : std::string("prt.xml's default, stratified,")) +
                           " has none");
  }
  if (s.has(kMinSamples) && !s.has(kTargetError))
    refuse(kMinSamples, name(kMinSamples) + " applies with " +
                            (sp == Spelling::kFields ? std::string("target_error") : name(kTargetError)) +
                            " only (the pilot's samples per vertex)");
  return p;
}

}  // namespace prt::homework
