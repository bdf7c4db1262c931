// `prt bake`'s accuracy flags and its account of a bake: the one-line summary on stderr after
// every bake, --report FILE.json written with the other outputs (its fields are parsed back in
// tests/python/test_report.py), --target-error / --min-samples and their conflicts, --error-map.
#include <catch2/catch.hpp>

#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "prt.h"
#include "prt_homework.h"
#include "support.hpp"

using prt_test::run_cli;

namespace {

using prt_test::lines_of;

const std::string& bunny() {
  static const std::string m = prt_test::data_path("meshes/bunny_5k.obj");
  return m;
}
const std::string& studio() {
  static const std::string e = prt_test::source_path("data/env/studio.exr");
  return e;
}

std::vector<std::string> bake_args(const std::string& out, std::vector<std::string> more) {
  std::vector<std::string> a = {"bake", "--mesh", bunny(), "--env", studio(), "-o", out};
  a.insert(a.end(), more.begin(), more.end());
  return a;
}

// The summary lines on stderr ("prt: TYPE order N: ...").
std::vector<std::string> summaries(const std::string& err, const std::string& type) {
  std::vector<std::string> s;
  for (const std::string& l : lines_of(err))
    if (l.rfind("prt: " + type + " order ", 0) == 0) s.push_back(l);
  return s;
}

bool no_outputs(const std::string& dir) {
  for (const char* f : {"light.txt", "transport.txt", "transport.prtt", "report.json"})
    if (prt_test::file_exists(dir + "/" + f)) return false;
  return true;
}

}  // namespace

TEST_CASE("prt bake prints a one-line summary after every bake", "[cli][bake][report]") {
  prt_test::TempDir dir("sum");
  auto r = run_cli(bake_args(dir.path, {"--samples", "32"}));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  std::vector<std::string> s = summaries(r.err, "shadowed");
  REQUIRE(s.size() == 1);
  CHECK_THAT(s[0], Catch::StartsWith("prt: shadowed order 2: estimated error ") && Catch::Contains(" rays, ") &&
                       Catch::Contains(" of 2501 vertices exact, ") && Catch::Contains(", bake ") &&
                       Catch::EndsWith(" s"));
  CHECK_THAT(s[0], !Catch::Contains("(target"));
  // Then the files, on their own line.
  CHECK_THAT(r.err, Catch::Contains(s[0] + "\nprt: wrote " + dir.path + "/light.txt, " + dir.path + "/transport.txt, " +
                                    dir.path + "/transport.prtt\n"));

  // With a target, the summary names it; unshadowed has its own summary too.
  r = run_cli(bake_args(dir.path, {"--samples", "32", "--target-error", "0.25", "--min-samples", "16"}));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  s = summaries(r.err, "shadowed");
  REQUIRE(s.size() == 1);
  CHECK_THAT(s[0], Catch::Contains("(target 0.25)"));
  r = run_cli(bake_args(dir.path, {"--type", "unshadowed", "--order", "1"}));
  REQUIRE(r.exit_code == 0);
  s = summaries(r.err, "unshadowed");
  REQUIRE(s.size() == 1);
  CHECK_THAT(s[0], Catch::StartsWith("prt: unshadowed order 1: "));
}

TEST_CASE("prt bake --report writes the JSON with the other outputs", "[cli][bake][report]") {
  prt_test::TempDir dir("rep");
  SECTION("in the output folder: one set") {
    const auto r = run_cli(bake_args(dir.path, {"--samples", "16", "--report", dir.file("report.json")}));
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const std::string json = prt_test::read_file(dir.file("report.json"));
    CHECK_THAT(json, Catch::StartsWith("{\n") && Catch::EndsWith("}\n"));
    for (const char* key : {"\"type\": \"shadowed\"", "\"order\": 2", "\"vertices\": 2501", "\"exact_vertices\": ",
                            "\"rays\": ", "\"samples_min\": ", "\"samples_mean\": ", "\"samples_max\": ",
                            "\"estimated_error\": ", "\"target_error\": null", "\"bounces\": ", "\"passes\": ",
                            "\"bake_seconds\": ", "\"seconds\": ", "\"sampler\": \"default\"", "\"seed\": 0",
                            "\"samples\": 16", "\"scene\": null", "\"error_map\": false"})
      CHECK_THAT(json, Catch::Contains(key));
    CHECK_THAT(json, Catch::Contains("\"mesh\": \"" + bunny() + "\""));
    CHECK_THAT(r.err, Catch::Contains(", " + dir.file("report.json") + "\n"));
    // No temporary left.
    for (const char* f : {"light.txt", "transport.txt", "transport.prtt"}) CHECK(prt_test::file_exists(dir.file(f)));
  }
  SECTION("in a folder of its own, created when its parent exists") {
    const auto r = run_cli(bake_args(dir.file("out"), {"--samples", "16", "--sampler", "random", "--seed", "7",
                                                       "--report", dir.file("reports/r.json")}));
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const std::string json = prt_test::read_file(dir.file("reports/r.json"));
    CHECK_THAT(json, Catch::Contains("\"sampler\": \"random\"") && Catch::Contains("\"seed\": 7") &&
                         Catch::Contains("\"output_dir\": \"" + dir.file("out") + "\""));
    CHECK(prt_test::file_exists(dir.file("out/transport.prtt")));
  }
  SECTION("a report folder that cannot be made fails before any work, writing nothing") {
    const auto r = run_cli(bake_args(dir.file("out"), {"--report", dir.file("no/such/r.json")}));
    CHECK(r.exit_code == 1);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK_THAT(r.err, Catch::StartsWith("prt: error: " + dir.file("no/such")));
    CHECK_FALSE(prt_test::file_exists(dir.file("out")));
  }
  SECTION("a report that would replace one of the bake's files is refused, writing nothing") {
    const auto r = run_cli(bake_args(dir.path, {"--samples", "16", "--report", dir.file("light.txt")}));
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, Catch::StartsWith("prt: error: --report " + dir.file("light.txt") +
                                        " would replace the bake's own "));
    CHECK(no_outputs(dir.path));
  }
  SECTION("a report that cannot be written leaves the old files as they were") {
    prt_test::write_file(dir.file("light.txt"), "old\n");
    REQUIRE(::mkdir(dir.file("report.json").c_str(), 0755) == 0);  // a folder where the file goes
    const auto r = run_cli(bake_args(dir.path, {"--samples", "16", "--report", dir.file("report.json")}));
    CHECK(r.exit_code == 1);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK_THAT(r.err, Catch::StartsWith("prt: error: ") && Catch::Contains("report.json"));
    CHECK(prt_test::read_file(dir.file("light.txt")) == "old\n");
    CHECK_FALSE(prt_test::file_exists(dir.file("transport.prtt")));
  }
}

TEST_CASE("prt bake --target-error and --min-samples: values and conflicts", "[cli][bake][report][errors]") {
  prt_test::TempDir dir("target");
  struct Case {
    std::vector<std::string> more;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {{"--type", "unshadowed", "--target-error", "0.01"},
       "prt: error: --target-error does not apply to unshadowed transport (its closed form is exact"},
      {{"--type", "unshadowed", "--target-error", "0.01", "--min-samples", "8"}, "prt: error: --target-error does not apply"},
      {{"--min-samples", "8"}, "prt: error: --min-samples applies with --target-error only"},
      {{"--type", "unshadowed", "--min-samples", "8"}, "prt: error: --min-samples does not apply to unshadowed transport"},
      {{"--target-error", "0"}, "prt: error: --target-error: '0' is not a number > 0"},
      {{"--target-error", "-0.1"}, "--target-error"},
      {{"--target-error", "nan"}, "prt: error: --target-error: 'nan' is not a number > 0"},
      {{"--target-error", "inf"}, "--target-error"},
      {{"--target-error", "1e-2x"}, "--target-error"},
      {{"--target-error", "0.01", "--min-samples", "0"}, "--min-samples"},
      {{"--sampler", "sobol"}, "--sampler"},
  };
  for (const Case& c : cases) {
    const auto r = run_cli(bake_args(dir.path, c.more));
    INFO(r.err);
    CHECK(r.exit_code == 1);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK_THAT(r.err, Catch::StartsWith("prt: error: ") && Catch::Contains(c.expect));
    CHECK(no_outputs(dir.path));
  }
  // The help names the flags and the samplers.
  const auto help = run_cli({"bake", "--help"});
  CHECK(help.exit_code == 0);
  for (const char* s : {"--target-error", "--min-samples", "--report", "--error-map", "hemisphere", "cosine"})
    CHECK_THAT(help.out, Catch::Contains(s));
}

TEST_CASE("prt bake --sampler hemisphere and cosine are PRT_SAMPLER_HEMISPHERE and _COSINE", "[cli][bake][report]") {
  // The tool's bake is the C API's with that sampler: transport.txt is its geometric transport.
  prt_test::Context ctx;
  prt_scene* scene = nullptr;
  REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
  REQUIRE(prt_scene_load_mesh(scene, bunny().c_str(), nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(scene) == PRT_OK);
  prt_test::TempDir dir("hemi");
  std::vector<std::string> texts;
  for (const auto& [name, value] : {std::pair{"hemisphere", PRT_SAMPLER_HEMISPHERE}, std::pair{"cosine", PRT_SAMPLER_COSINE}}) {
    prt_bake_desc d = {sizeof d};
    d.order = 2;
    d.type = PRT_TRANSPORT_SHADOWED;
    d.samples = 16;
    d.sampler = value;
    d.units = PRT_UNITS_GEOMETRIC;
    prt_transport* t = nullptr;
    REQUIRE(prt_bake(scene, &d, &t) == PRT_OK);
    const auto r = run_cli(bake_args(dir.path, {"--samples", "16", "--sampler", name, "--report", dir.file("report.json")}));
    INFO(name << ": " << r.err);
    REQUIRE(r.exit_code == 0);
    CHECK_THAT(prt_test::read_file(dir.file("report.json")), Catch::Contains(std::string("\"sampler\": \"") + name + "\""));
    REQUIRE(prt_transport_write_homework(ctx, t, scene, dir.file("api.txt").c_str()) == PRT_OK);
    texts.push_back(prt_test::read_file(dir.file("transport.txt")));
    CHECK(prt_test::read_file(dir.file("api.txt")) == texts.back());
    prt_transport_destroy(t);
  }
  CHECK(texts[0] != texts[1]);  // two samplers, two estimates
  prt_scene_destroy(scene);
}

TEST_CASE("prt bake --error-map writes transport.prtt with the bake's standard errors", "[cli][bake][report]") {
  // The file has the map: the standard errors of the C API's bake with the same settings, with
  // the albedo applied (rho = 1: se / pi), and the estimated error the report and the summary give.
  prt_test::Context ctx;
  prt_scene* scene = nullptr;
  REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
  REQUIRE(prt_scene_load_mesh(scene, bunny().c_str(), nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(scene) == PRT_OK);
  prt_bake_desc d = {sizeof d};
  d.order = 2;
  d.type = PRT_TRANSPORT_SHADOWED;
  d.samples = 16;
  d.units = PRT_UNITS_GEOMETRIC;
  prt_transport* geo = nullptr;
  REQUIRE(prt_bake(scene, &d, &geo) == PRT_OK);
  prt_transport* rad = nullptr;
  REQUIRE(prt_transport_apply_albedo(geo, scene, nullptr, &rad) == PRT_OK);
  prt_transport_info want = {sizeof want};
  REQUIRE(prt_transport_get(rad, &want) == PRT_OK);
  REQUIRE(want.std_error != nullptr);
  prt_bake_stats geo_stats = {sizeof geo_stats};
  REQUIRE(prt_transport_stats(geo, &geo_stats) == PRT_OK);

  prt_test::TempDir dir("errmap-cli");
  const auto r = run_cli(bake_args(dir.path, {"--samples", "16", "--error-map", "--report", dir.file("report.json")}));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.err, Catch::Contains("/transport.prtt (with its error map)"));
  const std::string bytes = prt_test::read_file(dir.file("transport.prtt"));
  REQUIRE(bytes.size() > 48);
  CHECK(uint8_t(bytes[44]) == 1);
  prt_transport* back = nullptr;
  REQUIRE(prt_transport_read(ctx, dir.file("transport.prtt").c_str(), &back) == PRT_OK);
  prt_transport_info info = {sizeof info};
  REQUIRE(prt_transport_get(back, &info) == PRT_OK);
  REQUIRE(info.std_error != nullptr);
  const size_t n = info.vertex_count * size_t(info.channels) * 9;
  CHECK(bytes.size() == 48 + 2 * 4 * n);
  CHECK(std::memcmp(info.std_error, want.std_error, 4 * n) == 0);
  prt_bake_stats st = {sizeof st};
  REQUIRE(prt_transport_stats(back, &st) == PRT_OK);
  CHECK(st.estimated_error > 0);
  CHECK(st.estimated_error == Approx(geo_stats.estimated_error).epsilon(1e-4));  // rho = 1: the same relative error
  const std::string json = prt_test::read_file(dir.file("report.json"));
  CHECK_THAT(json, Catch::Contains("\"error_map\": true"));
  char est[64];
  std::snprintf(est, sizeof est, "\"estimated_error\": %.17g,", geo_stats.estimated_error);
  CHECK_THAT(json, Catch::Contains(est));
  std::snprintf(est, sizeof est, "estimated error %.1e,", geo_stats.estimated_error);
  CHECK_THAT(r.err, Catch::Contains(est));
  prt_transport_destroy(back);
  prt_transport_destroy(rad);
  prt_transport_destroy(geo);
  prt_scene_destroy(scene);
}

TEST_CASE("prt bake shows the bake's own warnings: a target out of reach within --samples", "[cli][bake][report]") {
  prt_test::TempDir dir("cap");
  const auto r = run_cli(bake_args(dir.path, {"--target-error", "1e-6", "--samples", "64", "--min-samples", "32"}));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const std::vector<std::string> lines = lines_of(r.err);
  size_t warning = lines.size(), summary = lines.size();
  for (size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].rfind("prt: warning: prt_bake: the estimated error ", 0) == 0 &&
        lines[i].find("above target_error") != std::string::npos)
      warning = i;
    if (lines[i].rfind("prt: shadowed order 2: ", 0) == 0) summary = i;
  }
  CHECK(warning < lines.size());
  CHECK(summary < lines.size());
  CHECK(warning < summary);  // as the bake found it, then the summary
}
