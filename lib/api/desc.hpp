// Descriptor sizes for the C boundary (lib/api/api.cpp). Internal to the shared library.
#pragma once

#include <cstddef>
#include <cstring>
#include <string>

#include "core/error.hpp"
#include "prt.h"

namespace prt::api {

// Descriptor sizes (prt.h's header comment). A caller built against an older prt.h passes its
// own, smaller sizeof: any size from sizeof(size_t) to today's sizeof that ends on a field
// boundary (the start or the end of a field, or sizeof itself) is accepted; the fields it does
// not cover read as their zero defaults, and out-structs are written only within it. The
// boundaries come from one table per struct, from offsetof, so padding is what the compiler
// made it.
struct DescField {
  size_t begin, end, align;
};
#define PRT_DESC_FIELD(T, f) DescField{offsetof(T, f), offsetof(T, f) + sizeof(T::f), alignof(decltype(T::f))}

template <typename Desc>
struct DescLayout;
#define PRT_DESC_STR_(x) #x
#define PRT_DESC_STR(x) PRT_DESC_STR_(x)
#define PRT_DESC_LAYOUT(T, ...)                               \
  template <>                                                 \
  struct DescLayout<T> {                                      \
    static constexpr const char* name = PRT_DESC_STR(T);      \
    static constexpr DescField fields[] = {__VA_ARGS__};      \
  }
#define F_(f) PRT_DESC_FIELD(S_, f)
#define S_ prt_device_info
PRT_DESC_LAYOUT(S_, F_(size), F_(platform_index), F_(device_index), F_(is_cpu), F_(has_fp64), F_(compute_units),
                F_(platform_name), F_(device_name), F_(device_version));
#undef S_
#define S_ prt_context_desc
PRT_DESC_LAYOUT(S_, F_(size), F_(device), F_(threads));
#undef S_
#define S_ prt_project_desc
PRT_DESC_LAYOUT(S_, F_(size), F_(order), F_(layout), F_(ldr), F_(precision), F_(window), F_(window_width));
#undef S_
#define S_ prt_mesh_desc
PRT_DESC_LAYOUT(S_, F_(size), F_(positions), F_(position_stride), F_(normals), F_(normal_stride), F_(albedo),
                F_(albedo_stride), F_(vertex_count), F_(indices), F_(triangle_count), F_(uv), F_(uv_stride));
#undef S_
#define S_ prt_mesh_load_desc
PRT_DESC_LAYOUT(S_, F_(size), F_(asset_root));
#undef S_
#define S_ prt_scene_data
PRT_DESC_LAYOUT(S_, F_(size), F_(vertex_count), F_(positions), F_(normals), F_(albedo), F_(has_albedo),
                F_(triangle_count), F_(triangles), F_(corner_triangle_count), F_(corners), F_(corner_uv0),
                F_(corner_uv1));
#undef S_
#define S_ prt_bake_desc
PRT_DESC_LAYOUT(S_, F_(size), F_(order), F_(type), F_(bounces), F_(samples), F_(sampler), F_(estimator), F_(seed),
                F_(monte_carlo_unshadowed), F_(albedo), F_(units), F_(ray_offset), F_(precision), F_(progress),
                F_(progress_user), F_(target_error), F_(min_samples), F_(first_vertex), F_(vertex_count), F_(denoise));
#undef S_
#define S_ prt_transport_info
PRT_DESC_LAYOUT(S_, F_(size), F_(order), F_(channels), F_(units), F_(vertex_count), F_(data), F_(std_error),
                F_(texel_width), F_(texel_height), F_(coverage), F_(uv_set), F_(gutter));
#undef S_
#define S_ prt_texel_desc
PRT_DESC_LAYOUT(S_, F_(size), F_(width), F_(height), F_(uv_set), F_(gutter));
#undef S_
#define S_ prt_transport_data
PRT_DESC_LAYOUT(S_, F_(size), F_(order), F_(channels), F_(units), F_(vertex_count), F_(data));
#undef S_
#define S_ prt_bake_stats
PRT_DESC_LAYOUT(S_, F_(size), F_(type), F_(order), F_(vertices), F_(exact_vertices), F_(rays), F_(samples_min),
                F_(samples_max), F_(samples_mean), F_(estimated_error), F_(target_error), F_(bounces), F_(passes),
                F_(bake_seconds), F_(bounce_tail), F_(direct_rays), F_(bounce_rays), F_(direct_error),
                F_(bounce_error), F_(direct_seconds), F_(bounce_seconds), F_(texels_moved),
                F_(texels_invalid), F_(seams), F_(seam_jump_before), F_(seam_jump_after),
                F_(estimated_error_raw));
#undef S_
#undef F_

// A table lists every field, in order: each one starts where the one before ends, rounded up
// to its alignment, and the last one ends where the struct does, up to its final padding.
template <typename Desc>
constexpr bool desc_layout_complete() {
  const auto& f = DescLayout<Desc>::fields;
  const size_t n = sizeof f / sizeof f[0];
  if (f[0].begin != 0 || f[0].end != sizeof(size_t)) return false;
  for (size_t i = 1; i < n; ++i)
    if (f[i].begin != (f[i - 1].end + f[i].align - 1) / f[i].align * f[i].align) return false;
  return (f[n - 1].end + alignof(Desc) - 1) / alignof(Desc) * alignof(Desc) == sizeof(Desc);
}
static_assert(desc_layout_complete<prt_device_info>() && desc_layout_complete<prt_context_desc>() &&
                  desc_layout_complete<prt_project_desc>() && desc_layout_complete<prt_mesh_desc>() &&
                  desc_layout_complete<prt_scene_data>() && desc_layout_complete<prt_bake_desc>() &&
                  desc_layout_complete<prt_transport_info>() &&
                  desc_layout_complete<prt_bake_stats>() && desc_layout_complete<prt_texel_desc>() &&
                  desc_layout_complete<prt_transport_data>(),
              "a descriptor's field table (DescLayout) does not match prt.h");

// Checks a descriptor's size field; returns the bytes of the struct the caller has.
template <typename Desc>
size_t desc_size(const Desc* d) {
  const size_t size = d->size;
  const char* name = DescLayout<Desc>::name;
  bool boundary = size == sizeof(Desc);
  for (const DescField& f : DescLayout<Desc>::fields) boundary = boundary || size == f.begin || size == f.end;
  if (size < sizeof(size_t) || size > sizeof(Desc) || !boundary)
    fail(PRT_ERROR_INVALID_ARGUMENT,
              std::string(name) + ".size is " + std::to_string(size) + " (expected sizeof(" + name + ") = " +
                  std::to_string(sizeof(Desc)) + ", or the sizeof of an older prt.h's " + name +
                  ": a size from " + std::to_string(sizeof(size_t)) + " up that ends on a field boundary)");
  return size;
}

template <typename Desc>
void check_desc(const Desc* d) {
  if (d) desc_size(d);
}

// The caller's descriptor in a zeroed one of today's size: the fields it lacks read as 0.
template <typename Desc>
Desc read_desc(const Desc* d) {
  Desc out;
  std::memset(&out, 0, sizeof out);
  std::memcpy(&out, d, desc_size(d));
  out.size = sizeof out;
  return out;
}

// Writes `full` into the caller's out-struct, only the bytes within its size (the size field
// itself is left as the caller set it).
template <typename Desc>
void write_desc(Desc* out, const Desc& full) {
  const size_t n = desc_size(out);
  std::memcpy(reinterpret_cast<char*>(out) + sizeof(size_t), reinterpret_cast<const char*>(&full) + sizeof(size_t),
              n - sizeof(size_t));
}

}  // namespace prt::api
