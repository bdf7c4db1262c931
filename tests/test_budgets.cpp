// Separate budgets for the direct term and the bounces (an interreflected bake with
// target_error): the estimate stays honest against a high-sample reference, and the split costs
// less than the single set of closest-hit samples (set_split_budgets_for_tests(false))
// at the same target.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "bake/bake.hpp"
#include "prt.h"
#include "support.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;

// A closed sphere with inward normals and an opening of half-angle 40 degrees about +y: 13 x 24
// vertices, bright enough (albedo 0.8) that the bounces are a large part of the transport.
prt_test::Builder enclosure(double cap_degrees = 40) {
  const int rings = 12, segs = 24;
  const double cap = cap_degrees * kPi / 180;
  prt_test::Builder b;
  for (int i = 0; i <= rings; ++i)
    for (int j = 0; j < segs; ++j) {
      const double t = cap + (kPi - cap) * i / rings, ph = 2 * kPi * j / segs;
      const double x = std::sin(t) * std::cos(ph), y = std::cos(t), z = std::sin(t) * std::sin(ph);
      b.vertex(x, y, z, -x, -y, -z);
    }
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segs; ++j) {
      const uint32_t a = uint32_t(i * segs + j), c = uint32_t(i * segs + (j + 1) % segs), d = a + segs, e = c + segs;
      b.tri(a, d, c);
      b.tri(c, d, e);
    }
  return b;
}

prt_bake_desc desc(double target, uint32_t samples) {
  prt_bake_desc d = {sizeof d};
  d.order = 1;
  d.type = PRT_TRANSPORT_INTERREFLECTED;
  d.bounces = 2;
  d.target_error = target;
  d.samples = samples;
  d.seed = 5;
  d.albedo[0] = d.albedo[1] = d.albedo[2] = 0.8f;
  return d;
}

struct Baked {
  std::vector<float> data;
  prt_bake_stats st = {sizeof(prt_bake_stats)};
};

Baked bake(prt_scene* s, const prt_bake_desc& d) {
  prt_transport* t = nullptr;
  REQUIRE(prt_bake(s, &d, &t) == PRT_OK);
  prt_transport_info info = {sizeof info};
  REQUIRE(prt_transport_get(t, &info) == PRT_OK);
  Baked b;
  b.data.assign(info.data, info.data + info.vertex_count * size_t(info.channels) * 4);
  REQUIRE(prt_transport_stats(t, &b.st) == PRT_OK);
  prt_transport_destroy(t);
  return b;
}

}  // namespace

TEST_CASE("separate budgets: the estimated error is honest against a 2^16-sample reference", "[interreflect][budgets]") {
  prt_test::Context ctx;
  const prt_test::Builder b = enclosure();
  prt_scene* s = prt_test::scene_of(ctx, {&b});
  const Baked ref = bake(s, desc(0, 65536));  // fixed samples: the reference
  const double target = 1e-2;
  const Baked t = bake(s, desc(target, 0));
  double e2 = 0, r2 = 0;
  for (size_t j = 0; j < ref.data.size(); ++j)
    e2 += (double(t.data[j]) - ref.data[j]) * (double(t.data[j]) - ref.data[j]), r2 += double(ref.data[j]) * ref.data[j];
  const double truth = std::sqrt(e2 / r2);
  INFO("true error " << truth << ", estimated " << t.st.estimated_error << " (direct " << t.st.direct_error
                     << ", bounces " << t.st.bounce_error << "), rays " << t.st.rays << " (direct " << t.st.direct_rays
                     << ", bounces " << t.st.bounce_rays << "), samples mean " << t.st.samples_mean);
  CHECK(t.st.estimated_error <= target);
  CHECK(t.st.direct_rays + t.st.bounce_rays == t.st.rays);
  CHECK(t.st.bounce_rays > 0);
  CHECK(std::abs(t.st.direct_error * t.st.direct_error + t.st.bounce_error * t.st.bounce_error -
                 t.st.estimated_error * t.st.estimated_error) <= 1e-6 * t.st.estimated_error * t.st.estimated_error + 1e-12);
  // The estimate sums ~1,300 values' variances, each from 4 replicates (3 degrees of freedom),
  // and the true squared error is a sum of ~1,300 squared errors: both spread by a few percent
  // (sqrt(2 / 3900) and sqrt(2 / 1300)), and the reference's own error is under 1/5 of the
  // bake's (65536 against ~1000 samples per vertex for the largest share). 1.5x leaves the room
  // for what the estimate models only roughly (the gathered rows' noise from the other vertices).
  CHECK(truth <= 1.5 * t.st.estimated_error);
  CHECK(truth >= t.st.estimated_error / 1.5);
  prt_scene_destroy(s);
}

TEST_CASE("separate budgets cost less than one set of closest-hit samples at the same target", "[interreflect][budgets]") {
  prt_test::Context ctx;
  const prt_test::Builder b = enclosure();
  prt_scene* s = prt_test::scene_of(ctx, {&b});
  const double target = 5e-3;
  const Baked split = bake(s, desc(target, 0));
  prt::set_split_budgets_for_tests(false);
  const Baked single = bake(s, desc(target, 0));
  prt::set_split_budgets_for_tests(true);
  INFO("split: " << split.st.rays << " rays (direct " << split.st.direct_rays << ", bounces " << split.st.bounce_rays
                 << "), error " << split.st.estimated_error << ", " << split.st.bake_seconds << " s; single: "
                 << single.st.rays << " rays, error " << single.st.estimated_error << ", " << single.st.bake_seconds << " s");
  CHECK(split.st.estimated_error <= target);
  CHECK(single.st.estimated_error <= target);
  // In occlusion-ray units (a closest hit costs about 2, kBounceSampleCost) the split costs less:
  // 1.22 M direct and 0.28 M bounce rays (1.77 M weighted) against 2.35 M closest-hit rays
  // (4.70 M weighted; the single set overshoots to 0.0024) when this was written.
  CHECK(double(split.st.direct_rays) + 2.0 * double(split.st.bounce_rays) < 2.0 * double(single.st.rays));
  prt_scene_destroy(s);
}

TEST_CASE("separate budgets: a series that converges too slowly for the target stops at 64 bounces with a warning", "[interreflect][budgets]") {
  // Albedo 1 inside a sphere whose opening (15 degrees) is 1.7% of its area: the series' ratio is
  // 1 - 0.017 = 0.983 (the sphere's form factors: tests/test_interreflect.cpp), so after 64
  // bounces the tail is still about c_64 0.983 / 0.017, far above 1e-2.
  prt_test::Builder b = enclosure(15);
  prt_context* ctx = nullptr;
  REQUIRE(prt_context_create(nullptr, &ctx) == PRT_OK);
  prt_scene* s = prt_test::scene_of(ctx, {&b});
  prt_bake_desc d = desc(1e-2, 0);
  d.bounces = PRT_BOUNCES_AUTO;
  d.albedo[0] = d.albedo[1] = d.albedo[2] = 1.0f;
  const Baked got = bake(s, d);
  CHECK(got.st.bounces == 64);
  CHECK(got.st.bounce_tail > 1e-2);
  CHECK(std::isfinite(got.st.bounce_tail));  // a converging series: the ratio is below 1
  bool warned = false;
  size_t n = 0;
  REQUIRE(prt_context_warning_count(ctx, &n) == PRT_OK);
  for (size_t i = 0; i < n; ++i) {
    prt_warning_kind kind = PRT_WARNING_OTHER;
    REQUIRE(prt_context_warning_kind(ctx, i, &kind) == PRT_OK);
    warned = warned || kind == PRT_WARNING_TARGET_ERROR;
  }
  CHECK(warned);
  for (float v : got.data) REQUIRE(std::isfinite(v));
  prt_scene_destroy(s);
  prt_context_destroy(ctx);
}
