// The truncation error of a bake's order (order.hpp), built on prt.h's public calls.
#include "homework/order.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "homework/failure.hpp"

namespace prt::homework {

namespace {

// The sample of vertices the truncation error is measured on (docs/lighting.md section 4): all
// of them up to kRuns * kRunLength, else kRuns evenly spread runs of kRunLength consecutive
// vertices (a run is one prt_bake of a vertex range; the spread covers the mesh).
constexpr size_t kRuns = 16, kRunLength = 16;
// The sample's directions per vertex, at least: its bands above the chosen order must be the
// transport's and not its sampling noise, which would count as truncation.
constexpr uint32_t kSampleDirections = 4096;

}  // namespace

// The exit radiance sum_k L_kc T_vk of the sample's vertices at each order n <= max_order
// against order max_order: sqrt(sum_vc (R_vc(n) - R_vc(max))^2 / sum_vc R_vc(max)^2), with the
// light at max_order unwindowed and the geometric transport (albedo 1). The sample is baked with
// the bake's sampler, estimator and seed; an interreflection's by its shadowed (direct) part.
Truncation truncation_errors(prt_context* ctx, prt_scene* scene, prt_bake_desc d, size_t vertex_count, const std::vector<double>& light,
                             int max_order) {
  d.order = max_order;
  if (d.type == PRT_TRANSPORT_INTERREFLECTED) d.type = PRT_TRANSPORT_SHADOWED;
  d.bounces = 0;
  d.target_error = 0;
  d.min_samples = 0;
  if (d.type == PRT_TRANSPORT_SHADOWED) d.samples = std::max(d.samples ? d.samples : 1024u, kSampleDirections);
  d.units = PRT_UNITS_GEOMETRIC;
  d.progress = nullptr;
  d.progress_user = nullptr;
  const size_t coeffs = size_t(prt_sh_count(max_order));
  const size_t runs = vertex_count <= kRuns * kRunLength ? 1 : kRuns;
  const size_t length = runs == 1 ? vertex_count : kRunLength;
  Truncation t;
  std::vector<double> num(size_t(max_order) + 1, 0.0), partial(num.size());
  double den = 0;
  for (size_t r = 0; r < runs && length > 0; ++r) {
    d.first_vertex = runs == 1 ? 0 : r * (vertex_count - length) / (runs - 1);
    d.vertex_count = length;
    prt_transport* raw = nullptr;
    check(ctx, prt_bake(scene, &d, &raw));
    const std::unique_ptr<prt_transport, void (*)(prt_transport*)> owned(raw, prt_transport_destroy);
    prt_transport_info info = {sizeof info};
    check(ctx, prt_transport_get(raw, &info));
    for (size_t v = 0; v < info.vertex_count; ++v)
      for (int c = 0; c < 3; ++c) {
        const float* T = info.data + (v * size_t(info.channels) + size_t(std::min(c, info.channels - 1))) * coeffs;
        double sum = 0;
        for (int l = 0; l <= max_order; ++l) {
          for (int k = l * l; k < (l + 1) * (l + 1); ++k) sum += light[3 * size_t(k) + size_t(c)] * double(T[k]);
          partial[size_t(l)] = sum;
        }
        for (int n = 0; n <= max_order; ++n) num[size_t(n)] += (partial[size_t(n)] - sum) * (partial[size_t(n)] - sum);
        den += sum * sum;
      }
    t.vertices += info.vertex_count;
  }
  t.error.resize(num.size());
  for (size_t n = 0; n < num.size(); ++n) t.error[n] = den > 0 ? std::sqrt(num[n] / den) : 0.0;
  return t;
}

}  // namespace prt::homework
