// API misuse: every prt.h entry point given NULL where a value is required, a handle in the
// wrong state, a descriptor whose size is not one prt.h accepts (below sizeof(size_t), cutting a
// field, or above today's sizeof: tests/test_desc_size.cpp has the sizes that are accepted), or
// a value out of range must return a
// status (never PRT_OK, never a crash) and leave a non-empty message where the header says it
// keeps one: on the context, or on the calling thread for calls without a valid context.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "prt.h"
#include "prt_homework.h"
#include "support.hpp"

namespace {

// A status that is an error, with a non-empty message in the slot the header names.
#define CHECK_FAILS(expr, expected, ctx)                                            \
  do {                                                                              \
    const prt_status s_ = (expr);                                                   \
    const std::string m_ = prt_last_error(ctx);                                     \
    INFO(#expr << " -> " << prt_status_string(s_) << " \"" << m_ << "\"");          \
    CHECK(s_ == (expected));                                                        \
    CHECK_FALSE(m_.empty());                                                        \
  } while (0)


const double kIdentity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};

}  // namespace

TEST_CASE("misuse: calls without a context report NULL arguments on the thread", "[misuse]") {
  CHECK(std::string(prt_status_string(prt_status(-1))) == "PRT_UNKNOWN_STATUS");
  CHECK(std::string(prt_status_string(prt_status(12))) == "PRT_UNKNOWN_STATUS");
  CHECK(prt_version() != nullptr);

  CHECK_FAILS(prt_device_count(nullptr), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  prt_device_info info = {sizeof info};
  CHECK_FAILS(prt_device_get(0, nullptr), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_device_get(-1, &info), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_device_get(std::numeric_limits<int>::max(), &info), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  prt_device_info small = {sizeof small - 1};
  CHECK_FAILS(prt_device_get(0, &small), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  small.size = 0;
  CHECK_FAILS(prt_device_get(0, &small), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  std::vector<unsigned char> big_info(sizeof(prt_device_info) + 1);
  const size_t big_size = sizeof(prt_device_info) + 1;
  std::memcpy(big_info.data(), &big_size, sizeof big_size);
  CHECK_FAILS(prt_device_get(0, reinterpret_cast<prt_device_info*>(big_info.data())), PRT_ERROR_INVALID_ARGUMENT,
              nullptr);

  CHECK_FAILS(prt_context_create(nullptr, nullptr), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  prt_context* ctx = reinterpret_cast<prt_context*>(&info);
  prt_context_desc cd = {sizeof cd - 1};
  CHECK_FAILS(prt_context_create(&cd, &ctx), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK(ctx == nullptr);  // reset on failure
  cd = {0};
  CHECK_FAILS(prt_context_create(&cd, &ctx), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  cd = {1};
  CHECK_FAILS(prt_context_create(&cd, &ctx), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  cd = {sizeof cd + 1};  // a caller newer than the library
  CHECK_FAILS(prt_context_create(&cd, &ctx), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  cd = {sizeof cd};
  cd.threads = -1;
  CHECK_FAILS(prt_context_create(&cd, &ctx), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  cd = {sizeof cd};
  cd.device = "no-such-device-anywhere";
  CHECK_FAILS(prt_context_create(&cd, &ctx), PRT_ERROR_DEVICE, nullptr);
  CHECK(ctx == nullptr);
  prt_context_destroy(nullptr);  // no-op
  CHECK_FAILS(prt_context_device(nullptr, &info), PRT_ERROR_INVALID_ARGUMENT, nullptr);

  // Null handles of every other kind.
  double out[3 * 9];
  prt_project_desc pd = {sizeof pd};
  const float pixel[3] = {0, 0, 0};
  prt_image img = {pixel, 1, 1, 3, 0};
  prt_image faces[6] = {img, img, img, img, img, img};
  CHECK_FAILS(prt_env_project_cube(nullptr, faces, &pd, out), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_env_project_latlong(nullptr, &img, &pd, out), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_env_project_file(nullptr, "x.hdr", &pd, out), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  prt_scene* scene = nullptr;
  CHECK_FAILS(prt_scene_create(nullptr, &scene), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  prt_scene_destroy(nullptr);
  const prt_mesh_desc m = prt_test::triangle_desc();
  CHECK_FAILS(prt_scene_add_mesh(nullptr, &m, nullptr), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_scene_load_mesh(nullptr, "x.obj", nullptr), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_scene_commit(nullptr), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  size_t n = 0;
  CHECK_FAILS(prt_scene_vertex_count(nullptr, &n), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  prt_scene_data sd = {sizeof sd};
  CHECK_FAILS(prt_scene_get_data(nullptr, &sd), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  const char* w = nullptr;
  CHECK_FAILS(prt_scene_warning_count(nullptr, &n), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_scene_warning(nullptr, 0, &w), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  prt_bake_desc bd = {sizeof bd};
  prt_transport* t = nullptr;
  CHECK_FAILS(prt_bake(nullptr, &bd, &t), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  prt_transport_info ti = {sizeof ti};
  CHECK_FAILS(prt_transport_get(nullptr, &ti), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  prt_transport_destroy(nullptr);
  CHECK_FAILS(prt_transport_apply_albedo(nullptr, nullptr, nullptr, &t), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_transport_write(nullptr, nullptr, "x.prtt"), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_transport_read(nullptr, nullptr, &t), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_transport_read(nullptr, "x.prtt", nullptr), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_transport_write_homework(nullptr, nullptr, nullptr, "t.txt"), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  prt_homework_scene hs = {sizeof hs};
  CHECK_FAILS(prt_homework_scene_read(nullptr, nullptr, &hs), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_homework_scene_read(nullptr, "prt.xml", nullptr), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  prt_homework_scene hs_small = {sizeof hs - 1};
  CHECK_FAILS(prt_homework_scene_read(nullptr, prt_test::data_path("games202/prt.xml").c_str(), &hs_small),
              PRT_ERROR_INVALID_ARGUMENT, nullptr);
  int order = 0;
  CHECK_FAILS(prt_light_read(nullptr, nullptr, out, 27, &order), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_light_read(nullptr, "light.txt", out, 27, nullptr), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_light_read(nullptr, "/no/such/light.txt", out, 27, &order), PRT_ERROR_IO, nullptr);
  CHECK_FAILS(prt_light_write(nullptr, nullptr, 2, "light.txt"), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_light_write(nullptr, out, 2, nullptr), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_light_write(nullptr, out, -1, "light.txt"), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_light_write(nullptr, out, PRT_MAX_ORDER + 1, "light.txt"), PRT_ERROR_INVALID_ARGUMENT, nullptr);
}

TEST_CASE("misuse: SH, light formatting and rotation arguments out of range", "[misuse]") {
  double y[(PRT_MAX_ORDER + 1) * (PRT_MAX_ORDER + 1)];
  CHECK(prt_sh_count(-1) == 0);
  CHECK(prt_sh_count(PRT_MAX_ORDER + 1) == 0);
  CHECK(prt_sh_count(std::numeric_limits<int>::min()) == 0);
  CHECK(prt_sh_count(PRT_MAX_ORDER) == (PRT_MAX_ORDER + 1) * (PRT_MAX_ORDER + 1));
  CHECK_FAILS(prt_sh_eval(-1, 0, 0, 1, y), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_sh_eval(PRT_MAX_ORDER + 1, 0, 0, 1, y), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_sh_eval(2, 0, 0, 1, nullptr), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_sh_eval(2, 0, 0, 0, y), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_sh_eval(2, NAN, 0, 1, y), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_sh_eval(2, 0, INFINITY, 1, y), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  // Extreme but finite directions are fine (no square overflows).
  CHECK(prt_sh_eval(2, 1e300, -1e300, 1e-300, y) == PRT_OK);
  CHECK(std::string(prt_last_error(nullptr)).empty());

  double rgb[27] = {0};
  char buf[16];
  size_t len = 0;
  CHECK_FAILS(prt_light_format(nullptr, 2, buf, sizeof buf, &len), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_light_format(rgb, -1, buf, sizeof buf, &len), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_light_format(rgb, PRT_MAX_ORDER + 1, buf, sizeof buf, &len), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  len = 0;
  CHECK_FAILS(prt_light_format(rgb, 2, buf, sizeof buf, &len), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK(len == 9 * 6);  // "0 0 0\n" x 9: the length is still given
  CHECK_FAILS(prt_light_format(rgb, 2, buf, 0, &len), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  rgb[4] = NAN;
  CHECK_FAILS(prt_light_format(rgb, 2, nullptr, 0, &len), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  rgb[4] = 0;
  CHECK(prt_light_format(rgb, 2, nullptr, 0, nullptr) == PRT_OK);

  double r[9];
  CHECK_FAILS(prt_rotation_axis_angle(0, 0, 1, 90, nullptr), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_rotation_axis_angle(0, 0, 0, 90, r), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_rotation_axis_angle(0, NAN, 1, 90, r), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_rotation_axis_angle(0, 0, 1, INFINITY, r), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK(prt_sh_rotation_size(-1) == 0);
  CHECK(prt_sh_rotation_size(PRT_MAX_ORDER + 1) == 0);
  CHECK(prt_sh_rotation_size(PRT_MAX_ORDER) == 366145);
  std::vector<double> blocks(size_t(prt_sh_rotation_size(2)));
  CHECK_FAILS(prt_sh_rotation_matrix(-1, kIdentity, blocks.data()), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_sh_rotation_matrix(PRT_MAX_ORDER + 1, kIdentity, blocks.data()), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_sh_rotation_matrix(2, nullptr, blocks.data()), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_sh_rotation_matrix(2, kIdentity, nullptr), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  const double scaled[9] = {2, 0, 0, 0, 2, 0, 0, 0, 2};
  CHECK_FAILS(prt_sh_rotation_matrix(2, scaled, blocks.data()), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  const double mirror[9] = {-1, 0, 0, 0, 1, 0, 0, 0, 1};
  CHECK_FAILS(prt_sh_rotation_matrix(2, mirror, blocks.data()), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  const double nan9[9] = {NAN, 0, 0, 0, 1, 0, 0, 0, 1};
  CHECK_FAILS(prt_sh_rotation_matrix(2, nan9, blocks.data()), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  double in[27] = {1}, out[27];
  CHECK_FAILS(prt_sh_rotate(-1, 3, kIdentity, in, out), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_sh_rotate(PRT_MAX_ORDER + 1, 3, kIdentity, in, out), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_sh_rotate(2, 0, kIdentity, in, out), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_sh_rotate(2, -3, kIdentity, in, out), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_sh_rotate(2, 3, nullptr, in, out), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_sh_rotate(2, 3, kIdentity, nullptr, out), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_sh_rotate(2, 3, kIdentity, in, nullptr), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  CHECK_FAILS(prt_sh_rotate(2, 3, mirror, in, out), PRT_ERROR_INVALID_ARGUMENT, nullptr);
}

TEST_CASE("misuse: projection arguments, views and descriptors", "[misuse]") {
  prt_test::Context ctx;
  std::vector<float> px(4 * 4 * 3, 1.0f);
  prt_image img = {px.data(), 4, 4, 3, 0};
  prt_image faces[6] = {img, img, img, img, img, img};
  std::vector<double> out(3 * (PRT_MAX_ORDER + 1) * (PRT_MAX_ORDER + 1));
  prt_project_desc d = {sizeof d};
  d.order = 2;
  CHECK(prt_env_project_cube(ctx, faces, &d, out.data()) == PRT_OK);
  CHECK(prt_env_project_cube(ctx, faces, nullptr, out.data()) == PRT_OK);  // NULL: defaults

  CHECK_FAILS(prt_env_project_cube(ctx, nullptr, &d, out.data()), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK_FAILS(prt_env_project_cube(ctx, faces, &d, nullptr), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK_FAILS(prt_env_project_latlong(ctx, nullptr, &d, out.data()), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK_FAILS(prt_env_project_latlong(ctx, &img, &d, nullptr), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK_FAILS(prt_env_project_file(ctx, nullptr, &d, out.data()), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK_FAILS(prt_env_project_file(ctx, prt_test::data_path("env/forest_posx.hdr").c_str(), &d, nullptr),
              PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK_FAILS(prt_env_project_file(ctx, "/no/such/env.hdr", &d, out.data()), PRT_ERROR_IO, ctx);

  for (size_t size : {size_t(0), size_t(1), sizeof d - 1, sizeof d + 1}) {
    prt_project_desc small = d;
    small.size = size;
    CHECK_FAILS(prt_env_project_cube(ctx, faces, &small, out.data()), PRT_ERROR_INVALID_ARGUMENT, ctx);
    CHECK_FAILS(prt_env_project_latlong(ctx, &img, &small, out.data()), PRT_ERROR_INVALID_ARGUMENT, ctx);
    CHECK_FAILS(prt_env_project_file(ctx, prt_test::data_path("env/forest_posx.hdr").c_str(), &small, out.data()),
                PRT_ERROR_INVALID_ARGUMENT, ctx);
  }
  for (int order : {-1, PRT_MAX_ORDER + 1, std::numeric_limits<int>::max(), std::numeric_limits<int>::min()}) {
    prt_project_desc bad = d;
    bad.order = order;
    CHECK_FAILS(prt_env_project_cube(ctx, faces, &bad, out.data()), PRT_ERROR_INVALID_ARGUMENT, ctx);
    CHECK_FAILS(prt_env_project_latlong(ctx, &img, &bad, out.data()), PRT_ERROR_INVALID_ARGUMENT, ctx);
    CHECK_FAILS(prt_env_project_file(ctx, prt_test::data_path("env/forest_posx.hdr").c_str(), &bad, out.data()),
                PRT_ERROR_INVALID_ARGUMENT, ctx);
  }
  {
    prt_project_desc bad = d;
    bad.layout = prt_cube_layout(2);
    CHECK_FAILS(prt_env_project_cube(ctx, faces, &bad, out.data()), PRT_ERROR_INVALID_ARGUMENT, ctx);
    bad = d;
    bad.precision = prt_precision(7);
    CHECK_FAILS(prt_env_project_cube(ctx, faces, &bad, out.data()), PRT_ERROR_INVALID_ARGUMENT, ctx);
    CHECK_FAILS(prt_env_project_latlong(ctx, &img, &bad, out.data()), PRT_ERROR_INVALID_ARGUMENT, ctx);
    bad = d;
    bad.ldr = prt_ldr_decode(-1);
    CHECK_FAILS(prt_env_project_file(ctx, prt_test::data_path("env/forest_posx.png").c_str(), &bad, out.data()),
                PRT_ERROR_INVALID_ARGUMENT, ctx);
    // The field is read as an int, so an unknown curve is named, for LDR and HDR files alike.
    bad.ldr = prt_ldr_decode(7);
    for (const char* f : {"env/forest_posx.png", "env/forest_posx.hdr"}) {
      CHECK_FAILS(prt_env_project_file(ctx, prt_test::data_path(f).c_str(), &bad, out.data()),
                  PRT_ERROR_INVALID_ARGUMENT, ctx);
      CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains("prt_project_desc.ldr is 7, not a prt_ldr_decode"));
    }
  }
  // Bad views: each face is named.
  struct BadView {
    prt_image v;
    const char* what;
  };
  const BadView bad_views[] = {
      {{nullptr, 4, 4, 3, 0}, "pixels is NULL"},
      {{px.data(), 0, 4, 3, 0}, "width is 0"},
      {{px.data(), 4, -4, 3, 0}, "height is -4"},
      {{px.data(), 4, 4, 2, 0}, "channels is 2"},
      {{px.data(), 4, 4, 3, 8}, "row_stride is 8"},
      {{px.data(), 4, 4, 3, 50}, "multiple of 4"},
  };
  for (const BadView& b : bad_views) {
    for (int f = 0; f < 6; ++f) {
      prt_image fs[6] = {img, img, img, img, img, img};
      fs[f] = b.v;
      CHECK_FAILS(prt_env_project_cube(ctx, fs, &d, out.data()), PRT_ERROR_INVALID_ARGUMENT, ctx);
      CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains(b.what));
    }
    CHECK_FAILS(prt_env_project_latlong(ctx, &b.v, &d, out.data()), PRT_ERROR_INVALID_ARGUMENT, ctx);
    CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains("lat-long image"));
  }
  prt_image rect = {px.data(), 4, 2, 3, 0};
  prt_image fs[6] = {img, img, img, rect, img, img};
  CHECK_FAILS(prt_env_project_cube(ctx, fs, &d, out.data()), PRT_ERROR_BAD_INPUT, ctx);
  CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains("negy"));
  px[5] = NAN;
  CHECK_FAILS(prt_env_project_latlong(ctx, &img, &d, out.data()), PRT_ERROR_BAD_INPUT, ctx);
  CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains("pixel (1, 0)"));
}

TEST_CASE("misuse: scenes in the wrong state and bad mesh descriptors", "[misuse]") {
  prt_test::Context ctx;
  CHECK_FAILS(prt_scene_create(ctx, nullptr), PRT_ERROR_INVALID_ARGUMENT, ctx);
  prt_scene* s = nullptr;
  REQUIRE(prt_scene_create(ctx, &s) == PRT_OK);
  CHECK_FAILS(prt_scene_commit(s), PRT_ERROR_INVALID_ARGUMENT, ctx);  // no mesh
  prt_bake_desc bd = {sizeof bd};
  prt_transport* t = reinterpret_cast<prt_transport*>(&bd);
  CHECK_FAILS(prt_bake(s, &bd, &t), PRT_ERROR_INVALID_ARGUMENT, ctx);  // not committed
  CHECK(t == nullptr);
  CHECK_FAILS(prt_scene_add_mesh(s, nullptr, nullptr), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK_FAILS(prt_scene_load_mesh(s, nullptr, nullptr), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK_FAILS(prt_scene_load_mesh(s, "/no/such/mesh.obj", nullptr), PRT_ERROR_IO, ctx);
  CHECK_FAILS(prt_scene_vertex_count(s, nullptr), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK_FAILS(prt_scene_get_data(s, nullptr), PRT_ERROR_INVALID_ARGUMENT, ctx);
  prt_scene_data small_data = {sizeof(prt_scene_data) - 1};
  CHECK_FAILS(prt_scene_get_data(s, &small_data), PRT_ERROR_INVALID_ARGUMENT, ctx);
  small_data.size = 1;
  CHECK_FAILS(prt_scene_get_data(s, &small_data), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK_FAILS(prt_scene_warning_count(s, nullptr), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK_FAILS(prt_scene_warning(s, 0, nullptr), PRT_ERROR_INVALID_ARGUMENT, ctx);
  {
    const char* w = "not reset";
    CHECK_FAILS(prt_scene_warning(s, 0, &w), PRT_ERROR_INVALID_ARGUMENT, ctx);  // none yet
    CHECK(w == nullptr);
    CHECK_FAILS(prt_scene_warning(s, SIZE_MAX, &w), PRT_ERROR_INVALID_ARGUMENT, ctx);
  }

  const float nan_pos[9] = {0, 0, 0, NAN, 0, 0, 0, 1, 0};
  const float bad_albedo[9] = {0.5f, 0.5f, 0.5f, 2, 0, 0, 0, 0, 0};
  const float zero_normals[9] = {0, 0, 1, 0, 0, 0, 0, 0, 1};
  const uint32_t out_of_range[3] = {0, 1, 3};
  struct Bad {
    const char* what;
    prt_mesh_desc m;
  };
  std::vector<Bad> bad;
  prt_mesh_desc m = prt_test::triangle_desc();
  m.size = sizeof m - 1;
  bad.push_back({"prt_mesh_desc.size", m});
  m = prt_test::triangle_desc(), m.size = 0;
  bad.push_back({"prt_mesh_desc.size", m});
  m = prt_test::triangle_desc(), m.size = sizeof m + 1;
  bad.push_back({"prt_mesh_desc.size", m});
  m = prt_test::triangle_desc(), m.positions = nullptr;
  bad.push_back({"positions is NULL", m});
  m = prt_test::triangle_desc(), m.indices = nullptr;
  bad.push_back({"indices is NULL", m});
  m = prt_test::triangle_desc(), m.vertex_count = 0;
  bad.push_back({"vertex_count is 0", m});
  m = prt_test::triangle_desc(), m.triangle_count = 0;
  bad.push_back({"triangle_count is 0", m});
  m = prt_test::triangle_desc(), m.vertex_count = size_t(1) << 33;
  bad.push_back({"exceeds 2^32 - 1", m});
  m = prt_test::triangle_desc(), m.position_stride = 4;
  bad.push_back({"stride is smaller than 3 floats", m});
  m = prt_test::triangle_desc(), m.position_stride = 13;
  bad.push_back({"prt_mesh_desc: position_stride is 13, not a multiple of 4 (the size of a float)", m});
  m = prt_test::triangle_desc(), m.normals = zero_normals, m.normal_stride = 14;
  bad.push_back({"normal_stride is 14, not a multiple of 4", m});
  m = prt_test::triangle_desc(), m.albedo = bad_albedo, m.albedo_stride = 15;
  bad.push_back({"albedo_stride is 15, not a multiple of 4", m});
  m = prt_test::triangle_desc(), m.positions = nan_pos;
  bad.push_back({"vertex 1 has a non-finite position", m});
  m = prt_test::triangle_desc(), m.indices = out_of_range;
  bad.push_back({"index 3 of triangle 0", m});
  m = prt_test::triangle_desc(), m.albedo = bad_albedo;
  bad.push_back({"vertex 1 has albedo", m});
  m = prt_test::triangle_desc(), m.normals = zero_normals;
  bad.push_back({"vertex 1 has a zero or non-finite normal", m});
  // A stride whose offsets cannot be formed in size_t: an overflow, not a wrapped read.
  m = prt_test::triangle_desc(), m.position_stride = std::numeric_limits<size_t>::max() / 2 + 1;
  bad.push_back({"overflows", m});
  m = prt_test::triangle_desc(), m.normals = zero_normals, m.normal_stride = std::numeric_limits<size_t>::max() / 2 + 1;
  bad.push_back({"overflows", m});
  for (const Bad& b : bad) {
    uint32_t first = 77;
    CHECK_FAILS(prt_scene_add_mesh(s, &b.m, &first), b.m.position_stride > 4096 || b.m.normal_stride > 4096
                                                       ? PRT_ERROR_OVERFLOW
                                                       : PRT_ERROR_INVALID_ARGUMENT,
                ctx);
    CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains(b.what));
    CHECK(first == 77);
  }
  size_t n = 1;
  REQUIRE(prt_scene_vertex_count(s, &n) == PRT_OK);
  CHECK(n == 0);  // nothing was added by the failures

  // Degenerate-only meshes are refused; a good one goes in, then the scene is committed once.
  const float line[9] = {0, 0, 0, 1, 0, 0, 2, 0, 0};
  m = prt_test::triangle_desc(), m.positions = line;
  CHECK_FAILS(prt_scene_add_mesh(s, &m, nullptr), PRT_ERROR_BAD_INPUT, ctx);
  m = prt_test::triangle_desc();
  REQUIRE(prt_scene_add_mesh(s, &m, nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(s) == PRT_OK);
  CHECK_FAILS(prt_scene_commit(s), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK_FAILS(prt_scene_add_mesh(s, &m, nullptr), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK_FAILS(prt_scene_load_mesh(s, prt_test::data_path("meshes/cornell_box.obj").c_str(), nullptr),
              PRT_ERROR_INVALID_ARGUMENT, ctx);
  REQUIRE(prt_scene_vertex_count(s, &n) == PRT_OK);
  CHECK(n == 3);
  prt_scene_destroy(s);
}

TEST_CASE("misuse: bake descriptors out of range", "[misuse]") {
  prt_test::Context ctx;
  prt_scene* s = prt_test::triangle_scene(ctx);
  prt_transport* t = nullptr;
  CHECK_FAILS(prt_bake(s, nullptr, nullptr), PRT_ERROR_INVALID_ARGUMENT, ctx);
  prt_bake_desc good = {sizeof good};
  good.order = 2;
  good.samples = 16;
  std::vector<std::pair<const char*, prt_bake_desc>> bad;
  auto add = [&](const char* what, auto&& edit) {
    prt_bake_desc d = good;
    edit(d);
    bad.push_back({what, d});
  };
  add("prt_bake_desc.size", [](prt_bake_desc& d) { d.size = sizeof d - 1; });
  add("prt_bake_desc.size", [](prt_bake_desc& d) { d.size = 0; });
  add("prt_bake_desc.size", [](prt_bake_desc& d) { d.size = 1; });
  add("prt_bake_desc.size", [](prt_bake_desc& d) { d.size = sizeof d + 1; });
  add("order -1", [](prt_bake_desc& d) { d.order = -1; });
  add("order 65", [](prt_bake_desc& d) { d.order = PRT_MAX_ORDER + 1; });
  add("type 3", [](prt_bake_desc& d) { d.type = prt_transport_type(3); });
  add("bounces 65", [](prt_bake_desc& d) { d.type = PRT_TRANSPORT_INTERREFLECTED, d.bounces = 65; });
  add("bounces 65", [](prt_bake_desc& d) { d.bounces = 65; });  // checked whatever the type
  add("bounces -2", [](prt_bake_desc& d) { d.type = PRT_TRANSPORT_INTERREFLECTED, d.bounces = -2; });
  add("PRT_BOUNCES_AUTO needs type interreflected and a target_error", [](prt_bake_desc& d) { d.type = PRT_TRANSPORT_INTERREFLECTED, d.bounces = PRT_BOUNCES_AUTO; });
  add("samples 67108865", [](prt_bake_desc& d) { d.samples = (uint32_t(1) << 26) + 1; });
  add("samples 4294967295", [](prt_bake_desc& d) { d.samples = std::numeric_limits<uint32_t>::max(); });
  add("sampler 6", [](prt_bake_desc& d) { d.sampler = prt_sampler(6); });
  add("target_error", [](prt_bake_desc& d) { d.target_error = -1e-3; });
  add("target_error", [](prt_bake_desc& d) { d.target_error = NAN; });
  add("target_error", [](prt_bake_desc& d) { d.target_error = 1.0; });
  add("min_samples applies with target_error only", [](prt_bake_desc& d) { d.min_samples = 64; });
  add("min_samples 4096 exceeds samples", [](prt_bake_desc& d) { d.type = PRT_TRANSPORT_SHADOWED, d.target_error = 1e-2, d.samples = 1024, d.min_samples = 4096; });
  add("first_vertex", [](prt_bake_desc& d) { d.first_vertex = size_t(1) << 40; });
  add("vertex_count", [](prt_bake_desc& d) { d.vertex_count = size_t(1) << 40; });
  add("estimator 3", [](prt_bake_desc& d) { d.estimator = prt_estimator(3); });
  add("albedo[1]", [](prt_bake_desc& d) { d.albedo[0] = 0.5f, d.albedo[1] = -0.5f; });
  add("albedo[2]", [](prt_bake_desc& d) { d.albedo[2] = NAN; });
  add("units 2", [](prt_bake_desc& d) { d.units = prt_units(2); });
  add("ray_offset", [](prt_bake_desc& d) { d.ray_offset = -1e-3f; });
  add("ray_offset", [](prt_bake_desc& d) { d.ray_offset = INFINITY; });
  add("ray_offset", [](prt_bake_desc& d) { d.ray_offset = NAN; });
  add("precision 2", [](prt_bake_desc& d) { d.precision = prt_precision(2); });
  for (auto& [what, d] : bad) {
    t = reinterpret_cast<prt_transport*>(&good);
    CHECK_FAILS(prt_bake(s, &d, &t), PRT_ERROR_INVALID_ARGUMENT, ctx);
    CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains(what));
    CHECK(t == nullptr);
  }
  // The edges of the ranges are accepted.
  for (auto edit : {+[](prt_bake_desc& d) { d.order = 0; }, +[](prt_bake_desc& d) { d.samples = 1; },
                    +[](prt_bake_desc& d) { d.type = PRT_TRANSPORT_INTERREFLECTED, d.bounces = 64, d.samples = 4; },
                    +[](prt_bake_desc& d) { d.sampler = PRT_SAMPLER_STRATIFIED, d.samples = 1; }}) {
    prt_bake_desc d = good;
    d.type = d.type == PRT_TRANSPORT_UNSHADOWED ? PRT_TRANSPORT_SHADOWED : d.type;
    edit(d);
    t = nullptr;
    INFO(prt_last_error(ctx));
    CHECK(prt_bake(s, &d, &t) == PRT_OK);
    prt_transport_destroy(t);
  }
  // A cancelling progress callback: CANCELLED and no result.
  prt_bake_desc d = good;
  d.type = PRT_TRANSPORT_SHADOWED;
  d.progress = [](void*, double) { return 1; };
  t = reinterpret_cast<prt_transport*>(&good);
  CHECK_FAILS(prt_bake(s, &d, &t), PRT_ERROR_CANCELLED, ctx);
  CHECK(t == nullptr);
  prt_scene_destroy(s);
}

TEST_CASE("misuse: transports - get, albedo, files and the homework formats", "[misuse]") {
  prt_test::Context ctx;
  prt_test::TempDir dir("misuse");
  prt_scene* s = prt_test::triangle_scene(ctx);
  prt_bake_desc bd = {sizeof bd};
  bd.order = 2;
  bd.units = PRT_UNITS_GEOMETRIC;
  prt_transport* geo = nullptr;
  REQUIRE(prt_bake(s, &bd, &geo) == PRT_OK);
  bd.units = PRT_UNITS_RADIANCE;
  prt_transport* rad = nullptr;
  REQUIRE(prt_bake(s, &bd, &rad) == PRT_OK);

  prt_transport_info ti = {sizeof ti};
  CHECK_FAILS(prt_transport_get(geo, nullptr), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  prt_transport_info small = {sizeof small - 1};
  CHECK_FAILS(prt_transport_get(geo, &small), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  small.size = 0;
  CHECK_FAILS(prt_transport_get(geo, &small), PRT_ERROR_INVALID_ARGUMENT, nullptr);
  REQUIRE(prt_transport_get(geo, &ti) == PRT_OK);
  CHECK(ti.vertex_count == 3);

  prt_transport* out = reinterpret_cast<prt_transport*>(&ti);
  CHECK_FAILS(prt_transport_apply_albedo(nullptr, s, nullptr, &out), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK_FAILS(prt_transport_apply_albedo(geo, s, nullptr, nullptr), PRT_ERROR_INVALID_ARGUMENT, ctx);
  out = reinterpret_cast<prt_transport*>(&ti);
  CHECK_FAILS(prt_transport_apply_albedo(rad, s, nullptr, &out), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK(out == nullptr);
  const float bad_albedo[3] = {0.5f, 1.5f, 0.5f};
  CHECK_FAILS(prt_transport_apply_albedo(geo, s, bad_albedo, &out), PRT_ERROR_INVALID_ARGUMENT, ctx);
  // A transport of another scene (other vertex count).
  prt_scene* other = nullptr;
  REQUIRE(prt_scene_create(ctx, &other) == PRT_OK);
  REQUIRE(prt_scene_load_mesh(other, prt_test::data_path("meshes/cornell_box.obj").c_str(), nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(other) == PRT_OK);
  CHECK_FAILS(prt_transport_apply_albedo(geo, other, nullptr, &out), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK_FAILS(prt_transport_write_homework(ctx, geo, other, dir.file("t.txt").c_str()), PRT_ERROR_INVALID_ARGUMENT, ctx);

  CHECK_FAILS(prt_transport_write(ctx, geo, nullptr), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK_FAILS(prt_transport_write(ctx, nullptr, dir.file("x.prtt").c_str()), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK_FAILS(prt_transport_write(ctx, geo, (dir.path + "/no/such/folder/x.prtt").c_str()), PRT_ERROR_IO, ctx);
  CHECK_FAILS(prt_transport_write(ctx, geo, dir.path.c_str()), PRT_ERROR_IO, ctx);  // a folder
  CHECK_FAILS(prt_transport_read(ctx, dir.path.c_str(), &out), PRT_ERROR_IO, ctx);
  CHECK_FAILS(prt_transport_read(ctx, "/no/such/x.prtt", &out), PRT_ERROR_IO, ctx);

  CHECK_FAILS(prt_transport_write_homework(ctx, nullptr, s, dir.file("t.txt").c_str()), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK_FAILS(prt_transport_write_homework(ctx, geo, nullptr, dir.file("t.txt").c_str()), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK_FAILS(prt_transport_write_homework(ctx, geo, s, nullptr), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK_FAILS(prt_transport_write_homework(ctx, rad, s, dir.file("t.txt").c_str()), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK(prt_transport_write_homework(ctx, geo, s, dir.file("t.txt").c_str()) == PRT_OK);
  CHECK(std::string(prt_last_error(ctx)).empty());

  prt_homework_scene hs = {sizeof hs};
  CHECK_FAILS(prt_homework_scene_read(ctx, nullptr, &hs), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK_FAILS(prt_homework_scene_read(ctx, "/no/such/prt.xml", &hs), PRT_ERROR_IO, ctx);
  CHECK_FAILS(prt_homework_scene_read(ctx, dir.path.c_str(), &hs), PRT_ERROR_IO, ctx);

  double rgb[27] = {0};
  CHECK_FAILS(prt_light_write(ctx, rgb, 2, (dir.path + "/no/such/light.txt").c_str()), PRT_ERROR_IO, ctx);
  REQUIRE(prt_light_write(ctx, rgb, 2, dir.file("light.txt").c_str()) == PRT_OK);
  int order = -1;
  double few[3];
  CHECK_FAILS(prt_light_read(ctx, dir.file("light.txt").c_str(), few, 3, &order), PRT_ERROR_INVALID_ARGUMENT, ctx);
  CHECK(order == 2);  // set even when the capacity is too small
  CHECK(prt_light_read(ctx, dir.file("light.txt").c_str(), nullptr, 0, &order) == PRT_OK);

  prt_transport_destroy(geo);
  prt_transport_destroy(rad);
  prt_scene_destroy(other);
  prt_scene_destroy(s);
}

TEST_CASE("misuse: the context's device and messages per context and per thread", "[misuse]") {
  prt_test::Context a, b;
  prt_device_info info = {sizeof info};
  CHECK_FAILS(prt_context_device(a, nullptr), PRT_ERROR_INVALID_ARGUMENT, a.ctx);
  prt_device_info small = {sizeof small - 1};
  CHECK_FAILS(prt_context_device(a, &small), PRT_ERROR_INVALID_ARGUMENT, a.ctx);
  // An error on one context leaves the other's message and the thread's alone.
  REQUIRE(prt_context_device(b, &info) == PRT_OK);
  double y[1];
  REQUIRE(prt_sh_eval(0, 0, 0, 1, y) == PRT_OK);
  CHECK_FALSE(std::string(prt_last_error(a)).empty());
  CHECK(std::string(prt_last_error(b)).empty());
  CHECK(std::string(prt_last_error(nullptr)).empty());
  REQUIRE(prt_context_device(a, &info) == PRT_OK);
  CHECK(std::string(prt_last_error(a)).empty());
}

TEST_CASE("overflow: sizes from views and files are checked before allocating", "[misuse][overflow]") {
  prt_test::Context ctx;
  std::vector<double> out(27);
  prt_project_desc d = {sizeof d};
  d.order = 2;
  float px[12] = {0};
  // width * height * 3 floats cannot be allocated: OVERFLOW before any pixel is read (the
  // pixels here are 4 floats: reading them would be caught by ASan).
  prt_image huge = {px, 1 << 30, 1 << 30, 3, 0};
  CHECK_FAILS(prt_env_project_latlong(ctx, &huge, &d, out.data()), PRT_ERROR_OVERFLOW, ctx);
  CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains("1073741824x1073741824"));
  prt_image small = {px, 1, 1, 3, 0};
  prt_image faces[6] = {small, small, small, small, small, huge};
  CHECK_FAILS(prt_env_project_cube(ctx, faces, &d, out.data()), PRT_ERROR_OVERFLOW, ctx);
  CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains("face negz"));
  prt_image wide = {px, std::numeric_limits<int>::max(), std::numeric_limits<int>::max(), 4, 0};
  CHECK_FAILS(prt_env_project_latlong(ctx, &wide, &d, out.data()), PRT_ERROR_OVERFLOW, ctx);
  // (height - 1) * row_stride does not fit in size_t.
  prt_image tall = {px, 1, 3, 1, std::numeric_limits<size_t>::max() & ~size_t(3)};
  CHECK_FAILS(prt_env_project_latlong(ctx, &tall, &d, out.data()), PRT_ERROR_OVERFLOW, ctx);

  // A Radiance header claiming 2e9 x 2e9 pixels, a transport header claiming 2^62 vertices of
  // order 64: OVERFLOW, read from 40 bytes.
  CHECK_FAILS(prt_env_project_file(ctx, prt_test::data_path("malformed/hdr_huge_size.hdr").c_str(), &d, out.data()),
              PRT_ERROR_OVERFLOW, ctx);
  prt_transport* t = nullptr;
  CHECK_FAILS(prt_transport_read(ctx, prt_test::data_path("malformed/prtt_huge_vertex_count.prtt").c_str(), &t),
              PRT_ERROR_OVERFLOW, ctx);
  CHECK(t == nullptr);
  // vertex_count * channels * (order+1)^2 * 4 bytes exactly past 2^64 (2^60 + 1 vertices, one
  // float each, would need 2^62 + 4 bytes: that fits; 2^62 vertices x 4225 x 3 do not).
  prt_test::TempDir dir("overflow");
  std::string header("PRTT", 4);
  auto u32 = [&](uint32_t v) { for (int i = 0; i < 4; ++i) header += char(v >> (8 * i)); };
  auto u64 = [&](uint64_t v) { for (int i = 0; i < 8; ++i) header += char(v >> (8 * i)); };
  u32(1), u32(0), u32(1), u64(uint64_t(1) << 62), u32(0), u32(0);
  prt_test::write_file(dir.file("x4.prtt"), header);
  CHECK_FAILS(prt_transport_read(ctx, dir.file("x4.prtt").c_str(), &t), PRT_ERROR_OVERFLOW, ctx);
  CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains("x 4 bytes"));
}
