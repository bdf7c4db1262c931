#include "env/project.hpp"

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <filesystem>

#include "core/checked.hpp"
#include "core/error.hpp"
#include "env/cube.hpp"
#include "sh/sh.hpp"

namespace fs = std::filesystem;

namespace prt {

namespace {

// Each work-item sums at least this many texels, and all partial sums together stay under
// kPartialBudget bytes; the split depends on the sizes only, never on the device's threads.
constexpr size_t kMinTexelsPerItem = 1024;
constexpr size_t kPartialBudget = size_t(32) << 20;

struct Split {
  size_t items;
  size_t per_item;
};

Split split_texels(size_t texels, size_t bytes_per_item) {
  size_t items = (texels + kMinTexelsPerItem - 1) / kMinTexelsPerItem;
  items = std::max<size_t>(1, std::min(items, kPartialBudget / bytes_per_item));
  const size_t per_item = (texels + items - 1) / items;
  return {(texels + per_item - 1) / per_item, per_item};
}

void check_order(int order) {
  if (order < 0 || order > PRT_MAX_ORDER)
    fail(PRT_ERROR_INVALID_ARGUMENT, "order " + std::to_string(order) + " is outside [0, " +
                                         std::to_string(PRT_MAX_ORDER) + "]");
}

bool use_double(const cl::Runtime& rt, prt_precision p) {
  if (p == PRT_PRECISION_FLOAT) return false;
  if (p != PRT_PRECISION_DOUBLE)
    fail(PRT_ERROR_INVALID_ARGUMENT, "precision " + std::to_string(int(p)) + " is not a prt_precision");
  if (!rt.has_fp64())
    fail(PRT_ERROR_UNSUPPORTED, "precision double needs a device with cl_khr_fp64");
  return true;
}

// The texel solid angles (computed in double on the host) in the kernel's REAL: rounding them
// to float would cap a double projection at 2^-24 relative.
cl::Mem solid_angle_buffer(const cl::Runtime& rt, const std::vector<double>& sa, bool dbl) {
  if (dbl) return rt.buffer(CL_MEM_READ_ONLY, sa.size() * sizeof(double), sa.data());
  const std::vector<float> f(sa.begin(), sa.end());
  return rt.buffer(CL_MEM_READ_ONLY, f.size() * sizeof(float), f.data());
}

cl::Mem recurrence_buffer(const cl::Runtime& rt, int order, bool dbl) {
  const std::vector<double> rec = sh_recurrence(order);
  if (dbl) return rt.buffer(CL_MEM_READ_ONLY, rec.size() * sizeof(double), rec.data());
  const std::vector<float> f(rec.begin(), rec.end());
  return rt.buffer(CL_MEM_READ_ONLY, f.size() * sizeof(float), f.data());
}

// Runs a projection kernel whose arguments up to `first_free` are set, and adds the
// work-items' partial sums in double, in item order.
std::vector<double> reduce(const cl::Runtime& rt, cl::Kernel& k, cl_uint first_free, size_t texels,
                           int order, bool dbl) {
  const size_t coeffs = 3 * size_t(sh_count(order));
  const size_t slots = rt.has_fp64() ? 1 : 2;
  const size_t acc_size = rt.has_fp64() ? sizeof(double) : sizeof(float);
  const Split split = split_texels(texels, slots * coeffs * acc_size);
  const size_t partial_bytes = checked_mul(split.items, slots * coeffs * acc_size, "partial sums");
  cl::Mem partial = rt.buffer(CL_MEM_WRITE_ONLY, partial_bytes);
  cl::Mem rec = recurrence_buffer(rt, order, dbl);
  cl::set_arg(k, first_free, cl_int(order));
  cl::set_arg(k, first_free + 1, cl_long(split.per_item));
  cl::set_arg(k, first_free + 2, rec);
  cl::set_arg(k, first_free + 3, partial);
  // On CPUs a work-group of one work-item: the kernel vectorises across texels itself, and
  // larger groups would multiply the private sums on the worker threads' stacks.
  rt.run(k, split.items, rt.is_cpu() ? 1 : 0);

  std::vector<double> out(coeffs, 0.0);
  if (rt.has_fp64()) {
    std::vector<double> host(split.items * coeffs);
    rt.read(partial, partial_bytes, host.data());
    for (size_t i = 0; i < split.items; ++i)
      for (size_t c = 0; c < coeffs; ++c) out[c] += host[i * coeffs + c];
  } else {
    std::vector<float> host(split.items * 2 * coeffs);
    rt.read(partial, partial_bytes, host.data());
    for (size_t i = 0; i < split.items; ++i)
      for (size_t c = 0; c < coeffs; ++c)
        out[c] += double(host[i * 2 * coeffs + c]) - double(host[i * 2 * coeffs + coeffs + c]);
  }
  return out;
}

const char* kernel_name(const char* base, bool dbl, std::string& storage) {
  storage = std::string(base) + (dbl ? "_d" : "_f");
  return storage.c_str();
}

}  // namespace

std::vector<double> project_cube(const cl::Runtime& rt, const Image faces[6],
                                 const std::string names[6], const ProjectOptions& opt) {
  check_order(opt.order);
  if (opt.layout != PRT_LAYOUT_GL && opt.layout != PRT_LAYOUT_GAMES202)
    fail(PRT_ERROR_INVALID_ARGUMENT, "layout " + std::to_string(int(opt.layout)) + " is not a prt_cube_layout");
  const bool dbl = use_double(rt, opt.precision);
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

  cl::Mem rgb_buf = rt.buffer(CL_MEM_READ_ONLY, rgb.size() * sizeof(float), rgb.data());
  cl::Mem sa_buf = solid_angle_buffer(rt, sa, dbl);
  cl::Mem axes_buf = rt.buffer(CL_MEM_READ_ONLY, axes.size() * sizeof(float), axes.data());
  std::string name;
  cl::Kernel k = rt.kernel(kernel_name("project_cube", dbl, name), opt.order);
  cl::set_arg(k, 0, rgb_buf);
  cl::set_arg(k, 1, sa_buf);
  cl::set_arg(k, 2, axes_buf);
  cl::set_arg(k, 3, cl_int(w));
  return reduce(rt, k, 4, texels, opt.order, dbl);
}

std::vector<double> project_latlong(const cl::Runtime& rt, const Image& image,
                                    const ProjectOptions& opt) {
  check_order(opt.order);
  const bool dbl = use_double(rt, opt.precision);
  const size_t texels = checked_mul(size_t(image.width), size_t(image.height), "lat-long image");
  const std::vector<double> sa = latlong_row_solid_angles(image.width, image.height);
  cl::Mem rgb_buf = rt.buffer(CL_MEM_READ_ONLY, image.rgb.size() * sizeof(float), image.rgb.data());
  cl::Mem sa_buf = solid_angle_buffer(rt, sa, dbl);
  std::string name;
  cl::Kernel k = rt.kernel(kernel_name("project_latlong", dbl, name), opt.order);
  cl::set_arg(k, 0, rgb_buf);
  cl::set_arg(k, 1, sa_buf);
  cl::set_arg(k, 2, cl_int(image.width));
  cl::set_arg(k, 3, cl_int(image.height));
  return reduce(rt, k, 4, texels, opt.order, dbl);
}

namespace {

bool is_image_extension(std::string ext) {
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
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

std::vector<double> project_file(const cl::Runtime& rt, const std::string& path,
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
    return project_cube(rt, faces, names, opt);
  }
  const Image image = load_image(path, ldr);
  const std::string w = latlong_aspect_warning(path, image.width, image.height);
  if (!w.empty() && opt.warnings) opt.warnings->push_back(w);
  return project_latlong(rt, image, opt);
}

std::string latlong_aspect_warning(const std::string& name, int width, int height) {
  if (int64_t(width) == 2 * int64_t(height)) return {};  // 64-bit: heights up to INT_MAX reach here
  return name + " is " + std::to_string(width) + "x" + std::to_string(height) +
         ": a lat-long image's width is twice its height (projected as given: each texel spans "
         "2pi/width by pi/height)";
}

}  // namespace prt
