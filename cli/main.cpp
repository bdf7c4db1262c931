// prt: the command-line tool. `prt light` projects an environment onto SH and writes the
// homework's light.txt (cli/light.cpp); `prt bake` bakes per-vertex transport; `prt rotate` rotates a light.txt's
// environment (cli/rotate.cpp); `prt info` lists the OpenCL devices. Errors: one line on stderr,
// exit 1, no partial output file.
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "cli_main.hpp"
#include "common.hpp"

using namespace prt_cli;
using prt_apps::parse_args;
using prt_apps::run_reporting_errors;

namespace prt_cli {
std::unique_ptr<BakeCommand> add_rotate(CLI::App& app);  // cli/rotate.cpp
std::unique_ptr<BakeCommand> add_light(CLI::App& app, std::string& device);  // cli/light.cpp
}

namespace {

int run_info() {
  std::printf("prt %s, SH orders 0..%d\n", prt_version(), PRT_MAX_ORDER);
  int count = 0;
  prt::check(prt_device_count(&count));
  if (count == 0) {  // the same diagnosis as a bake's error: what is missing, and what brings it
    prt::Context ctx;
    ctx.device();  // throws prt::Error with what is missing
    throw Failure("no OpenCL devices");
  }
  for (int i = 0; i < count; ++i) {
    prt_device_info info = {sizeof info};
    prt::check(prt_device_get(i, &info));
    std::printf("%d:%d  %s / %s  [%s, %d compute units, fp64 %s]\n", info.platform_index,
                info.device_index, info.platform_name, info.device_name,
                info.is_cpu ? "cpu" : "non-cpu", info.compute_units, info.has_fp64 ? "yes" : "no");
  }
  // The host reference engine (--device host, PRT_DEVICE=host), always there.
  prt::Context host("host");
  const prt_device_info info = host.device();
  std::printf("host  %s / %s  [cpu, %d compute units, fp64 yes]\n", info.platform_name, info.device_name,
              info.compute_units);
  return 0;
}

}  // namespace

// SIGINT, SIGTERM, SIGHUP: remove this run's temporary files, say so on one line, exit 128+N.
bool g_stderr_tty = false;
extern "C" void on_signal(int sig) {
  prt_remove_temporaries();
  const char* msg = sig == SIGINT ? "prt: error: interrupted (SIGINT)\n"
                    : sig == SIGTERM ? "prt: error: interrupted (SIGTERM)\n"
                                     : "prt: error: interrupted (SIGHUP)\n";
  if (g_stderr_tty) (void)!write(2, "\n", 1);
  (void)!write(2, msg, std::strlen(msg));
  _exit(128 + sig);
}

void install_signal_handlers() {
  g_stderr_tty = isatty(2) != 0;
  struct sigaction sa = {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&sa.sa_mask, sig);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);
}

int main(int argc, char** argv) {
  install_signal_handlers();
  CLI::App app{"prt: Precomputed Radiance Transfer baker (see README.md)", "prt"};
  app.require_subcommand(1);
  app.set_version_flag("--version", prt_version());
  std::string device;
  app.add_option("--device", device,
                 "OpenCL device: cpu, gpu, P:D or part of its name, or host (default: $PRT_DEVICE, else the first CPU)");

  std::unique_ptr<BakeCommand> light = add_light(app, device);
  std::unique_ptr<BakeCommand> bake = add_bake(app, device);
  std::unique_ptr<BakeCommand> rotate = add_rotate(app);
  CLI::App* cmd_info = app.add_subcommand("info", "List the OpenCL platforms and devices");

  if (argc > 1 && argv[1][0] != '-' && std::string(argv[1]) != "light" && std::string(argv[1]) != "bake" &&
      std::string(argv[1]) != "rotate" && std::string(argv[1]) != "info") {
    std::fprintf(stderr, "prt: error: unknown command '%s' (expected light, bake, rotate or info; see prt --help)\n", argv[1]);
    return 1;
  }
  if (const int status = parse_args(app, argc, argv, "prt"); status >= 0) return status;
  return run_reporting_errors("prt", [&]() -> int {
    if (light->cmd->parsed()) return light->run();
    if (bake->cmd->parsed()) return bake->run();
    if (rotate->cmd->parsed()) return rotate->run();
    if (cmd_info->parsed()) return run_info();
    return 1;  // no subcommand (CLI11 requires one)
  });
}
