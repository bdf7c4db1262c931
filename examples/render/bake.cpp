#include "bake.hpp"

#include <algorithm>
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

// The texel EXR (docs/formats.md "Texel transport"), read and checked by the library
// (prt_transport_read_exr): the coefficients of the bands drawn (b.order: those the light has
// too) into b.texel_table.
void load_texels(prt_context* ctx, const std::string& path, int light_order, Bake& b) {
  const prt::Transport t = prt::Transport::read_exr(ctx, path);
  const prt_transport_info info = t.info();
  const int w = int(info.texel_width), hh = int(info.texel_height);
  b.texels = true;
  b.transport_order = info.order;
  b.channels = info.channels;
  b.geometric = info.units == PRT_UNITS_GEOMETRIC;
  b.uv_set = info.uv_set;
  b.texel_width = w, b.texel_height = hh;
  b.rows = info.vertex_count;
  b.order = std::min(info.order, light_order);

  // The file's rows (row 0 at the top) turned into the texture's layers.
  const size_t n_full = size_t(prt_sh_count(info.order)), n = size_t(prt_sh_count(b.order));
  const size_t row = size_t(b.channels) * n_full;
  b.texel_layers = int((n + 3) / 4);
  const size_t layer = size_t(w) * size_t(hh) * 4;
  b.texel_table.assign(size_t(b.channels) * size_t(b.texel_layers) * layer, 0.0f);
  for (int y = 0; y < hh; ++y)
    for (int x = 0; x < w; ++x) {
      const float* texel = &info.data[(size_t(y) * size_t(w) + size_t(x)) * row];
      const size_t at = (size_t(hh - 1 - y) * size_t(w) + size_t(x)) * 4;  // rows bottom to top
      for (int c = 0; c < b.channels; ++c)
        for (size_t k = 0; k < n; ++k)
          b.texel_table[(size_t(c) * size_t(b.texel_layers) + k / 4) * layer + at + k % 4] = texel[size_t(c) * n_full + k];
    }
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

  // The transport per texel: the mesh's UVs of the set it was baked over.
  std::vector<uint8_t> black;  // per triangle: without UVs of the set (texels only)
  if (!in.texels.empty()) {
    load_texels(ctx.get(), in.texels, b.light_order, b);
    const float* uv = b.uv_set == 0 ? data.corner_uv0 : data.corner_uv1;
    const std::string set = std::to_string(b.uv_set);
    if (!uv)
      fail(in.mesh + ": has no UV set " + set + " (OBJ vt, glTF TEXCOORD_" + set + "), which " + in.texels +
           " was baked over (prt.uv_set)");
    b.uv.assign(uv, uv + 2 * b.corners);
    // Triangles of a mesh without the set were occluders only in the bake, with no transport:
    // drawn black, as the empty texels are.
    black.assign(data.corner_triangle_count, 0);
    size_t without = 0;
    for (size_t t = 0; t < data.corner_triangle_count; ++t) {
      bool finite = true;
      for (size_t i = 0; i < 6; ++i) finite = finite && std::isfinite(b.uv[6 * t + i]);
      if (finite) continue;
      ++without, black[t] = 1;
      std::fill(&b.uv[6 * t], &b.uv[6 * t] + 6, 0.0f);
    }
    if (without)
      b.warnings.push_back(in.mesh + ": " + std::to_string(without) + " of " +
                           std::to_string(data.corner_triangle_count) + " triangles have no UV set " + set +
                           ": drawn black (occluders only in the texel bake)");
  } else {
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
  }

  // One vertex per corner.
  b.positions.resize(3 * b.corners);
  b.scale.resize(3 * b.corners);
  if (!b.texels) b.row.resize(b.corners);
  const double inv_pi = 1.0 / M_PI;
  for (size_t i = 0; i < b.corners; ++i) {
    const uint32_t v = data.corners[i];
    for (int a = 0; a < 3; ++a) b.positions[3 * i + a] = data.positions[3 * size_t(v) + a];
    if (!b.texels) b.row[i] = v;
    for (int c = 0; c < 3; ++c) {
      double s = 1;
      if (b.geometric) {
        const double rho = data.has_albedo[v] ? data.albedo[3 * size_t(v) + c] : in.albedo[c];
        s = rho * inv_pi;
      }
      if (!black.empty() && black[i / 3]) s = 0;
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

void texel_colour(const Bake& b, const std::vector<double>& light, double u, double v, double out[3]) {
  const size_t n = size_t(prt_sh_count(b.order));
  const int w = b.texel_width, h = b.texel_height;
  // GL_LINEAR: the four texels around (u W - 1/2, v H - 1/2), clamped to the edge.
  const double sx = u * w - 0.5, sy = v * h - 0.5;
  const double fx = std::floor(sx), fy = std::floor(sy);
  const double ax = sx - fx, ay = sy - fy;
  auto clampi = [](double i, int size) { return size_t(std::min(std::max(i, 0.0), double(size - 1))); };
  const size_t x0 = clampi(fx, w), x1 = clampi(fx + 1, w), y0 = clampi(fy, h), y1 = clampi(fy + 1, h);
  const size_t layer = size_t(w) * size_t(h) * 4;
  auto at = [&](int c, size_t k, size_t x, size_t y) {
    return double(b.texel_table[(size_t(c) * size_t(b.texel_layers) + k / 4) * layer + (y * size_t(w) + x) * 4 + k % 4]);
  };
  for (int c = 0; c < 3; ++c) {
    const int tc = b.channels == 3 ? c : 0;
    double s = 0;
    for (size_t k = 0; k < n; ++k) {
      const double t = (1 - ay) * ((1 - ax) * at(tc, k, x0, y0) + ax * at(tc, k, x1, y0)) +
                       ay * ((1 - ax) * at(tc, k, x0, y1) + ax * at(tc, k, x1, y1));
      s += light[3 * k + c] * t;
    }
    out[c] = s;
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
