// The malformed-input corpus (tests/data/malformed/, MANIFEST.tsv): every file goes through the
// public C API call that loads it and must fail with its status and a message that names the
// file and says what is wrong. Nothing may crash, hang or succeed.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "prt.h"
#include "prt_homework.h"
#include "support.hpp"

namespace fs = std::filesystem;

namespace {

struct Row {
  std::string file, call, status, message;
};

std::vector<Row> manifest() {
  std::ifstream in(prt_test::data_path("malformed/MANIFEST.tsv"));
  REQUIRE(in);
  std::vector<Row> rows;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {  // "file call status message"
      header = false;
      continue;
    }
    std::vector<std::string> f;
    size_t a = 0;
    for (;;) {
      const size_t tab = line.find('\t', a);
      f.push_back(line.substr(a, tab == std::string::npos ? std::string::npos : tab - a));
      if (tab == std::string::npos) break;
      a = tab + 1;
    }
    INFO(line);
    REQUIRE(f.size() == 4);
    rows.push_back({f[0], f[1], f[2], f[3]});
  }
  return rows;
}

// Loads `path` with `call`; returns the status and sets *message to the error text.
prt_status load(prt_context* ctx, const std::string& call, const std::string& path,
                std::string* message) {
  prt_status s = PRT_ERROR_INTERNAL;
  if (call == "prt_env_project_file") {
    std::vector<double> out(3 * 9, -1.0);
    prt_project_desc d = {sizeof d};
    d.order = 2;
    s = prt_env_project_file(ctx, path.c_str(), &d, out.data());
    *message = prt_last_error(ctx);
  } else if (call == "prt_scene_load_mesh") {
    prt_scene* scene = nullptr;
    REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
    uint32_t first = 12345;
    s = prt_scene_load_mesh(scene, path.c_str(), &first);
    *message = prt_last_error(ctx);
    if (s != PRT_OK) CHECK(first == 12345);  // untouched on failure
    size_t n = 99;
    REQUIRE(prt_scene_vertex_count(scene, &n) == PRT_OK);
    if (s != PRT_OK) CHECK(n == 0);  // nothing half-added
    prt_scene_destroy(scene);
  } else if (call == "prt_homework_scene_read") {
    prt_homework_scene h = {sizeof h};
    s = prt_homework_scene_read(ctx, path.c_str(), &h);
    *message = prt_last_error(ctx);
  } else if (call == "prt_light_read") {
    std::vector<double> rgb(3 * (PRT_MAX_ORDER + 1) * (PRT_MAX_ORDER + 1));
    int order = -7;
    s = prt_light_read(ctx, path.c_str(), rgb.data(), rgb.size(), &order);
    *message = prt_last_error(ctx);
  } else if (call == "prt_transport_read") {
    prt_transport* t = reinterpret_cast<prt_transport*>(&s);  // must be reset to NULL
    s = prt_transport_read(ctx, path.c_str(), &t);
    *message = prt_last_error(ctx);
    if (s != PRT_OK) CHECK(t == nullptr);
    prt_transport_destroy(s == PRT_OK ? t : nullptr);
  } else {
    FAIL("unknown call in MANIFEST.tsv: " << call);
  }
  return s;
}

}  // namespace

TEST_CASE("malformed corpus: the manifest lists every file, and there are at least 30", "[malformed]") {
  const std::vector<Row> rows = manifest();
  CHECK(rows.size() >= 30);
  std::set<std::string> listed;
  for (const Row& r : rows) {
    INFO(r.file);
    CHECK(listed.insert(r.file).second);  // no duplicates
    CHECK(fs::exists(prt_test::data_path("malformed/" + r.file)));
  }
  size_t bytes = 0;
  for (const auto& e : fs::directory_iterator(prt_test::data_path("malformed"))) {
    const std::string name = e.path().filename().string();
    if (name == "MANIFEST.tsv") continue;
    INFO(name << " is in tests/data/malformed/ but not in MANIFEST.tsv");
    CHECK(listed.count(name) == 1);
  }
  for (const auto& e : fs::recursive_directory_iterator(prt_test::data_path("malformed")))
    if (e.is_regular_file() && e.path().filename() != "MANIFEST.tsv") {
      INFO(e.path().string());
      CHECK(e.file_size() <= 8192);  // a corpus of tiny files
      bytes += e.file_size();
    }
  CHECK(bytes < 128 * 1024);
}

TEST_CASE("malformed corpus: each input fails with its status and a message naming it", "[malformed]") {
  prt_test::Context ctx;
  const std::vector<Row> rows = manifest();
  for (const Row& r : rows) {
    const std::string path = prt_test::data_path("malformed/" + r.file);
    std::string message;
    const prt_status s = load(ctx, r.call, path, &message);
    INFO(r.file << " via " << r.call << ": " << prt_status_string(s) << " \"" << message << "\"");
    CHECK(std::string(prt_status_string(s)) == r.status);
    CHECK(s != PRT_OK);
    CHECK(s != PRT_ERROR_INTERNAL);
    CHECK_THAT(message, Catch::Contains(r.message));
    // The message names the input: its file name, or for a cube map the face's file or folder.
    const std::string base = fs::path(r.file).filename().string();
    CHECK_THAT(message, Catch::Contains(base));
  }
}

TEST_CASE("malformed corpus: a failed load leaves the context usable", "[malformed]") {
  prt_test::Context ctx;
  std::string message;
  REQUIRE(load(ctx, "prt_transport_read", prt_test::data_path("malformed/prtt_nan.prtt"), &message) ==
          PRT_ERROR_BAD_INPUT);
  CHECK_FALSE(std::string(prt_last_error(ctx)).empty());
  // The next successful call clears the message; a good mesh still loads in a fresh scene.
  double y[4];
  REQUIRE(prt_sh_eval(1, 0, 0, 1, y) == PRT_OK);
  prt_scene* scene = nullptr;
  REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
  CHECK(std::string(prt_last_error(ctx)).empty());
  CHECK(prt_scene_load_mesh(scene, prt_test::data_path("malformed/ply_garbage_header.ply").c_str(), nullptr) ==
        PRT_ERROR_BAD_INPUT);
  CHECK(prt_scene_load_mesh(scene, prt_test::data_path("meshes/cornell_box.obj").c_str(), nullptr) == PRT_OK);
  CHECK(std::string(prt_last_error(ctx)).empty());
  prt_scene_destroy(scene);
}
