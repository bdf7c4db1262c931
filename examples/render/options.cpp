#include "options.hpp"

#include <array>
#include <stdexcept>

#include "args.hpp"  // apps/common

namespace prt_render {

void add_common_options(CLI::App& app, CommonOptions& o) {
  app.add_option("--mesh", o.inputs.mesh, "The baked mesh (.obj .ply .off .stl)")->required();
  app.add_option("--light", o.inputs.light, "The light: light.txt (prt light / prt bake)")->required();
  CLI::Option* transport = app.add_option("--transport", o.inputs.transport,
                                          "The transport per vertex: the homework's transport.txt or prt's binary .prtt");
  app.add_option("--texels", o.inputs.texels,
                 "Or the transport per texel: transport_texels.exr of prt bake --texels, sampled over the mesh's UV "
                 "set of the bake (its prt.uv_set) per fragment, bilinearly")
      ->excludes(transport);
  app.add_option("--albedo", o.albedo,
                 "R[,G,B] for geometric transport (transport.txt) where the mesh gives none; colour = "
                 "albedo/pi sum L T (default 1, the homework's)");
  app.add_option("--width", o.width, "Image width in pixels (default 512; 768 with --homework-camera)")
      ->check(CLI::Range(1, 16384));
  app.add_option("--height", o.height, "Image height in pixels (default 512; 768 with --homework-camera)")
      ->check(CLI::Range(1, 16384));
  app.add_option("--eye", o.eye, "Camera position x,y,z (default: frames the mesh from the front)");
  app.add_option("--target", o.target, "Point looked at x,y,z (default: the mesh's bounding-box centre)");
  app.add_option("--up", o.up, "Camera up vector x,y,z (default 0,1,0)");
  app.add_option("--fov", o.fov, "Field of view in degrees (default 30, along --fov-axis)")
      ->check(CLI::Range(0.01, 179.0));
  app.add_option("--fov-axis", o.fov_axis, "Axis of --fov: y (vertical; the default) or x (horizontal, as nori; the default with --homework-camera)")
      ->check(CLI::IsMember({"x", "y"}));
  app.add_flag("--homework-camera", o.homework_camera,
               "The homework's prt.xml camera: eye 0,8,22, target 0,1,1, up 0,1,0, horizontal fov 20, 768x768");
  app.add_option("--rotate", o.rotate, "Turn the environment by this many degrees about +y (world up)");
  app.add_flag("--background", o.background, "Draw the environment behind the mesh (the light's SH, sum L_k Y_k(view ray))");
  app.add_option("--exposure", o.exposure, "Exposure in stops: radiance x 2^EV before the sRGB curve (default 0)");
  prt_apps::add_device_option(&app, o.inputs.device, "OpenCL device for loading the mesh (as prt --device)");
  app.add_flag("--buffer", o.force_buffer, "Order 2 through buffer textures too, instead of the homework's mat3 attributes")
      ->group("");
}

Vec3 parse_vec3(const std::string& text, const char* option) {
  const std::array<double, 3> v = prt_apps::parse_vec3(text, option);
  return {v[0], v[1], v[2]};
}

void finish_inputs(CommonOptions& o) {
  if (o.inputs.transport.empty() && o.inputs.texels.empty())
    throw std::runtime_error("no transport: give --transport FILE (per vertex) or --texels FILE.exr (per texel)");
  if (o.albedo.empty()) return;
  const std::array<float, 3> rho = prt_apps::parse_albedo(o.albedo);
  for (int c = 0; c < 3; ++c) o.inputs.albedo[c] = rho[size_t(c)];
}

void default_size(CommonOptions& o) {
  const int d = o.homework_camera ? 768 : 512;
  if (o.width == 0 && o.height == 0) o.width = o.height = d;
  else if (o.width == 0) o.width = o.height;
  else if (o.height == 0) o.height = o.width;
}

Camera make_camera(const CommonOptions& o, const Bake& bake, int width, int height) {
  Camera c = o.homework_camera ? homework_camera() : Camera{};
  c.fov_horizontal = o.fov_axis == "x" || (o.fov_axis.empty() && o.homework_camera);
  if (o.fov > 0) c.fov_deg = o.fov;
  if (!o.homework_camera) frame_bounds(c, bake.lo, bake.hi, double(width) / height);
  if (!o.eye.empty()) c.eye = parse_vec3(o.eye, "--eye");
  if (!o.target.empty()) c.target = parse_vec3(o.target, "--target");
  if (!o.up.empty()) c.up = parse_vec3(o.up, "--up");
  const Vec3 f = c.target - c.eye;
  if (length(f) < 1e-12) throw std::runtime_error("the camera's eye and target are the same point");
  if (length(cross(normalize(f), c.up)) < 1e-9)
    throw std::runtime_error("the camera's up vector is parallel to its view direction (or zero)");
  return c;
}

}  // namespace prt_render
