// Shared by the command-line tool's subcommands.
#pragma once

#include <CLI/CLI.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "args.hpp"  // apps/common
#include "prt.hpp"

namespace prt_cli {

struct Failure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline prt::Context make_context(const std::string& device) { return prt::Context(device); }

// The warnings the last call on ctx left (a lat-long image that is not 2:1), one line each.
inline void print_context_warnings(const prt::Context& ctx) {
  for (const std::string& w : ctx.warnings()) std::fprintf(stderr, "prt: warning: %s\n", w.c_str());
}

// `-o FILE` for a text output: "-" (or no -o) is stdout, written through stdio and checked when
// the tool ends (cli_main.hpp); anything else goes through the library's output rule.
inline bool is_stdout(const std::string& output) { return output.empty() || output == "-"; }

// Writes text to stdout; a failed write is an error naming stdout and the reason (a later
// fflush may no longer know it: stdio drops the buffer after a failed write).
inline void write_stdout(const std::string& text) {
  errno = 0;
  if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size() || std::fflush(stdout) != 0)
    throw Failure(std::string("stdout: cannot write: ") + std::strerror(errno ? errno : EIO));
}

// The light.txt text of coefficients rgb[3k + c].
inline std::string light_text(const std::vector<double>& rgb, int order) { return prt::light_text(rgb, order); }

// Options shared by `light` and `bake`: how an environment map is read.
struct EnvOptions {
  prt_cube_layout layout = PRT_LAYOUT_GL;
  prt_ldr_decode ldr = PRT_LDR_SRGB;
  prt_precision precision = PRT_PRECISION_FLOAT;
};

inline void add_env_options(CLI::App* cmd, EnvOptions& o) {
  static const std::map<std::string, prt_cube_layout> layouts{{"gl", PRT_LAYOUT_GL}, {"games202", PRT_LAYOUT_GAMES202}};
  static const std::map<std::string, prt_ldr_decode> ldrs{
      {"srgb", PRT_LDR_SRGB}, {"gamma2.2", PRT_LDR_GAMMA22}, {"linear", PRT_LDR_LINEAR}};
  static const std::map<std::string, prt_precision> precisions{{"float", PRT_PRECISION_FLOAT}, {"double", PRT_PRECISION_DOUBLE}};
  cmd->add_option("--layout", o.layout, "Cube-map face layout: gl or games202")
      ->transform(CLI::CheckedTransformer(layouts, CLI::ignore_case));
  cmd->add_option("--ldr", o.ldr, "8-bit decode: srgb, gamma2.2 or linear")
      ->transform(CLI::CheckedTransformer(ldrs, CLI::ignore_case));
  cmd->add_option("--precision", o.precision, "SH evaluation in the kernels: float or double")
      ->transform(CLI::CheckedTransformer(precisions, CLI::ignore_case))
      ->default_str("float");
}

// The folder and file name of an output path ("report.json" is ./report.json).
inline std::pair<std::string, std::string> split_path(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return {".", path};
  return {slash == 0 ? "/" : path.substr(0, slash), path.substr(slash + 1)};
}

// --window and --window-width, shared by `light` and `bake` (docs/lighting.md).
struct WindowOptions {
  prt_window window = PRT_WINDOW_NONE;
  double width = 0;
};

inline void add_window_options(CLI::App* cmd, WindowOptions& o, const std::string& what) {
  static const std::map<std::string, prt_window> windows{
      {"none", PRT_WINDOW_NONE}, {"hann", PRT_WINDOW_HANN}, {"lanczos", PRT_WINDOW_LANCZOS}, {"nonneg", PRT_WINDOW_NONNEG}};
  cmd->add_option("--window", o.window, what + ": none, hann, lanczos or nonneg (docs/lighting.md)")
      ->transform(CLI::CheckedTransformer(windows, CLI::ignore_case))
      ->default_str("none");
  cmd->add_option("--window-width", o.width, "hann and lanczos: the width W (default: the order)")
      ->check(CLI::NonNegativeNumber);
}

inline void check_window_options(const WindowOptions& o) {
  if (o.width != 0 && o.window != PRT_WINDOW_HANN && o.window != PRT_WINDOW_LANCZOS)
    throw Failure("--window-width is for --window hann or lanczos");
}

// Registers `bake` on app; returns a callable that runs it once parsed.
struct BakeCommand {
  CLI::App* cmd = nullptr;
  virtual ~BakeCommand() = default;
  virtual int run() = 0;
};
std::unique_ptr<BakeCommand> add_bake(CLI::App& app, std::string& device);

}  // namespace prt_cli
