// Command-line options shared by prt-render and prt-view (CLI11).
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "bake.hpp"
#include "camera.hpp"

namespace prt_render {

struct CommonOptions {
  BakeInputs inputs;
  std::string albedo;  // "r[,g,b]"
  int width = 0, height = 0;  // 0 = default
  std::string eye, target, up;  // "x,y,z"
  double fov = 0;               // 0 = default
  std::string fov_axis;  // "x" or "y"; "" = y, or x with --homework-camera
  bool homework_camera = false;
  double rotate = 0;
  bool background = false;
  double exposure = 0;  // stops
  bool force_buffer = false;
};

void add_common_options(CLI::App& app, CommonOptions& o);

// Parses "x,y,z"; throws std::runtime_error naming the option.
Vec3 parse_vec3(const std::string& text, const char* option);

// Checks that a transport is given (--transport or --texels) and parses --albedo into the
// inputs; throws std::runtime_error.
void finish_inputs(CommonOptions& o);

// The default size (512 x 512; the homework's 768 x 768 with --homework-camera) where not given.
void default_size(CommonOptions& o);

// The camera: framing the mesh (or the homework's with --homework-camera), then the overrides.
Camera make_camera(const CommonOptions& o, const Bake& bake, int width, int height);

}  // namespace prt_render
