// The homework's job (prt_homework_job_*: the one option table every front end spells, the same
// bake and texts as prt_homework_bake), warning kinds (prt_context_warning_kind), and the public
// calls lib/homework is built on (prt_transport_create, prt_output_write).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "prt.hpp"
#include "prt_homework.h"
#include "support.hpp"

namespace {

const std::string kCornell = prt_test::data_path("meshes/cornell_box.obj");
const std::string kStudio = prt_test::source_path("data/env/studio.exr");

struct Job {
  prt_homework_job* job = nullptr;
  Job(prt_context* ctx, prt_homework_spelling s) { REQUIRE(prt_homework_job_create(ctx, s, &job) == PRT_OK); }
  ~Job() { prt_homework_job_destroy(job); }
  prt_status set(const char* name, const char* value) { return prt_homework_job_set(job, name, value); }
  std::string text(prt_homework_text which) const {
    size_t n = 0;
    REQUIRE(prt_homework_job_text(job, which, nullptr, 0, &n) == PRT_OK);
    std::string t(n + 1, '\0');
    REQUIRE(prt_homework_job_text(job, which, t.data(), t.size(), &n) == PRT_OK);
    t.resize(n);
    return t;
  }
};

}  // namespace

TEST_CASE("The homework's option table: every option named once, with its help", "[homework][job]") {
  const int n = prt_homework_option_count();
  REQUIRE(n >= 28);
  std::set<std::string> names;
  int positional = 0;
  for (int i = 0; i < n; ++i) {
    prt_homework_option_info info = {sizeof info};
    REQUIRE(prt_homework_option_get(i, &info) == PRT_OK);
    REQUIRE(info.name != nullptr);
    CHECK(names.insert(info.name).second);  // no name twice
    CHECK(std::strlen(info.help) > 10);
    CHECK(std::strchr(info.name, '-') == nullptr);  // keywords; the flags put '-' for '_'
    positional += info.positional;
  }
  CHECK(positional == 1);  // the scene
  for (const char* must : {"scene", "mesh", "env", "type", "bounces", "samples", "target_error", "order", "report",
                           "gltf", "texels", "error_map", "output", "transport_precision"})
    CHECK(names.count(must) == 1);
  prt_homework_option_info info = {sizeof info};
  CHECK(prt_homework_option_get(n, &info) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(prt_homework_option_get(-1, &info) == PRT_ERROR_INVALID_ARGUMENT);
}

TEST_CASE("A job's refusals name the option as its front end spells it", "[homework][job]") {
  prt::Context ctx;
  struct Case {
    prt_homework_spelling spelling;
    const char* name;
    const char* value;
    const char* message;
  } cases[] = {
      {PRT_HOMEWORK_SPELLING_FLAGS, "target_error", "0", "--target-error: '0' is not a number > 0"},
      {PRT_HOMEWORK_SPELLING_FLAGS, "target-error", "nan", "--target-error: 'nan' is not a number > 0"},
      {PRT_HOMEWORK_SPELLING_KEYWORDS, "target_error", "-1", "target_error: '-1' is not a number > 0"},
      {PRT_HOMEWORK_SPELLING_FIELDS, "order", "65", "prt_homework_bake_desc.order: 65 is neither 0..64 nor auto"},
      {PRT_HOMEWORK_SPELLING_FLAGS, "texels", "16", "--texels: '16' is not WxH with each side 1..16384"},
      {PRT_HOMEWORK_SPELLING_FLAGS, "type", "glossy", "--type: 'glossy' is not unshadowed, shadowed or interreflected"},
      {PRT_HOMEWORK_SPELLING_KEYWORDS, "albedo", "0.5,2", "albedo '0.5,2': expected R or R,G,B with each in [0, 1]"},
      {PRT_HOMEWORK_SPELLING_FLAGS, "samples", "0", "--samples: '0' is not an integer in 1..67108864"},
      {PRT_HOMEWORK_SPELLING_FLAGS, "mesh", nullptr, "--mesh needs a value (FILE)"},
  };
  for (const Case& c : cases) {
    INFO(c.name << " " << (c.value ? c.value : "(flag)"));
    Job j(ctx.get(), c.spelling);
    CHECK(j.set(c.name, c.value) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK_THAT(prt_last_error(ctx.get()), Catch::StartsWith(c.message));
    std::string name = c.name;
    for (char& ch : name)
      if (ch == '-') ch = '_';
    REQUIRE(prt_homework_job_rejected(j.job) != nullptr);
    CHECK(std::string(prt_homework_job_rejected(j.job)) == name);
  }
  Job j(ctx.get(), PRT_HOMEWORK_SPELLING_FLAGS);
  CHECK(j.set("no_such_option", "1") == PRT_ERROR_INVALID_ARGUMENT);
  CHECK_THAT(prt_last_error(ctx.get()), Catch::Contains("'no_such_option'"));
  CHECK(prt_homework_job_rejected(j.job) == nullptr);
  CHECK(j.set("samples", "16") == PRT_OK);
  CHECK(prt_homework_job_rejected(j.job) == nullptr);
}

TEST_CASE("A setting the bake would not use is refused by its name, before any work", "[homework][job]") {
  prt::Context ctx;
  prt_test::TempDir dir("job-refuse");
  const std::string out = dir.file("out");
  struct Case {
    prt_homework_spelling spelling;
    std::vector<std::pair<const char*, const char*>> set;
    const char* rejected;
    const char* message;
  } cases[] = {
      {PRT_HOMEWORK_SPELLING_FLAGS, {{"bounces", "2"}}, "bounces",
       "--bounces applies to --type interreflected only (this bake is shadowed)"},
      {PRT_HOMEWORK_SPELLING_KEYWORDS, {{"bounces", "2"}}, "bounces",
       "bounces applies to type='interreflected' only (this bake is shadowed)"},
      {PRT_HOMEWORK_SPELLING_FLAGS, {{"type", "unshadowed"}, {"seed", "3"}}, "seed",
       "--seed does not apply to unshadowed transport (its closed form casts no rays)"},
      {PRT_HOMEWORK_SPELLING_FLAGS, {{"min_samples", "8"}}, "min_samples",
       "--min-samples applies with --target-error only"},
      {PRT_HOMEWORK_SPELLING_FLAGS, {{"uv", "1"}}, "uv", "--uv applies with --texels only"},
      {PRT_HOMEWORK_SPELLING_FLAGS, {{"order", "auto"}}, "order", "--order auto needs --target-error E"},
      {PRT_HOMEWORK_SPELLING_FLAGS, {{"texels", "8x8"}, {"error_map", nullptr}}, "error_map",
       "--error-map: transport_texels.exr holds no error map"},
  };
  for (const Case& c : cases) {
    INFO(c.message);
    Job j(ctx.get(), c.spelling);
    REQUIRE(j.set("mesh", kCornell.c_str()) == PRT_OK);
    REQUIRE(j.set("env", kStudio.c_str()) == PRT_OK);
    REQUIRE(j.set("output", out.c_str()) == PRT_OK);
    for (const auto& [name, value] : c.set) REQUIRE(j.set(name, value) == PRT_OK);
    prt_homework_bake_result r = {sizeof r};
    CHECK(prt_homework_job_run(j.job, &r) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK_THAT(prt_last_error(ctx.get()), Catch::StartsWith(c.message));
    CHECK(r.stage == PRT_HOMEWORK_STAGE_SETTINGS);
    REQUIRE(prt_homework_job_rejected(j.job) != nullptr);
    CHECK(std::string(prt_homework_job_rejected(j.job)) == c.rejected);
    CHECK_FALSE(prt_test::file_exists(out));  // before any work: not even the folder
  }
}

TEST_CASE("A job and prt_homework_bake of the same settings write the same bytes", "[homework][job]") {
  prt::Context ctx;
  prt_test::TempDir dir("job-same");
  const std::string a = dir.file("job"), b = dir.file("desc");
  const std::string report_path = a + "/report.json";
  Job j(ctx.get(), PRT_HOMEWORK_SPELLING_FLAGS);
  for (const auto& [name, value] : std::vector<std::pair<const char*, const char*>>{
           {"mesh", kCornell.c_str()}, {"env", kStudio.c_str()}, {"samples", "64"}, {"seed", "7"},
           {"albedo", "0.5"}, {"output", a.c_str()}, {"report", report_path.c_str()}})
    REQUIRE(j.set(name, value) == PRT_OK);
  prt_homework_bake_result r = {sizeof r};
  REQUIRE(prt_homework_job_run(j.job, &r) == PRT_OK);
  CHECK(r.stage == PRT_HOMEWORK_STAGE_DONE);
  CHECK(prt_homework_job_run(j.job, nullptr) == PRT_ERROR_INVALID_ARGUMENT);  // a job runs once

  prt_homework_bake_desc d = {sizeof d};
  d.mesh = kCornell.c_str();
  d.env = kStudio.c_str();
  d.order = 2;
  d.set = PRT_HOMEWORK_SET_SAMPLES | PRT_HOMEWORK_SET_SEED | PRT_HOMEWORK_SET_ALBEDO;
  d.samples = 64;
  d.seed = 7;
  d.albedo[0] = d.albedo[1] = d.albedo[2] = 0.5f;
  d.output_dir = b.c_str();
  REQUIRE(prt_homework_bake(ctx.get(), &d, nullptr) == PRT_OK);
  for (const char* f : {"light.txt", "transport.txt", "transport.prtt"})
    CHECK(prt_test::read_file(a + "/" + f) == prt_test::read_file(b + "/" + f));

  // The texts every front end prints.
  const std::string summary = j.text(PRT_HOMEWORK_TEXT_SUMMARY);
  CHECK_THAT(summary, Catch::StartsWith("prt: shadowed order 2: estimated error "));
  CHECK_THAT(summary, Catch::Contains(", samples 64, bake "));
  CHECK(j.text(PRT_HOMEWORK_TEXT_WRITTEN) == "prt: wrote " + a + "/light.txt, " + a + "/transport.txt, " + a +
                                                 "/transport.prtt, " + a + "/report.json");
  const std::string report = prt_test::read_file(a + "/report.json");
  CHECK_THAT(report, Catch::Contains("\"samples\": 64,"));
  CHECK_THAT(report, Catch::Contains("\"seed\": 7,"));
  const double* rgb = nullptr;
  int order = -1;
  REQUIRE(prt_homework_job_light(j.job, &rgb, &order) == PRT_OK);
  CHECK(order == 2);
  CHECK(std::isfinite(rgb[0]));
}

TEST_CASE("Warnings carry their kind", "[warning][api]") {
  prt::Context ctx;
  // A lat-long that is not 2:1 (IMAGE), and a light that rings (RINGING).
  std::vector<float> px(8 * 8 * 3, 0.0f);
  px[3 * (3 * 8 + 3)] = px[3 * (3 * 8 + 3) + 1] = px[3 * (3 * 8 + 3) + 2] = 1000.0f;  // one bright pixel
  prt_image img = {px.data(), 8, 8, 3, 0};
  prt_project_desc d = {sizeof d};
  d.order = 4;
  std::vector<double> out(3 * 25);
  REQUIRE(prt_env_project_latlong(ctx.get(), &img, &d, out.data()) == PRT_OK);
  const std::vector<std::string> w = ctx.warnings();
  const std::vector<prt_warning_kind> k = ctx.warning_kinds();
  REQUIRE(w.size() == k.size());
  std::set<int> kinds(k.begin(), k.end());
  CHECK(kinds.count(PRT_WARNING_IMAGE) == 1);
  CHECK(kinds.count(PRT_WARNING_RINGING) == 1);
  for (size_t i = 0; i < w.size(); ++i)
    if (k[i] == PRT_WARNING_RINGING) CHECK(w[i].rfind("ringing: ", 0) == 0);
  prt_warning_kind kind;
  CHECK(prt_context_warning_kind(ctx.get(), w.size(), &kind) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(prt_context_warning_kind(nullptr, 0, &kind) == PRT_ERROR_INVALID_ARGUMENT);
}

TEST_CASE("prt_transport_create keeps the caller's values, checked", "[api]") {
  std::vector<float> v(5 * 3 * 9);
  for (size_t i = 0; i < v.size(); ++i) v[i] = float(std::sin(double(i)));
  prt_transport_data d = {sizeof d};
  d.order = 2, d.channels = 3, d.units = PRT_UNITS_RADIANCE, d.vertex_count = 5, d.data = v.data();
  prt_transport* t = nullptr;
  REQUIRE(prt_transport_create(&d, &t) == PRT_OK);
  prt_transport_info info = {sizeof info};
  REQUIRE(prt_transport_get(t, &info) == PRT_OK);
  CHECK(info.order == 2);
  CHECK(info.channels == 3);
  CHECK(info.vertex_count == 5);
  CHECK(std::memcmp(info.data, v.data(), v.size() * sizeof(float)) == 0);
  CHECK(info.std_error == nullptr);
  prt_bake_stats st = {sizeof st};
  REQUIRE(prt_transport_stats(t, &st) == PRT_OK);
  CHECK(st.estimated_error == -1.0);  // not known
  prt_transport_destroy(t);

  v[17] = std::numeric_limits<float>::quiet_NaN();
  CHECK(prt_transport_create(&d, &t) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK_THAT(prt_last_error(nullptr), Catch::Contains("vertex 0 value 17 is not finite"));
  CHECK(t == nullptr);
  d.channels = 2;
  CHECK(prt_transport_create(&d, &t) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK_THAT(prt_last_error(nullptr), Catch::Contains("channels 2 is not 1 or 3"));
}

TEST_CASE("prt_output_write streams a file by the output rule", "[api][outputs]") {
  prt::Context ctx;
  prt_test::TempDir dir("output-write");
  const std::string path = dir.file("a.txt");
  prt_test::write_file(path, "old\n");
  struct Text {
    std::vector<std::string> pieces;
    prt_status end = PRT_OK;
  };
  auto produce = [](void* user, prt_output_stream* s) -> prt_status {
    auto* t = static_cast<Text*>(user);
    for (const std::string& p : t->pieces) {
      const prt_status st = prt_output_stream_write(s, p.data(), p.size());
      if (st != PRT_OK) return st;
    }
    return t->end;
  };
  Text t{{"new ", "text", "\n"}};
  REQUIRE(prt_output_write(ctx.get(), path.c_str(), produce, &t) == PRT_OK);
  CHECK(prt_test::read_file(path) == "new text\n");
  // A producer that fails leaves the old file as it was, and says it returned a failure.
  Text bad{{"partial"}, PRT_ERROR_CANCELLED};
  CHECK(prt_output_write(ctx.get(), path.c_str(), produce, &bad) == PRT_ERROR_CANCELLED);
  CHECK_THAT(prt_last_error(ctx.get()), Catch::Contains("the producer returned PRT_ERROR_CANCELLED"));
  CHECK(prt_test::read_file(path) == "new text\n");
  // A stream write that fails (a full device) is the stream's error, naming the path.
  Text big{{std::string(size_t(3) << 20, 'x')}};
  CHECK(prt_output_write(ctx.get(), "/dev/full", produce, &big) == PRT_ERROR_IO);
  CHECK_THAT(prt_last_error(ctx.get()), Catch::Contains("/dev/full"));
}
