// Filtered transport with an honest error (issue 25 section 1; docs/accuracy.md section 7):
// prt_bake_desc.denoise = PRT_DENOISE_AUTO filters a per-vertex bake over its mesh and reports
// the filtered estimate's error, cross-validated from the bake's independent replicates. The
// checks are against high-sample references of the library's own (2^14 samples per vertex,
// another seed): their own error, ~(256 / 2^14)^0.75 = 4% of a 256-sample raw bake's, is taken
// out of each measured squared error with the reference's own variance estimate.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "prt.h"
#include "support.hpp"

namespace {

struct Baked {
  std::vector<float> data, se;
  prt_bake_stats stats = {sizeof(prt_bake_stats)};
};

Baked bake(prt_scene* scene, prt_bake_desc d) {
  prt_transport* t = nullptr;
  REQUIRE(prt_bake(scene, &d, &t) == PRT_OK);
  prt_transport_info info = {sizeof info};
  REQUIRE(prt_transport_get(t, &info) == PRT_OK);
  Baked b;
  const size_t n = info.vertex_count * size_t(info.channels) * size_t((info.order + 1) * (info.order + 1));
  b.data.assign(info.data, info.data + n);
  REQUIRE(info.std_error != nullptr);
  b.se.assign(info.std_error, info.std_error + n);
  REQUIRE(prt_transport_stats(t, &b.stats) == PRT_OK);
  prt_transport_destroy(t);
  return b;
}

prt_scene* load(prt_context* ctx, const std::string& rel) {
  prt_scene* s = nullptr;
  REQUIRE(prt_scene_create(ctx, &s) == PRT_OK);
  INFO(prt_last_error(ctx));
  REQUIRE(prt_scene_load_mesh(s, prt_test::data_path(rel).c_str(), nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(s) == PRT_OK);
  return s;
}

prt_bake_desc shadowed(uint32_t samples, prt_denoise denoise) {
  prt_bake_desc d = {sizeof d};
  d.order = 2;
  d.type = PRT_TRANSPORT_SHADOWED;
  d.samples = samples;
  d.units = PRT_UNITS_GEOMETRIC;
  d.seed = 7;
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

}  // namespace

TEST_CASE("denoise: explore", "[.denoise-explore]") {
  prt_test::Context ctx;
  const char* mesh = std::getenv("PRT_DENOISE_MESH") ? std::getenv("PRT_DENOISE_MESH") : "games202/mary.obj";
  prt_scene* s = load(ctx, mesh);
  const Baked ref = bake(s, shadowed(1u << 14, PRT_DENOISE_OFF));
  for (uint32_t n : {64u, 256u, 1024u}) {
    prt_bake_desc d = shadowed(n, PRT_DENOISE_OFF);
    d.seed = 11;
    const Baked raw = bake(s, d);
    d.denoise = PRT_DENOISE_AUTO;
    const Baked f = bake(s, d);
    const Error er = error_of(raw, ref, {}, 9), ef = error_of(f, ref, {}, 9);
    std::printf("%s n=%u raw true %.4g est %.4g | filtered true %.4g est %.4g (stats %.4g raw %.4g) %.2fs\n", mesh, n,
                er.rel(), raw.stats.estimated_error, ef.rel(), f.stats.estimated_error, f.stats.estimated_error,
                f.stats.estimated_error_raw, f.stats.bake_seconds);
  }
  prt_scene_destroy(s);
}
