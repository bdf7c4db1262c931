// Albedo: each vertex's (its own or the bake's), and T = rho/pi * G applied after the bake
// (apply_albedo, prt_transport_apply_albedo; bake.hpp). The rows' storage is lib/transport's.
#pragma once

#include <vector>

#include "bake/bake.hpp"

namespace prt {

// The albedo of each vertex (its own, else `fallback`), 3 per vertex, and whether every one is
// grey.
std::vector<float> vertex_albedo(const prt_scene& s, const float fallback[3], bool* grey);

}  // namespace prt
