// The command-line tool: outputs, exit codes, one-line errors, no partial files.
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "prt.h"
#include "support.hpp"

using prt_test::parse_light;
using prt_test::run_cli;

namespace {

int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

const std::string kStudio = prt_test::source_path("data/env/studio.exr");

}  // namespace

TEST_CASE("prt light writes light.txt equal to the C API's projection", "[cli]") {
  const auto r = run_cli({"light", kStudio, "--order", "2"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto rows = parse_light(r.out);
  REQUIRE(rows.size() == 9);
  for (const auto& row : rows) CHECK(row.size() == 3);

  prt_test::Context ctx;
  prt_project_desc d = {sizeof d};
  d.order = 2;
  std::vector<double> L(27);
  REQUIRE(prt_env_project_file(ctx, kStudio.c_str(), &d, L.data()) == PRT_OK);
  // 9 significant digits (conventions section 4): relative rounding <= 5e-9.
  for (int k = 0; k < 9; ++k)
    for (int c = 0; c < 3; ++c) CHECK(std::abs(rows[k][c] - L[3 * k + c]) <= 5e-9 * std::abs(L[3 * k + c]));
}

TEST_CASE("prt light -o writes the file - orders and layouts are honoured", "[cli]") {
  prt_test::TempDir dir("cli-light");
  const std::string out = dir.file("light.txt");
  auto r = run_cli({"light", kStudio, "--order", "8", "-o", out});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.empty());
  CHECK(count_lines(prt_test::read_file(out)) == 81);

  // A cube-map folder, both layouts: games202 maps posy to -Y, so L1-1 (-y) flips sign for a
  // map that is bright on posy only.
  for (const char* face : {"posx", "negx", "posy", "negy", "posz", "negz"})
    prt_test::write_hdr(dir.file(std::string(face) + ".hdr"), 8, 8,
                        std::vector<float>(8 * 8 * 3, std::string(face) == "posy" ? 1.0f : 0.0f));
  r = run_cli({"light", dir.path, "--order", "1", "--layout", "gl"});
  REQUIRE(r.exit_code == 0);
  const auto gl = parse_light(r.out);
  r = run_cli({"light", dir.path, "--order", "1", "--layout", "games202"});
  REQUIRE(r.exit_code == 0);
  const auto g202 = parse_light(r.out);
  REQUIRE(gl.size() == 4);
  REQUIRE(g202.size() == 4);
  CHECK(gl[1][0] < 0);  // Y1-1 = -c y, the map lies at +y
  CHECK(g202[1][0] == Approx(-gl[1][0]).epsilon(1e-6));
}

TEST_CASE("prt light --ldr selects the 8-bit decode", "[cli]") {
  prt_test::TempDir dir("cli-ldr");
  const std::string png = prt_test::data_path("env/forest_posx.png");
  const auto srgb = run_cli({"light", png, "--order", "0", "--ldr", "srgb"});
  const auto lin = run_cli({"light", png, "--order", "0", "--ldr", "linear"});
  const auto g22 = run_cli({"light", png, "--order", "0", "--ldr", "gamma2.2"});
  REQUIRE(srgb.exit_code == 0);
  REQUIRE(lin.exit_code == 0);
  REQUIRE(g22.exit_code == 0);
  // Both curves darken mid-tones: each decoded value is below the linear reading c/255.
  CHECK(parse_light(srgb.out)[0][0] < parse_light(lin.out)[0][0]);
  CHECK(parse_light(g22.out)[0][0] < parse_light(lin.out)[0][0]);
  CHECK(parse_light(g22.out)[0][0] != parse_light(srgb.out)[0][0]);
}

TEST_CASE("prt errors: exit 1, one line naming the file or option, no partial output", "[cli][errors]") {
  prt_test::TempDir dir("cli-err");
  const std::string out = dir.file("light.txt");
  struct Case {
    std::vector<std::string> args;
    std::string expect;
  };
  const std::string missing = dir.file("nope.exr");
  prt_test::write_file(dir.file("bad.exr"), "this is not an EXR file");
  const std::vector<Case> cases = {
      {{"light", missing, "-o", out}, "nope.exr"},
      {{"light", dir.file("bad.exr"), "-o", out}, "bad.exr"},
      {{"light", kStudio, "--order", "65", "-o", out}, "--order"},
      {{"light", kStudio, "--order", "x", "-o", out}, "--order"},
      {{"light", kStudio, "--layout", "dx", "-o", out}, "--layout"},
      {{"light", kStudio, "--ldr", "gamma3", "-o", out}, "--ldr"},
      {{"light", kStudio, "--precision", "half", "-o", out}, "--precision"},
      {{"light", kStudio, "--device", "no-such-device", "-o", out}, "no-such-device"},
      {{"light", "-o", out}, "ENV"},
      {{"light", kStudio, "--frobnicate", "-o", out}, "--frobnicate"},
      {{"frobnicate"}, "frobnicate"},
      {{"light", kStudio, "-o", dir.file("no/such/folder/light.txt")}, "no/such/folder/light.txt"},
  };
  for (const auto& c : cases) {
    std::string cmd;
    for (const auto& a : c.args) cmd += a + " ";
    INFO("prt " << cmd << "\nstderr: " << prt_test::run_cli(c.args).err);
    const auto r = run_cli(c.args);
    CHECK(r.exit_code == 1);
    CHECK(count_lines(r.err) == 1);
    CHECK_THAT(r.err, Catch::StartsWith("prt: error: ") && Catch::Contains(c.expect));
    CHECK(!prt_test::file_exists(out));
  }
  CHECK(run_cli({}).exit_code == 1);
}

TEST_CASE("prt --help, prt light --help and prt info", "[cli]") {
  auto r = run_cli({"--help"});
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("light") && Catch::Contains("info"));
  r = run_cli({"light", "--help"});
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("--order") && Catch::Contains("--layout") && Catch::Contains("--ldr"));
  r = run_cli({"info", "--help"});
  CHECK(r.exit_code == 0);
  r = run_cli({"info"});
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("Portable Computing Language"));
  r = run_cli({"--version"});
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains(prt_version()));
}
