// Byte-identity guard for refactors (issue 12: "every output byte-identical to before"): every
// kind of output on the suite's scenes, hashed (FNV-1a 64 of the bytes), against
// tests/data/golden/hashes.tsv, which was written before the change being guarded.
//
// PRT_UPDATE_GOLDEN=1 rewrites the table instead of comparing: do that only at a commit whose
// outputs are known good (and say so in its message), never to make a refactor pass. The
// hashes are of this machine kind's PoCL (the kernels are compiled for the host CPU): on a CPU
// with other vector units a float kernel may round differently; the failure names every
// output that differs, so such a case shows as "all float-kernel outputs" at once.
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

struct Golden {
  std::map<std::string, std::string> got;
  void add(const std::string& name, const void* data, size_t n) { got[name] = hex(fnv1a(data, n)); }
  void add(const std::string& name, const std::string& bytes) { add(name, bytes.data(), bytes.size()); }
};

const std::string kTable = prt_test::data_path("golden/hashes.tsv");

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

  if (const char* update = std::getenv("PRT_UPDATE_GOLDEN"); update && std::string(update) == "1") {
    std::ofstream f(kTable);
    f << "# FNV-1a 64 of each output's bytes (tests/test_golden.cpp); written by PRT_UPDATE_GOLDEN=1\n";
    for (const auto& [name, h] : g.got) f << name << '\t' << h << '\n';
    REQUIRE(f.good());
    WARN("wrote " << g.got.size() << " hashes to " << kTable);
    return;
  }
  std::ifstream f(kTable);
  REQUIRE(f.good());
  std::map<std::string, std::string> want;
  for (std::string line; std::getline(f, line);) {
    if (line.empty() || line[0] == '#') continue;
    const size_t tab = line.find('\t');
    want[line.substr(0, tab)] = line.substr(tab + 1);
  }
  std::vector<std::string> differ, missing;
  for (const auto& [name, h] : g.got) {
    auto it = want.find(name);
    if (it == want.end()) missing.push_back(name);
    else if (it->second != h) differ.push_back(name);
  }
  std::ostringstream msg;
  for (const auto& n : differ) msg << "differs: " << n << "\n";
  for (const auto& n : missing) msg << "not in the table: " << n << "\n";
  INFO(msg.str());
  CHECK(differ.empty());
  CHECK(missing.empty());
  CHECK(g.got.size() == want.size());
}
