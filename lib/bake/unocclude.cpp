// Texels inside or behind geometry (texels.hpp, unocclude_texels; docs/conventions.md section 6):
// 5 closest-hit rays per texel point, the point moved out past a back face within its texel or
// the texel dropped for the gutter to fill.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <thread>

#include "bake/texels.hpp"
#include "context/context.hpp"
#include "scene/scene.hpp"
#include "trace/trace.hpp"

namespace prt {

namespace {

void sub3(const float* a, const float* b, double* out) {
  for (int i = 0; i < 3; ++i) out[i] = double(a[i]) - double(b[i]);
}
double dot3(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

}  // namespace

Unoccluded unocclude_texels(const prt_scene& s, int uv_set, double offset, unsigned threads, TexelPoints& tp) {
  const size_t n = tp.texel.size();
  std::vector<uint8_t> state(n, 0);  // 0 valid, 1 moved, 2 invalid
  const std::vector<float>& uv = s.corner_uv[uv_set];
  const trace::Scene& bvh = *s.bvh;
  auto work = [&](size_t begin, size_t end) {
    trace::Stream stream;
    float dx[5], dy[5], dz[5];
    trace::Hit hits[5];
    for (size_t i = begin; i < end; ++i) {
      const size_t t = tp.triangle[i];
      const uint32_t* v = &s.file_corners[3 * t];
      // dP/dx and dP/dy: the triangle's positions against its texel coordinates.
      double q[3][2];
      for (int k = 0; k < 3; ++k)
        q[k][0] = double(uv[6 * t + 2 * size_t(k)]) * tp.width, q[k][1] = (1.0 - double(uv[6 * t + 2 * size_t(k) + 1])) * tp.height;
      double e1[3], e2[3];
      sub3(&s.positions[3 * size_t(v[1])], &s.positions[3 * size_t(v[0])], e1);
      sub3(&s.positions[3 * size_t(v[2])], &s.positions[3 * size_t(v[0])], e2);
      const double a = q[1][0] - q[0][0], b = q[2][0] - q[0][0], c = q[1][1] - q[0][1], d = q[2][1] - q[0][1];
      const double det = a * d - b * c;
      if (!(std::abs(det) > 0)) continue;
      // [e1 e2] = [Px Py] [[a b] [c d]]: [Px Py] = [e1 e2] inverse.
      double axis[2][3];
      for (int k = 0; k < 3; ++k) axis[0][k] = (e1[k] * d - e2[k] * c) / det, axis[1][k] = (-e1[k] * b + e2[k] * a) / det;
      double half[2];
      bool ok = true;
      for (int m = 0; m < 2; ++m) {
        const double len = std::sqrt(dot3(axis[m], axis[m]));
        ok = ok && len > 0 && std::isfinite(len);
        half[m] = 0.5 * len;
        for (double& x : axis[m]) x /= len;
      }
      if (!ok) continue;
      const float* p = &tp.positions[3 * i];
      const float* nn = &tp.normals[3 * i];
      dx[0] = nn[0], dy[0] = nn[1], dz[0] = nn[2];
      for (int r = 0; r < 4; ++r) {
        const double sg = r % 2 ? -1.0 : 1.0;
        const double* ax = axis[r / 2];
        dx[r + 1] = float(sg * ax[0]), dy[r + 1] = float(sg * ax[1]), dz[r + 1] = float(sg * ax[2]);
      }
      const trace::Origin origin{p, nn, offset};
      bvh.closest(origin, dx, dy, dz, nullptr, 5, stream, hits);
      // The origin as make_rays forms it.
      const double o[3] = {double(float(p[0] + offset * nn[0])), double(float(p[1] + offset * nn[1])),
                           double(float(p[2] + offset * nn[2]))};
      int back = 0, nearest = -1;
      double nearest_t = INFINITY;
      for (int r = 0; r < 5; ++r) {
        if (hits[r].triangle == trace::kMissed) continue;
        const uint32_t* tv = &s.triangles[3 * size_t(hits[r].triangle)];
        const double w[3] = {1.0 - double(hits[r].u) - double(hits[r].v), double(hits[r].u), double(hits[r].v)};
        double hp[3] = {0, 0, 0}, hn[3] = {0, 0, 0};
        for (int k = 0; k < 3; ++k)
          for (int j = 0; j < 3; ++j)
            hp[j] += w[k] * s.positions[3 * size_t(tv[k]) + size_t(j)], hn[j] += w[k] * s.normals[3 * size_t(tv[k]) + size_t(j)];
        const double dir[3] = {dx[r], dy[r], dz[r]};
        if (!(dot3(hn, dir) > 0)) continue;  // a front face
        ++back;
        const double h[3] = {hp[0] - o[0], hp[1] - o[1], hp[2] - o[2]};
        const double dist = dot3(h, dir);
        if (r > 0 && dist + offset < half[(r - 1) / 2] && dist < nearest_t) nearest_t = dist, nearest = r;
      }
      if (nearest > 0) {
        float* pm = &tp.positions[3 * i];
        const double step = std::max(0.0, nearest_t) + offset;
        const double dir[3] = {dx[nearest], dy[nearest], dz[nearest]};
        for (int j = 0; j < 3; ++j) pm[j] = float(double(pm[j]) + step * dir[j]);
        state[i] = 1;
      } else if (back == 5) {
        state[i] = 2;
      }
    }
  };
  const size_t chunk = 4096, chunks = (n + chunk - 1) / chunk;
  const unsigned t = std::max(1u, std::min<unsigned>(threads ? threads : std::thread::hardware_concurrency(), unsigned(std::max<size_t>(1, chunks))));
  std::atomic<size_t> next{0};
  std::vector<std::exception_ptr> errors(t);
  auto run = [&](unsigned id) {
    try {
      for (size_t c; (c = next.fetch_add(1)) < chunks;) work(c * chunk, std::min(n, (c + 1) * chunk));
    } catch (...) {
      errors[id] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (unsigned k = 1; k < t; ++k) pool.emplace_back(run, k);
  run(0);
  for (auto& th : pool) th.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
  s.ctx->tracer->check("rtcIntersect1M");
  // The counts, and the invalid points dropped (order kept).
  Unoccluded u;
  size_t w = 0;
  for (size_t i = 0; i < n; ++i) {
    u.moved += state[i] == 1;
    if (state[i] == 2) {
      ++u.invalid;
      continue;
    }
    if (w != i) {
      tp.texel[w] = tp.texel[i], tp.inside[w] = tp.inside[i], tp.has_albedo[w] = tp.has_albedo[i];
      tp.triangle[w] = tp.triangle[i];
      for (int j = 0; j < 3; ++j) {
        tp.positions[3 * w + size_t(j)] = tp.positions[3 * i + size_t(j)];
        tp.normals[3 * w + size_t(j)] = tp.normals[3 * i + size_t(j)];
        tp.albedo[3 * w + size_t(j)] = tp.albedo[3 * i + size_t(j)];
      }
    }
    ++w;
  }
  tp.texel.resize(w), tp.inside.resize(w), tp.has_albedo.resize(w), tp.triangle.resize(w);
  tp.positions.resize(3 * w), tp.normals.resize(3 * w), tp.albedo.resize(3 * w);
  return u;
}

}  // namespace prt
