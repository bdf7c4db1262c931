// A texel bake's atlas (prt_texel_atlas, prt_bake_texels): the points of the rasterised atlas
// baked as extra vertices of a copy of the scene, and their rows made into the image.
//
// The points are vertices on no triangle (so they are never hit and change no vertex's normal):
// the Baker then gives them everything a vertex gets (the closed form, exact vertices, samplers,
// the target-error passes) and, for interreflection, gathers their bounces from the scene's
// vertices' transport, which is what the hits interpolate. The copy traces with the scene's own
// BVH, shared with it. Any vertex range of the copy bakes as it does in the whole copy's bake
// (per-vertex seeding), so prt_bake_texels is create, prt_bake of the points, finish, and the
// same three steps with the points baked in parts (prt.distributed) give the same bytes.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>

#include "bake/options.hpp"
#include "bake/texels.hpp"
#include "context/context.hpp"
#include "core/checked.hpp"
#include "core/error.hpp"
#include "scene/scene.hpp"
#include "sh/sh.hpp"

namespace prt {

namespace {

// Denoise's neighbours of a texel bake (docs/accuracy.md section 7): the baked texels next to each
// other in the atlas, across and diagonally (global vertex indices, the points from `first`;
// with the diagonals 3 rings are 7 x 7 texels, not a diamond of 25), but for a pair
// farther apart on the surface than twice the nearer of the two points' nearest atlas neighbour:
// the two sides of a chart's seam are far apart on the surface, or on another surface.
std::vector<uint32_t> texel_edges(const TexelPoints& tp, size_t first) {
  const size_t points = tp.texel.size(), w = tp.width;
  std::vector<int64_t> at(size_t(tp.width) * tp.height, -1);
  for (size_t i = 0; i < points; ++i) at[tp.texel[i]] = int64_t(i);
  auto d2 = [&](size_t a, size_t b) {
    double d = 0;
    for (int c = 0; c < 3; ++c) d += (double(tp.positions[3 * a + c]) - tp.positions[3 * b + c]) *
                                     (double(tp.positions[3 * a + c]) - tp.positions[3 * b + c]);
    return d;
  };
  std::vector<std::pair<uint32_t, uint32_t>> pairs;
  std::vector<double> nearest(points, INFINITY);
  for (size_t i = 0; i < points; ++i) {
    const size_t x = tp.texel[i] % w, y = tp.texel[i] / w;
    for (const auto& [dx, dy] : {std::pair<long, long>{1, 0}, {0, 1}, {1, 1}, {-1, 1}}) {
      if (long(x) + dx < 0 || size_t(long(x) + dx) >= w || y + size_t(dy) >= tp.height) continue;
      const int64_t j = at[(y + size_t(dy)) * w + size_t(long(x) + dx)];
      if (j < 0) continue;
      const double d = d2(i, size_t(j));
      nearest[i] = std::min(nearest[i], d), nearest[size_t(j)] = std::min(nearest[size_t(j)], d);
      pairs.emplace_back(uint32_t(i), uint32_t(j));
    }
  }
  std::vector<uint32_t> edges;
  for (const auto& [a, b] : pairs)
    if (d2(a, b) <= 4 * std::min(nearest[a], nearest[b]))
      edges.insert(edges.end(), {uint32_t(first + a), uint32_t(first + b)});
  return edges;
}

}  // namespace

std::unique_ptr<prt_texel_atlas> atlas_create(prt_scene& s, const prt_bake_desc& d, const prt_texel_desc& td) {
  if (!s.committed) fail(PRT_ERROR_INVALID_ARGUMENT, "the scene is not committed (prt_scene_commit)");
  static const char* const kNames[4] = {"prt_texel_desc.width", "prt_texel_desc.height", "prt_texel_desc.uv_set",
                                        "prt_texel_desc.gutter"};
  auto a = std::make_unique<prt_texel_atlas>();
  a->ctx = s.ctx;
  a->gutter = check_texel_desc(td, kNames);
  a->texels = td;
  if (d.first_vertex != 0 || d.vertex_count != 0)
    fail(PRT_ERROR_INVALID_ARGUMENT, "prt_bake_desc.first_vertex and vertex_count must be 0 for a texel bake (" +
                                         std::to_string(d.first_vertex) + " and " + std::to_string(d.vertex_count) + ")");
  if (s.corner_uv[td.uv_set].empty())
    fail(PRT_ERROR_BAD_INPUT, "no mesh of the scene has UV set " + std::to_string(td.uv_set) +
                                  (td.uv_set == 0 ? " (OBJ vt, glTF TEXCOORD_0, prt_mesh_desc.uv)"
                                                  : " (glTF TEXCOORD_1; OBJ files and prt_mesh_desc.uv have set 0 only)"));
  double offset = 0;
  {
    // The bake's own errors first, as prt_bake gives them; its warnings come from the bake.
    const size_t before = s.ctx->warnings.size();
    offset = validate_bake(s, d).offset;
    s.ctx->warnings.resize(before);
  }
  a->desc = d;
  a->desc.progress = nullptr, a->desc.progress_user = nullptr;

  TexelPoints tp = rasterize_texels(s, td.uv_set, td.width, td.height);
  if (tp.triangles == 0)
    fail(PRT_ERROR_BAD_INPUT, "no traced triangle has UVs of set " + std::to_string(td.uv_set) + " with an area (" +
                                  std::to_string(tp.without_uv) + " with a corner without, " +
                                  std::to_string(tp.zero_uv_area) + " of zero UV area)");
  // Texels inside or behind geometry: moved out within their footprint, or left to the gutter.
  const Unoccluded unoccluded = unocclude_texels(s, td.uv_set, offset, unsigned(std::max(0, s.ctx->threads)), tp);
  a->moved = unoccluded.moved, a->invalid = unoccluded.invalid;
  if (tp.overlapped)
    a->notes.push_back("prt_bake_texels: " + std::to_string(tp.overlapped) +
                       " texels have their centre in two or more triangles (overlapping UV charts): each took the "
                       "first triangle's point");
  if (tp.without_uv)
    a->notes.push_back("prt_bake_texels: " + std::to_string(tp.without_uv) +
                       " triangles have a corner without UV set " + std::to_string(td.uv_set) + ": not rasterised");
  if (tp.zero_uv_area)
    a->notes.push_back("prt_bake_texels: " + std::to_string(tp.zero_uv_area) +
                       " triangles have UV triangles of zero area: not rasterised");

  a->points = tp.texel.size();
  a->first_point = s.vertex_count();
  // The scene with the points appended as vertices on no triangle. The points' arrays are freed
  // as they are copied: they are not needed again.
  a->aug = std::make_unique<prt_scene>(s.ctx);
  prt_scene& aug = *a->aug;
  auto join = [](const auto& head, auto& tail) {
    std::decay_t<decltype(tail)> out;
    out.reserve(head.size() + tail.size());
    out.insert(out.end(), head.begin(), head.end());
    out.insert(out.end(), tail.begin(), tail.end());
    std::decay_t<decltype(tail)>().swap(tail);
    return out;
  };
  // Denoise's neighbours from the points' positions, before join frees them.
  int denoise = 0;  // as an int: not yet checked (options.cpp)
  std::memcpy(&denoise, &d.denoise, sizeof denoise);
  if (denoise == PRT_DENOISE_AUTO) aug.neighbour_edges = texel_edges(tp, s.vertex_count());
  if (s.vertex_count() + a->points > std::numeric_limits<uint32_t>::max())
    fail(PRT_ERROR_OVERFLOW, "the scene's vertices and " + std::to_string(a->points) + " texels exceed 2^32 - 1");
  aug.positions = join(s.positions, tp.positions);
  aug.normals = join(s.normals, tp.normals);
  aug.albedo = join(s.albedo, tp.albedo);
  aug.has_albedo = join(s.has_albedo, tp.has_albedo);
  aug.triangles = s.triangles;
  aug.mesh_first_triangle = s.mesh_first_triangle;
  aug.mesh_first_vertex = s.mesh_first_vertex;
  // What the seams read (stitch_seams): the scene's corners and the UV set, so that the atlas
  // needs nothing of the scene after create.
  aug.file_corners = s.file_corners;
  aug.file_traced = s.file_traced;
  aug.corner_uv[td.uv_set] = s.corner_uv[td.uv_set];
  // The scene's own BVH, shared: the points are on no triangle, so the triangles to trace are
  // the same (Embree keeps its own copy of their vertices).
  std::copy(s.bbox_min, s.bbox_min + 3, aug.bbox_min);
  std::copy(s.bbox_max, s.bbox_max + 3, aug.bbox_max);
  aug.bvh = s.bvh;
  aug.geometry_vertices = s.vertex_count();  // the points lie on its triangles
  aug.committed = true;
  a->texel = std::move(tp.texel);
  return a;
}

std::unique_ptr<prt_transport> atlas_finish(const prt_texel_atlas& a, prt_transport* baked, bool take) {
  const prt_bake_desc& d = a.desc;
  const char* const who = "prt_texel_atlas_finish: ";
  if (baked && baked->vertex_count == 0 && a.points == 0) baked = nullptr;
  if (!baked && a.points > 0)
    fail(PRT_ERROR_INVALID_ARGUMENT, std::string(who) + "point_rows is NULL; the atlas has " +
                                         std::to_string(a.points) + " points (prt_texel_atlas_scene)");
  if (baked) {
    auto differs = [&](const std::string& what) { fail(PRT_ERROR_INVALID_ARGUMENT, who + what); };
    if (baked->texel_width != 0) differs("point_rows is a texel transport, not the points' rows");
    if (baked->vertex_count != a.points)
      differs("point_rows has " + std::to_string(baked->vertex_count) + " rows (vertex_count); the atlas has " +
              std::to_string(a.points) + " points (prt_texel_atlas_scene)");
    if (baked->order != d.order)
      differs("point_rows has order " + std::to_string(baked->order) + "; the atlas's prt_bake_desc.order is " +
              std::to_string(d.order));
    if (!baked->type_known || baked->type != d.type)
      differs("point_rows has type " + std::string(baked->type_known ? transport_type_name(baked->type) : "unknown") +
              "; the atlas's prt_bake_desc.type is " + transport_type_name(d.type));
    if (baked->units != d.units)
      differs("point_rows has units " + std::to_string(int(baked->units)) + "; the atlas's prt_bake_desc.units is " +
              std::to_string(int(d.units)));
  }
  const prt_texel_desc& td = a.texels;
  const size_t points = a.points;
  const int order = baked ? baked->order : d.order;
  const size_t row = baked ? size_t(baked->channels) * size_t(sh_count(order)) : size_t(sh_count(order));
  auto t = std::make_unique<prt_transport>();
  if (baked) {
    t->order = baked->order, t->channels = baked->channels, t->units = baked->units, t->type = baked->type;
    std::copy(baked->albedo, baked->albedo + 3, t->albedo);
    t->stats = baked->stats;
  } else {
    t->order = order, t->units = d.units, t->type = d.type;
  }
  const size_t texels = size_t(td.width) * td.height;
  t->vertex_count = texels;
  // The points' rows into the image, each array of the points freed once copied when taken: at
  // most the image's and one of the points' held at once.
  const size_t floats = checked_mul(texels, row, "texel transport");
  t->coverage.assign(texels, 0.0f);
  for (size_t i = 0; i < points; ++i) t->coverage[size_t(a.texel[i])] = 1.0f;
  // In place where the rows' array has room for the image (a one-process bake reserves it,
  // prt_scene::reserve_rows): the points are in texel order, so texel[i] >= i, and row i moved
  // to texel[i]'s place, from the last point down, never lands on a row not yet moved. Else
  // into a new array. The same values either way.
  auto scatter = [&](std::vector<float>& from, std::vector<float>& to) {
    if (take && points > 0 && from.size() == points * row && from.capacity() >= floats) {
      from.resize(floats, 0.0f);
      for (size_t i = points; i-- > 0;) {
        const size_t at = size_t(a.texel[i]);
        if (at != i) std::copy(&from[i * row], &from[i * row] + row, &from[at * row]);
      }
      for (size_t x = 0; x < texels; ++x)
        if (t->coverage[x] == 0.0f) std::fill(&from[x * row], &from[x * row] + row, 0.0f);
      to.swap(from);
      std::vector<float>().swap(from);
      return;
    }
    to.assign(floats, 0.0f);
    if (from.size() >= points * row && !from.empty())
      for (size_t i = 0; i < points; ++i) std::copy(&from[i * row], &from[i * row] + row, &to[size_t(a.texel[i]) * row]);
    if (take) std::vector<float>().swap(from);
  };
  std::vector<float> none;
  scatter(baked ? baked->data : none, t->data);
  scatter(baked ? baked->std_error : none, t->std_error);
  dilate_texels(td.width, td.height, row, a.gutter, t->coverage, t->data, &t->std_error);
  // The seams' two sides made to agree (after the gutter: bilinear filtering reads it there).
  std::vector<size_t> dc;
  for (int c = 0; c < t->channels; ++c) dc.push_back(size_t(c) * size_t(sh_count(order)));
  const SeamStitch seams = stitch_seams(*a.aug, td.uv_set, td.width, td.height, row, t->coverage, t->data, dc);
  t->texel_width = td.width, t->texel_height = td.height;
  t->uv_set = td.uv_set, t->gutter = a.gutter;
  t->stats.vertices = points;
  t->stats.texels_moved = a.moved;
  t->stats.texels_invalid = a.invalid;
  t->stats.seams = seams.seams;
  t->stats.seam_jump_before = seams.jump_before;
  t->stats.seam_jump_after = seams.jump_after;
  for (const std::string& n : a.notes) a.ctx->warnings.push_back({n, PRT_WARNING_TEXELS});
  return t;
}

std::unique_ptr<prt_transport> bake_texels(prt_scene& s, const prt_bake_desc& d, const prt_texel_desc& td) {
  const std::unique_ptr<prt_texel_atlas> a = atlas_create(s, d, td);
  std::unique_ptr<prt_transport> baked;
  if (a->points > 0) {
    prt_bake_desc pd = d;
    pd.first_vertex = a->first_point;
    pd.vertex_count = a->points;
    // Shadowed and unshadowed bakes move the Baker's arrays into the transport whole: room for
    // the image, so that finish spreads the rows in place (not an interreflection's, which bakes
    // every vertex of the copy and copies the points' range out).
    if (pd.type != PRT_TRANSPORT_INTERREFLECTED) a->aug->reserve_rows = size_t(td.width) * td.height;
    baked = bake(*a->aug, pd);
    a->aug->reserve_rows = 0;
    // The points' own arrays are not needed again in this one-process bake (finish reads the
    // scene's vertices and corners only): freed before the image is made, as they were before
    // the atlas (at 2048^2, 84 MB; 1.55 GB peak RSS with them, 3.3x the float image).
    prt_scene& aug = *a->aug;
    auto keep = [&](auto& v, size_t n) {
      std::decay_t<decltype(v)> head(v.begin(), v.begin() + long(n));
      v.swap(head);
    };
    keep(aug.positions, 3 * a->first_point);
    keep(aug.normals, 3 * a->first_point);
    keep(aug.albedo, 3 * a->first_point);
    keep(aug.has_albedo, a->first_point);
    std::vector<uint32_t>().swap(aug.neighbour_edges);
  }
  return atlas_finish(*a, baked.get(), true);
}

}  // namespace prt
