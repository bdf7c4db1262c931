// `prt light ENV`: projects an environment onto SH and writes the homework's light.txt
// (docs/lighting.md). --window damps ringing, --bands prints the energy per band, --order auto
// picks the smallest order whose truncation error meets --target-error, --report writes JSON.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common.hpp"
#include "report.hpp"

namespace prt_cli {

namespace {

std::string fmt(const char* format, double v) { return printf_string(format, v); }

// sqrt(sum_{l > order} E_l / sum_l E_l) of the band energies E_l (summed over RGB) of `full`.
double truncation_error(const std::vector<double>& energy, int order) {
  double total = 0, tail = 0;
  for (size_t k = 0; k < energy.size(); ++k) {
    total += energy[k];
    if (int(k / 3) > order) tail += energy[k];
  }
  return total > 0 ? std::sqrt(tail / total) : 0.0;
}

std::string bands_table(const std::vector<double>& rgb, int order) {
  std::vector<double> e(3 * size_t(order + 1)), irr(e.size());
  prt::check(prt_light_bands(order, rgb.data(), e.data(), irr.data()));
  double te = 0, ti = 0;
  for (size_t k = 0; k < e.size(); ++k) te += e[k], ti += irr[k];
  std::string out =
      "# prt light --bands: per band l, the light's energy sum_m L_lm^2 per channel and its cumulative fraction\n"
      "# (of all channels), then a diffuse receiver's irradiance energy sum_m (A_l L_lm)^2 (clamped cosine A_l;\n"
      "# none in bands 3, 5, 7, ...) and its cumulative fraction. docs/lighting.md\n"
      "# l energy_R energy_G energy_B cumulative irradiance_R irradiance_G irradiance_B cumulative\n";
  double ce = 0, ci = 0;
  for (int l = 0; l <= order; ++l) {
    out += std::to_string(l);
    for (int c = 0; c < 3; ++c) out += fmt(" %.6e", e[3 * l + c]), ce += e[3 * l + c];
    out += fmt(" %.6f", te > 0 ? ce / te : 1.0);
    for (int c = 0; c < 3; ++c) out += fmt(" %.6e", irr[3 * l + c]), ci += irr[3 * l + c];
    out += fmt(" %.6f", ti > 0 ? ci / ti : 1.0) + "\n";
  }
  return out;
}

struct Light final : BakeCommand {
  std::string& device;
  std::string env, order_text = "2", output, report;
  EnvOptions env_options;
  WindowOptions window;
  double target_error = 0;
  int max_order = 16;
  bool bands = false;
  CLI::Option* target_opt = nullptr;
  CLI::Option* max_opt = nullptr;
  const std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();

  Light(CLI::App& app, std::string& dev) : device(dev) {
    cmd = app.add_subcommand("light", "Project an environment map onto SH; write light.txt");
    cmd->add_option("ENV", env, "Cube-map folder (posx..negz images) or lat-long .exr/.hdr")->required();
    cmd->add_option("--order,-l", order_text,
                    "Highest SH band L, (L+1)^2 coefficients; or auto (needs --target-error)")
        ->capture_default_str();
    target_opt = cmd->add_option("--target-error", target_error,
                                 "With --order auto: the largest relative truncation error allowed, in the light's L2 norm "
                                 "against a projection at --max-order")
                     ->check(CLI::PositiveNumber);
    max_opt = cmd->add_option("--max-order", max_order, "The reference order of --order auto and of the report's truncation_error")
                  ->check(CLI::Range(0, PRT_MAX_ORDER))
                  ->capture_default_str();
    add_window_options(cmd, window, "Band window against ringing");
    cmd->add_flag("--bands", bands, "Print the energy per band (light and diffuse irradiance) to stdout");
    cmd->add_option("--report", report, "Also write a JSON report (order, window, truncation error; docs/formats.md)");
    add_env_options(cmd, env_options);
    cmd->add_option("-o,--output", output, "Output file; - or none: stdout (with --bands: no light.txt unless given)");
    cmd->add_option("--device", device, "OpenCL device (as prt's --device)");
  }

  prt_project_desc desc(int order) const {
    prt_project_desc d = {sizeof d};
    d.order = order;
    d.layout = env_options.layout;
    d.ldr = env_options.ldr;
    d.precision = env_options.precision;
    return d;
  }

  int run() override {
    const bool is_auto = order_text == "auto";
    int order = 0;
    if (!is_auto) {
      size_t used = 0;
      try {
        order = std::stoi(order_text, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != order_text.size() || order < 0 || order > PRT_MAX_ORDER)
        throw Failure("--order '" + order_text + "': expected an integer in [0, " + std::to_string(PRT_MAX_ORDER) +
                      "] or auto");
      if (*target_opt) throw Failure("--target-error needs --order auto");
    } else if (!*target_opt) {
      throw Failure("--order auto needs --target-error E (the relative truncation error allowed, e.g. 1e-3)");
    }
    check_window_options(window);
    if (bands && output == "-") throw Failure("--bands prints its table to stdout: give light.txt another -o FILE");

    prt::Context ctx = make_context(device);
    // The reference projection at --max-order (window none; its warnings are the final one's too).
    double trunc = NAN;
    if (is_auto || !report.empty()) {
      const int ref_order = is_auto ? max_order : std::max(order, max_order);
      const std::vector<double> ref = ctx.project_file(env, desc(ref_order));
      std::vector<double> e(3 * size_t(ref_order + 1));
      prt::check(prt_light_bands(ref_order, ref.data(), e.data(), nullptr));
      if (is_auto) {
        order = ref_order;
        for (int l = 0; l <= ref_order; ++l)
          if (truncation_error(e, l) <= target_error) {
            order = l;
            break;
          }
      }
      if (order < ref_order) trunc = truncation_error(e, order);
      else if (order == ref_order && is_auto) trunc = 0;
    }

    // Warnings go to stderr once the outputs are written (an error is one line on its own).
    std::vector<double> rgb = ctx.project_file(env, desc(order));
    // The projection's warnings but its ringing one: the CLI checks the light it writes instead.
    std::vector<std::string> warnings;
    const std::vector<std::string> found = ctx.warnings();
    const std::vector<prt_warning_kind> kinds = ctx.warning_kinds();
    for (size_t i = 0; i < found.size(); ++i)
      if (kinds[i] != PRT_WARNING_RINGING) warnings.push_back(found[i]);
    std::vector<double> weights(order + 1);
    double parameter = 0;
    prt::check(prt_light_window(ctx.get(), order, window.window, window.width, rgb.data(), weights.data(), &parameter),
               ctx.get());
    for (const std::string& w : ctx.warnings()) warnings.push_back(w);  // the light written rings (none)

    // The report is staged first and moved into place after light.txt: no partial output.
    std::unique_ptr<prt::OutputSet> staged;
    if (!report.empty()) staged = stage_report(rgb, order, is_auto, trunc, weights, parameter);
    if (bands) {
      write_stdout(bands_table(rgb, order));
      if (!output.empty()) prt::check(prt_light_write(ctx.get(), rgb.data(), order, output.c_str()), ctx.get());
    } else if (!is_stdout(output)) {
      prt::check(prt_light_write(ctx.get(), rgb.data(), order, output.c_str()), ctx.get());
    } else {
      write_stdout(light_text(rgb, order));
    }
    if (staged) staged->commit();
    for (const std::string& w : warnings) std::fprintf(stderr, "prt: warning: %s\n", w.c_str());
    if (is_auto) {
      std::string line = "prt: light order " + std::to_string(order) + " (auto): truncation error " +
                         fmt("%.2e", trunc) + fmt(", target %.3g", target_error) + ", against order " +
                         std::to_string(max_order);
      if (order == max_order && max_order > 0)
        line += "; the target is not met below --max-order, which bounds the order (raise it to look further)";
      std::fprintf(stderr, "%s\n", line.c_str());
    }
    return 0;
  }

  std::unique_ptr<prt::OutputSet> stage_report(const std::vector<double>& rgb, int order, bool is_auto, double trunc,
                                               const std::vector<double>& weights, double parameter) const {
    JsonObject j;
    j.string("command", "light");
    j.string("env", env);
    j.integer("order", order);
    j.string("order_mode", is_auto ? "auto" : "fixed");
    j.integer("max_order", max_order);
    if (is_auto) j.number("target_error", target_error);
    else j.null("target_error");
    if (std::isnan(trunc)) j.null("truncation_error");  // a fixed order at or above --max-order
    else j.number("truncation_error", trunc);
    j.string("truncation_metric", "sqrt(sum_{l>order} sum_m sum_c L_lmc^2 / sum_{l<=max_order} sum_m sum_c L_lmc^2), unwindowed");
    window_json(j, window.window, parameter);
    std::string w = "[";
    for (size_t l = 0; l < weights.size(); ++l) w += (l ? ", " : "") + printf_string("%.17g", weights[l]);
    j.raw("window_weights", w + "]");
    double lo[3], hi[3];
    prt::check(prt_light_range(order, rgb.data(), lo, hi));
    std::string r = "[";
    for (int c = 0; c < 3; ++c) r += (c ? ", " : "") + (hi[c] > 0 ? printf_string("%.17g", lo[c] / hi[c]) : std::string("null"));
    j.raw("min_over_max", r + "]");
    j.number("seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
    const auto [folder, name] = split_path(report);
    if (name.empty() || name == "." || name == "..") throw Failure("--report '" + report + "': expected a file name, not a folder");
    auto set = std::make_unique<prt::OutputSet>(nullptr, folder);
    write_staged(set->stage(name), j.text(), report);
    return set;
  }
};

}  // namespace

std::unique_ptr<BakeCommand> add_light(CLI::App& app, std::string& device) {
  return std::make_unique<Light>(app, device);
}

}  // namespace prt_cli
