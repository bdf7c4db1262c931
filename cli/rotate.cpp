// `prt rotate LIGHT.txt --axis X,Y,Z --angle DEG [-o FILE]`: rotates the environment a light.txt
// describes by the right-handed rotation R about the axis, L'(w) = L(R^-1 w) (docs/rotation.md),
// and writes the rotated light.txt (stdout without -o). Needs no OpenCL device.
#include <array>
#include <cstdio>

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

  int run() override {
    const std::array<double, 3> a = prt_apps::parse_vec3(axis, "--axis");
    double r[9];
    prt::check(prt_rotation_axis_angle(a[0], a[1], a[2], angle, r));
    std::vector<double> rgb(3 * size_t(prt_sh_count(PRT_MAX_ORDER)));
    int order = 0;
    prt::check(prt_light_read(nullptr, light.c_str(), rgb.data(), rgb.size(), &order));
    rgb.resize(3 * size_t(prt_sh_count(order)));
    prt::check(prt_sh_rotate(order, 3, r, rgb.data(), rgb.data()));
    if (!is_stdout(output)) {
      prt::check(prt_light_write(nullptr, rgb.data(), order, output.c_str()));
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
