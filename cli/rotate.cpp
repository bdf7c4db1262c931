// `prt rotate LIGHT.txt --axis X,Y,Z --angle DEG [-o FILE]`: rotates the environment a light.txt
// describes by the right-handed rotation R about the axis, L'(w) = L(R^-1 w) (docs/rotation.md),
// and writes the rotated light.txt (stdout without -o). Needs no OpenCL device.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "common.hpp"

namespace prt_cli {

namespace {

struct Rotate final : BakeCommand {
  std::string light, axis, output;
  double angle = 0.0;

  explicit Rotate(CLI::App& app) {
    cmd = app.add_subcommand("rotate", "Rotate the environment of a light.txt (right-handed, about world axes)");
    cmd->add_option("LIGHT", light, "The homework's light.txt, any order")->required();
    cmd->add_option("--axis", axis, "Rotation axis X,Y,Z (world axes; need not be unit length)")->required();
    cmd->add_option("--angle", angle, "Angle in degrees, counterclockwise seen from the axis' tip")->required();
    cmd->add_option("-o,--output", output, "Output light.txt; - or none: stdout");
  }

  void parse_axis(double out[3]) const {
    const std::string expected = "--axis '" + axis + "': expected X,Y,Z (three numbers separated by commas)";
    std::stringstream ss(axis);
    std::string item;
    int n = 0;
    while (std::getline(ss, item, ',')) {
      char* end = nullptr;
      const double v = std::strtod(item.c_str(), &end);
      if (item.empty() || *end != '\0' || !std::isfinite(v) || n == 3) throw Failure(expected);
      out[n++] = v;
    }
    if (n != 3 || (!axis.empty() && axis.back() == ',')) throw Failure(expected);
  }

  int run() override {
    double a[3], r[9];
    parse_axis(a);
    check(prt_rotation_axis_angle(a[0], a[1], a[2], angle, r), nullptr);
    std::vector<double> rgb(3 * size_t(prt_sh_count(PRT_MAX_ORDER)));
    int order = 0;
    check(prt_light_read(nullptr, light.c_str(), rgb.data(), rgb.size(), &order), nullptr);
    rgb.resize(3 * size_t(prt_sh_count(order)));
    check(prt_sh_rotate(order, 3, r, rgb.data(), rgb.data()), nullptr);
    if (!is_stdout(output)) {
      check(prt_light_write(nullptr, rgb.data(), order, output.c_str()), nullptr);
      return 0;
    }
    const std::string text = light_text(rgb, order);
    write_stdout(text);
    return 0;
  }
};

}  // namespace

std::unique_ptr<BakeCommand> add_rotate(CLI::App& app) { return std::make_unique<Rotate>(app); }

}  // namespace prt_cli
