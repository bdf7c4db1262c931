// The option table and each option's text (settings.hpp).
#include "homework/settings.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <system_error>
#include <vector>

#include "homework/failure.hpp"
#include "homework/text.hpp"

namespace prt::homework {

namespace {

// The CLI's --help text of each option (cli/bake.cpp shows them as the table gives them).
const OptionSpec kOptions[kOptCount] = {
    {kScene, "scene", "scene_xml", 0, true, "SCENE.xml", "The homework's nori scene (prt.xml)"},
    {kMesh, "mesh", "mesh", 0, false, "FILE", "Mesh file (.obj .ply .off .stl .gltf .glb)"},
    {kEnv, "env", "env", 0, false, "ENV", "Environment: cube-map folder or lat-long .exr/.hdr"},
    {kAssetRoot, "asset_root", "asset_root", 0, false, "DIR",
     "The folder the files a mesh names (glTF buffers and images, OBJ mtllib) must resolve inside (default: the mesh "
     "file's own folder; for trusted pipelines)"},
    {kType, "type", "type", 0, false, "TYPE", "unshadowed, shadowed or interreflected (alias: interreflection)"},
    {kBounces, "bounces", "bounces", 0, false, "N|auto",
     "Indirect bounces (interreflection): 0..64, or auto with --target-error (as many as the target needs)"},
    {kSamples, "samples", "samples", 0, false, "N",
     "Directions per vertex (default 1024; prt.xml: PRTSampleCount); with --target-error, the most per vertex "
     "(default 65536)"},
    {kTargetError, "target_error", "target_error", 0, false, "E",
     "Bake until the estimated relative RMS error of the transport is at most E (> 0; shadowed and interreflected): a "
     "pilot of --min-samples per vertex, then more where the error is"},
    {kMinSamples, "min_samples", "min_samples", 0, false, "N",
     "With --target-error: the pilot's directions per vertex (default 64)"},
    {kDenoise, "denoise", "denoise", 0, false, "auto|off",
     "auto: filter the transport over each vertex's mesh neighbourhood, the strength chosen from the bake's own "
     "replicates, and report the filtered result's cross-validated error (with --target-error the passes stop on "
     "it); shadowed bakes (per vertex, or per texel with --texels), samplers cosine, hemisphere or random "
     "(docs/accuracy.md). Default off"},
    {kReport, "report", "(prt_homework_job_text)", 0, false, "FILE",
     "Also write a JSON report of the bake (type, rays, samples, estimated error, times; docs/formats.md) to FILE, "
     "with the other outputs (into the output folder together when FILE is in it)"},
    {kGltf, "gltf", "(prt_transport_write_gltf)", 0, false, "FILE",
     "Also write the bake inside a glTF 2.0 asset (FILE.glb, or FILE.gltf with an embedded buffer): the geometry with "
     "the transport as _PRT_T0.. vertex attributes and the light in extras.prt (docs/formats.md), with the other "
     "outputs"},
    {kTexels, "texels", "texel_width, texel_height", 0, false, "WxH",
     "Bake per texel of a WxH UV atlas instead of per vertex (each side 1..16384): writes transport_texels.exr "
     "(docs/formats.md) and light.txt; every mesh with the UV set is rasterised, the others only occlude"},
    {kUv, "uv", "uv_set", 0, false, "SET", "With --texels: the UV set (0: OBJ vt, glTF TEXCOORD_0; 1: TEXCOORD_1)"},
    {kGutter, "gutter", "gutter", 0, false, "N",
     "With --texels: rings of texels filled around the charts so that bilinear filtering does not bleed black "
     "(0..64, default 4)"},
    {kErrorMap, "error_map", "error_map", 0, false, nullptr,
     "Write transport.prtt with its error map: the standard error of every value (docs/formats.md; prt-render "
     "--show error draws it)"},
    {kOrder, "order", "order", 'l', false, "L|auto",
     "Highest SH band L (default 2); or auto with --target-error: the smallest order whose truncation leaves the exit "
     "radiance of a sample of vertices within E of --max-order's (docs/lighting.md)"},
    {kMaxOrder, "max_order", "max_order", 0, false, "L",
     "The reference order of the truncation error: with --order auto the highest chosen (default 16); with a lower "
     "fixed order, that order's truncation error is measured and reported"},
    {kWindow, "window", "window", 0, false, "WINDOW",
     "Band window on the light against ringing: none, hann, lanczos or nonneg (docs/lighting.md)"},
    {kWindowWidth, "window_width", "window_width", 0, false, "W",
     "hann and lanczos: the width W (default: the order)"},
    {kAlbedo, "albedo", "albedo", 0, false, "R[,G,B]", "Default albedo: R or R,G,B in [0, 1] (default 1)"},
    {kSampler, "sampler", "sampler", 0, false, "SAMPLER",
     "random, stratified, fibonacci, hemisphere or cosine (default: prt's default sampler, PRT_SAMPLER_DEFAULT; "
     "prt.xml: stratified)"},
    {kEstimator, "estimator", "estimator", 0, false, "ESTIMATOR", "plain or cv (control variate; the default)"},
    {kSeed, "seed", "seed", 0, false, "N", "Random seed: the same seed gives the same bytes"},
    {kLayout, "layout", "layout", 0, false, "LAYOUT", "Cube-map face layout: gl or games202 (prt.xml: games202)"},
    {kLdr, "ldr", "ldr", 0, false, "LDR", "8-bit decode: srgb, gamma2.2 or linear (prt.xml: gamma2.2)"},
    {kPrecision, "precision", "precision", 0, false, "PRECISION",
     "SH evaluation in the projection's kernels: float or double"},
    {kTransportPrecision, "transport_precision", "transport_precision", 0, false, "PRECISION",
     "SH evaluation in the transport's kernels: float or double"},
    {kOutput, "output", "output_dir", 'o', false, "DIR",
     "Output folder, created if its parent exists (default: the cube-map folder for prt.xml, as the homework; else .)"},
};

struct Name {
  const char* text;
  int value;
};

std::string lower(std::string s) {
  for (char& c : s)
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
  return s;
}

// One of names (case-insensitive), else Failure listing them.
int choose(const std::string& opt, const std::string& v, std::initializer_list<Name> names, const char* listed) {
  const std::string l = lower(v);
  for (const Name& n : names)
    if (l == n.text) return n.value;
  fail(PRT_ERROR_INVALID_ARGUMENT, opt + ": '" + v + "' is not " + listed);
}

bool parse_u64(const std::string& v, uint64_t* out) {
  const char* b = v.data();
  const char* e = b + v.size();
  if (b < e && *b == '+') ++b;
  if (b == e) return false;
  const auto r = std::from_chars(b, e, *out);
  return r.ec == std::errc() && r.ptr == e;
}

uint64_t integer(const std::string& opt, const std::string& v, uint64_t lo, uint64_t hi) {
  uint64_t n = 0;
  if (!parse_u64(trim(v), &n) || n < lo || n > hi)
    fail(PRT_ERROR_INVALID_ARGUMENT,
         opt + ": '" + v + "' is not an integer in " + std::to_string(lo) + ".." + std::to_string(hi));
  return n;
}

// 0..max, or auto (-> when_auto).
int integer_or_auto(const std::string& opt, const std::string& v, int max, int when_auto) {
  if (v == "auto") return when_auto;
  uint64_t n = 0;
  if (!parse_u64(v, &n) || n > uint64_t(max))
    fail(PRT_ERROR_INVALID_ARGUMENT, opt + ": " + v + " is neither 0.." + std::to_string(max) + " nor auto");
  return int(n);
}

double number(const std::string& opt, const std::string& v, bool zero_allowed) {
  double x = 0;
  const std::string t = trim(v);
  if (!parse_double(t.data(), t.data() + t.size(), &x) || !std::isfinite(x) || x < 0 || (!zero_allowed && x == 0))
    fail(PRT_ERROR_INVALID_ARGUMENT, opt + ": '" + v + "' is not a number " + (zero_allowed ? ">= 0" : "> 0"));
  return x;
}

}  // namespace

const OptionSpec& option_spec(int index) { return kOptions[index]; }

int option_index(const std::string& name) {
  std::string n = name;
  for (char& c : n)
    if (c == '-') c = '_';
  for (int i = 0; i < kOptCount; ++i)
    if (n == kOptions[i].name) return i;
  return -1;
}

std::string spell(Spelling spelling, Opt o) {
  const OptionSpec& s = kOptions[o];
  if (spelling == Spelling::kFields) return std::string("prt_homework_bake_desc.") + s.field;
  if (spelling == Spelling::kKeywords) return s.name;
  if (s.positional) return s.value_name;
  std::string flag = std::string("--") + s.name;
  for (char& c : flag)
    if (c == '_') c = '-';
  return flag;
}

const char* type_name(prt_transport_type t) {
  return t == PRT_TRANSPORT_UNSHADOWED ? "unshadowed" : t == PRT_TRANSPORT_SHADOWED ? "shadowed" : "interreflected";
}

const char* sampler_name(prt_sampler s) {
  switch (s) {
    case PRT_SAMPLER_RANDOM: return "random";
    case PRT_SAMPLER_STRATIFIED: return "stratified";
    case PRT_SAMPLER_FIBONACCI: return "fibonacci";
    case PRT_SAMPLER_HEMISPHERE: return "hemisphere";
    case PRT_SAMPLER_COSINE: return "cosine";
    default: return "default";
  }
}

const char* estimator_name(prt_estimator e) {
  return e == PRT_ESTIMATOR_PLAIN ? "plain" : e == PRT_ESTIMATOR_CONTROL_VARIATE ? "cv" : "default";
}

const char* window_name(prt_window w) {
  return w == PRT_WINDOW_NONE ? "none" : w == PRT_WINDOW_HANN ? "hann" : w == PRT_WINDOW_LANCZOS ? "lanczos" : "nonneg";
}

void set_option(Settings& s, const std::string& name, const char* value, int* rejected) {
  const int index = option_index(name);
  if (index < 0) {
    *rejected = -1;
    fail(PRT_ERROR_INVALID_ARGUMENT, "no option of the homework's bake is named '" + name + "'");
  }
  const Opt o = Opt(index);
  *rejected = o;  // until the value is taken
  const std::string opt = spell(s.spelling, o);
  const bool flag = kOptions[o].value_name == nullptr;
  if (!value && !flag) fail(PRT_ERROR_INVALID_ARGUMENT, opt + " needs a value (" + kOptions[o].value_name + ")");
  const std::string v = value ? value : "";
  auto path = [&](std::string& out) {
    if (v.empty()) fail(PRT_ERROR_INVALID_ARGUMENT, opt + ": the path is empty");
    out = v;
  };
  switch (o) {
    case kScene: path(s.scene_xml); break;
    case kMesh: path(s.mesh); break;
    case kEnv: path(s.env); break;
    case kAssetRoot: path(s.asset_root); break;
    case kOutput: path(s.output_dir); break;
    case kReport: path(s.report); break;
    case kGltf: path(s.gltf); break;
    case kType:
      s.type = prt_transport_type(choose(opt, v,
                                         {{"unshadowed", PRT_TRANSPORT_UNSHADOWED},
                                          {"shadowed", PRT_TRANSPORT_SHADOWED},
                                          {"interreflected", PRT_TRANSPORT_INTERREFLECTED},
                                          {"interreflection", PRT_TRANSPORT_INTERREFLECTED}},
                                         "unshadowed, shadowed or interreflected"));
      break;
    case kBounces: s.bounces = integer_or_auto(opt, v, 64, PRT_BOUNCES_AUTO); break;
    case kSamples: s.samples = uint32_t(integer(opt, v, 1, uint64_t(1) << 26)); break;
    case kMinSamples: s.min_samples = uint32_t(integer(opt, v, 1, uint64_t(1) << 26)); break;
    case kTargetError: s.target_error = number(opt, v, false); break;
    case kDenoise:
      s.denoise = prt_denoise(choose(opt, v, {{"auto", PRT_DENOISE_AUTO}, {"off", PRT_DENOISE_OFF}}, "auto or off"));
      break;
    case kTexels: {
      unsigned w = 0, h = 0;
      char x = 0, rest = 0;
      if (std::sscanf(v.c_str(), "%u%c%u%c", &w, &x, &h, &rest) != 3 || (x != 'x' && x != 'X') || w < 1 || h < 1 ||
          w > 16384 || h > 16384)
        fail(PRT_ERROR_INVALID_ARGUMENT, opt + ": '" + v + "' is not WxH with each side 1..16384 (e.g. 512x512)");
      s.texel_width = w, s.texel_height = h;
      break;
    }
    case kUv: s.uv_set = int(integer(opt, v, 0, 1)); break;
    case kGutter: {
      const int g = int(integer(opt, v, 0, 64));
      s.gutter = g == 0 ? PRT_GUTTER_NONE : g;
      break;
    }
    case kErrorMap: {
      const std::string l = lower(v);
      if (l.empty() || l == "1" || l == "true" || l == "yes") s.error_map = true;
      else if (l == "0" || l == "false" || l == "no") s.error_map = false;
      else fail(PRT_ERROR_INVALID_ARGUMENT, opt + ": '" + v + "' is not a flag value (true or false)");
      break;
    }
    case kOrder: s.order = integer_or_auto(opt, v, PRT_MAX_ORDER, PRT_ORDER_AUTO); break;
    case kMaxOrder: s.max_order = int(integer(opt, v, 1, PRT_MAX_ORDER)); break;
    case kWindow:
      s.window = prt_window(choose(opt, v,
                                   {{"none", PRT_WINDOW_NONE},
                                    {"hann", PRT_WINDOW_HANN},
                                    {"lanczos", PRT_WINDOW_LANCZOS},
                                    {"nonneg", PRT_WINDOW_NONNEG}},
                                   "none, hann, lanczos or nonneg"));
      break;
    case kWindowWidth: s.window_width = number(opt, v, true); break;
    case kAlbedo: {
      const std::string expected = opt + " '" + v + "': expected R or R,G,B with each in [0, 1]";
      std::vector<float> rho;
      size_t start = 0;
      while (true) {
        const size_t comma = v.find(',', start);
        const std::string item = trim(v.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
        double x = 0;
        if (!parse_double(item.data(), item.data() + item.size(), &x) || !(x >= 0 && x <= 1))
          fail(PRT_ERROR_INVALID_ARGUMENT, expected);
        rho.push_back(float(x));
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
      if (rho.size() == 1) rho = {rho[0], rho[0], rho[0]};
      if (rho.size() != 3) fail(PRT_ERROR_INVALID_ARGUMENT, expected);
      for (int c = 0; c < 3; ++c) s.albedo[c] = rho[size_t(c)];
      break;
    }
    case kSampler:
      s.sampler = prt_sampler(choose(opt, v,
                                     {{"random", PRT_SAMPLER_RANDOM},
                                      {"stratified", PRT_SAMPLER_STRATIFIED},
                                      {"fibonacci", PRT_SAMPLER_FIBONACCI},
                                      {"hemisphere", PRT_SAMPLER_HEMISPHERE},
                                      {"cosine", PRT_SAMPLER_COSINE},
                                      {"default", PRT_SAMPLER_DEFAULT}},
                                     "random, stratified, fibonacci, hemisphere or cosine"));
      break;
    case kEstimator:
      s.estimator = prt_estimator(choose(opt, v,
                                         {{"default", PRT_ESTIMATOR_DEFAULT},
                                          {"plain", PRT_ESTIMATOR_PLAIN},
                                          {"cv", PRT_ESTIMATOR_CONTROL_VARIATE},
                                          {"control_variate", PRT_ESTIMATOR_CONTROL_VARIATE}},
                                         "default, plain or cv"));
      break;
    case kSeed: s.seed = integer(opt, v, 0, UINT64_MAX); break;
    case kLayout:
      s.layout = prt_cube_layout(
          choose(opt, v, {{"gl", PRT_LAYOUT_GL}, {"games202", PRT_LAYOUT_GAMES202}}, "gl or games202"));
      break;
    case kLdr:
      s.ldr = prt_ldr_decode(choose(opt, v,
                                    {{"srgb", PRT_LDR_SRGB}, {"gamma2.2", PRT_LDR_GAMMA22}, {"linear", PRT_LDR_LINEAR}},
                                    "srgb, gamma2.2 or linear"));
      break;
    case kPrecision:
      s.precision = prt_precision(
          choose(opt, v, {{"float", PRT_PRECISION_FLOAT}, {"double", PRT_PRECISION_DOUBLE}}, "float or double"));
      break;
    case kTransportPrecision:
      s.transport_precision = prt_precision(
          choose(opt, v, {{"float", PRT_PRECISION_FLOAT}, {"double", PRT_PRECISION_DOUBLE}}, "float or double"));
      break;
    case kOptCount: break;
  }
  s.given |= uint64_t(1) << o;
  *rejected = -1;
}

}  // namespace prt::homework
