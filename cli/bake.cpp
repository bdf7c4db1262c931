// `prt bake`: per-vertex transport from the homework's prt.xml or from flags. Writes
// DIR/light.txt and DIR/transport.txt as the homework does, and DIR/transport.prtt (the binary
// file of docs/formats.md, in radiance units: albedo/pi applied).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>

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

  void parse_albedo(float out[3]) const {
    out[0] = out[1] = out[2] = 1.0f;
    if (albedo.empty()) return;
    std::vector<float> v;
    std::stringstream ss(albedo);
    std::string item;
    while (std::getline(ss, item, ',')) {
      char* end = nullptr;
      const float f = std::strtof(item.c_str(), &end);
      if (item.empty() || *end != '\0' || !(f >= 0.0f && f <= 1.0f))
        throw Failure("--albedo '" + albedo + "': expected R or R,G,B with each in [0, 1]");
      v.push_back(f);
    }
    if (v.size() == 1) v = {v[0], v[0], v[0]};
    if (v.size() != 3) throw Failure("--albedo '" + albedo + "': expected R or R,G,B with each in [0, 1]");
    for (int i = 0; i < 3; ++i) out[i] = v[size_t(i)];
  }

  // Options that the chosen type would ignore are errors, not silently dropped.
  void check_applies(prt_transport_type t) const {
    const char* name = t == PRT_TRANSPORT_UNSHADOWED ? "unshadowed" : t == PRT_TRANSPORT_SHADOWED ? "shadowed" : "interreflected";
    if (*bounces_opt && t != PRT_TRANSPORT_INTERREFLECTED)
      throw Failure(std::string("--bounces applies to --type interreflected only (this bake is ") + name + ")");
    if (t == PRT_TRANSPORT_UNSHADOWED)
      for (const CLI::Option* o : {samples_opt, sampler_opt, estimator_opt, seed_opt})
        if (*o)
          throw Failure(o->get_name() + " does not apply to unshadowed transport (its closed form casts no rays)");
  }

  void stage(const char* what) const {
    if (progress) std::fprintf(stderr, "prt: %s\n", what);
  }

  int run() override {
    if (!progress) progress = isatty(2) != 0;
    prt_bake_desc d = {sizeof d};
    d.order = order;
    d.type = parse_type(type);
    d.bounces = bounces;
    d.samples = samples;
    d.seed = seed;
    d.units = PRT_UNITS_GEOMETRIC;
    d.sampler = sampler == "random" ? PRT_SAMPLER_RANDOM
                : sampler == "stratified" ? PRT_SAMPLER_STRATIFIED
                : sampler == "fibonacci" ? PRT_SAMPLER_FIBONACCI
                                         : PRT_SAMPLER_DEFAULT;
    d.estimator = estimator == "plain" ? PRT_ESTIMATOR_PLAIN : estimator == "cv" ? PRT_ESTIMATOR_CONTROL_VARIATE
                                                                                : PRT_ESTIMATOR_DEFAULT;
    float rho[3];
    parse_albedo(rho);
    prt_project_desc p = {sizeof p};
    p.order = order;
    p.layout = env_options.layout;
    p.ldr = env_options.ldr;
    p.precision = env_options.precision;
    std::string mesh_path = mesh, env_path = env, out_dir = output;

    ContextPtr ctx = make_context(device);
    if (!scene_xml.empty()) {
      if (!mesh.empty() || !env.empty()) throw Failure("bake: give either SCENE.xml or --mesh and --env, not both");
      prt_homework_scene hs = {sizeof hs};
      check(prt_homework_scene_read(ctx.get(), scene_xml.c_str(), &hs), ctx.get());
      mesh_path = hs.mesh;
      env_path = hs.cubemap;
      if (!*type_opt) d.type = prt_transport_type(hs.type);
      if (!*bounces_opt) d.bounces = hs.bounce;
      if (!*samples_opt) d.samples = uint32_t(hs.sample_count);
      if (d.sampler == PRT_SAMPLER_DEFAULT) d.sampler = PRT_SAMPLER_STRATIFIED;  // the homework's
      if (!layout_set) p.layout = PRT_LAYOUT_GAMES202;
      if (!ldr_set) p.ldr = PRT_LDR_GAMMA22;
      if (albedo.empty() && hs.has_albedo) rho[0] = hs.albedo[0], rho[1] = hs.albedo[1], rho[2] = hs.albedo[2];
      if (out_dir.empty()) out_dir = env_path;
    } else {
      if (mesh.empty() || env.empty()) throw Failure("bake: give SCENE.xml, or both --mesh FILE and --env ENV");
      if (out_dir.empty()) out_dir = ".";
    }
    check_applies(d.type);
    d.albedo[0] = rho[0], d.albedo[1] = rho[1], d.albedo[2] = rho[2];

    // The output folder first: created when its parent exists, and checked that files can be
    // created and renamed there, so that a bake never ends in "cannot write".
    prt_output_set* raw_set = nullptr;
    check(prt_output_set_create(ctx.get(), out_dir.c_str(), &raw_set), ctx.get());
    std::unique_ptr<prt_output_set, decltype(&prt_output_set_destroy)> outputs(raw_set, prt_output_set_destroy);

    stage(("projecting " + env_path).c_str());
    std::vector<double> light(3 * size_t(prt_sh_count(order)));
    check(prt_env_project_file(ctx.get(), env_path.c_str(), &p, light.data()), ctx.get());
    print_context_warnings(ctx.get());

    stage(("loading " + mesh_path).c_str());
    prt_scene* raw_scene = nullptr;
    check(prt_scene_create(ctx.get(), &raw_scene), ctx.get());
    std::unique_ptr<prt_scene, decltype(&prt_scene_destroy)> scene(raw_scene, prt_scene_destroy);
    check(prt_scene_load_mesh(scene.get(), mesh_path.c_str(), nullptr), ctx.get());
    // What the loader dropped or repaired (for Mary: its missing Marry.mtl): shown, not fatal.
    size_t warnings = 0;
    check(prt_scene_warning_count(scene.get(), &warnings), ctx.get());
    for (size_t i = 0; i < warnings; ++i) {
      const char* w = nullptr;
      check(prt_scene_warning(scene.get(), i, &w), ctx.get());
      std::fprintf(stderr, "prt: warning: %s\n", w);
    }
    size_t vertices = 0;
    check(prt_scene_vertex_count(scene.get(), &vertices), ctx.get());
    stage(("building the BVH (" + std::to_string(vertices) + " vertices)").c_str());
    check(prt_scene_commit(scene.get()), ctx.get());

    int last = -1;
    if (progress) {
      stage("baking");
      d.progress = progress_bar;
      d.progress_user = &last;
    }
    const auto t0 = std::chrono::steady_clock::now();
    prt_transport* raw = nullptr;
    check(prt_bake(scene.get(), &d, &raw), ctx.get());
    std::unique_ptr<prt_transport, decltype(&prt_transport_destroy)> geometric(raw, prt_transport_destroy);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    // Radiance units for the binary file (albedo applied); the homework's files as it has them.
    prt_transport* rad = nullptr;
    check(prt_transport_apply_albedo(geometric.get(), scene.get(), d.albedo, &rad), ctx.get());
    std::unique_ptr<prt_transport, decltype(&prt_transport_destroy)> radiance(rad, prt_transport_destroy);
    prt_transport_info ginfo = {sizeof ginfo};
    check(prt_transport_get(geometric.get(), &ginfo), nullptr);

    // One set: every file is written to a temporary beside it, and the set replaces the old
    // files together at commit (under a lock on the folder), or not at all.
    stage(("writing " + out_dir).c_str());
    auto staged = [&](const char* name) {
      const char* path = nullptr;
      check(prt_output_set_stage(outputs.get(), name, &path), ctx.get());
      return std::string(path);
    };
    std::string written = out_dir + "/light.txt, ";
    check(prt_light_write(ctx.get(), light.data(), order, staged("light.txt").c_str()), ctx.get());
    if (ginfo.channels == 1) {
      check(prt_transport_write_homework(ctx.get(), geometric.get(), scene.get(), staged("transport.txt").c_str()),
            ctx.get());
      written += out_dir + "/transport.txt, ";
    } else {
      std::fprintf(stderr, "prt: note: no transport.txt (the homework's format has one channel; this coloured "
                           "interreflection has three: see transport.prtt)\n");
      if (access((out_dir + "/transport.txt").c_str(), F_OK) == 0)
        std::fprintf(stderr, "prt: warning: %s/transport.txt is left from another run\n", out_dir.c_str());
    }
    check(prt_transport_write(ctx.get(), radiance.get(), staged("transport.prtt").c_str()), ctx.get());
    check(prt_output_set_commit(outputs.get()), ctx.get());
    std::fprintf(stderr, "prt: baked %zu vertices in %.3f s; wrote %s%s/transport.prtt\n", vertices, seconds,
                 written.c_str(), out_dir.c_str());
    return 0;
  }
};

}  // namespace

std::unique_ptr<BakeCommand> add_bake(CLI::App& app, std::string& device) {
  return std::make_unique<Bake>(app, device);
}

}  // namespace prt_cli
