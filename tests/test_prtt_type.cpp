// The binary transport file keeps what apply_albedo needs (docs/formats.md, version 2): the
// transport type and the albedo the bake gave vertices without their own. A transport read back
// from a file is checked as the baked one is: an interreflected G takes only the albedo it was
// baked with; unshadowed and shadowed G take any. Version 1 files (no type) are still read.
#include <catch2/catch.hpp>

#include <cstring>
#include <string>
#include <vector>

#include "prt.h"
#include "support.hpp"

namespace {

// Two triangles at a right angle facing each other (a floor y = 0 facing +y and a wall x = 0
// facing +x), so that interreflection bounces light. vertex_albedo: 6 x 3, or NULL.
prt_scene* groove(prt_context* ctx, const float* vertex_albedo = nullptr) {
  static const float positions[18] = {0, 0, 0, 0, 0, 1, 1, 0, 0,   // floor
                                      0, 0, 0, 0, 1, 0, 0, 0, 1};  // wall
  static const uint32_t indices[6] = {0, 1, 2, 3, 4, 5};
  prt_scene* s = nullptr;
  REQUIRE(prt_scene_create(ctx, &s) == PRT_OK);
  prt_mesh_desc m = {sizeof m};
  m.positions = positions;
  m.vertex_count = 6;
  m.indices = indices;
  m.triangle_count = 2;
  m.albedo = vertex_albedo;
  REQUIRE(prt_scene_add_mesh(s, &m, nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(s) == PRT_OK);
  return s;
}

struct Case {
  const char* name;
  prt_transport_type type;
  float albedo[3];
  int channels;  // of the geometric transport
};

std::vector<float> floats_of(const prt_transport* t) {
  prt_transport_info info = {sizeof info};
  REQUIRE(prt_transport_get(t, &info) == PRT_OK);
  return std::vector<float>(info.data, info.data + info.vertex_count * size_t(info.channels) *
                                                       size_t(prt_sh_count(info.order)));
}

int channels_of(const prt_transport* t) {
  prt_transport_info info = {sizeof info};
  REQUIRE(prt_transport_get(t, &info) == PRT_OK);
  return info.channels;
}

prt_transport* bake(prt_scene* s, prt_context* ctx, prt_transport_type type, const float albedo[3]) {
  prt_bake_desc d = {sizeof d};
  d.order = 1;
  d.type = type;
  d.bounces = 1;
  d.samples = 16;
  d.units = PRT_UNITS_GEOMETRIC;
  for (int c = 0; c < 3; ++c) d.albedo[c] = albedo[c];
  prt_transport* t = nullptr;
  INFO(prt_last_error(ctx));
  REQUIRE(prt_bake(s, &d, &t) == PRT_OK);
  return t;
}

// The bytes of a version-1 file: 32-byte header, then the data.
std::string v1_file(uint32_t order, uint32_t channels, uint64_t vertices, uint32_t units,
                    const std::vector<float>& data) {
  std::string b(32, '\0');
  auto u32 = [&](size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) b[at + size_t(i)] = char((v >> (8 * i)) & 0xff);
  };
  std::memcpy(&b[0], "PRTT", 4);
  u32(4, 1);
  u32(8, order);
  u32(12, channels);
  for (int i = 0; i < 8; ++i) b[16 + size_t(i)] = char((vertices >> (8 * i)) & 0xff);
  u32(24, units);
  b.append(reinterpret_cast<const char*>(data.data()), data.size() * 4);  // little-endian host
  return b;
}

}  // namespace

TEST_CASE(".prtt: write, read and apply_albedo keep each transport type", "[formats][prtt]") {
  prt_test::Context ctx;
  prt_test::TempDir dir("prtt-type");
  prt_scene* s = groove(ctx);
  const Case cases[] = {{"unshadowed", PRT_TRANSPORT_UNSHADOWED, {0, 0, 0}, 1},
                        {"shadowed", PRT_TRANSPORT_SHADOWED, {0.5f, 0.5f, 0.5f}, 1},
                        {"interreflected grey", PRT_TRANSPORT_INTERREFLECTED, {0.5f, 0.5f, 0.5f}, 1},
                        {"interreflected RGB", PRT_TRANSPORT_INTERREFLECTED, {0.8f, 0.4f, 0.2f}, 3}};
  for (const Case& c : cases) {
    INFO(c.name);
    prt_transport* baked = bake(s, ctx, c.type, c.albedo);
    REQUIRE(channels_of(baked) == c.channels);
    const std::string path = dir.file(std::string(c.name) + ".prtt");
    REQUIRE(prt_transport_write(ctx, baked, path.c_str()) == PRT_OK);
    prt_transport* read = nullptr;
    REQUIRE(prt_transport_read(ctx, path.c_str(), &read) == PRT_OK);
    CHECK(floats_of(read) == floats_of(baked));

    // The albedo it was baked with: the read transport gives what the baked one gives.
    prt_transport *from_baked = nullptr, *from_read = nullptr;
    REQUIRE(prt_transport_apply_albedo(baked, s, c.albedo, &from_baked) == PRT_OK);
    const prt_status st = prt_transport_apply_albedo(read, s, c.albedo, &from_read);
    INFO(prt_last_error(ctx));
    REQUIRE(st == PRT_OK);
    CHECK(floats_of(from_read) == floats_of(from_baked));
    prt_transport_destroy(from_baked);
    prt_transport_destroy(from_read);

    // Another albedo: fine for unshadowed and shadowed G, refused for an interreflected one.
    const float other[3] = {0.3f, 0.6f, 0.9f};
    const float other_grey[3] = {0.25f, 0.25f, 0.25f};
    for (const float* a : {other, other_grey}) {
      for (const prt_transport* t : {static_cast<const prt_transport*>(baked), static_cast<const prt_transport*>(read)}) {
        prt_transport* out = nullptr;
        const prt_status r = prt_transport_apply_albedo(t, s, a, &out);
        const std::string m = prt_last_error(ctx);
        INFO(m);
        if (c.type == PRT_TRANSPORT_INTERREFLECTED) {
          CHECK(r == PRT_ERROR_INVALID_ARGUMENT);
          CHECK(out == nullptr);
          CHECK_THAT(m, Catch::Contains("baked with albedo"));
          // The message names both albedos.
          CHECK_THAT(m, Catch::Contains(a == other ? "0.3" : "0.25"));
          CHECK_THAT(m, Catch::Contains(c.albedo[1] == 0.4f ? "0.4" : "0.5"));
        } else {
          CHECK(r == PRT_OK);
          CHECK(channels_of(out) == (a == other ? 3 : 1));
        }
        prt_transport_destroy(out);
      }
    }
    prt_transport_destroy(read);
    prt_transport_destroy(baked);
  }
  prt_scene_destroy(s);
}

TEST_CASE(".prtt: interreflection with every vertex's own albedo takes any fallback albedo", "[formats][prtt]") {
  prt_test::Context ctx;
  prt_test::TempDir dir("prtt-own");
  std::vector<float> own(18);
  for (size_t v = 0; v < 6; ++v) own[3 * v] = 0.9f, own[3 * v + 1] = 0.5f, own[3 * v + 2] = 0.1f;
  prt_scene* s = groove(ctx, own.data());
  const float baked_with[3] = {0.5f, 0.5f, 0.5f};
  prt_transport* baked = bake(s, ctx, PRT_TRANSPORT_INTERREFLECTED, baked_with);
  const std::string path = dir.file("own.prtt");
  REQUIRE(prt_transport_write(ctx, baked, path.c_str()) == PRT_OK);
  prt_transport* read = nullptr;
  REQUIRE(prt_transport_read(ctx, path.c_str(), &read) == PRT_OK);
  const float other[3] = {0.2f, 0.2f, 0.2f};  // no vertex uses it
  prt_transport* out = nullptr;
  CHECK(prt_transport_apply_albedo(read, s, other, &out) == PRT_OK);
  prt_transport_destroy(out);
  prt_transport_destroy(read);
  prt_transport_destroy(baked);
  prt_scene_destroy(s);
}

TEST_CASE(".prtt: version 1 files are still read, and written back as version 1", "[formats][prtt]") {
  prt_test::Context ctx;
  prt_test::TempDir dir("prtt-v1");
  prt_scene* s = groove(ctx);
  const std::vector<float> grey(6 * 4, 0.25f), rgb(6 * 3 * 4, 0.25f);

  // One channel, geometric: the type is unknown; apply_albedo allows it as before version 2.
  const std::string one = v1_file(1, 1, 6, PRT_UNITS_GEOMETRIC, grey);
  prt_test::write_file(dir.file("one.prtt"), one);
  prt_transport* t = nullptr;
  REQUIRE(prt_transport_read(ctx, dir.file("one.prtt").c_str(), &t) == PRT_OK);
  CHECK(floats_of(t) == grey);
  const float a[3] = {0.3f, 0.6f, 0.9f};
  prt_transport* out = nullptr;
  CHECK(prt_transport_apply_albedo(t, s, a, &out) == PRT_OK);
  prt_transport_destroy(out);
  REQUIRE(prt_transport_write(ctx, t, dir.file("one-again.prtt").c_str()) == PRT_OK);
  CHECK(prt_test::read_file(dir.file("one-again.prtt")) == one);  // nothing to record: still v1
  prt_transport_destroy(t);

  // Three channels, geometric: only an interreflection gives that, and a version-1 file does not
  // say which albedo it was baked with: refused, with a message saying why.
  prt_test::write_file(dir.file("rgb.prtt"), v1_file(1, 3, 6, PRT_UNITS_GEOMETRIC, rgb));
  REQUIRE(prt_transport_read(ctx, dir.file("rgb.prtt").c_str(), &t) == PRT_OK);
  const float baked_with[3] = {0.8f, 0.4f, 0.2f};
  CHECK(prt_transport_apply_albedo(t, s, baked_with, &out) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(out == nullptr);
  CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains("version 1"));
  prt_transport_destroy(t);

  // A file prt writes now is version 2.
  prt_transport* baked = bake(s, ctx, PRT_TRANSPORT_SHADOWED, baked_with);
  REQUIRE(prt_transport_write(ctx, baked, dir.file("new.prtt").c_str()) == PRT_OK);
  const std::string bytes = prt_test::read_file(dir.file("new.prtt"));
  REQUIRE(bytes.size() >= 8);
  CHECK(bytes[4] == 2);
  prt_transport_destroy(baked);
  prt_scene_destroy(s);
}
