// The homework's prt.xml / light.txt / transport.txt and prt's binary transport file
// (lib/io/formats.hpp, docs/formats.md): what is accepted, the exact bytes written, and the
// error for every malformed input.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "homework/failure.hpp"
#include "homework/transport_txt.hpp"
#include "homework/xml.hpp"
#include "io/file.hpp"
#include "io/formats.hpp"
#include "support.hpp"

using prt_test::TempDir;
using prt_test::write_file;

namespace fs = std::filesystem;

namespace {

// Status names without linking the C API (the test may run against a stubbed library).
std::string status_name(prt_status s) {
  switch (s) {
    case PRT_OK: return "PRT_OK";
    case PRT_ERROR_INVALID_ARGUMENT: return "PRT_ERROR_INVALID_ARGUMENT";
    case PRT_ERROR_IO: return "PRT_ERROR_IO";
    case PRT_ERROR_BAD_INPUT: return "PRT_ERROR_BAD_INPUT";
    case PRT_ERROR_UNSUPPORTED: return "PRT_ERROR_UNSUPPORTED";
    case PRT_ERROR_OVERFLOW: return "PRT_ERROR_OVERFLOW";
    default: return "status " + std::to_string(static_cast<int>(s));
  }
}

// Runs f, which must throw prt::Error with `status` and a message holding `text` (and, when
// `prefix` is not empty, starting with it). Returns the message.
template <class F>
std::string require_error(F&& f, prt_status status, const std::string& text,
                          const std::string& prefix = "") {
  std::string message;
  bool threw = false;
  try {
    f();
  } catch (const prt::Error& e) {
    threw = true;
    message = e.what();
    INFO("message: " << message);
    CHECK(status_name(e.status()) == status_name(status));
  } catch (const prt::homework::Failure& e) {  // lib/homework's parsers
    threw = true;
    message = e.what();
    INFO("message: " << message);
    CHECK(status_name(e.status()) == status_name(status));
  }
  INFO("expected an error containing: " << text);
  REQUIRE(threw);
  INFO("message: " << message);
  CHECK_THAT(message, Catch::Contains(text));
  if (!prefix.empty()) CHECK_THAT(message, Catch::StartsWith(prefix));
  return message;
}

// A scene in the homework's layout, with the integrator's properties and the mesh replaceable.
std::string scene_xml(const std::string& integrator_body, const std::string& meshes) {
  return "<scene>\n"
         "  <sampler type=\"independent\"><integer name=\"sampleCount\" value=\"1\"/></sampler>\n"
         "  <integrator type=\"prt\">\n" +
         integrator_body +
         "  </integrator>\n" + meshes +
         "  <camera type=\"perspective\"><float name=\"fov\" value=\"20\"/></camera>\n"
         "</scene>\n";
}

const std::string kIntegrator =
    "    <string name=\"type\" value=\"shadowed\"/>\n"
    "    <integer name=\"bounce\" value=\"1\"/>\n"
    "    <integer name=\"PRTSampleCount\" value=\"100\"/>\n"
    "    <string name=\"cubemap\" value=\"cubemap/Indoor\"/>\n";
const std::string kMesh =
    "  <mesh type=\"obj\">\n"
    "    <string name=\"filename\" value=\"mary.obj\"/>\n"
    "    <bsdf type=\"diffuse\"/>\n"
    "  </mesh>\n";

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

std::vector<std::string> dir_entries(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> lines;
  size_t b = 0;
  for (size_t i = 0; i < s.size(); ++i)
    if (s[i] == '\n') {
      lines.push_back(s.substr(b, i - b));
      b = i + 1;
    }
  if (b < s.size()) lines.push_back(s.substr(b));
  return lines;
}

std::string g9(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

}  // namespace

// -------------------------------------------------------------------------------------------------
// prt.xml
// -------------------------------------------------------------------------------------------------

TEST_CASE("prt.xml: the homework's own scene", "[formats]") {
  const std::string xml = prt_test::data_path("games202/prt.xml");
  prt::homework::HomeworkScene s = prt::homework::read_homework_scene(xml);
  CHECK(s.type == "shadowed");
  CHECK(s.bounce == 1);
  CHECK(s.sample_count == 100);
  const std::string folder = fs::path(xml).parent_path().string();
  CHECK(s.cubemap == (fs::path(folder) / "cubemap/Indoor").string());
  CHECK(ends_with(s.cubemap, "cubemap/Indoor"));
  CHECK(s.mesh == (fs::path(folder) / "mary.obj").string());
  CHECK(ends_with(s.mesh, "mary.obj"));
  CHECK_FALSE(s.has_albedo);  // <bsdf type="diffuse"/> without a color
  CHECK(s.albedo[0] == 1.0f);
}

TEST_CASE("prt.xml: defaults, paths and albedo forms", "[formats]") {
  TempDir dir("formats-xml");
  const std::string xml = dir.file("scene.xml");

  SECTION("only the cubemap: defaults for type, bounce and count") {
    write_file(xml, scene_xml("    <string name=\"cubemap\" value=\"env\"/>\n", kMesh));
    prt::homework::HomeworkScene s = prt::homework::read_homework_scene(xml);
    CHECK(s.type == "unshadowed");
    CHECK(s.bounce == 1);
    CHECK(s.sample_count == 100);
    CHECK(s.cubemap == dir.file("env"));
    CHECK(s.mesh == dir.file("mary.obj"));
    CHECK_FALSE(s.has_albedo);
  }
  SECTION("interreflection, bounce 3, other counts, surrounding whitespace in integers") {
    write_file(xml, scene_xml("    <string name=\"type\" value=\"interreflection\"/>\n"
                              "    <integer name=\"bounce\" value=\" 3 \"/>\n"
                              "    <integer name=\"PRTSampleCount\" value=\"+4096\"/>\n"
                              "    <string name=\"cubemap\" value=\"env\"/>\n"
                              "    <float name=\"ignored\" value=\"x\"/>\n",
                              kMesh));
    prt::homework::HomeworkScene s = prt::homework::read_homework_scene(xml);
    CHECK(s.type == "interreflection");
    CHECK(s.bounce == 3);
    CHECK(s.sample_count == 4096);
  }
  SECTION("absolute paths stay absolute") {
    write_file(xml, scene_xml("    <string name=\"cubemap\" value=\"/data/env/Indoor\"/>\n",
                              "  <mesh type=\"obj\"><string name=\"filename\" value=\"/m/x.obj\"/></mesh>\n"));
    prt::homework::HomeworkScene s = prt::homework::read_homework_scene(xml);
    CHECK(s.cubemap == "/data/env/Indoor");
    CHECK(s.mesh == "/m/x.obj");
  }
  SECTION("an xml in the current folder: paths relative to it") {
    write_file(xml, scene_xml(kIntegrator, kMesh));
    fs::path old = fs::current_path();
    fs::current_path(dir.path);
    prt::homework::HomeworkScene s;
    try {
      s = prt::homework::read_homework_scene("scene.xml");
    } catch (...) {
      fs::current_path(old);
      throw;
    }
    fs::current_path(old);
    CHECK(s.cubemap == "cubemap/Indoor");
    CHECK(s.mesh == "mary.obj");
  }
  SECTION("the integrator nested deeper and comments are found") {
    write_file(xml, "<?xml version=\"1.0\"?>\n<!-- c -->\n<scene><group>"
                    "<integrator type=\"prt\"><string name=\"cubemap\" value=\"e\"/></integrator>"
                    "</group>" + kMesh + "</scene>");
    CHECK(prt::homework::read_homework_scene(xml).cubemap == dir.file("e"));
  }

  auto with_albedo = [&](const std::string& value) {
    write_file(xml, scene_xml(kIntegrator,
                              "  <mesh type=\"obj\">\n"
                              "    <string name=\"filename\" value=\"mary.obj\"/>\n"
                              "    <bsdf type=\"diffuse\">\n"
                              "      <color name=\"albedo\" value=\"" + value + "\"/>\n"
                              "    </bsdf>\n"
                              "  </mesh>\n"));
    return prt::homework::read_homework_scene(xml);
  };
  SECTION("albedo \"r, g, b\"") {
    prt::homework::HomeworkScene s = with_albedo("0.5, 0.25, 1");
    CHECK(s.has_albedo);
    CHECK(s.albedo[0] == 0.5f);
    CHECK(s.albedo[1] == 0.25f);
    CHECK(s.albedo[2] == 1.0f);
  }
  SECTION("albedo \"r,g,b\" and \"r g b\"") {
    prt::homework::HomeworkScene a = with_albedo("0.1,0.2,0.3");
    CHECK(a.albedo[0] == 0.1f);
    CHECK(a.albedo[2] == 0.3f);
    prt::homework::HomeworkScene b = with_albedo("  0.1 0.2\t0.3 ");
    CHECK(b.albedo[1] == 0.2f);
    CHECK(b.albedo[2] == 0.3f);
  }
  SECTION("albedo as one value") {
    prt::homework::HomeworkScene s = with_albedo("0.75");
    CHECK(s.has_albedo);
    CHECK(s.albedo[0] == 0.75f);
    CHECK(s.albedo[1] == 0.75f);
    CHECK(s.albedo[2] == 0.75f);
  }
  SECTION("albedo errors") {
    const std::string p = xml + ": <color name=\"albedo\"> value ";
    require_error([&] { with_albedo("0.5, 1.5, 0.5"); }, PRT_ERROR_BAD_INPUT,
                  p + "\"0.5, 1.5, 0.5\": \"1.5\" is outside [0, 1] (line 12)", xml + ": ");
    require_error([&] { with_albedo("-0.1"); }, PRT_ERROR_BAD_INPUT, "\"-0.1\" is outside [0, 1]");
    require_error([&] { with_albedo("red"); }, PRT_ERROR_BAD_INPUT,
                  p + "\"red\": \"red\" is not a number");
    require_error([&] { with_albedo("0.5, nan, 0.5"); }, PRT_ERROR_BAD_INPUT,
                  "\"nan\" is not a number");
    require_error([&] { with_albedo("0.5 0.5"); }, PRT_ERROR_BAD_INPUT,
                  p + "\"0.5 0.5\" has 2 components, expected 3");
    require_error([&] { with_albedo("0.5,,0.5"); }, PRT_ERROR_BAD_INPUT, "empty component");
    require_error([&] { with_albedo(""); }, PRT_ERROR_BAD_INPUT, "has 0 components");
  }
}

TEST_CASE("prt.xml: malformed scenes name the file, element and value", "[formats]") {
  TempDir dir("formats-xml-bad");
  const std::string xml = dir.file("prt.xml");
  const std::string at = xml + ": ";
  auto bad = [&](const std::string& text, prt_status status, const std::string& expected) {
    write_file(xml, text);
    return require_error([&] { prt::homework::read_homework_scene(xml); }, status, expected, at);
  };
  auto replace = [](std::string s, const std::string& from, const std::string& to) {
    size_t i = s.find(from);
    REQUIRE(i != std::string::npos);
    return s.replace(i, from.size(), to);
  };

  SECTION("type outside the three") {
    bad(scene_xml(replace(kIntegrator, "shadowed", "ambient"), kMesh), PRT_ERROR_BAD_INPUT,
        at + "<string name=\"type\"> value \"ambient\" is not unshadowed, shadowed or "
             "interreflected (or interreflection) (line 4)");
  }
  SECTION("non-integer PRTSampleCount") {
    std::string expected = at + "<integer name=\"PRTSampleCount\"> value \"abc\" is not an integer (line 6)";
    CHECK(bad(scene_xml(replace(kIntegrator, "100", "abc"), kMesh), PRT_ERROR_BAD_INPUT,
              expected) == expected);
    bad(scene_xml(replace(kIntegrator, "100", "1.5"), kMesh), PRT_ERROR_BAD_INPUT,
        "value \"1.5\" is not an integer");
    bad(scene_xml(replace(kIntegrator, "100", "100x"), kMesh), PRT_ERROR_BAD_INPUT,
        "value \"100x\" is not an integer");
    bad(scene_xml(replace(kIntegrator, "100", "99999999999"), kMesh), PRT_ERROR_BAD_INPUT,
        "value \"99999999999\" is not an integer");
    bad(scene_xml(replace(kIntegrator, "100", ""), kMesh), PRT_ERROR_BAD_INPUT,
        "value \"\" is not an integer");
  }
  SECTION("negative bounce, zero sample count") {
    bad(scene_xml(replace(kIntegrator, "\"bounce\" value=\"1\"", "\"bounce\" value=\"-1\""), kMesh),
        PRT_ERROR_BAD_INPUT, at + "<integer name=\"bounce\"> value \"-1\" must be 0 or more (line 5)");
    bad(scene_xml(replace(kIntegrator, "100", "0"), kMesh), PRT_ERROR_BAD_INPUT,
        "<integer name=\"PRTSampleCount\"> value \"0\" must be 1 or more");
  }
  SECTION("a property with the wrong element, twice, or without a value") {
    bad(scene_xml(replace(kIntegrator, "<integer name=\"bounce\" value=\"1\"/>",
                          "<string name=\"bounce\" value=\"1\"/>"),
                  kMesh),
        PRT_ERROR_BAD_INPUT,
        "<string name=\"bounce\"> in <integrator type=\"prt\"> must be a <integer name=\"bounce\">");
    bad(scene_xml(kIntegrator + "    <integer name=\"bounce\" value=\"2\"/>\n", kMesh),
        PRT_ERROR_BAD_INPUT, "<integer name=\"bounce\"> is given twice in <integrator type=\"prt\"> (first (line 5))");
    bad(scene_xml(replace(kIntegrator, "value=\"shadowed\"", ""), kMesh), PRT_ERROR_BAD_INPUT,
        "<string name=\"type\"> has no value attribute");
  }
  SECTION("missing cubemap") {
    bad(scene_xml("    <string name=\"type\" value=\"shadowed\"/>\n", kMesh), PRT_ERROR_BAD_INPUT,
        at + "<integrator type=\"prt\"> has no <string name=\"cubemap\">");
    bad(scene_xml(replace(kIntegrator, "cubemap/Indoor", " "), kMesh), PRT_ERROR_BAD_INPUT,
        "<string name=\"cubemap\"> value is empty");
  }
  SECTION("no prt integrator") {
    bad("<scene><integrator type=\"path\"/>" + kMesh + "</scene>", PRT_ERROR_BAD_INPUT,
        at + "no <integrator type=\"prt\"> in <scene> (found <integrator type=\"path\">)");
    bad("<scene>" + kMesh + "</scene>", PRT_ERROR_BAD_INPUT, "no <integrator type=\"prt\">");
  }
  SECTION("two prt integrators") {
    bad(scene_xml(kIntegrator, kMesh + "<integrator type=\"prt\"/>"), PRT_ERROR_BAD_INPUT,
        "<integrator type=\"prt\"> appears twice (first (line 3))");
  }
  SECTION("missing mesh") {
    bad(scene_xml(kIntegrator, ""), PRT_ERROR_BAD_INPUT, at + "no <mesh type=\"obj\"> in <scene>");
  }
  SECTION("mesh without filename") {
    bad(scene_xml(kIntegrator, "  <mesh type=\"obj\"><bsdf type=\"diffuse\"/></mesh>\n"),
        PRT_ERROR_BAD_INPUT, at + "<mesh type=\"obj\"> has no <string name=\"filename\"> (line 9)");
  }
  SECTION("non-obj mesh") {
    bad(scene_xml(kIntegrator, replace(kMesh, "\"obj\"", "\"ply\"")), PRT_ERROR_UNSUPPORTED,
        at + "<mesh type=\"ply\"> is not supported: only <mesh type=\"obj\"> meshes can be baked (line 9)");
    bad(scene_xml(kIntegrator, replace(kMesh, " type=\"obj\"", "")), PRT_ERROR_BAD_INPUT,
        "<mesh> has no type attribute");
  }
  SECTION("two meshes") {
    std::string m = bad(scene_xml(kIntegrator, kMesh + replace(kMesh, "mary", "bunny")),
                        PRT_ERROR_UNSUPPORTED, at + "<mesh type=\"obj\"> is a second mesh (the first (line 9))");
    CHECK_THAT(m, Catch::Contains("prt bakes one mesh") && Catch::Contains("found 2") &&
                      Catch::Contains("(line 13)"));
  }
  SECTION("a non-diffuse bsdf, two bsdfs, a mesh transform") {
    bad(scene_xml(kIntegrator, replace(kMesh, "diffuse", "dielectric")), PRT_ERROR_UNSUPPORTED,
        "<bsdf type=\"dielectric\"> is not supported");
    bad(scene_xml(kIntegrator, replace(kMesh, "<bsdf type=\"diffuse\"/>",
                                       "<bsdf type=\"diffuse\"/><bsdf type=\"diffuse\"/>")),
        PRT_ERROR_BAD_INPUT, "<bsdf type=\"diffuse\"> appears twice in <mesh type=\"obj\">");
    bad(scene_xml(kIntegrator, replace(kMesh, "<bsdf type=\"diffuse\"/>",
                                       "<transform name=\"toWorld\"><scale value=\"2\"/></transform>")),
        PRT_ERROR_UNSUPPORTED, "<transform name=\"toWorld\"> in <mesh type=\"obj\"> is not supported");
  }
  SECTION("malformed XML: the parser's description and the line") {
    std::string text = scene_xml(replace(kIntegrator, "<integer name=\"bounce\" value=\"1\"/>",
                                         "<integer name=\"bounce\" value=\"1\"></string>"),
                                 kMesh);
    bad(text, PRT_ERROR_BAD_INPUT, at + "malformed XML at line 5, column ");
    std::string m = bad(text, PRT_ERROR_BAD_INPUT, "Start-end tags mismatch");
    CHECK_THAT(m, Catch::Contains("(offset "));
    bad("<scene>\n<integrator type=\"prt\">\n<string name=\"cubemap\" value=\"x/>\n", PRT_ERROR_BAD_INPUT,
        "malformed XML at line ");
    bad("", PRT_ERROR_BAD_INPUT, at + "malformed XML at line 1, column 1 (offset 0): No document element found");
  }
  SECTION("not a scene") {
    bad("<?xml version=\"1.0\"?>\n<html/>", PRT_ERROR_BAD_INPUT,
        at + "the root element is <html>, not <scene> (line 2)");
  }
  SECTION("missing file") {
    const std::string missing = dir.file("none.xml");
    require_error([&] { prt::homework::read_homework_scene(missing); }, PRT_ERROR_IO,
                  missing + ": cannot open: No such file or directory", missing + ": ");
  }
}

// -------------------------------------------------------------------------------------------------
// light.txt
// -------------------------------------------------------------------------------------------------

TEST_CASE("light.txt: format and read round trip", "[formats]") {
  TempDir dir("formats-light");
  const std::string path = dir.file("light.txt");

  SECTION("exact text") {
    const double rgb[12] = {1, 2, 3, 0.5, -0.25, 1e-10, 3.14159265358979, 123456789012.0, -0.0,
                            0.1, 1e300, 7};
    CHECK(prt::format_light(rgb, 4) ==
          "1 2 3\n0.5 -0.25 1e-10\n3.14159265 1.23456789e+11 -0\n0.1 1e+300 7\n");
    CHECK(prt::format_light(rgb, 0).empty());
  }
  SECTION("random values survive to 9 digits") {
    std::mt19937_64 rng(202);
    std::uniform_real_distribution<double> mant(-1, 1);
    std::uniform_int_distribution<int> expo(-30, 30);
    for (int order : {0, 1, 2, 8, 64}) {
      const int n = (order + 1) * (order + 1);
      std::vector<double> rgb(3 * static_cast<size_t>(n));
      for (double& v : rgb) v = mant(rng) * std::pow(10.0, expo(rng));
      std::string text = prt::format_light(rgb.data(), n);
      CHECK(split_lines(text).size() == static_cast<size_t>(n));
      write_file(path, text);
      int got_order = -1;
      std::vector<double> back = prt::read_light(path, &got_order);
      CHECK(got_order == order);
      REQUIRE(back.size() == rgb.size());
      double worst = 0;
      for (size_t i = 0; i < rgb.size(); ++i)
        worst = std::max(worst, std::abs(back[i] - rgb[i]) / std::abs(rgb[i]));
      CHECK(worst <= 5e-9);
    }
  }
  SECTION("non-finite values are refused when formatting") {
    const double rgb[3] = {1, std::numeric_limits<double>::quiet_NaN(), 0};
    require_error([&] { prt::format_light(rgb, 1); }, PRT_ERROR_INVALID_ARGUMENT,
                  "coefficient 0 channel 1 is not finite");
  }
}

TEST_CASE("light.txt: the homework's 6-digit files and whitespace variants", "[formats]") {
  TempDir dir("formats-light-hw");
  const std::string path = dir.file("light.txt");
  // As the homework's nori writes it (6 significant digits), order 2.
  const std::string hw =
      "0.731432 0.712245 0.727098\n"
      "-0.0196412 -0.0178212 -0.0164355\n"
      "0.148735 0.119637 0.0929498\n"
      "0.0220434 0.0206591 0.0187466\n"
      "-0.0189627 -0.0183217 -0.0161604\n"
      "0.0179853 0.0170082 0.0153697\n"
      "-0.0372939 -0.0291498 -0.0251463\n"
      "-0.0187693 -0.0168962 -0.0149054\n"
      "0.0297823 0.0279398 0.0255099\n";
  auto check_hw = [&](const std::string& text) {
    write_file(path, text);
    int order = -1;
    std::vector<double> v = prt::read_light(path, &order);
    CHECK(order == 2);
    REQUIRE(v.size() == 27);
    CHECK(v[0] == 0.731432);
    CHECK(v[4] == -0.0178212);
    CHECK(v[26] == 0.0255099);
  };
  SECTION("as written") { check_hw(hw); }
  SECTION("no trailing newline") { check_hw(hw.substr(0, hw.size() - 1)); }
  SECTION("CRLF, tabs, several spaces, trailing blank lines") {
    std::string t;
    for (char c : hw) {
      if (c == '\n') t += " \r\n";
      else if (c == ' ') t += " \t  ";
      else t += c;
    }
    check_hw("  " + t + "\n\n  \n");
  }
  SECTION("one line is order 0; order may be NULL") {
    write_file(path, "1 2 3");
    int order = -1;
    CHECK(prt::read_light(path, &order) == std::vector<double>{1, 2, 3});
    CHECK(order == 0);
    CHECK(prt::read_light(path, nullptr).size() == 3);
  }
}

TEST_CASE("light.txt: errors name the file and the line", "[formats]") {
  TempDir dir("formats-light-bad");
  const std::string path = dir.file("light.txt");
  auto bad = [&](const std::string& text, const std::string& expected) {
    write_file(path, text);
    require_error([&] { prt::read_light(path, nullptr); }, PRT_ERROR_BAD_INPUT, expected, path + ": ");
  };
  std::string ten;
  for (int i = 0; i < 10; ++i) ten += "0.1 0.2 0.3\n";
  bad(ten, path + ": 10 lines is not (L+1)^2");
  bad("", path + ": 0 lines is not (L+1)^2");
  bad("1 2 3\n4 5 6\n7 8\n9 10 11\n", path + ": line 3: 2 numbers, expected 3 (\"r g b\")");
  bad("1 2 3\n4 nan 6\n7 8 9\n9 10 11\n", path + ": line 2: \"nan\" is not a finite number");
  bad("1 2 3\n4 5 6\n7 8 9\ninf 10 11\n", path + ": line 4: \"inf\" is not a finite number");
  bad("1 2 3\n4 5 6\n7 8 9\n1e999 10 11\n", path + ": line 4: \"1e999\" is not a number");
  bad("1 2 3\n4 5 6\nhello world !\n", path + ": line 3: \"hello\" is not a number");
  bad("1 2 3\n4 5 6,\n", path + ": line 2: \"6,\" is not a number");
  bad("1 2 3 4\n", path + ": line 1: more than 3 numbers (extra \"4\")");
  bad("1 2 3\n\n4 5 6\n7 8 9\n", path + ": line 2: 0 numbers");
  std::string big;
  for (int i = 0; i < 66 * 66; ++i) big += "0 0 0\n";
  bad(big, path + ": 4356 lines, more than the (64+1)^2 = 4225");

  const std::string missing = dir.file("missing.txt");
  require_error([&] { prt::read_light(missing, nullptr); }, PRT_ERROR_IO, missing + ": cannot open");
}

// -------------------------------------------------------------------------------------------------
// transport.txt
// -------------------------------------------------------------------------------------------------

TEST_CASE("transport.txt: exact bytes of a tiny case", "[formats]") {
  // Two triangles over four vertices, order 1 (4 coefficients), stored with a stride of 5.
  const size_t stride = 5;
  const float t[4 * stride] = {
      1.0f, 0.1f, -0.5f, 0.0f, 99.0f,            // vertex 0
      0.886226925f, 1e-10f, -3.0f, 2.5f, 99.0f,  // vertex 1
      123456.789f, -0.0f, 7.0f, 0.25f, 99.0f,    // vertex 2
      1e20f, 3.0f, 0.333333343f, 16.0f, 99.0f,   // vertex 3
  };
  const std::vector<uint32_t> corners = {0, 1, 2, 0, 2, 3};
  const std::string expected =
      "4\n"
      "1 0.100000001 -0.5 0 \n"
      "0.886226952 1.00000001e-10 -3 2.5 \n"
      "123456.789 -0 7 0.25 \n"
      "1 0.100000001 -0.5 0 \n"
      "123456.789 -0 7 0.25 \n"
      "1.00000002e+20 3 0.333333343 16 \n";
  CHECK(prt::homework::format_transport(4, corners, t, stride, 4) == expected);

  // What engine.js does: drop the first line; per line split on ' ', drop the last (empty) token.
  std::vector<std::string> lines = split_lines(expected);
  REQUIRE(lines.size() == 7);
  for (size_t i = 1; i < lines.size(); ++i) {
    CHECK(lines[i].back() == ' ');
    CHECK(lines[i].find("  ") == std::string::npos);
  }
  // No corners: just the count.
  CHECK(prt::homework::format_transport(4, {}, t, stride, 4) == "4\n");
}

TEST_CASE("transport.txt: a bigger mesh, every value as %.9g", "[formats]") {
  const size_t vertices = 2000, triangles = 3000;
  const int coeffs = 9;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> val(-3, 3);
  std::uniform_int_distribution<uint32_t> pick(0, vertices - 1);
  std::vector<float> t(vertices * coeffs);
  for (float& v : t) v = val(rng) * std::pow(10.0f, static_cast<float>(static_cast<int>(pick(rng) % 11) - 5));
  std::vector<uint32_t> corners(3 * triangles);
  for (uint32_t& c : corners) c = pick(rng);

  std::string text = prt::homework::format_transport(vertices, corners, t.data(), coeffs, coeffs);
  std::vector<std::string> lines = split_lines(text);
  REQUIRE(lines.size() == 1 + 3 * triangles);
  CHECK(lines[0] == "2000");
  CHECK(text.back() == '\n');
  size_t mismatches = 0, roundtrip_errors = 0;
  for (size_t i = 0; i < corners.size(); ++i) {
    std::string expected;
    for (int k = 0; k < coeffs; ++k) expected += g9(t[corners[i] * coeffs + k]) + " ";
    if (lines[i + 1] != expected) ++mismatches;
    std::istringstream in(lines[i + 1]);
    for (int k = 0; k < coeffs; ++k) {
      std::string tok;
      in >> tok;
      if (std::strtof(tok.c_str(), nullptr) != t[corners[i] * coeffs + k]) ++roundtrip_errors;
    }
  }
  CHECK(mismatches == 0);
  CHECK(roundtrip_errors == 0);  // 9 digits: every float32 survives exactly
}

TEST_CASE("transport.txt: bad arguments", "[formats]") {
  const float t[8] = {1, 2, 3, 4, 5, 6, 7, std::numeric_limits<float>::infinity()};
  require_error([&] { prt::homework::format_transport(2, {0, 0, 2}, t, 4, 4); }, PRT_ERROR_INVALID_ARGUMENT,
                "corner 2 names vertex 2 of 2");
  require_error([&] { prt::homework::format_transport(2, {0, 1}, t, 4, 4); }, PRT_ERROR_INVALID_ARGUMENT,
                "vertex 1 coefficient 3 is not finite");
  require_error([&] { prt::homework::format_transport(2, {0}, t, 3, 4); }, PRT_ERROR_INVALID_ARGUMENT,
                "stride 3 is below the coefficient count 4");
}

// -------------------------------------------------------------------------------------------------
// Binary transport
// -------------------------------------------------------------------------------------------------

namespace {

prt::TransportFile sample_transport() {
  prt::TransportFile t;
  t.order = 2;
  t.channels = 3;
  t.vertex_count = 5;
  t.units = 1;
  t.type = PRT_TRANSPORT_INTERREFLECTED;
  t.albedo[0] = 0.5f, t.albedo[1] = 0.25f, t.albedo[2] = 1.0f;
  t.data.resize(5 * 3 * 9);
  for (size_t i = 0; i < t.data.size(); ++i)
    t.data[i] = static_cast<float>(i) * 0.37f - 10.0f + (i == 7 ? 1e-30f : 0.0f);
  return t;
}

void set_u32(std::string& b, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<char>((v >> (8 * i)) & 0xff);
}
void set_u64(std::string& b, size_t at, uint64_t v) {
  for (int i = 0; i < 8; ++i) b[at + i] = static_cast<char>((v >> (8 * i)) & 0xff);
}

}  // namespace

TEST_CASE("binary transport: layout and round trip", "[formats]") {
  TempDir dir("formats-bin");
  const std::string path = dir.file("t.prtt");
  prt::TransportFile t = sample_transport();
  std::string bytes = prt::encode_transport(t);
  REQUIRE(bytes.size() == 48 + 5 * 3 * 9 * 4);

  // The header (version 2), byte by byte, little endian: type 2, albedo 0.5 (0x3f000000),
  // 0.25 (0x3e800000), 1 (0x3f800000).
  const unsigned char header[48] = {'P', 'R', 'T', 'T', 2, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0,
                                    5,   0,   0,   0,   0, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0,
                                    0,   0,   0,   0x3f, 0, 0, 0x80, 0x3e, 0, 0, 0x80, 0x3f, 0, 0, 0, 0};
  CHECK(std::memcmp(bytes.data(), header, 48) == 0);
  // The first float, -10.0f = 0xc1200000, little endian; [vertex][channel][k] order.
  CHECK(static_cast<unsigned char>(bytes[48]) == 0x00);
  CHECK(static_cast<unsigned char>(bytes[50]) == 0x20);
  CHECK(static_cast<unsigned char>(bytes[51]) == 0xc1);
  float v1_c2_k4;
  std::memcpy(&v1_c2_k4, bytes.data() + 48 + 4 * ((1 * 3 + 2) * 9 + 4), 4);
  CHECK(v1_c2_k4 == t.data[(1 * 3 + 2) * 9 + 4]);

  prt::write_file(path, bytes);
  CHECK(prt_test::read_file(path) == bytes);
  prt::TransportFile back = prt::read_transport(path);
  CHECK(back.order == 2);
  CHECK(back.channels == 3);
  CHECK(back.vertex_count == 5);
  CHECK(back.units == 1);
  CHECK(back.version == 2);
  CHECK(back.type == PRT_TRANSPORT_INTERREFLECTED);
  CHECK((back.albedo[0] == 0.5f && back.albedo[1] == 0.25f && back.albedo[2] == 1.0f));
  REQUIRE(back.data.size() == t.data.size());
  CHECK(std::memcmp(back.data.data(), t.data.data(), 4 * t.data.size()) == 0);
  CHECK(prt::encode_transport(back) == bytes);

  SECTION("version 1: a 32-byte header without type and albedo, read and written again") {
    prt::TransportFile v1 = t;
    v1.version = 1;
    const std::string b1 = prt::encode_transport(v1);
    REQUIRE(b1.size() == 32 + 5 * 3 * 9 * 4);
    unsigned char h1[32];
    std::memcpy(h1, header, 32);
    h1[4] = 1;
    h1[28] = 0;  // reserved
    CHECK(std::memcmp(b1.data(), h1, 32) == 0);
    CHECK(b1.compare(32, std::string::npos, bytes, 48, std::string::npos) == 0);
    write_file(path, b1);
    prt::TransportFile back1 = prt::read_transport(path);
    CHECK(back1.version == 1);
    CHECK(back1.data == t.data);
    CHECK(prt::encode_transport(back1) == b1);
  }
  SECTION("empty and single-channel files") {
    prt::TransportFile e;
    e.order = 0;
    e.channels = 1;
    e.vertex_count = 0;
    std::string eb = prt::encode_transport(e);
    CHECK(eb.size() == 48);
    write_file(path, eb);
    prt::TransportFile eback = prt::read_transport(path);
    CHECK(eback.vertex_count == 0);
    CHECK(eback.data.empty());

    prt::TransportFile g;
    g.order = 64;
    g.channels = 1;
    g.vertex_count = 2;
    g.data.assign(2 * 65 * 65, 0.5f);
    prt::write_file(path, prt::encode_transport(g));
    prt::TransportFile gback = prt::read_transport(path);
    CHECK(gback.order == 64);
    CHECK(gback.data == g.data);
  }
  SECTION("encode refuses inconsistent input") {
    prt::TransportFile b = t;
    b.data.pop_back();
    require_error([&] { prt::encode_transport(b); }, PRT_ERROR_INVALID_ARGUMENT,
                  "data has 134 floats, the header 135");
    b = t;
    b.channels = 2;
    require_error([&] { prt::encode_transport(b); }, PRT_ERROR_INVALID_ARGUMENT, "channels 2");
    b = t;
    b.data[9 * 4] = std::numeric_limits<float>::quiet_NaN();
    require_error([&] { prt::encode_transport(b); }, PRT_ERROR_INVALID_ARGUMENT,
                  "vertex 1 channel 1 coefficient 0 is not finite");
  }
}

TEST_CASE("binary transport: every corrupted field is named", "[formats]") {
  TempDir dir("formats-bin-bad");
  const std::string path = dir.file("t.prtt");
  const std::string good = prt::encode_transport(sample_transport());
  auto bad = [&](const std::string& bytes, prt_status status, const std::string& expected) {
    write_file(path, bytes);
    return require_error([&] { prt::read_transport(path); }, status, expected, path + ": ");
  };
  std::string b;

  b = good;
  b[3] = 'X';
  bad(b, PRT_ERROR_BAD_INPUT, path + ": magic is 50 52 54 58, not \"PRTT\"");
  b = good;
  set_u32(b, 4, 3);
  bad(b, PRT_ERROR_BAD_INPUT, path + ": version 3 is not supported");
  b = good;
  set_u32(b, 8, 65);
  bad(b, PRT_ERROR_BAD_INPUT, path + ": order 65 is above 64");
  b = good;
  set_u32(b, 12, 2);
  bad(b, PRT_ERROR_BAD_INPUT, path + ": channels 2 is not 1 or 3");
  b = good;
  set_u32(b, 24, 5);
  bad(b, PRT_ERROR_BAD_INPUT, path + ": units 5 is not 0 (radiance) or 1 (geometric)");
  b = good;
  set_u32(b, 28, 3);
  bad(b, PRT_ERROR_BAD_INPUT, path + ": type 3 is not 0 (unshadowed), 1 (shadowed) or 2 (interreflected)");
  b = good;
  set_u32(b, 36, 0x3f800001);  // just above 1
  bad(b, PRT_ERROR_BAD_INPUT, path + ": albedo[1] 1.000000 is outside [0, 1]");
  b = good;
  set_u32(b, 32, 0xbf800000);  // -1
  bad(b, PRT_ERROR_BAD_INPUT, path + ": albedo[0] -1.000000 is outside [0, 1]");
  b = good;
  set_u32(b, 44, 7);  // bit 0 is the error map's; the others are not defined
  bad(b, PRT_ERROR_BAD_INPUT, path + ": flags (bytes 44-47) is 7: bits 0x6 are not defined");
  set_u32(b, 44, 0x80000000u);
  bad(b, PRT_ERROR_BAD_INPUT, path + ": flags (bytes 44-47) is 2147483648: bits 0x80000000 are not defined");
  b = good;
  set_u32(b, 4, 1);  // as version 1, bytes 28-31 are reserved
  bad(b, PRT_ERROR_BAD_INPUT, path + ": reserved field (bytes 28-31) is 2, not 0");
  bad(good.substr(0, 10), PRT_ERROR_BAD_INPUT, path + ": truncated header: 10 bytes, the header has 32");
  bad(good.substr(0, 40), PRT_ERROR_BAD_INPUT, path + ": truncated header: 40 bytes, the version 2 header has 48");
  bad("", PRT_ERROR_BAD_INPUT, path + ": truncated header: 0 bytes");
  bad(good.substr(0, good.size() - 4), PRT_ERROR_BAD_INPUT,
      path + ": truncated data: 536 bytes after the header, vertex_count 5 needs 540");
  bad(good + "xyz", PRT_ERROR_BAD_INPUT, path + ": 3 extra bytes after the data (vertex_count 5 needs 540)");
  b = good;
  set_u64(b, 16, 1000);
  bad(b, PRT_ERROR_BAD_INPUT, "truncated data: 540 bytes after the header, vertex_count 1000 needs 108000");
  b = good;
  set_u64(b, 16, uint64_t(1) << 62);
  bad(b, PRT_ERROR_OVERFLOW, path + ": data size (vertex_count 4611686018427387904 x channels 3");
  b = good;
  set_u64(b, 16, ~uint64_t(0));
  bad(b, PRT_ERROR_OVERFLOW, "vertex_count 18446744073709551615");
  b = good;
  {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(&b[48 + 4 * ((3 * 3 + 1) * 9 + 4)], &nan, 4);  // little-endian host
  }
  bad(b, PRT_ERROR_BAD_INPUT, path + ": vertex 3 channel 1 coefficient 4 is not finite (NaN)");
  b = good;
  {
    const float inf = -std::numeric_limits<float>::infinity();
    std::memcpy(&b[b.size() - 4], &inf, 4);
  }
  bad(b, PRT_ERROR_BAD_INPUT, "vertex 4 channel 2 coefficient 8 is not finite (Inf)");

  const std::string missing = dir.file("none.prtt");
  require_error([&] { prt::read_transport(missing); }, PRT_ERROR_IO,
                missing + ": cannot open: No such file or directory");
  require_error([&] { prt::read_transport(dir.path); }, PRT_ERROR_IO, dir.path + ": cannot read");
}

TEST_CASE("write_file: nothing partial ever remains", "[formats]") {
  TempDir dir("formats-atomic");

  SECTION("a missing folder: IO, nothing created") {
    const std::string path = dir.file("no/such/folder/out.txt");
    require_error([&] { prt::write_file(path, "data"); }, PRT_ERROR_IO,
                  path + ": cannot write", path + ": ");
    CHECK(dir_entries(dir.path).empty());
  }
  SECTION("a path that is a folder: IO, the temporary is removed") {
    fs::create_directory(dir.file("sub"));
    require_error([&] { prt::write_file(dir.file("sub"), "data"); }, PRT_ERROR_IO,
                  dir.file("sub") + ": cannot write");
    CHECK(dir_entries(dir.path) == std::vector<std::string>{"sub"});
    CHECK(fs::is_directory(dir.file("sub")));
  }
  SECTION("a new file, and an existing file replaced as a whole") {
    const std::string path = dir.file("light.txt");
    prt::write_file(path, "first\n");
    CHECK(prt_test::read_file(path) == "first\n");
    // A reader holding the old file keeps the old bytes: the new file is a different inode
    // renamed over it, never the old one truncated and rewritten.
    std::ifstream old_reader(path, std::ios::binary);
    REQUIRE(old_reader.good());
    std::string big(1 << 20, 'x');
    prt::write_file(path, big);
    CHECK(prt_test::read_file(path) == big);
    std::string old_bytes((std::istreambuf_iterator<char>(old_reader)), std::istreambuf_iterator<char>());
    CHECK(old_bytes == "first\n");
    CHECK(dir_entries(dir.path) == std::vector<std::string>{"light.txt"});
    prt::write_file(path, "");
    CHECK(prt_test::read_file(path).empty());
    CHECK(dir_entries(dir.path) == std::vector<std::string>{"light.txt"});
  }
}
