// A texel bake in parts (prt_texel_atlas_*, prt_bake.h; docs/distributed.md "Texel bakes"): the
// atlas's points baked in uneven ranges (and, interreflected, shards over every vertex of the
// atlas's scene exchanging their bounce sources), joined and finished, are prt_bake_texels's
// bytes; and the errors of misuse name what is wrong.
#include <catch2/catch.hpp>
#include <cstring>
#include <string>
#include <vector>

#include "prt.h"
#include "support.hpp"

namespace {

struct Owned {
  prt_transport* t = nullptr;
  ~Owned() { prt_transport_destroy(t); }
};

struct Atlas {
  prt_texel_atlas* a = nullptr;
  ~Atlas() { prt_texel_atlas_destroy(a); }
};

prt_scene* texels_scene(prt_context* ctx) {
  prt_scene* s = nullptr;
  REQUIRE(prt_scene_create(ctx, &s) == PRT_OK);
  const std::string path = prt_test::source_path("data/scenes/texels/texels.obj");
  INFO(prt_last_error(ctx));
  REQUIRE(prt_scene_load_mesh(s, path.c_str(), nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(s) == PRT_OK);
  return s;
}

prt_texel_desc atlas_desc(uint32_t side) {
  prt_texel_desc td = {sizeof td};
  td.width = td.height = side;
  return td;
}

std::vector<float> floats(const float* p, size_t n) { return p ? std::vector<float>(p, p + n) : std::vector<float>(); }

// data, std_error and coverage of a texel transport.
struct Image {
  std::vector<float> data, std_error, coverage;
  prt_bake_stats stats = {sizeof(prt_bake_stats)};
};

Image image_of(const prt_transport* t) {
  prt_transport_info info = {sizeof info};
  REQUIRE(prt_transport_get(t, &info) == PRT_OK);
  const size_t n = info.vertex_count * size_t(info.channels) * size_t(prt_sh_count(info.order));
  Image im;
  im.data = floats(info.data, n);
  im.std_error = floats(info.std_error, n);
  im.coverage = floats(info.coverage, info.vertex_count);
  REQUIRE(prt_transport_stats(t, &im.stats) == PRT_OK);
  return im;
}

bool same_bytes(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// Vertex ranges [edges[i], edges[i + 1]) of `s` baked as shards exchanging every vertex's bounce
// source (prt.distributed's rounds), each shard's transport returned in order.
std::vector<prt_transport*> shards(prt_context* ctx, prt_scene* s, prt_bake_desc d, const std::vector<size_t>& edges) {
  std::vector<prt_bake_shard*> sh;
  for (size_t i = 0; i + 1 < edges.size(); ++i) {
    d.first_vertex = edges[i], d.vertex_count = edges[i + 1] - edges[i];
    prt_bake_shard* one = nullptr;
    INFO(prt_last_error(ctx));
    REQUIRE(prt_bake_shard_create(s, &d, &one) == PRT_OK);
    sh.push_back(one);
  }
  for (int b = 0; b < d.bounces; ++b) {
    std::vector<float> prev;
    for (prt_bake_shard* one : sh) {
      const float* rows = nullptr;
      size_t n = 0;
      REQUIRE(prt_bake_shard_source(one, &rows, &n) == PRT_OK);
      prev.insert(prev.end(), rows, rows + n);
    }
    for (prt_bake_shard* one : sh) REQUIRE(prt_bake_shard_bounce(one, prev.data(), prev.size()) == PRT_OK);
  }
  std::vector<prt_transport*> out;
  for (prt_bake_shard* one : sh) {
    prt_transport* t = nullptr;
    INFO(prt_last_error(ctx));
    REQUIRE(prt_bake_shard_finish(one, &t) == PRT_OK);
    out.push_back(t);
    prt_bake_shard_destroy(one);
  }
  return out;
}

// The atlas of (s, d, td) baked in parts and finished, against prt_bake_texels.
void check_parts(prt_context* ctx, prt_scene* s, const prt_bake_desc& d, const prt_texel_desc& td) {
  Owned whole;
  {
    INFO(prt_last_error(ctx));
    REQUIRE(prt_bake_texels(s, &d, &td, &whole.t) == PRT_OK);
  }
  Atlas atlas;
  REQUIRE(prt_texel_atlas_create(s, &d, &td, &atlas.a) == PRT_OK);
  prt_scene* aug = nullptr;
  size_t first = 0, points = 0, scene_vertices = 0;
  REQUIRE(prt_texel_atlas_scene(atlas.a, &aug, &first, &points) == PRT_OK);
  REQUIRE(prt_scene_vertex_count(s, &scene_vertices) == PRT_OK);
  CHECK(first == scene_vertices);
  REQUIRE(points > 100);
  size_t aug_vertices = 0;
  REQUIRE(prt_scene_vertex_count(aug, &aug_vertices) == PRT_OK);
  CHECK(aug_vertices == first + points);

  // The points' parts: uneven ranges of the points.
  std::vector<prt_transport*> parts;
  const bool bounces = d.type == PRT_TRANSPORT_INTERREFLECTED && d.bounces > 0;
  if (!bounces) {
    const std::vector<size_t> cuts = {0, 1, points / 3, points / 3 + 7, points};
    for (size_t i = 0; i + 1 < cuts.size(); ++i) {
      prt_bake_desc pd = d;
      pd.first_vertex = first + cuts[i], pd.vertex_count = cuts[i + 1] - cuts[i];
      prt_transport* t = nullptr;
      INFO(prt_last_error(ctx));
      REQUIRE(prt_bake(aug, &pd, &t) == PRT_OK);
      parts.push_back(t);
    }
  } else {
    // Shards over every vertex of the atlas's scene, one boundary at the first point; the
    // points' shards are the rows.
    const std::vector<size_t> edges = {0, first / 2, first, first + points / 2 + 3, first + points};
    std::vector<prt_transport*> all = shards(ctx, aug, d, edges);
    for (size_t i = 0; i < all.size(); ++i) {
      if (edges[i] >= first) parts.push_back(all[i]);
      else prt_transport_destroy(all[i]);
    }
  }
  Owned rows, finished, again;
  REQUIRE(prt_transport_join(parts.data(), parts.size(), &rows.t) == PRT_OK);
  for (prt_transport* t : parts) prt_transport_destroy(t);
  {
    INFO(prt_last_error(ctx));
    REQUIRE(prt_texel_atlas_finish(atlas.a, rows.t, &finished.t) == PRT_OK);
  }
  REQUIRE(prt_texel_atlas_finish(atlas.a, rows.t, &again.t) == PRT_OK);  // finish may be called again
  const Image a = image_of(whole.t), b = image_of(finished.t), c = image_of(again.t);
  REQUIRE(!a.data.empty());
  CHECK(same_bytes(a.data, b.data));
  CHECK(same_bytes(a.std_error, b.std_error));
  CHECK(same_bytes(a.coverage, b.coverage));
  CHECK(same_bytes(b.data, c.data));
  CHECK(b.stats.vertices == a.stats.vertices);
  CHECK(b.stats.texels_moved == a.stats.texels_moved);
  CHECK(b.stats.texels_invalid == a.stats.texels_invalid);
  CHECK(b.stats.seams == a.stats.seams);
  CHECK(b.stats.seam_jump_before == a.stats.seam_jump_before);
  CHECK(b.stats.seam_jump_after == a.stats.seam_jump_after);
  CHECK(b.stats.estimated_error == a.stats.estimated_error);
  // And the EXR is the same file.
  prt_test::TempDir dir("atlas");
  REQUIRE(prt_transport_write_exr(ctx, whole.t, dir.file("whole.exr").c_str()) == PRT_OK);
  REQUIRE(prt_transport_write_exr(ctx, finished.t, dir.file("parts.exr").c_str()) == PRT_OK);
  CHECK(prt_test::read_file(dir.file("whole.exr")) == prt_test::read_file(dir.file("parts.exr")));
}

}  // namespace

TEST_CASE("A texel atlas baked in uneven ranges of points and finished is prt_bake_texels's bytes", "[texels][shard]") {
  prt_test::Context ctx;
  prt_scene* s = texels_scene(ctx);
  prt_bake_desc d = {sizeof d};
  d.order = 2, d.samples = 16, d.seed = 5;
  const prt_texel_desc td = atlas_desc(48);
  SECTION("shadowed") {
    d.type = PRT_TRANSPORT_SHADOWED;
    check_parts(ctx, s, d, td);
  }
  SECTION("unshadowed") {
    d.type = PRT_TRANSPORT_UNSHADOWED;
    check_parts(ctx, s, d, td);
  }
  SECTION("interreflected, 2 bounces, shards over every vertex exchanging their sources") {
    d.type = PRT_TRANSPORT_INTERREFLECTED, d.bounces = 2;
    d.albedo[0] = 0.8f, d.albedo[1] = 0.6f, d.albedo[2] = 0.4f;
    check_parts(ctx, s, d, td);
  }
  SECTION("interreflected, 2 bounces, geometric units, no gutter") {
    d.type = PRT_TRANSPORT_INTERREFLECTED, d.bounces = 2, d.units = PRT_UNITS_GEOMETRIC;
    prt_texel_desc none = td;
    none.gutter = PRT_GUTTER_NONE;
    check_parts(ctx, s, d, none);
  }
  prt_scene_destroy(s);
}

TEST_CASE("A texel atlas outlives its scene and leaves it usable", "[texels]") {
  prt_test::Context ctx;
  prt_scene* s = texels_scene(ctx);
  prt_bake_desc d = {sizeof d};
  d.order = 1, d.type = PRT_TRANSPORT_SHADOWED, d.samples = 8;
  const prt_texel_desc td = atlas_desc(16);
  Owned whole, v;
  REQUIRE(prt_bake_texels(s, &d, &td, &whole.t) == PRT_OK);
  Atlas atlas;
  REQUIRE(prt_texel_atlas_create(s, &d, &td, &atlas.a) == PRT_OK);
  REQUIRE(prt_bake(s, &d, &v.t) == PRT_OK);  // the scene traces while the atlas shares its BVH
  prt_scene_destroy(s);
  prt_scene* aug = nullptr;
  size_t first = 0, points = 0;
  REQUIRE(prt_texel_atlas_scene(atlas.a, &aug, &first, &points) == PRT_OK);
  prt_bake_desc pd = d;
  pd.first_vertex = first, pd.vertex_count = points;
  Owned rows, finished;
  REQUIRE(prt_bake(aug, &pd, &rows.t) == PRT_OK);
  REQUIRE(prt_texel_atlas_finish(atlas.a, rows.t, &finished.t) == PRT_OK);
  CHECK(same_bytes(image_of(whole.t).data, image_of(finished.t).data));
}

TEST_CASE("prt_texel_atlas calls refuse what they cannot finish, naming it", "[texels]") {
  prt_test::Context ctx;
  prt_scene* s = texels_scene(ctx);
  prt_bake_desc d = {sizeof d};
  d.order = 1, d.type = PRT_TRANSPORT_SHADOWED, d.samples = 8;
  prt_texel_desc td = atlas_desc(16);
  Atlas atlas;
  auto message = [&] { return std::string(prt_last_error(ctx)); };
  SECTION("create validates as prt_bake_texels") {
    prt_texel_desc bad = td;
    bad.width = 0;
    CHECK(prt_texel_atlas_create(s, &d, &bad, &atlas.a) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK_THAT(message(), Catch::Contains("prt_texel_desc.width"));
    CHECK(atlas.a == nullptr);
    prt_bake_desc ranged = d;
    ranged.first_vertex = 3;
    CHECK(prt_texel_atlas_create(s, &ranged, &td, &atlas.a) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK_THAT(message(), Catch::Contains("first_vertex"));
    prt_bake_desc order = d;
    order.order = 99;
    CHECK(prt_texel_atlas_create(s, &order, &td, &atlas.a) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK_THAT(message(), Catch::Contains("order"));
    CHECK(prt_texel_atlas_create(nullptr, &d, &td, &atlas.a) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK(prt_texel_atlas_create(s, &d, nullptr, &atlas.a) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK_THAT(message(), Catch::Contains("texels is NULL"));
  }
  SECTION("finish takes the rows of every point, of the atlas's bake") {
    REQUIRE(prt_texel_atlas_create(s, &d, &td, &atlas.a) == PRT_OK);
    prt_scene* aug = nullptr;
    size_t first = 0, points = 0;
    REQUIRE(prt_texel_atlas_scene(atlas.a, &aug, &first, &points) == PRT_OK);
    Owned out;
    CHECK(prt_texel_atlas_finish(atlas.a, nullptr, &out.t) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK_THAT(message(), Catch::Contains("point_rows is NULL") && Catch::Contains(std::to_string(points) + " points"));
    // A range past the atlas's vertices: prt_bake's own error.
    prt_bake_desc past = d;
    past.first_vertex = first + points, past.vertex_count = 1;
    CHECK(prt_bake(aug, &past, &out.t) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK_THAT(message(), Catch::Contains("first_vertex"));
    // Too few rows.
    prt_bake_desc fewer = d;
    fewer.first_vertex = first, fewer.vertex_count = points - 1;
    Owned short_rows;
    REQUIRE(prt_bake(aug, &fewer, &short_rows.t) == PRT_OK);
    CHECK(prt_texel_atlas_finish(atlas.a, short_rows.t, &out.t) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK_THAT(message(), Catch::Contains("point_rows has " + std::to_string(points - 1) + " rows") &&
                              Catch::Contains(std::to_string(points) + " points"));
    CHECK(out.t == nullptr);
    // Rows of another order, another type.
    prt_bake_desc other = d;
    other.first_vertex = first, other.vertex_count = points, other.order = 2;
    Owned wrong_order;
    REQUIRE(prt_bake(aug, &other, &wrong_order.t) == PRT_OK);
    CHECK(prt_texel_atlas_finish(atlas.a, wrong_order.t, &out.t) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK_THAT(message(), Catch::Contains("order 2") && Catch::Contains("prt_bake_desc.order is 1"));
    other.order = 1, other.type = PRT_TRANSPORT_UNSHADOWED;
    Owned wrong_type;
    REQUIRE(prt_bake(aug, &other, &wrong_type.t) == PRT_OK);
    CHECK(prt_texel_atlas_finish(atlas.a, wrong_type.t, &out.t) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK_THAT(message(), Catch::Contains("type unshadowed") && Catch::Contains("prt_bake_desc.type is shadowed"));
    // A texel transport is not the points' rows.
    Owned texels;
    REQUIRE(prt_bake_texels(s, &d, &td, &texels.t) == PRT_OK);
    CHECK(prt_texel_atlas_finish(atlas.a, texels.t, &out.t) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK_THAT(message(), Catch::Contains("texel transport"));
    // NULL handles.
    CHECK(prt_texel_atlas_finish(nullptr, texels.t, &out.t) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK(prt_texel_atlas_scene(nullptr, &aug, nullptr, nullptr) == PRT_ERROR_INVALID_ARGUMENT);
  }
  prt_scene_destroy(s);
}
