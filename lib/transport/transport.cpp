// The transport's storage and rows (transport.hpp).
#include "transport/transport.hpp"

#include <cmath>

#include "core/checked.hpp"
#include "core/math.hpp"
#include "sh/sh.hpp"

namespace prt {

void store_vertex(prt_transport& t, const std::vector<float>& albedo, size_t row, size_t v, const double* g) {
  const size_t coeffs = size_t(sh_count(t.order));
  for (int c = 0; c < t.channels; ++c) {
    const double scale = t.units == PRT_UNITS_GEOMETRIC ? 1.0 : albedo[3 * v + c] / kPi;
    float* out = &t.data[(row * size_t(t.channels) + size_t(c)) * coeffs];
    for (size_t k = 0; k < coeffs; ++k) out[k] = float(scale * g[k]);
  }
}

std::unique_ptr<prt_transport> new_transport(size_t vertices, int order, prt_units units, bool grey,
                                             prt_transport_type type) {
  auto t = std::make_unique<prt_transport>();
  t->order = order;
  t->units = units;
  t->type = type;
  // Geometric units hold T * pi / rho: one channel, but for a coloured interreflection, where
  // each channel's bounces see that channel's albedo.
  t->channels = grey || (units == PRT_UNITS_GEOMETRIC && type != PRT_TRANSPORT_INTERREFLECTED) ? 1 : 3;
  t->vertex_count = vertices;
  t->data.resize(checked_mul(checked_mul(t->vertex_count, size_t(t->channels), "transport"),
                             size_t(sh_count(order)), "transport"));
  return t;
}

double estimated_error_of(const std::vector<float>& data, const std::vector<float>& std_error) {
  if (std_error.size() != data.size()) return -1.0;
  double var = 0.0, sq = 0.0;
  for (float e : std_error) var += double(e) * double(e);
  for (float d : data) sq += double(d) * double(d);
  if (var == 0.0) return 0.0;
  if (!(sq > 0.0) || !std::isfinite(var) || !std::isfinite(sq)) return -1.0;
  return std::sqrt(var) / std::sqrt(sq);
}

}  // namespace prt
