// The C boundary: every prt.h entry point but the bakes' and the transports' (api_bake.cpp) and
// the homework's (homework.cpp). Each one validates its arguments and runs the C++ core inside
// guard() (api/boundary.hpp), which turns exceptions into a prt_status and the context's (or the
// thread's) last error message. No exception leaves this file.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "api/boundary.hpp"
#include "api/desc.hpp"
#include "api/options.hpp"
#include "compute/engine.hpp"
#include "context/context.hpp"
#include "core/error.hpp"
#include "env/cube.hpp"
#include "env/project.hpp"
#include "image/image.hpp"
#include "io/file.hpp"
#include "io/formats.hpp"
#include "mesh/mesh.hpp"
#include "prt.h"
#include "scene/scene.hpp"
#include "sh/rotate.hpp"
#include "sh/sh.hpp"
#include "sh/window.hpp"

namespace {

using prt::api::check_desc;
using prt::api::read_desc;
using prt::api::write_desc;

using prt::api::g_thread_error;
using prt::api::guard;
using prt::api::bake_desc_of;
using prt::api::ldr_of;
using prt::api::null_handle;
using prt::api::project_options;
using prt::api::require;
using prt::api::require_order;

void copy_out(const std::vector<double>& v, double* out) { std::memcpy(out, v.data(), v.size() * sizeof(double)); }

}  // namespace

extern "C" {

PRT_API const char* prt_status_string(prt_status status) {
  // Any int may come from C: read as one, never loaded as the enum (boundary.hpp, enum_int;
  // clang's UBSan caught the switch loading 999 and -1).
  switch (prt::api::enum_int(status)) {
    case PRT_OK: return "PRT_OK";
    case PRT_ERROR_INVALID_ARGUMENT: return "PRT_ERROR_INVALID_ARGUMENT";
    case PRT_ERROR_OUT_OF_MEMORY: return "PRT_ERROR_OUT_OF_MEMORY";
    case PRT_ERROR_IO: return "PRT_ERROR_IO";
    case PRT_ERROR_BAD_INPUT: return "PRT_ERROR_BAD_INPUT";
    case PRT_ERROR_UNSUPPORTED: return "PRT_ERROR_UNSUPPORTED";
    case PRT_ERROR_DEVICE: return "PRT_ERROR_DEVICE";
    case PRT_ERROR_KERNEL_BUILD: return "PRT_ERROR_KERNEL_BUILD";
    case PRT_ERROR_EMBREE: return "PRT_ERROR_EMBREE";
    case PRT_ERROR_CANCELLED: return "PRT_ERROR_CANCELLED";
    case PRT_ERROR_OVERFLOW: return "PRT_ERROR_OVERFLOW";
    case PRT_ERROR_INTERNAL: return "PRT_ERROR_INTERNAL";
  }
  return "PRT_UNKNOWN_STATUS";
}

PRT_API const char* prt_version(void) {
#define PRT_STR2(x) #x
#define PRT_STR(x) PRT_STR2(x)
  return PRT_STR(PRT_VERSION_MAJOR) "." PRT_STR(PRT_VERSION_MINOR) "." PRT_STR(PRT_VERSION_PATCH);
}

PRT_API prt_status prt_device_count(int* count) {
  return guard(nullptr, [&] {
    require(count != nullptr, "count is NULL");
    *count = prt::compute::opencl_device_count();
  });
}

PRT_API prt_status prt_device_get(int index, prt_device_info* info) {
  return guard(nullptr, [&] {
    require(info != nullptr, "info is NULL");
    check_desc(info);
    prt_device_info full = {sizeof full};
    prt::compute::opencl_device_info(index, &full);  // checks the index
    write_desc(info, full);
  });
}

PRT_API prt_status prt_context_create(const prt_context_desc* desc, prt_context** out) {
  return guard(nullptr, [&] {
    require(out != nullptr, "out is NULL");
    *out = nullptr;
    check_desc(desc);
    prt_context_desc d = {sizeof d};
    if (desc) d = read_desc(desc);
    require(d.threads >= 0, "prt_context_desc.threads is " + std::to_string(d.threads) + " (expected >= 0)");
    *out = new prt_context(d);
  });
}

PRT_API void prt_context_destroy(prt_context* ctx) { delete ctx; }

PRT_API const char* prt_last_error(const prt_context* ctx) {
  return ctx ? ctx->last_error.c_str() : g_thread_error.c_str();
}

PRT_API prt_status prt_context_warning_count(const prt_context* ctx, size_t* count) {
  return guard(nullptr, [&] {
    require(ctx != nullptr, "ctx is NULL");
    require(count != nullptr, "count is NULL");
    *count = ctx->warnings.size();
  });
}

PRT_API prt_status prt_context_warning(const prt_context* ctx, size_t index, const char** message) {
  return guard(nullptr, [&] {
    require(ctx != nullptr, "ctx is NULL");
    require(message != nullptr, "message is NULL");
    *message = nullptr;
    require(index < ctx->warnings.size(), "warning index " + std::to_string(index) +
                                              " is out of range (the last call left " +
                                              std::to_string(ctx->warnings.size()) + ")");
    *message = ctx->warnings[index].text.c_str();
  });
}

PRT_API prt_status prt_context_warning_kind(const prt_context* ctx, size_t index, prt_warning_kind* kind) {
  return guard(nullptr, [&] {
    require(ctx != nullptr, "ctx is NULL");
    require(kind != nullptr, "kind is NULL");
    require(index < ctx->warnings.size(), "warning index " + std::to_string(index) +
                                              " is out of range (the last call left " +
                                              std::to_string(ctx->warnings.size()) + ")");
    *kind = ctx->warnings[index].kind;
  });
}

PRT_API prt_status prt_context_device(const prt_context* ctx, prt_device_info* info) {
  return guard(const_cast<prt_context*>(ctx), [&] {
    require(ctx != nullptr, "ctx is NULL");
    require(info != nullptr, "info is NULL");
    write_desc(info, const_cast<prt_context*>(ctx)->device());
  });
}

PRT_API int prt_sh_count(int order) {
  return (order < 0 || order > PRT_MAX_ORDER) ? 0 : prt::sh_count(order);
}

PRT_API prt_status prt_sh_eval(int order, double x, double y, double z, double* out) {
  return guard(nullptr, [&] {
    require_order(order);
    require(out != nullptr, "out is NULL");
    require(std::isfinite(x) && std::isfinite(y) && std::isfinite(z), "direction must be finite");
    // Scale by the largest component first, so that no square overflows or underflows.
    const double s = std::max(std::abs(x), std::max(std::abs(y), std::abs(z)));
    require(s > 0.0, "direction must be non-zero");
    x /= s, y /= s, z /= s;
    const double n = std::sqrt(x * x + y * y + z * z);
    prt::sh_eval_unit(order, x / n, y / n, z / n, out);
  });
}

PRT_API prt_status prt_env_project_cube(prt_context* ctx, const prt_image faces[6],
                                        const prt_project_desc* desc, double* out) {
  if (!ctx) return null_handle("ctx");
  return guard(ctx, [&] {
    require(faces != nullptr, "faces is NULL");
    require(out != nullptr, "out is NULL");
    prt::ProjectOptions opt = project_options(desc);
    opt.warnings = &ctx->warnings;
    prt::Image images[6];
    std::string names[6];
    for (int f = 0; f < 6; ++f) {
      names[f] = std::string("face ") + prt::kFaceNames[f];
      images[f] = prt::image_from_view(faces[f], names[f]);
    }
    copy_out(prt::project_cube(ctx->engine(), images, names, opt), out);
  });
}

PRT_API prt_status prt_env_project_latlong(prt_context* ctx, const prt_image* image,
                                           const prt_project_desc* desc, double* out) {
  if (!ctx) return null_handle("ctx");
  return guard(ctx, [&] {
    require(image != nullptr, "image is NULL");
    require(out != nullptr, "out is NULL");
    prt::ProjectOptions opt = project_options(desc, false);
    opt.warnings = &ctx->warnings;
    const std::string w = prt::latlong_aspect_warning("lat-long image", image->width, image->height);
    if (!w.empty() && image->width > 0 && image->height > 0) ctx->warnings.push_back({w, PRT_WARNING_IMAGE});
    copy_out(prt::project_latlong(ctx->engine(), prt::image_from_view(*image, "lat-long image"), opt), out);
  });
}

PRT_API prt_status prt_env_project_file(prt_context* ctx, const char* path,
                                        const prt_project_desc* desc, double* out) {
  if (!ctx) return null_handle("ctx");
  return guard(ctx, [&] {
    require(path != nullptr, "path is NULL");
    require(out != nullptr, "out is NULL");
    prt::ProjectOptions opt = project_options(desc);
    opt.warnings = &ctx->warnings;
    copy_out(prt::project_file(ctx->engine(), path, ldr_of(desc), opt), out);
  });
}

PRT_API prt_status prt_light_window(prt_context* ctx, int order, prt_window window, double width, double* light,
                                    double* weights, double* parameter) {
  if (!ctx) return null_handle("ctx");
  return guard(ctx, [&] {
    require_order(order);
    require(light != nullptr, "light is NULL");
    const prt_window w = prt::api::checked_enum(window, PRT_WINDOW_NONNEG, "window", "prt_window");
    const prt::Window win = prt::make_window(w, width, order, light, "width");
    if (w == PRT_WINDOW_NONE) {
      const std::string warning = prt::ringing_warning(light, order);
      if (!warning.empty()) ctx->warnings.push_back({warning, PRT_WARNING_RINGING});
    } else {
      prt::apply_window(light, order, win.weights);
    }
    if (weights) std::copy(win.weights.begin(), win.weights.end(), weights);
    if (parameter) *parameter = win.parameter;
  });
}

PRT_API prt_status prt_light_range(int order, const double* light, double min[3], double max[3]) {
  return guard(nullptr, [&] {
    require_order(order);
    require(light != nullptr, "light is NULL");
    require(min != nullptr && max != nullptr, "min or max is NULL");
    const prt::LightRange r = prt::light_range(light, order, nullptr);
    std::copy(r.min, r.min + 3, min);
    std::copy(r.max, r.max + 3, max);
  });
}

PRT_API prt_status prt_light_bands(int order, const double* light, double* energy, double* irradiance) {
  return guard(nullptr, [&] {
    require_order(order);
    require(light != nullptr, "light is NULL");
    prt::light_bands(light, order, energy, irradiance);
  });
}

PRT_API prt_status prt_ldr_decode_table(prt_ldr_decode ldr, int bits, float* out, size_t count) {
  return guard(nullptr, [&] {
    const int mode = prt::api::enum_int(ldr);
    require(mode == PRT_LDR_SRGB || mode == PRT_LDR_GAMMA22 || mode == PRT_LDR_LINEAR,
            "ldr " + std::to_string(mode) + " is not a prt_ldr_decode");
    require(bits == 8 || bits == 16, "bits is " + std::to_string(bits) + ", not 8 or 16");
    require(out != nullptr, "out is NULL");
    const std::vector<float>& table = prt::ldr_decode_table(prt_ldr_decode(mode), bits);
    require(count >= table.size(), "count " + std::to_string(count) + " is less than the table's " +
                                       std::to_string(table.size()) + " values");
    std::copy(table.begin(), table.end(), out);
  });
}

PRT_API prt_status prt_scene_create(prt_context* ctx, prt_scene** out) {
  if (!ctx) return null_handle("ctx");
  return guard(ctx, [&] {
    require(out != nullptr, "out is NULL");
    *out = nullptr;
    *out = new prt_scene(ctx);
  });
}

PRT_API void prt_scene_destroy(prt_scene* scene) { delete scene; }

PRT_API prt_status prt_scene_add_mesh(prt_scene* scene, const prt_mesh_desc* mesh, uint32_t* first_vertex) {
  if (!scene) return null_handle("scene");
  return guard(scene->ctx, [&] {
    require(mesh != nullptr, "mesh is NULL");
    const uint32_t first = prt::scene_add(*scene, prt::mesh_from_desc(read_desc(mesh)), "prt_mesh_desc");
    scene->mesh_sources.emplace_back();
    scene->mesh_asset_roots.emplace_back();
    if (first_vertex) *first_vertex = first;
  });
}

PRT_API prt_status prt_scene_load_mesh_with(prt_scene* scene, const char* path, const prt_mesh_load_desc* desc,
                                            uint32_t* first_vertex) {
  if (!scene) return null_handle("scene");
  return guard(scene->ctx, [&] {
    require(path != nullptr, "path is NULL");
    prt_mesh_load_desc d = {sizeof d};
    if (desc) d = read_desc(desc);
    const std::string root = d.asset_root ? d.asset_root : "";
    const uint32_t first = prt::scene_add(*scene, prt::load_mesh(path, root), path);
    // The file, absolute (a glTF's graph is read again when the bake is written as glTF), and
    // the root its references were read under.
    char* real = ::realpath(path, nullptr);
    scene->mesh_sources.emplace_back(real ? real : path);
    std::free(real);
    scene->mesh_asset_roots.push_back(root);
    if (first_vertex) *first_vertex = first;
  });
}

PRT_API prt_status prt_scene_load_mesh(prt_scene* scene, const char* path, uint32_t* first_vertex) {
  return prt_scene_load_mesh_with(scene, path, nullptr, first_vertex);
}

PRT_API prt_status prt_scene_commit(prt_scene* scene) {
  if (!scene) return null_handle("scene");
  return guard(scene->ctx, [&] { prt::scene_commit(*scene); });
}

PRT_API prt_status prt_scene_vertex_count(const prt_scene* scene, size_t* count) {
  if (!scene) return null_handle("scene");
  return guard(scene->ctx, [&] {
    require(count != nullptr, "count is NULL");
    *count = scene->vertex_count();
  });
}

PRT_API prt_status prt_scene_get_data(const prt_scene* scene, prt_scene_data* out) {
  if (!scene) return null_handle("scene");
  return guard(scene->ctx, [&] {
    require(out != nullptr, "out is NULL");
    check_desc(out);
    prt_scene_data d = {sizeof d};
    d.vertex_count = scene->vertex_count();
    d.positions = scene->positions.data();
    d.normals = scene->normals.data();
    d.albedo = scene->albedo.data();
    d.has_albedo = scene->has_albedo.data();
    d.triangle_count = scene->triangles.size() / 3;
    d.triangles = scene->triangles.data();
    d.corner_triangle_count = scene->file_corners.size() / 3;
    d.corners = scene->file_corners.data();
    d.corner_uv0 = scene->corner_uv[0].empty() ? nullptr : scene->corner_uv[0].data();
    d.corner_uv1 = scene->corner_uv[1].empty() ? nullptr : scene->corner_uv[1].data();
    write_desc(out, d);
  });
}

PRT_API prt_status prt_scene_warning_count(const prt_scene* scene, size_t* count) {
  if (!scene) return null_handle("scene");
  return guard(scene->ctx, [&] {
    require(count != nullptr, "count is NULL");
    *count = scene->warnings.size();
  });
}

PRT_API prt_status prt_scene_warning(const prt_scene* scene, size_t index, const char** message) {
  if (!scene) return null_handle("scene");
  return guard(scene->ctx, [&] {
    require(message != nullptr, "message is NULL");
    *message = nullptr;
    require(index < scene->warnings.size(),
            "warning index " + std::to_string(index) + " is out of range (the scene has " +
                std::to_string(scene->warnings.size()) + ")");
    *message = scene->warnings[index].c_str();
  });
}

PRT_API prt_status prt_light_format(const double* rgb, int order, char* buf, size_t capacity,
                                    size_t* length) {
  return guard(nullptr, [&] {
    require(rgb != nullptr, "rgb is NULL");
    require_order(order);
    const std::string text = prt::format_light(rgb, prt::sh_count(order));
    if (length) *length = text.size();
    if (!buf) return;
    require(capacity > text.size(), "capacity " + std::to_string(capacity) + " is below the " +
                                        std::to_string(text.size() + 1) + " bytes needed");
    std::memcpy(buf, text.c_str(), text.size() + 1);
  });
}

PRT_API prt_status prt_light_write(prt_context* ctx, const double* rgb, int order, const char* path) {
  return guard(ctx, [&] {
    require(rgb != nullptr, "rgb is NULL");
    require(path != nullptr, "path is NULL");
    require_order(order);
    prt::write_light_file(path, rgb, prt::sh_count(order));
  });
}

PRT_API prt_status prt_rotation_axis_angle(double x, double y, double z, double degrees, double out[9]) {
  return guard(nullptr, [&] {
    require(out != nullptr, "out is NULL");
    require(std::isfinite(x) && std::isfinite(y) && std::isfinite(z), "rotation axis must be finite");
    require(std::isfinite(degrees), "rotation angle must be finite");
    // Scale by the largest component first, so that no square overflows or underflows.
    const double s = std::max(std::abs(x), std::max(std::abs(y), std::abs(z)));
    require(s > 0.0, "rotation axis is zero");
    x /= s, y /= s, z /= s;
    const double n = std::sqrt(x * x + y * y + z * z);
    prt::rotation_axis_angle(x / n, y / n, z / n, degrees, out);
  });
}

PRT_API int prt_sh_rotation_size(int order) {
  return (order < 0 || order > PRT_MAX_ORDER) ? 0 : int(prt::sh_rotation_size(order));
}

PRT_API prt_status prt_sh_rotation_matrix(int order, const double rotation[9], double* out) {
  return guard(nullptr, [&] {
    require_order(order);
    require(out != nullptr, "out is NULL");
    double r[9];
    prt::checked_rotation(rotation, r);
    prt::sh_rotation_ir(order, r, out);
  });
}

PRT_API prt_status prt_sh_rotate(int order, int channels, const double rotation[9], const double* in,
                                 double* out) {
  return guard(nullptr, [&] {
    require_order(order);
    // Checked without building a message unless one fails: at order 2 the whole call costs a few
    // hundred nanoseconds (bench_rotate).
    if (channels < 1)
      prt::fail(PRT_ERROR_INVALID_ARGUMENT, "channels is " + std::to_string(channels) + " (expected >= 1)");
    if (!in) prt::fail(PRT_ERROR_INVALID_ARGUMENT, "in is NULL");
    if (!out) prt::fail(PRT_ERROR_INVALID_ARGUMENT, "out is NULL");
    double r[9];
    prt::checked_rotation(rotation, r);
    prt::sh_rotate_by(order, channels, r, in, out);  // no whole matrix, no per-call scratch
  });
}

PRT_API prt_status prt_light_read(prt_context* ctx, const char* path, double* rgb, size_t capacity,
                                  int* order) {
  return guard(ctx, [&] {
    require(path != nullptr, "path is NULL");
    require(order != nullptr, "order is NULL");
    int l = 0;
    const std::vector<double> v = prt::read_light(path, &l);
    *order = l;
    if (!rgb) return;
    require(capacity >= v.size(), "capacity " + std::to_string(capacity) + " is below the " +
                                      std::to_string(v.size()) + " doubles of " + path + " (order " +
                                      std::to_string(l) + ")");
    copy_out(v, rgb);
  });
}

}  // extern "C"
