// prt_homework.h's prt_homework_bake (both forms, errors, the one-set guarantee) and
// prt_transport_read_homework (round trip, malformed inputs), and prt.hpp's wrapper.
#include <catch2/catch.hpp>

#include <sys/stat.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "prt.hpp"
#include "support.hpp"

namespace {

const std::string kXml = prt_test::data_path("games202/prt.xml");
const std::string kCube = prt_test::data_path("games202/cubemap/Indoor");
const std::string kCornell = prt_test::data_path("meshes/cornell_box.obj");

struct Messages {
  std::vector<std::pair<prt_homework_message, std::string>> got;
  static void on(void* user, prt_homework_message kind, const char* text) {
    static_cast<Messages*>(user)->got.emplace_back(kind, text);
  }
};

// A quad of two triangles sharing two vertices, each vertex with its own normal.
std::string quad_obj(const prt_test::TempDir& dir) {
  const std::string path = dir.file("quad.obj");
  prt_test::write_file(path, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nvn 0.6 0 0.8\nvn 0 0.6 0.8\nvn -0.6 0 0.8\n"
                             "f 1//1 2//2 3//3\nf 1//1 3//3 4//4\n");
  return path;
}

}  // namespace

TEST_CASE("prt_homework_bake of prt.xml writes what prt bake writes, as one set", "[homework]") {
  prt::Context ctx;
  prt_test::TempDir dir("hw-bake");
  Messages m;
  prt_homework_bake_desc d = {sizeof d};
  d.scene_xml = kXml.c_str();
  d.order = 2;
  d.set = PRT_HOMEWORK_SET_SAMPLES;
  d.samples = 16;
  d.output_dir = dir.path.c_str();
  d.message = Messages::on;
  d.message_user = &m;
  std::vector<double> light(27);
  d.light = light.data();
  d.keep = 1;
  prt::HomeworkBake b = prt::homework_bake(ctx.get(), d);
  CHECK(b.result.stage == PRT_HOMEWORK_STAGE_DONE);
  CHECK(b.result.type == PRT_TRANSPORT_SHADOWED);  // the xml's
  CHECK(b.result.files == (PRT_HOMEWORK_FILE_LIGHT | PRT_HOMEWORK_FILE_TRANSPORT_TXT | PRT_HOMEWORK_FILE_PRTT));
  CHECK(b.result.vertex_count == b.scene.vertex_count());
  CHECK(b.result.channels == 1);
  CHECK(std::string(b.result.output_dir) == dir.path);
  CHECK(b.result.warning_count >= 1);  // mary.obj's missing Marry.mtl
  CHECK(b.transport.vertex_count() == b.result.vertex_count);
  CHECK(b.radiance.info().units == PRT_UNITS_RADIANCE);
  REQUIRE(!m.got.empty());
  CHECK(m.got.front().first == PRT_HOMEWORK_MESSAGE_STAGE);
  CHECK(m.got.front().second.rfind("projecting ", 0) == 0);
  CHECK(m.got.back() == std::make_pair(PRT_HOMEWORK_MESSAGE_STAGE, "writing " + dir.path));
  // The light buffer holds light.txt's coefficients.
  CHECK(prt::light_text(light, 2) == prt_test::read_file(dir.file("light.txt")));
  // The same bytes as the CLI with the same settings.
  prt_test::TempDir cli("hw-bake-cli");
  const prt_test::RunResult r = prt_test::run_cli({"bake", kXml, "--samples", "16", "-o", cli.path});
  REQUIRE(r.exit_code == 0);
  for (const char* f : {"light.txt", "transport.txt", "transport.prtt"})
    CHECK(prt_test::read_file(dir.file(f)) == prt_test::read_file(cli.file(f)));
  // The transport.txt reads back bit for bit (9 digits) on the vertices with corners.
  prt::Transport back = prt::Transport::read_homework(ctx.get(), dir.file("transport.txt"), b.scene);
  const prt_scene_data sd = b.scene.data();
  const prt::View<const float> a = b.transport.data(), c = back.data();
  REQUIRE(a.size() == c.size());
  for (size_t i = 0; i < 3 * sd.corner_triangle_count; ++i)
    CHECK(std::memcmp(&a[sd.corners[i] * 9], &c[sd.corners[i] * 9], 9 * sizeof(float)) == 0);
}

TEST_CASE("prt_homework_bake from mesh and env: three channels write no transport.txt", "[homework]") {
  prt::Context ctx;
  prt_test::TempDir dir("hw-bake-mesh");
  prt_test::write_file(dir.file("transport.txt"), "left over\n");
  Messages m;
  prt_homework_bake_desc d = {sizeof d};
  d.mesh = kCornell.c_str();
  d.env = kCube.c_str();
  d.order = 1;
  d.set = PRT_HOMEWORK_SET_TYPE | PRT_HOMEWORK_SET_SAMPLES;
  d.type = PRT_TRANSPORT_INTERREFLECTED;
  d.samples = 16;
  d.output_dir = dir.path.c_str();
  d.message = Messages::on;
  d.message_user = &m;
  prt_homework_bake_result res = {sizeof res};
  REQUIRE(prt_homework_bake(ctx.get(), &d, &res) == PRT_OK);
  CHECK(res.channels == 3);
  CHECK(res.files == (PRT_HOMEWORK_FILE_LIGHT | PRT_HOMEWORK_FILE_PRTT));
  CHECK(res.scene == nullptr);  // not kept
  bool note = false, left = false;
  for (const auto& [kind, text] : m.got) {
    note = note || (kind == PRT_HOMEWORK_MESSAGE_NOTE && text.rfind("no transport.txt", 0) == 0);
    left = left || (kind == PRT_HOMEWORK_MESSAGE_WARNING && text == dir.path + "/transport.txt is left from another run");
  }
  CHECK(note);
  CHECK(left);
}

TEST_CASE("prt_homework_bake errors: forms, settings the type ignores, the output folder", "[homework]") {
  prt::Context ctx;
  prt_test::TempDir dir("hw-bake-err");
  prt_homework_bake_result res = {sizeof res};
  prt_homework_bake_desc d = {sizeof d};
  d.order = 1;
  CHECK(prt_homework_bake(ctx.get(), &d, &res) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(std::string(prt_last_error(ctx.get())) == "prt_homework_bake_desc: give scene_xml, or both mesh and env");
  d.scene_xml = kXml.c_str();
  d.mesh = kCornell.c_str();
  CHECK(prt_homework_bake(ctx.get(), &d, &res) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK_THAT(prt_last_error(ctx.get()), Catch::Contains("not both"));
  d.mesh = nullptr;
  d.output_dir = dir.path.c_str();
  d.set = PRT_HOMEWORK_SET_BOUNCES;
  d.bounces = 2;
  CHECK(prt_homework_bake(ctx.get(), &d, &res) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(res.rejected == PRT_HOMEWORK_SET_BOUNCES);
  CHECK(res.stage == PRT_HOMEWORK_STAGE_SETTINGS);
  CHECK(res.type == PRT_TRANSPORT_SHADOWED);
  CHECK_THAT(prt_last_error(ctx.get()), Catch::Contains("bounces applies to interreflected transport only (this bake is shadowed)"));
  for (uint32_t bit : {PRT_HOMEWORK_SET_SAMPLES, PRT_HOMEWORK_SET_SAMPLER, PRT_HOMEWORK_SET_ESTIMATOR, PRT_HOMEWORK_SET_SEED}) {
    d.set = PRT_HOMEWORK_SET_TYPE | bit;
    d.type = PRT_TRANSPORT_UNSHADOWED;
    CHECK(prt_homework_bake(ctx.get(), &d, &res) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK(res.rejected == bit);
  }
  // The output folder is checked before any work.
  d.set = 0;
  const std::string missing = dir.file("no/such");
  d.output_dir = missing.c_str();
  int calls = 0;
  d.progress = [](void* u, double) { return ++*static_cast<int*>(u), 0; };
  d.progress_user = &calls;
  CHECK(prt_homework_bake(ctx.get(), &d, &res) == PRT_ERROR_IO);
  CHECK(res.stage == PRT_HOMEWORK_STAGE_OUTPUT_DIR);
  CHECK(res.rejected == 0);
  CHECK(calls == 0);
  CHECK_THAT(prt_last_error(ctx.get()), Catch::Contains("the output folder does not exist"));
  // NULLs and sizes.
  CHECK(prt_homework_bake(nullptr, &d, nullptr) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(prt_homework_bake(ctx.get(), nullptr, nullptr) == PRT_ERROR_INVALID_ARGUMENT);
  prt_homework_bake_desc bad = d;
  bad.size = 3;
  CHECK(prt_homework_bake(ctx.get(), &bad, nullptr) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK_THAT(prt_last_error(ctx.get()), Catch::Contains("prt_homework_bake_desc.size"));
  d.keep = 1;
  prt_homework_bake_result small = {offsetof(prt_homework_bake_result, scene)};
  d.output_dir = dir.path.c_str();
  CHECK(prt_homework_bake(ctx.get(), &d, &small) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK_THAT(prt_last_error(ctx.get()), Catch::Contains("keep"));
}

TEST_CASE("prt_homework_bake writes its files as one set: a failed commit replaces nothing", "[homework]") {
  prt::Context ctx;
  prt_test::TempDir dir("hw-bake-set");
  prt_test::write_file(dir.file("light.txt"), "old\n");
  REQUIRE(::mkdir(dir.file("transport.prtt").c_str(), 0755) == 0);  // the last file cannot be moved into place
  prt_homework_bake_desc d = {sizeof d};
  d.scene_xml = kXml.c_str();
  d.order = 1;
  d.set = PRT_HOMEWORK_SET_SAMPLES;
  d.samples = 8;
  d.output_dir = dir.path.c_str();
  prt_homework_bake_result res = {sizeof res};
  CHECK(prt_homework_bake(ctx.get(), &d, &res) == PRT_ERROR_IO);
  CHECK(res.stage == PRT_HOMEWORK_STAGE_WRITE);
  CHECK(res.files == 0);
  CHECK(prt_test::read_file(dir.file("light.txt")) == "old\n");
  CHECK(!prt_test::file_exists(dir.file("transport.txt")));
}

TEST_CASE("prt_transport_read_homework: round trip and malformed inputs name file and line", "[homework]") {
  prt::Context ctx;
  prt_test::TempDir dir("hw-read");
  prt::Scene scene(ctx);
  scene.load_mesh(quad_obj(dir));
  scene.commit();
  prt_bake_desc bd = {sizeof bd};
  bd.order = 2;
  bd.type = PRT_TRANSPORT_UNSHADOWED;
  bd.units = PRT_UNITS_GEOMETRIC;
  const prt::Transport t = scene.bake(bd);
  const std::string txt = dir.file("transport.txt");
  t.write_homework(ctx.get(), scene, txt);
  const prt::Transport back = prt::Transport::read_homework(nullptr, txt, scene);
  const prt::View<const float> a = t.data(), b = back.data();
  REQUIRE(a.size() == b.size());
  CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
  CHECK(back.info().units == PRT_UNITS_GEOMETRIC);
  CHECK(back.channels() == 1);
  CHECK(back.order() == 2);

  const std::string good = prt_test::read_file(txt);
  std::vector<std::string> lines;
  for (size_t p = 0, e; (e = good.find('\n', p)) != std::string::npos; p = e + 1) lines.push_back(good.substr(p, e - p));
  REQUIRE(lines.size() == 7);  // the count and 6 corners
  auto join = [](const std::vector<std::string>& ls) {
    std::string s;
    for (const auto& l : ls) s += l + "\n";
    return s;
  };
  struct Case {
    std::string name, text, expect;
  };
  std::vector<std::string> other = lines;
  other[5] = lines[2];  // corner 4 (vertex 0 again) given vertex 1's numbers
  std::vector<std::string> x = lines;
  x[3] = "1 2 x 4 5 6 7 8 9";
  std::vector<std::string> short_line = lines;
  short_line[4] = "1 2 3 4";
  const std::vector<Case> cases = {
      {"wrong_count", "5\n" + join({lines.begin() + 1, lines.end()}), "line 1: the vertex count is 5"},
      {"not_a_count", "four\n" + join({lines.begin() + 1, lines.end()}), "line 1: expected the vertex count"},
      {"missing_corner", join({lines.begin(), lines.end() - 1}), "5 corner lines"},
      {"extra_corner", join(lines) + lines[1] + "\n", "line 8: more than the 6 corner lines"},
      {"disagree", join(other), "line 6: corner 4 gives vertex"},
      {"not_a_number", join(x), "line 4: \"x\" is not a finite number"},
      {"short_line", join(short_line), "line 5: 4 coefficients, but line 2 has 9"},
      {"not_square", "4\n1 2 3\n", "line 2: 3 coefficients is not (L+1)^2"},
      {"empty", "", "line 1: expected the vertex count"},
  };
  for (const Case& c : cases) {
    const std::string path = dir.file(c.name + ".txt");
    prt_test::write_file(path, c.text);
    prt_transport* out = reinterpret_cast<prt_transport*>(1);
    INFO(c.name);
    CHECK(prt_transport_read_homework(nullptr, path.c_str(), scene.get(), &out) == PRT_ERROR_BAD_INPUT);
    CHECK(out == nullptr);
    CHECK_THAT(prt_last_error(nullptr), Catch::StartsWith(path + " ") && Catch::Contains(c.expect));
  }
  prt_transport* out = nullptr;
  CHECK(prt_transport_read_homework(ctx.get(), dir.file("missing.txt").c_str(), scene.get(), &out) == PRT_ERROR_IO);
  CHECK_THAT(prt_last_error(ctx.get()), Catch::Contains("missing.txt"));
  CHECK(prt_transport_read_homework(ctx.get(), txt.c_str(), nullptr, &out) == PRT_ERROR_INVALID_ARGUMENT);
}

TEST_CASE("prt.hpp: exceptions carry status and message, handles free and move", "[hpp]") {
  try {
    prt::Transport::read(nullptr, "/nonexistent/t.prtt");
    FAIL("no exception");
  } catch (const prt::Error& e) {
    CHECK(e.status() == PRT_ERROR_IO);
    CHECK(std::string(e.status_name()) == "PRT_ERROR_IO");
    CHECK_THAT(e.what(), Catch::Contains("/nonexistent/t.prtt"));
  }
  CHECK_THROWS_AS(prt::Context("no-such-device-name"), prt::Error);
  prt::Context ctx;
  prt::Context moved = std::move(ctx);
  CHECK(!ctx);
  CHECK(moved);
  prt_test::TempDir dir("hpp");
  prt::Scene scene(moved);
  scene.load_mesh(quad_obj(dir));
  scene.commit();
  CHECK(scene.vertex_count() == 4);
  try {
    scene.load_mesh(dir.file("missing.obj"));
    FAIL("no exception");
  } catch (const prt::Error& e) {
    CHECK(e.status() == PRT_ERROR_IO);
    CHECK(std::string(e.what()) == prt_last_error(moved.get()));
  }
  prt_bake_desc bd = {sizeof bd};
  bd.order = 1;
  bd.type = PRT_TRANSPORT_UNSHADOWED;
  prt::Transport t = scene.bake(bd);
  prt::Transport t2 = std::move(t);
  CHECK(!t);
  CHECK(t2.data().size() == 4 * 4);
  float sum = 0;
  for (float f : t2.data()) sum += f;
  CHECK(sum != 0);
  {
    prt::OutputSet set(moved, dir.path);
    const std::string staged = set.stage("t.prtt");
    t2.write(nullptr, staged);
    // Destroyed uncommitted: nothing is moved into place.
  }
  CHECK(!prt_test::file_exists(dir.file("t.prtt")));
  {
    prt::OutputSet set(moved, dir.path);
    t2.write(nullptr, set.stage("t.prtt"));
    set.commit();
  }
  CHECK(prt::Transport::read(nullptr, dir.file("t.prtt")).vertex_count() == 4);
}

namespace {

// What an outputs callback saw, and what it does: stage `name` into the set and write `text`.
struct Extra {
  std::string name = "extra.txt", text = "extra\n";
  prt_status fail_with = PRT_OK;  // return this instead, writing nothing
  int calls = 0;
  std::string output_dir;
  uint32_t files = 0;
  size_t vertex_count = 0, stats_vertices = 99;
  int radiance_units = -1, geometric_units = -1;
  static prt_status on(void* user, prt_output_set* set, const prt_homework_bake_result* r, const prt_transport* g,
                       const prt_transport* rad) {
    auto* e = static_cast<Extra*>(user);
    ++e->calls;
    e->output_dir = r->output_dir;
    e->files = r->files;
    e->vertex_count = r->vertex_count;
    e->stats_vertices = r->stats.vertices;
    prt_transport_info i = {sizeof i};
    if (prt_transport_get(g, &i) == PRT_OK) e->geometric_units = i.units;
    if (prt_transport_get(rad, &i) == PRT_OK) e->radiance_units = i.units;
    if (e->fail_with != PRT_OK) return e->fail_with;
    const char* path = nullptr;
    const prt_status s = prt_output_set_stage(set, e->name.c_str(), &path);
    if (s != PRT_OK) return s;
    prt_test::write_file(path, e->text);
    return PRT_OK;
  }
};

prt_homework_bake_desc quad_desc(const std::string& mesh, const std::string& out) {
  static const std::string env = prt_test::source_path("data/env/studio.exr");
  prt_homework_bake_desc d = {sizeof d};
  d.mesh = mesh.c_str();
  d.env = env.c_str();
  d.order = 1;
  d.set = PRT_HOMEWORK_SET_SAMPLES;
  d.samples = 16;
  d.output_dir = out.c_str();
  return d;
}

}  // namespace

TEST_CASE("prt_homework_bake: the outputs callback's files join the bake's set", "[homework][report]") {
  prt::Context ctx;
  prt_test::TempDir dir("hw-outputs");
  const std::string mesh = quad_obj(dir), out = dir.file("out");
  Extra e;
  prt_homework_bake_desc d = quad_desc(mesh, out);
  d.outputs = Extra::on;
  d.outputs_user = &e;
  prt_homework_bake_result res = {sizeof res};
  REQUIRE(prt_homework_bake(ctx.get(), &d, &res) == PRT_OK);
  CHECK(e.calls == 1);
  CHECK(e.output_dir == out);
  CHECK(e.files == (PRT_HOMEWORK_FILE_LIGHT | PRT_HOMEWORK_FILE_TRANSPORT_TXT | PRT_HOMEWORK_FILE_PRTT));
  CHECK(e.vertex_count == 4);
  CHECK(e.geometric_units == PRT_UNITS_GEOMETRIC);
  CHECK(e.radiance_units == PRT_UNITS_RADIANCE);
  CHECK(prt_test::read_file(dir.file("out/extra.txt")) == "extra\n");
  // result.stats: the geometric transport's (prt_transport_stats), whatever prt_bake filled.
  CHECK(res.stats.size == sizeof(prt_bake_stats));
  CHECK(e.stats_vertices == res.stats.vertices);

  // A failing callback fails the bake and replaces nothing: with the message of the call that
  // failed inside it, or one that names the callback.
  prt_test::write_file(dir.file("out/light.txt"), "old\n");
  e.name = "x/y";  // not a file name: prt_output_set_stage refuses, and its message is the bake's
  CHECK(prt_homework_bake(ctx.get(), &d, &res) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(res.stage == PRT_HOMEWORK_STAGE_WRITE);
  CHECK(res.files == 0);
  CHECK(std::string(prt_last_error(ctx.get())) == "name 'x/y' is not a file name (it has a '/')");
  CHECK(prt_test::read_file(dir.file("out/light.txt")) == "old\n");
  e.name = "extra.txt";
  e.fail_with = PRT_ERROR_IO;
  CHECK(prt_homework_bake(ctx.get(), &d, &res) == PRT_ERROR_IO);
  CHECK(std::string(prt_last_error(ctx.get())) == "prt_homework_bake_desc.outputs returned PRT_ERROR_IO");
  CHECK(prt_test::read_file(dir.file("out/light.txt")) == "old\n");
  CHECK(prt_test::read_file(dir.file("out/extra.txt")) == "extra\n");
}

TEST_CASE("prt_homework_bake: target_error, min_samples and error_map", "[homework][report]") {
  prt::Context ctx;
  prt_test::TempDir dir("hw-target");
  const std::string mesh = quad_obj(dir), out = dir.file("out");
  prt_homework_bake_result res = {sizeof res};
  prt_homework_bake_desc d = quad_desc(mesh, out);
  // Refused for unshadowed (named by its bit), without a target, or out of range.
  d.set = PRT_HOMEWORK_SET_TYPE | PRT_HOMEWORK_SET_TARGET_ERROR;
  d.type = PRT_TRANSPORT_UNSHADOWED;
  d.target_error = 0.01;
  CHECK(prt_homework_bake(ctx.get(), &d, &res) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(res.rejected == PRT_HOMEWORK_SET_TARGET_ERROR);
  CHECK_THAT(prt_last_error(ctx.get()), Catch::StartsWith("prt_homework_bake_desc.target_error does not apply to unshadowed"));
  d.set = PRT_HOMEWORK_SET_MIN_SAMPLES;
  d.min_samples = 8;
  CHECK(prt_homework_bake(ctx.get(), &d, &res) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(res.rejected == PRT_HOMEWORK_SET_MIN_SAMPLES);
  CHECK_THAT(prt_last_error(ctx.get()), Catch::StartsWith("prt_homework_bake_desc.min_samples applies with target_error only"));
  d.set = PRT_HOMEWORK_SET_TARGET_ERROR;
  for (double bad : {0.0, -1.0, std::nan(""), double(INFINITY)}) {
    d.target_error = bad;
    CHECK(prt_homework_bake(ctx.get(), &d, &res) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK_THAT(prt_last_error(ctx.get()), Catch::Contains("is not a finite number > 0"));
    CHECK(res.rejected == 0);
  }
  d.set = PRT_HOMEWORK_SET_TARGET_ERROR | PRT_HOMEWORK_SET_MIN_SAMPLES;
  d.target_error = 0.2;
  d.min_samples = 0;
  CHECK(prt_homework_bake(ctx.get(), &d, &res) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK_THAT(prt_last_error(ctx.get()), Catch::Contains("min_samples is 0"));
  d.set = 2048;
  CHECK(prt_homework_bake(ctx.get(), &d, &res) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK_THAT(prt_last_error(ctx.get()), Catch::Contains("has bits that are no PRT_HOMEWORK_SET_"));
  d.set = 0;
  d.error_map = 2;
  CHECK(prt_homework_bake(ctx.get(), &d, &res) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK_THAT(prt_last_error(ctx.get()), Catch::Contains("error_map 2 is not 0 or 1"));
  CHECK_FALSE(prt_test::file_exists(out + "/light.txt"));

  // error_map: the file has the radiance transport's errors; the result's stats are the bake's,
  // with the target passed through.
  d = quad_desc(mesh, out);
  d.error_map = 1;
  d.keep = 1;
  d.set |= PRT_HOMEWORK_SET_TARGET_ERROR | PRT_HOMEWORK_SET_MIN_SAMPLES;
  d.target_error = 0.3;
  d.min_samples = 8;
  REQUIRE(prt_homework_bake(ctx.get(), &d, &res) == PRT_OK);
  CHECK((res.files & PRT_HOMEWORK_FILE_ERROR_MAP) != 0);
  CHECK(res.stats.vertices == 4);
  CHECK(res.stats.target_error == 0.3);
  CHECK(res.stats.type == PRT_TRANSPORT_SHADOWED);
  prt::Transport rad(res.radiance), geo(res.transport);
  prt::Scene scene(ctx.get(), res.scene);
  REQUIRE(rad.has_std_error());
  const prt::Transport back = prt::Transport::read(ctx.get(), out + "/transport.prtt");
  REQUIRE(back.has_std_error());
  CHECK(std::memcmp(back.std_error().data(), rad.std_error().data(), rad.std_error().size() * 4) == 0);
  CHECK(geo.stats().estimated_error == res.stats.estimated_error);
}

TEST_CASE("prt.hpp: Transport::std_error, stats and write_error_map", "[homework][error_map]") {
  prt_test::TempDir dir("hpp-errmap");
  // A file with an error map, by hand (docs/formats.md): 2 vertices, order 0, one channel.
  std::string b("PRTT", 4);
  auto u32 = [&](uint32_t v) { b.append(reinterpret_cast<const char*>(&v), 4); };
  auto f32 = [&](float f) { b.append(reinterpret_cast<const char*>(&f), 4); };
  u32(2), u32(0), u32(1), u32(2), u32(0), u32(0), u32(PRT_TRANSPORT_SHADOWED);  // vertex_count: two u32
  f32(1), f32(1), f32(1), u32(1);
  f32(0.5f), f32(0.25f), f32(0.03f), f32(0.04f);
  prt_test::write_file(dir.file("m.prtt"), b);
  const prt::Transport t = prt::Transport::read(nullptr, dir.file("m.prtt"));
  REQUIRE(t.has_std_error());
  REQUIRE(t.std_error().size() == 2);
  CHECK(t.std_error()[0] == 0.03f);
  CHECK(t.std_error()[1] == 0.04f);
  const prt_bake_stats st = t.stats();
  CHECK(st.vertices == 2);
  CHECK(st.estimated_error == Approx(0.05 / std::sqrt(0.25 + 0.0625)).epsilon(1e-6));
  t.write_error_map(nullptr, dir.file("back.prtt"));
  CHECK(prt_test::read_file(dir.file("back.prtt")) == b);
  t.write(nullptr, dir.file("plain.prtt"));
  const prt::Transport p = prt::Transport::read(nullptr, dir.file("plain.prtt"));
  CHECK_FALSE(p.has_std_error());
  CHECK(p.std_error().empty());
  CHECK(p.stats().estimated_error == -1);
  CHECK_THROWS_AS(p.write_error_map(nullptr, dir.file("x.prtt")), prt::Error);
}

namespace {

// prt_homework_bake_desc.bake_texels as prt.distributed's: the atlas's points baked in two parts
// on the atlas's scene, joined and finished. `wrong`: a transport of another atlas.
struct AtlasHook {
  int calls = 0;
  bool wrong = false;
  static prt_status bake(void* user, prt_scene* scene, const prt_bake_desc* desc, const prt_texel_desc* texels,
                         prt_transport** out) {
    auto& self = *static_cast<AtlasHook*>(user);
    ++self.calls;
    prt_texel_desc td = *texels;
    if (self.wrong) td.width += 1;
    prt_texel_atlas* atlas = nullptr;
    prt_status s = prt_texel_atlas_create(scene, desc, &td, &atlas);
    if (s != PRT_OK) return s;
    prt_scene* aug = nullptr;
    size_t first = 0, points = 0;
    prt_texel_atlas_scene(atlas, &aug, &first, &points);
    prt_transport* parts[2] = {nullptr, nullptr};
    prt_transport* rows = nullptr;
    for (int i = 0; i < 2 && s == PRT_OK; ++i) {
      prt_bake_desc pd = *desc;
      pd.first_vertex = first + (i ? points / 3 : 0), pd.vertex_count = i ? points - points / 3 : points / 3;
      s = prt_bake(aug, &pd, &parts[i]);
    }
    if (s == PRT_OK) s = prt_transport_join(parts, 2, &rows);
    if (s == PRT_OK) s = prt_texel_atlas_finish(atlas, rows, out);
    for (prt_transport* t : parts) prt_transport_destroy(t);
    prt_transport_destroy(rows);
    prt_texel_atlas_destroy(atlas);
    return s;
  }
};

}  // namespace

TEST_CASE("prt_homework_bake: a bake_texels hook baking the atlas in parts writes prt_bake_texels's EXR",
          "[homework][texels]") {
  prt::Context ctx;
  prt_test::TempDir plain("hw-texels-plain"), hooked("hw-texels-hook");
  const std::string obj = prt_test::source_path("data/scenes/texels/texels.obj");
  prt_homework_bake_desc d = {sizeof d};
  d.mesh = obj.c_str();
  d.env = kCube.c_str();
  d.order = 2;
  d.set = PRT_HOMEWORK_SET_TYPE | PRT_HOMEWORK_SET_SAMPLES;
  d.type = PRT_TRANSPORT_SHADOWED;
  d.samples = 16;
  d.texel_width = 40, d.texel_height = 24;
  d.output_dir = plain.path.c_str();
  prt_homework_bake_result res = {sizeof res};
  REQUIRE(prt_homework_bake(ctx.get(), &d, &res) == PRT_OK);
  AtlasHook hook;
  prt_homework_bake_desc h = d;
  h.output_dir = hooked.path.c_str();
  h.bake_texels = AtlasHook::bake, h.bake_texels_user = &hook;
  prt_homework_bake_result hres = {sizeof hres};
  {
    const prt_status s = prt_homework_bake(ctx.get(), &h, &hres);
    INFO(prt_last_error(ctx.get()));
    REQUIRE(s == PRT_OK);
  }
  CHECK(hook.calls == 1);
  CHECK(hres.files == res.files);
  for (const char* name : {"light.txt", "transport_texels.exr"})
    CHECK(prt_test::read_file(plain.file(name)) == prt_test::read_file(hooked.file(name)));
  CHECK(hres.stats.texels_moved == res.stats.texels_moved);
  // A per-vertex bake leaves the hook unused.
  prt_homework_bake_desc v = h;
  v.texel_width = v.texel_height = 0;
  REQUIRE(prt_homework_bake(ctx.get(), &v, &hres) == PRT_OK);
  CHECK(hook.calls == 1);
  // A hook's transport of another atlas is refused, naming the hook.
  hook.wrong = true;
  CHECK(prt_homework_bake(ctx.get(), &h, &hres) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK_THAT(std::string(prt_last_error(ctx.get())),
             Catch::Contains("prt_homework_bake_desc.bake_texels returned a transport of 41 x 24 texels"));
}
