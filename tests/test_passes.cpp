// A target-error bake's passes add samples (issue 25, section 2; docs/accuracy.md): a pass draws
// only each vertex's new samples, as a lattice per replicate from the pass's own stream, and
// combines them with the vertex's earlier ones. The bytes do not depend on the thread count; the
// rays are the vertices' final counts (no sample is drawn twice); a vertex that no pass grew keeps
// its pilot, the fixed bake at the pilot's count; the estimate stays honest.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bake/bake.hpp"
#include "prt.h"
#include "support.hpp"

namespace {

using prt_test::Baked;

// Without the context at hand a failure shows the status alone (prt_last_error(NULL) is the thread's).
Baked bake(prt_scene* scene, const prt_bake_desc& d) { return prt_test::bake_with_errors(nullptr, scene, d); }

prt_scene* load(prt_context* ctx, const std::string& rel) { return prt_test::mesh_scene(ctx, rel); }

prt_bake_desc shadowed(uint32_t samples, double target) {
  prt_bake_desc d = prt_test::shadowed_geometric(samples);
  d.target_error = target;
  return d;
}

// The rays of a shadowed bake of the hemisphere samplers: every direction is a ray, so the sum
// of the vertices' final counts.
uint64_t final_samples(const Baked& b) {
  return uint64_t(std::llround(b.stats.samples_mean * double(b.stats.vertices - b.stats.exact_vertices)));
}

}  // namespace

TEST_CASE("passes add samples: the rays are the final counts, and the bytes do not depend on the thread count",
          "[adaptive][determinism]") {
  std::vector<float> data[2], se[2];
  for (int threads : {1, 2}) {
    prt_context_desc cd = {sizeof cd};
    cd.threads = threads;
    cd.device = std::getenv("PRT_DEVICE");
    prt_context* ctx = nullptr;
    REQUIRE(prt_context_create(&cd, &ctx) == PRT_OK);
    prt_scene* s = load(ctx, "games202/mary.obj");
    // 1e-3 on a range of Mary's vertices: the first allocation falls short, a third pass.
    prt_bake_desc d = shadowed(0, 1e-3);
    d.first_vertex = 2000, d.vertex_count = 600;
    const Baked b = bake(s, d);
    INFO(b.stats.passes << " passes, samples " << b.stats.samples_min << ".." << b.stats.samples_max << ", "
                        << b.stats.rays << " rays");
    CHECK(b.stats.passes >= 3);
    CHECK(b.stats.rays == final_samples(b));
    data[threads - 1] = b.data, se[threads - 1] = b.se;
    prt_scene_destroy(s);
    prt_context_destroy(ctx);
  }
  CHECK(std::memcmp(data[0].data(), data[1].data(), data[0].size() * 4) == 0);
  CHECK(std::memcmp(se[0].data(), se[1].data(), se[0].size() * 4) == 0);
}

TEST_CASE("passes add samples: a vertex no pass grew keeps the pilot's bytes, the fixed bake at the pilot's count",
          "[adaptive]") {
  prt_test::Context ctx;
  prt_scene* s = load(ctx, "meshes/teapot_1k.obj");
  const Baked fixed = bake(s, shadowed(64, 0));  // the pilot's count and stream
  for (bool redraw : {false, true}) {
    prt::set_passes_redraw_for_tests(redraw);
    const Baked b = bake(s, shadowed(0, 3e-2));
    prt::set_passes_redraw_for_tests(false);
    // Vertices with a variance in the fixed bake (neither exact nor unoccluded in the pilot)
    // whose values and errors are the fixed bake's, byte for byte.
    size_t same = 0, sampled = 0;
    for (size_t v = 0; v < b.data.size() / 9; ++v) {
      bool zero = true;
      for (int k = 0; k < 9; ++k) zero = zero && fixed.se[9 * v + size_t(k)] == 0;
      if (zero) continue;
      ++sampled;
      same += std::memcmp(&b.data[9 * v], &fixed.data[9 * v], 36) == 0 && std::memcmp(&b.se[9 * v], &fixed.se[9 * v], 36) == 0;
    }
    INFO((redraw ? "redraw" : "add") << ": " << same << " of " << sampled << " vertices as the pilot; samples "
                                     << b.stats.samples_min << ".." << b.stats.samples_max << ", " << b.stats.rays
                                     << " rays");
    REQUIRE(b.stats.samples_min == 64);
    REQUIRE(b.stats.passes == 2);
    if (redraw) {
      // Every vertex drawn again from the next stream: the pilot's rays on top of the final counts.
      CHECK(same == 0);
      CHECK(b.stats.rays == final_samples(b) + 64 * (b.stats.vertices - b.stats.exact_vertices));
    } else {
      CHECK(same > 0);
      CHECK(same < sampled);
      CHECK(b.stats.rays == final_samples(b));
    }
  }
  prt_scene_destroy(s);
}

TEST_CASE("passes add samples: the estimate stays honest against a high-sample reference", "[adaptive][accuracy]") {
  prt_test::Context ctx;
  prt_scene* s = load(ctx, "meshes/teapot_1k.obj");
  prt_bake_desc rd = shadowed(1u << 16, 0);
  rd.seed = 99;
  rd.precision = PRT_PRECISION_DOUBLE;
  const Baked ref = bake(s, rd);
  double norm = 0, ref_var = 0;
  for (size_t j = 0; j < ref.data.size(); ++j) norm += double(ref.data[j]) * ref.data[j], ref_var += double(ref.se[j]) * ref.se[j];
  for (double target : {1e-2, 3e-3, 1e-3}) {
    const Baked b = bake(s, shadowed(0, target));
    double err = 0;
    for (size_t j = 0; j < b.data.size(); ++j) err += (double(b.data[j]) - ref.data[j]) * (double(b.data[j]) - ref.data[j]);
    const double true_error = std::sqrt((err - ref_var) / norm);  // less the reference's own
    INFO("target " << target << ": true " << true_error << ", estimated " << b.stats.estimated_error << ", "
                   << b.stats.passes << " passes, mean " << b.stats.samples_mean);
    CHECK(b.stats.estimated_error <= target);
    CHECK(b.stats.estimated_error / true_error < 1.5);
    CHECK(true_error / b.stats.estimated_error < 1.5);
  }
  prt_scene_destroy(s);
}
