// Byte-identity guard for refactors (issue 12: "every output byte-identical to before"): every
// kind of output on the suite's scenes, hashed (FNV-1a 64 of the bytes), against
// tests/data/golden/hashes.tsv, which was written before the change being guarded.
//
// PRT_UPDATE_GOLDEN=1 rewrites the table instead of comparing: do that only at a commit whose
// outputs are known good (and say so in its message), never to make a refactor pass.
//
// The table is valid on any x86-64 CPU, whatever ISA Embree and PoCL pick (issue 22): the
// kernels contract no multiply-add (kernels/common.cl), and a closest hit's barycentrics are
// prt's own, with ties at edges and vertices given to a canonical triangle (lib/trace). CTest
// runs these cases under every ISA this CPU has (golden_isa_sse4.2, _avx2, _avx512: Embree
// forced by PRT_EMBREE_ISA; under SSE4.2 PoCL too, by POCL_KERNELLIB_NAME and
// POCL_LLVM_CPU_NAME) against this one table. The failure names every output that differs.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "prt.h"
#include "prt_homework.h"
#include "support.hpp"

namespace {

uint64_t fnv1a(const void* data, size_t n, uint64_t h = 1469598103934665603ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

std::string hex(uint64_t h) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

const std::string kTable = prt_test::data_path("golden/hashes.tsv");

// The table's sections, by name prefix: "cli." rows are the command-line tool's (the CLI test
// case below), "python." rows tests/python/test_golden.py's; every other row is the API's.
const char* const kSections[] = {"cli.", "python."};

bool in_section(const std::string& name, const std::string& section) {
  if (!section.empty()) return name.compare(0, section.size(), section) == 0;
  for (const char* s : kSections)
    if (name.compare(0, std::strlen(s), s) == 0) return false;
  return true;
}

std::map<std::string, std::string> read_table() {
  std::ifstream f(kTable);
  REQUIRE(f.good());
  std::map<std::string, std::string> rows;
  for (std::string line; std::getline(f, line);) {
    if (line.empty() || line[0] == '#') continue;
    const size_t tab = line.find('\t');
    rows[line.substr(0, tab)] = line.substr(tab + 1);
  }
  return rows;
}

struct Golden {
  std::map<std::string, std::string> got;
  void add(const std::string& name, const void* data, size_t n) { got[name] = hex(fnv1a(data, n)); }
  void add(const std::string& name, const std::string& bytes) { add(name, bytes.data(), bytes.size()); }

  // Compares this section's rows of the table with what was hashed. PRT_UPDATE_GOLDEN=1
  // rewrites this section's rows instead (the other sections' rows are kept as they are).
  void compare(const std::string& section) const {
    std::map<std::string, std::string> table = read_table();
    for (const auto& [name, h] : got) REQUIRE(in_section(name, section));
    if (const char* update = std::getenv("PRT_UPDATE_GOLDEN"); update && std::string(update) == "1") {
      for (auto it = table.begin(); it != table.end();) it = in_section(it->first, section) ? table.erase(it) : ++it;
      for (const auto& [name, h] : got) table[name] = h;
      std::ofstream f(kTable);
      f << "# FNV-1a 64 of each output's bytes (tests/test_golden.cpp); written by PRT_UPDATE_GOLDEN=1\n";
      for (const auto& [name, h] : table) f << name << '\t' << h << '\n';
      REQUIRE(f.good());
      WARN("wrote " << got.size() << " hashes of section '" << section << "' to " << kTable);
      return;
    }
    std::map<std::string, std::string> want;
    for (const auto& [name, h] : table)
      if (in_section(name, section)) want[name] = h;
    std::vector<std::string> differ, missing, extra;
    for (const auto& [name, h] : got) {
      auto it = want.find(name);
      if (it == want.end()) missing.push_back(name);
      else if (it->second != h) differ.push_back(name);
    }
    for (const auto& [name, h] : want)
      if (!got.count(name)) extra.push_back(name);
    std::ostringstream msg;
    for (const auto& n : differ) msg << "differs: " << n << "\n";
    for (const auto& n : missing) msg << "not in the table: " << n << "\n";
    for (const auto& n : extra) msg << "in the table but not produced: " << n << "\n";
    INFO(msg.str());
    CHECK(differ.empty());
    CHECK(missing.empty());
    CHECK(extra.empty());
  }
};

void project(Golden& g, prt_context* ctx, const std::string& name, const std::string& path, int order,
             prt_cube_layout layout, prt_ldr_decode ldr, prt_precision precision) {
  prt_project_desc d = {sizeof d};
  d.order = order;
  d.layout = layout;
  d.ldr = ldr;
  d.precision = precision;
  std::vector<double> out(3 * size_t(prt_sh_count(order)));
  INFO(name << ": " << prt_last_error(ctx));
  REQUIRE(prt_env_project_file(ctx, path.c_str(), &d, out.data()) == PRT_OK);
  g.add(name, out.data(), out.size() * sizeof(double));
  size_t n = 0;
  REQUIRE(prt_light_format(out.data(), order, nullptr, 0, &n) == PRT_OK);
  std::string text(n + 1, '\0');
  REQUIRE(prt_light_format(out.data(), order, &text[0], text.size(), &n) == PRT_OK);
  text.resize(n);
  g.add(name + ".light.txt", text);
}

struct SceneCase {
  std::string name, mesh;
};

void bake(Golden& g, prt_context* ctx, const prt_test::TempDir& dir, const SceneCase& sc, const std::string& tag,
          prt_bake_desc d, bool files) {
  prt_scene* scene = nullptr;
  REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
  REQUIRE(prt_scene_load_mesh(scene, sc.mesh.c_str(), nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(scene) == PRT_OK);
  prt_transport* t = nullptr;
  const std::string name = sc.name + "." + tag;
  INFO(name << ": " << prt_last_error(ctx));
  REQUIRE(prt_bake(scene, &d, &t) == PRT_OK);
  prt_transport_info info = {sizeof info};
  REQUIRE(prt_transport_get(t, &info) == PRT_OK);
  g.add(name, info.data, info.vertex_count * size_t(info.channels) * size_t(prt_sh_count(info.order)) * sizeof(float));
  if (files) {
    const std::string prtt = dir.file(name + ".prtt");
    REQUIRE(prt_transport_write(ctx, t, prtt.c_str()) == PRT_OK);
    g.add(name + ".prtt", prt_test::read_file(prtt));
    if (info.channels == 1 && d.units == PRT_UNITS_GEOMETRIC) {
      const std::string txt = dir.file(name + ".transport.txt");
      REQUIRE(prt_transport_write_homework(ctx, t, scene, txt.c_str()) == PRT_OK);
      g.add(name + ".transport.txt", prt_test::read_file(txt));
    }
  }
  prt_transport_destroy(t);
  prt_scene_destroy(scene);
}

}  // namespace

TEST_CASE("Every kind of output is byte-identical to the stored hashes", "[golden][opencl]") {
  prt_test::Context ctx;
  prt_test::TempDir dir("golden");
  Golden g;
  prt_device_info dev = {sizeof dev};
  REQUIRE(prt_context_device(ctx, &dev) == PRT_OK);
  const bool fp64 = dev.has_fp64 != 0;

  // Projections: a cube-map folder (8-bit JPEG, the homework's layout and decode), a lat-long
  // OpenEXR and a lat-long .hdr; float and double kernels; low and high order.
  const std::string cube = prt_test::data_path("games202/cubemap/Indoor");
  const std::string exr = prt_test::source_path("data/env/studio.exr");
  const std::string hdr = prt_test::data_path("env/forest_posx.hdr");
  for (int order : {2, 8}) {
    for (prt_precision p : {PRT_PRECISION_FLOAT, PRT_PRECISION_DOUBLE}) {
      if (p == PRT_PRECISION_DOUBLE && !fp64) continue;
      const std::string tag = std::string(p == PRT_PRECISION_DOUBLE ? "double" : "float") + ".order" + std::to_string(order);
      project(g, ctx, "cube.games202." + tag, cube, order, PRT_LAYOUT_GAMES202, PRT_LDR_GAMMA22, p);
      project(g, ctx, "cube.gl.srgb." + tag, cube, order, PRT_LAYOUT_GL, PRT_LDR_SRGB, p);
      project(g, ctx, "latlong.exr." + tag, exr, order, PRT_LAYOUT_GL, PRT_LDR_SRGB, p);
      project(g, ctx, "latlong.hdr." + tag, hdr, order, PRT_LAYOUT_GL, PRT_LDR_SRGB, p);
    }
  }

  // Bakes: every type, sampler and estimator, units, float and double, on the homework's Mary,
  // the bunny and the coloured Cornell box (three channels when interreflected).
  const std::vector<SceneCase> scenes = {{"mary", prt_test::data_path("games202/mary.obj")},
                                         {"bunny", prt_test::data_path("meshes/bunny_5k.obj")},
                                         {"cornell", prt_test::data_path("meshes/cornell_box.obj")}};
  for (const SceneCase& sc : scenes) {
    prt_bake_desc d = {sizeof d};
    d.order = 2;
    d.units = PRT_UNITS_GEOMETRIC;
    d.type = PRT_TRANSPORT_UNSHADOWED;
    bake(g, ctx, dir, sc, "unshadowed", d, true);
    d.type = PRT_TRANSPORT_SHADOWED;
    d.samples = 64;
    d.seed = 7;
    for (prt_sampler s : {PRT_SAMPLER_RANDOM, PRT_SAMPLER_STRATIFIED, PRT_SAMPLER_FIBONACCI})
      for (prt_estimator e : {PRT_ESTIMATOR_PLAIN, PRT_ESTIMATOR_CONTROL_VARIATE}) {
        d.sampler = s;
        d.estimator = e;
        bake(g, ctx, dir, sc, "shadowed.s" + std::to_string(int(s)) + ".e" + std::to_string(int(e)), d,
             s == PRT_SAMPLER_STRATIFIED && e == PRT_ESTIMATOR_CONTROL_VARIATE);
      }
    d.sampler = PRT_SAMPLER_DEFAULT;
    d.estimator = PRT_ESTIMATOR_DEFAULT;
    d.units = PRT_UNITS_RADIANCE;
    d.order = 6;
    bake(g, ctx, dir, sc, "shadowed.order6.radiance", d, true);
    if (fp64) {
      d.precision = PRT_PRECISION_DOUBLE;
      bake(g, ctx, dir, sc, "shadowed.order6.double", d, false);
      d.precision = PRT_PRECISION_FLOAT;
    }
    d.order = 2;
    d.units = PRT_UNITS_GEOMETRIC;
    d.type = PRT_TRANSPORT_INTERREFLECTED;
    d.bounces = 2;
    d.albedo[0] = 0.8f, d.albedo[1] = 0.8f, d.albedo[2] = 0.8f;
    bake(g, ctx, dir, sc, "interreflected.b2", d, true);
  }

  // Rotation (host double) of the cube map's order-8 light.
  {
    prt_project_desc d = {sizeof d};
    d.order = 8;
    std::vector<double> light(3 * 81), out(3 * 81);
    REQUIRE(prt_env_project_file(ctx, cube.c_str(), &d, light.data()) == PRT_OK);
    double r[9];
    REQUIRE(prt_rotation_axis_angle(0.3, 1.0, -0.2, 37.0, r) == PRT_OK);
    REQUIRE(prt_sh_rotate(8, 3, r, light.data(), out.data()) == PRT_OK);
    g.add("rotate.order8", out.data(), out.size() * sizeof(double));
  }

  g.compare("");
}

// The command-line tool's outputs (issue 12: `prt bake` keeps its bytes when its policy moves
// into the library): each output file's bytes and stdout, hashed. stderr holds the bake's time,
// so it is not hashed; its shape is tested in test_cli_bake.cpp.
TEST_CASE("The command-line tool's outputs are byte-identical to the stored hashes", "[golden][opencl]") {
  Golden g;
  const std::string xml = prt_test::data_path("games202/prt.xml");
  const std::string cube = prt_test::data_path("games202/cubemap/Indoor");
  const std::string mary = prt_test::data_path("games202/mary.obj");
  const std::string cornell = prt_test::data_path("meshes/cornell_box.obj");
  auto bake = [&](const std::string& name, std::vector<std::string> args) {
    prt_test::TempDir dir("golden-cli");
    args.insert(args.begin(), "bake");
    args.push_back("-o");
    args.push_back(dir.path);
    const prt_test::RunResult r = prt_test::run_cli(args);
    INFO(name << ": " << r.err);
    REQUIRE(r.exit_code == 0);
    g.add(name + ".stdout", r.out);
    for (const char* f : {"light.txt", "transport.txt", "transport.prtt"})
      if (prt_test::file_exists(dir.file(f))) g.add(name + "." + f, prt_test::read_file(dir.file(f)));
  };
  // The homework's path: prt.xml (shadowed, 100 samples, stratified, games202, gamma 2.2).
  bake("cli.bake.xml", {xml});
  // Three channels: the coloured Cornell box interreflected (no transport.txt).
  bake("cli.bake.cornell.interreflected.b2",
       {"--mesh", cornell, "--env", cube, "--type", "interreflected", "--bounces", "2", "--samples", "64"});
  // Shadowed from flags, with the CLI's defaults (fibonacci, gl layout, sRGB).
  bake("cli.bake.mary.shadowed", {"--mesh", mary, "--env", cube, "--type", "shadowed", "--samples", "64", "--seed", "3"});
  // The same through prt.xml with overrides.
  bake("cli.bake.xml.overrides", {xml, "--type", "interreflected", "--bounces", "2", "--samples", "64", "--sampler",
                                  "random", "--seed", "5", "--albedo", "0.5,0.6,0.7", "--order", "3"});

  prt_test::TempDir dir("golden-cli");
  const prt_test::RunResult light = prt_test::run_cli({"light", cube, "--order", "4"});
  INFO(light.err);
  REQUIRE(light.exit_code == 0);
  g.add("cli.light.order4.stdout", light.out);
  prt_test::write_file(dir.file("light.txt"), light.out);
  const prt_test::RunResult rot =
      prt_test::run_cli({"rotate", dir.file("light.txt"), "--axis", "0.3,1,-0.2", "--angle", "37"});
  INFO(rot.err);
  REQUIRE(rot.exit_code == 0);
  g.add("cli.rotate.order4.stdout", rot.out);
  const prt_test::RunResult rotf = prt_test::run_cli(
      {"rotate", dir.file("light.txt"), "--axis", "0,0,1", "--angle", "90", "-o", dir.file("rotated.txt")});
  REQUIRE(rotf.exit_code == 0);
  g.add("cli.rotate.file", prt_test::read_file(dir.file("rotated.txt")));
  g.compare("cli.");
}
