// struct prt_transport, what the bakes make and the file formats read and write (lib/bake and
// lib/io both sit on this floor): its storage and rows (transport.cpp), and the transports of
// consecutive vertex ranges joined into one (join.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "prt.h"

struct prt_transport {
  int order = 0;
  int channels = 1;
  prt_units units = PRT_UNITS_RADIANCE;
  size_t vertex_count = 0;
  std::vector<float> data;  // [vertex][channel][k]
  prt_transport_type type = PRT_TRANSPORT_UNSHADOWED;
  // The albedo the bake gave vertices without their own (prt_bake_desc.albedo, all 0 = 1): what
  // an interreflected G's bounces saw, so what apply_albedo must be given.
  float albedo[3] = {1, 1, 1};
  // false when read from a version-1 .prtt, which records neither type nor albedo.
  bool type_known = true;
  // The standard error of each value of data, same layout; empty when not known (read from a
  // file without an error map).
  std::vector<float> std_error;
  // What the bake did (prt_transport_stats); for a transport read from a file, what the file
  // records (estimated_error -1 when it has no error map).
  prt_bake_stats stats = {sizeof(prt_bake_stats)};
  // A texel bake (lib/bake/texels.cpp): the atlas (vertex_count = width * height rows, row
  // y * width + x), each texel's coverage (1 baked, 0.5 gutter, 0 empty), and how it was made;
  // width 0 for a per-vertex transport.
  uint32_t texel_width = 0, texel_height = 0;
  std::vector<float> coverage;
  int uv_set = 0, gutter = 0;
};

namespace prt {

// A texel transport's atlas: each side 1..kMaxTexelSide, at most kMaxTexels texels in all (what
// prt_bake_texels bakes and io/texel_exr reads).
constexpr uint32_t kMaxTexelSide = 16384;
constexpr uint64_t kMaxTexels = uint64_t(1) << 26;

// "unshadowed", "shadowed" or "interreflected": the type as the files and messages name it.
inline const char* transport_type_name(prt_transport_type t) {
  return t == PRT_TRANSPORT_UNSHADOWED ? "unshadowed" : t == PRT_TRANSPORT_SHADOWED ? "shadowed" : "interreflected";
}

// An empty transport of `vertices` rows: one channel when grey (or geometric and not
// interreflected), else three.
std::unique_ptr<prt_transport> new_transport(size_t vertices, int order, prt_units units, bool grey,
                                             prt_transport_type type);

// Writes geometric transport g of scene vertex v into row `row` of t, scaled by rho/pi per
// channel in radiance units (albedo: 3 per scene vertex).
void store_vertex(prt_transport& t, const std::vector<float>& albedo, size_t row, size_t v, const double* g);

// The relative RMS error sqrt(sum se^2) / sqrt(sum data^2) (prt_bake_stats.estimated_error), in
// double: 0 when every se is 0 (an empty transport too); -1 when the sizes differ (se empty: not
// known), or when some se is not 0 but every value of data is.
double estimated_error_of(const std::vector<float>& data, const std::vector<float>& std_error);

// Transports of consecutive vertex ranges as one (prt_transport_join).
std::unique_ptr<prt_transport> join(const prt_transport* const* parts, size_t count);

}  // namespace prt
