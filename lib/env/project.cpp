#include "env/project.hpp"

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <filesystem>

#include "common/text.hpp"
#include "core/checked.hpp"
#include "core/error.hpp"
#include "env/cube.hpp"
#include "sh/sh.hpp"
#include "sh/window.hpp"

namespace fs = std::filesystem;

namespace prt {

namespace {

void check_order(int order) {
  if (order < 0 || order > PRT_MAX_ORDER)
    fail(PRT_ERROR_INVALID_ARGUMENT, "order " + std::to_string(order) + " is outside [0, " +
                                         std::to_string(PRT_MAX_ORDER) + "]");
}

bool use_double(const compute::Engine& engine, prt_precision p) {
  if (p == PRT_PRECISION_FLOAT) return false;
  if (p != PRT_PRECISION_DOUBLE)
    fail(PRT_ERROR_INVALID_ARGUMENT, "precision " + std::to_string(int(p)) + " is not a prt_precision");
  if (!engine.has_fp64())
    fail(PRT_ERROR_UNSUPPORTED, "precision double needs a device with cl_khr_fp64");
  return true;
}

// The window (checked before the sums, so a bad width fails fast), then the ringing check.
void checked_window(const ProjectOptions& opt) { check_window(opt.window, opt.window_width); }

std::vector<double> finish(std::vector<double> light, const ProjectOptions& opt) {
  if (opt.window == PRT_WINDOW_NONE) {
    const std::string w = ringing_warning(light.data(), opt.order);
    if (!w.empty() && opt.warnings) opt.warnings->push_back({w, PRT_WARNING_RINGING});
    return light;
  }
  apply_window(light.data(), opt.order, make_window(opt.window, opt.window_width, opt.order, light.data()).weights);
  return light;
}

}  // namespace

std::vector<double> project_cube(const compute::Engine& engine, const Image faces[6],
                                 const std::string names[6], const ProjectOptions& opt) {
  check_order(opt.order);
  if (opt.layout != PRT_LAYOUT_GL && opt.layout != PRT_LAYOUT_GAMES202)
    fail(PRT_ERROR_INVALID_ARGUMENT, "layout " + std::to_string(int(opt.layout)) + " is not a prt_cube_layout");
  const bool dbl = use_double(engine, opt.precision);
  checked_window(opt);
  const int w = faces[0].width;
  for (int f = 0; f < 6; ++f) {
    if (faces[f].width != faces[f].height)
      fail(PRT_ERROR_BAD_INPUT, names[f] + ": cube face is " + std::to_string(faces[f].width) + "x" +
                                    std::to_string(faces[f].height) + ", not square");
    if (faces[f].width != w)
      fail(PRT_ERROR_BAD_INPUT, names[f] + ": cube face is " + std::to_string(faces[f].width) + "x" +
                                    std::to_string(faces[f].height) + " but " + names[0] + " is " +
                                    std::to_string(w) + "x" + std::to_string(w));
  }
  const size_t face_texels = checked_mul(size_t(w), size_t(w), "cube face");
  const size_t texels = checked_mul(face_texels, 6, "cube map");
  std::vector<float> rgb(checked_mul(texels, 3, "cube map"));
  for (int f = 0; f < 6; ++f)
    std::copy(faces[f].rgb.begin(), faces[f].rgb.end(), rgb.begin() + f * face_texels * 3);
  const std::vector<double> sa = cube_solid_angles(w);
  std::vector<float> axes(54);
  for (int f = 0; f < 6; ++f) {
    const auto a = cube_axes(opt.layout, f);
    std::copy(a.begin(), a.end(), axes.begin() + 9 * f);
  }
  return finish(engine.project_cube({rgb.data(), sa.data(), axes.data(), w}, opt.order, dbl), opt);
}

std::vector<double> project_latlong(const compute::Engine& engine, const Image& image,
                                    const ProjectOptions& opt) {
  check_order(opt.order);
  const bool dbl = use_double(engine, opt.precision);
  checked_window(opt);
  checked_mul(size_t(image.width), size_t(image.height), "lat-long image");
  const std::vector<double> sa = latlong_row_solid_angles(image.width, image.height);
  return finish(engine.project_latlong({image.rgb.data(), sa.data(), image.width, image.height}, opt.order, dbl),
                opt);
}

namespace {

bool is_image_extension(std::string ext) {
  ext = to_lower(ext);
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".hdr" || ext == ".exr";
}

// The one file in `dir` named `face` with an image extension.
std::string find_face(const fs::path& dir, const std::string& face) {
  std::string found;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const fs::path p = entry.path();
    if (p.stem() != face || !is_image_extension(p.extension().string())) continue;
    if (!found.empty())
      fail(PRT_ERROR_BAD_INPUT, dir.string() + ": two images for face " + face + " (" +
                                    fs::path(found).filename().string() + " and " +
                                    p.filename().string() + ")");
    found = p.string();
  }
  if (ec) fail(PRT_ERROR_IO, dir.string() + ": cannot list folder (" + ec.message() + ")");
  if (found.empty())
    fail(PRT_ERROR_IO, dir.string() + ": no " + face + " image (.jpg .png .hdr .exr) in the cube-map folder");
  return found;
}

}  // namespace

std::vector<double> project_file(const compute::Engine& engine, const std::string& path,
                                 prt_ldr_decode ldr, const ProjectOptions& opt) {
  check_order(opt.order);
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) fail(PRT_ERROR_IO, path + ": no such file or folder");
  if (fs::is_directory(st)) {
    Image faces[6];
    std::string names[6];
    for (int f = 0; f < 6; ++f) {
      names[f] = find_face(path, kFaceNames[f]);
      faces[f] = load_image(names[f], ldr);
    }
    return project_cube(engine, faces, names, opt);
  }
  const Image image = load_image(path, ldr);
  const std::string w = latlong_aspect_warning(path, image.width, image.height);
  if (!w.empty() && opt.warnings) opt.warnings->push_back({w, PRT_WARNING_IMAGE});
  return project_latlong(engine, image, opt);
}

std::string latlong_aspect_warning(const std::string& name, int width, int height) {
  if (int64_t(width) == 2 * int64_t(height)) return {};  // 64-bit: heights up to INT_MAX reach here
  return name + " is " + std::to_string(width) + "x" + std::to_string(height) +
         ", not 2:1 as a lat-long image is (its width twice its height); projected as given, each "
         "texel spanning 2pi/width by pi/height";
}

}  // namespace prt
