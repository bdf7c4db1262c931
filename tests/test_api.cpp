// The C API's context, device and status surface.
#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <string>
#include <vector>

#include "context/context.hpp"
#include "prt.h"
#include "support.hpp"
#include "trace/embree.hpp"

TEST_CASE("status names are stable and static", "[api]") {
  CHECK(std::string(prt_status_string(PRT_OK)) == "PRT_OK");
  CHECK(std::string(prt_status_string(PRT_ERROR_KERNEL_BUILD)) == "PRT_ERROR_KERNEL_BUILD");
  CHECK(std::string(prt_status_string(PRT_ERROR_INTERNAL)) == "PRT_ERROR_INTERNAL");
  CHECK(std::string(prt_status_string(prt_status(999))) == "PRT_UNKNOWN_STATUS");
  CHECK(PRT_ERROR_OVERFLOW == 10);  // values are part of the ABI
  CHECK(std::string(prt_version()) == "0.3.0");
  CHECK(PRT_VERSION_NUMBER == 300);
}

TEST_CASE("the default context runs on PoCL's CPU device", "[api][opencl]") {
  prt_test::Context ctx;
  prt_device_info info = {sizeof info};
  REQUIRE(prt_context_device(ctx, &info) == PRT_OK);
  CHECK(info.is_cpu == 1);
  CHECK_THAT(std::string(info.platform_name), Catch::Contains("Portable Computing Language"));
  int n = 0;
  REQUIRE(prt_device_count(&n) == PRT_OK);
  CHECK(n >= 1);
  prt_device_info first = {sizeof first};
  REQUIRE(prt_device_get(0, &first) == PRT_OK);
  CHECK(prt_device_get(n, &first) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(prt_device_get(-1, &first) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(prt_device_count(nullptr) == PRT_ERROR_INVALID_ARGUMENT);
}

TEST_CASE("device selection by descriptor and by PRT_DEVICE", "[api][opencl]") {
  prt_context* ctx = nullptr;
  for (const char* spec : {"cpu", "0:0", "portable", "POCL"}) {
    prt_context_desc d = {sizeof d};
    d.device = spec;
    INFO(spec << ": " << prt_last_error(nullptr));
    // "POCL" is not a substring of "Portable Computing Language / pthread-..." : must fail.
    const prt_status s = prt_context_create(&d, &ctx);
    if (std::string(spec) == "POCL") {
      CHECK(s == PRT_ERROR_DEVICE);
      CHECK(ctx == nullptr);
      CHECK_THAT(std::string(prt_last_error(nullptr)), Catch::Contains("'POCL'") && Catch::Contains("prt info"));
    } else {
      CHECK(s == PRT_OK);
      prt_context_destroy(ctx);
    }
  }
  prt_context_desc d = {sizeof d};
  d.device = "7:3";
  CHECK(prt_context_create(&d, &ctx) == PRT_ERROR_DEVICE);
  CHECK_THAT(std::string(prt_last_error(nullptr)), Catch::Contains("7:3"));

  setenv("PRT_DEVICE", "gpu-that-is-not-there", 1);
  CHECK(prt_context_create(nullptr, &ctx) == PRT_ERROR_DEVICE);
  CHECK_THAT(std::string(prt_last_error(nullptr)), Catch::Contains("PRT_DEVICE"));
  d.device = "cpu";  // the descriptor wins over the environment
  CHECK(prt_context_create(&d, &ctx) == PRT_OK);
  prt_context_destroy(ctx);
  unsetenv("PRT_DEVICE");
}

TEST_CASE("context creation validates its arguments", "[api][errors]") {
  prt_context* ctx = nullptr;
  CHECK(prt_context_create(nullptr, nullptr) == PRT_ERROR_INVALID_ARGUMENT);
  prt_context_desc d = {sizeof d};
  d.size = 1;
  CHECK(prt_context_create(&d, &ctx) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK_THAT(std::string(prt_last_error(nullptr)), Catch::Contains("prt_context_desc.size"));
  d = {sizeof d};
  d.threads = -2;
  CHECK(prt_context_create(&d, &ctx) == PRT_ERROR_INVALID_ARGUMENT);
  prt_context_destroy(nullptr);  // a no-op
  prt_device_info info = {sizeof info};
  CHECK(prt_context_device(nullptr, &info) == PRT_ERROR_INVALID_ARGUMENT);
}

namespace {
std::vector<std::string> scene_warnings(const prt_scene* s) {
  size_t n = 0;
  REQUIRE(prt_scene_warning_count(s, &n) == PRT_OK);
  std::vector<std::string> out;
  for (size_t i = 0; i < n; ++i) {
    const char* w = nullptr;
    REQUIRE(prt_scene_warning(s, i, &w) == PRT_OK);
    REQUIRE(w != nullptr);
    out.emplace_back(w);
  }
  return out;
}
}  // namespace

TEST_CASE("scene warnings: what loading dropped or repaired, named by mesh, in order", "[api][scene]") {
  prt_test::Context ctx;
  prt_scene* s = nullptr;
  REQUIRE(prt_scene_create(ctx, &s) == PRT_OK);
  CHECK(scene_warnings(s).empty());

  // Mary's OBJ names a material library the homework does not ship, and has two zero-area
  // triangles.
  const std::string mary = prt_test::data_path("games202/mary.obj");
  REQUIRE(prt_scene_load_mesh(s, mary.c_str(), nullptr) == PRT_OK);
  REQUIRE(scene_warnings(s) ==
          std::vector<std::string>{mary + ": mtllib Marry.mtl not found: no albedo",
                                   mary + ": 2 degenerate triangles (zero area or a repeated index) are not traced"});

  // A failed load adds nothing.
  prt_test::TempDir dir("warn");
  prt_test::write_file(dir.file("bad.obj"), "v 0 0 0\nf 1 2 3\n");
  CHECK(prt_scene_load_mesh(s, dir.file("bad.obj").c_str(), nullptr) == PRT_ERROR_BAD_INPUT);
  CHECK(scene_warnings(s).size() == 2);

  // One good and one degenerate triangle (a repeated index) from memory; an OBJ with a vertex
  // on no face.
  const float pos[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  const uint32_t idx[6] = {0, 1, 2, 1, 1, 3};
  prt_mesh_desc m = {sizeof m};
  m.positions = pos;
  m.vertex_count = 4;
  m.indices = idx;
  m.triangle_count = 2;
  REQUIRE(prt_scene_add_mesh(s, &m, nullptr) == PRT_OK);
  prt_test::write_file(dir.file("extra.obj"), "v 0 0 1\nv 1 0 1\nv 0 1 1\nv 5 5 5\nf 1 2 3\n");
  REQUIRE(prt_scene_load_mesh(s, dir.file("extra.obj").c_str(), nullptr) == PRT_OK);
  const auto w = scene_warnings(s);
  REQUIRE(w.size() == 4);
  CHECK(w[2] == "prt_mesh_desc: 1 degenerate triangles (zero area or a repeated index) are not traced");
  CHECK(w[3] == dir.file("extra.obj") + ": 1 vertices on no face are kept in place, not traced");
  size_t count = 0;
  REQUIRE(prt_scene_warning_count(s, &count) == PRT_OK);
  const char* msg = "unchanged";
  CHECK(prt_scene_warning(s, count, &msg) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(msg == nullptr);
  CHECK(std::string(prt_last_error(ctx)) == "warning index 4 is out of range (the scene has 4)");
  prt_scene_destroy(s);
}

TEST_CASE("one degenerate-triangle rule for files and prt_mesh_desc: a tiny area is not traced",
          "[api][scene][mesh]") {
  // Bounding box (0..1, 0..1, 0): d^2 = 2, so the threshold is area <= 2e-12. Triangle 1 has
  // area 5e-13: not zero, but under the threshold, so neither path traces it.
  const float pos[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0.5f, 1e-12f, 0};
  const uint32_t idx[6] = {0, 1, 2, 0, 1, 3};
  prt_test::TempDir dir("degenerate-rule");
  prt_test::write_file(dir.file("tiny.obj"),
                       "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0.5 1e-12 0\nf 1 2 3\nf 1 2 4\n");
  prt_test::Context ctx;
  prt_scene* from_file = nullptr;
  prt_scene* from_desc = nullptr;
  REQUIRE(prt_scene_create(ctx, &from_file) == PRT_OK);
  REQUIRE(prt_scene_create(ctx, &from_desc) == PRT_OK);
  REQUIRE(prt_scene_load_mesh(from_file, dir.file("tiny.obj").c_str(), nullptr) == PRT_OK);
  prt_mesh_desc m = {sizeof m};
  m.positions = pos;
  m.vertex_count = 4;
  m.indices = idx;
  m.triangle_count = 2;
  REQUIRE(prt_scene_add_mesh(from_desc, &m, nullptr) == PRT_OK);
  for (const prt_scene* s : {from_file, from_desc}) {
    prt_scene_data d = {sizeof d};
    REQUIRE(prt_scene_get_data(s, &d) == PRT_OK);
    CHECK(d.corner_triangle_count == 2);
    REQUIRE(d.triangle_count == 1);
    CHECK(std::vector<uint32_t>(d.triangles, d.triangles + 3) == std::vector<uint32_t>{0, 1, 2});
  }
  CHECK(scene_warnings(from_file) ==
        std::vector<std::string>{dir.file("tiny.obj") +
                                 ": 1 degenerate triangles (zero area or a repeated index) are not traced"});
  CHECK(scene_warnings(from_desc) ==
        std::vector<std::string>{
            "prt_mesh_desc: 1 degenerate triangles (zero area or a repeated index) are not traced"});
  prt_scene_destroy(from_file);
  prt_scene_destroy(from_desc);
}

namespace {

// Embree's memory monitor on a context's device: the net bytes Embree holds (its buffers, BVH
// nodes), and refusal of any one allocation of at least `refuse_from` bytes while armed (Embree
// then fails the call with RTC_ERROR_OUT_OF_MEMORY).
struct EmbreeMemory {
  std::atomic<long long> net{0};
  std::atomic<bool> armed{false};
  long long refuse_from = 4096;
  static bool monitor(void* user, ssize_t bytes, bool /*post*/) {
    auto* m = static_cast<EmbreeMemory*>(user);
    if (bytes > 0 && m->armed && bytes >= m->refuse_from) return false;
    m->net += bytes;
    return true;
  }
};

}  // namespace

TEST_CASE("a commit after a failed commit releases the first Embree scene", "[api][scene]") {
  prt_test::Context ctx;
  // Embree's memory monitor counts the bytes Embree holds (it refuses nothing here); the first
  // commit fails after mesh 0's geometry is in its Embree scene (trace's test hook).
  EmbreeMemory mem;
  rtcSetDeviceMemoryMonitorFunction(prt::trace::embree_device(*ctx.ctx->tracer), &EmbreeMemory::monitor, &mem);
  const float tri[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const uint32_t tri_idx[3] = {0, 1, 2};
  std::vector<float> big(3 * 2000);
  for (size_t v = 0; v < 2000; ++v) {
    big[3 * v] = float(v % 2);
    big[3 * v + 1] = float(v / 2);
    big[3 * v + 2] = 1.0f;
  }
  std::vector<uint32_t> big_idx;
  for (uint32_t v = 0; v + 2 < 2000; v += 2)
    big_idx.insert(big_idx.end(), {v, v + 1, v + 2, v + 1, v + 3, v + 2});
  prt_scene* s = nullptr;
  REQUIRE(prt_scene_create(ctx, &s) == PRT_OK);
  prt_mesh_desc m = {sizeof m};
  m.positions = tri;
  m.vertex_count = 3;
  m.indices = tri_idx;
  m.triangle_count = 1;
  REQUIRE(prt_scene_add_mesh(s, &m, nullptr) == PRT_OK);
  m.positions = big.data();
  m.vertex_count = 2000;
  m.indices = big_idx.data();
  m.triangle_count = big_idx.size() / 3;
  REQUIRE(prt_scene_add_mesh(s, &m, nullptr) == PRT_OK);

  prt::trace::fail_next_build_for_tests(true);
  CHECK(prt_scene_commit(s) == PRT_ERROR_EMBREE);
  CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains("test hook"));
  CHECK(mem.net == 0);  // the failed build's Embree scene, with mesh 0's buffers, is released
  REQUIRE(prt_scene_commit(s) == PRT_OK);
  CHECK(mem.net > 0);  // the committed scene's buffers and BVH
  prt_scene_destroy(s);
  // Everything Embree allocated for either commit is freed with the scene (LeakSanitizer checks
  // the objects the monitor does not count).
  CHECK(mem.net == 0);
  rtcSetDeviceMemoryMonitorFunction(prt::trace::embree_device(*ctx.ctx->tracer), nullptr, nullptr);
}
