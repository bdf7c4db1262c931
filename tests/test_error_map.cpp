// The .prtt error map (docs/formats.md, "Error map"): flags bit 0 of the version 2 header and
// the standard errors after the data. Files without it are unchanged byte for byte; files with it
// round-trip through prt_transport_read / prt_transport_write_error_map; malformed maps are
// refused naming the file and the field; apply_albedo scales the errors as it scales the values.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/prtt.hpp"
#include "prt.h"
#include "support.hpp"

using prt_test::TempDir;

namespace {

// 4 vertices, 3 channels, order 1, geometric shadowed; errors that differ per vertex, one vertex
// exact (0).
prt::TransportFile with_map() {
  prt::TransportFile t;
  t.order = 1;
  t.channels = 3;
  t.vertex_count = 4;
  t.units = 1;
  t.type = PRT_TRANSPORT_SHADOWED;
  t.data.resize(4 * 3 * 4);
  t.std_error.resize(t.data.size());
  for (size_t i = 0; i < t.data.size(); ++i) {
    t.data[i] = float(i) * 0.25f - 3.0f;
    t.std_error[i] = i / 12 == 2 ? 0.0f : 0.001f * float(i + 1);
  }
  t.error_map = true;
  return t;
}

uint32_t u32_at(const std::string& b, size_t at) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= uint32_t(uint8_t(b[at + size_t(i)])) << (8 * i);
  return v;
}
void set_u32(std::string& b, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + size_t(i)] = char((v >> (8 * i)) & 0xff);
}
void set_f32(std::string& b, size_t at, float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  set_u32(b, at, u);
}

std::string error_of(const std::string& path) {
  try {
    prt::read_transport(path);
  } catch (const prt::Error& e) {
    return e.what();
  }
  return "";
}

double expected_error(const std::vector<float>& data, const std::vector<float>& se) {
  double a = 0, b = 0;
  for (float e : se) a += double(e) * e;
  for (float d : data) b += double(d) * d;
  return std::sqrt(a) / std::sqrt(b);
}

}  // namespace

TEST_CASE("error map: layout, flag and round trip of the file", "[formats][prtt][error_map]") {
  TempDir dir("errmap-layout");
  const prt::TransportFile t = with_map();
  const std::string bytes = prt::encode_transport(t);
  const size_t n = t.data.size();
  REQUIRE(bytes.size() == 48 + 2 * 4 * n);
  CHECK(u32_at(bytes, 44) == 1);  // flags bit 0
  // The data where it always is; the map right after it, same layout.
  float first_data, map_v2_c1_k3;
  std::memcpy(&first_data, bytes.data() + 48, 4);
  std::memcpy(&map_v2_c1_k3, bytes.data() + 48 + 4 * n + 4 * ((1 * 3 + 1) * 4 + 3), 4);
  CHECK(first_data == t.data[0]);
  CHECK(map_v2_c1_k3 == t.std_error[(1 * 3 + 1) * 4 + 3]);

  // Without the map: the bytes before it, with the flag clear, exactly.
  prt::TransportFile plain = t;
  plain.error_map = false;
  plain.std_error.clear();
  const std::string plain_bytes = prt::encode_transport(plain);
  REQUIRE(plain_bytes.size() == 48 + 4 * n);
  CHECK(u32_at(plain_bytes, 44) == 0);
  std::string expect = bytes.substr(0, 48 + 4 * n);
  set_u32(expect, 44, 0);
  CHECK(plain_bytes == expect);

  const std::string path = dir.file("t.prtt");
  prt_test::write_file(path, bytes);
  const prt::TransportFile back = prt::read_transport(path);
  CHECK(back.error_map);
  CHECK(back.std_error == t.std_error);
  CHECK(back.data == t.data);
  CHECK(prt::encode_transport(back) == bytes);
  prt_test::write_file(path, plain_bytes);
  const prt::TransportFile back_plain = prt::read_transport(path);
  CHECK_FALSE(back_plain.error_map);
  CHECK(back_plain.std_error.empty());
  CHECK(prt::encode_transport(back_plain) == plain_bytes);
}

TEST_CASE("error map: prt_transport_read gives std_error and the estimated error, and writes it back", "[prtt][error_map]") {
  TempDir dir("errmap-api");
  const prt::TransportFile t = with_map();
  const std::string bytes = prt::encode_transport(t);
  prt_test::write_file(dir.file("map.prtt"), bytes);
  prt_test::Context ctx;

  prt_transport* tr = nullptr;
  REQUIRE(prt_transport_read(ctx, dir.file("map.prtt").c_str(), &tr) == PRT_OK);
  prt_transport_info info = {sizeof info};
  REQUIRE(prt_transport_get(tr, &info) == PRT_OK);
  REQUIRE(info.std_error != nullptr);
  CHECK(std::memcmp(info.std_error, t.std_error.data(), 4 * t.std_error.size()) == 0);
  prt_bake_stats st = {sizeof st};
  REQUIRE(prt_transport_stats(tr, &st) == PRT_OK);
  CHECK(st.type == PRT_TRANSPORT_SHADOWED);
  CHECK(st.order == 1);
  CHECK(st.vertices == 4);
  CHECK(st.estimated_error == Approx(expected_error(t.data, t.std_error)).epsilon(1e-12));
  CHECK(st.estimated_error > 0);
  CHECK(st.rays == 0);
  CHECK(st.bake_seconds == 0);
  CHECK(st.target_error == 0);

  // Read + write_error_map: the same bytes. Read + write: the file without its map.
  REQUIRE(prt_transport_write_error_map(ctx, tr, dir.file("again.prtt").c_str()) == PRT_OK);
  CHECK(prt_test::read_file(dir.file("again.prtt")) == bytes);
  REQUIRE(prt_transport_write(ctx, tr, dir.file("plain.prtt").c_str()) == PRT_OK);
  const std::string plain = prt_test::read_file(dir.file("plain.prtt"));
  REQUIRE(plain.size() == 48 + 4 * t.data.size());
  CHECK(u32_at(plain, 44) == 0);
  CHECK(plain.compare(48, std::string::npos, bytes, 48, 4 * t.data.size()) == 0);

  // That file, read: no std_error, estimated error unknown (-1); written back unchanged; and
  // write_error_map refuses it, writing nothing.
  prt_transport* tp = nullptr;
  REQUIRE(prt_transport_read(ctx, dir.file("plain.prtt").c_str(), &tp) == PRT_OK);
  REQUIRE(prt_transport_get(tp, &info) == PRT_OK);
  CHECK(info.std_error == nullptr);
  REQUIRE(prt_transport_stats(tp, &st) == PRT_OK);
  CHECK(st.estimated_error == -1);
  CHECK(st.vertices == 4);
  CHECK(st.order == 1);
  REQUIRE(prt_transport_write(ctx, tp, dir.file("plain2.prtt").c_str()) == PRT_OK);
  CHECK(prt_test::read_file(dir.file("plain2.prtt")) == plain);
  CHECK(prt_transport_write_error_map(ctx, tp, dir.file("none.prtt").c_str()) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK_THAT(prt_last_error(ctx), Catch::Contains("no std_error"));
  CHECK_FALSE(prt_test::file_exists(dir.file("none.prtt")));
  CHECK(prt_transport_write_error_map(ctx, nullptr, dir.file("none.prtt").c_str()) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(prt_transport_write_error_map(ctx, tr, nullptr) == PRT_ERROR_INVALID_ARGUMENT);
  prt_transport_destroy(tp);
  prt_transport_destroy(tr);

  // Every error 0 (an exact transport): estimated error 0.
  prt::TransportFile exact = with_map();
  std::fill(exact.std_error.begin(), exact.std_error.end(), 0.0f);
  prt_test::write_file(dir.file("exact.prtt"), prt::encode_transport(exact));
  REQUIRE(prt_transport_read(ctx, dir.file("exact.prtt").c_str(), &tr) == PRT_OK);
  REQUIRE(prt_transport_stats(tr, &st) == PRT_OK);
  CHECK(st.estimated_error == 0);
  prt_transport_destroy(tr);
}

TEST_CASE("error map: files without one are unchanged, and version 1 files have none", "[prtt][error_map]") {
  // The fuzz corpus' transport files, as prt 0.2 wrote them: read and written back, the same bytes.
  TempDir dir("errmap-old");
  prt_test::Context ctx;
  for (const char* name : {"o0.prtt", "o1c3.prtt", "o1c3_v2.prtt", "o2.prtt", "empty.prtt"}) {
    INFO(name);
    const std::string path = prt_test::source_path(std::string("fuzz/corpus/transport/") + name);
    const std::string bytes = prt_test::read_file(path);
    prt_transport* t = nullptr;
    const prt_status s = prt_transport_read(ctx, path.c_str(), &t);
    if (s != PRT_OK) continue;  // a seed that is meant to fail
    prt_transport_info info = {sizeof info};
    REQUIRE(prt_transport_get(t, &info) == PRT_OK);
    CHECK(info.std_error == nullptr);
    REQUIRE(prt_transport_write(ctx, t, dir.file("back.prtt").c_str()) == PRT_OK);
    CHECK(prt_test::read_file(dir.file("back.prtt")) == bytes);
    prt_transport_destroy(t);
  }
  // Version 1: its reserved word stays reserved (bit 0 is no flag there), and encode refuses a
  // map for it.
  prt::TransportFile v1 = with_map();
  v1.version = 1;
  CHECK_THROWS_WITH(prt::encode_transport(v1), Catch::Contains("a version 1 file has no error map"));
  v1.error_map = false;
  v1.std_error.clear();
  std::string b1 = prt::encode_transport(v1);
  set_u32(b1, 28, 1);
  prt_test::write_file(dir.file("v1.prtt"), b1);
  CHECK_THAT(error_of(dir.file("v1.prtt")), Catch::Contains("reserved field (bytes 28-31) is 1, not 0"));
}

TEST_CASE("error map: malformed maps are refused, naming the file and the field", "[formats][prtt][error_map]") {
  TempDir dir("errmap-bad");
  const std::string path = dir.file("t.prtt");
  const prt::TransportFile t = with_map();
  const size_t n = t.data.size(), map_at = 48 + 4 * n;
  const std::string good = prt::encode_transport(t);
  auto bad = [&](const std::string& bytes, const std::string& expected) {
    prt_test::write_file(path, bytes);
    const std::string m = error_of(path);
    INFO("message: " << m);
    CHECK_THAT(m, Catch::StartsWith(path + ": ") && Catch::Contains(expected));
    prt_test::Context ctx;
    prt_transport* out = reinterpret_cast<prt_transport*>(&out);
    CHECK(prt_transport_read(ctx, path.c_str(), &out) == PRT_ERROR_BAD_INPUT);
    CHECK(out == nullptr);
    CHECK_THAT(prt_last_error(ctx), Catch::StartsWith(path + ": ") && Catch::Contains(expected));
  };
  bad(good.substr(0, good.size() - 4),
      "truncated error map (flags bit 0): 188 bytes after the data, vertex_count 4 needs 192");
  bad(good.substr(0, map_at), "truncated error map (flags bit 0): 0 bytes after the data");
  bad(good + "ab", "2 extra bytes after the error map (vertex_count 4 needs 192)");
  std::string b = good;
  set_f32(b, map_at + 4 * 5, std::numeric_limits<float>::quiet_NaN());
  bad(b, "error map (std_error) vertex 0 channel 1 coefficient 1 is not finite (NaN)");
  b = good;
  set_f32(b, map_at + 4 * (n - 1), std::numeric_limits<float>::infinity());
  bad(b, "error map (std_error) vertex 3 channel 2 coefficient 3 is not finite (Inf)");
  b = good;
  set_f32(b, map_at + 4 * 13, -0.5f);
  bad(b, "error map (std_error) vertex 1 channel 0 coefficient 1 is negative (-0.500000)");
  b = good;
  set_u32(b, 44, 3);
  bad(b, "flags (bytes 44-47) is 3: bits 0x2 are not defined");
  // The flag clear on a file that has the map: the map's bytes are extra.
  b = good;
  set_u32(b, 44, 0);
  bad(b, std::to_string(4 * n) + " extra bytes after the data");

  // encode_transport refuses what it could not read back.
  prt::TransportFile e = t;
  e.std_error.pop_back();
  CHECK_THROWS_WITH(prt::encode_transport(e), Catch::Contains("the error map has 47 floats, the data 48"));
  e = t;
  e.std_error[7] = -1e-3f;
  CHECK_THROWS_WITH(prt::encode_transport(e), Catch::Contains("error map (std_error) vertex 0 channel 1 coefficient 3"));
  e = t;
  e.std_error[0] = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_WITH(prt::encode_transport(e), Catch::Contains("not finite and >= 0"));
}

TEST_CASE("error map: apply_albedo scales the standard errors as the values", "[prtt][error_map]") {
  // A geometric transport with its errors, for a mesh of 4 vertices (two triangles): T = rho/pi G,
  // so se(T) = rho/pi se(G), per vertex and channel; the estimated error is that of T.
  TempDir dir("errmap-albedo");
  prt::TransportFile g = with_map();
  g.channels = 1;
  g.data.resize(4 * 4);
  g.std_error.resize(4 * 4);
  std::fill(g.std_error.begin() + 8, g.std_error.begin() + 12, 0.0f);  // vertex 2 exact
  prt_test::write_file(dir.file("g.prtt"), prt::encode_transport(g));
  prt_test::write_file(dir.file("quad.obj"), "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n");
  prt_test::Context ctx;
  prt_scene* scene = nullptr;
  REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
  REQUIRE(prt_scene_load_mesh(scene, dir.file("quad.obj").c_str(), nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(scene) == PRT_OK);
  prt_transport* geo = nullptr;
  REQUIRE(prt_transport_read(ctx, dir.file("g.prtt").c_str(), &geo) == PRT_OK);
  const float rho[3] = {0.5f, 0.25f, 1.0f};
  prt_transport* rad = nullptr;
  REQUIRE(prt_transport_apply_albedo(geo, scene, rho, &rad) == PRT_OK);
  prt_transport_info info = {sizeof info};
  REQUIRE(prt_transport_get(rad, &info) == PRT_OK);
  REQUIRE(info.channels == 3);
  REQUIRE(info.std_error != nullptr);
  std::vector<float> data(info.data, info.data + 4 * 3 * 4), se(info.std_error, info.std_error + 4 * 3 * 4);
  for (size_t v = 0; v < 4; ++v)
    for (size_t c = 0; c < 3; ++c)
      for (size_t k = 0; k < 4; ++k) {
        const float want = float(rho[c] / M_PI * g.std_error[v * 4 + k]);
        CHECK(se[(v * 3 + c) * 4 + k] == Approx(want).epsilon(1e-6));
      }
  CHECK(se[(2 * 3 + 1) * 4] == 0.0f);  // the exact vertex stays exact
  prt_bake_stats st = {sizeof st};
  REQUIRE(prt_transport_stats(rad, &st) == PRT_OK);
  CHECK(st.estimated_error == Approx(expected_error(data, se)).epsilon(1e-9));
  CHECK(st.vertices == 4);
  // Written with its map and read back: the same errors.
  REQUIRE(prt_transport_write_error_map(ctx, rad, dir.file("rad.prtt").c_str()) == PRT_OK);
  prt_transport* back = nullptr;
  REQUIRE(prt_transport_read(ctx, dir.file("rad.prtt").c_str(), &back) == PRT_OK);
  REQUIRE(prt_transport_get(back, &info) == PRT_OK);
  REQUIRE(info.std_error != nullptr);
  CHECK(std::memcmp(info.std_error, se.data(), 4 * se.size()) == 0);
  prt_transport_destroy(back);
  prt_transport_destroy(rad);

  // Without errors in, none out.
  prt_transport* plain = nullptr;
  REQUIRE(prt_transport_write(ctx, geo, dir.file("g_plain.prtt").c_str()) == PRT_OK);
  prt_transport_destroy(geo);
  REQUIRE(prt_transport_read(ctx, dir.file("g_plain.prtt").c_str(), &geo) == PRT_OK);
  REQUIRE(prt_transport_apply_albedo(geo, scene, rho, &plain) == PRT_OK);
  REQUIRE(prt_transport_get(plain, &info) == PRT_OK);
  CHECK(info.std_error == nullptr);
  prt_transport_destroy(plain);
  prt_transport_destroy(geo);
  prt_scene_destroy(scene);
}
