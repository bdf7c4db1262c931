// Interreflection (conventions section 3, docs/oracles.md "Interreflection"): the V-groove
// closed form for B = 1, 2 and 5, the rho = 0 identity, monotone convergence, determinism with
// kept or re-traced hits.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <vector>

#include "bake/bake.hpp"
#include "prt.h"
#include "support.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;
const double kY00 = 0.5 / std::sqrt(kPi);

// An open V-groove of opening angle g: face A is z = 0, y = s >= 0, normal +z; face B is face A
// turned by g about the x axis (the crease), normal into the groove. Both are grids whose rows
// sit at s = 0, 1/2, 1, 2, 4, ... W, so probes near the crease have exact neighbours and the
// far rows (wrong because the faces end at W) get little of any probe's weight.
struct Groove {
  std::vector<float> p, n;
  std::vector<uint32_t> idx;
  std::vector<uint32_t> probes;  // vertices of face A at s in {1/2, 1, 2}, x in {-1, 0, 1}
  explicit Groove(double g, double W = 1024, double L = 1024) {
    std::vector<double> s = {0};
    for (double v = 0.5; v <= W; v *= 2) s.push_back(v);
    const std::vector<double> x = {-L, -64, -8, -2, -1, 0, 1, 2, 8, 64, L};
    for (int face = 0; face < 2; ++face) {
      const double cy = face == 0 ? 1 : std::cos(g), cz = face == 0 ? 0 : std::sin(g);
      const double ny = face == 0 ? 0 : std::sin(g), nz = face == 0 ? 1 : -std::cos(g);
      const uint32_t base = uint32_t(p.size() / 3);
      for (size_t i = 0; i < s.size(); ++i)
        for (size_t j = 0; j < x.size(); ++j) {
          p.insert(p.end(), {float(x[j]), float(s[i] * cy), float(s[i] * cz)});
          n.insert(n.end(), {0.0f, float(ny), float(nz)});
          if (face == 0 && (s[i] == 0.5 || s[i] == 1 || s[i] == 2) && std::abs(x[j]) <= 1)
            probes.push_back(uint32_t(p.size() / 3 - 1));
        }
      const uint32_t cols = uint32_t(x.size());
      for (uint32_t i = 0; i + 1 < s.size(); ++i)
        for (uint32_t j = 0; j + 1 < cols; ++j) {
          const uint32_t a = base + i * cols + j, b = a + 1, c = a + cols + 1, d = a + cols;
          idx.insert(idx.end(), {a, b, c, a, c, d});
        }
    }
  }
};

struct GrooveBake {
  prt_test::Context ctx;
  prt_scene* scene = nullptr;
  Groove groove;
  explicit GrooveBake(double g) : groove(g) {
    REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
    prt_mesh_desc d = {sizeof d};
    d.positions = groove.p.data();
    d.normals = groove.n.data();
    d.vertex_count = groove.p.size() / 3;
    d.indices = groove.idx.data();
    d.triangle_count = groove.idx.size() / 3;
    REQUIRE(prt_scene_add_mesh(scene, &d, nullptr) == PRT_OK);
    REQUIRE(prt_scene_commit(scene) == PRT_OK);
  }
  ~GrooveBake() { prt_scene_destroy(scene); }
  std::vector<float> run(const prt_bake_desc& d) { return prt_test::bake_floats(ctx, scene, d); }
  double probe_mean(const std::vector<float>& t, int coeffs = 1) const {
    double m = 0;
    for (uint32_t v : groove.probes) m += t[size_t(v) * size_t(coeffs)];
    return m / double(groove.probes.size());
  }
};

prt_bake_desc desc(int bounces, float rho, uint32_t samples) {
  prt_bake_desc d = {sizeof d};
  d.order = 0;
  d.type = PRT_TRANSPORT_INTERREFLECTED;
  d.bounces = bounces;
  d.samples = samples;
  d.sampler = PRT_SAMPLER_RANDOM;
  d.units = PRT_UNITS_GEOMETRIC;
  d.albedo[0] = d.albedo[1] = d.albedo[2] = rho;
  d.seed = 3;
  d.ray_offset = 1e-8f;  // 3e-5 absolute on this 2900-unit scene
  return d;
}

}  // namespace

TEST_CASE("V-groove interreflection matches rho c a sum (rho b)^j for B = 1, 2 and 5", "[interreflect][oracle]") {
  const double g = kPi / 2, rho = 0.8;
  const double a = (1 - std::cos(g)) / 2, b = (1 + std::cos(g)) / 2;
  GrooveBake gb(g);
  const uint32_t samples = 16384;
  for (int B : {1, 2, 5}) {
    const auto t = gb.run(desc(B, float(rho), samples));
    double series = 0;
    for (int j = 0; j <= B; ++j) series += std::pow(rho * b, j);
    // Geometric units: G00 = T00 pi / rho; the reflected radiance rho c a sum(...) of
    // oracles.md divided by rho c, times pi Y00 (the L00 of c is 2 sqrt(pi) c).
    const double expect = kPi * kY00 * a * series;
    const double mean = gb.probe_mean(t);
    // Each term is a Monte Carlo estimate from the same uniform samples: its standard error is
    // at most that of the direct term, 4 pi Y00 sqrt(1/6)/sqrt(N), times the term's weight
    // (rho b)^j; 4 of them, over the 9 probes. The finite faces (W = 1024, probes at s <= 2)
    // bias each term by ~s/W = 2e-3 of it.
    const double se = 4 * kPi * kY00 * std::sqrt(1.0 / 6.0) / std::sqrt(double(samples) * gb.groove.probes.size());
    const double tol = 4 * se * series + 2e-3 * expect;
    INFO("B = " << B << ": mean G00 " << mean << ", expected " << expect << " (tolerance " << tol << ")");
    CHECK(std::abs(mean - expect) < tol);
  }
}

TEST_CASE("rho = 0 gives the shadowed result exactly, and B = 0 is shadowed", "[interreflect]") {
  // rho = 0 through per-vertex albedo (an all-zero albedo in the descriptor means the default 1).
  const Groove groove(kPi / 3);
  const std::vector<float> black(groove.p.size(), 0.0f);
  prt_test::Context ctx;
  prt_scene* scene = nullptr;
  REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
  prt_mesh_desc m = {sizeof m};
  m.positions = groove.p.data();
  m.normals = groove.n.data();
  m.albedo = black.data();
  m.vertex_count = groove.p.size() / 3;
  m.indices = groove.idx.data();
  m.triangle_count = groove.idx.size() / 3;
  REQUIRE(prt_scene_add_mesh(scene, &m, nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(scene) == PRT_OK);
  auto run = [&](const prt_bake_desc& d) {
    prt_transport* t = nullptr;
    INFO(prt_last_error(ctx));
    REQUIRE(prt_bake(scene, &d, &t) == PRT_OK);
    prt_transport_info info = {sizeof info};
    REQUIRE(prt_transport_get(t, &info) == PRT_OK);
    std::vector<float> out(info.data, info.data + info.vertex_count * 9);
    prt_transport_destroy(t);
    return out;
  };
  auto shadowed = desc(0, 0.0f, 256);
  shadowed.type = PRT_TRANSPORT_SHADOWED;
  shadowed.order = 2;
  const auto s = run(shadowed);
  auto d = desc(3, 0.0f, 256);
  d.order = 2;
  const auto z = run(d);
  // Every bounce gathers rho/pi G = 0: G = G0 + 0, bit for bit.
  CHECK(std::memcmp(z.data(), s.data(), s.size() * sizeof(float)) == 0);
  d.bounces = 0;
  const auto b0 = run(d);
  CHECK(std::memcmp(b0.data(), s.data(), s.size() * sizeof(float)) == 0);
  prt_scene_destroy(scene);
}

TEST_CASE("each bounce adds less than the one before and T converges", "[interreflect]") {
  GrooveBake gb(kPi / 2);
  std::vector<double> means;
  for (int B = 0; B <= 6; ++B) means.push_back(gb.probe_mean(gb.run(desc(B, 0.7f, 1024))));
  for (int B = 1; B <= 6; ++B) {
    const double add = means[size_t(B)] - means[size_t(B) - 1];
    INFO("bounce " << B << " adds " << add);
    CHECK(add > 0);
    // The j-th term is the previous one times rho b = 0.35 in expectation; the same samples
    // estimate every term, so the ratio holds tightly.
    if (B >= 2) {
      const double prev_add = means[size_t(B) - 1] - means[size_t(B) - 2];
      CHECK(add < prev_add);
      CHECK(add / prev_add == Approx(0.35).epsilon(0.1));
    }
  }
}

TEST_CASE("an adaptive interreflection gathers the hits each vertex kept last, as a re-traced one does", "[interreflect][determinism]") {
  // Passes sample some vertices again: their earlier hits stay behind in the kept blocks until
  // the bounces copy the live ones onto the engine. Kept and re-traced hits give the same bytes.
  GrooveBake gb(kPi / 2);
  auto d = desc(2, 0.8f, 0);
  d.sampler = PRT_SAMPLER_DEFAULT;  // a hemisphere sampler: its replicates give the error
  d.target_error = 0.01;  // several passes: a pilot, then more samples where the error is
  d.min_samples = 64;
  prt_transport* t = nullptr;
  REQUIRE(prt_bake(gb.scene, &d, &t) == PRT_OK);
  prt_bake_stats st = {sizeof st};
  REQUIRE(prt_transport_stats(t, &st) == PRT_OK);
  prt_transport_destroy(t);
  CHECK(st.passes >= 2);  // some vertices were sampled again
  CHECK(st.samples_max > st.samples_min);
  const auto kept = gb.run(d);
  prt::set_hit_budget_for_tests(1);
  const auto retraced = gb.run(d);
  prt::set_hit_budget_for_tests(0);
  REQUIRE(kept.size() == retraced.size());
  CHECK(std::memcmp(kept.data(), retraced.data(), kept.size() * sizeof(float)) == 0);
}

TEST_CASE("interreflection is deterministic, with kept or re-traced hits, on 1 or 2 threads", "[interreflect][determinism]") {
  GrooveBake gb(kPi / 2);
  auto d = desc(3, 0.6f, 512);
  d.order = 2;
  d.units = PRT_UNITS_RADIANCE;
  d.albedo[0] = 0.9f, d.albedo[1] = 0.6f, d.albedo[2] = 0.3f;  // coloured: 3 channels
  const auto kept = gb.run(d);
  prt::set_hit_budget_for_tests(1);  // every chunk re-traced for every bounce
  const auto retraced = gb.run(d);
  prt::set_hit_budget_for_tests(0);
  REQUIRE(kept.size() == retraced.size());
  CHECK(std::memcmp(kept.data(), retraced.data(), kept.size() * sizeof(float)) == 0);
  CHECK(kept.size() == gb.groove.p.size() / 3 * 3 * 9);

  prt_context_desc cd = {sizeof cd};
  cd.threads = 1;
  prt_context* one = nullptr;
  REQUIRE(prt_context_create(&cd, &one) == PRT_OK);
  prt_scene* scene = nullptr;
  REQUIRE(prt_scene_create(one, &scene) == PRT_OK);
  prt_mesh_desc m = {sizeof m};
  m.positions = gb.groove.p.data();
  m.normals = gb.groove.n.data();
  m.vertex_count = gb.groove.p.size() / 3;
  m.indices = gb.groove.idx.data();
  m.triangle_count = gb.groove.idx.size() / 3;
  REQUIRE(prt_scene_add_mesh(scene, &m, nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(scene) == PRT_OK);
  prt_transport* t = nullptr;
  REQUIRE(prt_bake(scene, &d, &t) == PRT_OK);
  prt_transport_info info = {sizeof info};
  REQUIRE(prt_transport_get(t, &info) == PRT_OK);
  CHECK(std::memcmp(info.data, kept.data(), kept.size() * sizeof(float)) == 0);
  prt_transport_destroy(t);
  prt_scene_destroy(scene);
  prt_context_destroy(one);
}

TEST_CASE("Cornell box: MTL colours give three channels and the walls bleed onto the floor", "[interreflect][cornell]") {
  prt_test::Context ctx;
  prt_scene* scene = nullptr;
  REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
  INFO(prt_last_error(ctx));
  REQUIRE(prt_scene_load_mesh(scene, prt_test::source_path("data/scenes/cornell/cornell_box_tess.obj").c_str(), nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(scene) == PRT_OK);
  prt_bake_desc d = {sizeof d};
  d.order = 0;
  d.type = PRT_TRANSPORT_INTERREFLECTED;
  d.bounces = 2;
  d.samples = 256;
  d.seed = 1;
  prt_transport* t = nullptr;
  REQUIRE(prt_bake(scene, &d, &t) == PRT_OK);
  prt_transport_info info = {sizeof info};
  REQUIRE(prt_transport_get(t, &info) == PRT_OK);
  CHECK(info.channels == 3);
  // White floor vertices (y = 0) by the red wall (x > 456) and by the green wall (x < 100):
  // their red/green transport ratio leans towards the nearby wall. The direct term is grey
  // (the floor is white), so any lean comes from the bounces.
  prt_scene_data sd = {sizeof sd};
  REQUIRE(prt_scene_get_data(scene, &sd) == PRT_OK);
  double near_red[3] = {0, 0, 0}, near_green[3] = {0, 0, 0};
  int floor_vertices = 0;
  for (size_t v = 0; v < sd.vertex_count; ++v) {
    const float* p = sd.positions + 3 * v;
    if (std::abs(p[1]) > 1e-3f || sd.normals[3 * v + 1] < 0.99f) continue;  // the floor, facing up
    REQUIRE(sd.has_albedo[v] == 1);
    CHECK(sd.albedo[3 * v] == 1.0f);  // white Kd
    const float* t00 = info.data + v * 3;  // order 0: [v][c][0]
    if (p[0] > 456) for (int c = 0; c < 3; ++c) near_red[c] += t00[c];
    if (p[0] < 100) for (int c = 0; c < 3; ++c) near_green[c] += t00[c];
    ++floor_vertices;
  }
  REQUIRE(floor_vertices > 100);
  INFO("near the red wall R/G = " << near_red[0] / near_red[1] << ", near the green wall G/R = " << near_green[1] / near_green[0]);
  // A 2-bounce bleed from a wall of albedo (1,0,0) next to a floor of 1 adds several percent;
  // Monte Carlo noise in sums over ~100 vertices x 256 samples is well under 1%.
  CHECK(near_red[0] / near_red[1] > 1.05);
  CHECK(near_green[1] / near_green[0] > 1.05);
  prt_transport_destroy(t);
  prt_scene_destroy(scene);
}

// The Cornell box is open at z = 0 (its front wall is commented out): every bounce loses the
// light that leaves through the front. For a white enclosure of uniform radiosity the fraction
// that reaches the opening per bounce is A_open / A_inner = 3.03e5 / 1.93e6 = 0.157 (the front
// 556 x 548.8 against the walls, ceiling, floor and blocks), so the series decays by about
// 0.84 per bounce (measured 0.86, and the spectral radius of the sampled operator 0.866).
// The walls are separate quads that meet at right angles, so a corner vertex's ray origin (p +
// offset n) lies on the adjacent walls' planes, on their edges: Embree hit every one of its rays
// at t = 0, on the adjacent face's front or back, and the vertex gathered all of its bounce from
// the co-located corner of that face, which gathered all of its own from the first (rows of
// weight 1 between vertices 22 and 18, 21 and 2, 20 and 3: a closed loop at albedo 1, the
// ratio 0.9992 per bounce; 0.974 from bounce 8 to 32 at these settings). lib/trace now decides
// the faces the origin lies on itself (docs/conventions.md, "Faces at the origin").
TEST_CASE("An open box's bounce series decays geometrically: (c_32 / c_8)^(1/24) < 0.9", "[interreflect][cornell]") {
  prt_test::Context ctx;
  prt_scene* scene = nullptr;
  REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
  INFO(prt_last_error(ctx));
  REQUIRE(prt_scene_load_mesh(scene, prt_test::data_path("meshes/cornell_box.obj").c_str(), nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(scene) == PRT_OK);
  prt_bake_desc d = {sizeof d};
  d.order = 2;
  d.type = PRT_TRANSPORT_INTERREFLECTED;
  d.samples = 1024;
  d.seed = 1;
  // One seed, so every bake has the same hits and T_B - T_(B-1) is bounce B's term; c_B its
  // relative RMS, as Baker::series measures it.
  auto c = [&](int B) {
    d.bounces = B - 1;
    const std::vector<float> a = prt_test::bake_floats(ctx, scene, d);
    d.bounces = B;
    const std::vector<float> b = prt_test::bake_floats(ctx, scene, d);
    REQUIRE(a.size() == b.size());
    double diff = 0, total = 0;
    for (size_t i = 0; i < a.size(); ++i) diff += (double(b[i]) - a[i]) * (double(b[i]) - a[i]), total += double(b[i]) * b[i];
    return std::sqrt(diff / total);
  };
  const double c8 = c(8), c32 = c(32);
  const double r = std::pow(c32 / c8, 1.0 / 24);
  INFO("c_8 " << c8 << ", c_32 " << c32 << ", ratio per bounce " << r);
  CHECK(c8 > 0);
  CHECK(r < 0.9);   // 0.86 (about 1 - 0.157 at albedo 1); the corner loops gave 0.974 here
  CHECK(r > 0.75);  // and still an enclosure: most of the light stays for the next bounce
  // The back wall's corner vertex at (0, 548.8, 559.2) (22, normal -z) sees the room through
  // the quadrant of its hemisphere below the ceiling and right of the green wall, a quarter of
  // it cosine-weighted, of which the room blocks some (measured: 13% of its rays escape). Before,
  // every one of its rays was blocked at t = 0 and its shadowed T00 was 0.
  d.type = PRT_TRANSPORT_SHADOWED;
  d.bounces = 0;
  d.order = 0;
  int channels = 0;
  const std::vector<float> sh = prt_test::bake_floats(ctx, scene, d, &channels);
  const float t00 = sh[22 * size_t(channels)];  // order 0: [v][c][0]; white, rho = 1
  INFO("vertex 22's shadowed T00 " << t00 << " against " << kY00 << " unoccluded");
  CHECK(t00 > 0.05 * kY00);
  CHECK(t00 < 0.25 * kY00);  // at most the open quadrant
  prt_scene_destroy(scene);
}

// PRT_BOUNCES_AUTO against an enclosure whose infinite-bounce answer is known (issue: what the
// light requires, 3). Inside a sphere of radius R every point sees every area element dA of the
// sphere with the same form factor dA / (4 pi R^2). Cut a polar cap of half-angle c away (the
// opening, a fraction F = (1 - cos c)/2 of the sphere): under a constant environment each
// interior point receives the same direct light, T_0 = rho Y00 F (radiance units, k = 00), and
// each bounce gathers the mean of the last over the remaining fraction 1 - F:
// T_b = (rho (1 - F))^b T_0, so T = rho Y00 F / (1 - rho (1 - F)), a geometric series. The
// facets of the tessellated sphere (80 x 40) keep it to about 1%.
TEST_CASE("Bounces chosen for a spherical cavity reach the infinite sum", "[interreflect][oracle]") {
  const int rings = 40, segs = 80;
  const double cap = 50.0 * kPi / 180;  // the opening, about the +y pole
  prt_test::Builder cavity;
  // Rings from theta = cap to pi: the opening is the cap theta < cap; normals inward.
  for (int i = 0; i <= rings; ++i)
    for (int j = 0; j < segs; ++j) {
      const double t = cap + (kPi - cap) * i / rings, ph = 2 * kPi * j / segs;
      const double x = std::sin(t) * std::cos(ph), y = std::cos(t), z = std::sin(t) * std::sin(ph);
      cavity.vertex(x, y, z, -x, -y, -z);
    }
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segs; ++j) {
      const uint32_t a = uint32_t(i * segs + j), b = uint32_t(i * segs + (j + 1) % segs), c = a + segs, d = b + segs;
      cavity.tri(a, c, b);
      cavity.tri(b, c, d);
    }
  prt_test::Context ctx;
  prt_scene* s = prt_test::scene_of(ctx, {&cavity});
  const double F = (1 - std::cos(cap)) / 2;
  int last = 0;
  for (double rho : {0.3, 0.5, 0.9}) {
    prt_bake_desc d = {sizeof d};
    d.order = 0;
    d.type = PRT_TRANSPORT_INTERREFLECTED;
    d.bounces = PRT_BOUNCES_AUTO;
    d.target_error = 1e-2;
    d.albedo[0] = d.albedo[1] = d.albedo[2] = float(rho);
    prt_transport* t = nullptr;
    REQUIRE(prt_bake(s, &d, &t) == PRT_OK);
    prt_transport_info info = {sizeof info};
    REQUIRE(prt_transport_get(t, &info) == PRT_OK);
    prt_bake_stats st = {sizeof st};
    REQUIRE(prt_transport_stats(t, &st) == PRT_OK);
    // Away from the rim (the last ring rows and the bottom pole row are fine; the rim's vertices
    // see a polygonal opening).
    double mean = 0;
    size_t count = 0;
    for (int i = 4; i <= rings; ++i)
      for (int j = 0; j < segs; ++j) mean += info.data[size_t(i * segs + j)], ++count;
    mean /= double(count);
    const double exact = rho * kY00 * F / (1 - rho * (1 - F));
    // Bounces needed for a geometric tail r^(B+1)/(1-r) <= 1e-2 of the sum (r = rho (1 - F)).
    const double r = rho * (1 - F);
    INFO("rho " << rho << ": " << st.bounces << " bounces, tail " << st.bounce_tail << ", " << st.samples_mean << " samples, " << st.bake_seconds << " s, estimated error "
                << st.estimated_error << ", mean T00 " << mean << ", exact " << exact << ", r " << r);
    CHECK(std::abs(mean / exact - 1) <= 1e-2 + 1e-2);  // the target, plus the facets' ~1%
    CHECK(st.bounce_tail >= 0);
    CHECK(st.bounce_tail + st.estimated_error <= 1e-2);
    CHECK(st.bounces > last);  // a brighter cavity needs more bounces
    // The tail relative to the sum is r^(B+1): the estimate extrapolated from the last two
    // bounces matches it, the count reaches the target, and one bounce fewer would not have.
    CHECK(st.bounce_tail == Approx(std::pow(r, st.bounces + 1)).epsilon(0.1));
    CHECK(std::pow(r, st.bounces + 1) <= 1e-2);
    CHECK(std::pow(r, st.bounces) + st.estimated_error > 0.8e-2);
    last = st.bounces;
    prt_transport_destroy(t);
  }
  CHECK(last >= 12);  // rho = 0.9: r = 0.74, r^13 = 2e-2
  prt_scene_destroy(s);
}

TEST_CASE("PRT_BOUNCES_AUTO does no bounce where nothing is occluded or nothing reflects", "[interreflect]") {
  prt_test::Context ctx;
  prt_scene* s = prt_test::triangle_scene(ctx);
  prt_bake_desc d = {sizeof d};
  d.order = 2;
  d.type = PRT_TRANSPORT_INTERREFLECTED;
  d.bounces = PRT_BOUNCES_AUTO;
  d.target_error = 1e-2;
  prt_transport* t = nullptr;
  REQUIRE(prt_bake(s, &d, &t) == PRT_OK);
  prt_bake_stats st = {sizeof st};
  REQUIRE(prt_transport_stats(t, &st) == PRT_OK);
  CHECK(st.bounces == 0);
  CHECK(st.bounce_tail == 0);
  CHECK(st.rays == 0);  // every vertex of a lone triangle is exact
  prt_transport_destroy(t);
  // Without a target the count cannot be chosen.
  d.target_error = 0;
  CHECK(prt_bake(s, &d, &t) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(std::string(prt_last_error(ctx)).find("PRT_BOUNCES_AUTO") != std::string::npos);
  prt_scene_destroy(s);
}

TEST_CASE("prt bake --bounces auto chooses them with --target-error and reports the tail", "[interreflect][cli]") {
  prt_test::TempDir dir("bounces-auto");
  const std::string mesh = prt_test::data_path("meshes/cornell_box.obj"), env = prt_test::source_path("data/env/studio.exr");
  const auto r = prt_test::run_cli({"bake", "--mesh", mesh, "--env", env, "--type", "interreflected", "--bounces", "auto",
                                    "--target-error", "3e-2", "--albedo", "0.7", "--report", dir.file("r.json"), "-o",
                                    dir.path});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const std::string json = prt_test::read_file(dir.file("r.json"));
  INFO(json);
  CHECK(json.find("\"bounces\": 0,") == std::string::npos);  // the box is closed enough to need some
  CHECK(json.find("\"bounce_tail\": null") == std::string::npos);
  CHECK(json.find("\"bounce_tail\": ") != std::string::npos);
  // Without a target the count cannot be chosen: a clear error, nothing written.
  prt_test::TempDir empty("bounces-auto-bad");
  const auto bad = prt_test::run_cli({"bake", "--mesh", mesh, "--env", env, "--type", "interreflected", "--bounces",
                                      "auto", "-o", empty.path});
  CHECK(bad.exit_code == 1);
  CHECK(bad.err.find("PRT_BOUNCES_AUTO") != std::string::npos);
  CHECK_FALSE(prt_test::file_exists(empty.file("transport.txt")));
  const auto word = prt_test::run_cli({"bake", "--mesh", mesh, "--env", env, "--type", "interreflected", "--bounces",
                                       "many", "-o", empty.path});
  CHECK(word.exit_code != 0);
  CHECK(word.err.find("neither 0..64 nor auto") != std::string::npos);
}
