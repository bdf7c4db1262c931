// Transport per texel: rasterising the UV atlas and the gutter; the atlas's bake (the points as
// vertices of a copy of the scene) is atlas.cpp's.
#include "bake/texels.hpp"

#include <algorithm>
#include <cstring>
#include <atomic>
#include <exception>
#include <thread>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include "bake/options.hpp"
#include "context/context.hpp"
#include "core/checked.hpp"
#include "core/error.hpp"
#include "scene/scene.hpp"
#include "sh/sh.hpp"
#include "trace/trace.hpp"

namespace prt {

namespace {

// cross(b - a, c - a), evaluated from the smaller of a and b (lexicographically): an edge's two
// triangles walk it in opposite directions and so get exactly opposite values, which the
// top-left rule needs to give a centre on the edge to exactly one of them.
double edge(const double* a, const double* b, double cx, double cy) {
  if (a[0] < b[0] || (a[0] == b[0] && a[1] < b[1])) return (b[0] - a[0]) * (cy - a[1]) - (b[1] - a[1]) * (cx - a[0]);
  return -((a[0] - b[0]) * (cy - b[1]) - (a[1] - b[1]) * (cx - b[0]));
}

// Whether a centre on the edge a -> b (value 0) belongs to this triangle: of the edge's two
// directions exactly one is owned.
bool owns(const double* a, const double* b) { return b[1] > a[1] || (b[1] == a[1] && b[0] < a[0]); }

struct TexelState {
  uint32_t triangle = 0;
  float w[3] = {0, 0, 0};  // barycentrics of the point, per file corner of the triangle
  double dist = INFINITY;  // edge texels: distance of the centre to the point (texels)
  uint8_t kind = 0;        // 0 none, 1 partly covered (nearest point), 2 centre inside
  uint8_t multi = 0;       // the centre is inside two or more triangles
};

// The point of segment a-b nearest (cx, cy): its parameter t in [0, 1] and squared distance.
void nearest_on_segment(const double* a, const double* b, double cx, double cy, double* t, double* d2) {
  const double ex = b[0] - a[0], ey = b[1] - a[1];
  const double len2 = ex * ex + ey * ey;
  double s = len2 > 0 ? ((cx - a[0]) * ex + (cy - a[1]) * ey) / len2 : 0.0;
  s = std::clamp(s, 0.0, 1.0);
  const double dx = a[0] + s * ex - cx, dy = a[1] + s * ey - cy;
  *t = s;
  *d2 = dx * dx + dy * dy;
}

}  // namespace

TexelPoints rasterize_texels(const prt_scene& s, int uv_set, uint32_t width, uint32_t height) {
  TexelPoints out;
  out.width = width, out.height = height;
  const std::vector<float>& uv = s.corner_uv[uv_set];
  std::vector<TexelState> st(size_t(width) * height);
  const size_t n_tri = s.file_corners.size() / 3;
  for (size_t t = 0; t < n_tri && !uv.empty(); ++t) {
    if (!s.file_traced[t]) continue;
    const float* c = &uv[6 * t];
    bool finite = true;
    for (int i = 0; i < 6; ++i) finite = finite && std::isfinite(c[i]);
    if (!finite) {
      // A mesh without the set has NaN at every corner; count only meshes that have it.
      bool any = false;
      for (int i = 0; i < 6; ++i) any = any || std::isfinite(c[i]);
      out.without_uv += any;
      continue;
    }
    // Texel space: x = u W, y = (1 - v) H (exact in double for float u, v and W, H <= 2^14).
    double p[3][2];
    for (int i = 0; i < 3; ++i) p[i][0] = double(c[2 * i]) * width, p[i][1] = (1.0 - double(c[2 * i + 1])) * height;
    int k[3] = {0, 1, 2};  // the corners in counter-clockwise order (edge functions positive inside)
    double area = edge(p[0], p[1], p[2][0], p[2][1]);
    if (area < 0) std::swap(k[1], k[2]), area = -area;
    if (!(area > 0) || !std::isfinite(area)) {  // finite: every edge value and weight is then finite
      ++out.zero_uv_area;
      continue;
    }
    ++out.triangles;
    const double* a = p[k[0]];
    const double* b = p[k[1]];
    const double* e = p[k[2]];
    const double lo_x = std::min({a[0], b[0], e[0]}), hi_x = std::max({a[0], b[0], e[0]});
    const double lo_y = std::min({a[1], b[1], e[1]}), hi_y = std::max({a[1], b[1], e[1]});
    // The texels the bounding box touches, clamped in double first (a UV of 1e30 must not
    // overflow the conversion to an integer).
    auto clamp_to = [](double v, double hi) { return std::clamp(v, -1.0, hi + 1.0); };
    const long x0 = std::max(0L, long(std::floor(clamp_to(lo_x, width))));
    const long x1 = std::min(long(width) - 1, long(std::ceil(clamp_to(hi_x, width))) - 1);
    const long y0 = std::max(0L, long(std::floor(clamp_to(lo_y, height))));
    const long y1 = std::min(long(height) - 1, long(std::ceil(clamp_to(hi_y, height))) - 1);
    const double* ring[4] = {a, b, e, a};
    for (long y = y0; y <= y1; ++y)
      for (long x = x0; x <= x1; ++x) {
        TexelState& ts = st[size_t(y) * width + size_t(x)];
        const double cx = double(x) + 0.5, cy = double(y) + 0.5;
        const double e0 = edge(b, e, cx, cy), e1 = edge(e, a, cx, cy), e2 = edge(a, b, cx, cy);
        const bool in = (e0 > 0 || (e0 == 0 && owns(b, e))) && (e1 > 0 || (e1 == 0 && owns(e, a))) &&
                        (e2 > 0 || (e2 == 0 && owns(a, b)));
        if (in) {
          if (ts.kind == 2) {
            ts.multi = 1;
            continue;
          }
          ts.kind = 2, ts.triangle = uint32_t(t), ts.dist = 0;
          ts.w[k[0]] = float(e0 / area), ts.w[k[1]] = float(e1 / area), ts.w[k[2]] = float(e2 / area);
          continue;
        }
        if (ts.kind == 2) continue;
        // Partly covered? The square and the triangle overlap unless the square lies wholly
        // outside one edge (with the bounding boxes overlapping: the separating axis test).
        if (!(double(x) < hi_x && double(x + 1) > lo_x && double(y) < hi_y && double(y + 1) > lo_y)) continue;
        bool separated = false;
        for (int i = 0; i < 3 && !separated; ++i) {
          double most = -INFINITY;
          for (int q = 0; q < 4; ++q)
            most = std::max(most, edge(ring[i], ring[i + 1], double(x + (q & 1)), double(y + (q >> 1))));
          separated = most <= 0;
        }
        if (separated) continue;
        // The triangle's point nearest the centre (on an edge: the centre is outside).
        double best = INFINITY, best_t = 0;
        int best_edge = 0;
        for (int i = 0; i < 3; ++i) {
          double tt, d2;
          nearest_on_segment(ring[i], ring[i + 1], cx, cy, &tt, &d2);
          if (d2 < best) best = d2, best_t = tt, best_edge = i;
        }
        const double dist = std::sqrt(best);
        if (ts.kind == 1 && !(dist < ts.dist)) continue;
        ts.kind = 1, ts.triangle = uint32_t(t), ts.dist = dist;
        ts.w[0] = ts.w[1] = ts.w[2] = 0;
        ts.w[k[best_edge]] = float(1.0 - best_t);
        ts.w[k[(best_edge + 1) % 3]] = float(best_t);
      }
  }
  // The points, in texel order.
  for (size_t i = 0; i < st.size(); ++i) {
    const TexelState& ts = st[i];
    if (ts.kind == 0) continue;
    out.overlapped += ts.multi;
    out.texel.push_back(uint32_t(i));
    out.inside.push_back(ts.kind == 2);
    const uint32_t* v = &s.file_corners[3 * size_t(ts.triangle)];
    double pos[3] = {0, 0, 0}, nrm[3] = {0, 0, 0}, alb[3] = {0, 0, 0};
    bool has_albedo = true;
    for (int j = 0; j < 3; ++j) {
      const double w = ts.w[j];
      for (int a = 0; a < 3; ++a) {
        pos[a] += w * s.positions[3 * size_t(v[j]) + size_t(a)];
        nrm[a] += w * s.normals[3 * size_t(v[j]) + size_t(a)];
        alb[a] += w * s.albedo[3 * size_t(v[j]) + size_t(a)];
      }
      has_albedo = has_albedo && s.has_albedo[v[j]];
    }
    // A baseColorTexture: sampled at the point (its UV interpolated as its position), times the
    // albedo without it there.
    const size_t c0 = 3 * size_t(ts.triangle);
    if (!s.corner_texture.empty() && s.corner_texture[c0] >= 0) {
      double uv[2] = {0, 0}, base[3] = {0, 0, 0};
      for (int j = 0; j < 3; ++j) {
        const double w = ts.w[j];
        for (int a = 0; a < 2; ++a) uv[a] += w * s.corner_texture_uv[2 * (c0 + size_t(j)) + size_t(a)];
        for (int a = 0; a < 3; ++a) base[a] += w * s.corner_base_albedo[3 * (c0 + size_t(j)) + size_t(a)];
      }
      double tex[3];
      s.textures[size_t(s.corner_texture[c0])]->sample(uv[0], uv[1], tex);
      for (int a = 0; a < 3; ++a) alb[a] = base[a] * tex[a];
      has_albedo = true;
    }
    double len = std::sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
    if (!(len > 1e-12)) {
      // Opposed corner normals: the triangle's own (in its winding).
      const float* p0 = &s.positions[3 * size_t(v[0])];
      const float* p1 = &s.positions[3 * size_t(v[1])];
      const float* p2 = &s.positions[3 * size_t(v[2])];
      const double u[3] = {double(p1[0]) - p0[0], double(p1[1]) - p0[1], double(p1[2]) - p0[2]};
      const double w[3] = {double(p2[0]) - p0[0], double(p2[1]) - p0[1], double(p2[2]) - p0[2]};
      nrm[0] = u[1] * w[2] - u[2] * w[1], nrm[1] = u[2] * w[0] - u[0] * w[2], nrm[2] = u[0] * w[1] - u[1] * w[0];
      len = std::sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
    }
    for (int a = 0; a < 3; ++a) {
      out.positions.push_back(float(pos[a]));
      out.normals.push_back(float(nrm[a] / len));
      out.albedo.push_back(has_albedo ? std::clamp(float(alb[a]), 0.0f, 1.0f) : 0.0f);
    }
    out.has_albedo.push_back(has_albedo);
    out.triangle.push_back(ts.triangle);
  }
  return out;
}

void dilate_texels(uint32_t width, uint32_t height, size_t row, int rings, std::vector<float>& coverage,
                   std::vector<float>& values, std::vector<float>* extra) {
  std::vector<uint32_t> ring;
  std::vector<float> mean, mean_extra;
  std::vector<double> sum(row), sum_extra(row);
  for (int r = 0; r < rings; ++r) {
    ring.clear(), mean.clear(), mean_extra.clear();
    for (uint32_t y = 0; y < height; ++y)
      for (uint32_t x = 0; x < width; ++x) {
        const size_t i = size_t(y) * width + x;
        if (coverage[i] != 0) continue;
        size_t n = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const long nx = long(x) + dx, ny = long(y) + dy;
            if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= long(width) || ny >= long(height)) continue;
            const size_t j = size_t(ny) * width + size_t(nx);
            if (coverage[j] == 0) continue;
            if (n++ == 0) std::fill(sum.begin(), sum.end(), 0.0), std::fill(sum_extra.begin(), sum_extra.end(), 0.0);
            for (size_t q = 0; q < row; ++q) sum[q] += values[j * row + q];
            if (extra)
              for (size_t q = 0; q < row; ++q) sum_extra[q] += (*extra)[j * row + q];
          }
        if (n == 0) continue;
        ring.push_back(uint32_t(i));
        for (size_t q = 0; q < row; ++q) mean.push_back(float(sum[q] / double(n)));
        if (extra)
          for (size_t q = 0; q < row; ++q) mean_extra.push_back(float(sum_extra[q] / double(n)));
      }
    if (ring.empty()) break;
    // Applied after the scan, so each ring sees only the texels filled before it.
    for (size_t j = 0; j < ring.size(); ++j) {
      const size_t i = ring[j];
      coverage[i] = 0.5f;
      std::copy(&mean[j * row], &mean[j * row] + row, &values[i * row]);
      if (extra) std::copy(&mean_extra[j * row], &mean_extra[j * row] + row, &(*extra)[i * row]);
    }
  }
}

int check_texel_desc(const prt_texel_desc& td, const char* const names[4]) {
  auto bad = [&](int field, const std::string& m) {
    fail(PRT_ERROR_INVALID_ARGUMENT, std::string(names[field]) + " " + m);
  };
  if (td.width < 1 || td.width > kMaxTexelSide) bad(0, std::to_string(td.width) + " is outside 1.." + std::to_string(kMaxTexelSide));
  if (td.height < 1 || td.height > kMaxTexelSide)
    bad(1, std::to_string(td.height) + " is outside 1.." + std::to_string(kMaxTexelSide));
  if (uint64_t(td.width) * td.height > kMaxTexels)
    bad(0, "x " + std::string(names[1]) + ": " + std::to_string(td.width) + " x " + std::to_string(td.height) +
               " texels exceed " + std::to_string(kMaxTexels));
  if (td.uv_set != 0 && td.uv_set != 1) bad(2, std::to_string(td.uv_set) + " is neither 0 nor 1");
  if (td.gutter != PRT_GUTTER_NONE && (td.gutter < 0 || td.gutter > 64))
    bad(3, std::to_string(td.gutter) + " is outside 1..64 (0 = 4, PRT_GUTTER_NONE = none)");
  return td.gutter == PRT_GUTTER_NONE ? 0 : td.gutter == 0 ? 4 : td.gutter;
}

}  // namespace prt
