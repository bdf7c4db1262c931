// `prt bake`: per-vertex transport from the homework's prt.xml or from flags. Writes
// DIR/light.txt and DIR/transport.txt as the homework does, and DIR/transport.prtt (the binary
// file of docs/formats.md, in radiance units: albedo/pi applied); with --texels, per texel of a
// UV atlas, DIR/light.txt and DIR/transport_texels.exr.
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <tuple>

#include "common.hpp"
#include "report.hpp"

namespace prt_cli {

namespace {

int progress_bar(void* user, double fraction) {
  auto* last = static_cast<int*>(user);
  const int pct = int(fraction * 100.0 + 0.5);
  if (pct == *last) return 0;
  *last = pct;
  const int width = 40, filled = pct * width / 100;
  std::fprintf(stderr, "\r[%.*s%*s] %3d%%", filled, "########################################", width - filled, "", pct);
  if (pct >= 100) std::fprintf(stderr, "\n");
  std::fflush(stderr);
  return 0;
}

bool same_folder(const std::string& a, const std::string& b) {
  struct stat sa, sb;
  return ::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

// A check of an option that takes 0..max or auto (CLI11 puts the option's name before the message).
std::function<std::string(const std::string&)> int_or_auto(int max) {
  return [max](const std::string& v) -> std::string {
    if (v == "auto") return "";
    try {
      size_t used = 0;
      const int n = std::stoi(v, &used);
      if (used == v.size() && n >= 0 && n <= max) return "";
    } catch (...) {
    }
    return v + " is neither 0.." + std::to_string(max) + " nor auto";
  };
}

struct Bake final : BakeCommand {
  std::string& device;
  std::string scene_xml, mesh, env, output, type = "shadowed", sampler, estimator = "default", albedo, report,
      gltf, asset_root;
  int order = 2, bounces = 1, max_order = 0;
  std::string bounces_text, order_text = "2", texels;
  uint32_t texel_width = 0, texel_height = 0;
  int uv_set = 0, gutter = 4;
  WindowOptions window;
  uint32_t samples = 0, min_samples = 0;
  uint64_t seed = 0;
  double target_error = 0;
  EnvOptions env_options;
  bool layout_set = false, ldr_set = false, progress = false, error_map = false;
  CLI::Option *type_opt = nullptr, *samples_opt = nullptr, *bounces_opt = nullptr, *sampler_opt = nullptr,
              *estimator_opt = nullptr, *seed_opt = nullptr, *target_opt = nullptr, *min_samples_opt = nullptr,
              *max_order_opt = nullptr, *uv_opt = nullptr, *gutter_opt = nullptr;
  // The whole command's time, for the report: from here (before parsing) to just before writing it.
  const std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();

  explicit Bake(CLI::App& app, std::string& dev) : device(dev) {
    cmd = app.add_subcommand("bake", "Bake per-vertex transport: from prt.xml, or from --mesh and --env");
    cmd->add_option("SCENE", scene_xml, "The homework's nori scene (prt.xml)");
    cmd->add_option("--mesh", mesh, "Mesh file (.obj .ply .off .stl .gltf .glb)");
    cmd->add_option("--env", env, "Environment: cube-map folder or lat-long .exr/.hdr");
    cmd->add_option("--asset-root", asset_root,
                    "The folder the files a mesh names (glTF buffers and images, OBJ mtllib) must resolve inside "
                    "(default: the mesh file's own folder; for trusted pipelines)");
    type_opt = cmd->add_option("--type", type, "unshadowed, shadowed or interreflected (alias: interreflection)")
                   ->check(CLI::IsMember({"unshadowed", "shadowed", "interreflected", "interreflection"}));
    bounces_opt = cmd->add_option("--bounces", bounces_text,
                                  "Indirect bounces (interreflection): 0..64, or auto with --target-error (as many as the "
                                  "target needs)")
                      ->check(int_or_auto(64))
                      ->each([this](const std::string& v) { bounces = v == "auto" ? PRT_BOUNCES_AUTO : std::stoi(v); });
    samples_opt = cmd->add_option("--samples", samples,
                                  "Directions per vertex (default 1024; prt.xml: PRTSampleCount); with --target-error, "
                                  "the most per vertex (default 65536)")
                      ->check(CLI::Range(1u, 1u << 26));
    target_opt = cmd->add_option("--target-error", target_error,
                                 "Bake until the estimated relative RMS error of the transport is at most E (> 0; "
                                 "shadowed and interreflected): a pilot of --min-samples per vertex, then more where "
                                 "the error is")
                     ->check(CLI::Validator(
                         [](std::string& text) -> std::string {
                           char* end = nullptr;
                           const double v = std::strtod(text.c_str(), &end);
                           if (text.empty() || *end != '\0' || !std::isfinite(v) || !(v > 0))
                             return "'" + text + "' is not a number > 0";
                           return "";
                         },
                         "E > 0"));
    min_samples_opt = cmd->add_option("--min-samples", min_samples,
                                      "With --target-error: the pilot's directions per vertex (default 64)")
                          ->check(CLI::Range(1u, 1u << 26));
    cmd->add_option("--report", report,
                    "Also write a JSON report of the bake (type, rays, samples, estimated error, times; docs/formats.md) "
                    "to FILE, with the other outputs (into the output folder together when FILE is in it)");
    cmd->add_option("--gltf", gltf,
                    "Also write the bake inside a glTF 2.0 asset (FILE.glb, or FILE.gltf with an embedded buffer): the "
                    "geometry with the transport as _PRT_T0.. vertex attributes and the light in extras.prt "
                    "(docs/formats.md), with the other outputs");
    cmd->add_option("--texels", texels,
                    "Bake per texel of a WxH UV atlas instead of per vertex (each side 1..16384): writes "
                    "transport_texels.exr (docs/formats.md) and light.txt; every mesh with the UV set is rasterised, "
                    "the others only occlude")
        ->check(CLI::Validator(
            [this](std::string& text) -> std::string {
              unsigned w = 0, h = 0;
              char x = 0, rest = 0;
              if (std::sscanf(text.c_str(), "%u%c%u%c", &w, &x, &h, &rest) != 3 || (x != 'x' && x != 'X') || w < 1 ||
                  h < 1 || w > 16384 || h > 16384)
                return "'" + text + "' is not WxH with each side 1..16384 (e.g. 512x512)";
              texel_width = w, texel_height = h;
              return "";
            },
            "WxH"));
    uv_opt = cmd->add_option("--uv", uv_set, "With --texels: the UV set (0: OBJ vt, glTF TEXCOORD_0; 1: TEXCOORD_1)")
                 ->check(CLI::Range(0, 1));
    gutter_opt = cmd->add_option("--gutter", gutter,
                                 "With --texels: rings of texels filled around the charts so that bilinear filtering "
                                 "does not bleed black (0..64, default 4)")
                     ->check(CLI::Range(0, 64));
    cmd->add_flag("--error-map", error_map,
                  "Write transport.prtt with its error map: the standard error of every value (docs/formats.md; "
                  "prt-render --show error draws it)");
    cmd->add_option("--order,-l", order_text,
                    "Highest SH band L; or auto with --target-error: the smallest order whose truncation leaves the "
                    "exit radiance of a sample of vertices within E of --max-order's (docs/lighting.md)")
        ->check(int_or_auto(PRT_MAX_ORDER))
        ->each([this](const std::string& v) { order = v == "auto" ? PRT_ORDER_AUTO : std::stoi(v); })
        ->capture_default_str();
    max_order_opt = cmd->add_option("--max-order", max_order,
                                    "The reference order of the truncation error: with --order auto the highest chosen (default 16); "
                                    "with a lower fixed order, that order's truncation error is measured and reported")
                        ->check(CLI::Range(1, PRT_MAX_ORDER));
    add_window_options(cmd, window, "Band window on the light against ringing");
    cmd->add_option("--albedo", albedo, "Default albedo: R or R,G,B in [0, 1] (default 1)");
    sampler_opt = cmd->add_option("--sampler", sampler,
                                  "random, stratified, fibonacci, hemisphere or cosine (default: prt's default sampler, "
                                  "PRT_SAMPLER_DEFAULT; prt.xml: stratified)")
        ->check(CLI::IsMember({"random", "stratified", "fibonacci", "hemisphere", "cosine"}));
    estimator_opt = cmd->add_option("--estimator", estimator, "plain or cv (control variate; the default)")
        ->check(CLI::IsMember({"default", "plain", "cv"}));
    seed_opt = cmd->add_option("--seed", seed, "Random seed: the same seed gives the same bytes");
    add_env_options(cmd, env_options);
    cmd->get_option("--layout")->each([this](const std::string&) { layout_set = true; });
    cmd->get_option("--ldr")->each([this](const std::string&) { ldr_set = true; });
    cmd->add_option("-o,--output", output,
                    "Output folder, created if its parent exists (default: the cube-map folder for prt.xml, as the "
                    "homework; else .)");
    cmd->add_flag("--progress", progress, "Show each stage and a progress bar on stderr (default: when it is a terminal)");
    cmd->add_option("--device", device, "OpenCL device");
  }

  static prt_transport_type parse_type(const std::string& t) {  // "interreflection" is an alias
    if (t == "unshadowed") return PRT_TRANSPORT_UNSHADOWED;
    if (t == "shadowed") return PRT_TRANSPORT_SHADOWED;
    return PRT_TRANSPORT_INTERREFLECTED;
  }

  // The library names its descriptor's fields; the tool names its options.
  [[noreturn]] static void rejected(const prt_homework_bake_result& r) {
    const char* name = r.type == PRT_TRANSPORT_UNSHADOWED ? "unshadowed" : r.type == PRT_TRANSPORT_SHADOWED ? "shadowed" : "interreflected";
    if (r.rejected == PRT_HOMEWORK_SET_BOUNCES)
      throw Failure(std::string("--bounces applies to --type interreflected only (this bake is ") + name + ")");
    if (r.rejected == PRT_HOMEWORK_SET_TARGET_ERROR)
      throw Failure("--target-error does not apply to unshadowed transport (its closed form is exact: there is no "
                    "error to target) unless --order is auto");
    if (r.rejected == PRT_HOMEWORK_SET_MIN_SAMPLES && r.type != PRT_TRANSPORT_UNSHADOWED)
      throw Failure("--min-samples applies with --target-error only (the pilot's samples per vertex)");
    const char* opt = r.rejected == PRT_HOMEWORK_SET_MIN_SAMPLES ? "--min-samples"
                      : r.rejected == PRT_HOMEWORK_SET_SAMPLES   ? "--samples"
                      : r.rejected == PRT_HOMEWORK_SET_SAMPLER   ? "--sampler"
                      : r.rejected == PRT_HOMEWORK_SET_ESTIMATOR ? "--estimator"
                                                                 : "--seed";
    throw Failure(std::string(opt) + " does not apply to unshadowed transport (its closed form casts no rays)");
  }

  // Stages are shown as they come (with --progress); warnings and notes once the outputs are
  // written, so that an error is one line on its own (as `prt light`'s).
  struct Messages {
    bool progress = false;
    std::vector<std::string> held;
  };
  static void on_message(void* user, prt_homework_message kind, const char* text) {
    auto* m = static_cast<Messages*>(user);
    if (kind == PRT_HOMEWORK_MESSAGE_STAGE) {
      if (m->progress) std::fprintf(stderr, "prt: %s\n", text);
    } else {
      m->held.push_back(std::string("prt: ") + (kind == PRT_HOMEWORK_MESSAGE_WARNING ? "warning" : "note") + ": " + text);
    }
  }

  // The homework's policy (its defaults for prt.xml, the checks, the files as one set) is the
  // library's: prt_homework_bake (prt_homework.h). This passes what was given on the command line.
  int run() override {
    if (!progress) progress = isatty(2) != 0;
    if (order == PRT_ORDER_AUTO && !*target_opt)
      throw Failure("--order auto needs --target-error E (the relative truncation error allowed, e.g. 1e-3)");
    check_window_options(window);
    if (texels.empty() && (*uv_opt || *gutter_opt)) throw Failure(std::string(*uv_opt ? "--uv" : "--gutter") + " applies with --texels only");
    if (!texels.empty() && !gltf.empty())
      throw Failure("--gltf holds per-vertex transport: not with --texels (the texels are in transport_texels.exr)");
    if (!texels.empty() && error_map) throw Failure("--error-map: transport_texels.exr holds no error map (not with --texels)");
    prt_homework_bake_desc d = {sizeof d};
    d.texel_width = texel_width, d.texel_height = texel_height;
    d.uv_set = uv_set;
    d.gutter = gutter == 0 ? PRT_GUTTER_NONE : gutter;
    d.order = order;
    d.max_order = max_order;
    d.window = window.window;
    d.window_width = window.width;
    d.asset_root = asset_root.empty() ? nullptr : asset_root.c_str();
    if (*type_opt) d.set |= PRT_HOMEWORK_SET_TYPE, d.type = parse_type(type);
    if (*bounces_opt) d.set |= PRT_HOMEWORK_SET_BOUNCES, d.bounces = bounces;
    if (*samples_opt) d.set |= PRT_HOMEWORK_SET_SAMPLES, d.samples = samples;
    if (*seed_opt) d.set |= PRT_HOMEWORK_SET_SEED, d.seed = seed;
    if (*sampler_opt) {
      d.set |= PRT_HOMEWORK_SET_SAMPLER;
      d.sampler = sampler == "random"       ? PRT_SAMPLER_RANDOM
                  : sampler == "stratified" ? PRT_SAMPLER_STRATIFIED
                  : sampler == "hemisphere" ? PRT_SAMPLER_HEMISPHERE
                  : sampler == "cosine"     ? PRT_SAMPLER_COSINE
                                            : PRT_SAMPLER_FIBONACCI;
    }
    if (*target_opt) d.set |= PRT_HOMEWORK_SET_TARGET_ERROR, d.target_error = target_error;
    if (*min_samples_opt) d.set |= PRT_HOMEWORK_SET_MIN_SAMPLES, d.min_samples = min_samples;
    d.error_map = error_map ? 1 : 0;
    if (*estimator_opt) {
      d.set |= PRT_HOMEWORK_SET_ESTIMATOR;
      d.estimator = estimator == "plain" ? PRT_ESTIMATOR_PLAIN : estimator == "cv" ? PRT_ESTIMATOR_CONTROL_VARIATE
                                                                                  : PRT_ESTIMATOR_DEFAULT;
    }
    if (!albedo.empty()) {
      const std::array<float, 3> rho = prt_apps::parse_albedo(albedo);
      d.set |= PRT_HOMEWORK_SET_ALBEDO;
      d.albedo[0] = rho[0], d.albedo[1] = rho[1], d.albedo[2] = rho[2];
    }
    if (layout_set) d.set |= PRT_HOMEWORK_SET_LAYOUT, d.layout = env_options.layout;
    if (ldr_set) d.set |= PRT_HOMEWORK_SET_LDR, d.ldr = env_options.ldr;
    d.precision = env_options.precision;  // the projection's; the transport kernel's stays float
    d.output_dir = output.empty() ? nullptr : output.c_str();
    Messages messages;
    messages.progress = progress;
    d.message = on_message;
    d.message_user = &messages;
    int last = -1;
    if (progress) {
      d.progress = progress_bar;
      d.progress_user = &last;
    }

    prt::Context ctx = make_context(device);
    if (!scene_xml.empty()) {
      if (!mesh.empty() || !env.empty()) throw Failure("bake: give either SCENE.xml or --mesh and --env, not both");
      d.scene_xml = scene_xml.c_str();
    } else {
      if (mesh.empty() || env.empty()) throw Failure("bake: give SCENE.xml, or both --mesh FILE and --env ENV");
      d.mesh = mesh.c_str();
      d.env = env.c_str();
    }
    // --report and --gltf: each one's folder is prepared now, before any work (created when its
    // parent exists, and checked). A file joins the bake's own set when it is in the output
    // folder; elsewhere it is staged into a set of its own, written before the bake's files are
    // committed and moved into place right after them.
    Extras extras;
    extras.self = this;
    extras.ctx = ctx.get();
    for (const auto& [option, path] : {std::pair<const char*, const std::string*>{"--report", &report},
                                       std::pair<const char*, const std::string*>{"--gltf", &gltf}}) {
      if (path->empty()) continue;
      Extra e;
      e.option = option;
      e.shown = *path;
      std::tie(e.folder, e.name) = split_path(*path);
      if (e.name.empty() || e.name == "." || e.name == "..")
        throw Failure(std::string(option) + " '" + *path + "': expected a file name, not a folder");
      e.own = std::make_unique<prt::OutputSet>(nullptr, e.folder);
      extras.items.push_back(std::move(e));
    }
    if (extras.items.size() == 2 && extras.items[0].name == extras.items[1].name &&
        same_folder(extras.items[0].folder, extras.items[1].folder))
      throw Failure("--report and --gltf name the same file " + gltf);
    std::vector<double> light(3 * size_t(prt_sh_count(order == PRT_ORDER_AUTO ? (max_order ? max_order : 16) : order)));
    if (!extras.items.empty()) {
      d.outputs = on_outputs;
      d.outputs_user = &extras;
      d.light = light.data();
      extras.light = light.data();
    }
    prt_homework_bake_result failed = {sizeof failed};
    prt::HomeworkBake b;
    try {
      b = prt::homework_bake(ctx.get(), d, &failed);
    } catch (const prt::Error& e) {
      if (!extras.error.empty()) throw Failure(extras.error);
      if (failed.rejected) rejected(failed);
      const std::string field = "prt_homework_bake_desc.error_map: ";  // the library names its field
      if (std::string(e.what()).rfind(field, 0) == 0) throw Failure("--error-map: " + std::string(e.what()).substr(field.size()));
      throw;
    }
    for (Extra& e : extras.items)
      if (e.in_own) e.own->commit();
    for (const std::string& line : messages.held) std::fprintf(stderr, "%s\n", line.c_str());
    const std::string dir = b.result.output_dir;
    std::fprintf(stderr, "%s\n", summary(b.result).c_str());
    std::string written = dir + "/light.txt, ";
    if (b.result.files & PRT_HOMEWORK_FILE_TRANSPORT_TXT) written += dir + "/transport.txt, ";
    written += dir + (texels.empty() ? "/transport.prtt" : "/transport_texels.exr");
    if (b.result.files & PRT_HOMEWORK_FILE_ERROR_MAP) written += " (with its error map)";
    if (!report.empty()) written += ", " + report;
    if (!gltf.empty()) written += ", " + gltf;
    std::fprintf(stderr, "prt: wrote %s\n", written.c_str());
    return 0;
  }

  // The stats of the bake; prt_bake fills them (vertices 0: it did not, and nothing is known).
  static bool stats_known(const prt_homework_bake_result& r) { return r.stats.vertices != 0 || r.vertex_count == 0; }

  std::string summary(const prt_homework_bake_result& r) const {
    prt_bake_stats s = r.stats;
    if (!stats_known(r)) s.estimated_error = -1;
    if (s.target_error <= 0 && *target_opt) s.target_error = target_error;
    if (!texels.empty())
      return summary_line(r.type, r.order, s.vertices, s, s.bake_seconds > 0 ? s.bake_seconds : r.bake_seconds, "texels");
    return summary_line(r.type, r.order, r.vertex_count, s, s.bake_seconds > 0 ? s.bake_seconds : r.bake_seconds);
  }

  std::string report_json(const prt_homework_bake_result& r) const {
    const prt_bake_stats& s = r.stats;
    const bool known = stats_known(r);
    JsonObject j;
    j.string("prt_version", prt_version());
    j.string("type", type_name(r.type));
    j.integer("order", r.order);
    j.string("order_mode", order == PRT_ORDER_AUTO ? "auto" : "fixed");
    if (order == PRT_ORDER_AUTO || max_order)
      j.integer("max_order", max_order ? max_order : 16);
    else
      j.null("max_order");
    if (r.truncation_error >= 0)
      j.number("truncation_error", r.truncation_error);
    else
      j.null("truncation_error");
    j.string("truncation_metric",
             "sqrt(sum_vc (R_vc(order) - R_vc(max_order))^2 / sum_vc R_vc(max_order)^2), R_vc(n) = sum_{k<(n+1)^2} "
             "L_kc T_vk: the exit radiance (albedo 1, light unwindowed) of the sampled vertices");
    j.integer("truncation_vertices", uint64_t(r.truncation_vertices));
    window_json(j, window.window, r.window_parameter);
    j.integer("vertices", uint64_t(r.vertex_count));
    if (!texels.empty()) {
      j.raw("texels", "[" + std::to_string(texel_width) + ", " + std::to_string(texel_height) + "]");
      j.integer("texels_baked", uint64_t(s.vertices));
      j.integer("uv_set", uint64_t(uv_set));
      j.integer("gutter", uint64_t(gutter));
    } else {
      j.null("texels");
    }
    j.integer("exact_vertices", uint64_t(s.exact_vertices));
    j.integer("rays", uint64_t(s.rays));
    j.integer("samples_min", uint64_t(s.samples_min));
    j.number("samples_mean", s.samples_mean);
    j.integer("samples_max", uint64_t(s.samples_max));
    if (known && s.estimated_error >= 0)
      j.number("estimated_error", s.estimated_error);
    else
      j.null("estimated_error");
    if (*target_opt)
      j.number("target_error", target_error);
    else
      j.null("target_error");
    j.integer("bounces", s.bounces);
    if (s.bounce_tail >= 0)
      j.number("bounce_tail", s.bounce_tail);
    else
      j.null("bounce_tail");
    j.integer("passes", s.passes);
    j.number("bake_seconds", s.bake_seconds > 0 ? s.bake_seconds : r.bake_seconds);
    j.string("sampler", *sampler_opt ? sampler : scene_xml.empty() ? "default" : "stratified");
    j.string("estimator", *estimator_opt ? estimator : "default");
    j.integer("seed", uint64_t(*seed_opt ? seed : 0));
    if (*samples_opt)
      j.integer("samples", uint64_t(samples));
    else
      j.null("samples");
    if (*min_samples_opt)
      j.integer("min_samples", uint64_t(min_samples));
    else
      j.null("min_samples");
    j.string_or_null("scene", scene_xml.empty() ? nullptr : scene_xml.c_str());
    j.string_or_null("mesh", mesh.empty() ? nullptr : mesh.c_str());
    j.string_or_null("env", env.empty() ? nullptr : env.c_str());
    j.string("output_dir", r.output_dir);
    j.boolean("error_map", (r.files & PRT_HOMEWORK_FILE_ERROR_MAP) != 0);
    std::string files = "[" + JsonObject::quote("light.txt");
    if (r.files & PRT_HOMEWORK_FILE_TRANSPORT_TXT) files += ", " + JsonObject::quote("transport.txt");
    files += ", " + JsonObject::quote(texels.empty() ? "transport.prtt" : "transport_texels.exr") + "]";
    j.raw("files", files);
    j.string_or_null("gltf", gltf.empty() ? nullptr : gltf.c_str());
    // Last, measured as late as it can be: the whole command up to writing this file.
    j.number("seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
    return j.text();
  }

  // An output of the tool's own beside the bake's (--report, --gltf).
  struct Extra {
    const char* option = nullptr;
    std::string shown, folder, name;
    std::unique_ptr<prt::OutputSet> own;  // its folder, when it is not the output folder
    bool in_own = false;
  };
  struct Extras {
    const Bake* self = nullptr;
    prt_context* ctx = nullptr;
    const double* light = nullptr;  // the bake's light, filled before on_outputs
    std::vector<Extra> items;
    std::string error;  // what went wrong writing one
  };

  static prt_status on_outputs(void* user, prt_output_set* set, const prt_homework_bake_result* r,
                               const prt_transport*, const prt_transport* radiance) {
    auto* x = static_cast<Extras*>(user);
    try {
      for (Extra& e : x->items) {
        std::string staged;
        if (same_folder(e.folder, r->output_dir)) {
          for (const char* mine : {"light.txt", "transport.txt", "transport.prtt", "transport_texels.exr"})
            if (e.name == mine)
              throw Failure(std::string(e.option) + " " + e.shown + " would replace the bake's own " +
                            std::string(r->output_dir) + "/" + mine);
          const char* path = nullptr;
          const prt_status s = prt_output_set_stage(set, e.name.c_str(), &path);
          if (s != PRT_OK) return s;  // the message is the context's
          staged = path;
        } else {
          staged = e.own->stage(e.name);
          e.in_own = true;
        }
        if (std::string(e.option) == "--report") {
          write_staged(staged, x->self->report_json(*r), e.shown);
        } else {
          const prt_status s = prt_transport_write_gltf(x->ctx, radiance, r->scene, x->light, r->order, staged.c_str());
          if (s != PRT_OK) {  // named by the path the user gave, not the temporary's
            std::string m = prt_last_error(x->ctx);
            const size_t at = m.find(staged);
            if (at != std::string::npos) m.replace(at, staged.size(), e.shown);
            throw Failure("--gltf: " + m);
          }
        }
      }
      return PRT_OK;
    } catch (const prt::Error& e) {
      x->error = e.what();
      return e.status();
    } catch (const std::exception& e) {
      x->error = e.what();
      return PRT_ERROR_IO;
    }
  }
};

}  // namespace

std::unique_ptr<BakeCommand> add_bake(CLI::App& app, std::string& device) {
  return std::make_unique<Bake>(app, device);
}

}  // namespace prt_cli
