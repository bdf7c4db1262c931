// The C descriptors as the core's options (lib/api/api.cpp), every field checked first: the
// size rule (api/desc.hpp) and enum fields read as ints (api/boundary.hpp).
#pragma once

#include "api/boundary.hpp"
#include "api/desc.hpp"
#include "env/project.hpp"
#include "prt.h"

namespace prt::api {

// `cube`: the layout matters (a cube map, or a file that may be a cube-map folder); the
// lat-long call ignores it.
inline prt::ProjectOptions project_options(const prt_project_desc* desc, bool cube = true) {
  prt::ProjectOptions opt;
  if (!desc) return opt;
  const prt_project_desc pd = read_desc(desc);
  const prt_project_desc* d = &pd;
  opt.order = d->order;
  if (cube) opt.layout = checked_enum(d->layout, PRT_LAYOUT_GAMES202, "layout", "prt_cube_layout");
  opt.precision = checked_enum(d->precision, PRT_PRECISION_DOUBLE, "precision", "prt_precision");
  opt.window = checked_enum(d->window, PRT_WINDOW_NONNEG, "window", "prt_window");
  opt.window_width = d->window_width;
  return opt;
}

inline prt_ldr_decode ldr_of(const prt_project_desc* d) {
  const int ldr = d ? enum_int(read_desc(d).ldr) : int(PRT_LDR_SRGB);
  require(ldr == PRT_LDR_SRGB || ldr == PRT_LDR_GAMMA22 || ldr == PRT_LDR_LINEAR,
          "prt_project_desc.ldr is " + std::to_string(ldr) + ", not a prt_ldr_decode");
  return prt_ldr_decode(ldr);
}

// A caller's bake descriptor (NULL: the defaults, order 2), its size rule and enum fields checked.
inline prt_bake_desc bake_desc_of(const prt_bake_desc* desc) {
  check_desc(desc);
  prt_bake_desc d = {sizeof d};
  d.order = 2;
  if (desc) d = read_desc(desc);
  d.type = checked_enum(d.type, PRT_TRANSPORT_INTERREFLECTED, "prt_bake_desc.type", "prt_transport_type");
  d.sampler = checked_enum(d.sampler, PRT_SAMPLER_COSINE, "prt_bake_desc.sampler", "prt_sampler");
  d.estimator = checked_enum(d.estimator, PRT_ESTIMATOR_CONTROL_VARIATE, "prt_bake_desc.estimator", "prt_estimator");
  d.units = checked_enum(d.units, PRT_UNITS_GEOMETRIC, "prt_bake_desc.units", "prt_units");
  d.precision = checked_enum(d.precision, PRT_PRECISION_DOUBLE, "prt_bake_desc.precision", "prt_precision");
  return d;
}

}  // namespace prt::api
