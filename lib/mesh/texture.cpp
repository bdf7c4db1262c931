#include "mesh/texture.hpp"

#include <algorithm>
#include <cmath>

namespace prt {

long long wrap_texel(long long i, long long size, int mode) {
  if (mode == 33071) return std::min(std::max(i, 0ll), size - 1);  // CLAMP_TO_EDGE
  if (mode == 33648) {                                              // MIRRORED_REPEAT
    long long p = i % (2 * size);
    if (p < 0) p += 2 * size;
    return p < size ? p : 2 * size - 1 - p;
  }
  long long p = i % size;
  return p < 0 ? p + size : p;
}

void AlbedoTexture::sample(double u, double v, double* out) const {
  const long long w = width, h = height;
  if (!std::isfinite(u) || !std::isfinite(v)) u = v = 0.0;
  u = std::fmod(u, 1 << 20);
  v = std::fmod(v, 1 << 20);
  const double x = u * double(w) - 0.5, y = v * double(h) - 0.5;
  auto texel = [&](long long tx, long long ty, double* c) {
    const float* p = &rgb[3 * (size_t(ty) * size_t(w) + size_t(tx))];
    for (int k = 0; k < 3; ++k) c[k] = p[k];
  };
  if (nearest) {
    texel(wrap_texel((long long)std::floor(x + 0.5), w, wrap_s), wrap_texel((long long)std::floor(y + 0.5), h, wrap_t), out);
    return;
  }
  const double fx = std::floor(x), fy = std::floor(y);
  const double ax = x - fx, ay = y - fy;
  const long long x0 = (long long)fx, y0 = (long long)fy;
  double c[4][3];
  texel(wrap_texel(x0, w, wrap_s), wrap_texel(y0, h, wrap_t), c[0]);
  texel(wrap_texel(x0 + 1, w, wrap_s), wrap_texel(y0, h, wrap_t), c[1]);
  texel(wrap_texel(x0, w, wrap_s), wrap_texel(y0 + 1, h, wrap_t), c[2]);
  texel(wrap_texel(x0 + 1, w, wrap_s), wrap_texel(y0 + 1, h, wrap_t), c[3]);
  for (int k = 0; k < 3; ++k) out[k] = (1 - ay) * ((1 - ax) * c[0][k] + ax * c[1][k]) + ay * ((1 - ax) * c[2][k] + ax * c[3][k]);
}

}  // namespace prt
