// Camera math shared by prt-render, prt-view and the tests: a look-at camera with a perspective
// field of view, matrices column-major as OpenGL takes them.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

namespace prt_render {

struct Vec3 {
  double x = 0, y = 0, z = 0;
};
inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(Vec3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double length(Vec3 a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalize(Vec3 a) { return a * (1.0 / length(a)); }

using Mat4 = std::array<float, 16>;  // column-major: m[4 * column + row]

// A perspective look-at camera. The field of view is vertical unless fov_horizontal.
struct Camera {
  Vec3 eye{0, 0, 3};
  Vec3 target{0, 0, 0};
  Vec3 up{0, 1, 0};
  double fov_deg = 30;
  bool fov_horizontal = false;
};

// The homework scene's camera (tests/data/games202/prt.xml: nori's fov is along x).
inline Camera homework_camera() {
  Camera c;
  c.eye = {0, 8, 22};
  c.target = {0, 1, 1};
  c.up = {0, 1, 0};
  c.fov_deg = 20;
  c.fov_horizontal = true;
  return c;
}

// The camera basis: right, true up, forward (unit vectors).
struct Basis {
  Vec3 right, up, forward;
};
inline Basis camera_basis(const Camera& c) {
  Basis b;
  b.forward = normalize(c.target - c.eye);
  b.right = normalize(cross(b.forward, c.up));
  b.up = cross(b.right, b.forward);
  return b;
}

// tan of the half field of view along x and y for an image of aspect width/height.
inline void half_tangents(const Camera& c, double aspect, double* tx, double* ty) {
  const double t = std::tan(c.fov_deg * M_PI / 360.0);
  if (c.fov_horizontal) {
    *tx = t;
    *ty = t / aspect;
  } else {
    *ty = t;
    *tx = t * aspect;
  }
}

// The (unnormalised) world direction through pixel (px, py) of a w x h image, row 0 at the top,
// pixel centres at +0.5: what the rasteriser samples.
inline Vec3 pixel_ray(const Camera& c, int w, int h, double px, double py) {
  const Basis b = camera_basis(c);
  double tx, ty;
  half_tangents(c, double(w) / h, &tx, &ty);
  const double nx = 2.0 * (px + 0.5) / w - 1.0;
  const double ny = 1.0 - 2.0 * (py + 0.5) / h;
  return b.forward + b.right * (nx * tx) + b.up * (ny * ty);
}

inline Mat4 view_matrix(const Camera& c) {
  const Basis b = camera_basis(c);
  Mat4 m{};
  const Vec3 r = b.right, u = b.up, f = b.forward;
  m[0] = float(r.x), m[4] = float(r.y), m[8] = float(r.z), m[12] = float(-dot(r, c.eye));
  m[1] = float(u.x), m[5] = float(u.y), m[9] = float(u.z), m[13] = float(-dot(u, c.eye));
  m[2] = float(-f.x), m[6] = float(-f.y), m[10] = float(-f.z), m[14] = float(dot(f, c.eye));
  m[15] = 1;
  return m;
}

inline Mat4 projection_matrix(const Camera& c, double aspect, double znear, double zfar) {
  double tx, ty;
  half_tangents(c, aspect, &tx, &ty);
  Mat4 m{};
  m[0] = float(1.0 / tx);
  m[5] = float(1.0 / ty);
  m[10] = float(-(zfar + znear) / (zfar - znear));
  m[11] = -1;
  m[14] = float(-2.0 * zfar * znear / (zfar - znear));
  return m;
}

inline Mat4 multiply(const Mat4& a, const Mat4& b) {
  Mat4 m{};
  for (int col = 0; col < 4; ++col)
    for (int row = 0; row < 4; ++row) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += double(a[4 * k + row]) * b[4 * col + k];
      m[4 * col + row] = float(s);
    }
  return m;
}

// Near and far planes that hold a bounding sphere (centre, radius) seen from the eye.
inline void clip_planes(const Camera& c, Vec3 centre, double radius, double* znear, double* zfar) {
  const double d = dot(centre - c.eye, camera_basis(c).forward);
  *zfar = std::max(d + 1.01 * radius, 1e-3 * radius + 1e-6);
  *znear = std::max(d - 1.01 * radius, *zfar * 1e-4);
}

// The default framing: looks at the bounding box's centre from the front (+z), 20 degrees above,
// far enough for the bounding sphere to fit the camera's field of view (the narrower axis).
inline void frame_bounds(Camera& c, Vec3 lo, Vec3 hi, double aspect) {
  const Vec3 centre = (lo + hi) * 0.5;
  const double radius = std::max(0.5 * length(hi - lo), 1e-6);
  double tx, ty;
  half_tangents(c, aspect, &tx, &ty);
  const double dist = 1.02 * radius / std::sin(std::atan(std::min(tx, ty)));
  const double elev = 20 * M_PI / 180;
  c.target = centre;
  c.eye = centre + Vec3{0, std::sin(elev), std::cos(elev)} * dist;
  c.up = {0, 1, 0};
}

}  // namespace prt_render
