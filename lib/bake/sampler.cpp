#include "bake/sampler.hpp"
#include "core/math.hpp"

#include <algorithm>
#include <cmath>
#include <vector>
#include "core/pmath.hpp"

namespace prt {

namespace {


// splitmix64: a well-mixed 64-bit hash, used to seed a per-vertex stream.
uint64_t mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// A small counter-based generator: uniform doubles in [0, 1) with 53 random bits.
struct Stream {
  uint64_t state;
  // pass 0 is prt 0.2's stream; a target-error bake's later passes draw independent ones.
  Stream(uint64_t seed, uint64_t vertex, uint64_t pass)
      : state(mix(mix(seed) ^ (vertex * 0xd1b54a32d192ed03ull) ^ (pass * 0x8cb92ba72f3d8dd7ull))) {}
  double next() {
    state = mix(state);
    return double(state >> 11) * 0x1.0p-53;
  }
};

void store(double cz, double phi, uint32_t i, float* x, float* y, float* z) {
  const double s = std::sqrt(std::max(0.0, 1.0 - cz * cz));
  x[i] = float(s * pm::cos(phi));
  y[i] = float(s * pm::sin(phi));
  z[i] = float(cz);
}

// A uniformly random rotation (Shoemake's quaternion method), as a row-major 3x3 matrix.
void random_rotation(Stream& rng, double r[9]) {
  const double u1 = rng.next(), u2 = 2 * kPi * rng.next(), u3 = 2 * kPi * rng.next();
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  const double qw = a * pm::sin(u2), qx = a * pm::cos(u2), qy = b * pm::sin(u3), qz = b * pm::cos(u3);
  r[0] = 1 - 2 * (qy * qy + qz * qz), r[1] = 2 * (qx * qy - qw * qz), r[2] = 2 * (qx * qz + qw * qy);
  r[3] = 2 * (qx * qy + qw * qz), r[4] = 1 - 2 * (qx * qx + qz * qz), r[5] = 2 * (qy * qz - qw * qx);
  r[6] = 2 * (qx * qz - qw * qy), r[7] = 2 * (qy * qz + qw * qx), r[8] = 1 - 2 * (qx * qx + qy * qy);
}

}  // namespace

bool hemisphere_sampler(prt_sampler sampler) {
  return sampler == PRT_SAMPLER_HEMISPHERE || sampler == PRT_SAMPLER_COSINE;
}

uint32_t effective_samples(prt_sampler sampler, uint32_t n) {
  if (hemisphere_sampler(sampler)) return std::max(kReplicates, (n + kReplicates - 1) / kReplicates * kReplicates);
  if (sampler != PRT_SAMPLER_STRATIFIED) return n;
  uint32_t m = uint32_t(std::sqrt(double(n)));
  while (uint64_t(m + 1) * (m + 1) <= n) ++m;
  while (uint64_t(m) * m > n) --m;
  return m * m;
}

void sample_directions(prt_sampler sampler, uint32_t n, uint64_t seed, uint64_t vertex, float* x,
                       float* y, float* z, uint64_t pass) {
  Stream rng(seed, vertex, pass);
  switch (sampler) {
    case PRT_SAMPLER_RANDOM:
      for (uint32_t i = 0; i < n; ++i) {
        const double cz = 1 - 2 * rng.next();
        store(cz, 2 * kPi * rng.next(), i, x, y, z);
      }
      return;
    case PRT_SAMPLER_STRATIFIED: {
      // The homework: cells of (x, y) in [0,1)^2 jittered, theta = 2 acos(sqrt(1 - x)) (so
      // cos theta = 1 - 2x), phi = 2 pi y.
      const uint32_t m = uint32_t(std::lround(std::sqrt(double(effective_samples(sampler, n)))));
      uint32_t i = 0;
      for (uint32_t a = 0; a < m; ++a)
        for (uint32_t b = 0; b < m; ++b, ++i) {
          const double u = (a + rng.next()) / m, v = (b + rng.next()) / m;
          store(1 - 2 * u, 2 * kPi * v, i, x, y, z);
        }
      return;
    }
    default: {  // spherical Fibonacci, randomly rotated per vertex
      double r[9];
      random_rotation(rng, r);
      const double golden = 0.61803398874989484820;  // 1/phi
      for (uint32_t i = 0; i < n; ++i) {
        const double cz = 1 - (2.0 * i + 1) / n;
        const double f = double(i) * golden;
        const double phi = 2 * kPi * (f - std::floor(f));
        const double s = std::sqrt(std::max(0.0, 1 - cz * cz));
        const double px = s * pm::cos(phi), py = s * pm::sin(phi);
        x[i] = float(r[0] * px + r[1] * py + r[2] * cz);
        y[i] = float(r[3] * px + r[4] * py + r[5] * cz);
        z[i] = float(r[6] * px + r[7] * py + r[8] * cz);
      }
      return;
    }
  }
}

void hemisphere_directions(prt_sampler sampler, uint32_t n, uint64_t seed, uint64_t vertex, const float normal[3],
                           float* x, float* y, float* z, float* cosine, uint64_t pass) {
  Stream rng(seed, vertex, pass);
  // The frame of the normal (Duff et al. 2017, "Building an Orthonormal Basis, Revisited").
  const double nx = normal[0], ny = normal[1], nz = normal[2];
  const double sign = std::copysign(1.0, nz);
  const double a = -1.0 / (sign + nz), b = nx * ny * a;
  const double tx = 1 + sign * nx * nx * a, ty = sign * b, tz = -sign * nx;
  const double bx = b, by = sign + ny * ny * a, bz = -ny;
  const bool cosine_weighted = sampler == PRT_SAMPLER_COSINE;
  const uint32_t m = n / kReplicates;
  // cos and sin of 2 pi frac(i / phi), i < m: the same for every vertex, so kept per thread.
  thread_local std::vector<double> tc, ts;
  if (tc.size() != m) {
    const double golden = 0.61803398874989484820;  // 1/phi
    tc.resize(m), ts.resize(m);
    for (uint32_t i = 0; i < m; ++i) {
      const double f = double(i) * golden;
      tc[i] = pm::cos(2 * kPi * (f - std::floor(f)));
      ts[i] = pm::sin(2 * kPi * (f - std::floor(f)));
    }
  }
  for (uint32_t r = 0; r < kReplicates; ++r) {
    const double u0 = rng.next(), u1 = rng.next();
    double su, cu;
    pm::sincos(2 * kPi * u1, &su, &cu);
    float* xr = x + size_t(r) * m;
    float* yr = y + size_t(r) * m;
    float* zr = z + size_t(r) * m;
    float* cr = cosine + size_t(r) * m;
    for (uint32_t i = 0; i < m; ++i) {
      const double u = (double(i) + u0) / m;
      // cos theta, and sin theta = sqrt(1 - cos^2) without the cancellation near the pole.
      const double cz = cosine_weighted ? std::sqrt(1 - u) : 1 - u;
      const double st = cosine_weighted ? std::sqrt(u) : std::sqrt(u * (2 - u));
      const double c = tc[i] * cu - ts[i] * su, s = ts[i] * cu + tc[i] * su;  // phi + 2 pi u1
      const double px = st * c, py = st * s;
      xr[i] = float(tx * px + bx * py + nx * cz);
      yr[i] = float(ty * px + by * py + ny * cz);
      zr[i] = float(tz * px + bz * py + nz * cz);
      cr[i] = float(cz);
    }
  }
}

}  // namespace prt
