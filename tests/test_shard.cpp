// Sharded bakes (prt.h, prt_bake_shard_*; docs/distributed.md): shards of vertex ranges that
// exchange every vertex's previous bounce give the whole bake's bytes, for every sampler, with
// kept or re-traced hits and grey or coloured albedo; joined parts, encoded transports and the
// errors of misuse.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "bake/bake.hpp"
#include "prt.h"
#include "support.hpp"

namespace {

struct Owned {
  prt_transport* t = nullptr;
  ~Owned() { prt_transport_destroy(t); }
};

prt_scene* load(prt_context* ctx, const std::string& rel) {
  prt_scene* s = nullptr;
  REQUIRE(prt_scene_create(ctx, &s) == PRT_OK);
  REQUIRE(prt_scene_load_mesh(s, prt_test::data_path(rel).c_str(), nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(s) == PRT_OK);
  return s;
}

size_t vertices(prt_scene* s) {
  size_t n = 0;
  REQUIRE(prt_scene_vertex_count(s, &n) == PRT_OK);
  return n;
}

prt_bake_desc interreflected(prt_sampler sampler) {
  prt_bake_desc d = {sizeof d};
  d.order = 2;
  d.type = PRT_TRANSPORT_INTERREFLECTED;
  d.bounces = 2;
  d.samples = 64;
  d.sampler = sampler;
  d.seed = 11;
  d.albedo[0] = d.albedo[1] = d.albedo[2] = 0.8f;
  return d;
}

std::vector<float> values(const prt_transport* t, bool std_error = false) {
  prt_transport_info info = {sizeof info};
  REQUIRE(prt_transport_get(t, &info) == PRT_OK);
  const size_t n = info.vertex_count * size_t(info.channels) * size_t(prt_sh_count(info.order));
  const float* p = std_error ? info.std_error : info.data;
  REQUIRE(p != nullptr);
  return std::vector<float>(p, p + n);
}

// The ranges [0, a), [a, b), [b, n) baked as shards that exchange every vertex's bounce source,
// as prt.distributed does, and joined.
prt_transport* sharded(prt_context* ctx, prt_scene* s, prt_bake_desc d, const std::vector<size_t>& cuts) {
  const size_t n = vertices(s);
  std::vector<size_t> edges = {0};
  edges.insert(edges.end(), cuts.begin(), cuts.end());
  edges.push_back(n);
  std::vector<prt_bake_shard*> shards;
  for (size_t i = 0; i + 1 < edges.size(); ++i) {
    d.first_vertex = edges[i], d.vertex_count = edges[i + 1] - edges[i];
    prt_bake_shard* sh = nullptr;
    const prt_status status = prt_bake_shard_create(s, &d, &sh);
    INFO(prt_last_error(ctx));
    REQUIRE(status == PRT_OK);
    shards.push_back(sh);
  }
  for (int b = 0; b < d.bounces; ++b) {
    std::vector<float> prev;
    for (prt_bake_shard* sh : shards) {
      const float* rows = nullptr;
      size_t floats = 0;
      REQUIRE(prt_bake_shard_source(sh, &rows, &floats) == PRT_OK);
      prev.insert(prev.end(), rows, rows + floats);
    }
    for (prt_bake_shard* sh : shards) REQUIRE(prt_bake_shard_bounce(sh, prev.data(), prev.size()) == PRT_OK);
  }
  std::vector<prt_transport*> parts;
  for (prt_bake_shard* sh : shards) {
    prt_transport* t = nullptr;
    const prt_status status = prt_bake_shard_finish(sh, &t);
    INFO(prt_last_error(ctx));
    REQUIRE(status == PRT_OK);
    parts.push_back(t);
    prt_bake_shard_destroy(sh);
  }
  prt_transport* joined = nullptr;
  REQUIRE(prt_transport_join(parts.data(), parts.size(), &joined) == PRT_OK);
  for (prt_transport* t : parts) prt_transport_destroy(t);
  return joined;
}

void check_same(prt_context* ctx, prt_scene* s, const prt_bake_desc& d, const std::vector<size_t>& cuts) {
  Owned whole, parts;
  prt_bake_desc w = d;
  REQUIRE(prt_bake(s, &w, &whole.t) == PRT_OK);
  parts.t = sharded(ctx, s, d, cuts);
  const std::vector<float> a = values(whole.t), b = values(parts.t);
  REQUIRE(a.size() == b.size());
  CHECK(std::memcmp(a.data(), b.data(), a.size() * 4) == 0);
  const std::vector<float> ea = values(whole.t, true), eb = values(parts.t, true);
  CHECK(std::memcmp(ea.data(), eb.data(), ea.size() * 4) == 0);
  prt_bake_stats sa = {sizeof sa}, sb = {sizeof sb};
  REQUIRE(prt_transport_stats(whole.t, &sa) == PRT_OK);
  REQUIRE(prt_transport_stats(parts.t, &sb) == PRT_OK);
  CHECK(sb.vertices == sa.vertices);
  CHECK(sb.exact_vertices == sa.exact_vertices);
  CHECK(sb.samples_min == sa.samples_min);
  CHECK(sb.samples_max == sa.samples_max);
  CHECK(sb.samples_mean == sa.samples_mean);
  CHECK(sb.bounces == sa.bounces);
  CHECK(sb.passes == sa.passes);
  // Both from the float std_error and data (estimated_error_of), so equal to the last bit (issue 27).
  CHECK(sb.estimated_error == sa.estimated_error);
  CHECK(sb.target_error == sa.target_error);
  CHECK(sb.direct_rays == sa.direct_rays);
  CHECK(sb.bounce_rays == sa.bounce_rays);
  // The rays are equal where both keep their hits (the parts then re-trace nothing either).
  CHECK(sb.rays == sa.rays);
  // Files are their data's: the same .prtt bytes.
  prt_test::TempDir dir("shard");
  REQUIRE(prt_transport_write_error_map(ctx, whole.t, dir.file("whole.prtt").c_str()) == PRT_OK);
  REQUIRE(prt_transport_write_error_map(ctx, parts.t, dir.file("parts.prtt").c_str()) == PRT_OK);
  CHECK(prt_test::read_file(dir.file("whole.prtt")) == prt_test::read_file(dir.file("parts.prtt")));
}

}  // namespace

TEST_CASE("Interreflected shards that exchange their bounces bake the whole bake's bytes for every sampler", "[shard]") {
  prt_test::Context ctx;
  prt_scene* s = load(ctx, "meshes/teapot_1k.obj");
  for (prt_sampler sampler : {PRT_SAMPLER_COSINE, PRT_SAMPLER_HEMISPHERE, PRT_SAMPLER_FIBONACCI, PRT_SAMPLER_STRATIFIED,
                              PRT_SAMPLER_RANDOM}) {
    INFO("sampler " << int(sampler));
    check_same(ctx, s, interreflected(sampler), {101, 400});
  }
  prt_scene_destroy(s);
}

TEST_CASE("Sharded interreflection equals the whole bake with geometric units and a coloured albedo", "[shard]") {
  prt_test::Context ctx;
  prt_scene* s = load(ctx, "meshes/cornell_box.obj");  // per-face colours: three channels
  prt_bake_desc d = interreflected(PRT_SAMPLER_DEFAULT);
  d.units = PRT_UNITS_GEOMETRIC;
  d.bounces = 3;
  d.estimator = PRT_ESTIMATOR_PLAIN;
  const size_t n = vertices(s);
  check_same(ctx, s, d, {n / 3, n / 3 + 1});  // a one-vertex shard too
  int channels = 0;
  prt_test::bake_floats(ctx, s, d, &channels);
  CHECK(channels == 3);
  prt_scene_destroy(s);
}

TEST_CASE("Sharded interreflection equals the whole bake when the hits are re-traced", "[shard]") {
  prt_test::Context ctx;
  prt_scene* s = load(ctx, "meshes/teapot_1k.obj");
  prt_bake_desc d = interreflected(PRT_SAMPLER_COSINE);
  Owned whole, parts;
  REQUIRE(prt_bake(s, &d, &whole.t) == PRT_OK);
  prt::set_hit_budget_for_tests(1);  // every chunk re-traced for every bounce, in each shard
  parts.t = sharded(ctx, s, d, {300, 301, 450});
  prt::set_hit_budget_for_tests(0);
  const std::vector<float> a = values(whole.t), b = values(parts.t);
  CHECK(std::memcmp(a.data(), b.data(), a.size() * 4) == 0);
  prt_scene_destroy(s);
}

TEST_CASE("Shadowed and unshadowed shards are prt_bake of their range and join to the whole bake", "[shard]") {
  prt_test::Context ctx;
  prt_scene* s = load(ctx, "meshes/teapot_1k.obj");
  for (prt_transport_type type : {PRT_TRANSPORT_UNSHADOWED, PRT_TRANSPORT_SHADOWED}) {
    prt_bake_desc d = interreflected(PRT_SAMPLER_HEMISPHERE);
    d.type = type;
    d.bounces = 0;
    if (type == PRT_TRANSPORT_UNSHADOWED) d.samples = 0, d.sampler = PRT_SAMPLER_DEFAULT, d.seed = 0;
    INFO("type " << int(type));
    check_same(ctx, s, d, {5, 300});
    prt_bake_shard* sh = nullptr;
    REQUIRE(prt_bake_shard_create(s, &d, &sh) == PRT_OK);
    const float* rows = nullptr;
    CHECK(prt_bake_shard_source(sh, &rows, nullptr) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK(std::string(prt_last_error(ctx)).find("no bounces to gather") != std::string::npos);
    prt_bake_shard_destroy(sh);
  }
  prt_scene_destroy(s);
}

// The target-error pilot and allocation are per range (prt.h, "Sharded bakes"): a range meets the
// target by itself and is reproducible; its rows are the whole bake's where the pilot is all
// that ran; the whole range is prt_bake's bake.
TEST_CASE("A target-error range allocates over its own vertices", "[shard]") {
  prt_test::Context ctx;
  prt_scene* s = load(ctx, "meshes/teapot_1k.obj");
  const size_t n = vertices(s);
  for (prt_sampler sampler : {PRT_SAMPLER_COSINE, PRT_SAMPLER_HEMISPHERE, PRT_SAMPLER_FIBONACCI, PRT_SAMPLER_STRATIFIED,
                              PRT_SAMPLER_RANDOM}) {
    INFO("sampler " << int(sampler));
    prt_bake_desc d = {sizeof d};
    d.order = 2;
    d.type = PRT_TRANSPORT_SHADOWED;
    d.sampler = sampler;
    d.samples = 16384;  // the cap
    d.seed = 3;
    d.target_error = 0.5;  // the pilot meets it: one pass, per range or whole
    Owned whole, part, again;
    REQUIRE(prt_bake(s, &d, &whole.t) == PRT_OK);
    d.first_vertex = 200, d.vertex_count = 300;
    REQUIRE(prt_bake(s, &d, &part.t) == PRT_OK);
    prt_bake_stats st = {sizeof st};
    REQUIRE(prt_transport_stats(part.t, &st) == PRT_OK);
    REQUIRE(st.passes == 1);
    const std::vector<float> a = values(whole.t), b = values(part.t);
    CHECK(std::memcmp(b.data(), a.data() + 200 * 9, b.size() * 4) == 0);
    // A strict target: more passes, allocated over the range; it meets the target on its own.
    d.target_error = 0.02;
    prt_transport_destroy(part.t);  // each bake gets a fresh handle: the old one is not leaked
    part.t = nullptr;
    REQUIRE(prt_bake(s, &d, &part.t) == PRT_OK);
    REQUIRE(prt_bake(s, &d, &again.t) == PRT_OK);
    REQUIRE(prt_transport_stats(part.t, &st) == PRT_OK);
    CHECK(st.passes > 1);
    CHECK(st.estimated_error <= 0.02);
    CHECK(values(part.t) == values(again.t));
    // The whole range with a target is prt_bake's whole bake.
    d.first_vertex = 0, d.vertex_count = n;
    prt_transport_destroy(whole.t);
    whole.t = nullptr;
    REQUIRE(prt_bake(s, &d, &whole.t) == PRT_OK);
    prt_bake_desc all = d;
    all.vertex_count = 0;
    prt_transport_destroy(again.t);
    again.t = nullptr;
    REQUIRE(prt_bake(s, &all, &again.t) == PRT_OK);
    CHECK(values(whole.t) == values(again.t));
  }
  prt_scene_destroy(s);
}

TEST_CASE("prt_bake_shard calls refuse what a sharded bake cannot do", "[shard]") {
  prt_test::Context ctx;
  prt_scene* s = load(ctx, "meshes/teapot_1k.obj");
  const size_t n = vertices(s);
  auto error = [&] { return std::string(prt_last_error(ctx)); };
  prt_bake_desc d = interreflected(PRT_SAMPLER_COSINE);
  prt_bake_shard* sh = nullptr;
  d.bounces = PRT_BOUNCES_AUTO;
  d.target_error = 0.05;
  CHECK(prt_bake_shard_create(s, &d, &sh) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(sh == nullptr);
  CHECK(error().rfind("prt_bake_desc.bounces PRT_BOUNCES_AUTO: a shard's bounces must be given", 0) == 0);
  d = interreflected(PRT_SAMPLER_COSINE);
  d.first_vertex = n;
  CHECK(prt_bake_shard_create(s, &d, &sh) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(error().rfind("prt_bake_desc.first_vertex", 0) == 0);
  d.first_vertex = 10, d.vertex_count = 20;
  REQUIRE(prt_bake_shard_create(s, &d, &sh) == PRT_OK);
  const float* rows = nullptr;
  size_t floats = 0;
  REQUIRE(prt_bake_shard_source(sh, &rows, &floats) == PRT_OK);
  CHECK(floats == 20 * 9);
  prt_transport* t = nullptr;
  CHECK(prt_bake_shard_finish(sh, &t) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(error() == "prt_bake_shard_finish: 0 of the shard's 2 bounces (prt_bake_desc.bounces) are done");
  std::vector<float> prev(n * 9, 0.0f);
  CHECK(prt_bake_shard_bounce(sh, prev.data(), prev.size() - 1) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(error().find("is not the " + std::to_string(n * 9) + " of every vertex's rows") != std::string::npos);
  prev[7] = NAN;
  CHECK(prt_bake_shard_bounce(sh, prev.data(), prev.size()) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(error() == "prt_bake_shard_bounce: prev[7] is not finite");
  prev[7] = 0;
  REQUIRE(prt_bake_shard_bounce(sh, prev.data(), prev.size()) == PRT_OK);
  REQUIRE(prt_bake_shard_bounce(sh, prev.data(), prev.size()) == PRT_OK);
  CHECK(prt_bake_shard_bounce(sh, prev.data(), prev.size()) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(error() == "prt_bake_shard_bounce: the shard's 2 bounces (prt_bake_desc.bounces) are done");
  REQUIRE(prt_bake_shard_finish(sh, &t) == PRT_OK);
  prt_transport_destroy(t);
  CHECK(prt_bake_shard_finish(sh, &t) == PRT_ERROR_INVALID_ARGUMENT);
  prt_bake_shard_destroy(sh);
  prt_bake_shard_destroy(nullptr);
  CHECK(prt_bake_shard_bounce(nullptr, prev.data(), prev.size()) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(std::string(prt_last_error(nullptr)) == "shard is NULL");
  prt_scene_destroy(s);
}

TEST_CASE("prt_transport_join refuses parts of different bakes", "[shard]") {
  prt_test::Context ctx;
  prt_scene* s = prt_test::triangle_scene(ctx);
  prt_bake_desc d = {sizeof d};
  Owned a, b, j;
  REQUIRE(prt_bake(s, &d, &a.t) == PRT_OK);
  d.order = 3;
  REQUIRE(prt_bake(s, &d, &b.t) == PRT_OK);
  const prt_transport* parts[] = {a.t, b.t};
  CHECK(prt_transport_join(parts, 2, &j.t) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(std::string(prt_last_error(nullptr)) == "parts[1] has order 3, parts[0] 0: the parts of one bake are joined");
  CHECK(prt_transport_join(parts, 0, &j.t) == PRT_ERROR_INVALID_ARGUMENT);
  const prt_transport* none[] = {a.t, nullptr};
  CHECK(prt_transport_join(none, 2, &j.t) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(std::string(prt_last_error(nullptr)) == "parts[1] is NULL");
  prt_scene_destroy(s);
}

TEST_CASE("prt_transport_encode and decode carry everything a transport holds", "[shard]") {
  prt_test::Context ctx;
  prt_scene* s = load(ctx, "meshes/teapot_1k.obj");
  prt_bake_desc d = interreflected(PRT_SAMPLER_HEMISPHERE);
  Owned t, back;
  REQUIRE(prt_bake(s, &d, &t.t) == PRT_OK);
  size_t n = 0;
  REQUIRE(prt_transport_encode(t.t, nullptr, 0, &n) == PRT_OK);
  std::vector<unsigned char> bytes(n);
  CHECK(prt_transport_encode(t.t, bytes.data(), n - 1, &n) == PRT_ERROR_INVALID_ARGUMENT);
  REQUIRE(prt_transport_encode(t.t, bytes.data(), bytes.size(), &n) == PRT_OK);
  REQUIRE(prt_transport_decode(bytes.data(), bytes.size(), &back.t) == PRT_OK);
  CHECK(values(t.t) == values(back.t));
  CHECK(values(t.t, true) == values(back.t, true));
  prt_bake_stats sa = {sizeof sa}, sb = {sizeof sb};
  REQUIRE(prt_transport_stats(t.t, &sa) == PRT_OK);
  REQUIRE(prt_transport_stats(back.t, &sb) == PRT_OK);
  CHECK(sb.type == sa.type);
  CHECK(sb.vertices == sa.vertices);
  CHECK(sb.exact_vertices == sa.exact_vertices);
  CHECK(sb.rays == sa.rays);
  CHECK(sb.samples_mean == sa.samples_mean);
  CHECK(sb.estimated_error == sa.estimated_error);
  CHECK(sb.bounces == sa.bounces);
  CHECK(sb.bounce_tail == sa.bounce_tail);
  CHECK(sb.bake_seconds == sa.bake_seconds);
  prt_transport* bad = nullptr;
  CHECK(prt_transport_decode(bytes.data(), bytes.size() - 1, &bad) == PRT_ERROR_BAD_INPUT);
  CHECK(std::string(prt_last_error(nullptr)).rfind("prt_transport_decode: truncated", 0) == 0);
  bytes[0] = 'X';
  CHECK(prt_transport_decode(bytes.data(), bytes.size(), &bad) == PRT_ERROR_BAD_INPUT);
  CHECK(bad == nullptr);
  prt_scene_destroy(s);
}
