// The benchmarks' shadowed bake (bench_bake, bench_adaptive): order 2, geometric units, timed
// around prt_bake alone; the transport's values, standard errors and stats copied out.
#pragma once

#include <chrono>
#include <vector>

#include "prt.hpp"

namespace bench {

struct Options {
  prt_sampler sampler = PRT_SAMPLER_DEFAULT;
  prt_estimator estimator = PRT_ESTIMATOR_DEFAULT;
  uint32_t samples = 0;
  uint64_t seed = 1;
  prt_precision precision = PRT_PRECISION_FLOAT;
  float ray_offset = 0;
  double target_error = 0;
};

struct Result {
  std::vector<float> t, se;  // 9 per vertex
  prt_bake_stats stats = {sizeof(prt_bake_stats)};
  double seconds = 0;
};

inline Result bake_shadowed(prt_context* ctx, prt_scene* scene, const Options& o) {
  prt_bake_desc d = {sizeof d};
  d.order = 2;
  d.type = PRT_TRANSPORT_SHADOWED;
  d.samples = o.samples;
  d.sampler = o.sampler;
  d.estimator = o.estimator;
  d.seed = o.seed;
  d.units = PRT_UNITS_GEOMETRIC;
  d.precision = o.precision;
  d.ray_offset = o.ray_offset;
  d.target_error = o.target_error;
  prt_transport* t = nullptr;
  const auto t0 = std::chrono::steady_clock::now();
  prt::check(prt_bake(scene, &d, &t), ctx);  // throws prt::Error, reported by main()
  Result r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  prt_transport_info info = {sizeof info};
  prt_transport_get(t, &info);
  r.t.assign(info.data, info.data + info.vertex_count * 9);
  if (info.std_error) r.se.assign(info.std_error, info.std_error + info.vertex_count * 9);
  prt_transport_stats(t, &r.stats);
  prt_transport_destroy(t);
  return r;
}

}  // namespace bench
