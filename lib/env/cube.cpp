#include "core/math.hpp"
#include "env/cube.hpp"

#include <cmath>
#include "core/pmath.hpp"

namespace prt {

const char* const kFaceNames[6] = {"posx", "negx", "posy", "negy", "posz", "negz"};

namespace {


// Indexed by prt_face. GL: the OpenGL/Direct3D table, e.g. posx = (1, -v, -u).
constexpr double kGl[6][9] = {
    {0, 0, -1, 0, -1, 0, 1, 0, 0},   // posx ( 1, -v, -u)
    {0, 0, 1, 0, -1, 0, -1, 0, 0},   // negx (-1, -v,  u)
    {1, 0, 0, 0, 0, 1, 0, 1, 0},     // posy ( u,  1,  v)
    {1, 0, 0, 0, 0, -1, 0, -1, 0},   // negy ( u, -1, -v)
    {1, 0, 0, 0, -1, 0, 0, 0, 1},    // posz ( u, -v,  1)
    {-1, 0, 0, 0, -1, 0, 0, 0, -1},  // negz (-u, -v, -1)
};

// The homework skeleton's cubemapFaceDirections, listed there as negx posx posy negy posz negz;
// here re-indexed by prt_face (so by file name).
constexpr double kGames202[6][9] = {
    {0, 0, 1, 0, -1, 0, 1, 0, 0},    // posx
    {0, 0, 1, 0, -1, 0, -1, 0, 0},   // negx
    {1, 0, 0, 0, 0, -1, 0, -1, 0},   // posy (lands on -Y, as the homework computes)
    {1, 0, 0, 0, 0, 1, 0, 1, 0},     // negy
    {-1, 0, 0, 0, -1, 0, 0, 0, -1},  // posz (lands on -Z)
    {1, 0, 0, 0, -1, 0, 0, 0, 1},    // negz
};

// F(a, b) = atan2(a b, sqrt(a^2 + b^2 + 1)): the solid angle of the face region [0,a] x [0,b].
double corner(double a, double b) { return pm::atan2(a * b, std::sqrt(a * a + b * b + 1.0)); }

}  // namespace

std::array<double, 9> cube_axes(prt_cube_layout layout, int face) {
  const double* t = (layout == PRT_LAYOUT_GAMES202 ? kGames202 : kGl)[face];
  std::array<double, 9> a{};
  for (int i = 0; i < 9; ++i) a[i] = t[i];
  return a;
}

std::array<double, 3> cube_texel_direction(prt_cube_layout layout, int face, int x, int y, int w) {
  const auto a = cube_axes(layout, face);
  const double u = 2.0 * (x + 0.5) / w - 1.0, v = 2.0 * (y + 0.5) / w - 1.0;
  std::array<double, 3> d{};
  for (int i = 0; i < 3; ++i) d[i] = a[i] * u + a[3 + i] * v + a[6 + i];
  const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  for (double& c : d) c /= n;
  return d;
}

std::vector<double> cube_solid_angles(int w) {
  // Corner values first, so each is computed once and shared texels telescope exactly.
  std::vector<double> edge(size_t(w) + 1);
  for (int i = 0; i <= w; ++i) edge[i] = 2.0 * i / w - 1.0;
  std::vector<double> f((size_t(w) + 1) * (w + 1));
  for (int j = 0; j <= w; ++j)
    for (int i = 0; i <= w; ++i) f[size_t(j) * (w + 1) + i] = corner(edge[i], edge[j]);
  std::vector<double> out(size_t(w) * w);
  for (int y = 0; y < w; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t r0 = size_t(y) * (w + 1), r1 = size_t(y + 1) * (w + 1);
      out[size_t(y) * w + x] = f[r0 + x] - f[r1 + x] - f[r0 + x + 1] + f[r1 + x + 1];
    }
  return out;
}

std::vector<double> latlong_row_solid_angles(int width, int height) {
  // (2 pi / W)(sin e_top - sin e_bottom) written as a product, free of cancellation.
  std::vector<double> out(static_cast<size_t>(height));
  const double half = 0.5 * kPi / height;
  for (int row = 0; row < height; ++row) {
    const double mid = kPi * (0.5 - (row + 0.5) / height);
    out[row] = (2.0 * kPi / width) * 2.0 * pm::cos(mid) * pm::sin(half);
  }
  return out;
}

}  // namespace prt
