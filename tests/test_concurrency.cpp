// Threads (docs/threads.md): N contexts on N threads projecting and baking the same inputs give
// the same bytes as one thread doing it alone; one context handed from thread to thread (one
// at a time) does too; per-thread error messages stay on their thread.
#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "prt.h"
#include "support.hpp"

namespace {

constexpr int kThreads = 4;

struct Result {
  std::string error;                      // the first failure, empty when all went well
  std::vector<double> latlong, cube;      // projections
  std::vector<float> shadowed, inter, radiance, reread;  // bakes
  std::string light;                      // prt_light_format of the lat-long projection
};

bool same_bytes(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}
bool same_bytes(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

std::vector<float> data_of(const prt_transport* t) {
  prt_transport_info info = {sizeof info};
  if (prt_transport_get(t, &info) != PRT_OK) return {};
  const size_t n = info.vertex_count * size_t(info.channels) * size_t(prt_sh_count(info.order));
  return std::vector<float>(info.data, info.data + n);
}

// Everything one worker does with its context; `tag` makes its file names unique.
void work(prt_context* ctx, const std::string& folder, int tag, Result& r) {
  auto fail = [&](const char* what) {
    if (r.error.empty()) r.error = std::string(what) + ": " + prt_last_error(ctx);
  };
  prt_project_desc pd = {sizeof pd};
  pd.order = 4;
  r.latlong.assign(3 * 25, 0.0);
  if (prt_env_project_file(ctx, prt_test::data_path("env/forest_posx.hdr").c_str(), &pd, r.latlong.data()) != PRT_OK)
    return fail("prt_env_project_file");
  size_t len = 0;
  r.light.resize(4096);
  if (prt_light_format(r.latlong.data(), 4, &r.light[0], r.light.size(), &len) != PRT_OK) return fail("light");
  r.light.resize(len);

  std::vector<float> face(16 * 16 * 3 + 18);  // each face starts 3 floats further in
  for (size_t i = 0; i < face.size(); ++i) face[i] = float((i * 37) % 101) / 50.0f;
  prt_image faces[6];
  for (int f = 0; f < 6; ++f) faces[f] = {face.data() + 3 * f, 16, 15, 3, 16 * 3 * sizeof(float)};
  pd.order = 8;
  r.cube.assign(3 * 81, 0.0);
  if (prt_env_project_cube(ctx, faces, &pd, r.cube.data()) == PRT_OK) return fail("cube accepted 16x15 faces");
  for (int f = 0; f < 6; ++f) faces[f].height = 16;
  if (prt_env_project_cube(ctx, faces, &pd, r.cube.data()) != PRT_OK) return fail("prt_env_project_cube");

  prt_scene* scene = nullptr;
  if (prt_scene_create(ctx, &scene) != PRT_OK) return fail("prt_scene_create");
  struct Guard {
    prt_scene* s;
    ~Guard() { prt_scene_destroy(s); }
  } guard{scene};
  if (prt_scene_load_mesh(scene, prt_test::data_path("meshes/cornell_box.obj").c_str(), nullptr) != PRT_OK)
    return fail("prt_scene_load_mesh");
  if (prt_scene_commit(scene) != PRT_OK) return fail("prt_scene_commit");
  prt_bake_desc bd = {sizeof bd};
  bd.order = 3;
  bd.samples = 128;
  bd.seed = 7;
  bd.type = PRT_TRANSPORT_SHADOWED;
  bd.units = PRT_UNITS_GEOMETRIC;
  prt_transport* t = nullptr;
  if (prt_bake(scene, &bd, &t) != PRT_OK) return fail("prt_bake shadowed");
  r.shadowed = data_of(t);
  prt_transport* rad = nullptr;
  if (prt_transport_apply_albedo(t, scene, nullptr, &rad) != PRT_OK) return fail("apply_albedo");
  r.radiance = data_of(rad);
  const std::string file = folder + "/t" + std::to_string(tag) + ".prtt";
  if (prt_transport_write(ctx, rad, file.c_str()) != PRT_OK) return fail("prt_transport_write");
  prt_transport_destroy(rad);
  prt_transport_destroy(t);
  if (prt_transport_read(ctx, file.c_str(), &t) != PRT_OK) return fail("prt_transport_read");
  r.reread = data_of(t);
  prt_transport_destroy(t);
  bd.type = PRT_TRANSPORT_INTERREFLECTED;
  bd.bounces = 2;
  bd.samples = 64;
  bd.units = PRT_UNITS_RADIANCE;
  if (prt_bake(scene, &bd, &t) != PRT_OK) return fail("prt_bake interreflected");
  r.inter = data_of(t);
  prt_transport_destroy(t);
}

void check_same(const Result& ref, const Result& got) {
  CHECK(got.error.empty());
  CHECK(same_bytes(got.latlong, ref.latlong));
  CHECK(same_bytes(got.cube, ref.cube));
  CHECK(same_bytes(got.shadowed, ref.shadowed));
  CHECK(same_bytes(got.radiance, ref.radiance));
  CHECK(same_bytes(got.reread, ref.reread));
  CHECK(same_bytes(got.inter, ref.inter));
  CHECK(got.light == ref.light);
}

}  // namespace

TEST_CASE("concurrency: N contexts on N threads give the single-threaded bytes", "[concurrency]") {
  prt_test::TempDir dir("concurrency");
  Result ref;
  {
    prt_test::Context ctx;
    work(ctx, dir.path, 100, ref);
  }
  INFO(ref.error);
  REQUIRE(ref.error.empty());
  REQUIRE(ref.shadowed.size() > 0);
  REQUIRE(ref.inter.size() > 0);

  std::vector<Result> got(kThreads);
  std::vector<std::thread> pool;
  for (int i = 0; i < kThreads; ++i)
    pool.emplace_back([&, i] {
      prt_context* ctx = nullptr;
      prt_context_desc cd = {sizeof cd};
      if (prt_context_create(&cd, &ctx) != PRT_OK) {
        got[size_t(i)].error = std::string("prt_context_create: ") + prt_last_error(nullptr);
        return;
      }
      work(ctx, dir.path, i, got[size_t(i)]);
      prt_context_destroy(ctx);
    });
  for (auto& th : pool) th.join();
  for (int i = 0; i < kThreads; ++i) {
    INFO("thread " << i << ": " << got[size_t(i)].error);
    check_same(ref, got[size_t(i)]);
  }
}

TEST_CASE("concurrency: one context used by several threads in turn", "[concurrency]") {
  prt_test::TempDir dir("concurrency-turns");
  prt_test::Context ctx;
  Result ref;
  work(ctx, dir.path, 200, ref);
  INFO(ref.error);
  REQUIRE(ref.error.empty());
  // "One thread at a time": the caller serialises (here with a mutex), and which thread makes a
  // call does not matter.
  std::mutex m;
  std::vector<Result> got(kThreads);
  std::vector<std::thread> pool;
  for (int i = 0; i < kThreads; ++i)
    pool.emplace_back([&, i] {
      std::lock_guard<std::mutex> lock(m);
      work(ctx, dir.path, 200 + i + 1, got[size_t(i)]);
    });
  for (auto& th : pool) th.join();
  for (int i = 0; i < kThreads; ++i) {
    INFO("thread " << i << ": " << got[size_t(i)].error);
    check_same(ref, got[size_t(i)]);
  }
}

TEST_CASE("concurrency: thread-local messages of calls without a context", "[concurrency]") {
  std::vector<std::string> before(kThreads), after(kThreads);
  std::vector<prt_status> status(kThreads);
  std::vector<std::thread> pool;
  for (int i = 0; i < kThreads; ++i)
    pool.emplace_back([&, i] {
      double y[4];
      // Even threads fail with their own order in the message, odd threads succeed.
      for (int k = 0; k < 200; ++k) {
        status[size_t(i)] = prt_sh_eval(i % 2 ? 1 : -100 - i, 0, 0, 1, y);
        before[size_t(i)] = prt_last_error(nullptr);
      }
      after[size_t(i)] = prt_last_error(nullptr);
    });
  for (auto& th : pool) th.join();
  for (int i = 0; i < kThreads; ++i) {
    INFO("thread " << i);
    if (i % 2) {
      CHECK(status[size_t(i)] == PRT_OK);
      CHECK(after[size_t(i)].empty());
    } else {
      CHECK(status[size_t(i)] == PRT_ERROR_INVALID_ARGUMENT);
      CHECK_THAT(after[size_t(i)], Catch::Contains("order " + std::to_string(-100 - i)));
    }
  }
}

TEST_CASE("concurrency: threads writing the same file at once leave one whole file", "[concurrency]") {
  // write_file's temporary file is unique per call, not per process: with a per-process
  // name, one writer would truncate another's temporary file and a partial file could be
  // renamed into place.
  prt_test::TempDir dir("concurrency-write");
  const std::string path = dir.file("light.txt");
  std::vector<std::vector<double>> rgb(kThreads);
  std::vector<std::string> expected(kThreads);
  for (int i = 0; i < kThreads; ++i) {
    rgb[size_t(i)].assign(3 * 65 * 65, 0.0);
    for (size_t k = 0; k < rgb[size_t(i)].size(); ++k) rgb[size_t(i)][k] = double(i + 1) + 1e-3 * double(k);
    size_t len = 0;
    REQUIRE(prt_light_format(rgb[size_t(i)].data(), 64, nullptr, 0, &len) == PRT_OK);
    expected[size_t(i)].resize(len + 1);
    REQUIRE(prt_light_format(rgb[size_t(i)].data(), 64, &expected[size_t(i)][0], len + 1, &len) == PRT_OK);
    expected[size_t(i)].resize(len);
  }
  std::vector<int> failures(kThreads, 0);
  std::vector<std::thread> pool;
  for (int i = 0; i < kThreads; ++i)
    pool.emplace_back([&, i] {
      for (int k = 0; k < 20; ++k)
        if (prt_light_write(nullptr, rgb[size_t(i)].data(), 64, path.c_str()) != PRT_OK) ++failures[size_t(i)];
    });
  for (auto& th : pool) th.join();
  for (int f : failures) CHECK(f == 0);
  const std::string got = prt_test::read_file(path);
  bool whole = false;
  for (const std::string& e : expected) whole = whole || got == e;
  CHECK(whole);
  size_t entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path)) {
    INFO(e.path().string());
    ++entries;
  }
  CHECK(entries == 1);  // no temporary file left behind
}
