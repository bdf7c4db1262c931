// Transport per texel (prt_bake_texels; docs/conventions.md section 6): the scene's triangles
// rasterised into a UV atlas, a surface point per covered texel, those points baked as vertices
// are (bake.cpp, every type and the target-error knob), and the gutter dilated around the charts.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "bake/bake.hpp"
#include "scene/scene.hpp"

// prt_texel_atlas (prt_bake.h): a texel bake's points as vertices of a copy of the scene, baked
// in ranges by prt_bake or prt_bake_shard_*, and what turns the points' rows into the image
// (lib/bake/atlas.cpp).
struct prt_texel_atlas {
  prt_context* ctx = nullptr;
  // The scene's vertices, then the points on no triangle, tracing with the scene's BVH (shared);
  // with the scene's corners and UVs for the seams.
  std::unique_ptr<prt_scene> aug;
  size_t first_point = 0, points = 0;
  prt_bake_desc desc = {sizeof(prt_bake_desc)};
  prt_texel_desc texels = {sizeof(prt_texel_desc)};
  int gutter = 0;                  // rings
  std::vector<uint32_t> texel;     // per point: its texel
  size_t moved = 0, invalid = 0;   // unocclude_texels's counts
  std::vector<std::string> notes;  // the rasteriser's context warnings
};

namespace prt {

// The atlas limits are a texel transport's, kMaxTexelSide and kMaxTexels (transport.hpp): the
// rasteriser keeps ~20 bytes per texel, the transport channels x (order+1)^2 floats.

// The surface points of an atlas: one per covered texel, in texel order (row y * width + x, y = 0
// the top row, whose centres are at v = 1 - 0.5 / height).
struct TexelPoints {
  uint32_t width = 0, height = 0;
  std::vector<uint32_t> texel;     // per point: its texel
  std::vector<uint8_t> inside;     // per point: 1 its centre is in a triangle, 0 the nearest point of one it overlaps
  std::vector<float> positions;    // 3 per point: interpolated from the triangle's corners
  std::vector<float> normals;      // 3 per point: the corners' normals interpolated, unit
  std::vector<float> albedo;       // 3 per point, where has_albedo
  std::vector<uint8_t> has_albedo; // 1 when all three corners' vertices have an albedo
  std::vector<uint32_t> triangle;  // per point: its triangle (of prt_scene::file_corners)
  size_t triangles = 0;            // rasterised: traced, with finite UVs of non-zero area
  size_t without_uv = 0;           // traced triangles of a mesh with the set but a corner without
  size_t zero_uv_area = 0;         // traced triangles whose UV triangle has no area
  size_t overlapped = 0;           // texels whose centre two or more triangles cover
};

// Rasterises every traced triangle of `s` with UVs in `uv_set` (prt_scene::corner_uv) into a
// width x height atlas. A texel whose centre is inside a triangle (edges shared by two
// triangles belong to one of them: a top-left rule on an edge function evaluated alike from
// both sides) takes the point there, from the first such triangle; a texel that triangles only
// partly cover takes the nearest surface point to its centre over them (ties: the first
// triangle). Deterministic; sizes are the caller's to check.
TexelPoints rasterize_texels(const prt_scene& s, int uv_set, uint32_t width, uint32_t height);

// Texels inside or behind geometry (docs/conventions.md section 6), found with 5 closest-hit
// rays per point from p + offset n, Embree on the scene's BVH: along n, and along +-X and +-Y,
// the directions of the texel's own axes on its triangle (dP/dx, dP/dy). A ray "leaves through a
// back face" when it hits a triangle whose interpolated normal faces along it.
//  - moved: a texel-axis ray leaves through a back face within half a texel (the point is behind
//    a surface that its footprint crosses: under a box's side, behind a shelf): the point moves
//    along the nearest such ray to `offset` past the hit, still within its texel.
//  - invalid: otherwise, when all five rays leave through back faces (the point is enclosed:
//    under a box standing on it, inside a wall through it): the point is dropped; its texel gets
//    coverage 0, for the gutter to fill from its neighbours.
// Deterministic and independent of `threads` (each point alone). Returns the counts; `tp`
// keeps the valid points (moved ones at their new positions), in texel order.
struct Unoccluded {
  size_t moved = 0, invalid = 0;
};
Unoccluded unocclude_texels(const prt_scene& s, int uv_set, double offset, unsigned threads, TexelPoints& tp);

// UV seams (docs/conventions.md section 6): an edge two rasterised triangles share (its ends at
// the same positions, with the same normals: one smooth surface, not a crease) whose ends sit
// at different texels on the two sides. Along each seam, at
// 3 points a texel, the bilinear sample of the atlas on one side should equal the other side's;
// the texels those samples read (with coverage) are moved to minimise the squared differences
// plus 1e-3 x their squared change (least squares, as Stilb stitches), every coefficient of
// `values` (row floats a texel). jump_before/after: the largest difference of a DC coefficient
// (the columns `dc`) over the samples, before and after. Deterministic (one thread, fixed order).
struct SeamStitch {
  size_t seams = 0, texels = 0;
  double jump_before = 0, jump_after = 0;
};
SeamStitch stitch_seams(const prt_scene& s, int uv_set, uint32_t width, uint32_t height, size_t row,
                        const std::vector<float>& coverage, std::vector<float>& values, const std::vector<size_t>& dc);

// Fills `rings` rings of empty texels (coverage 0) around the others: each takes the mean of its
// 8-neighbours that had a value before its ring, and coverage 0.5. values: `row` floats per
// texel; extra (may be null): a second array of the same layout filled the same way.
void dilate_texels(uint32_t width, uint32_t height, size_t row, int rings, std::vector<float>& coverage,
                   std::vector<float>& values, std::vector<float>* extra);

// Checks the fields of a texel desc (PRT_ERROR_INVALID_ARGUMENT naming them as `names` does:
// width, height, uv_set, gutter, each with its struct's prefix); returns the gutter in rings.
int check_texel_desc(const prt_texel_desc& t, const char* const names[4]);

// prt_texel_atlas_create: validates desc as prt_bake does and t (PRT_ERROR_INVALID_ARGUMENT
// naming the field), rasterises, moves the points out of geometry, builds the copy of the scene.
std::unique_ptr<prt_texel_atlas> atlas_create(prt_scene& s, const prt_bake_desc& d, const prt_texel_desc& t);
// prt_texel_atlas_finish: the points' rows (a.points of them, of the atlas's bake; NULL only
// when there are none) into the image, the gutter and the seams; the context warnings of the
// rasteriser. `take`: the rows' arrays may be freed as they are copied.
std::unique_ptr<prt_transport> atlas_finish(const prt_texel_atlas& a, prt_transport* rows, bool take);

// prt_bake_texels: atlas_create, prt_bake of the points, atlas_finish.
std::unique_ptr<prt_transport> bake_texels(prt_scene& s, const prt_bake_desc& d, const prt_texel_desc& t);

}  // namespace prt
