#include "bake.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "prt.h"

namespace prt_render {

namespace {

[[noreturn]] void fail(const std::string& msg) { throw std::runtime_error(msg); }

void check(prt_status s, const prt_context* ctx) {
  if (s != PRT_OK) fail(prt_last_error(ctx));
}

std::string read_all(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(path + ": cannot open: " + std::strerror(errno));
  std::ostringstream s;
  s << f.rdbuf();
  if (f.bad()) fail(path + ": read error");
  return s.str();
}

// Whether the file starts with the .prtt magic "PRTT" (else it is read as transport.txt).
bool starts_with_magic(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(path + ": cannot open: " + std::strerror(errno));
  char magic[4] = {0, 0, 0, 0};
  f.read(magic, 4);
  return f.gcount() == 4 && std::memcmp(magic, "PRTT", 4) == 0;
}

int order_of_count(size_t n) {
  for (int l = 0; l <= PRT_MAX_ORDER; ++l)
    if (size_t(l + 1) * size_t(l + 1) == n) return l;
  return -1;
}

// transport.txt: line 1 the vertex count, then one line per corner of (L+1)^2 numbers.
// Returns the rows (one per corner line) and sets *order.
std::vector<float> parse_transport_txt(const std::string& path, const std::string& text,
                                       size_t* lines_out, int* order) {
  std::vector<float> values;
  size_t pos = 0, line_no = 0, count = 0, lines = 0;
  bool header = false;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    ++line_no;
    const char* p = text.data() + pos;
    const char* e = text.data() + end;
    pos = end + 1;
    size_t tokens = 0;
    while (true) {
      while (p < e && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
      if (p == e) break;
      const char* t = p;
      while (p < e && !(*p == ' ' || *p == '\t' || *p == '\r')) ++p;
      if (*t == '+') ++t;
      if (!header) {
        unsigned long long v = 0;
        auto r = std::from_chars(t, p, v);
        if (r.ec != std::errc() || r.ptr != p || tokens > 0)
          fail(path + " line 1: expected the vertex count, got \"" + std::string(t, e) + "\"");
        ++tokens;
        continue;
      }
      double v = 0;
      auto r = std::from_chars(t, p, v);
      if (r.ec != std::errc() || r.ptr != p || !std::isfinite(v) || std::fabs(v) > 3.4e38)
        fail(path + " line " + std::to_string(line_no) + ": \"" + std::string(t, p) +
             "\" is not a finite number");
      values.push_back(float(v));
      ++tokens;
    }
    if (tokens == 0) {
      // Blank lines are allowed only at the end of the file.
      bool rest_blank = text.find_first_not_of(" \t\r\n", pos > text.size() ? text.size() : pos) == std::string::npos;
      if (rest_blank) break;
      fail(path + " line " + std::to_string(line_no) + ": empty line");
    }
    if (!header) {
      header = true;
      continue;
    }
    if (lines == 0) {
      count = tokens;
      if (order_of_count(count) < 0)
        fail(path + " line " + std::to_string(line_no) + ": " + std::to_string(count) +
             " coefficients is not (L+1)^2 for an order L <= " + std::to_string(PRT_MAX_ORDER));
    } else if (tokens != count) {
      fail(path + " line " + std::to_string(line_no) + ": " + std::to_string(tokens) +
           " coefficients, but line 2 has " + std::to_string(count));
    }
    ++lines;
  }
  if (!header) fail(path + ": empty file");
  if (lines == 0) fail(path + ": no corner lines after the vertex count");
  *lines_out = lines;
  *order = order_of_count(count);
  return values;
}

}  // namespace

Bake load_bake(const BakeInputs& in) {
  Bake b;

  // The light (no context needed).
  int light_order = -1;
  check(prt_light_read(nullptr, in.light.c_str(), nullptr, 0, &light_order), nullptr);
  b.light.resize(3 * size_t(prt_sh_count(light_order)));
  check(prt_light_read(nullptr, in.light.c_str(), b.light.data(), b.light.size(), &light_order), nullptr);
  b.light_order = light_order;

  // The mesh, loaded the way the bake loaded it (same vertices, same corner order).
  prt_context_desc cd = {sizeof cd};
  cd.device = in.device.empty() ? nullptr : in.device.c_str();
  cd.threads = 1;
  prt_context* raw_ctx = nullptr;
  check(prt_context_create(&cd, &raw_ctx), nullptr);
  std::unique_ptr<prt_context, decltype(&prt_context_destroy)> ctx(raw_ctx, prt_context_destroy);
  prt_scene* raw_scene = nullptr;
  check(prt_scene_create(ctx.get(), &raw_scene), ctx.get());
  std::unique_ptr<prt_scene, decltype(&prt_scene_destroy)> scene(raw_scene, prt_scene_destroy);
  check(prt_scene_load_mesh(scene.get(), in.mesh.c_str(), nullptr), ctx.get());
  prt_scene_data data = {sizeof data};
  check(prt_scene_get_data(scene.get(), &data), ctx.get());
  if (data.corner_triangle_count == 0) fail(in.mesh + ": no triangles");
  b.corners = 3 * data.corner_triangle_count;

  // The transport.
  std::vector<float> table;  // rows x channels x count(transport_order)
  bool per_corner = false;
  if (starts_with_magic(in.transport)) {
    prt_transport* raw_t = nullptr;
    check(prt_transport_read(ctx.get(), in.transport.c_str(), &raw_t), ctx.get());
    std::unique_ptr<prt_transport, decltype(&prt_transport_destroy)> t(raw_t, prt_transport_destroy);
    prt_transport_info info = {sizeof info};
    check(prt_transport_get(t.get(), &info), ctx.get());
    if (info.vertex_count != data.vertex_count)
      fail(in.transport + ": " + std::to_string(info.vertex_count) + " vertices, but " + in.mesh +
           " has " + std::to_string(data.vertex_count) + " (was it baked from this mesh?)");
    b.transport_order = info.order;
    b.channels = info.channels;
    b.geometric = info.units == PRT_UNITS_GEOMETRIC;
    b.rows = info.vertex_count;
    table.assign(info.data, info.data + info.vertex_count * size_t(info.channels) * prt_sh_count(info.order));
  } else {
    size_t lines = 0;
    int order = 0;
    table = parse_transport_txt(in.transport, read_all(in.transport), &lines, &order);
    if (lines != b.corners)
      fail(in.transport + ": " + std::to_string(lines) + " corner lines, but " + in.mesh + " has " +
           std::to_string(data.corner_triangle_count) + " triangles (" + std::to_string(b.corners) +
           " corners; was it baked from this mesh?)");
    b.transport_order = order;
    b.channels = 1;
    b.geometric = true;  // the homework's transport.txt holds T pi / rho
    b.rows = lines;
    per_corner = true;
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
    b.row[i] = per_corner ? uint32_t(i) : v;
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
  check(prt_rotation_axis_angle(0, 1, 0, degrees, r), nullptr);
  std::vector<double> out(rgb.size());
  check(prt_sh_rotate(order, 3, r, rgb.data(), out.data()), nullptr);
  return out;
}

void light_radiance(const std::vector<double>& rgb, int order, Vec3 d, double out[3]) {
  std::vector<double> y(size_t(prt_sh_count(order)));
  check(prt_sh_eval(order, d.x, d.y, d.z, y.data()), nullptr);
  for (int c = 0; c < 3; ++c) {
    double s = 0;
    for (size_t k = 0; k < y.size(); ++k) s += rgb[3 * k + c] * y[k];
    out[c] = s;
  }
}

}  // namespace prt_render
