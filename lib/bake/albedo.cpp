#include "bake/albedo.hpp"

#include <algorithm>
#include <cstdio>
#include <string>

#include "core/error.hpp"
#include "core/math.hpp"
#include "scene/scene.hpp"
#include "sh/sh.hpp"

namespace prt {

std::vector<float> vertex_albedo(const prt_scene& s, const float fallback[3], bool* grey) {
  std::vector<float> a(s.albedo.size());
  *grey = true;
  for (size_t v = 0; v < s.vertex_count(); ++v)
    for (int c = 0; c < 3; ++c) {
      a[3 * v + c] = s.has_albedo[v] ? s.albedo[3 * v + c] : fallback[c];
      if (a[3 * v + c] != a[3 * v]) *grey = false;
    }
  return a;
}

std::unique_ptr<prt_transport> apply_albedo(const prt_transport& g, const prt_scene& s, const float albedo[3]) {
  const bool inter = g.type_known && g.type == PRT_TRANSPORT_INTERREFLECTED;
  if (g.units == PRT_UNITS_GEOMETRIC && g.channels != 1 && !g.type_known)
    fail(PRT_ERROR_INVALID_ARGUMENT,
         "the transport was read from a version 1 .prtt, which records neither its type nor the albedo it "
         "was baked with: a 3-channel geometric transport is interreflected, and the albedo given cannot be "
         "checked against the bake's (bake it again, or write it with this prt, version 2)");
  if (g.units != PRT_UNITS_GEOMETRIC || (g.channels != 1 && !inter))
    fail(PRT_ERROR_INVALID_ARGUMENT, "the transport is not geometric (PRT_UNITS_GEOMETRIC)");
  if (g.vertex_count != s.vertex_count())
    fail(PRT_ERROR_INVALID_ARGUMENT, "the transport has " + std::to_string(g.vertex_count) +
                                         " vertices but the scene " + std::to_string(s.vertex_count()));
  float fallback[3] = {1, 1, 1};
  if (albedo && (albedo[0] != 0 || albedo[1] != 0 || albedo[2] != 0))
    for (int c = 0; c < 3; ++c) {
      if (!(albedo[c] >= 0.0f && albedo[c] <= 1.0f))
        fail(PRT_ERROR_INVALID_ARGUMENT, "albedo[" + std::to_string(c) + "] " + std::to_string(albedo[c]) + " is outside [0, 1]");
      fallback[c] = albedo[c];
    }
  bool uses_fallback = false;  // some vertex has no albedo of its own
  for (size_t v = 0; v < s.vertex_count(); ++v) uses_fallback = uses_fallback || !s.has_albedo[v];
  if (inter && uses_fallback && (fallback[0] != g.albedo[0] || fallback[1] != g.albedo[1] || fallback[2] != g.albedo[2])) {
    const auto rgb = [](const float* c) {
      char b[96];
      std::snprintf(b, sizeof b, "(%.9g, %.9g, %.9g)", double(c[0]), double(c[1]), double(c[2]));
      return std::string(b);
    };
    fail(PRT_ERROR_INVALID_ARGUMENT, "the interreflected transport was baked with albedo " + rgb(g.albedo) +
                                         " but apply_albedo was given " + rgb(fallback) +
                                         ": its bounces saw the bake's albedo, so pass that one");
  }
  bool grey = true;
  const std::vector<float> a = vertex_albedo(s, fallback, &grey);
  if (inter && g.channels != (grey ? 1 : 3))
    fail(PRT_ERROR_INVALID_ARGUMENT, "an interreflected transport takes the albedo it was baked with (" +
                                         std::to_string(g.channels) + " channels)");
  auto t = new_transport(s.vertex_count(), g.order, PRT_UNITS_RADIANCE, grey, g.type);
  std::copy(g.albedo, g.albedo + 3, t->albedo);
  t->type_known = g.type_known;
  const size_t coeffs = size_t(sh_count(g.order));
  for (size_t v = 0; v < g.vertex_count; ++v)
    for (int c = 0; c < t->channels; ++c) {
      const double scale = a[3 * v + size_t(c)] / kPi;
      const float* in = &g.data[(v * size_t(g.channels) + size_t(g.channels == 1 ? 0 : c)) * coeffs];
      float* out = &t->data[(v * size_t(t->channels) + size_t(c)) * coeffs];
      for (size_t k = 0; k < coeffs; ++k) out[k] = float(scale * in[k]);
    }
  return t;
}

}  // namespace prt
