// Filtered transport with an honest error (issue 25 section 1; docs/accuracy.md section 7):
// prt_bake_desc.denoise = PRT_DENOISE_AUTO filters a per-vertex bake over its mesh and reports
// the filtered estimate's error, cross-validated from the bake's independent replicates. The
// checks are against high-sample references of the library's own (2^14 samples per vertex,
// another seed): their own error, ~(256 / 2^14)^0.75 = 4% of a 256-sample raw bake's, is taken
// out of each measured squared error with the reference's own variance estimate.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "bake/denoise.hpp"
#include "prt.h"
#include "scene/scene.hpp"
#include "support.hpp"

namespace {

using prt_test::Baked;

// Without the context at hand a failure shows the status alone (prt_last_error(NULL) is the thread's).
Baked bake(prt_scene* scene, const prt_bake_desc& d) { return prt_test::bake_with_errors(nullptr, scene, d); }

prt_scene* load(prt_context* ctx, const std::string& rel) { return prt_test::mesh_scene(ctx, rel); }

prt_bake_desc shadowed(uint32_t samples, prt_denoise denoise) {
  prt_bake_desc d = prt_test::shadowed_geometric(samples);
  d.denoise = denoise;
  return d;
}

// The true squared error of b against ref over the rows listed (all when empty), less ref's own
// estimated variance; and the squared norm of ref.
struct Error {
  double err2 = 0, norm2 = 0, est2 = 0;  // est2: b's own estimate over the same rows
  double rel() const { return std::sqrt(std::max(0.0, err2) / norm2); }
  double est() const { return std::sqrt(est2 / norm2); }
};
Error error_of(const Baked& b, const Baked& ref, const std::vector<size_t>& vertices, size_t row) {
  Error e;
  auto add = [&](size_t v) {
    for (size_t k = 0; k < row; ++k) {
      const size_t j = v * row + k;
      const double d = double(b.data[j]) - ref.data[j];
      e.err2 += d * d - double(ref.se[j]) * ref.se[j];
      e.norm2 += double(ref.data[j]) * ref.data[j];
      e.est2 += double(b.se[j]) * b.se[j];
    }
  };
  if (vertices.empty())
    for (size_t v = 0; v < b.data.size() / row; ++v) add(v);
  else
    for (size_t v : vertices) add(v);
  return e;
}


// A grid of (cells + 1)^2 vertices o + s u + t v, s, t in [0, 1], normal nrm, into b.
void grid(prt_test::Builder& b, const double o[3], const double u[3], const double v[3], const double nrm[3],
          int cells) {
  const uint32_t first = uint32_t(b.p.size() / 3);
  for (int j = 0; j <= cells; ++j)
    for (int i = 0; i <= cells; ++i) {
      const double s = double(i) / cells, t = double(j) / cells;
      b.vertex(o[0] + s * u[0] + t * v[0], o[1] + s * u[1] + t * v[1], o[2] + s * u[2] + t * v[2], nrm[0], nrm[1],
               nrm[2]);
    }
  auto at = [&](int i, int j) { return first + uint32_t(j * (cells + 1) + i); };
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < cells; ++i) {
      b.tri(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      b.tri(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
}

// A floor [-1, 1]^2 (z = 0, 48 x 48 cells) with a box [-0.25, 0.25]^2 x [0, 0.5] standing on it
// (its 4 walls and top, 12 x 12 cells each, normals per face): a contact shadow on the floor
// around the box's foot, and a crease where each wall meets the floor, whose bottom-row vertices
// are co-located with floor vertices of another normal.
struct BoxScene {
  prt_test::Builder floor, box;
  prt_scene* scene = nullptr;
  std::vector<size_t> crease;  // the floor vertices within 2 cells of the foot, the walls' bottom 2 rows
  explicit BoxScene(prt_context* ctx) {
    const double fo[3] = {-1, -1, 0}, fu[3] = {2, 0, 0}, fv[3] = {0, 2, 0}, up[3] = {0, 0, 1};
    grid(floor, fo, fu, fv, up, 48);
    const double h = 0.25, z = 0.5;
    struct Face {
      double o[3], u[3], v[3], n[3];
    };
    const Face faces[5] = {{{h, -h, 0}, {0, 2 * h, 0}, {0, 0, z}, {1, 0, 0}},
                           {{-h, h, 0}, {0, -2 * h, 0}, {0, 0, z}, {-1, 0, 0}},
                           {{h, h, 0}, {-2 * h, 0, 0}, {0, 0, z}, {0, 1, 0}},
                           {{-h, -h, 0}, {2 * h, 0, 0}, {0, 0, z}, {0, -1, 0}},
                           {{-h, -h, z}, {2 * h, 0, 0}, {0, 2 * h, 0}, {0, 0, 1}}};
    for (const Face& f : faces) grid(box, f.o, f.u, f.v, f.n, 12);
    scene = prt_test::scene_of(ctx, {&floor, &box});
    const size_t nf = floor.p.size() / 3;
    const double cell = 2.0 / 48;
    for (size_t i = 0; i < nf; ++i) {
      const double x = std::abs(floor.p[3 * i]), y = std::abs(floor.p[3 * i + 1]);
      const double out = std::max(x, y) - h;  // the distance outside the foot (max norm)
      if (out >= -1e-6 && out <= 2 * cell + 1e-6) crease.push_back(i);
    }
    for (size_t i = 0; i < box.p.size() / 3; ++i)
      if (box.p[3 * i + 2] <= 2 * z / 12 + 1e-6 && box.n[3 * i + 2] == 0) crease.push_back(nf + i);
  }
  ~BoxScene() { prt_scene_destroy(scene); }
};

// The honesty check of one scene at n samples: the filtered bake's true error (against ref) is
// within 1.5x of its estimate both ways (the bar docs/accuracy.md sets for the raw estimate), and
// below the raw bake's true error at the same rays.
void check_honest(prt_scene* s, const Baked& ref, uint32_t n, const char* name) {
  prt_bake_desc d = shadowed(n, PRT_DENOISE_OFF);
  const Baked raw = bake(s, d);
  d.denoise = PRT_DENOISE_AUTO;
  const Baked f = bake(s, d);
  const Error er = error_of(raw, ref, {}, 9), ef = error_of(f, ref, {}, 9);
  INFO(name << " at " << n << " samples: raw true " << er.rel() << " est " << raw.stats.estimated_error
            << "; filtered true " << ef.rel() << " est " << f.stats.estimated_error << " (raw est "
            << f.stats.estimated_error_raw << ")");
  CHECK(f.stats.rays == raw.stats.rays);  // the same samples
  CHECK(f.stats.estimated_error_raw == Approx(raw.stats.estimated_error).epsilon(1e-6));
  CHECK(ef.rel() < 1.5 * f.stats.estimated_error);
  CHECK(f.stats.estimated_error < 1.5 * ef.rel());
  CHECK(ef.rel() < er.rel());
  CHECK(f.stats.estimated_error < f.stats.estimated_error_raw);
  // Per vertex, its std_error (the filtered variance and a share of its region's bias): as
  // tests/test_accuracy.cpp asks of the raw estimate, at least 90% of the vertices with an
  // estimate have a true error under 3x it (measured 98-99.7%).
  size_t ok = 0, with = 0;
  for (size_t v = 0; v < f.data.size() / 9; ++v) {
    double e = 0, se = 0;
    for (size_t k = 0; k < 9; ++k)
      e += (double(f.data[v * 9 + k]) - ref.data[v * 9 + k]) * (double(f.data[v * 9 + k]) - ref.data[v * 9 + k]),
          se += double(f.se[v * 9 + k]) * f.se[v * 9 + k];
    if (se == 0) continue;
    ++with;
    ok += std::sqrt(e) <= 3 * std::sqrt(se) ? 1 : 0;
  }
  INFO(ok << " of " << with << " vertices within 3x their own estimate");
  CHECK(double(ok) >= 0.9 * double(with));
}

}  // namespace

TEST_CASE("denoise: the filtered error estimate is honest on bunny_5k", "[denoise][opencl]") {
  prt_test::Context ctx;
  prt_scene* s = load(ctx, "meshes/bunny_5k.obj");
  prt_bake_desc rd = shadowed(1u << 14, PRT_DENOISE_OFF);
  rd.seed = 99;  // independent of the bakes checked
  const Baked ref = bake(s, rd);
  check_honest(s, ref, 64, "bunny_5k");
  check_honest(s, ref, 256, "bunny_5k");
  prt_scene_destroy(s);
}

TEST_CASE("denoise: honest on a floor with a box, and no blur across its contact shadow and crease",
          "[denoise][opencl]") {
  prt_test::Context ctx;
  BoxScene b(ctx);
  prt_bake_desc rd = shadowed(1u << 14, PRT_DENOISE_OFF);
  rd.seed = 99;
  const Baked ref = bake(b.scene, rd);
  check_honest(b.scene, ref, 64, "floor and box");
  check_honest(b.scene, ref, 256, "floor and box");
  // The crease's vertices: the filtered error there is not worse than the raw error by more than
  // 2 standard errors of the raw squared error (a sum of squared normal errors: variance
  // 2 sum var^2 over its values, from the raw bake's own variances).
  for (uint32_t n : {64u, 256u}) {
    prt_bake_desc d = shadowed(n, PRT_DENOISE_OFF);
    const Baked raw = bake(b.scene, d);
    d.denoise = PRT_DENOISE_AUTO;
    const Baked f = bake(b.scene, d);
    const Error er = error_of(raw, ref, b.crease, 9), ef = error_of(f, ref, b.crease, 9);
    double v4 = 0;
    for (size_t v : b.crease)
      for (size_t k = 0; k < 9; ++k) v4 += std::pow(double(raw.se[v * 9 + k]), 4);
    const double se = std::sqrt(2 * v4);
    INFO(n << " samples, " << b.crease.size() << " crease vertices: raw err^2 " << er.err2 << " +- " << se
           << ", filtered " << ef.err2 << " (filtered est " << ef.est2 << ")");
    CHECK(ef.err2 <= er.err2 + 2 * se);
  }
}

TEST_CASE("denoise: a target-error bake stops on the filtered estimate", "[denoise][opencl]") {
  prt_test::Context ctx;
  BoxScene b(ctx);
  prt_bake_desc rd = shadowed(1u << 14, PRT_DENOISE_OFF);
  rd.seed = 99;
  const Baked ref = bake(b.scene, rd);
  for (double target : {2e-2, 5e-3}) {
    prt_bake_desc d = shadowed(0, PRT_DENOISE_OFF);
    d.target_error = target;
    const Baked raw = bake(b.scene, d);
    d.denoise = PRT_DENOISE_AUTO;
    const Baked f = bake(b.scene, d);
    const Error er = error_of(raw, ref, {}, 9), ef = error_of(f, ref, {}, 9);
    INFO("target " << target << ": raw true " << er.rel() << " est " << raw.stats.estimated_error << " in "
                   << raw.stats.rays << " rays; filtered true " << ef.rel() << " est " << f.stats.estimated_error
                   << " (raw est " << f.stats.estimated_error_raw << ") in " << f.stats.rays << " rays, "
                   << f.stats.passes << " passes");
    CHECK(f.stats.estimated_error <= target);
    CHECK(ef.rel() <= 1.25 * target);  // docs/accuracy.md's bar for the raw target bake
    CHECK(f.stats.estimated_error_raw >= f.stats.estimated_error);
    CHECK(f.stats.rays < raw.stats.rays);
  }
}

TEST_CASE("denoise: off by default, and refused where it does not apply", "[denoise]") {
  prt_test::Context ctx;
  prt_scene* s = prt_test::triangle_scene(ctx);
  prt_bake_desc d = shadowed(64, PRT_DENOISE_OFF);
  prt_bake_desc old = d;
  old.size = offsetof(prt_bake_desc, denoise);  // an older caller: denoise reads as off
  old.denoise = PRT_DENOISE_AUTO;
  CHECK(prt_test::bake_floats(ctx, s, d) == prt_test::bake_floats(ctx, s, old));
  prt_transport* t = nullptr;
  d.denoise = prt_denoise(7);
  CHECK(prt_bake(s, &d, &t) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK_THAT(prt_last_error(ctx), Catch::Contains("denoise"));
  d.denoise = PRT_DENOISE_AUTO;
  d.sampler = PRT_SAMPLER_STRATIFIED;
  CHECK(prt_bake(s, &d, &t) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK_THAT(prt_last_error(ctx), Catch::Contains("independent replicates"));
  d.sampler = PRT_SAMPLER_DEFAULT;
  d.type = PRT_TRANSPORT_INTERREFLECTED;
  d.bounces = 1;
  CHECK(prt_bake(s, &d, &t) == PRT_ERROR_UNSUPPORTED);
  d.type = PRT_TRANSPORT_SHADOWED;
  d.bounces = 0;
  // The closed form has nothing to filter: the same bytes.
  d.type = PRT_TRANSPORT_UNSHADOWED;
  d.bounces = 0;
  prt_bake_desc off = d;
  off.denoise = PRT_DENOISE_OFF;
  CHECK(prt_test::bake_floats(ctx, s, d) == prt_test::bake_floats(ctx, s, off));
  prt_scene_destroy(s);
}

// Unshadowed by sampling has a closed form to compare with: its Monte Carlo residual is noise
// alone, which the filter takes out at every bandwidth without bias.
TEST_CASE("denoise: monte_carlo_unshadowed against the closed form", "[denoise][opencl]") {
  prt_test::Context ctx;
  prt_scene* s = load(ctx, "meshes/bunny_5k.obj");
  prt_bake_desc cd = shadowed(0, PRT_DENOISE_OFF);
  cd.type = PRT_TRANSPORT_UNSHADOWED;
  Baked exact;
  {
    prt_transport* t = nullptr;
    REQUIRE(prt_bake(s, &cd, &t) == PRT_OK);
    prt_transport_info info = {sizeof info};
    REQUIRE(prt_transport_get(t, &info) == PRT_OK);
    exact.data.assign(info.data, info.data + info.vertex_count * 9);
    exact.se.assign(exact.data.size(), 0.0f);
    prt_transport_destroy(t);
  }
  prt_bake_desc d = cd;
  d.monte_carlo_unshadowed = 1;
  d.samples = 64;
  const Baked raw = bake(s, d);
  d.denoise = PRT_DENOISE_AUTO;
  const Baked f = bake(s, d);
  const Error er = error_of(raw, exact, {}, 9), ef = error_of(f, exact, {}, 9);
  INFO("raw true " << er.rel() << " est " << raw.stats.estimated_error << "; filtered true " << ef.rel() << " est "
                   << f.stats.estimated_error);
  CHECK(ef.rel() < 1.5 * f.stats.estimated_error);
  CHECK(f.stats.estimated_error < 1.5 * ef.rel());
  CHECK(ef.rel() < 0.5 * er.rel());
  prt_scene_destroy(s);
}

TEST_CASE("denoise: prt bake --denoise auto reports both estimates, its refusals name the option", "[denoise][cli]") {
  prt_test::TempDir dir("dn");
  const std::string bunny = prt_test::data_path("meshes/bunny_5k.obj"), studio = prt_test::source_path("data/env/studio.exr");
  auto args = [&](std::vector<std::string> more) {
    std::vector<std::string> a = {"bake", "--mesh", bunny, "--env", studio, "-o", dir.path};
    a.insert(a.end(), more.begin(), more.end());
    return a;
  };
  auto r = prt_test::run_cli(args({"--samples", "64", "--denoise", "auto", "--report", dir.file("r.json")}));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.err, Catch::Contains(" filtered (") && Catch::Contains(" raw)"));
  const std::string json = prt_test::read_file(dir.file("r.json"));
  CHECK_THAT(json, Catch::Contains("\"denoise\": \"auto\"") && Catch::Contains("\"estimated_error_raw\": "));
  r = prt_test::run_cli(args({"--samples", "64", "--report", dir.file("off.json")}));
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(prt_test::read_file(dir.file("off.json")), Catch::Contains("\"denoise\": \"off\""));
  r = prt_test::run_cli(args({"--type", "unshadowed", "--denoise", "auto"}));
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.err, Catch::Contains("--denoise auto filters shadowed transport only"));
  r = prt_test::run_cli(args({"--denoise", "on"}));
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.err, Catch::Contains("--denoise: 'on' is not auto or off"));
  r = prt_test::run_cli(args({"--sampler", "stratified", "--denoise", "auto"}));
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.err, Catch::Contains("independent replicates"));
}

TEST_CASE("denoise: the same bytes on one thread and on three", "[denoise]") {
  std::vector<float> data[2], se[2];
  for (int i = 0; i < 2; ++i) {
    prt_context_desc cd = {sizeof cd};
    cd.threads = i == 0 ? 1 : 3;
    cd.device = std::getenv("PRT_DEVICE");
    prt_context* ctx = nullptr;
    REQUIRE(prt_context_create(&cd, &ctx) == PRT_OK);
    prt_scene* s = load(ctx, "meshes/teapot_1k.obj");
    prt_bake_desc d = shadowed(0, PRT_DENOISE_AUTO);
    d.target_error = 1e-2;
    const Baked b = bake(s, d);
    data[i] = b.data, se[i] = b.se;
    prt_scene_destroy(s);
    prt_context_destroy(ctx);
  }
  CHECK(data[0] == data[1]);
  CHECK(se[0] == se[1]);
}

// Texel bakes (issue 25 section 2): the texels' neighbours are their atlas neighbours (but across
// a chart's seam). A floor of 8 x 8 cells with UVs over the unit square, the box on it as an
// occluder without UVs, a 48 x 48 atlas: the same honesty check as the vertices'.
TEST_CASE("denoise: a texel bake of the floor, honest and below the raw error", "[denoise][texels][opencl]") {
  prt_test::Context ctx;
  BoxScene b(ctx);  // for its box
  prt_test::Builder floor;
  const double fo[3] = {-1, -1, 0}, fu[3] = {2, 0, 0}, fv[3] = {0, 2, 0}, up[3] = {0, 0, 1};
  grid(floor, fo, fu, fv, up, 8);
  std::vector<float> uv;
  for (size_t i = 0; i < floor.p.size() / 3; ++i) uv.push_back((floor.p[3 * i] + 1) / 2), uv.push_back((floor.p[3 * i + 1] + 1) / 2);
  prt_scene* s = nullptr;
  REQUIRE(prt_scene_create(ctx, &s) == PRT_OK);
  prt_mesh_desc fd = floor.desc();
  fd.uv = uv.data();
  REQUIRE(prt_scene_add_mesh(s, &fd, nullptr) == PRT_OK);
  const prt_mesh_desc bd = b.box.desc();
  REQUIRE(prt_scene_add_mesh(s, &bd, nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(s) == PRT_OK);
  prt_texel_desc td = {sizeof td};
  td.width = td.height = 48;
  td.gutter = PRT_GUTTER_NONE;
  auto texels = [&](prt_bake_desc d) {
    prt_transport* t = nullptr;
    INFO(prt_last_error(ctx));
    REQUIRE(prt_bake_texels(s, &d, &td, &t) == PRT_OK);
    prt_transport_info info = {sizeof info};
    REQUIRE(prt_transport_get(t, &info) == PRT_OK);
    Baked out;
    const size_t n = info.vertex_count * 9;
    out.data.assign(info.data, info.data + n);
    out.se.assign(info.std_error, info.std_error + n);
    REQUIRE(prt_transport_stats(t, &out.stats) == PRT_OK);
    prt_transport_destroy(t);
    return out;
  };
  prt_bake_desc rd = shadowed(1u << 14, PRT_DENOISE_OFF);
  rd.seed = 99;
  const Baked ref = texels(rd);
  for (uint32_t n : {64u, 256u}) {
    prt_bake_desc d = shadowed(n, PRT_DENOISE_OFF);
    const Baked raw = texels(d);
    d.denoise = PRT_DENOISE_AUTO;
    const Baked f = texels(d);
    const Error er = error_of(raw, ref, {}, 9), ef = error_of(f, ref, {}, 9);
    INFO("texels at " << n << " samples: raw true " << er.rel() << " est " << raw.stats.estimated_error
                      << "; filtered true " << ef.rel() << " est " << f.stats.estimated_error);
    CHECK(ef.rel() < 1.5 * f.stats.estimated_error);
    CHECK(f.stats.estimated_error < 1.5 * ef.rel());
    CHECK(ef.rel() < er.rel());
  }
  prt_scene_destroy(s);
}

// The translation from the half to the full estimate (docs/accuracy.md section 7), on synthetic
// replicates with a known truth: a 41 x 41 grid whose residual is a ramp with a step (a
// shadow's edge) down its middle, plus independent normal noise per replicate, 40 draws. At
// every fixed linear bandwidth the mean cross-validated estimate of |F(T^) - T|^2 equals the mean
// true value within 4 standard errors of the difference (its own spread over the draws), while
// the half's error (the same sum untranslated: bias^2 + the variance of F(X), twice F(T^)'s) is
// above it by more than that. A ranged candidate's translation is approximate and conservative
// (denoise.cpp): here 1.26-1.31x. With the candidates chosen per vertex (from the neighbours'
// risks, not the vertex's own: with its own in the sum the choice followed its noise and the
// estimate came out at 0.72 of the truth here, where the filter cuts the error 6x) the reported
// estimate is within [0.9, 1.35] of the truth (measured 1.24 with the ranged candidates, 0.99
// with the linear ones alone, the difference then -0.17 +- 0.23).
TEST_CASE("denoise: the cross-validated error of the full estimate, on synthetic replicates", "[denoise]") {
  prt_scene s(nullptr);
  const int m = 41;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < m; ++i)
      s.positions.insert(s.positions.end(), {float(i), float(j), 0.0f}),
          s.normals.insert(s.normals.end(), {0.0f, 0.0f, 1.0f});
  for (int j = 0; j + 1 < m; ++j)
    for (int i = 0; i + 1 < m; ++i) {
      const uint32_t a = uint32_t(j * m + i), b = a + 1, c = a + uint32_t(m), d = c + 1;
      s.triangles.insert(s.triangles.end(), {a, b, d, a, d, c});
    }
  const size_t n = size_t(m) * m, R = 4;
  prt::bake_detail::Denoiser dn(s, 0, n, 2);
  std::vector<double> truth(n);
  for (size_t v = 0; v < n; ++v) truth[v] = 0.02 * double(v % m) + (v % m < m / 2 ? 0.0 : 1.0);
  std::vector<uint8_t> exact(n, 0);
  std::vector<double> weight(n, 1.0);
  std::vector<double> mean_true(prt::bake_detail::kDenoiseCandidates + 1);  // [force + 1]
  for (int force = -1; force < prt::bake_detail::kDenoiseCandidates; ++force) {
    std::mt19937_64 rng(5);
    std::normal_distribution<double> noise(0.0, 0.3);
    const int draws = 40;
    double est = 0, half = 0, truth2 = 0, reported = 0;
    std::vector<double> diff, hdiff;
    for (int t = 0; t < draws; ++t) {
      std::vector<float> rep(n * R);
      for (size_t v = 0; v < n; ++v)
        for (size_t r = 0; r < R; ++r) rep[v * R + r] = float(truth[v] + noise(rng));
      prt::bake_detail::DenoiseInput in;
      in.count = n, in.coeffs = 1, in.replicates = R, in.rep = rep.data(), in.exact = exact.data();
      in.weight = weight.data(), in.force = force;
      const prt::bake_detail::DenoiseResult res = dn.apply(in);
      double e = 0;
      for (size_t v = 0; v < n; ++v) e += (res.residual[v] - truth[v]) * (res.residual[v] - truth[v]);
      est += res.cv_error2, half += res.cv_error2 + res.variance2, truth2 += e, reported += res.error2_sum;
      diff.push_back(res.cv_error2 - e), hdiff.push_back(res.cv_error2 + res.variance2 - e);
    }
    auto se = [&](const std::vector<double>& x) {
      double mean = 0, v = 0;
      for (double y : x) mean += y / draws;
      for (double y : x) v += (y - mean) * (y - mean) / (draws - 1);
      return std::make_pair(mean, std::sqrt(v / draws));
    };
    const auto [d, dse] = se(diff);
    const auto [h, hse] = se(hdiff);
    mean_true[size_t(force + 1)] = truth2 / draws;
    INFO("bandwidth " << force << ": mean true " << truth2 / draws << ", estimated " << est / draws << " (difference "
                      << d << " +- " << dse << "), reported " << reported / draws << ", the half's " << half / draws
                      << " (+" << h << " +- " << hse << ")");
    if (force >= 0 && prt::bake_detail::kDenoiseRange[force] == 0) {
      CHECK(std::abs(d) <= 4 * dse);  // linear: the translation is exact in expectation
      if (force > 0) CHECK(h > 4 * hse);
    } else if (force >= 0) {
      // Ranged: approximate, and conservative (denoise.cpp's top): measured 1.26-1.31x; never
      // below the truth by more than 4 standard errors, and within the 1.5x.
      CHECK(d >= -4 * dse);
      CHECK(est / truth2 <= 1.5);
    } else {
      // The chosen mix (linear and ranged): measured 1.24 (0.99 with linear candidates alone).
      CHECK(reported / truth2 >= 0.9);
      CHECK(reported / truth2 <= 1.35);
    }
  }
  // The ranged candidates keep the step: the chosen mix's true squared error is under half the
  // best linear bandwidth's (measured 3.5 against 10.3; with the linear candidates alone the mix's
  // was 6.3, and this fails).
  double best_linear = INFINITY;
  for (int c = 1; c < prt::bake_detail::kDenoiseCandidates; ++c)
    if (prt::bake_detail::kDenoiseRange[c] == 0) best_linear = std::min(best_linear, mean_true[size_t(c + 1)]);
  INFO("the chosen mix " << mean_true[0] << ", the best linear bandwidth " << best_linear);
  CHECK(mean_true[0] < 0.5 * best_linear);
}

namespace {

// Two m x m grids of s (vertices [0, m^2) and [m^2, 2 m^2)) with noiseless residuals 0 and 1,
// filtered at the widest bandwidth.
prt::bake_detail::DenoiseResult two_grids_filtered(const prt_scene& s, int m) {
  const size_t n = 2 * size_t(m) * m, R = 4;
  prt::bake_detail::Denoiser dn(s, 0, n, 1);
  std::vector<float> rep(n * R);
  for (size_t v = 0; v < n; ++v)
    for (size_t r = 0; r < R; ++r) rep[v * R + r] = v < size_t(m) * m ? 0.0f : 1.0f;
  std::vector<uint8_t> exact(n, 0);
  std::vector<double> weight(n, 1.0);
  prt::bake_detail::DenoiseInput in;
  in.count = n, in.coeffs = 1, in.replicates = R, in.rep = rep.data(), in.exact = exact.data(), in.weight = weight.data();
  in.force = prt::bake_detail::kDenoiseCandidates - 1;
  return dn.apply(in);
}

}  // namespace

// Never across a normal discontinuity: a floor (normal +z) and a wall (normal +x) meeting at a
// crease whose vertices are split, co-located pairs of the two normals. Even at the widest
// bandwidth no floor vertex takes anything from the wall (their residuals 0 and 1, noiseless):
// the co-located vertices are one point of the surface only for neighbours of the same normal.
TEST_CASE("denoise: the filter never crosses a crease of co-located vertices", "[denoise]") {
  prt_scene s(nullptr);
  const int m = 9;
  auto add = [&](float x, float y, float z, float nx, float nz) {
    s.positions.insert(s.positions.end(), {x, y, z});
    s.normals.insert(s.normals.end(), {nx, 0.0f, nz});
  };
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < m; ++i) add(float(i), float(j), 0.0f, 0.0f, 1.0f);  // the floor, x in [0, 8]
  for (int j = 0; j < m; ++j)
    for (int k = 0; k < m; ++k) add(8.0f, float(j), float(k), -1.0f, 0.0f);  // the wall at x = 8, facing -x
  auto quads = [&](uint32_t first) {
    for (int j = 0; j + 1 < m; ++j)
      for (int i = 0; i + 1 < m; ++i) {
        const uint32_t a = first + uint32_t(j * m + i), b = a + 1, c = a + uint32_t(m), d = c + 1;
        s.triangles.insert(s.triangles.end(), {a, b, d, a, d, c});
      }
  };
  quads(0), quads(uint32_t(m * m));
  const size_t n = 2 * size_t(m) * m;
  const prt::bake_detail::DenoiseResult res = two_grids_filtered(s, m);
  for (size_t v = 0; v < n; ++v) {
    INFO("vertex " << v);
    CHECK(res.residual[v] == Approx(v < size_t(m) * m ? 0.0 : 1.0).margin(1e-12));
  }
}

// ... while a seam of co-located vertices of the same normal (an OBJ's vertices split at a UV
// seam) is crossed: two 9 x 9 grids side by side, their shared column duplicated, residuals 0 and
// 1: at the widest bandwidth the first grid's vertices next to the seam take some of the second's.
TEST_CASE("denoise: the filter crosses a seam of co-located vertices of the same normal", "[denoise]") {
  prt_scene s(nullptr);
  const int m = 9;
  for (int g = 0; g < 2; ++g)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i)
        s.positions.insert(s.positions.end(), {float(8 * g + i), float(j), 0.0f}),
            s.normals.insert(s.normals.end(), {0.0f, 0.0f, 1.0f});
  for (int g = 0; g < 2; ++g)
    for (int j = 0; j + 1 < m; ++j)
      for (int i = 0; i + 1 < m; ++i) {
        const uint32_t a = uint32_t(g * m * m + j * m + i), b = a + 1, c = a + uint32_t(m), d = c + 1;
        s.triangles.insert(s.triangles.end(), {a, b, d, a, d, c});
      }
  const prt::bake_detail::DenoiseResult res = two_grids_filtered(s, m);
  const size_t beside = size_t(4 * m + 7);  // the first grid's (7, 4), one column from the seam
  CHECK(res.residual[beside] > 0.05);
  CHECK(res.residual[size_t(4 * m)] == 0.0);  // (0, 4): 8 columns away, past 3 rings
}
