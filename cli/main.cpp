// prt: the command-line tool. `prt light` projects an environment onto SH and writes the
// homework's light.txt; `prt info` lists the OpenCL devices. Errors: one line on stderr, exit 1,
// no partial output file.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "output.hpp"
#include "prt.h"

namespace {

struct Failure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void check(prt_status s, prt_context* ctx) {
  if (s != PRT_OK) throw Failure(prt_last_error(ctx));
}

using ContextPtr = std::unique_ptr<prt_context, decltype(&prt_context_destroy)>;

ContextPtr make_context(const std::string& device) {
  prt_context_desc desc = {sizeof desc};
  desc.device = device.empty() ? nullptr : device.c_str();
  prt_context* ctx = nullptr;
  check(prt_context_create(&desc, &ctx), nullptr);
  return ContextPtr(ctx, prt_context_destroy);
}

struct LightArgs {
  std::string env;
  int order = 2;
  prt_cube_layout layout = PRT_LAYOUT_GL;
  prt_ldr_decode ldr = PRT_LDR_SRGB;
  prt_precision precision = PRT_PRECISION_FLOAT;
  std::string output;
  std::string device;
};

int run_light(const LightArgs& a) {
  ContextPtr ctx = make_context(a.device);
  prt_project_desc desc = {sizeof desc};
  desc.order = a.order;
  desc.layout = a.layout;
  desc.ldr = a.ldr;
  desc.precision = a.precision;
  const int n = prt_sh_count(a.order);
  std::vector<double> rgb(3 * size_t(n > 0 ? n : 1));
  check(prt_env_project_file(ctx.get(), a.env.c_str(), &desc, rgb.data()), ctx.get());
  const std::string text = prt_cli::format_light(rgb, n);
  if (a.output.empty()) std::fwrite(text.data(), 1, text.size(), stdout);
  else prt_cli::write_atomic(a.output, text);
  return 0;
}

int run_info() {
  std::printf("prt %s, SH orders 0..%d\n", prt_version(), PRT_MAX_ORDER);
  int count = 0;
  check(prt_device_count(&count), nullptr);
  if (count == 0) std::printf("no OpenCL devices (is pocl-opencl-icd installed?)\n");
  for (int i = 0; i < count; ++i) {
    prt_device_info info = {sizeof info};
    check(prt_device_get(i, &info), nullptr);
    std::printf("%d:%d  %s / %s  [%s, %d compute units, fp64 %s]\n", info.platform_index,
                info.device_index, info.platform_name, info.device_name,
                info.is_cpu ? "cpu" : "non-cpu", info.compute_units, info.has_fp64 ? "yes" : "no");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"prt: Precomputed Radiance Transfer baker (https://github.com/ - see README.md)", "prt"};
  app.require_subcommand(1);
  app.set_version_flag("--version", prt_version());

  LightArgs light;
  CLI::App* cmd_light = app.add_subcommand("light", "Project an environment map onto SH; write light.txt");
  cmd_light->add_option("ENV", light.env, "Cube-map folder (posx..negz images) or lat-long .exr/.hdr")->required();
  cmd_light->add_option("--order,-l", light.order, "Highest SH band L, (L+1)^2 coefficients")
      ->check(CLI::Range(0, PRT_MAX_ORDER))
      ->capture_default_str();
  const std::map<std::string, prt_cube_layout> layouts{{"gl", PRT_LAYOUT_GL}, {"games202", PRT_LAYOUT_GAMES202}};
  cmd_light->add_option("--layout", light.layout, "Cube-map face layout: gl or games202")
      ->transform(CLI::CheckedTransformer(layouts, CLI::ignore_case))
      ->default_str("gl");
  const std::map<std::string, prt_ldr_decode> ldrs{
      {"srgb", PRT_LDR_SRGB}, {"gamma2.2", PRT_LDR_GAMMA22}, {"linear", PRT_LDR_LINEAR}};
  cmd_light->add_option("--ldr", light.ldr, "8-bit decode: srgb, gamma2.2 or linear")
      ->transform(CLI::CheckedTransformer(ldrs, CLI::ignore_case))
      ->default_str("srgb");
  const std::map<std::string, prt_precision> precisions{{"float", PRT_PRECISION_FLOAT}, {"double", PRT_PRECISION_DOUBLE}};
  cmd_light->add_option("--precision", light.precision, "SH evaluation in the kernels: float or double")
      ->transform(CLI::CheckedTransformer(precisions, CLI::ignore_case))
      ->default_str("float");
  cmd_light->add_option("-o,--output", light.output, "Output file (default: stdout)");
  cmd_light->add_option("--device", light.device, "OpenCL device: cpu, gpu, P:D or part of its name (default: $PRT_DEVICE, else the first CPU)");

  CLI::App* cmd_info = app.add_subcommand("info", "List the OpenCL platforms and devices");

  if (argc > 1 && argv[1][0] != '-' && std::string(argv[1]) != "light" && std::string(argv[1]) != "info") {
    std::fprintf(stderr, "prt: error: unknown command '%s' (expected light or info; see prt --help)\n", argv[1]);
    return 1;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string msg = e.what();
    for (char& c : msg)
      if (c == '\n') c = ' ';
    std::fprintf(stderr, "prt: error: %s (see prt --help)\n", msg.c_str());
    return 1;
  }

  try {
    if (cmd_light->parsed()) return run_light(light);
    if (cmd_info->parsed()) return run_info();
  } catch (const std::exception& e) {
    std::string msg = e.what();
    const size_t nl = msg.find('\n');
    if (nl != std::string::npos) msg = msg.substr(0, nl);  // the first line; build logs follow
    std::fprintf(stderr, "prt: error: %s\n", msg.c_str());
    return 1;
  }
  return 1;
}
