// The truncation error of a bake's order (docs/lighting.md section 4): what prt_homework_bake's
// PRT_ORDER_AUTO and max_order measure, on a sample of the scene's vertices.
#pragma once

#include <cstddef>
#include <vector>

#include "prt.h"

namespace prt::homework {

struct Truncation {
  std::vector<double> error;  // error[n]: the relative RMS error of the radiance at order n
  size_t vertices = 0;        // the sample's
};

// The exit radiance sum_k L_kc T_vk of the sample's vertices at each order n <= max_order
// against order max_order, for bake d of `scene` (vertex_count vertices) and light (3
// (max_order+1)^2 coefficients, unwindowed). A failed call throws Failure with its message (ctx is scene's context).
Truncation truncation_errors(prt_context* ctx, prt_scene* scene, prt_bake_desc d, size_t vertex_count, const std::vector<double>& light,
                             int max_order);

}  // namespace prt::homework
