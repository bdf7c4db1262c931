#include "bake.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "prt.hpp"

namespace prt_render {

namespace {

[[noreturn]] void fail(const std::string& msg) { throw std::runtime_error(msg); }

// Whether the file starts with the .prtt magic "PRTT" (else it is read as transport.txt).
bool starts_with_magic(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(path + ": cannot open: " + std::strerror(errno));
  char magic[4] = {0, 0, 0, 0};
  f.read(magic, 4);
  return f.gcount() == 4 && std::memcmp(magic, "PRTT", 4) == 0;
}

}  // namespace

Bake load_bake(const BakeInputs& in) {
  Bake b;

  // The light (no context needed).
  prt::Light light = prt::light_read(nullptr, in.light);
  b.light = std::move(light.rgb);
  b.light_order = light.order;

  // The mesh, loaded the way the bake loaded it (same vertices, same corner order).
  prt::Context ctx(in.device, 1);
  prt::Scene scene(ctx);
  scene.load_mesh(in.mesh);
  const prt_scene_data data = scene.data();
  if (data.corner_triangle_count == 0) fail(in.mesh + ": no triangles");
  b.corners = 3 * data.corner_triangle_count;

  // The transport: the binary file, or the homework's transport.txt (the library reads it for
  // this scene's vertices: the counts and every vertex's corners checked).
  const bool binary = starts_with_magic(in.transport);
  const prt::Transport t = binary ? prt::Transport::read(ctx.get(), in.transport)
                                  : prt::Transport::read_homework(ctx.get(), in.transport, scene);
  const prt_transport_info info = t.info();
  if (info.vertex_count != data.vertex_count)
    fail(in.transport + ": " + std::to_string(info.vertex_count) + " vertices, but " + in.mesh +
         " has " + std::to_string(data.vertex_count) + " (was it baked from this mesh?)");
  b.transport_order = info.order;
  b.channels = info.channels;
  b.geometric = info.units == PRT_UNITS_GEOMETRIC;  // the homework's transport.txt holds T pi / rho
  b.rows = info.vertex_count;
  const prt::View<const float> table = t.data();
  if (t.has_std_error()) {
    const prt::View<const float> se = t.std_error();
    const size_t per_row = size_t(info.channels) * size_t(prt_sh_count(info.order));
    b.has_error_map = true;
    b.vertex_error.assign(b.rows, 0.0);
    for (size_t r = 0; r < b.rows; ++r) {
      double sum = 0;
      for (size_t i = 0; i < per_row; ++i) sum += double(se[r * per_row + i]) * double(se[r * per_row + i]);
      b.vertex_error[r] = std::sqrt(sum);
    }
  }

  // Keep the bands both sides have: sum_k L_k T_k over the common ones.
  b.order = std::min(b.transport_order, b.light_order);
  const size_t n_full = size_t(prt_sh_count(b.transport_order));
  const size_t n = size_t(prt_sh_count(b.order));
  const size_t stride = size_t(b.channels) * n;
  b.transport.resize(b.rows * stride);
  for (size_t r = 0; r < b.rows; ++r)
    for (int c = 0; c < b.channels; ++c)
      std::memcpy(&b.transport[r * stride + c * n], &table[(r * b.channels + c) * n_full], n * sizeof(float));

  // One vertex per corner.
  b.positions.resize(3 * b.corners);
  b.scale.resize(3 * b.corners);
  b.row.resize(b.corners);
  const double inv_pi = 1.0 / M_PI;
  for (size_t i = 0; i < b.corners; ++i) {
    const uint32_t v = data.corners[i];
    for (int a = 0; a < 3; ++a) b.positions[3 * i + a] = data.positions[3 * size_t(v) + a];
    b.row[i] = v;
    for (int c = 0; c < 3; ++c) {
      double s = 1;
      if (b.geometric) {
        const double rho = data.has_albedo[v] ? data.albedo[3 * size_t(v) + c] : in.albedo[c];
        s = rho * inv_pi;
      }
      b.scale[3 * i + c] = float(s);
    }
  }
  b.lo = {INFINITY, INFINITY, INFINITY};
  b.hi = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < b.corners; ++i) {
    const float* p = &b.positions[3 * i];
    b.lo = {std::min(b.lo.x, double(p[0])), std::min(b.lo.y, double(p[1])), std::min(b.lo.z, double(p[2]))};
    b.hi = {std::max(b.hi.x, double(p[0])), std::max(b.hi.y, double(p[1])), std::max(b.hi.z, double(p[2]))};
  }
  return b;
}

void corner_colour(const Bake& b, const std::vector<double>& light, size_t corner, double out[3]) {
  const size_t n = size_t(prt_sh_count(b.order));
  const float* t = &b.transport[size_t(b.row[corner]) * b.channels * n];
  for (int c = 0; c < 3; ++c) {
    const float* tc = t + (b.channels == 3 ? c : 0) * n;
    double s = 0;
    for (size_t k = 0; k < n; ++k) s += light[3 * k + c] * tc[k];
    out[c] = s * b.scale[3 * corner + c];
  }
}

std::vector<double> rotate_light_y(const std::vector<double>& rgb, int order, double degrees) {
  double r[9];
  prt::check(prt_rotation_axis_angle(0, 1, 0, degrees, r));
  std::vector<double> out(rgb.size());
  prt::check(prt_sh_rotate(order, 3, r, rgb.data(), out.data()));
  return out;
}

void light_radiance(const std::vector<double>& rgb, int order, Vec3 d, double out[3]) {
  std::vector<double> y(size_t(prt_sh_count(order)));
  prt::check(prt_sh_eval(order, d.x, d.y, d.z, y.data()));
  for (int c = 0; c < 3; ++c) {
    double s = 0;
    for (size_t k = 0; k < y.size(); ++k) s += rgb[3 * k + c] * y[k];
    out[c] = s;
  }
}

}  // namespace prt_render
