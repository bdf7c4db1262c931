// Albedo and the transport's storage: T = rho/pi * G per vertex and channel, from the bake
// (store_vertex) or after it (apply_albedo, prt_transport_apply_albedo).
#pragma once

#include <memory>
#include <vector>

#include "bake/bake.hpp"

namespace prt {

// The albedo of each vertex (its own, else `fallback`), 3 per vertex, and whether every one is
// grey.
std::vector<float> vertex_albedo(const prt_scene& s, const float fallback[3], bool* grey);

// An empty transport of `vertices` rows: one channel when grey (or geometric and not
// interreflected), else three.
std::unique_ptr<prt_transport> new_transport(size_t vertices, int order, prt_units units, bool grey,
                                             prt_transport_type type);

// Writes geometric transport g of scene vertex v into row `row` of t, scaled by rho/pi per
// channel in radiance units.
void store_vertex(prt_transport& t, const std::vector<float>& albedo, size_t row, size_t v, const double* g);

}  // namespace prt
