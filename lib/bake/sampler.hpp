// Sample directions on the sphere, deterministic per (seed, vertex): each vertex draws from its
// own counter-based stream, so results do not depend on how vertices are split over threads.
#pragma once

#include <cstdint>

#include "prt.h"

namespace prt {

// The number of directions a sampler really draws for a request of n: the homework's
// stratified sampler uses floor(sqrt(n))^2 cells; the others use n.
uint32_t effective_samples(prt_sampler sampler, uint32_t n);

// Writes effective_samples(sampler, n) unit directions for `vertex` into x, y, z.
void sample_directions(prt_sampler sampler, uint32_t n, uint64_t seed, uint64_t vertex, float* x,
                       float* y, float* z);

}  // namespace prt
