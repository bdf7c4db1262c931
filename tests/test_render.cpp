// The renderers (examples/render/): prt-render drawn headless through OSMesa, checked against a
// CPU evaluation of sum_k L_k T_k at chosen pixels, and prt-view's options (and, where xvfb-run
// is installed, one frame of its window).
//
// Reference: for a pixel, the ray through its centre is traced on the CPU against the mesh's
// triangles; the colour is the barycentric interpolation (in world space, which is what the
// rasteriser's perspective-correct interpolation gives) of the corners' colours
// scale * sum_k L_k T_k, computed in double, then encoded by the exact sRGB curve and rounded to
// 8 bits. Pixels whose ray passes within a margin of any triangle's edge are skipped, so coverage
// is never ambiguous. Tolerance: 1 code per channel (the float shading can move a value across
// an 8-bit rounding boundary; its relative error, about 1e-6, is far below one code otherwise),
// and the mean absolute difference over the checked pixels must stay under 0.1 code.
#include <sys/stat.h>
#include <unistd.h>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIntAttribute.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <stb_image.h>

#include "prt_homework.h"
#include "support.hpp"

// The GIF encoder, sRGB helpers and the error map's false colours and legend are unit-tested
// directly, through the renderers' image library (prt_render_image, examples/render/CMakeLists.txt).
#include "false_colour.hpp"
#include "image_io.hpp"
#if PRT_TEST_RENDER_COMMON
// And the texel bake's CPU reference (texel_colour) through the renderers' loading code, where
// they are built (prt_render_common, examples/render/CMakeLists.txt).
#include "bake.hpp"
#endif

using namespace prt_test;
namespace fs = std::filesystem;

namespace {

// --- running the programs --------------------------------------------------------------------

std::string bin_dir() { return fs::path(PRT_CLI).parent_path().string(); }
std::string render_exe() { return bin_dir() + "/prt-render"; }
std::string view_exe() { return bin_dir() + "/prt-view"; }

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') q += "'\\''";
    else q += c;
  }
  return q + "'";
}

// Runs `exe args...`, after an optional shell prefix (e.g. "env -u DISPLAY").
RunResult run_program(const std::string& exe, const std::vector<std::string>& args,
                      const std::string& prefix = "") {
  TempDir tmp("render-run");
  std::string cmd = prefix.empty() ? "" : prefix + " ";
  cmd += quote(exe);
  for (const auto& a : args) cmd += " " + quote(a);
  cmd += " >" + quote(tmp.file("out")) + " 2>" + quote(tmp.file("err")) + " </dev/null";
  const int rc = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  r.out = read_file(tmp.file("out"));
  r.err = read_file(tmp.file("err"));
  return r;
}

RunResult render(const std::vector<std::string>& args) {
  REQUIRE(file_exists(render_exe()));  // built by examples/render (libosmesa6-dev)
  return run_program(render_exe(), args);
}

bool one_error_line(const RunResult& r, const std::string& program) {
  const std::string& e = r.err;
  return e.rfind(program + ": error: ", 0) == 0 && !e.empty() && e.back() == '\n' &&
         e.find('\n') == e.size() - 1;
}

struct Image {
  int w = 0, h = 0;
  std::vector<unsigned char> rgb;
  const unsigned char* at(int x, int y) const { return &rgb[3 * (size_t(y) * w + x)]; }
};

Image read_png(const std::string& path) {
  Image im;
  int n = 0;
  unsigned char* p = stbi_load(path.c_str(), &im.w, &im.h, &n, 3);
  INFO(path);
  REQUIRE(p != nullptr);
  im.rgb.assign(p, p + size_t(im.w) * im.h * 3);
  stbi_image_free(p);
  return im;
}

std::vector<std::string> dir_entries(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// --- the reference -----------------------------------------------------------------------------

struct V3 {
  double x, y, z;
};
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator*(V3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double dot3(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross3(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
V3 unit(V3 a) { return a * (1 / std::sqrt(dot3(a, a))); }

double srgb_ref(double v) {
  v = std::min(std::max(v, 0.0), 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
}
int code_ref(double v) { return int(std::lround(255 * srgb_ref(v))); }

struct View {
  V3 eye, target, up;
  double fov_y_deg;
  int w, h;
  std::vector<std::string> args() const {
    auto v3 = [](V3 a) {
      std::ostringstream s;
      s.precision(17);
      s << a.x << "," << a.y << "," << a.z;
      return s.str();
    };
    std::ostringstream f;
    f.precision(17);
    f << fov_y_deg;
    return {"--eye", v3(eye), "--target", v3(target), "--up", v3(up), "--fov", f.str(),
            "--width", std::to_string(w), "--height", std::to_string(h)};
  }
  // The ray through the centre of pixel (px, py), row 0 at the top.
  V3 ray(int px, int py) const {
    const V3 f = unit(target - eye);
    const V3 r = unit(cross3(f, up));
    const V3 u = cross3(r, f);
    const double ty = std::tan(fov_y_deg * M_PI / 360), tx = ty * w / h;
    const double nx = 2.0 * (px + 0.5) / w - 1, ny = 1 - 2.0 * (py + 0.5) / h;
    return f + r * (nx * tx) + u * (ny * ty);
  }
};

// The mesh as prt loaded it, with a colour per corner.
struct RefMesh {
  std::vector<V3> corner_pos;                 // 3 per triangle
  std::vector<std::array<double, 3>> colour;  // per corner
};

enum class Hit { none, clear, ambiguous };

// Traces the ray; on a clear hit gives the interpolated colour.
Hit trace(const RefMesh& m, V3 o, V3 d, double margin, double out[3]) {
  double best = INFINITY;
  int best_tri = -1;
  double bary[3] = {0, 0, 0};
  bool ambiguous = false;
  for (size_t t = 0; 3 * t < m.corner_pos.size(); ++t) {
    const V3 a = m.corner_pos[3 * t], b = m.corner_pos[3 * t + 1], c = m.corner_pos[3 * t + 2];
    const V3 e1 = b - a, e2 = c - a, p = cross3(d, e2);
    const double det = dot3(e1, p);
    if (std::fabs(det) < 1e-14) continue;
    const V3 s = o - a;
    const double u = dot3(s, p) / det;
    const V3 q = cross3(s, e1);
    const double v = dot3(d, q) / det;
    const double dist = dot3(e2, q) / det;
    const double w0 = 1 - u - v;
    const double lo = std::min(w0, std::min(u, v));
    if (dist <= 0) continue;
    if (lo > -margin && lo < margin) ambiguous = true;  // near an edge of this triangle
    if (lo >= margin && dist < best) {
      best = dist;
      best_tri = int(t);
      bary[0] = w0, bary[1] = u, bary[2] = v;
    }
  }
  if (ambiguous) return Hit::ambiguous;
  if (best_tri < 0) return Hit::none;
  for (int ch = 0; ch < 3; ++ch) {
    out[ch] = 0;
    for (int i = 0; i < 3; ++i) out[ch] += bary[i] * m.colour[3 * size_t(best_tri) + i][size_t(ch)];
  }
  return Hit::clear;
}

struct Compared {
  int pixels = 0;
  int max_diff = 0;
  double sum_diff = 0;
  double mean() const { return pixels ? sum_diff / (3.0 * pixels) : 0; }
};

// Compares an image with the reference at every pixel whose ray clearly hits the mesh (and,
// with `background`, at every pixel that clearly misses it against the background function).
template <class Bg>
Compared compare(const Image& im, const View& view, const RefMesh& mesh, double margin, bool check_misses, Bg bg) {
  Compared c;
  for (int y = 0; y < im.h; ++y)
    for (int x = 0; x < im.w; ++x) {
      double col[3];
      const V3 d = view.ray(x, y);
      const Hit hit = trace(mesh, view.eye, d, margin, col);
      if (hit == Hit::ambiguous) continue;
      if (hit == Hit::none) {
        if (!check_misses) continue;
        bg(unit(d), col);
      }
      for (int ch = 0; ch < 3; ++ch) {
        const int diff = std::abs(int(im.at(x, y)[ch]) - code_ref(col[ch]));
        c.max_diff = std::max(c.max_diff, diff);
        c.sum_diff += diff;
      }
      ++c.pixels;
    }
  return c;
}

Compared compare(const Image& im, const View& view, const RefMesh& mesh, double margin) {
  return compare(im, view, mesh, margin, true, [](V3, double* c) { c[0] = c[1] = c[2] = 0; });
}

// --- the test scene -----------------------------------------------------------------------------

// A 2x2 quad at z = 0 and a slanted triangle in front of it, partly occluding it.
const char* kSceneObj =
    "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
    "v -0.6 -0.5 0.6\nv 0.5 -0.3 0.3\nv -0.1 0.6 0.9\n"
    "f 1 2 3\nf 1 3 4\nf 5 6 7\n";

struct SceneFiles {
  TempDir dir{"render"};
  std::string mesh = dir.file("scene.obj");
  size_t vertex_count = 0;
  std::vector<uint32_t> corners;
  std::vector<V3> positions;  // per scene vertex
};

// Loads the scene through the C API to learn its vertex numbering and corner order.
void load_scene(SceneFiles& s) {
  write_file(s.mesh, kSceneObj);
  Context ctx;
  prt_scene* scene = nullptr;
  REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
  REQUIRE(prt_scene_load_mesh(scene, s.mesh.c_str(), nullptr) == PRT_OK);
  prt_scene_data d = {sizeof d};
  REQUIRE(prt_scene_get_data(scene, &d) == PRT_OK);
  s.vertex_count = d.vertex_count;
  s.corners.assign(d.corners, d.corners + 3 * d.corner_triangle_count);
  for (size_t v = 0; v < d.vertex_count; ++v)
    s.positions.push_back({d.positions[3 * v], d.positions[3 * v + 1], d.positions[3 * v + 2]});
  prt_scene_destroy(scene);
  REQUIRE(s.corners.size() == 9);
  REQUIRE(s.vertex_count == 7);
}

// Light coefficients rgb[3k + c] of `order`: a strong constant term, small others.
std::vector<double> make_light(int order, double scale = 1) {
  const int n = prt_sh_count(order);
  std::vector<double> rgb(3 * size_t(n));
  for (int k = 0; k < n; ++k)
    for (int c = 0; c < 3; ++c)
      rgb[3 * size_t(k) + c] = k == 0 ? scale * (2.4 - 0.4 * c) : scale * 0.35 * std::cos(0.9 * k + 1.3 * c) / (1 + 0.15 * k);
  return rgb;
}

// Transport of scene vertex v, channel c, coefficient k: varies over vertices, so the
// interpolation across each triangle matters.
float make_transport(size_t v, int c, int k) {
  if (k == 0) return float(0.9 + 0.25 * std::sin(1.1 * double(v) + 0.5 * c));
  return float(0.4 * std::sin(1.7 * double(v + 1) * (k + 1) + 0.3 * c) / (1 + 0.2 * k));
}

void write_light(const std::string& path, const std::vector<double>& rgb) {
  std::ostringstream s;
  s.precision(17);
  for (size_t k = 0; 3 * k < rgb.size(); ++k) s << rgb[3 * k] << " " << rgb[3 * k + 1] << " " << rgb[3 * k + 2] << "\n";
  write_file(path, s.str());
}

// The homework's transport.txt: vertex count, then one line per corner.
void write_transport_txt(const SceneFiles& s, int order, const std::string& path, size_t drop_lines = 0) {
  std::ostringstream o;
  o.precision(9);
  o << s.vertex_count << "\n";
  for (size_t i = 0; i + drop_lines < s.corners.size(); ++i) {
    for (int k = 0; k < prt_sh_count(order); ++k) o << make_transport(s.corners[i], 0, k) << " ";
    o << "\n";
  }
  write_file(path, o.str());
}

// prt's binary transport file (docs/formats.md), written by hand.
void write_prtt(const SceneFiles& s, int order, int channels, int units, const std::string& path,
                size_t vertex_count_override = 0) {
  const size_t vc = vertex_count_override ? vertex_count_override : s.vertex_count;
  std::string b("PRTT", 4);
  auto u32 = [&](uint32_t v) { b.append(reinterpret_cast<const char*>(&v), 4); };
  auto u64 = [&](uint64_t v) { b.append(reinterpret_cast<const char*>(&v), 8); };
  u32(1);
  u32(uint32_t(order));
  u32(uint32_t(channels));
  u64(vc);
  u32(uint32_t(units));
  u32(0);
  for (size_t v = 0; v < vc; ++v)
    for (int c = 0; c < channels; ++c)
      for (int k = 0; k < prt_sh_count(order); ++k) {
        const float f = make_transport(v, c, k);
        b.append(reinterpret_cast<const char*>(&f), 4);
      }
  write_file(path, b);
}

// A version 2 .prtt with an error map (docs/formats.md): the transport of write_prtt, and the
// standard error se(v) for every channel and coefficient of vertex v.
template <class Se>
void write_prtt_error_map(const SceneFiles& s, int order, const std::string& path, Se se) {
  std::string b("PRTT", 4);
  auto u32 = [&](uint32_t v) { b.append(reinterpret_cast<const char*>(&v), 4); };
  auto f32 = [&](float f) { b.append(reinterpret_cast<const char*>(&f), 4); };
  u32(2);
  u32(uint32_t(order));
  u32(1);
  const uint64_t vc = s.vertex_count;
  b.append(reinterpret_cast<const char*>(&vc), 8);
  u32(0);  // radiance
  u32(PRT_TRANSPORT_SHADOWED);
  f32(1), f32(1), f32(1);
  u32(1);  // flags: an error map follows the data
  for (size_t v = 0; v < vc; ++v)
    for (int k = 0; k < prt_sh_count(order); ++k) f32(make_transport(v, 0, k));
  for (size_t v = 0; v < vc; ++v)
    for (int k = 0; k < prt_sh_count(order); ++k) f32(float(se(v)));
  write_file(path, b);
}

// The reference colours: scale * sum over the common bands of L_k T_k.
RefMesh reference(const SceneFiles& s, const std::vector<double>& light, int light_order, int transport_order,
                  int channels, double scale) {
  RefMesh m;
  const int n = prt_sh_count(std::min(light_order, transport_order));
  for (uint32_t v : s.corners) {
    m.corner_pos.push_back(s.positions[v]);
    std::array<double, 3> col{};
    for (int c = 0; c < 3; ++c) {
      double sum = 0;
      for (int k = 0; k < n; ++k) sum += light[3 * size_t(k) + c] * make_transport(v, channels == 3 ? c : 0, k);
      col[size_t(c)] = scale * sum;
    }
    m.colour.push_back(col);
  }
  return m;
}

const View kView{{0.25, 0.15, 3.2}, {0, 0, 0.2}, {0, 1, 0}, 40, 96, 72};
const double kMargin = 0.04;  // in barycentric units: several pixels on this scene

void check_colour_range(const RefMesh& m) {
  // The corner colours differ and stay inside (0, 1), so the sRGB curve and the interpolation are
  // both exercised and nothing clamps.
  double lo = 1e9, hi = -1e9;
  for (const auto& c : m.colour)
    for (double v : c) lo = std::min(lo, v), hi = std::max(hi, v);
  INFO("corner colours in [" << lo << ", " << hi << "]");
  REQUIRE(lo > 0.02);
  REQUIRE(hi < 0.98);
  REQUIRE(hi - lo > 0.2);
}

std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

}  // namespace

TEST_CASE("prt-render: order-2 transport.txt (mat3 attributes) matches the CPU sum at every clear pixel", "[render]") {
  SceneFiles s;
  load_scene(s);
  const std::vector<double> light = make_light(2);
  write_light(s.dir.file("light.txt"), light);
  write_transport_txt(s, 2, s.dir.file("transport.txt"));
  // transport.txt is geometric: colour = rho/pi sum L T, rho = 1 (conventions section 4).
  const RefMesh ref = reference(s, light, 2, 2, 1, 1 / M_PI);
  check_colour_range(ref);

  for (const char* msaa : {"1", "4"}) {
    const std::string out = s.dir.file(std::string("out") + msaa + ".png");
    RunResult r = render(concat({"--mesh", s.mesh, "--light", s.dir.file("light.txt"), "--transport",
                                 s.dir.file("transport.txt"), "--msaa", msaa, "-o", out},
                                kView.args()));
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    REQUIRE(r.err.empty());
    const Image im = read_png(out);
    REQUIRE(im.w == kView.w);
    REQUIRE(im.h == kView.h);
    const Compared c = compare(im, kView, ref, kMargin);
    INFO("msaa " << msaa << ": " << c.pixels << " pixels, max diff " << c.max_diff << ", mean " << c.mean());
    CHECK(c.pixels > kView.w * kView.h / 2);
    CHECK(c.max_diff <= 1);
    CHECK(c.mean() < 0.1);
  }

  // --exposure EV scales the radiance by 2^EV before the sRGB curve.
  const std::string out = s.dir.file("exposure.png");
  RunResult r = render(concat({"--mesh", s.mesh, "--light", s.dir.file("light.txt"), "--transport",
                               s.dir.file("transport.txt"), "--exposure", "-1.5", "-o", out},
                              kView.args()));
  REQUIRE(r.exit_code == 0);
  const Compared c = compare(read_png(out), kView, reference(s, light, 2, 2, 1, std::pow(2.0, -1.5) / M_PI), kMargin);
  INFO("exposure -1.5: " << c.pixels << " pixels, max diff " << c.max_diff << ", mean " << c.mean());
  CHECK(c.max_diff <= 1);
  CHECK(c.mean() < 0.1);
}

TEST_CASE("prt-render: order 2 drawn through buffer textures equals the mat3 path", "[render]") {
  SceneFiles s;
  load_scene(s);
  write_light(s.dir.file("light.txt"), make_light(2));
  write_prtt(s, 2, 3, 0, s.dir.file("t.prtt"));  // three channels: three mat3 attributes
  const std::vector<std::string> base = concat(
      {"--mesh", s.mesh, "--light", s.dir.file("light.txt"), "--transport", s.dir.file("t.prtt")}, kView.args());
  REQUIRE(render(concat(base, {"-o", s.dir.file("mat3.png")})).exit_code == 0);
  REQUIRE(render(concat(base, {"--buffer", "-o", s.dir.file("buffer.png")})).exit_code == 0);
  const Image a = read_png(s.dir.file("mat3.png")), b = read_png(s.dir.file("buffer.png"));
  int max_diff = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) max_diff = std::max(max_diff, std::abs(int(a.rgb[i]) - int(b.rgb[i])));
  CHECK(max_diff <= 1);
  const Compared c = compare(a, kView, reference(s, make_light(2), 2, 2, 3, 1), kMargin);
  INFO(c.pixels << " pixels, max diff " << c.max_diff << ", mean " << c.mean());
  CHECK(c.max_diff <= 1);
  CHECK(c.mean() < 0.1);
}

TEST_CASE("prt-render: order-4 three-channel .prtt under an order-6 light, with the SH background", "[render]") {
  // The transport keeps bands 0..4, so the shading sums over those 25 coefficients; the
  // background evaluates all 49 of the light, sum L_k Y_k(view ray), checked with prt_sh_eval.
  SceneFiles s;
  load_scene(s);
  const std::vector<double> light = make_light(6, 0.3);
  write_light(s.dir.file("light.txt"), light);
  write_prtt(s, 4, 3, 0, s.dir.file("t.prtt"));  // radiance units: colour = sum L T
  const RefMesh ref = reference(s, light, 6, 4, 3, 1);
  check_colour_range(ref);
  const std::string out = s.dir.file("out.png");
  RunResult r = render(concat({"--mesh", s.mesh, "--light", s.dir.file("light.txt"), "--transport",
                               s.dir.file("t.prtt"), "--background", "-o", out},
                              kView.args()));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  auto bg = [&](V3 d, double* col) {
    std::vector<double> y(49);
    REQUIRE(prt_sh_eval(6, d.x, d.y, d.z, y.data()) == PRT_OK);
    for (int c = 0; c < 3; ++c) {
      col[c] = 0;
      for (int k = 0; k < 49; ++k) col[c] += light[3 * size_t(k) + c] * y[size_t(k)];
    }
  };
  const Image im = read_png(out);
  const Compared c = compare(im, kView, ref, kMargin, true, bg);
  INFO(c.pixels << " pixels, max diff " << c.max_diff << ", mean " << c.mean());
  CHECK(c.pixels > kView.w * kView.h / 2);
  CHECK(c.max_diff <= 1);
  CHECK(c.mean() < 0.1);
  // The corners of the image see the background, not black.
  CHECK(int(im.at(0, 0)[0]) > 20);
}

TEST_CASE("prt-render: --rotate turns the light about +y as prt_sh_rotate does", "[render]") {
  SceneFiles s;
  load_scene(s);
  const std::vector<double> light = make_light(3);
  write_light(s.dir.file("light.txt"), light);
  write_prtt(s, 3, 1, 1, s.dir.file("t.prtt"));  // geometric units, one channel
  double rot[9];
  REQUIRE(prt_rotation_axis_angle(0, 1, 0, 70, rot) == PRT_OK);
  std::vector<double> turned(light.size());
  REQUIRE(prt_sh_rotate(3, 3, rot, light.data(), turned.data()) == PRT_OK);
  const RefMesh ref = reference(s, turned, 3, 3, 1, 1 / M_PI);
  const RefMesh unturned = reference(s, light, 3, 3, 1, 1 / M_PI);
  check_colour_range(ref);
  const std::string out = s.dir.file("out.png");
  RunResult r = render(concat({"--mesh", s.mesh, "--light", s.dir.file("light.txt"), "--transport",
                               s.dir.file("t.prtt"), "--rotate", "70", "-o", out},
                              kView.args()));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const Image im = read_png(out);
  const Compared c = compare(im, kView, ref, kMargin);
  INFO(c.pixels << " pixels, max diff " << c.max_diff << ", mean " << c.mean());
  CHECK(c.max_diff <= 1);
  CHECK(c.mean() < 0.1);
  // And the rotation is visible: the unrotated reference is off by several codes.
  CHECK(compare(im, kView, unturned, kMargin).max_diff >= 4);

  // The same turn as `prt rotate --axis 0,1,0 --angle 70` (9-digit light.txt: within 1 code).
  RunResult rot_cli = run_cli({"rotate", s.dir.file("light.txt"), "--axis", "0,1,0", "--angle", "70", "-o",
                               s.dir.file("turned.txt")});
  INFO(rot_cli.err);
  REQUIRE(rot_cli.exit_code == 0);
  const std::string out2 = s.dir.file("out2.png");
  REQUIRE(render(concat({"--mesh", s.mesh, "--light", s.dir.file("turned.txt"), "--transport", s.dir.file("t.prtt"),
                         "-o", out2},
                        kView.args()))
              .exit_code == 0);
  const Image im2 = read_png(out2);
  int max_diff = 0;
  for (size_t i = 0; i < im.rgb.size(); ++i) max_diff = std::max(max_diff, std::abs(int(im.rgb[i]) - int(im2.rgb[i])));
  CHECK(max_diff <= 1);
}

TEST_CASE("prt-render: an animation writes N frames turning 360 degrees, and a GIF of them", "[render]") {
  SceneFiles s;
  load_scene(s);
  write_light(s.dir.file("light.txt"), make_light(2));
  write_prtt(s, 2, 1, 0, s.dir.file("t.prtt"));
  const std::vector<std::string> base = concat(
      {"--mesh", s.mesh, "--light", s.dir.file("light.txt"), "--transport", s.dir.file("t.prtt")}, kView.args());
  RunResult r = render(concat(base, {"--frames", "4", "-o", s.dir.file("anim.png"), "--gif", s.dir.file("anim.gif")}));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  REQUIRE(render(concat(base, {"--rotate", "90", "-o", s.dir.file("r90.png")})).exit_code == 0);
  for (int i = 0; i < 4; ++i) CHECK(file_exists(s.dir.file("anim-00" + std::to_string(i) + ".png")));
  CHECK_FALSE(file_exists(s.dir.file("anim-004.png")));
  CHECK_FALSE(file_exists(s.dir.file("anim.png")));
  // Frame 1 is the environment turned by 360/4 degrees: the same bytes as --rotate 90.
  CHECK(read_file(s.dir.file("anim-001.png")) == read_file(s.dir.file("r90.png")));
  CHECK(read_file(s.dir.file("anim-000.png")) != read_file(s.dir.file("anim-001.png")));

  const std::string gif = read_file(s.dir.file("anim.gif"));
  int* delays = nullptr;
  int w = 0, h = 0, z = 0, comp = 0;
  unsigned char* frames = stbi_load_gif_from_memory(reinterpret_cast<const unsigned char*>(gif.data()), int(gif.size()),
                                                    &delays, &w, &h, &z, &comp, 3);
  REQUIRE(frames != nullptr);
  CHECK(w == kView.w);
  CHECK(h == kView.h);
  CHECK(z == 4);
  // A 256-colour palette with ordered dithering: within 12 codes of the PNG, 3 on average.
  for (int f = 0; f < std::min(z, 4); ++f) {
    const Image png = read_png(s.dir.file("anim-00" + std::to_string(f) + ".png"));
    int max_diff = 0;
    double sum = 0;
    for (size_t i = 0; i < png.rgb.size(); ++i) {
      const int d = std::abs(int(frames[size_t(f) * png.rgb.size() + i]) - int(png.rgb[i]));
      max_diff = std::max(max_diff, d);
      sum += d;
    }
    INFO("frame " << f << ": max diff " << max_diff << ", mean " << sum / double(png.rgb.size()));
    CHECK(max_diff <= 12);
    CHECK(sum / double(png.rgb.size()) < 3);
  }
  stbi_image_free(frames);
  std::free(delays);
}

TEST_CASE("prt-render: the same bake through transport.txt, a geometric .prtt and a radiance .prtt", "[render]") {
  TempDir dir("render-bake");
  const std::string mesh = data_path("meshes/bunny_5k.obj");
  Context ctx;
  prt_scene* scene = nullptr;
  REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
  REQUIRE(prt_scene_load_mesh(scene, mesh.c_str(), nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(scene) == PRT_OK);
  prt_bake_desc bd = {sizeof bd};
  bd.order = 2;
  bd.type = PRT_TRANSPORT_SHADOWED;
  bd.samples = 64;
  bd.units = PRT_UNITS_GEOMETRIC;
  prt_transport* geo = nullptr;
  REQUIRE(prt_bake(scene, &bd, &geo) == PRT_OK);
  prt_transport* rad = nullptr;
  REQUIRE(prt_transport_apply_albedo(geo, scene, nullptr, &rad) == PRT_OK);
  REQUIRE(prt_transport_write_homework(ctx, geo, scene, dir.file("transport.txt").c_str()) == PRT_OK);
  REQUIRE(prt_transport_write(ctx, geo, dir.file("geometric.prtt").c_str()) == PRT_OK);
  REQUIRE(prt_transport_write(ctx, rad, dir.file("radiance.prtt").c_str()) == PRT_OK);
  prt_transport_destroy(rad);
  prt_transport_destroy(geo);
  prt_scene_destroy(scene);
  write_light(dir.file("light.txt"), make_light(2, 1.2));

  std::vector<Image> images;
  for (const char* t : {"transport.txt", "geometric.prtt", "radiance.prtt"}) {
    const std::string out = dir.file(std::string(t) + ".png");
    RunResult r = render({"--mesh", mesh, "--light", dir.file("light.txt"), "--transport", dir.file(t), "--width", "160",
                          "--height", "120", "-o", out});
    INFO(t << ": " << r.err);
    REQUIRE(r.exit_code == 0);
    images.push_back(read_png(out));
  }
  int lit = 0, edge_lit = 0;
  const Image& a = images[0];
  for (int y = 0; y < a.h; ++y)
    for (int x = 0; x < a.w; ++x) {
      const bool on = a.at(x, y)[0] > 0;
      lit += on;
      if (x == 0 || y == 0 || x == a.w - 1 || y == a.h - 1) edge_lit += on;
    }
  // The default camera frames the mesh: it covers a good part of the image and misses the border.
  CHECK(lit > a.w * a.h / 10);
  CHECK(edge_lit == 0);
  for (size_t j = 1; j < images.size(); ++j) {
    int max_diff = 0;
    for (size_t i = 0; i < a.rgb.size(); ++i)
      max_diff = std::max(max_diff, std::abs(int(a.rgb[i]) - int(images[j].rgb[i])));
    INFO("image " << j << " against transport.txt");
    CHECK(max_diff <= 1);
  }
}

TEST_CASE("prt-render: --homework-camera is the prt.xml camera", "[render]") {
  SceneFiles s;
  load_scene(s);
  write_light(s.dir.file("light.txt"), make_light(2));
  write_transport_txt(s, 2, s.dir.file("transport.txt"));
  const std::vector<std::string> base = {"--mesh", s.mesh, "--light", s.dir.file("light.txt"), "--transport",
                                         s.dir.file("transport.txt")};
  REQUIRE(render(concat(base, {"--homework-camera", "-o", s.dir.file("hw.png")})).exit_code == 0);
  REQUIRE(render(concat(base, {"--eye", "0,8,22", "--target", "0,1,1", "--up", "0,1,0", "--fov", "20", "--fov-axis",
                               "x", "--width", "768", "--height", "768", "-o", s.dir.file("explicit.png")}))
              .exit_code == 0);
  const Image im = read_png(s.dir.file("hw.png"));
  CHECK(im.w == 768);
  CHECK(im.h == 768);
  CHECK(read_file(s.dir.file("hw.png")) == read_file(s.dir.file("explicit.png")));
}

TEST_CASE("prt-render: bad inputs exit 1 with one line and write nothing", "[render]") {
  SceneFiles s;
  load_scene(s);
  write_light(s.dir.file("light.txt"), make_light(2));
  write_transport_txt(s, 2, s.dir.file("transport.txt"));
  write_transport_txt(s, 2, s.dir.file("short.txt"), 1);  // one corner line missing
  write_prtt(s, 2, 1, 0, s.dir.file("wrong_vertices.prtt"), 6);
  write_file(s.dir.file("bad_light.txt"), "1 2 3\n4 5\n");
  write_file(s.dir.file("bad_transport.txt"), "7\n1 2 3 4 5 6 7 8 x\n");
  const std::string L = s.dir.file("light.txt"), T = s.dir.file("transport.txt");
  struct Case {
    std::vector<std::string> args;
    std::string expect;  // part of the message
  };
  const std::vector<Case> cases = {
      {{"--mesh", s.dir.file("missing.obj"), "--light", L, "--transport", T}, "missing.obj"},
      {{"--mesh", s.mesh, "--light", s.dir.file("missing.txt"), "--transport", T}, "missing.txt"},
      {{"--mesh", s.mesh, "--light", L, "--transport", s.dir.file("missing.prtt")}, "missing.prtt"},
      {{"--mesh", s.mesh, "--light", L, "--transport", s.dir.file("short.txt")}, "8 corner lines"},
      {{"--mesh", s.mesh, "--light", L, "--transport", s.dir.file("wrong_vertices.prtt")}, "6 vertices"},
      {{"--mesh", s.mesh, "--light", s.dir.file("bad_light.txt"), "--transport", T}, "bad_light.txt"},
      {{"--mesh", s.mesh, "--light", L, "--transport", s.dir.file("bad_transport.txt")}, "bad_transport.txt line 2"},
      {{"--mesh", s.mesh, "--light", L, "--transport", T, "--eye", "1,2"}, "--eye"},
      {{"--mesh", s.mesh, "--light", L, "--transport", T, "--eye", "0,0,0", "--target", "0,0,0"}, "same point"},
      {{"--mesh", s.mesh, "--light", L, "--transport", T, "--width", "0"}, "--width"},
      {{"--mesh", s.mesh, "--light", L, "--transport", T, "--no-such-option"}, "no-such-option"},
  };
  const std::vector<std::string> before = dir_entries(s.dir.path);
  for (const Case& c : cases) {
    RunResult r = render(concat(c.args, {"-o", s.dir.file("out.png"), "--gif", s.dir.file("out.gif")}));
    INFO(r.err);
    CHECK(r.exit_code == 1);
    CHECK(one_error_line(r, "prt-render"));
    CHECK(r.err.find(c.expect) != std::string::npos);
    CHECK(dir_entries(s.dir.path) == before);  // no output, no temporary left behind
  }
  // Nothing to write.
  RunResult r = render({"--mesh", s.mesh, "--light", L, "--transport", T});
  CHECK(r.exit_code == 1);
  CHECK(one_error_line(r, "prt-render"));
  // An output folder that does not exist: no frame of the animation is left.
  r = render({"--mesh", s.mesh, "--light", L, "--transport", T, "--frames", "3", "-o", s.dir.file("out.png"), "--gif",
              s.dir.file("nofolder/out.gif")});
  CHECK(r.exit_code == 1);
  CHECK(one_error_line(r, "prt-render"));
  CHECK(dir_entries(s.dir.path) == before);
}

TEST_CASE("prt-render --show error: the error map in false colour, with its legend", "[render][error_map]") {
  // The quad's four vertices have a small error, the slanted triangle's three a large one, so each
  // triangle has one colour: viridis(0) (dark blue) for the quad, viridis(1) (yellow) for the
  // triangle. The legend is drawn over its own opaque panel at the right edge.
  SceneFiles s;
  load_scene(s);
  write_light(s.dir.file("light.txt"), make_light(2));
  const double low = 0.002, high = 0.05;
  auto se = [&](size_t v) { return v >= 4 ? high : low; };
  write_prtt_error_map(s, 2, s.dir.file("err.prtt"), se);
  const View view{kView.eye, kView.target, kView.up, kView.fov_y_deg, 240, 180};
  const std::string out = s.dir.file("err.png");
  RunResult r = render(concat({"--mesh", s.mesh, "--light", s.dir.file("light.txt"), "--transport",
                               s.dir.file("err.prtt"), "--show", "error", "-o", out},
                              view.args()));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.empty());
  const Image im = read_png(out);
  REQUIRE(im.w == 240);
  REQUIRE(im.h == 180);

  // Per vertex: sqrt of the sum over the 9 coefficients of se^2 = 3 se. t = 0 on the quad, 1 on
  // the triangle; the reference carries t through the trace.
  const double lo = 3 * float(low), hi = 3 * float(high);
  RefMesh ref;
  for (uint32_t v : s.corners) {
    ref.corner_pos.push_back(s.positions[v]);
    const double t = v >= 4 ? 1.0 : 0.0;
    ref.colour.push_back({t, t, t});
  }
  const prt_render::LegendLayout legend = prt_render::legend_layout(im.w, im.h, "std error");
  int checked[2] = {0, 0}, max_diff = 0;
  for (int y = 0; y < im.h; ++y)
    for (int x = 0; x < legend.panel_x0; ++x) {
      double t[3];
      if (trace(ref, view.eye, view.ray(x, y), kMargin, t) != Hit::clear) continue;
      const std::array<uint8_t, 3> want = prt_render::viridis(t[0]);
      for (int c = 0; c < 3; ++c) max_diff = std::max(max_diff, std::abs(int(im.at(x, y)[c]) - int(want[size_t(c)])));
      ++checked[t[0] > 0.5 ? 1 : 0];
    }
  INFO("quad pixels " << checked[0] << ", triangle pixels " << checked[1]);
  CHECK(checked[0] > 500);
  CHECK(checked[1] > 500);
  CHECK(max_diff <= 1);
  // The larger error is the hotter colour: yellow over dark blue.
  const std::array<uint8_t, 3> cold = prt_render::viridis(0), hot = prt_render::viridis(1);
  CHECK(int(hot[0]) + hot[1] > int(cold[0]) + cold[1] + 300);

  // The legend: the panel region is exactly what draw_legend gives for [lo, hi] (the bar, its
  // frame, the title and the labels 0.006, 0.078 and 0.15), whatever lies behind it.
  CHECK(prt_render::legend_label(lo) == "0.006");
  CHECK(prt_render::legend_label(hi) == "0.15");
  std::vector<uint8_t> expect(im.rgb.size(), 0);
  prt_render::draw_legend(expect, im.w, im.h, lo, hi, "std error");
  int panel_diff = 0, white = 0;
  for (int y = legend.panel_y0; y < legend.panel_y1; ++y)
    for (int x = legend.panel_x0; x < legend.panel_x1; ++x)
      for (int c = 0; c < 3; ++c) {
        const size_t i = 3 * (size_t(y) * size_t(im.w) + size_t(x)) + size_t(c);
        panel_diff = std::max(panel_diff, std::abs(int(im.rgb[i]) - int(expect[i])));
        white += c == 0 && x < legend.bar_x0 - 2 && im.rgb[i] == 255;
      }
  CHECK(panel_diff == 0);
  CHECK(white > 40);  // the labels' pixels
  // The bar runs from the maximum's colour at the top to the minimum's at the bottom.
  const int bx = (legend.bar_x0 + legend.bar_x1) / 2;
  for (int c = 0; c < 3; ++c) {
    CHECK(im.at(bx, legend.bar_y0)[c] == hot[size_t(c)]);
    CHECK(im.at(bx, legend.bar_y1 - 1)[c] == cold[size_t(c)]);
  }
  // Another range gives other labels: the legend shows the file's numbers.
  std::vector<uint8_t> other(im.rgb.size(), 0);
  prt_render::draw_legend(other, im.w, im.h, lo, 2 * hi, "std error");
  CHECK(other != expect);
}

TEST_CASE("prt-render --show error: a transport without an error map is an error naming the file", "[render][error_map]") {
  SceneFiles s;
  load_scene(s);
  write_light(s.dir.file("light.txt"), make_light(2));
  write_transport_txt(s, 2, s.dir.file("transport.txt"));
  write_prtt(s, 2, 1, 0, s.dir.file("v1.prtt"));
  write_prtt_error_map(s, 2, s.dir.file("map.prtt"), [](size_t) { return 0.01; });
  // The same file without its map (flags 0, ending after the data): as prt_transport_write writes it.
  prt_transport* t = nullptr;
  REQUIRE(prt_transport_read(nullptr, s.dir.file("map.prtt").c_str(), &t) == PRT_OK);
  REQUIRE(prt_transport_write(nullptr, t, s.dir.file("nomap.prtt").c_str()) == PRT_OK);
  prt_transport_destroy(t);
  const std::vector<std::string> before = dir_entries(s.dir.path);
  for (const char* f : {"transport.txt", "v1.prtt", "nomap.prtt"}) {
    RunResult r = render({"--mesh", s.mesh, "--light", s.dir.file("light.txt"), "--transport", s.dir.file(f), "--show",
                          "error", "-o", s.dir.file("out.png")});
    INFO(r.err);
    CHECK(r.exit_code == 1);
    CHECK(r.err == "prt-render: error: " + s.dir.file(f) + ": has no error map: bake with --error-map\n");
    CHECK(dir_entries(s.dir.path) == before);
  }
  // Options that do not apply to the map, and an unknown --show.
  const std::vector<std::string> base = {"--mesh", s.mesh, "--light", s.dir.file("light.txt"), "--transport",
                                         s.dir.file("map.prtt"), "-o", s.dir.file("out.png")};
  for (const auto& [more, expect] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--show", "error", "--background"}, "--background does not apply to --show error"},
           {{"--show", "error", "--exposure", "1"}, "--exposure does not apply to --show error"},
           {{"--show", "variance"}, "--show"}}) {
    RunResult r = render(concat(base, more));
    INFO(r.err);
    CHECK(r.exit_code == 1);
    CHECK(one_error_line(r, "prt-render"));
    CHECK_THAT(r.err, Catch::Contains(expect));
    CHECK(dir_entries(s.dir.path) == before);
  }
  // And the shading of a file with a map is the shading of the same file without it.
  REQUIRE(render(concat({"--mesh", s.mesh, "--light", s.dir.file("light.txt"), "--transport", s.dir.file("map.prtt"),
                         "-o", s.dir.file("a.png")},
                        kView.args()))
              .exit_code == 0);
  REQUIRE(render(concat({"--mesh", s.mesh, "--light", s.dir.file("light.txt"), "--transport", s.dir.file("nomap.prtt"),
                         "-o", s.dir.file("b.png")},
                        kView.args()))
              .exit_code == 0);
  CHECK(read_file(s.dir.file("a.png")) == read_file(s.dir.file("b.png")));
}

TEST_CASE("prt bake --error-map then prt-render --show error: the bake's errors drawn", "[render][error_map]") {
  // A real bake's error map, drawn, against the CPU: each corner's colour is viridis of its
  // vertex's sqrt(sum se^2) over [min, max] of the vertices drawn, interpolated in linear RGB.
  TempDir dir("render-errmap-bake");
  const std::string mesh = data_path("meshes/bunny_5k.obj");
  RunResult b = run_cli({"bake", "--mesh", mesh, "--env", source_path("data/env/studio.exr"), "--samples", "32",
                         "--error-map", "-o", dir.path});
  INFO(b.err);
  REQUIRE(b.exit_code == 0);

  Context ctx;
  prt_scene* scene = nullptr;
  REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
  REQUIRE(prt_scene_load_mesh(scene, mesh.c_str(), nullptr) == PRT_OK);
  prt_scene_data d = {sizeof d};
  REQUIRE(prt_scene_get_data(scene, &d) == PRT_OK);
  prt_transport* t = nullptr;
  REQUIRE(prt_transport_read(ctx, dir.file("transport.prtt").c_str(), &t) == PRT_OK);
  prt_transport_info info = {sizeof info};
  REQUIRE(prt_transport_get(t, &info) == PRT_OK);
  REQUIRE(info.std_error != nullptr);
  const size_t per = size_t(info.channels) * size_t(prt_sh_count(info.order));
  std::vector<double> err(info.vertex_count);
  for (size_t v = 0; v < info.vertex_count; ++v) {
    double s2 = 0;
    for (size_t i = 0; i < per; ++i) s2 += double(info.std_error[v * per + i]) * info.std_error[v * per + i];
    err[v] = std::sqrt(s2);
  }
  double lo = INFINITY, hi = -INFINITY;
  for (size_t i = 0; i < 3 * d.corner_triangle_count; ++i) lo = std::min(lo, err[d.corners[i]]), hi = std::max(hi, err[d.corners[i]]);
  REQUIRE(hi > lo);
  RefMesh ref;
  V3 box_lo{1e9, 1e9, 1e9}, box_hi{-1e9, -1e9, -1e9};
  for (size_t i = 0; i < 3 * d.corner_triangle_count; ++i) {
    const uint32_t v = d.corners[i];
    const V3 p{d.positions[3 * v], d.positions[3 * v + 1], d.positions[3 * v + 2]};
    ref.corner_pos.push_back(p);
    box_lo = {std::min(box_lo.x, p.x), std::min(box_lo.y, p.y), std::min(box_lo.z, p.z)};
    box_hi = {std::max(box_hi.x, p.x), std::max(box_hi.y, p.y), std::max(box_hi.z, p.z)};
    const std::array<uint8_t, 3> c = prt_render::viridis((err[v] - lo) / (hi - lo));
    ref.colour.push_back({prt_render::srgb_decode(c[0]), prt_render::srgb_decode(c[1]), prt_render::srgb_decode(c[2])});
  }
  prt_transport_destroy(t);
  prt_scene_destroy(scene);

  const V3 centre = (box_lo + box_hi) * 0.5, ext = box_hi - box_lo;
  const double diag = std::sqrt(dot3(ext, ext));
  const View view{centre + V3{0.1 * diag, 0.05 * diag, 2.2 * diag}, centre, {0, 1, 0}, 35, 200, 150};
  const std::string out = dir.file("err.png");
  RunResult r = render(concat({"--mesh", mesh, "--light", dir.file("light.txt"), "--transport",
                               dir.file("transport.prtt"), "--show", "error", "--msaa", "1", "-o", out},
                              view.args()));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const Image im = read_png(out);
  const prt_render::LegendLayout legend = prt_render::legend_layout(im.w, im.h, "std error");
  int pixels = 0, max_diff = 0;
  double sum = 0;
  for (int y = 0; y < im.h; ++y)
    for (int x = 0; x < legend.panel_x0; ++x) {
      double col[3];
      if (trace(ref, view.eye, view.ray(x, y), 0.02, col) != Hit::clear) continue;
      ++pixels;
      for (int c = 0; c < 3; ++c) {
        const int diff = std::abs(int(im.at(x, y)[c]) - code_ref(col[c]));
        max_diff = std::max(max_diff, diff);
        sum += diff;
      }
    }
  INFO(pixels << " pixels, max diff " << max_diff << ", mean " << sum / (3.0 * std::max(pixels, 1)));
  CHECK(pixels > 300);
  CHECK(max_diff <= 1);
  CHECK(sum / (3.0 * pixels) < 0.1);
}

TEST_CASE("render false colour: viridis, the sRGB inverse and the legend's text", "[render][error_map]") {
  using namespace prt_render;
  // The table's ends and middle (matplotlib's viridis entries 0, 128 and 255, 8-bit).
  CHECK(viridis(0) == std::array<uint8_t, 3>{68, 1, 84});
  CHECK(viridis(128.0 / 255) == std::array<uint8_t, 3>{33, 145, 140});
  CHECK(viridis(1) == std::array<uint8_t, 3>{253, 231, 37});
  CHECK(viridis(-1) == viridis(0));
  CHECK(viridis(2) == viridis(1));
  CHECK(viridis(std::nan("")) == viridis(0));
  // Perceptually ordered: lightness (here the sum of the codes' linear values) grows with t.
  double last = -1;
  for (int i = 0; i <= 64; ++i) {
    const std::array<uint8_t, 3> c = viridis(i / 64.0);
    const double l = 0.2126 * srgb_decode(c[0]) + 0.7152 * srgb_decode(c[1]) + 0.0722 * srgb_decode(c[2]);
    CHECK(l > last);
    last = l;
  }
  for (int code = 0; code < 256; ++code) CHECK(srgb8(srgb_decode(uint8_t(code))) == code);
  CHECK(legend_label(0) == "0");
  CHECK(legend_label(0.0123456) == "0.012");
  CHECK(legend_label(2.5e-7) == "2.5e-07");
  // Text: pixels in the colour asked, within the width it reports, nothing for "".
  const int w = 80, h = 20;
  std::vector<uint8_t> img(size_t(w) * h * 3, 0);
  CHECK(draw_text(img, w, h, 2, 2, "", 1, {255, 0, 0}) == 0);
  CHECK(std::count(img.begin(), img.end(), 255) == 0);
  const int tw = draw_text(img, w, h, 2, 2, "0.15", 1, {255, 0, 0});
  CHECK(tw == text_width("0.15", 1));
  int lit = 0, outside = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (img[3 * (size_t(y) * w + x)] == 255) {
        ++lit;
        outside += x < 2 || x >= 2 + tw || y < 2 || y >= 2 + 12;
      }
  CHECK(lit > 10);
  CHECK(outside == 0);
  // Twice the scale: four times the pixels.
  std::vector<uint8_t> big(size_t(w) * 40 * 3, 0);
  draw_text(big, w, 40, 2, 2, "0.15", 2, {255, 0, 0});
  CHECK(std::count(big.begin(), big.end(), 255) == 4 * lit);
  // A legend in a tiny image is clipped, never written out of bounds.
  std::vector<uint8_t> tiny(3 * 4 * 3, 0);
  draw_legend(tiny, 4, 3, 0, 1, "std error");
  CHECK(tiny.size() == 36);
}

TEST_CASE("prt-render and prt-view: --help", "[render]") {
  RunResult r = render({"--help"});
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("--homework-camera") != std::string::npos);
  CHECK(r.out.find("--frames") != std::string::npos);
  CHECK(r.out.find("--show") != std::string::npos);
  REQUIRE(file_exists(view_exe()));  // built by examples/render (libglfw3-dev)
  r = run_program(view_exe(), {"--help"});
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("--screenshot") != std::string::npos);
  CHECK(r.out.find("--rotate") != std::string::npos);
}

TEST_CASE("prt-view: without a display, one error line", "[render]") {
  SceneFiles s;
  load_scene(s);
  write_light(s.dir.file("light.txt"), make_light(2));
  write_transport_txt(s, 2, s.dir.file("transport.txt"));
  REQUIRE(file_exists(view_exe()));
  RunResult r = run_program(view_exe(),
                            {"--mesh", s.mesh, "--light", s.dir.file("light.txt"), "--transport",
                             s.dir.file("transport.txt"), "--screenshot", s.dir.file("shot.png")},
                            "env -u DISPLAY -u WAYLAND_DISPLAY");
  INFO(r.err);
  CHECK(r.exit_code == 1);
  CHECK(one_error_line(r, "prt-view"));
  CHECK_FALSE(file_exists(s.dir.file("shot.png")));
}

TEST_CASE("prt-view: a frame of the window under Xvfb matches the CPU sum", "[render]") {
  if (std::system("command -v xvfb-run >/dev/null 2>&1") != 0) {
    WARN("xvfb-run is not installed (Debian package xvfb): prt-view's window is not tested");
    return;
  }
  SceneFiles s;
  load_scene(s);
  const std::vector<double> light = make_light(2);
  write_light(s.dir.file("light.txt"), light);
  write_transport_txt(s, 2, s.dir.file("transport.txt"));
  const std::string shot = s.dir.file("shot.png");
  RunResult r = run_program(view_exe(),
                            concat({"--mesh", s.mesh, "--light", s.dir.file("light.txt"), "--transport",
                                    s.dir.file("transport.txt"), "--screenshot", shot},
                                   kView.args()),
                            "xvfb-run -a -s '-screen 0 640x480x24'");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const Image im = read_png(shot);
  REQUIRE(im.w == kView.w);
  REQUIRE(im.h == kView.h);
  // The window's shader encodes sRGB itself and the framebuffer rounds to 8 bits: still 1 code.
  const Compared c = compare(im, kView, reference(s, light, 2, 2, 1, 1 / M_PI), kMargin);
  INFO(c.pixels << " pixels, max diff " << c.max_diff << ", mean " << c.mean());
  CHECK(c.pixels > kView.w * kView.h / 2);
  CHECK(c.max_diff <= 1);
  CHECK(c.mean() < 0.2);
}

TEST_CASE("render image_io: sRGB codes and the GIF encoder round trip", "[render]") {
  using namespace prt_render;
  // The exact curve at its knots.
  CHECK(srgb8(0) == 0);
  CHECK(srgb8(1) == 255);
  CHECK(srgb8(2) == 255);
  CHECK(srgb8(-1) == 0);
  CHECK(srgb8(0.0031308 * 0.5) == code_ref(0.0031308 * 0.5));
  CHECK(srgb8(0.5) == 188);   // 1.055 * 0.5^(1/2.4) - 0.055 = 0.73536 -> 187.52
  CHECK(srgb8(0.18) == 118);  // 0.46142 -> 117.66
  for (int i = 0; i <= 1000; ++i) CHECK(srgb8(i / 1000.0) == code_ref(i / 1000.0));

  // 200 colours at 5-bit cell centres get 200 palette entries of their own, so a GIF of random
  // pixels (which drives LZW through many table resets) decodes to exactly the input.
  const int w = 97, h = 61, n_frames = 3;
  std::vector<std::array<uint8_t, 3>> colours;
  uint32_t seed = 12345;
  auto next = [&] { return seed = seed * 1664525u + 1013904223u; };
  while (colours.size() < 200) {
    std::array<uint8_t, 3> c{uint8_t((next() >> 24) % 32 * 8 + 4), uint8_t((next() >> 24) % 32 * 8 + 4),
                             uint8_t((next() >> 24) % 32 * 8 + 4)};
    if (std::find(colours.begin(), colours.end(), c) == colours.end()) colours.push_back(c);
  }
  std::vector<std::vector<uint8_t>> frames(n_frames, std::vector<uint8_t>(size_t(w) * h * 3));
  for (auto& f : frames)
    for (size_t p = 0; p < size_t(w) * h; ++p) {
      const auto& c = colours[(next() >> 16) % colours.size()];
      std::memcpy(&f[3 * p], c.data(), 3);
    }
  const std::string gif = encode_gif(frames, w, h, 5);
  int* delays = nullptr;
  int gw = 0, gh = 0, gz = 0, comp = 0;
  unsigned char* dec = stbi_load_gif_from_memory(reinterpret_cast<const unsigned char*>(gif.data()), int(gif.size()),
                                                 &delays, &gw, &gh, &gz, &comp, 3);
  REQUIRE(dec != nullptr);
  REQUIRE(gw == w);
  REQUIRE(gh == h);
  REQUIRE(gz == n_frames);
  CHECK(delays[0] == 50);  // milliseconds
  bool same = true;
  for (int f = 0; f < n_frames; ++f) same = same && std::memcmp(dec + size_t(f) * w * h * 3, frames[size_t(f)].data(), frames[0].size()) == 0;
  CHECK(same);
  stbi_image_free(dec);
  std::free(delays);

  // More than 256 colours (a smooth gradient): median cut and dithering stay close.
  const int gw2 = 256, gh2 = 64;
  std::vector<std::vector<uint8_t>> grad(1, std::vector<uint8_t>(size_t(gw2) * gh2 * 3));
  for (int y = 0; y < gh2; ++y)
    for (int x = 0; x < gw2; ++x) {
      uint8_t* p = &grad[0][3 * (size_t(y) * gw2 + x)];
      p[0] = uint8_t(x), p[1] = uint8_t(4 * y), p[2] = uint8_t(255 - x / 2);
    }
  const std::string gif2 = encode_gif(grad, gw2, gh2, 4);
  dec = stbi_load_gif_from_memory(reinterpret_cast<const unsigned char*>(gif2.data()), int(gif2.size()), &delays, &gw,
                                  &gh, &gz, &comp, 3);
  REQUIRE(dec != nullptr);
  REQUIRE(gz == 1);
  int max_diff = 0;
  double sum = 0;
  for (size_t i = 0; i < grad[0].size(); ++i) {
    const int d = std::abs(int(dec[i]) - int(grad[0][i]));
    max_diff = std::max(max_diff, d);
    sum += d;
  }
  INFO("gradient: max diff " << max_diff << ", mean " << sum / double(grad[0].size()));
  CHECK(max_diff <= 16);
  CHECK(sum / double(grad[0].size()) < 4);
  stbi_image_free(dec);
  std::free(delays);
}

// --- transport per texel (prt-render --texels) --------------------------------------------------

namespace {

// A 2x2 quad at z = 0 facing +z with UV set 0 = ((x + 1) / 2, (y + 1) / 2), v up (OBJ's).
const char* kQuadUvObj =
    "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n"
    "f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n";

// A box in front of the quad's upper half (y > 0), without UVs: in the bake it shadows that half
// only, so the texture is far from symmetric in v and sampling it flipped shows.
const char* kOccluderObj =
    "v -0.7 0.15 0.2\nv 0.7 0.15 0.2\nv 0.7 0.95 0.2\nv -0.7 0.95 0.2\n"
    "v -0.7 0.15 0.6\nv 0.7 0.15 0.6\nv 0.7 0.95 0.6\nv -0.7 0.95 0.6\n"
    "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 4 8 7 3\nf 1 5 8 4\nf 2 3 7 6\n";

// The quad as the reference traces it, each corner's "colour" its UV (u, v, 0): trace()
// interpolates it as the rasteriser interpolates the UV attribute.
RefMesh quad_uv_mesh() {
  const V3 p[4] = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  const double uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  RefMesh m;
  for (int i : {0, 1, 2, 0, 2, 3}) {
    m.corner_pos.push_back(p[i]);
    m.colour.push_back({uv[i][0], uv[i][1], 0});
  }
  return m;
}

// A texel transport as prt_bake_texels gives it: rows of channels x (order+1)^2 floats, row
// y * w + x, y = 0 the atlas's top row.
struct TexelRows {
  int w = 0, h = 0, order = 0, channels = 1;
  std::vector<float> data;
  // Channel c, coefficient k at (u, v) (v up), bilinear with clamp to edge as GL_LINEAR: texel
  // (x, y) has its centre at u = (x + 0.5) / w, v = 1 - (y + 0.5) / h, so the rows count down
  // from v = 1. Written from that convention alone (not from the renderer's code).
  double sample(int c, int k, double u, double v) const {
    const double sx = u * w - 0.5, sy = (1 - v) * h - 0.5;
    const double fx = std::floor(sx), fy = std::floor(sy), ax = sx - fx, ay = sy - fy;
    auto cl = [](double i, int n) { return size_t(std::min(std::max(i, 0.0), double(n - 1))); };
    const size_t x0 = cl(fx, w), x1 = cl(fx + 1, w), y0 = cl(fy, h), y1 = cl(fy + 1, h);
    const size_t n = size_t(prt_sh_count(order)), row = size_t(channels) * n;
    auto at = [&](size_t x, size_t y) { return double(data[(y * size_t(w) + x) * row + size_t(c) * n + size_t(k)]); };
    return (1 - ay) * ((1 - ax) * at(x0, y0) + ax * at(x1, y0)) + ay * ((1 - ax) * at(x0, y1) + ax * at(x1, y1));
  }
  // sum over the common bands of L_k T_k(u, v) per channel.
  void colour(const std::vector<double>& light, int light_order, double u, double v, double out[3]) const {
    const int n = prt_sh_count(std::min(order, light_order));
    for (int c = 0; c < 3; ++c) {
      out[c] = 0;
      for (int k = 0; k < n; ++k) out[c] += light[3 * size_t(k) + c] * sample(channels == 3 ? c : 0, k, u, v);
    }
  }
};

// Compares the image at every clear pixel of the quad with colour(u, v) at the pixel's UV.
template <class Colour>
Compared compare_uv(const Image& im, const View& view, const RefMesh& uv_mesh, double margin, Colour colour) {
  Compared c;
  for (int y = 0; y < im.h; ++y)
    for (int x = 0; x < im.w; ++x) {
      double uv[3], col[3];
      if (trace(uv_mesh, view.eye, view.ray(x, y), margin, uv) != Hit::clear) continue;
      colour(uv[0], uv[1], col);
      for (int ch = 0; ch < 3; ++ch) {
        const int diff = std::abs(int(im.at(x, y)[ch]) - code_ref(col[ch]));
        c.max_diff = std::max(c.max_diff, diff);
        c.sum_diff += diff;
      }
      ++c.pixels;
    }
  return c;
}

// The quad baked per texel (shadowed, order 2, one channel: no albedo) with the occluder in the
// scene, written as transport_texels.exr.
struct QuadTexels {
  TempDir dir{"render-texels"};
  std::string quad = dir.file("quad.obj"), exr = dir.file("transport_texels.exr");
  TexelRows rows;
};

void bake_quad_texels(QuadTexels& q, uint32_t w, uint32_t h) {
  write_file(q.quad, kQuadUvObj);
  write_file(q.dir.file("occluder.obj"), kOccluderObj);
  Context ctx;
  prt_scene* scene = nullptr;
  REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
  REQUIRE(prt_scene_load_mesh(scene, q.quad.c_str(), nullptr) == PRT_OK);
  REQUIRE(prt_scene_load_mesh(scene, q.dir.file("occluder.obj").c_str(), nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(scene) == PRT_OK);
  prt_bake_desc bd = {sizeof bd};
  bd.order = 2;
  bd.type = PRT_TRANSPORT_SHADOWED;
  bd.samples = 1024;
  prt_texel_desc td = {sizeof td};
  td.width = w, td.height = h;
  prt_transport* t = nullptr;
  REQUIRE(prt_bake_texels(scene, &bd, &td, &t) == PRT_OK);
  REQUIRE(prt_transport_write_exr(ctx, t, q.exr.c_str()) == PRT_OK);
  prt_transport_info info = {sizeof info};
  REQUIRE(prt_transport_get(t, &info) == PRT_OK);
  REQUIRE(info.texel_width == w);
  q.rows.w = int(w), q.rows.h = int(h), q.rows.order = info.order, q.rows.channels = info.channels;
  q.rows.data.assign(info.data, info.data + info.vertex_count * size_t(info.channels) * size_t(prt_sh_count(info.order)));
  prt_transport_destroy(t);
  prt_scene_destroy(scene);
}

// Header::erase of OpenEXR 3.1 drops the attribute from its map without deleting it (a leak
// that LeakSanitizer reports): a header rebuilt without the attribute instead.
void erase_attribute(Imf::Header& h, const std::string& name) {
  Imf::Header out(h.displayWindow(), h.dataWindow(), h.pixelAspectRatio(), h.screenWindowCenter(),
                  h.screenWindowWidth(), h.lineOrder(), h.compression());
  for (auto it = h.begin(); it != h.end(); ++it)
    if (name != it.name()) out.insert(it.name(), it.attribute());
  h = out;
}

// A texel EXR written by hand, as prt_transport_write_exr lays it out (docs/formats.md "Texel
// transport"): value(c, k, x, y) per texel (y = 0 the top row), coverage 1 (every texel baked);
// `edit` changes the header and `names` the transport channels (default: T0.. or R.T0.., G.T0..,
// B.T0..) to make bad files.
TexelRows write_texel_exr(const std::string& path, int w, int h, int order, int channels,
                          const std::function<void(Imf::Header&)>& edit = {}, std::vector<std::string> names = {}) {
  const int n = prt_sh_count(order);
  Imf::Header header(w, h);
  header.compression() = Imf::ZIP_COMPRESSION;
  header.insert("prt.order", Imf::IntAttribute(order));
  header.insert("prt.channels", Imf::IntAttribute(channels));
  header.insert("prt.coefficients_per_channel", Imf::IntAttribute(n));
  header.insert("prt.units", Imf::StringAttribute("radiance"));
  header.insert("prt.type", Imf::StringAttribute("shadowed"));
  header.insert("prt.uv_set", Imf::IntAttribute(0));
  header.insert("prt.gutter", Imf::IntAttribute(4));
  if (edit) edit(header);
  static const char* kPrefix[3] = {"R.", "G.", "B."};
  if (names.empty())
    for (int c = 0; c < channels; ++c)
      for (int k = 0; k < n; ++k) names.push_back(std::string(channels == 3 ? kPrefix[c] : "") + "T" + std::to_string(k));
  TexelRows rows;
  rows.w = w, rows.h = h, rows.order = order, rows.channels = channels;
  const size_t per = names.size();
  rows.data.resize(size_t(w) * size_t(h) * std::max(per, size_t(channels) * size_t(n)));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (size_t j = 0; j < per; ++j) {
        const int c = int(j) / n, k = int(j) % n;
        // A strong, smooth k = 0 term and smaller others, all different per texel and channel.
        rows.data[(size_t(y) * w + x) * per + j] =
            float(k == 0 ? 0.55 + 0.25 * std::sin(1.3 * x + 0.7 * y + c) : 0.2 * std::cos(0.9 * x - 1.7 * y + k + 0.5 * c));
      }
  for (const std::string& name : names) header.channels().insert(name, Imf::Channel(Imf::FLOAT));
  header.channels().insert("coverage", Imf::Channel(Imf::FLOAT));
  std::vector<float> coverage(size_t(w) * size_t(h), 1.0f);
  Imf::FrameBuffer fb;
  for (size_t j = 0; j < per; ++j)
    fb.insert(names[j], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(rows.data.data() + j), per * sizeof(float),
                                   per * sizeof(float) * size_t(w)));
  fb.insert("coverage", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(coverage.data()), sizeof(float),
                                   sizeof(float) * size_t(w)));
  Imf::OutputFile file(path.c_str(), header);
  file.setFrameBuffer(fb);
  file.writePixels(h);
  return rows;
}

// The quad's view: straight on, slightly off-centre, the quad filling most of the image.
const View kQuadView{{0.15, -0.1, 3.0}, {0, 0, 0}, {0, 1, 0}, 42, 96, 96};

}  // namespace

TEST_CASE("prt-render --texels: a texel bake drawn per fragment matches the CPU bilinear sum at every clear pixel",
          "[render][texels]") {
  QuadTexels q;
  bake_quad_texels(q, 24, 24);
  const std::vector<double> light = make_light(2, 0.3);
  write_light(q.dir.file("light.txt"), light);
  auto ref = [&](double u, double v, double* col) { q.rows.colour(light, 2, u, v, col); };
  auto flipped = [&](double u, double v, double* col) { q.rows.colour(light, 2, u, 1 - v, col); };
  {
    // The occluder darkens the upper half: the texture is not symmetric in v.
    double lower[3], upper[3];
    ref(0.5, 0.2, lower);
    ref(0.5, 0.8, upper);
    INFO("lower " << lower[0] << ", upper " << upper[0]);
    REQUIRE(upper[0] < 0.8 * lower[0]);
    REQUIRE(lower[0] < 0.9);  // nothing clamps
  }
  const RefMesh uv_mesh = quad_uv_mesh();
  for (const char* msaa : {"1", "4"}) {
    const std::string out = q.dir.file(std::string("out") + msaa + ".png");
    RunResult r = render(concat({"--mesh", q.quad, "--light", q.dir.file("light.txt"), "--texels", q.exr, "--msaa", msaa,
                                 "-o", out},
                                kQuadView.args()));
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    REQUIRE(r.err.empty());
    const Image im = read_png(out);
    const Compared c = compare_uv(im, kQuadView, uv_mesh, kMargin, ref);
    INFO("msaa " << msaa << ": " << c.pixels << " pixels, max diff " << c.max_diff << ", mean " << c.mean());
    CHECK(c.pixels > kQuadView.w * kQuadView.h / 2);
    CHECK(c.max_diff <= 1);
    CHECK(c.mean() < 0.1);
    // The test sees a flipped v: sampled at (u, 1 - v) the same texture is far off.
    const Compared f = compare_uv(im, kQuadView, uv_mesh, kMargin, flipped);
    INFO("against the v-flipped reference: max diff " << f.max_diff << ", mean " << f.mean());
    CHECK(f.max_diff >= 20);
    CHECK(f.mean() > 5);
  }

  // --exposure and --rotate as for per-vertex transport.
  double rot[9];
  REQUIRE(prt_rotation_axis_angle(0, 1, 0, 70, rot) == PRT_OK);
  std::vector<double> turned(light.size());
  REQUIRE(prt_sh_rotate(2, 3, rot, light.data(), turned.data()) == PRT_OK);
  const std::string out = q.dir.file("turned.png");
  RunResult r = render(concat({"--mesh", q.quad, "--light", q.dir.file("light.txt"), "--texels", q.exr, "--rotate", "70",
                               "--exposure", "0.5", "-o", out},
                              kQuadView.args()));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const Compared c = compare_uv(read_png(out), kQuadView, uv_mesh, kMargin, [&](double u, double v, double* col) {
    q.rows.colour(turned, 2, u, v, col);
    for (int ch = 0; ch < 3; ++ch) col[ch] *= std::pow(2.0, 0.5);
  });
  INFO("rotate 70, exposure 0.5: " << c.pixels << " pixels, max diff " << c.max_diff << ", mean " << c.mean());
  CHECK(c.max_diff <= 1);
  CHECK(c.mean() < 0.1);
}

TEST_CASE("prt-render --texels: three channels of order 1 under an order-2 light with frames and the background",
          "[render][texels]") {
  // A hand-written 7 x 5 texture (different in every texel and channel): the bands drawn are
  // those both sides have (0..1), the light's own background drawn behind.
  QuadTexels q;
  write_file(q.quad, kQuadUvObj);
  const TexelRows rows = write_texel_exr(q.exr, 7, 5, 1, 3);
  const std::vector<double> light = make_light(2, 0.5);
  write_light(q.dir.file("light.txt"), light);
  const std::vector<std::string> base =
      concat({"--mesh", q.quad, "--light", q.dir.file("light.txt"), "--texels", q.exr}, kQuadView.args());
  RunResult r = render(concat(base, {"--background", "--frames", "2", "-o", q.dir.file("f.png")}));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const RefMesh uv_mesh = quad_uv_mesh();
  for (int frame = 0; frame < 2; ++frame) {
    std::vector<double> l = light;
    if (frame == 1) l = [&] {
      double rot[9];
      REQUIRE(prt_rotation_axis_angle(0, 1, 0, 180, rot) == PRT_OK);
      std::vector<double> t(light.size());
      REQUIRE(prt_sh_rotate(2, 3, rot, light.data(), t.data()) == PRT_OK);
      return t;
    }();
    const Image im = read_png(q.dir.file("f-00" + std::to_string(frame) + ".png"));
    const Compared c = compare_uv(im, kQuadView, uv_mesh, kMargin,
                                  [&](double u, double v, double* col) { rows.colour(l, 2, u, v, col); });
    INFO("frame " << frame << ": " << c.pixels << " pixels, max diff " << c.max_diff << ", mean " << c.mean());
    CHECK(c.pixels > kQuadView.w * kQuadView.h / 2);
    CHECK(c.max_diff <= 1);
    CHECK(c.mean() < 0.1);
    CHECK(int(im.at(0, 0)[0]) > 0);  // the background, not black
  }
}

#if PRT_TEST_RENDER_COMMON
TEST_CASE("render texel_colour: the CPU reference of bake.hpp samples the EXR as the bake's rows say",
          "[render][texels]") {
  // load_bake turns the EXR's rows over for OpenGL; texel_colour must still give the value the
  // bake put at each UV.
  QuadTexels q;
  write_file(q.quad, kQuadUvObj);
  const TexelRows rows = write_texel_exr(q.exr, 7, 5, 2, 3);
  const std::vector<double> light = make_light(3, 0.5);
  write_light(q.dir.file("light.txt"), light);
  prt_render::BakeInputs in;
  in.mesh = q.quad, in.light = q.dir.file("light.txt"), in.texels = q.exr;
  const prt_render::Bake b = prt_render::load_bake(in);
  CHECK(b.texels);
  CHECK(b.order == 2);
  CHECK(b.channels == 3);
  CHECK(b.corners == 6);
  double worst = 0;
  for (double u = -0.05; u <= 1.05; u += 0.037)
    for (double v = -0.05; v <= 1.05; v += 0.041) {
      double got[3], want[3];
      prt_render::texel_colour(b, light, u, v, got);
      rows.colour(light, 3, u, v, want);
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(got[c] - want[c]));
    }
  CHECK(worst < 1e-5);
}
#endif

TEST_CASE("prt-render --texels: bad texel files and meshes exit 1 with one line naming the file", "[render][texels]") {
  QuadTexels q;
  write_file(q.quad, kQuadUvObj);
  write_file(q.dir.file("no_uv.obj"), kSceneObj);
  write_light(q.dir.file("light.txt"), make_light(2));
  write_texel_exr(q.dir.file("good.exr"), 4, 4, 2, 1);
  write_texel_exr(q.dir.file("no_order.exr"), 4, 4, 2, 1, [](Imf::Header& h) { erase_attribute(h, "prt.order"); });
  write_texel_exr(q.dir.file("no_units.exr"), 4, 4, 2, 1, [](Imf::Header& h) { erase_attribute(h, "prt.units"); });
  write_texel_exr(q.dir.file("order_string.exr"), 4, 4, 2, 1,
                  [](Imf::Header& h) { erase_attribute(h, "prt.order"), h.insert("prt.order", Imf::StringAttribute("2")); });
  write_texel_exr(q.dir.file("k8.exr"), 4, 4, 2, 1,
                  [](Imf::Header& h) { h.insert("prt.coefficients_per_channel", Imf::IntAttribute(8)); });
  // prt.channels 3 over one channel's T0..T8.
  write_texel_exr(q.dir.file("channels.exr"), 4, 4, 2, 1, [](Imf::Header& h) { h.insert("prt.channels", Imf::IntAttribute(3)); });
  // One transport channel too many.
  std::vector<std::string> ten;
  for (int k = 0; k < 10; ++k) ten.push_back("T" + std::to_string(k));
  write_texel_exr(q.dir.file("extra.exr"), 4, 4, 2, 1, {}, ten);
  write_texel_exr(q.dir.file("uv1.exr"), 4, 4, 2, 1, [](Imf::Header& h) { h.insert("prt.uv_set", Imf::IntAttribute(1)); });
  write_file(q.dir.file("not.exr"), "not an OpenEXR file\n");
  const std::string L = q.dir.file("light.txt");
  struct Case {
    std::vector<std::string> args;
    std::vector<std::string> expect;  // parts of the message
  };
  auto with = [&](const std::string& mesh, const std::string& exr) {
    return std::vector<std::string>{"--mesh", mesh, "--light", L, "--texels", q.dir.file(exr)};
  };
  const std::vector<Case> cases = {
      {with(q.quad, "no_order.exr"), {"no_order.exr", "prt.order"}},
      {with(q.quad, "no_units.exr"), {"no_units.exr", "prt.units"}},
      {with(q.quad, "order_string.exr"), {"order_string.exr", "prt.order", "string"}},
      {with(q.quad, "k8.exr"), {"k8.exr", "prt.coefficients_per_channel 8", "(prt.order + 1)^2 = 9"}},
      {with(q.quad, "channels.exr"), {"channels.exr", "R.T0", "prt.channels 3"}},
      {with(q.quad, "extra.exr"), {"extra.exr", "10 transport channels", "9"}},
      {with(q.dir.file("no_uv.obj"), "good.exr"), {"no_uv.obj", "no UV set 0", "good.exr"}},
      {with(q.quad, "uv1.exr"), {"quad.obj", "no UV set 1", "uv1.exr"}},
      {with(q.quad, "not.exr"), {"not.exr", "OpenEXR"}},
      {with(q.quad, "missing.exr"), {"missing.exr"}},
      {{"--mesh", q.quad, "--light", L, "--texels", q.dir.file("good.exr"), "--transport", q.dir.file("t.prtt")},
       {"--texels", "--transport"}},
      {{"--mesh", q.quad, "--light", L}, {"--transport", "--texels"}},
  };
  const std::vector<std::string> before = dir_entries(q.dir.path);
  for (const Case& c : cases) {
    RunResult r = render(concat(c.args, {"-o", q.dir.file("out.png")}));
    INFO(r.err);
    CHECK(r.exit_code == 1);
    CHECK(one_error_line(r, "prt-render"));
    for (const std::string& e : c.expect) CHECK(r.err.find(e) != std::string::npos);
    CHECK(dir_entries(q.dir.path) == before);
  }
  // The good file draws.
  RunResult r = render(concat(with(q.quad, "good.exr"), {"-o", q.dir.file("out.png")}));
  INFO(r.err);
  CHECK(r.exit_code == 0);
  CHECK(r.err.empty());
}

TEST_CASE("prt-render --texels: triangles without the UV set are drawn black with a warning", "[render][texels]") {
  // The quad and, in the same file, a triangle without vt in front of it (an occluder-only
  // mesh of a texel bake).
  QuadTexels q;
  write_file(q.quad, std::string(kQuadUvObj) + "v -0.5 -0.5 0.5\nv 0.5 -0.5 0.5\nv 0 0.5 0.5\nf 5 6 7\n");
  write_texel_exr(q.exr, 4, 4, 2, 1);
  write_light(q.dir.file("light.txt"), make_light(2, 0.3));
  RunResult r = render(concat({"--mesh", q.quad, "--light", q.dir.file("light.txt"), "--texels", q.exr, "--msaa", "1",
                               "-o", q.dir.file("out.png")},
                              kQuadView.args()));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.find("prt-render: warning: ") == 0);
  CHECK(r.err.find("1 of 3 triangles have no UV set 0") != std::string::npos);
  const Image im = read_png(q.dir.file("out.png"));
  const unsigned char* centre = im.at(im.w / 2, im.h / 2);  // on the triangle
  CHECK(int(centre[0]) + centre[1] + centre[2] == 0);
  const unsigned char* corner = im.at(im.w / 10, im.h / 10);  // the quad only
  CHECK(int(corner[0]) > 40);
}

// --- the WebGL page (prt-render --html) -----------------------------------------------------------
//
// The page is drawn by a real browser: Debian's chromium, headless, WebGL2 through ANGLE on
// SwiftShader (a CPU rasteriser), screenshots compared with prt-render's PNG of the same bake and
// camera. The browser cases carry the hidden tag [.webgl]: CTest runs them as one entry of their
// own, webgl_page (tests/CMakeLists.txt), which exits 77 (skipped) where chromium is missing.

namespace {

// chromium on PATH (or $PRT_CHROMIUM), else "".
std::string chromium_exe() {
  if (const char* e = std::getenv("PRT_CHROMIUM"); e && *e) return e;
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    const std::string cmd = std::string("command -v ") + name + " >/dev/null 2>&1";
    if (std::system(cmd.c_str()) == 0) return name;
  }
  return "";
}

struct PageShot {
  RunResult run;
  std::vector<std::string> console;  // the page's console messages, as chromium logs them
  bool drawn = false;                // "prt-webgl: first frame drawn" was logged
  std::vector<std::string> errors;   // console lines that say error or Uncaught
};

// Opens the page at `fragment` (#...) in a w x h window and writes its screenshot to png.
PageShot screenshot(const std::string& page, const std::string& fragment, int w, int h, const std::string& png) {
  TempDir profile("chromium-profile");
  PageShot s;
  // --no-sandbox: chromium refuses to run as root without it (CI containers); the page is ours.
  // A profile of its own, so that parallel runs do not meet in one.
  s.run = run_program(chromium_exe(),
                      {"--headless=new", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                       "--disable-dev-shm-usage", "--hide-scrollbars", "--user-data-dir=" + profile.path,
                       "--enable-logging=stderr", "--v=0", "--window-size=" + std::to_string(w) + "," + std::to_string(h),
                       "--screenshot=" + png, "file://" + fs::absolute(page).string() + "#" + fragment},
                      "timeout 90");
  std::istringstream lines(s.run.err);
  for (std::string line; std::getline(lines, line);) {
    if (line.find(":CONSOLE") == std::string::npos) continue;
    s.console.push_back(line);
    if (line.find("prt-webgl: first frame drawn") != std::string::npos) s.drawn = true;
    std::string lower = line;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (lower.find("error") != std::string::npos || lower.find("uncaught") != std::string::npos ||
        lower.find("gl_invalid") != std::string::npos || lower.find("\"webgl:") != std::string::npos)
      s.errors.push_back(line);
  }
  return s;
}

// The page must draw without a console error: the page's own ("prt-webgl: error: ..."), an
// uncaught exception, or WebGL's ("WebGL: INVALID_OPERATION ...", "GL_INVALID_...").
void require_clean(const PageShot& s) {
  INFO("chromium exit " << s.run.exit_code << "; console:\n" << [&] {
    std::string all;
    for (const auto& l : s.console) all += l + "\n";
    return all;
  }());
  REQUIRE(s.run.exit_code == 0);
  CHECK(s.errors.empty());
  REQUIRE(s.drawn);
}

struct PixelDiff {
  int covered_a = 0, covered_b = 0, both = 0;
  double mad = 0;       // mean absolute difference in 8-bit codes, over the channels of pixels covered in both
  double over2 = 0;     // fraction of those pixels with a channel more than 2 codes off
};

// Covered: a pixel that is not black (the clear colour) in the image.
PixelDiff diff_images(const Image& a, const Image& b) {
  PixelDiff d;
  REQUIRE(a.w == b.w);
  REQUIRE(a.h == b.h);
  long sum = 0, over = 0;
  for (int y = 0; y < a.h; ++y)
    for (int x = 0; x < a.w; ++x) {
      const unsigned char *p = a.at(x, y), *q = b.at(x, y);
      const bool ca = p[0] || p[1] || p[2], cb = q[0] || q[1] || q[2];
      d.covered_a += ca, d.covered_b += cb;
      if (!ca || !cb) continue;
      ++d.both;
      int worst = 0;
      for (int c = 0; c < 3; ++c) {
        const int e = std::abs(int(p[c]) - int(q[c]));
        sum += e, worst = std::max(worst, e);
      }
      over += worst > 2;
    }
  d.mad = d.both ? double(sum) / (3.0 * d.both) : 0;
  d.over2 = d.both ? double(over) / d.both : 0;
  return d;
}

// The bound: the two draw the same float sum, so where both rasterisers cover a pixel with the
// same triangle they agree within a code (the sum's float order and the int16 transport, a few
// hundredths of a code: HtmlQuantisation, docs/webgl.md, move a value across a rounding
// boundary at most); where they pick different triangles (a depth tie or an edge's pixel-centre
// rule at a silhouette over the mesh itself) they can differ by 100 codes, on well under 1% of
// the pixels. Measured on Mary at 256 x 256 (msaa off on both sides): MAD 0.13 codes (0.45% of
// the pixels more than 2 codes off), 0.03 with the background turned 70 degrees. 1 code of MAD and
// 2% of pixels leave room for another SwiftShader's rounding and still fail a wrong sign, a
// band swapped or a camera a pixel off (each gives MAD of several codes).
void check_close(const PixelDiff& d, const char* what) {
  INFO(what << ": covered " << d.covered_a << " (prt-render) and " << d.covered_b << " (page), both " << d.both
            << "; MAD " << d.mad << " codes, " << 100 * d.over2 << "% of pixels > 2 codes off");
  std::printf("webgl %s: MAD %.3f codes over %d pixels, %.2f%% > 2 codes off\n", what, d.mad, d.both, 100 * d.over2);
  CHECK(d.both > std::max(d.covered_a, d.covered_b) * 98 / 100);
  CHECK(d.mad < 1.0);
  CHECK(d.over2 < 0.02);
}

}  // namespace

TEST_CASE("prt-render --html: Mary in headless chromium matches prt-render, the three modes and a turned light", "[.webgl]") {
  if (chromium_exe().empty()) {
    std::printf("SKIPPED: no chromium on PATH (apt-get install chromium; make test installs it)\n");
    std::exit(77);
  }
  TempDir dir("webgl");
  const std::string mary = std::string(PRT_TEST_DATA) + "/games202/mary.obj";
  const std::string xml = std::string(PRT_TEST_DATA) + "/games202/prt.xml";
  for (const char* type : {"unshadowed", "shadowed", "interreflection"}) {
    // Few samples (noisy transport is as good a test as any); unshadowed is a closed form.
    std::vector<std::string> args = {"bake", xml, "--type", type, "-o", dir.file(type)};
    if (std::string(type) != "unshadowed") args.insert(args.end(), {"--samples", "64"});
    if (std::string(type) == "interreflection") args.insert(args.end(), {"--bounces", "1"});
    RunResult r = run_cli(args);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
  }
  const std::string light = dir.file("shadowed/light.txt");
  const std::vector<std::string> view = {"--mesh", mary, "--light", light, "--width", "256", "--height", "256",
                                         "--msaa", "1", "--exposure", "1.65"};
  RunResult page = render(concat(view, {"--mode", "unshadowed=" + dir.file("unshadowed/transport.txt"),
                                        "--mode", "shadowed=" + dir.file("shadowed/transport.txt"),
                                        "--mode", "interreflection=" + dir.file("interreflection/transport.prtt"),
                                        "--html", dir.file("mary.html")}));
  INFO(page.err);
  REQUIRE(page.exit_code == 0);
  const std::string html = read_file(dir.file("mary.html"));
  // Self-contained: nothing fetched from anywhere.
  CHECK(html.find("http://") == std::string::npos);
  CHECK(html.find("https://") == std::string::npos);
  CHECK(html.find(" src=") == std::string::npos);

  // Each mode against prt-render of its transport.
  for (const char* type : {"unshadowed", "shadowed", "interreflection"}) {
    const std::string t = dir.file(std::string(type) + (std::string(type) == "interreflection" ? "/transport.prtt" : "/transport.txt"));
    REQUIRE(render(concat(view, {"--transport", t, "-o", dir.file(std::string(type) + ".png")})).exit_code == 0);
    const std::string shot = dir.file(std::string(type) + "_page.png");
    const PageShot s = screenshot(dir.file("mary.html"), std::string("aa=0&ui=0&mode=") + type, 256, 256, shot);
    require_clean(s);
    check_close(diff_images(read_png(dir.file(std::string(type) + ".png")), read_png(shot)), type);
  }
  // Order 2 is drawn as the homework's mat3 attributes; path=buffer draws it through the
  // transport texture instead (prt-render --buffer): the same picture.
  {
    const PageShot s = screenshot(dir.file("mary.html"), "aa=0&ui=0&mode=shadowed&path=buffer", 256, 256,
                                  dir.file("shadowed_buffer.png"));
    require_clean(s);
    const Image buffer = read_png(dir.file("shadowed_buffer.png"));
    check_close(diff_images(read_png(dir.file("shadowed.png")), buffer), "shadowed, path=buffer");
    const PixelDiff d = diff_images(read_png(dir.file("shadowed_page.png")), buffer);
    CHECK(d.mad < 0.01);
  }

  // The light turned 70 degrees in the page (its own SH rotation) against prt rotate + prt-render,
  // with the background (the light's SH behind Mary), and the rotation's self-test.
  REQUIRE(run_cli({"rotate", light, "--axis", "0,1,0", "--angle", "70", "-o", dir.file("turned.txt")}).exit_code == 0);
  std::vector<std::string> turned = view;
  turned[3] = dir.file("turned.txt");
  REQUIRE(render(concat(turned, {"--transport", dir.file("shadowed/transport.txt"), "--background", "-o",
                                 dir.file("turned.png")}))
              .exit_code == 0);
  REQUIRE(render(concat(view, {"--transport", dir.file("shadowed/transport.txt"), "--background", "--html",
                               dir.file("bg.html")}))
              .exit_code == 0);
  const PageShot s = screenshot(dir.file("bg.html"), "aa=0&ui=0&rotate=70&selftest=1", 256, 256, dir.file("turned_page.png"));
  require_clean(s);
  const Image turned_page = read_png(dir.file("turned_page.png"));
  check_close(diff_images(read_png(dir.file("turned.png")), turned_page), "turned 70 degrees, background");
  // The turn is visible: against the unturned light the page is several codes off.
  REQUIRE(render(concat(view, {"--transport", dir.file("shadowed/transport.txt"), "--background", "-o",
                               dir.file("unturned.png")}))
              .exit_code == 0);
  CHECK(diff_images(read_png(dir.file("unturned.png")), turned_page).mad > 3);
  // The page's rotation against the SH basis, M(R) Y(w) = Y(R w), at orders 1 to 16.
  int selftests = 0;
  for (const std::string& line : s.console) {
    const size_t at = line.find("Y(R w)| = ");
    if (at == std::string::npos) continue;
    ++selftests;
    INFO(line);
    CHECK(std::stod(line.substr(at + 10)) < 1e-12);
  }
  CHECK(selftests == 5);
}

TEST_CASE("prt-render --html: three channels at orders 3 and 2 under an order-4 light in headless chromium", "[.webgl]") {
  if (chromium_exe().empty()) {
    std::printf("SKIPPED: no chromium on PATH (apt-get install chromium; make test installs it)\n");
    std::exit(77);
  }
  // The texture path of three channels (CHANNELS 3) at order 3, then order 2's mat3 attributes,
  // radiance units, the test scene and its camera.
  SceneFiles s;
  load_scene(s);
  write_light(s.dir.file("light.txt"), make_light(4));
  write_prtt(s, 3, 3, 0, s.dir.file("t.prtt"));
  const std::vector<std::string> args = concat({"--mesh", s.mesh, "--light", s.dir.file("light.txt"), "--transport",
                                                s.dir.file("t.prtt"), "--msaa", "1", "--rotate", "30"},
                                               kView.args());
  RunResult r = render(concat(args, {"-o", s.dir.file("ref.png"), "--html", s.dir.file("page.html")}));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const PageShot shot = screenshot(s.dir.file("page.html"), "aa=0&ui=0", kView.w, kView.h, s.dir.file("page.png"));
  require_clean(shot);
  const Image page = read_png(s.dir.file("page.png"));
  check_close(diff_images(read_png(s.dir.file("ref.png")), page), "3 channels, order 3, light order 4, turned 30");
  // And against the CPU reference directly (the clear pixels of test_render's other cases).
  double rot[9];
  REQUIRE(prt_rotation_axis_angle(0, 1, 0, 30, rot) == PRT_OK);
  const std::vector<double> light = make_light(4);
  std::vector<double> turned(light.size());
  REQUIRE(prt_sh_rotate(4, 3, rot, light.data(), turned.data()) == PRT_OK);
  const Compared c = compare(page, kView, reference(s, turned, 4, 3, 3, 1), kMargin);
  INFO(c.pixels << " pixels, max diff " << c.max_diff << ", mean " << c.mean());
  CHECK(c.pixels > kView.w * kView.h / 2);
  CHECK(c.max_diff <= 1);
  CHECK(c.mean() < 0.2);

  // A page error reaches the console, and the page says it did not draw: what require_clean
  // fails on.
  const PageShot bad = screenshot(s.dir.file("page.html"), "ui=0&mode=nosuch", kView.w, kView.h, s.dir.file("bad.png"));
  CHECK_FALSE(bad.drawn);
  REQUIRE(bad.errors.size() == 1);
  CHECK(bad.errors[0].find("prt-webgl: error: no mode nosuch (the page has t.prtt)") != std::string::npos);

  // Order 2 of three channels: three mat3 attributes (Mary's case below has path=buffer against
  // mat3; the texture path of three channels is the order-3 page above).
  write_prtt(s, 2, 3, 0, s.dir.file("t2.prtt"));
  const std::vector<std::string> args2 = concat({"--mesh", s.mesh, "--light", s.dir.file("light.txt"), "--transport",
                                                 s.dir.file("t2.prtt"), "--msaa", "1", "--rotate", "30"},
                                                kView.args());
  r = render(concat(args2, {"--html", s.dir.file("page2.html")}));
  REQUIRE(r.exit_code == 0);
  const Compared ref2 = [&] {
    const PageShot m = screenshot(s.dir.file("page2.html"), "aa=0&ui=0", kView.w, kView.h, s.dir.file("mat3.png"));
    require_clean(m);
    return compare(read_png(s.dir.file("mat3.png")), kView, reference(s, turned, 4, 2, 3, 1), kMargin);
  }();
  INFO("mat3, 3 channels: " << ref2.pixels << " pixels, max diff " << ref2.max_diff << ", mean " << ref2.mean());
  CHECK(ref2.pixels > kView.w * kView.h / 2);
  CHECK(ref2.max_diff <= 1);
  CHECK(ref2.mean() < 0.2);
}

TEST_CASE("prt-render --html: a texel bake drawn per fragment in headless chromium matches prt-render --texels", "[.webgl]") {
  if (chromium_exe().empty()) {
    std::printf("SKIPPED: no chromium on PATH (apt-get install chromium; make test installs it)\n");
    std::exit(77);
  }
  // The demo's texel scene (a floor of two triangles with a box and a sphere, one UV atlas),
  // unshadowed and shadowed per texel: two modes of one page, the second (the toggle through
  // #mode=) against prt-render --texels (the modes are Mary's case's subject, this one's is the
  // fragment sum).
  TempDir dir("webgl-texels");
  const std::string mesh = std::string(PRT_SOURCE_DIR) + "/data/scenes/texels/texels.obj";
  const std::string env = std::string(PRT_SOURCE_DIR) + "/data/env/studio.exr";
  for (const char* type : {"unshadowed", "shadowed"}) {
    std::vector<std::string> args = {"bake", "--mesh", mesh, "--env", env, "--type", type, "--texels", "96x96", "-o", dir.file(type)};
    if (std::string(type) == "shadowed") args.insert(args.end(), {"--samples", "64"});
    RunResult r = run_cli(args);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
  }
  const std::vector<std::string> view = {"--mesh", mesh, "--light", dir.file("shadowed/light.txt"), "--eye", "1.9,2.6,5.0",
                                         "--target", "0,0.3,0", "--fov", "40", "--exposure", "0.6", "--width", "256",
                                         "--height", "256", "--msaa", "1"};
  RunResult page = render(concat(view, {"--mode", "unshadowed=" + dir.file("unshadowed/transport_texels.exr"), "--mode",
                                        "shadowed=" + dir.file("shadowed/transport_texels.exr"), "--html",
                                        dir.file("texels.html")}));
  INFO(page.err);
  REQUIRE(page.exit_code == 0);
  for (const char* type : {"shadowed"}) {
    const std::string ref = dir.file(std::string(type) + ".png"), shot = dir.file(std::string(type) + "_page.png");
    REQUIRE(render(concat(view, {"--texels", dir.file(std::string(type) + "/transport_texels.exr"), "-o", ref})).exit_code == 0);
    const PageShot s = screenshot(dir.file("texels.html"), std::string("aa=0&ui=0&mode=") + type, 256, 256, shot);
    require_clean(s);
    check_close(diff_images(read_png(ref), read_png(shot)), (std::string("texels, ") + type).c_str());
  }
}

TEST_CASE("prt-render --html: the page's data, sizes and errors (no browser)", "[render]") {
  SceneFiles s;
  load_scene(s);
  write_light(s.dir.file("light.txt"), make_light(2));
  write_transport_txt(s, 2, s.dir.file("t.txt"));
  write_prtt(s, 2, 3, 0, s.dir.file("t.prtt"));
  const std::vector<std::string> base = {"--mesh", s.mesh, "--light", s.dir.file("light.txt")};
  // Only the page: no OpenGL context is needed, nothing else is written.
  RunResult r = render(concat(base, {"--mode", "geometric=" + s.dir.file("t.txt"), "--mode", "rgb=" + s.dir.file("t.prtt"),
                                     "--html", s.dir.file("page.html")}));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.empty());
  const std::string html = read_file(s.dir.file("page.html"));
  CHECK(html.rfind("<!doctype html>", 0) == 0);
  CHECK(html.find("{{PRT_") == std::string::npos);
  CHECK(html.find("\"name\":\"geometric\"") != std::string::npos);
  CHECK(html.find("\"name\":\"rgb\"") != std::string::npos);
  CHECK(html.find("\"indexType\":\"uint16\"") != std::string::npos);
  CHECK(html.find("\"lightOrder\":2") != std::string::npos);
  CHECK(dir_entries(s.dir.path) == std::vector<std::string>{"light.txt", "page.html", "scene.obj", "t.prtt", "t.txt"});

  auto fails = [&](const std::vector<std::string>& args, const std::string& says) {
    RunResult e = render(concat(base, args));
    INFO(e.err);
    CHECK(e.exit_code == 1);
    CHECK(one_error_line(e, "prt-render"));
    CHECK(e.err.find(says) != std::string::npos);
    CHECK_FALSE(file_exists(s.dir.file("bad.html")));
  };
  fails({"--mode", "a=" + s.dir.file("t.txt"), "-o", s.dir.file("bad.png")}, "--mode is for the page");
  fails({"--mode", "noequals", "--html", s.dir.file("bad.html")}, "expected NAME=FILE");
  fails({"--mode", "a=" + s.dir.file("t.txt"), "--mode", "a=" + s.dir.file("t.prtt"), "--html", s.dir.file("bad.html")},
        "--mode a is given twice");
  fails({"--transport", s.dir.file("t.txt"), "--mode", "a=" + s.dir.file("t.txt"), "--html", s.dir.file("bad.html")},
        "--mode replaces --transport");
  fails({"--mode", "a=" + s.dir.file("t.txt"), "--mode", "b=" + s.dir.file("missing.txt"), "--html", s.dir.file("bad.html")},
        s.dir.file("missing.txt"));
  fails({"--transport", s.dir.file("t.txt"), "--html", s.dir.file("no/such/dir/bad.html")}, "no/such/dir");
  // A texel mode and a vertex mode in one page.
  write_file(s.dir.file("t.exr"), "not an exr");
  fails({"--mode", "a=" + s.dir.file("t.txt"), "--mode", "b=" + s.dir.file("t.exr"), "--html", s.dir.file("bad.html")},
        s.dir.file("t.exr"));
}
