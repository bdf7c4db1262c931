// Sample directions on the sphere, deterministic per (seed, vertex): each vertex draws from its
// own counter-based stream, so results do not depend on how vertices are split over threads.
#pragma once

#include <cstdint>

#include "prt.h"

namespace prt {

// Randomised QMC: the hemisphere samplers draw this many independent randomisations of a point
// set per vertex; the spread of their estimates is the error estimate (docs/accuracy.md).
constexpr uint32_t kReplicates = 4;

// Whether a sampler draws over the normal's hemisphere (HEMISPHERE, COSINE) rather than the
// sphere (RANDOM, STRATIFIED, FIBONACCI, whose lower half is dropped).
bool hemisphere_sampler(prt_sampler sampler);

// The number of directions a sampler really draws for a request of n: the homework's
// stratified sampler uses floor(sqrt(n))^2 cells; the hemisphere samplers n rounded up to a
// multiple of kReplicates; the others n.
uint32_t effective_samples(prt_sampler sampler, uint32_t n);

// The hemisphere samplers: n = kReplicates * m directions about the unit normal `normal`,
// replicate-major (replicate r holds [r m, (r+1) m)). Replicate r is the spherical Fibonacci
// lattice (i/m, i/phi) of m points shifted by a random (u0, u1) mod 1 (Cranley-Patterson) and
// mapped to the hemisphere: cos theta = 1 - (i + u0)/m (HEMISPHERE, uniform in solid angle)
// or sqrt(1 - (i + u0)/m) (COSINE), phi = 2 pi frac(i/phi + u1), in the frame of the normal.
// Every point is uniform (or cosine-distributed) on its own, so each replicate is an unbiased
// estimate and the replicates are independent. cosine[i] = cos theta of direction i, the
// exact cosine to the normal.
void hemisphere_directions(prt_sampler sampler, uint32_t n, uint64_t seed, uint64_t vertex, const float normal[3],
                           float* x, float* y, float* z, float* cosine, uint64_t pass = 0);

// Writes effective_samples(sampler, n) unit directions for `vertex` into x, y, z. `pass`
// selects an independent stream (0: prt 0.2's).
void sample_directions(prt_sampler sampler, uint32_t n, uint64_t seed, uint64_t vertex, float* x,
                       float* y, float* z, uint64_t pass = 0);

}  // namespace prt
