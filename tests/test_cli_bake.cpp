// `prt bake`: the homework scene end to end, flags, outputs, errors.
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "prt.h"
#include "support.hpp"

using prt_test::run_cli;

namespace {

using prt_test::lines_of;

size_t values_on(const std::string& line) {
  std::istringstream in(line);
  double v;
  size_t n = 0;
  while (in >> v) ++n;
  return n;
}

}  // namespace

TEST_CASE("prt bake prt.xml writes the homework's files for Mary", "[cli][bake]") {
  prt_test::TempDir dir("hw");
  const auto r = run_cli({"bake", prt_test::data_path("games202/prt.xml"), "-o", dir.path});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  // The loader's warnings reach stderr, naming the mesh; the bake goes on.
  CHECK_THAT(r.err, Catch::Contains("prt: warning: ") && Catch::Contains("mary.obj: mtllib Marry.mtl not found: no albedo\n") &&
                        Catch::Contains("mary.obj: 2 degenerate triangles"));
  // conventions section 4: 1 + 3 lines per triangle (10174 triangles), 9 values each, each
  // followed by one space.
  const auto t = lines_of(prt_test::read_file(dir.file("transport.txt")));
  REQUIRE(t.size() == 1 + 30522);
  const long vertices = std::stol(t[0]);
  CHECK(vertices > 0);
  for (size_t i = 1; i < t.size(); ++i) {
    REQUIRE(values_on(t[i]) == 9);
    REQUIRE(t[i].back() == ' ');
  }
  const auto l = lines_of(prt_test::read_file(dir.file("light.txt")));
  REQUIRE(l.size() == 9);
  for (const auto& line : l) CHECK(values_on(line) == 3);

  // The binary file has every vertex, order 2, radiance units (rho = 1: T = G / pi).
  prt_test::Context ctx;
  prt_transport* bin = nullptr;
  REQUIRE(prt_transport_read(ctx, dir.file("transport.prtt").c_str(), &bin) == PRT_OK);
  prt_transport_info info = {sizeof info};
  REQUIRE(prt_transport_get(bin, &info) == PRT_OK);
  CHECK(info.order == 2);
  CHECK(info.channels == 1);
  CHECK(info.units == PRT_UNITS_RADIANCE);
  CHECK(long(info.vertex_count) == vertices);
  // Mary's first corner: transport.txt holds G, the binary file G/pi (9 digits vs float).
  std::istringstream first(t[1]);
  double g0;
  first >> g0;
  bool found = false;
  for (size_t v = 0; v < info.vertex_count && !found; ++v)
    found = std::abs(info.data[9 * v] * 3.14159265358979 - g0) < 1e-6 * std::abs(g0) + 1e-9;
  CHECK(found);
  prt_transport_destroy(bin);
}

TEST_CASE("prt bake from flags: unshadowed of a sphere-like mesh is the closed form", "[cli][bake]") {
  prt_test::TempDir dir("flags");
  const auto r = run_cli({"bake", "--mesh", prt_test::data_path("meshes/bunny_5k.obj"), "--env",
                          prt_test::source_path("data/env/studio.exr"), "--type", "unshadowed", "--order", "3",
                          "--albedo", "0.5,0.25,1", "-o", dir.path});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(lines_of(prt_test::read_file(dir.file("light.txt"))).size() == 16);
  prt_test::Context ctx;
  prt_transport* bin = nullptr;
  REQUIRE(prt_transport_read(ctx, dir.file("transport.prtt").c_str(), &bin) == PRT_OK);
  prt_transport_info info = {sizeof info};
  REQUIRE(prt_transport_get(bin, &info) == PRT_OK);
  CHECK(info.channels == 3);  // a coloured albedo
  CHECK(info.order == 3);
  // Unshadowed T00 = rho/pi * pi * Y00 for every vertex and channel.
  const double y00 = 0.28209479177387814;
  const float rho[3] = {0.5f, 0.25f, 1.0f};
  for (size_t v = 0; v < info.vertex_count; ++v)
    for (int c = 0; c < 3; ++c) REQUIRE(info.data[(v * 3 + c) * 16] == Approx(rho[c] * y00).epsilon(1e-6));
  prt_transport_destroy(bin);
}

TEST_CASE("prt bake: the same seed gives the same bytes - another seed differs", "[cli][bake][determinism]") {
  prt_test::TempDir a("seed-a"), b("seed-b"), c("seed-c");
  const std::string mesh = prt_test::data_path("meshes/bunny_5k.obj"), env = prt_test::source_path("data/env/studio.exr");
  for (const auto& [dir, seed] : {std::pair{&a, "5"}, std::pair{&b, "5"}, std::pair{&c, "6"}}) {
    const auto r = run_cli({"bake", "--mesh", mesh, "--env", env, "--samples", "64", "--seed", seed, "-o", dir->path});
    REQUIRE(r.exit_code == 0);
  }
  CHECK(prt_test::read_file(a.file("transport.prtt")) == prt_test::read_file(b.file("transport.prtt")));
  CHECK(prt_test::read_file(a.file("transport.txt")) == prt_test::read_file(b.file("transport.txt")));
  CHECK(prt_test::read_file(a.file("transport.prtt")) != prt_test::read_file(c.file("transport.prtt")));
}

TEST_CASE("prt bake errors: one line naming the file or option, no output", "[cli][bake][errors]") {
  prt_test::TempDir dir("bake-err");
  const std::string mesh = prt_test::data_path("meshes/bunny_5k.obj"), env = prt_test::source_path("data/env/studio.exr");
  prt_test::write_file(dir.file("broken.xml"), "<scene><integrator type=\"prt\">");
  struct Case {
    std::vector<std::string> args;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {{"bake", dir.file("missing.xml"), "-o", dir.path}, "missing.xml"},
      {{"bake", dir.file("broken.xml"), "-o", dir.path}, "broken.xml"},
      {{"bake", "--mesh", mesh, "-o", dir.path}, "--env"},
      {{"bake", prt_test::data_path("games202/prt.xml"), "--mesh", mesh, "-o", dir.path}, "not both"},
      {{"bake", "--mesh", dir.file("nope.obj"), "--env", env, "-o", dir.path}, "nope.obj"},
      {{"bake", "--mesh", mesh, "--env", env, "--albedo", "1.2", "-o", dir.path}, "--albedo"},
      {{"bake", "--mesh", mesh, "--env", env, "--albedo", "0.1,0.2", "-o", dir.path}, "--albedo"},
      {{"bake", "--mesh", mesh, "--env", env, "--sampler", "sobol", "-o", dir.path}, "--sampler"},
      {{"bake", "--mesh", mesh, "--env", env, "--samples", "0", "-o", dir.path}, "--samples"},
      {{"bake", "--mesh", mesh, "--env", env, "--type", "glossy", "-o", dir.path}, "--type"},
      {{"bake", "--mesh", mesh, "--env", env, "-o", dir.file("no/such/dir")}, "no/such/dir: the output folder does not exist"},
      {{"bake", "--mesh", mesh, "--env", env, "-o", dir.file("broken.xml")}, "broken.xml: the output folder"},
  };
  for (const auto& c : cases) {
    const auto r = run_cli(c.args);
    INFO(r.err);
    CHECK(r.exit_code == 1);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK_THAT(r.err, Catch::StartsWith("prt: error: ") && Catch::Contains(c.expect));
    for (const char* f : {"light.txt", "transport.txt", "transport.prtt"}) CHECK(!prt_test::file_exists(dir.file(f)));
  }
}

TEST_CASE("prt bake --texels writes transport_texels.exr and light.txt", "[cli][bake][texels]") {
  prt_test::TempDir dir("cli_texels");
  // A floor quad with UVs, and a quad above it without (an occluder only).
  prt_test::write_file(dir.file("floor.obj"),
                       "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n"
                       "f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n"
                       "v 0.25 0.25 0.5\nv 0.75 0.25 0.5\nv 0.75 0.75 0.5\nv 0.25 0.75 0.5\nvn 0 0 -1\n"
                       "f 5//2 7//2 6//2\nf 5//2 8//2 7//2\n");
  const std::string env = prt_test::source_path("data/env/studio.exr");
  const auto r = run_cli({"bake", "--mesh", dir.file("floor.obj"), "--env", env, "--texels", "16x8", "--samples", "64",
                          "-o", dir.file("out"), "--report", dir.file("out/report.json")});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.err, Catch::Contains("of 128 texels exact") && Catch::Contains("/transport_texels.exr"));
  CHECK(prt_test::file_exists(dir.file("out/light.txt")));
  CHECK(!prt_test::file_exists(dir.file("out/transport.prtt")));
  const std::string report = prt_test::read_file(dir.file("out/report.json"));
  CHECK_THAT(report, Catch::Contains("\"texels\": [16, 8]") && Catch::Contains("\"texels_baked\": 128") &&
                         Catch::Contains("\"transport_texels.exr\"]"));
  // The file is prt_bake_texels' bake, byte for byte the library's writer of it.
  prt_test::Context ctx;
  prt_scene* s = nullptr;
  REQUIRE(prt_scene_create(ctx, &s) == PRT_OK);
  REQUIRE(prt_scene_load_mesh(s, dir.file("floor.obj").c_str(), nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(s) == PRT_OK);
  prt_bake_desc d = {sizeof d};
  d.order = 2, d.type = PRT_TRANSPORT_SHADOWED, d.samples = 64;
  prt_texel_desc td = {sizeof td};
  td.width = 16, td.height = 8, td.gutter = 4;
  prt_transport* t = nullptr;
  REQUIRE(prt_bake_texels(s, &d, &td, &t) == PRT_OK);
  REQUIRE(prt_transport_write_exr(ctx, t, dir.file("lib.exr").c_str()) == PRT_OK);
  CHECK(prt_test::read_file(dir.file("lib.exr")) == prt_test::read_file(dir.file("out/transport_texels.exr")));
  prt_transport_destroy(t);
  prt_scene_destroy(s);

  // --gltf with --texels: the geometry with TEXCOORD_0, a diffuse material, and extras.prt
  // naming the light map relative to the asset (here in a folder of its own beside out/).
  const auto g = run_cli({"bake", "--mesh", dir.file("floor.obj"), "--env", env, "--texels", "16x8", "--samples", "16",
                          "-o", dir.file("out"), "--gltf", dir.file("assets/floor.gltf")});
  INFO(g.err);
  REQUIRE(g.exit_code == 0);
  const std::string asset = prt_test::read_file(dir.file("assets/floor.gltf"));
  CHECK_THAT(asset, Catch::Contains("\"TEXCOORD_0\"") && Catch::Contains("\"image\": \"../out/transport_texels.exr\"") &&
                        Catch::Contains("\"width\": 16") && Catch::Contains("\"metallicFactor\": 0") &&
                        !Catch::Contains("_PRT_T0"));

  // Errors: one line naming the option, and nothing written.
  const std::vector<std::pair<std::vector<std::string>, std::string>> bad = {
      {{"--texels", "16"}, "'16' is not WxH with each side 1..16384"},
      {{"--texels", "0x8"}, "'0x8' is not WxH"},
      {{"--texels", "16x8", "--error-map"}, "--error-map: transport_texels.exr holds no error map"},
      {{"--uv", "1"}, "--uv applies with --texels only"},
      {{"--texels", "16x8", "--uv", "1"}, "no mesh of the scene has UV set 1"},
  };
  for (const auto& [extra, message] : bad) {
    std::vector<std::string> args = {"bake", "--mesh", dir.file("floor.obj"), "--env", env, "-o", dir.file("bad")};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto e = run_cli(args);
    CAPTURE(message);
    CHECK(e.exit_code != 0);
    CHECK_THAT(e.err, Catch::Contains(message));
    CHECK(!prt_test::file_exists(dir.file("bad/transport_texels.exr")));
  }
}
