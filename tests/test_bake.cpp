// Transport bakes (conventions section 3) against closed forms (docs/oracles.md), through
// the public API, on real Embree and PoCL.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <vector>

#include "prt.h"
#include "support.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;
const double kY00 = 0.5 / std::sqrt(kPi);

using prt_test::Builder;
using prt_test::sphere;

struct Bake {
  prt_test::Context ctx;
  prt_scene* scene = nullptr;
  explicit Bake(const std::vector<const Builder*>& meshes) : scene(prt_test::scene_of(ctx, meshes)) {}
  ~Bake() { prt_scene_destroy(scene); }
  std::vector<float> run(const prt_bake_desc& d, int* channels = nullptr) {
    return prt_test::bake_floats(ctx, scene, d, channels);
  }
};

prt_bake_desc bake_desc(prt_transport_type type, uint32_t samples, int order = 2) {
  prt_bake_desc d = {sizeof d};
  d.order = order;
  d.type = type;
  d.samples = samples;
  d.units = PRT_UNITS_GEOMETRIC;
  d.seed = 1;
  return d;
}

// The standard error of a G00 estimate from N uniform sphere samples: the per-sample value is
// 4 pi Y00 V cos (or (1-V) cos for the control variate), whose second moment is at most
// (4 pi Y00)^2 E[cos^2; cos > 0] = (4 pi Y00)^2 / 6 over the sphere.
double g00_standard_error(double samples) { return 4 * kPi * kY00 * std::sqrt(1.0 / 6.0) / std::sqrt(samples); }

}  // namespace

TEST_CASE("convex sphere: shadowed equals unshadowed equals the closed form", "[bake]") {
  const Builder s = sphere(24, 48);
  Bake b({&s});
  const int n = 9;
  const auto closed = b.run(bake_desc(PRT_TRANSPORT_UNSHADOWED, 0));
  // Closed form: A_l Y_lm(n); G00 = pi Y00 at every vertex (the unoccluded mean of oracles.md).
  for (size_t v = 0; v < closed.size() / n; ++v) CHECK(closed[v * n] == Approx(kPi * kY00).epsilon(1e-6));

  auto d = bake_desc(PRT_TRANSPORT_SHADOWED, 256);
  d.estimator = PRT_ESTIMATOR_CONTROL_VARIATE;
  const auto cv = b.run(d);
  // No ray can hit, so the occluded part is exactly empty and the result is the closed form.
  CHECK(std::memcmp(cv.data(), closed.data(), closed.size() * sizeof(float)) == 0);

  d.estimator = PRT_ESTIMATOR_PLAIN;
  const auto plain = b.run(d);
  auto mc = bake_desc(PRT_TRANSPORT_UNSHADOWED, 256);
  mc.monte_carlo_unshadowed = 1;
  const auto mc_unshadowed = b.run(mc);
  // Every ray escapes: the plain shadowed estimate is the Monte Carlo unshadowed one, bit for bit.
  CHECK(std::memcmp(plain.data(), mc_unshadowed.data(), plain.size() * sizeof(float)) == 0);
  // And it estimates the closed form: mean over vertices of G00 within 4 standard errors.
  const size_t verts = plain.size() / n;
  double mean = 0;
  for (size_t v = 0; v < verts; ++v) mean += plain[v * n] / double(verts);
  CHECK(std::abs(mean - kPi * kY00) < 4 * g00_standard_error(256.0 * verts));
}

TEST_CASE("V-groove: visible fraction (1 - cos g)/2 on a face", "[bake][oracle]") {
  // Crease along x; face A is z = 0, y in [0, W], normal +z; face B is face A turned by the
  // opening angle g about x, normal pointing into the groove. Face A is a grid whose probe
  // vertices sit at distance d in {0.5, 1, 2} from the crease, near x = 0. Finite faces
  // (W = 1000, length 2000) bias the fraction by at most ~d/W = 2e-3 (the part of B beyond W
  // seen from d), below the Monte Carlo tolerance.
  for (double g_deg : {60.0, 90.0, 120.0}) {
    const double g = g_deg * kPi / 180, W = 1000, L = 1000;
    Builder a, bface;
    const double ys[] = {0, 0.5, 1, 2, W};
    const double xs[] = {-L, -1, 0, 1, L};
    for (double y : ys)
      for (double x : xs) a.vertex(x, y, 0, 0, 0, 1);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        const uint32_t v0 = uint32_t(i * 5 + j);
        a.tri(v0, v0 + 1, v0 + 6);
        a.tri(v0, v0 + 6, v0 + 5);
      }
    const double o[3] = {-L, 0, 0}, u[3] = {2 * L, 0, 0}, v[3] = {0, W * std::cos(g), W * std::sin(g)};
    const double nb[3] = {0, std::sin(g), -std::cos(g)};
    bface.quad(o, u, v, nb);
    Bake b({&a, &bface});
    for (prt_estimator est : {PRT_ESTIMATOR_PLAIN, PRT_ESTIMATOR_CONTROL_VARIATE}) {
      auto d = bake_desc(PRT_TRANSPORT_SHADOWED, 16384, 0);
      d.sampler = PRT_SAMPLER_RANDOM;
      d.estimator = est;
      d.ray_offset = float(1e-5 / 2828.0);  // 1e-5 absolute: height bias ~1e-5/d
      const auto t = b.run(d);
      double mean = 0;
      int probes = 0;
      for (int yi = 1; yi <= 3; ++yi)
        for (int xi = 1; xi <= 3; ++xi) mean += t[size_t(yi * 5 + xi)], ++probes;
      mean /= probes;
      const double expect = kPi * kY00 * (1 - std::cos(g)) / 2;
      INFO("g = " << g_deg << " estimator " << int(est) << ": mean G00 " << mean << " expected " << expect);
      CHECK(std::abs(mean - expect) < 4 * g00_standard_error(16384.0 * probes) + 2e-3 * kPi * kY00);
    }
  }
}

TEST_CASE("wall, open box and well: visible fractions of oracles.md", "[bake][oracle]") {
  const double big = 1000;
  auto check_fraction = [](Bake& b, uint32_t probe, double fraction, double bias, uint32_t samples = 65536) {
    auto d = bake_desc(PRT_TRANSPORT_SHADOWED, samples, 0);
    d.sampler = PRT_SAMPLER_STRATIFIED;
    d.ray_offset = float(1e-7);  // 3e-4 absolute at most: a height bias below 1e-3 at d = 1
    const auto t = b.run(d);
    const double expect = kPi * kY00 * fraction;
    INFO("G00 " << t[probe] << " expected " << expect);
    // Stratified sampling: its error is below the uniform-sampling standard error used here.
    CHECK(std::abs(t[probe] - expect) < 4 * g00_standard_error(samples) + bias * kPi * kY00);
  };
  SECTION("floor point at distance d from a wall of height h") {
    // The wall (x = 0, y in [-big, big], z in [0, h]) and the floor (z = 0) are both 1000 long,
    // so the ends bias the fraction by ~d/big = 1e-3.
    const double d = 1, h = 1.5;
    Builder floor, wall;
    const uint32_t probe = floor.vertex(d, 0, 0, 0, 0, 1);
    const uint32_t c0 = floor.vertex(0, -big, 0, 0, 0, 1), c1 = floor.vertex(big, -big, 0, 0, 0, 1);
    const uint32_t c2 = floor.vertex(big, big, 0, 0, 0, 1), c3 = floor.vertex(0, big, 0, 0, 0, 1);
    floor.tri(probe, c0, c1), floor.tri(probe, c1, c2), floor.tri(probe, c2, c3), floor.tri(probe, c3, c0);
    const double o[3] = {0, -big, 0}, u[3] = {0, 2 * big, 0}, v[3] = {0, 0, h}, n[3] = {1, 0, 0};
    wall.quad(o, u, v, n);
    Bake b({&floor, &wall});
    check_fraction(b, probe, (1 + d / std::sqrt(d * d + h * h)) / 2, 2e-3);
  }
  SECTION("centre of the floor of an open box") {
    const double a = 2, h = 1.25;
    Builder box;
    const uint32_t probe = box.vertex(0, 0, 0, 0, 0, 1);
    const double s = a / 2;
    const uint32_t f0 = box.vertex(-s, -s, 0, 0, 0, 1), f1 = box.vertex(s, -s, 0, 0, 0, 1);
    const uint32_t f2 = box.vertex(s, s, 0, 0, 0, 1), f3 = box.vertex(-s, s, 0, 0, 0, 1);
    box.tri(probe, f0, f1), box.tri(probe, f1, f2), box.tri(probe, f2, f3), box.tri(probe, f3, f0);
    const double walls[4][3][3] = {{{-s, -s, 0}, {a, 0, 0}, {0, 1, 0}}, {{s, -s, 0}, {0, a, 0}, {-1, 0, 0}},
                                   {{s, s, 0}, {-a, 0, 0}, {0, -1, 0}}, {{-s, s, 0}, {0, -a, 0}, {1, 0, 0}}};
    for (const auto& w : walls) {
      const double up[3] = {0, 0, h};
      box.quad(w[0], w[1], up, w[2]);
    }
    Bake b({&box});
    const double X = a / (2 * h), sx = X / std::sqrt(1 + X * X);
    check_fraction(b, probe, 4 / kPi * sx * std::atan(sx), 0.0);
  }
  SECTION("centre of the floor of a cylindrical well") {
    // 128 segments: the polygon's opening differs from the circle's by ~pi^2/(6*128^2) = 1e-4.
    const double R = 1, H = 0.8;
    const int K = 128;
    Builder well;
    const uint32_t probe = well.vertex(0, 0, 0, 0, 0, 1);
    for (int k = 0; k < K; ++k) well.vertex(R * std::cos(2 * kPi * k / K), R * std::sin(2 * kPi * k / K), 0, 0, 0, 1);
    for (int k = 0; k < K; ++k) well.tri(probe, uint32_t(1 + k), uint32_t(1 + (k + 1) % K));
    for (int k = 0; k < K; ++k) {
      const double f0 = 2 * kPi * k / K, f1 = 2 * kPi * (k + 1) / K, fm = (f0 + f1) / 2;
      const double o[3] = {R * std::cos(f0), R * std::sin(f0), 0};
      const double u[3] = {R * (std::cos(f1) - std::cos(f0)), R * (std::sin(f1) - std::sin(f0)), 0};
      const double v[3] = {0, 0, H}, n[3] = {-std::cos(fm), -std::sin(fm), 0};
      well.quad(o, u, v, n);
    }
    Bake b({&well});
    check_fraction(b, probe, R * R / (R * R + H * H), 2e-4, 16384);
  }
}

TEST_CASE("the same seed gives the same bytes on one thread or two - another seed differs", "[bake][determinism]") {
  const Builder s = sphere(8, 16);
  Builder floor;
  const double o[3] = {-3, -3, -1.2}, u[3] = {6, 0, 0}, v[3] = {0, 6, 0}, n[3] = {0, 0, 1};
  floor.quad(o, u, v, n);
  std::vector<float> results[3];
  for (int threads : {1, 2}) {
    prt_test::Context base;  // keeps PoCL warm; each run uses its own context
    prt_context_desc cd = {sizeof cd};
    cd.threads = threads;
    prt_context* ctx = nullptr;
    REQUIRE(prt_context_create(&cd, &ctx) == PRT_OK);
    prt_scene* scene = nullptr;
    REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
    for (const Builder* m : std::vector<const Builder*>{&s, &floor}) {
      const prt_mesh_desc d = m->desc();
      REQUIRE(prt_scene_add_mesh(scene, &d, nullptr) == PRT_OK);
    }
    REQUIRE(prt_scene_commit(scene) == PRT_OK);
    auto d = bake_desc(PRT_TRANSPORT_SHADOWED, 1000, 4);
    d.units = PRT_UNITS_RADIANCE;
    d.albedo[0] = d.albedo[1] = d.albedo[2] = 0.8f;
    for (uint64_t seed : {7ull, 8ull}) {
      d.seed = seed;
      prt_transport* t = nullptr;
      REQUIRE(prt_bake(scene, &d, &t) == PRT_OK);
      prt_transport_info info = {sizeof info};
      REQUIRE(prt_transport_get(t, &info) == PRT_OK);
      CHECK(info.channels == 1);  // grey albedo: one channel
      std::vector<float> r(info.data, info.data + info.vertex_count * 25);
      if (seed == 7) results[threads - 1] = r;
      else results[2] = r;
      prt_transport_destroy(t);
    }
    prt_scene_destroy(scene);
    prt_context_destroy(ctx);
  }
  REQUIRE(results[0].size() == results[1].size());
  CHECK(std::memcmp(results[0].data(), results[1].data(), results[0].size() * sizeof(float)) == 0);
  CHECK(std::memcmp(results[0].data(), results[2].data(), results[0].size() * sizeof(float)) != 0);
}

TEST_CASE("albedo: grey gives one channel scaled by rho/pi, coloured gives three", "[bake]") {
  const Builder s = sphere(6, 12);
  Bake b({&s});
  auto d = bake_desc(PRT_TRANSPORT_UNSHADOWED, 0);
  const auto g = b.run(d);
  d.units = PRT_UNITS_RADIANCE;
  d.albedo[0] = d.albedo[1] = d.albedo[2] = 0.5f;
  int channels = 0;
  const auto grey = b.run(d, &channels);
  CHECK(channels == 1);
  for (size_t i = 0; i < g.size(); ++i) CHECK(grey[i] == Approx(g[i] * 0.5 / kPi).margin(1e-7));
  d.albedo[0] = 0.9f, d.albedo[1] = 0.5f, d.albedo[2] = 0.1f;
  const auto rgb = b.run(d, &channels);
  CHECK(channels == 3);
  CHECK(rgb.size() == 3 * g.size());
  for (size_t v = 0; v < g.size() / 9; ++v)
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 9; ++k)
        CHECK(rgb[(v * 3 + c) * 9 + k] == Approx(g[v * 9 + k] * d.albedo[c] / kPi).margin(1e-7));
  d.albedo[1] = 1.5f;
  prt_transport* t = nullptr;
  CHECK(prt_bake(b.scene, &d, &t) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK_THAT(std::string(prt_last_error(b.ctx)), Catch::Contains("albedo[1]"));
}

TEST_CASE("bake misuse and cancellation", "[bake][errors]") {
  prt_test::Context ctx;
  prt_scene* scene = nullptr;
  REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
  prt_transport* t = nullptr;
  auto d = bake_desc(PRT_TRANSPORT_SHADOWED, 64);
  CHECK(prt_bake(scene, &d, &t) == PRT_ERROR_INVALID_ARGUMENT);  // not committed
  CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains("not committed"));
  CHECK(prt_scene_commit(scene) == PRT_ERROR_INVALID_ARGUMENT);  // no mesh
  const Builder s = sphere(6, 12);
  prt_mesh_desc md = s.desc();
  std::vector<uint32_t> bad_idx = s.idx;
  bad_idx[4] = 100000;
  md.indices = bad_idx.data();
  CHECK(prt_scene_add_mesh(scene, &md, nullptr) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains("index 100000 of triangle 1"));
  md = s.desc();
  std::vector<float> nan_p = s.p;
  nan_p[7] = NAN;
  md.positions = nan_p.data();
  CHECK(prt_scene_add_mesh(scene, &md, nullptr) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains("vertex 2"));
  md = s.desc();
  REQUIRE(prt_scene_add_mesh(scene, &md, nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(scene) == PRT_OK);
  CHECK(prt_scene_add_mesh(scene, &md, nullptr) == PRT_ERROR_INVALID_ARGUMENT);  // committed

  d.order = PRT_MAX_ORDER + 1;
  CHECK(prt_bake(scene, &d, &t) == PRT_ERROR_INVALID_ARGUMENT);
  d = bake_desc(PRT_TRANSPORT_SHADOWED, 64);
  d.sampler = prt_sampler(9);
  CHECK(prt_bake(scene, &d, &t) == PRT_ERROR_INVALID_ARGUMENT);
  d = bake_desc(PRT_TRANSPORT_SHADOWED, 64);
  d.size = sizeof(size_t) + 2;  // cuts `order` (sizes on a field boundary are accepted: [desc])
  CHECK(prt_bake(scene, &d, &t) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(t == nullptr);

  d = bake_desc(PRT_TRANSPORT_SHADOWED, 64);
  int calls = 0;
  d.progress = [](void* user, double) -> int { return ++*static_cast<int*>(user) >= 2; };
  d.progress_user = &calls;
  CHECK(prt_bake(scene, &d, &t) == PRT_ERROR_CANCELLED);
  CHECK(t == nullptr);
  CHECK(calls == 2);
  prt_scene_destroy(scene);
}

TEST_CASE("order 0, one sample, and the maximum order bake", "[bake][extremes]") {
  const Builder s = sphere(4, 8);
  Bake b({&s});
  auto d = bake_desc(PRT_TRANSPORT_SHADOWED, 1, 0);
  const auto one = b.run(d);
  for (float v : one) CHECK(std::isfinite(v));
  d = bake_desc(PRT_TRANSPORT_SHADOWED, 64, PRT_MAX_ORDER);
  const auto hi = b.run(d);
  CHECK(hi.size() == (s.p.size() / 3) * size_t(prt_sh_count(PRT_MAX_ORDER)));
  for (float v : hi) CHECK(std::isfinite(v));
}
