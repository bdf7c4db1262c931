// `prt bake`: per-vertex transport from the homework's prt.xml or from flags. Writes
// DIR/light.txt and DIR/transport.txt as the homework does, and DIR/transport.prtt (the binary
// file of docs/formats.md, in radiance units: albedo/pi applied).
#include <unistd.h>

#include <array>
#include <cstdio>

#include "common.hpp"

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

struct Bake final : BakeCommand {
  std::string& device;
  std::string scene_xml, mesh, env, output, type = "shadowed", sampler, estimator = "default", albedo;
  int order = 2, bounces = 1;
  uint32_t samples = 0;
  uint64_t seed = 0;
  EnvOptions env_options;
  bool layout_set = false, ldr_set = false, progress = false;
  CLI::Option *type_opt = nullptr, *samples_opt = nullptr, *bounces_opt = nullptr, *sampler_opt = nullptr,
              *estimator_opt = nullptr, *seed_opt = nullptr;

  explicit Bake(CLI::App& app, std::string& dev) : device(dev) {
    cmd = app.add_subcommand("bake", "Bake per-vertex transport: from prt.xml, or from --mesh and --env");
    cmd->add_option("SCENE", scene_xml, "The homework's nori scene (prt.xml)");
    cmd->add_option("--mesh", mesh, "Mesh file (.obj .ply .off .stl)");
    cmd->add_option("--env", env, "Environment: cube-map folder or lat-long .exr/.hdr");
    type_opt = cmd->add_option("--type", type, "unshadowed, shadowed or interreflected (alias: interreflection)")
                   ->check(CLI::IsMember({"unshadowed", "shadowed", "interreflected", "interreflection"}));
    bounces_opt = cmd->add_option("--bounces", bounces, "Indirect bounces (interreflection)")->check(CLI::Range(0, 64));
    samples_opt = cmd->add_option("--samples", samples, "Directions per vertex (default 1024; prt.xml: PRTSampleCount)")
                      ->check(CLI::Range(1u, 1u << 26));
    cmd->add_option("--order,-l", order, "Highest SH band L")->check(CLI::Range(0, PRT_MAX_ORDER))->capture_default_str();
    cmd->add_option("--albedo", albedo, "Default albedo: R or R,G,B in [0, 1] (default 1)");
    sampler_opt = cmd->add_option("--sampler", sampler, "random, stratified or fibonacci (default fibonacci; prt.xml: stratified)")
        ->check(CLI::IsMember({"random", "stratified", "fibonacci"}));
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
    const char* opt = r.rejected == PRT_HOMEWORK_SET_SAMPLES     ? "--samples"
                      : r.rejected == PRT_HOMEWORK_SET_SAMPLER   ? "--sampler"
                      : r.rejected == PRT_HOMEWORK_SET_ESTIMATOR ? "--estimator"
                                                                 : "--seed";
    throw Failure(std::string(opt) + " does not apply to unshadowed transport (its closed form casts no rays)");
  }

  static void on_message(void* user, prt_homework_message kind, const char* text) {
    const bool progress = *static_cast<const bool*>(user);
    if (kind == PRT_HOMEWORK_MESSAGE_STAGE) {
      if (progress) std::fprintf(stderr, "prt: %s\n", text);
    } else {
      std::fprintf(stderr, "prt: %s: %s\n", kind == PRT_HOMEWORK_MESSAGE_WARNING ? "warning" : "note", text);
    }
  }

  // The homework's policy (its defaults for prt.xml, the checks, the files as one set) is the
  // library's: prt_homework_bake (prt_homework.h). This passes what was given on the command line.
  int run() override {
    if (!progress) progress = isatty(2) != 0;
    prt_homework_bake_desc d = {sizeof d};
    d.order = order;
    if (*type_opt) d.set |= PRT_HOMEWORK_SET_TYPE, d.type = parse_type(type);
    if (*bounces_opt) d.set |= PRT_HOMEWORK_SET_BOUNCES, d.bounces = bounces;
    if (*samples_opt) d.set |= PRT_HOMEWORK_SET_SAMPLES, d.samples = samples;
    if (*seed_opt) d.set |= PRT_HOMEWORK_SET_SEED, d.seed = seed;
    if (*sampler_opt) {
      d.set |= PRT_HOMEWORK_SET_SAMPLER;
      d.sampler = sampler == "random" ? PRT_SAMPLER_RANDOM : sampler == "stratified" ? PRT_SAMPLER_STRATIFIED
                                                                                  : PRT_SAMPLER_FIBONACCI;
    }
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
    d.message = on_message;
    d.message_user = &progress;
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
    prt_homework_bake_result failed = {sizeof failed};
    prt::HomeworkBake b;
    try {
      b = prt::homework_bake(ctx.get(), d, &failed);
    } catch (const prt::Error&) {
      if (failed.rejected) rejected(failed);
      throw;
    }
    const std::string dir = b.result.output_dir;
    std::string written = dir + "/light.txt, ";
    if (b.result.files & PRT_HOMEWORK_FILE_TRANSPORT_TXT) written += dir + "/transport.txt, ";
    std::fprintf(stderr, "prt: baked %zu vertices in %.3f s; wrote %s%s/transport.prtt\n", b.result.vertex_count,
                 b.result.bake_seconds, written.c_str(), dir.c_str());
    return 0;
  }
};

}  // namespace

std::unique_ptr<BakeCommand> add_bake(CLI::App& app, std::string& device) {
  return std::make_unique<Bake>(app, device);
}

}  // namespace prt_cli
