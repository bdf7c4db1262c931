// The settings of the homework's bake, one table of options for every front end: `prt bake`'s
// flags, prt.homework's keywords and `python -m prt.distributed bake`'s flags are spellings of
// the same names (prt_homework_option_get), and prt_homework_bake_desc's fields set the same
// Settings. A new option is one row here and one member of Settings; a front end picks it up
// from the table.
#pragma once

#include <cstdint>
#include <string>

#include "prt_homework.h"

namespace prt::homework {

// How messages name an option: prt_homework_bake_desc.target_error, --target-error or
// target_error (prt_homework_spelling).
enum class Spelling { kFields = PRT_HOMEWORK_SPELLING_FIELDS, kFlags = PRT_HOMEWORK_SPELLING_FLAGS,
                      kKeywords = PRT_HOMEWORK_SPELLING_KEYWORDS };

// The options, in the table's order (the CLI's --help order).
enum Opt : int {
  kScene, kMesh, kEnv, kAssetRoot, kType, kBounces, kSamples, kTargetError, kMinSamples, kDenoise, kReport, kGltf, kTexels,
  kUv, kGutter, kErrorMap, kOrder, kMaxOrder, kWindow, kWindowWidth, kAlbedo, kSampler, kEstimator, kSeed, kLayout,
  kLdr, kPrecision, kTransportPrecision, kOutput, kOptCount
};

struct OptionSpec {
  Opt id;
  const char* name;        // the keyword; the flag is "--" + name with '_' as '-'
  const char* field;       // prt_homework_bake_desc's field(s)
  char short_name;         // the CLI's one-letter alias, or 0
  bool positional;         // the CLI's positional argument
  const char* value_name;  // nullptr: a flag (no value)
  const char* help;
};

const OptionSpec& option_spec(int index);  // 0 <= index < kOptCount
int option_index(const std::string& name); // -1 when no option has that name (dashes or underscores)

// The option as `spelling` names it: "prt_homework_bake_desc.bounces", "--bounces", "bounces"
// ("SCENE.xml", "scene_xml" and "scene" for the scene).
std::string spell(Spelling spelling, Opt o);

// The messages that name two options and a value read differently in each front end.
inline std::string pick(Spelling s, const std::string& fields, const std::string& flags, const std::string& keywords) {
  return s == Spelling::kFields ? fields : s == Spelling::kFlags ? flags : keywords;
}

struct Settings {
  Spelling spelling = Spelling::kFields;
  uint64_t given = 0;  // bit Opt: set by the caller
  bool has(Opt o) const { return (given >> o) & 1; }

  std::string scene_xml, mesh, env, asset_root, output_dir, report, gltf;
  prt_transport_type type = PRT_TRANSPORT_SHADOWED;
  int bounces = 1;
  uint32_t samples = 0, min_samples = 0;
  double target_error = 0;
  prt_denoise denoise = PRT_DENOISE_OFF;
  uint32_t texel_width = 0, texel_height = 0;
  int uv_set = 0;
  int gutter = 0;  // prt_texel_desc's: 0 = 4, PRT_GUTTER_NONE = none
  bool error_map = false;
  int order = 2;   // or PRT_ORDER_AUTO
  int max_order = 0;
  prt_window window = PRT_WINDOW_NONE;
  double window_width = 0;
  float albedo[3] = {1, 1, 1};
  prt_sampler sampler = PRT_SAMPLER_DEFAULT;
  prt_estimator estimator = PRT_ESTIMATOR_DEFAULT;
  uint64_t seed = 0;
  prt_cube_layout layout = PRT_LAYOUT_GL;
  prt_ldr_decode ldr = PRT_LDR_SRGB;
  prt_precision precision = PRT_PRECISION_FLOAT;            // the light's projection
  prt_precision transport_precision = PRT_PRECISION_FLOAT;  // the transport kernel's
};

// Sets option `name` from its text (nullptr for a flag), as every front end spells values: "auto"
// for order and bounces, "WxH" for texels, "R" or "R,G,B" for albedo, the enums by name. Failure
// PRT_ERROR_INVALID_ARGUMENT naming the option as s.spelling does, with *rejected its Opt (-1 for
// an unknown name); on success *rejected is -1.
void set_option(Settings& s, const std::string& name, const char* value, int* rejected);

// The names the report and messages give the settings' enums.
const char* type_name(prt_transport_type t);
const char* sampler_name(prt_sampler s);
const char* estimator_name(prt_estimator e);
const char* window_name(prt_window w);

}  // namespace prt::homework
