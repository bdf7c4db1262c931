// Descriptor sizes (prt.h's header comment): a caller compiled against an older prt.h, whose
// structs lack the fields appended since, passes its own smaller sizeof. Every size that ends
// on a field boundary, from sizeof(size_t) to today's sizeof, is accepted: the fields it does
// not cover read as their zero defaults, and out-structs are written only up to `size` bytes.
// A size that cuts a field, or exceeds today's sizeof, is PRT_ERROR_INVALID_ARGUMENT naming
// the struct.
#include <catch2/catch.hpp>

#include <cstddef>
#include <cstring>
#include <string>
#include <vector>

#include "prt.h"
#include "prt_homework.h"
#include "support.hpp"

namespace {

int cancel_always(void*, double) { return 1; }

// An out-struct in a buffer filled with a guard byte beyond `size`, as an older caller's
// shorter struct followed by its other variables.
constexpr unsigned char kGuard = 0xA5;
template <typename T>
struct Guarded {
  explicit Guarded(size_t size) : bytes(sizeof(T) + 64, kGuard) {
    std::memcpy(bytes.data(), &size, sizeof size);
    this->size = size;
  }
  T* get() { return reinterpret_cast<T*>(bytes.data()); }
  // Whether every byte from `size` on still holds the guard.
  bool untouched_past_size() const {
    for (size_t i = size; i < bytes.size(); ++i)
      if (bytes[i] != kGuard) return false;
    return true;
  }
  std::vector<unsigned char> bytes;  // new[]'s alignment suits every prt.h struct
  size_t size;
};

#define CHECK_SIZE_REJECTED(expr, name, ctx)                                      \
  do {                                                                            \
    const prt_status s_ = (expr);                                                 \
    const std::string m_ = prt_last_error(ctx);                                   \
    INFO(#expr << " -> " << prt_status_string(s_) << " \"" << m_ << "\"");        \
    CHECK(s_ == PRT_ERROR_INVALID_ARGUMENT);                                      \
    CHECK_THAT(m_, Catch::Contains(std::string(name) + ".size"));                 \
  } while (0)

}  // namespace

TEST_CASE("desc size: a prt_bake_desc without its last fields bakes with their defaults", "[api][desc]") {
  prt_test::Context ctx;
  prt_scene* s = prt_test::triangle_scene(ctx);
  prt_bake_desc full = {sizeof full};
  full.order = 1;
  full.type = PRT_TRANSPORT_SHADOWED;
  full.samples = 16;
  const std::vector<float> expected = prt_test::bake_floats(ctx, s, full);

  // An older caller: its struct ends before `progress`; what lies beyond is not its own.
  prt_bake_desc old = full;
  old.size = offsetof(prt_bake_desc, progress);
  old.progress = cancel_always;  // must not be read: the default is no progress callback
  prt_transport* t = nullptr;
  REQUIRE(prt_bake(s, &old, &t) == PRT_OK);
  prt_transport_info info = {sizeof info};
  REQUIRE(prt_transport_get(t, &info) == PRT_OK);
  CHECK(std::vector<float>(info.data, info.data + expected.size()) == expected);
  prt_transport_destroy(t);

  // The end of `precision` (before the padding in front of `progress`) is a boundary too.
  old.size = offsetof(prt_bake_desc, precision) + sizeof(prt_precision);
  old.precision = PRT_PRECISION_FLOAT;
  REQUIRE(prt_bake(s, &old, &t) == PRT_OK);
  prt_transport_destroy(t);

  // Without units: the default, radiance.
  old.size = offsetof(prt_bake_desc, units);
  old.units = prt_units(77);  // an invalid value, never read
  REQUIRE(prt_bake(s, &old, &t) == PRT_OK);
  REQUIRE(prt_transport_get(t, &info) == PRT_OK);
  CHECK(info.units == PRT_UNITS_RADIANCE);
  prt_transport_destroy(t);

  // Sizes that cut a field, sit in padding, or exceed today's struct.
  for (size_t size : {size_t(0), size_t(1), sizeof(size_t) - 1, offsetof(prt_bake_desc, order) + 1,
                      offsetof(prt_bake_desc, progress) - 2, offsetof(prt_bake_desc, progress) + 1,
                      sizeof(prt_bake_desc) - 1, sizeof(prt_bake_desc) + 1, sizeof(prt_bake_desc) + 8}) {
    INFO("size " << size);
    old = full;
    old.size = size;
    CHECK_SIZE_REJECTED(prt_bake(s, &old, &t), "prt_bake_desc", ctx.ctx);
    CHECK(t == nullptr);
  }
  prt_scene_destroy(s);
}

TEST_CASE("desc size: context, projection and mesh descriptors accept every field boundary", "[api][desc]") {
  // prt_context_desc without `threads`: a -1 there (an error if read) is not the caller's.
  prt_context_desc cd = {offsetof(prt_context_desc, threads)};
  cd.threads = -1;
  prt_context* c = nullptr;
  REQUIRE(prt_context_create(&cd, &c) == PRT_OK);
  prt_context_destroy(c);
  cd = {sizeof(size_t)};  // the size field alone: every default
  cd.device = "no-such-device-anywhere";
  REQUIRE(prt_context_create(&cd, &c) == PRT_OK);
  prt_context_destroy(c);
  for (size_t size : {sizeof(prt_context_desc) - 1, sizeof(prt_context_desc) + 1, sizeof(size_t) + 1}) {
    cd = {size};
    CHECK_SIZE_REJECTED(prt_context_create(&cd, &c), "prt_context_desc", nullptr);
  }

  prt_test::Context ctx;
  std::vector<float> px(4 * 4 * 3, 1.0f);
  prt_image img = {px.data(), 4, 4, 3, 0};
  prt_image faces[6] = {img, img, img, img, img, img};
  prt_project_desc pd = {sizeof pd};
  pd.order = 1;
  double want[12], got[12];
  REQUIRE(prt_env_project_cube(ctx, faces, &pd, want) == PRT_OK);
  pd.size = offsetof(prt_project_desc, precision);
  pd.precision = prt_precision(9);  // not a prt_precision, never read
  REQUIRE(prt_env_project_cube(ctx, faces, &pd, got) == PRT_OK);
  CHECK(std::memcmp(want, got, sizeof want) == 0);
  pd.size = offsetof(prt_project_desc, layout);
  pd.layout = prt_cube_layout(7);  // likewise
  REQUIRE(prt_env_project_cube(ctx, faces, &pd, got) == PRT_OK);
  CHECK(std::memcmp(want, got, sizeof want) == 0);
  for (size_t size : {offsetof(prt_project_desc, order) + 2, sizeof(prt_project_desc) + 4}) {
    pd.size = size;
    CHECK_SIZE_REJECTED(prt_env_project_cube(ctx, faces, &pd, got), "prt_project_desc", ctx.ctx);
  }

  // prt_mesh_desc without triangle_count: no triangles, as with triangle_count = 0.
  prt_scene* s = nullptr;
  REQUIRE(prt_scene_create(ctx, &s) == PRT_OK);
  prt_mesh_desc zero = prt_test::triangle_desc();
  zero.triangle_count = 0;
  const prt_status want_status = prt_scene_add_mesh(s, &zero, nullptr);
  prt_mesh_desc m = prt_test::triangle_desc();
  m.size = offsetof(prt_mesh_desc, triangle_count);
  CHECK(prt_scene_add_mesh(s, &m, nullptr) == want_status);
  m.size = offsetof(prt_mesh_desc, triangle_count) + 3;
  CHECK_SIZE_REJECTED(prt_scene_add_mesh(s, &m, nullptr), "prt_mesh_desc", ctx.ctx);
  m.size = sizeof m + sizeof(size_t);
  CHECK_SIZE_REJECTED(prt_scene_add_mesh(s, &m, nullptr), "prt_mesh_desc", ctx.ctx);
  prt_scene_destroy(s);
}

TEST_CASE("desc size: out-structs are written only within their size", "[api][desc]") {
  prt_test::Context ctx;

  // prt_device_info without device_version.
  // (The context's device and device 0 differ under PRT_DEVICE=host: each is compared to itself.)
  prt_device_info full_ctx = {sizeof full_ctx}, full_listed = {sizeof full_listed};
  REQUIRE(prt_context_device(ctx, &full_ctx) == PRT_OK);
  REQUIRE(prt_device_get(0, &full_listed) == PRT_OK);
  for (int which = 0; which < 2; ++which) {
    const prt_device_info& full = which == 0 ? full_ctx : full_listed;
    Guarded<prt_device_info> g(offsetof(prt_device_info, device_version));
    REQUIRE((which == 0 ? prt_context_device(ctx, g.get()) : prt_device_get(0, g.get())) == PRT_OK);
    CHECK(g.untouched_past_size());
    CHECK(g.get()->size == g.size);
    CHECK(std::string(g.get()->device_name) == full.device_name);
    CHECK(g.get()->compute_units == full.compute_units);
  }
  {
    Guarded<prt_device_info> g(sizeof(prt_device_info));  // today's size: nothing past it
    REQUIRE(prt_context_device(ctx, g.get()) == PRT_OK);
    CHECK(g.untouched_past_size());
    Guarded<prt_device_info> cut(offsetof(prt_device_info, device_name) + 5);
    CHECK_SIZE_REJECTED(prt_context_device(ctx, cut.get()), "prt_device_info", ctx.ctx);
    CHECK(cut.untouched_past_size());
    Guarded<prt_device_info> big(sizeof(prt_device_info) + 1);
    CHECK_SIZE_REJECTED(prt_device_get(0, big.get()), "prt_device_info", nullptr);
  }

  // prt_scene_data without corners, prt_transport_info without data.
  prt_scene* s = prt_test::triangle_scene(ctx);
  {
    Guarded<prt_scene_data> g(offsetof(prt_scene_data, corners));
    REQUIRE(prt_scene_get_data(s, g.get()) == PRT_OK);
    CHECK(g.untouched_past_size());
    CHECK(g.get()->vertex_count == 3);
    CHECK(g.get()->corner_triangle_count == 1);
    Guarded<prt_scene_data> cut(offsetof(prt_scene_data, vertex_count) + 4);
    CHECK_SIZE_REJECTED(prt_scene_get_data(s, cut.get()), "prt_scene_data", ctx.ctx);
  }
  prt_bake_desc bd = {sizeof bd};
  bd.order = 1;
  prt_transport* t = nullptr;
  REQUIRE(prt_bake(s, &bd, &t) == PRT_OK);
  {
    Guarded<prt_transport_info> g(offsetof(prt_transport_info, data));
    REQUIRE(prt_transport_get(t, g.get()) == PRT_OK);
    CHECK(g.untouched_past_size());
    CHECK(g.get()->order == 1);
    CHECK(g.get()->vertex_count == 3);
    Guarded<prt_transport_info> only_size(sizeof(size_t));
    REQUIRE(prt_transport_get(t, only_size.get()) == PRT_OK);
    CHECK(only_size.untouched_past_size());
    Guarded<prt_transport_info> big(sizeof(prt_transport_info) + 8);
    CHECK_SIZE_REJECTED(prt_transport_get(t, big.get()), "prt_transport_info", nullptr);
    CHECK(big.untouched_past_size());
  }
  prt_transport_destroy(t);
  prt_scene_destroy(s);

  // prt_homework_scene without albedo.
  {
    const std::string xml = prt_test::data_path("games202/prt.xml");
    prt_homework_scene hs = {sizeof hs};
    REQUIRE(prt_homework_scene_read(ctx, xml.c_str(), &hs) == PRT_OK);
    Guarded<prt_homework_scene> g(offsetof(prt_homework_scene, albedo));
    REQUIRE(prt_homework_scene_read(ctx, xml.c_str(), g.get()) == PRT_OK);
    CHECK(g.untouched_past_size());
    CHECK(std::string(g.get()->mesh) == hs.mesh);
    CHECK(g.get()->has_albedo == hs.has_albedo);
    Guarded<prt_homework_scene> cut(offsetof(prt_homework_scene, mesh) + 100);
    CHECK_SIZE_REJECTED(prt_homework_scene_read(ctx, xml.c_str(), cut.get()), "prt_homework_scene", ctx.ctx);
    CHECK(cut.untouched_past_size());
  }
}
