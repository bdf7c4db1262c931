// Accuracy as the knob (docs/accuracy.md): the error a bake estimates for itself, the
// target-error bake, the hemisphere samplers, vertex ranges. The references are the library's
// own bakes at 2^17-2^18 samples per vertex on a subset of vertices (prt_bake_desc.first_vertex
// / vertex_count), whose own error is ~(1024 / 2^18)^0.75 ~ 1.6% of a 1024-sample bake's.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "prt.h"
#include "support.hpp"

namespace {

using prt_test::Baked;

Baked bake(prt_context* ctx, prt_scene* scene, const prt_bake_desc& d) { return prt_test::bake_with_errors(ctx, scene, d); }

prt_scene* load(prt_context* ctx, const std::string& rel) { return prt_test::mesh_scene(ctx, rel); }

size_t vertex_count(prt_scene* s) {
  size_t n = 0;
  prt_scene_vertex_count(s, &n);
  return n;
}

prt_bake_desc shadowed(uint32_t samples) { return prt_test::shadowed_geometric(samples); }

// `ranges` ranges of `per` vertices spread evenly over the mesh.
std::vector<std::pair<size_t, size_t>> spread(size_t verts, size_t ranges, size_t per) {
  std::vector<std::pair<size_t, size_t>> r;
  for (size_t i = 0; i < ranges; ++i) r.emplace_back(std::min(verts - per, i * verts / ranges), per);
  return r;
}

// The estimate must be honest (issue: target error, 1): on a subset of vertices, the true
// relative RMS error of a default bake of 1024 samples, against a 2^18-sample reference, is
// within 1.5x of the bake's estimate, and at least 90% of the vertices have a true error under
// 3x their own estimate.
void check_honest(const std::string& mesh, size_t ranges, size_t per) {
  prt_test::Context ctx;
  prt_scene* s = load(ctx, mesh);
  const size_t verts = vertex_count(s);
  const Baked fixed = bake(ctx, s, shadowed(1024));
  double err = 0, norm = 0, est = 0, tnorm = 0;
  size_t ok = 0, total = 0;
  for (const auto& [first, count] : spread(verts, std::min(ranges, verts / per), std::min(per, verts))) {
    prt_bake_desc d = shadowed(1u << 18);
    d.seed = 99;  // independent of the bake checked
    d.first_vertex = first, d.vertex_count = count;
    const Baked ref = bake(ctx, s, d);
    for (size_t i = 0; i < count; ++i) {
      double e = 0, v = 0;
      for (size_t k = 0; k < 9; ++k) {
        const size_t j = (first + i) * 9 + k;
        const double diff = double(fixed.data[j]) - ref.data[i * 9 + k];
        e += diff * diff, v += double(fixed.se[j]) * fixed.se[j];
        norm += double(ref.data[i * 9 + k]) * ref.data[i * 9 + k];
        tnorm += double(fixed.data[j]) * fixed.data[j];
      }
      err += e, est += v;
      ok += std::sqrt(e) <= 3 * std::sqrt(v) ? 1 : 0;
      ++total;
    }
  }
  const double true_error = std::sqrt(err / norm), estimated = std::sqrt(est / tnorm);
  INFO(mesh << ": true " << true_error << ", estimated " << estimated << ", " << ok << " of " << total
            << " vertices under 3x their estimate; global estimate " << fixed.stats.estimated_error);
  CHECK(true_error < 1.5 * estimated);
  CHECK(estimated < 1.5 * true_error);
  CHECK(double(ok) >= 0.9 * double(total));
  prt_scene_destroy(s);
}

}  // namespace

TEST_CASE("The error estimate is honest on bunny_5k", "[accuracy][opencl]") { check_honest("meshes/bunny_5k.obj", 6, 40); }
TEST_CASE("The error estimate is honest on Mary", "[accuracy][opencl]") { check_honest("games202/mary.obj", 6, 40); }
TEST_CASE("The error estimate is honest in the Cornell box", "[accuracy][opencl]") {
  check_honest("meshes/cornell_box_tess.obj", 6, 40);
}

// The target must be met (issue: target error, 2) on a scene not seen while tuning (the
// allocation's constants were set on bunny_5k): the true error of the whole mesh, against a
// 2^17-sample reference of every vertex, is at most 1.25 E.
TEST_CASE("A target-error bake meets its target on an unseen mesh", "[accuracy][opencl]") {
  prt_test::Context ctx;
  prt_scene* s = load(ctx, "meshes/teapot_1k.obj");
  prt_bake_desc rd = shadowed(1u << 17);
  rd.seed = 99;
  const Baked ref = bake(ctx, s, rd);
  double norm = 0;
  for (float r : ref.data) norm += double(r) * r;
  for (double target : {1e-2, 3e-3}) {
    prt_bake_desc d = shadowed(0);
    d.target_error = target;
    const Baked b = bake(ctx, s, d);
    double err = 0;
    for (size_t j = 0; j < b.data.size(); ++j) err += (double(b.data[j]) - ref.data[j]) * (double(b.data[j]) - ref.data[j]);
    const double true_error = std::sqrt(err / norm);
    INFO("target " << target << ": true " << true_error << ", estimated " << b.stats.estimated_error << ", "
                   << b.stats.passes << " passes, samples " << b.stats.samples_min << ".." << b.stats.samples_max
                   << " (mean " << b.stats.samples_mean << "), " << b.stats.rays << " rays");
    CHECK(b.stats.estimated_error <= target);
    CHECK(true_error <= 1.25 * target);
    CHECK(b.stats.target_error == target);
    CHECK(b.stats.passes >= 2);  // the pilot of 64 samples does not reach either target
    CHECK(b.stats.samples_min < b.stats.samples_max);  // the samples went where the error was
  }
  prt_scene_destroy(s);
}

TEST_CASE("A target-error bake gives the same bytes on one thread and on two", "[accuracy]") {
  std::vector<float> data[2], se[2];
  for (int threads : {1, 2}) {
    prt_context_desc cd = {sizeof cd};
    cd.threads = threads;
    const char* device = std::getenv("PRT_DEVICE");
    cd.device = device;
    prt_context* ctx = nullptr;
    REQUIRE(prt_context_create(&cd, &ctx) == PRT_OK);
    prt_scene* s = load(ctx, "meshes/teapot_1k.obj");
    prt_bake_desc d = shadowed(0);
    d.target_error = 1e-2;
    const Baked b = bake(ctx, s, d);
    data[threads - 1] = b.data, se[threads - 1] = b.se;
    prt_scene_destroy(s);
    prt_context_destroy(ctx);
  }
  CHECK(std::memcmp(data[0].data(), data[1].data(), data[0].size() * 4) == 0);
  CHECK(std::memcmp(se[0].data(), se[1].data(), se[0].size() * 4) == 0);
}

// The rows of a vertex range equal those of the whole bake, for every sampler and type (the
// samples are seeded per vertex).
TEST_CASE("A vertex range bakes the same rows as the whole bake", "[accuracy]") {
  prt_test::Context ctx;
  prt_scene* s = load(ctx, "meshes/teapot_1k.obj");
  for (prt_sampler sampler : {PRT_SAMPLER_COSINE, PRT_SAMPLER_HEMISPHERE, PRT_SAMPLER_FIBONACCI, PRT_SAMPLER_STRATIFIED,
                              PRT_SAMPLER_RANDOM})
    for (prt_transport_type type : {PRT_TRANSPORT_UNSHADOWED, PRT_TRANSPORT_SHADOWED, PRT_TRANSPORT_INTERREFLECTED}) {
      prt_bake_desc d = shadowed(64);
      d.type = type;
      d.sampler = sampler;
      d.monte_carlo_unshadowed = type == PRT_TRANSPORT_UNSHADOWED;
      d.bounces = type == PRT_TRANSPORT_INTERREFLECTED ? 1 : 0;
      const Baked all = bake(ctx, s, d);
      d.first_vertex = 101, d.vertex_count = 37;
      const Baked part = bake(ctx, s, d);
      INFO("sampler " << int(sampler) << ", type " << int(type));
      REQUIRE(part.rows == 37);
      CHECK(std::memcmp(part.data.data(), all.data.data() + 101 * 9, part.data.size() * 4) == 0);
      CHECK(std::memcmp(part.se.data(), all.se.data() + 101 * 9, part.se.size() * 4) == 0);
      d.vertex_count = 0;  // to the last vertex
      CHECK(bake(ctx, s, d).rows == vertex_count(s) - 101);
    }
  prt_scene_destroy(s);
}

// The hemisphere samplers are unbiased and their error estimate is right on average: over 300
// seeds, Monte Carlo unshadowed transport of an unoccluded triangle (no rays) averages to the
// closed form within 4 standard errors of the mean, and the mean estimated variance matches
// the seeds' spread (whose relative standard error is sqrt(2/299) ~ 8%: bounds of +-35%).
TEST_CASE("The hemisphere samplers are unbiased and estimate their variance", "[accuracy]") {
  prt_test::Context ctx;
  prt_scene* s = prt_test::triangle_scene(ctx);
  prt_bake_desc cd = shadowed(0);
  cd.type = PRT_TRANSPORT_UNSHADOWED;
  const Baked closed = bake(ctx, s, cd);
  for (prt_sampler sampler : {PRT_SAMPLER_HEMISPHERE, PRT_SAMPLER_COSINE}) {
    const int seeds = 300;
    std::vector<double> sum(9, 0.0), sum2(9, 0.0), est(9, 0.0);
    for (int seed = 0; seed < seeds; ++seed) {
      prt_bake_desc d = cd;
      d.monte_carlo_unshadowed = 1;
      d.sampler = sampler;
      d.samples = 32;
      d.seed = uint64_t(seed);
      const Baked b = bake(ctx, s, d);
      for (size_t k = 0; k < 9; ++k) {
        sum[k] += b.data[k], sum2[k] += double(b.data[k]) * b.data[k];
        est[k] += double(b.se[k]) * b.se[k];
      }
    }
    double spread = 0, estimated = 0;
    for (size_t k = 0; k < 9; ++k) {
      const double mean = sum[k] / seeds, var = std::max(0.0, (sum2[k] - seeds * mean * mean) / (seeds - 1));
      INFO("sampler " << int(sampler) << ", k " << k << ": mean " << mean << ", closed form " << closed.data[k]);
      CHECK(std::abs(mean - closed.data[k]) <= 4 * std::sqrt(var / seeds) + 1e-6);
      spread += var, estimated += est[k] / seeds;
    }
    INFO("sampler " << int(sampler) << ": spread " << spread << ", mean estimate " << estimated);
    CHECK(estimated > 0.65 * spread);
    CHECK(estimated < 1.35 * spread);
  }
  prt_scene_destroy(s);
}

// What the stats say matches what was done.
TEST_CASE("prt_bake_stats counts what the bake did", "[accuracy]") {
  prt_test::Context ctx;
  prt_scene* s = load(ctx, "meshes/teapot_1k.obj");
  prt_bake_desc d = shadowed(256);
  d.sampler = PRT_SAMPLER_HEMISPHERE;
  const Baked b = bake(ctx, s, d);
  const size_t verts = vertex_count(s);
  CHECK(b.stats.vertices == verts);
  CHECK(b.stats.type == PRT_TRANSPORT_SHADOWED);
  CHECK(b.stats.order == 2);
  CHECK(b.stats.rays == (verts - b.stats.exact_vertices) * 256);  // every hemisphere direction is a ray
  CHECK(b.stats.samples_min == 256);
  CHECK(b.stats.samples_max == 256);
  CHECK(b.stats.passes == 1);
  CHECK(b.stats.target_error == 0);
  CHECK(b.stats.bake_seconds > 0);
  double v = 0, t = 0;
  for (size_t j = 0; j < b.data.size(); ++j) v += double(b.se[j]) * b.se[j], t += double(b.data[j]) * b.data[j];
  CHECK(b.stats.estimated_error == Approx(std::sqrt(v / t)).epsilon(1e-5));  // se is stored in float
  // The closed form: exact everywhere, no rays.
  d.type = PRT_TRANSPORT_UNSHADOWED;
  d.samples = 0;
  d.sampler = PRT_SAMPLER_DEFAULT;
  const Baked u = bake(ctx, s, d);
  CHECK(u.stats.rays == 0);
  CHECK(u.stats.exact_vertices == verts);
  CHECK(u.stats.estimated_error == 0);
  prt_scene_destroy(s);
}

// Model only what the scene requires (issue: target error, 3): every vertex of a convex mesh is
// exact, so its shadowed bake casts no rays and equals the unshadowed closed form bit for bit,
// with a standard error of 0; and interreflection gathers nothing.
TEST_CASE("A convex mesh bakes shadowed in zero rays and equals unshadowed bit for bit", "[accuracy]") {
  prt_test::Context ctx;
  const prt_test::Builder sphere = prt_test::sphere(24, 48);
  prt_scene* s = prt_test::scene_of(ctx, {&sphere});
  const size_t verts = sphere.p.size() / 3;
  prt_bake_desc d = shadowed(1024);
  d.units = PRT_UNITS_RADIANCE;
  d.order = 6;
  const Baked sh = bake(ctx, s, d);
  CHECK(sh.stats.rays == 0);
  CHECK(sh.stats.exact_vertices == verts);
  CHECK(sh.stats.estimated_error == 0);
  d.type = PRT_TRANSPORT_INTERREFLECTED;
  d.bounces = 3;
  const Baked ir = bake(ctx, s, d);
  CHECK(ir.stats.rays == 0);
  d.type = PRT_TRANSPORT_UNSHADOWED;
  d.bounces = 0;
  const Baked un = bake(ctx, s, d);
  REQUIRE(sh.data.size() == un.data.size());
  CHECK(std::memcmp(sh.data.data(), un.data.data(), un.data.size() * 4) == 0);
  CHECK(std::memcmp(ir.data.data(), un.data.data(), un.data.size() * 4) == 0);
  CHECK(*std::max_element(sh.se.begin(), sh.se.end()) == 0.0f);
  prt_scene_destroy(s);
}

// Interreflection (2 bounces, albedo 0.8): the estimate adds each bounce's own variance to the
// direct term's (docs/accuracy.md); against a 2^16-sample reference of every vertex (its own
// error ~(1024/65536)^0.75 ~ 4% of the checked bake's) it is within 1.5x of the true error.
TEST_CASE("The error estimate is honest for interreflection", "[accuracy][opencl]") {
  prt_test::Context ctx;
  prt_scene* s = load(ctx, "meshes/teapot_1k.obj");
  prt_bake_desc d = shadowed(1u << 16);
  d.type = PRT_TRANSPORT_INTERREFLECTED;
  d.bounces = 2;
  d.albedo[0] = d.albedo[1] = d.albedo[2] = 0.8f;
  d.seed = 99;
  const Baked ref = bake(ctx, s, d);
  d.samples = 1024;
  d.seed = 7;
  const Baked b = bake(ctx, s, d);
  double err = 0, norm = 0;
  for (size_t j = 0; j < b.data.size(); ++j)
    err += (double(b.data[j]) - ref.data[j]) * (double(b.data[j]) - ref.data[j]), norm += double(ref.data[j]) * ref.data[j];
  const double true_error = std::sqrt(err / norm);
  INFO("true " << true_error << ", estimated " << b.stats.estimated_error);
  CHECK(true_error < 1.5 * b.stats.estimated_error);
  CHECK(b.stats.estimated_error < 1.5 * true_error);
  prt_scene_destroy(s);
}
