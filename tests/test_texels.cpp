// Transport per texel (prt_bake_texels, prt_transport_write_exr; lib/bake/texels.cpp, atlas.cpp).
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfIntAttribute.h>
#include <ImfStringAttribute.h>

#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <cstring>
#include <memory>
#include <thread>
#include <unistd.h>

#include <stb_image_write.h>
#include <fstream>

#include "bake/texels.hpp"
#include "io/texel_exr.hpp"
#include "transport/transport.hpp"
#include "context/context.hpp"
#include "scene/scene.hpp"
#include "sh/sh.hpp"
#include "support.hpp"

using namespace prt_test;

namespace {

// A mesh with UV set 0 (prt_mesh_desc.uv).
struct UvMesh {
  Builder b;
  std::vector<float> uv;
  prt_mesh_desc desc() const {
    prt_mesh_desc d = b.desc();
    d.uv = uv.empty() ? nullptr : uv.data();
    return d;
  }
};

// An n x n grid of vertices over the floor z = 0, normal +z, at x, y = (i + 0.5) / n: the texel
// centres of an n x n atlas whose UV is (x, y). With `chart_shift`, the cells right of the seam
// column n/2 - 1 are a second chart, their UVs moved right by chart_shift in u (the seam
// column's vertices twice: once per chart).
UvMesh floor_grid(int n, double chart_shift = 0) {
  UvMesh m;
  const int seam = n / 2 - 1;
  std::vector<uint32_t> left(size_t(n) * n), right(size_t(n) * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = (i + 0.5) / n, y = (j + 0.5) / n;
      const bool second = chart_shift != 0 && i > seam;
      left[size_t(j) * n + i] = right[size_t(j) * n + i] = m.b.vertex(x, y, 0, 0, 0, 1);
      m.uv.insert(m.uv.end(), {float(second ? x + chart_shift : x), float(y)});
      if (chart_shift != 0 && i == seam) {
        right[size_t(j) * n + i] = m.b.vertex(x, y, 0, 0, 0, 1);
        m.uv.insert(m.uv.end(), {float(x + chart_shift), float(y)});
      }
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const std::vector<uint32_t>& id = i >= seam ? right : left;
      auto at = [&](int a, int b) { return id[size_t(b) * n + size_t(a)]; };
      m.b.tri(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      m.b.tri(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  return m;
}

// A floor quad (0, 0, 0) to (w, h, 0), normal +z, each corner's UV uv(x, y) of its position.
UvMesh floor_quad(double w, double h, const std::function<std::array<float, 2>(float, float)>& uv) {
  UvMesh m;
  const double o[3] = {0, 0, 0}, u[3] = {w, 0, 0}, v[3] = {0, h, 0}, n[3] = {0, 0, 1};
  m.b.quad(o, u, v, n);
  for (size_t i = 0; i < m.b.p.size() / 3; ++i) {
    const std::array<float, 2> t = uv(m.b.p[3 * i], m.b.p[3 * i + 1]);
    m.uv.insert(m.uv.end(), {t[0], t[1]});
  }
  return m;
}

// A closed box [lo, hi], outward normals, no UVs.
Builder box(const double lo[3], const double hi[3]) {
  Builder b;
  const double d[3] = {hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]};
  const double ex[3] = {d[0], 0, 0}, ey[3] = {0, d[1], 0}, ez[3] = {0, 0, d[2]};
  const double top[3] = {lo[0], lo[1], hi[2]}, right[3] = {hi[0], lo[1], lo[2]}, back[3] = {lo[0], hi[1], lo[2]};
  const double nz[3] = {0, 0, 1}, mz[3] = {0, 0, -1}, nx[3] = {1, 0, 0}, mx[3] = {-1, 0, 0}, ny[3] = {0, 1, 0},
               my[3] = {0, -1, 0};
  b.quad(top, ex, ey, nz);
  b.quad(lo, ey, ex, mz);
  b.quad(right, ey, ez, nx);
  b.quad(lo, ez, ey, mx);
  b.quad(back, ez, ex, ny);
  b.quad(lo, ex, ez, my);
  return b;
}

prt_scene* scene_with(prt_context* ctx, const std::vector<prt_mesh_desc>& meshes) {
  prt_scene* s = nullptr;
  REQUIRE(prt_scene_create(ctx, &s) == PRT_OK);
  for (const prt_mesh_desc& m : meshes) REQUIRE(prt_scene_add_mesh(s, &m, nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(s) == PRT_OK);
  return s;
}

struct Texels {
  std::unique_ptr<prt_transport, void (*)(prt_transport*)> t{nullptr, prt_transport_destroy};
  prt_transport_info info = {sizeof(prt_transport_info)};
};

Texels bake_texels(prt_context* ctx, prt_scene* s, const prt_bake_desc& d, uint32_t w, uint32_t h, int gutter = 0) {
  prt_texel_desc td = {sizeof td};
  td.width = w, td.height = h, td.gutter = gutter;
  Texels out;
  prt_transport* t = nullptr;
  const prt_status st = prt_bake_texels(s, &d, &td, &t);
  INFO(prt_last_error(ctx));
  REQUIRE(st == PRT_OK);
  out.t.reset(t);
  REQUIRE(prt_transport_get(t, &out.info) == PRT_OK);
  return out;
}

std::vector<std::string> warnings(prt_context* ctx) {
  size_t n = 0;
  prt_context_warning_count(ctx, &n);
  std::vector<std::string> w;
  for (size_t i = 0; i < n; ++i) {
    const char* m = nullptr;
    prt_context_warning(ctx, i, &m);
    w.push_back(m);
  }
  return w;
}

// sum d^2 / sum (se_a^2 + se_b^2) over values: about 1 when two independent estimates differ
// only by their sampling error (each se unbiased: the hemisphere sampler's replicates).
double error_ratio(const std::vector<double>& d2, const std::vector<double>& var) {
  double a = 0, b = 0;
  for (size_t i = 0; i < d2.size(); ++i) a += d2[i], b += var[i];
  return a / b;
}

}  // namespace

TEST_CASE("An unoccluded plane's texels are the closed form", "[texels]") {
  Context ctx;
  // Corners (0,0) (2,0) (2,2) (0,2): UV = position / 2.
  const UvMesh quad = floor_quad(2, 2, [](float x, float y) { return std::array<float, 2>{x / 2, y / 2}; });
  prt_scene* s = scene_with(ctx, {quad.desc()});
  std::vector<double> y(9);
  prt::sh_eval_unit(2, 0, 0, 1, y.data());
  for (prt_transport_type type : {PRT_TRANSPORT_UNSHADOWED, PRT_TRANSPORT_SHADOWED}) {
    prt_bake_desc d = {sizeof d};
    d.order = 2, d.type = type, d.units = PRT_UNITS_GEOMETRIC, d.samples = 64;
    Texels t = bake_texels(ctx, s, d, 16, 8);
    REQUIRE(t.info.texel_width == 16);
    REQUIRE(t.info.texel_height == 8);
    REQUIRE(t.info.vertex_count == 16 * 8);
    REQUIRE(t.info.coverage != nullptr);
    for (size_t i = 0; i < 16 * 8; ++i) {
      REQUIRE(t.info.coverage[i] == 1.0f);  // the quad covers the whole atlas
      for (int l = 0, k = 0; l <= 2; ++l)
        for (int m = -l; m <= l; ++m, ++k)
          // The closed form A_l Y_lm(+z) in float: within 2 float ulps of ~1.
          REQUIRE(std::abs(t.info.data[9 * i + size_t(k)] - prt::clamped_cosine_band(l) * y[size_t(k)]) < 3e-7);
    }
  }
  prt_scene_destroy(s);
}

TEST_CASE("A rasterised texel takes the surface point at its centre", "[texels]") {
  Context ctx;
  // A floor of 2 triangles over [0, 4] x [0, 2] with UV (x/4, y/2): texel (x, y) of an 8 x 4
  // atlas is the point ((x + 0.5) / 2, 2 - (y + 0.5) / 2).
  const UvMesh quad = floor_quad(4, 2, [](float x, float y) { return std::array<float, 2>{x / 4, y / 2}; });
  prt_scene* s = scene_with(ctx, {quad.desc()});
  const prt::TexelPoints tp = prt::rasterize_texels(*s, 0, 8, 4);
  REQUIRE(tp.texel.size() == 32);  // every centre inside exactly one triangle: the diagonal's tie goes to one
  REQUIRE(tp.overlapped == 0);
  for (size_t i = 0; i < 32; ++i) {
    const double x = double(tp.texel[i] % 8), yy = double(tp.texel[i] / 8);
    CHECK(tp.inside[i] == 1);
    CHECK(std::abs(tp.positions[3 * i] - (x + 0.5) / 2) < 1e-6);
    CHECK(std::abs(tp.positions[3 * i + 1] - (2 - (yy + 0.5) / 2)) < 1e-6);
    CHECK(tp.positions[3 * i + 2] == 0.0f);
    CHECK(tp.normals[3 * i + 2] == 1.0f);
  }
  // A chart that covers no texel centre, [1.6, 2.4]^2 in texel space: the four texels it
  // overlaps take its nearest points, its corners.
  const UvMesh small = floor_quad(4, 2, [](float x, float y) {
    return std::array<float, 2>{0.4f + 0.2f * x / 4, 0.4f + 0.2f * y / 2};
  });
  prt_scene* s2 = scene_with(ctx, {small.desc()});
  const prt::TexelPoints sp = prt::rasterize_texels(*s2, 0, 4, 4);
  REQUIRE(sp.texel.size() == 4);
  const uint32_t texel[4] = {5, 6, 9, 10};  // (1, 1) (2, 1) (1, 2) (2, 2)
  const float corner[4][2] = {{0, 2}, {4, 2}, {0, 0}, {4, 0}};
  for (size_t i = 0; i < 4; ++i) {
    CHECK(sp.texel[i] == texel[i]);
    CHECK(sp.inside[i] == 0);
    CHECK(std::abs(sp.positions[3 * i] - corner[i][0]) < 1e-5);
    CHECK(std::abs(sp.positions[3 * i + 1] - corner[i][1]) < 1e-5);
  }
  prt_scene_destroy(s2);
  prt_scene_destroy(s);
}

TEST_CASE("A floor under a box: texels match a per-vertex bake at the same points", "[texels]") {
  Context ctx;
  const int n = 24;
  UvMesh floor = floor_grid(n);
  const double lo[3] = {0.3, 0.3, 0.15}, hi[3] = {0.7, 0.7, 0.45};
  Builder occluder = box(lo, hi);
  prt_scene* s = scene_with(ctx, {floor.desc(), occluder.desc()});
  for (prt_transport_type type : {PRT_TRANSPORT_SHADOWED, PRT_TRANSPORT_INTERREFLECTED}) {
    DYNAMIC_SECTION("type " << int(type)) {
      prt_bake_desc d = {sizeof d};
      d.order = 2, d.type = type, d.samples = 256, d.sampler = PRT_SAMPLER_HEMISPHERE, d.bounces = 1;
      d.albedo[0] = d.albedo[1] = d.albedo[2] = 0.8f;
      Texels t = bake_texels(ctx, s, d, n, n);
      prt_transport* v = nullptr;
      REQUIRE(prt_bake(s, &d, &v) == PRT_OK);
      prt_transport_info vi = {sizeof vi};
      REQUIRE(prt_transport_get(v, &vi) == PRT_OK);
      REQUIRE(vi.channels == t.info.channels);
      const size_t row = size_t(vi.channels) * 9;
      std::vector<double> d2, var;
      double shadowed = 0;
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const size_t vert = size_t(j) * n + size_t(i);            // the grid vertex at (i, j)
          const size_t texel = size_t(n - 1 - j) * n + size_t(i);  // its texel (row 0 at the top, v = 1)
          REQUIRE(t.info.coverage[texel] == 1.0f);
          for (size_t k = 0; k < row; ++k) {
            const double a = t.info.data[texel * row + k], b = vi.data[vert * row + k];
            d2.push_back((a - b) * (a - b));
            var.push_back(double(t.info.std_error[texel * row + k]) * t.info.std_error[texel * row + k] +
                          double(vi.std_error[vert * row + k]) * vi.std_error[vert * row + k]);
          }
          shadowed += vi.std_error[vert * row] > 0;
        }
      REQUIRE(shadowed > n * n / 4);  // the box occludes much of the floor: a real test of visibility
      // Independent estimates (texel points are seeded as extra vertices) of the same values at
      // the same points: the mean squared difference is the sum of their variances (ratio ~1;
      // the replicates' variance estimates over 576 x 9 values leave it within 0.6..1.6).
      const double r = error_ratio(d2, var);
      CAPTURE(r);
      CHECK(r > 0.6);
      CHECK(r < 1.6);
      prt_transport_destroy(v);
    }
  }
  prt_scene_destroy(s);
}

TEST_CASE("No seam across a UV chart border beyond the Monte Carlo error", "[texels]") {
  Context ctx;
  // The floor in two charts: columns up to the seam x = (n/2 - 0.5)/n at their own u, the rest
  // moved right by 1 in u, then u halved (a 2n-texel-wide atlas keeps both, n texels apart): the seam is baked twice, once per
  // chart, at the same points.
  const int n = 16;
  UvMesh floor = floor_grid(n, 1.0);
  for (size_t i = 0; i < floor.uv.size(); i += 2) floor.uv[i] *= 0.5f;  // u in [0, 1]: the atlas is 2n wide
  const double lo[3] = {0.35, 0.2, 0.1}, hi[3] = {0.65, 0.8, 0.4};
  Builder occluder = box(lo, hi);
  prt_scene* s = scene_with(ctx, {floor.desc(), occluder.desc()});
  prt_bake_desc d = {sizeof d};
  d.order = 2, d.type = PRT_TRANSPORT_SHADOWED, d.samples = 512, d.sampler = PRT_SAMPLER_HEMISPHERE;
  Texels t = bake_texels(ctx, s, d, 2 * n, n, PRT_GUTTER_NONE);
  const size_t W = 2 * n;
  const int seam = n / 2 - 1;  // the grid column of the seam; chart 2's copy is n texels right
  std::vector<double> d2, var;
  for (int y = 0; y < n; ++y) {
    const size_t a = size_t(y) * W + size_t(seam), b = size_t(y) * W + size_t(seam + n);
    REQUIRE(t.info.coverage[a] == 1.0f);
    REQUIRE(t.info.coverage[b] == 1.0f);
    for (size_t k = 0; k < 9; ++k) {
      const double x = t.info.data[a * 9 + k], z = t.info.data[b * 9 + k];
      d2.push_back((x - z) * (x - z));
      var.push_back(double(t.info.std_error[a * 9 + k]) * t.info.std_error[a * 9 + k] +
                    double(t.info.std_error[b * 9 + k]) * t.info.std_error[b * 9 + k]);
    }
  }
  // Baked at the same points, the two sides' texels are independent estimates of the same
  // values (their squared differences would average their summed variances: ratio ~1); the
  // seam's stitch (stitch_seams) then makes them agree, far inside their sampling error.
  const double r = error_ratio(d2, var);
  CAPTURE(r);
  CHECK(r < 0.05);
  // Between the charts, nothing: texels of neither chart are empty without a gutter.
  for (int y = 0; y < n; ++y) CHECK(t.info.coverage[size_t(y) * W + size_t(seam + 2)] == 0.0f);
  prt_scene_destroy(s);
}

namespace {

// A plane of texels: texel coordinates (X, Y) of a 32 x 32 atlas (centres at i + 0.5) to the
// world, and the plane's normal.
struct TexelPlane {
  double o[3], dx[3], dy[3], n[3];
  std::array<double, 3> at(double X, double Y) const {
    return {o[0] + X * dx[0] + Y * dy[0], o[1] + X * dx[1] + Y * dy[1], o[2] + X * dx[2] + Y * dy[2]};
  }
};

// Texels beside contact lines against the surface there: at each texel point (X, Y) (just
// outside an occluder's side), the bilinear sample of T0 over the atlas (as an engine filters
// it: plain bilinear, the gutter's texels included) is no darker than a per-vertex bake of the
// same point, beyond 4 standard errors of their difference (each value's own replicate error;
// the filtered one's error from its four texels' with the bilinear weights). The surface gets
// darker towards the contact, and the texels are beside it, so the filtered value is, if
// anything, brighter; a fully occluded texel under the occluder (the defect) halves it.
void check_contact(prt_context* ctx, const prt_bake_desc& d, const Texels& t, const TexelPlane& pl,
                   const std::vector<prt_mesh_desc>& occluders, const std::vector<std::array<double, 2>>& points) {
  const int W = 32;
  // The reference: a tiny triangle at each point (its first vertex there), with the occluders.
  Builder ref;
  for (const auto& q : points) {
    const auto p = pl.at(q[0], q[1]);
    const uint32_t a = ref.vertex(p[0], p[1], p[2], pl.n[0], pl.n[1], pl.n[2]);
    const uint32_t b = ref.vertex(p[0] + 1e-5 * pl.dx[0] / std::abs(pl.dx[0] + pl.dx[1] + pl.dx[2]), p[1] + 1e-5 * pl.dx[1] / std::abs(pl.dx[0] + pl.dx[1] + pl.dx[2]),
                                  p[2] + 1e-5 * pl.dx[2] / std::abs(pl.dx[0] + pl.dx[1] + pl.dx[2]), pl.n[0], pl.n[1], pl.n[2]);
    const uint32_t c = ref.vertex(p[0] + 1e-5 * pl.dy[0] / std::abs(pl.dy[0] + pl.dy[1] + pl.dy[2]), p[1] + 1e-5 * pl.dy[1] / std::abs(pl.dy[0] + pl.dy[1] + pl.dy[2]),
                                  p[2] + 1e-5 * pl.dy[2] / std::abs(pl.dy[0] + pl.dy[1] + pl.dy[2]), pl.n[0], pl.n[1], pl.n[2]);
    ref.tri(a, b, c);
  }
  std::vector<prt_mesh_desc> meshes = occluders;
  meshes.push_back(ref.desc());
  prt_scene* rs = scene_with(ctx, meshes);
  prt_transport* v = nullptr;
  REQUIRE(prt_bake(rs, &d, &v) == PRT_OK);
  prt_transport_info vi = {sizeof vi};
  REQUIRE(prt_transport_get(v, &vi) == PRT_OK);
  REQUIRE(vi.channels == 1);
  REQUIRE(t.info.channels == 1);
  size_t first = 0;  // the reference vertices come after the occluders'
  for (size_t m = 0; m + 1 < meshes.size(); ++m) first += meshes[m].vertex_count;
  for (size_t k = 0; k < points.size(); ++k) {
    const double X = points[k][0] - 0.5, Y = points[k][1] - 0.5;
    const int i0 = int(std::floor(X)), j0 = int(std::floor(Y));
    const double fx = X - i0, fy = Y - j0;
    double f = 0, fvar = 0;
    for (int dj = 0; dj < 2; ++dj)
      for (int di = 0; di < 2; ++di) {
        const int i = std::clamp(i0 + di, 0, W - 1), j = std::clamp(j0 + dj, 0, W - 1);
        const double w = (di ? fx : 1 - fx) * (dj ? fy : 1 - fy);
        const size_t at = size_t(j) * W + size_t(i);
        f += w * t.info.data[at * 9];
        fvar += w * w * double(t.info.std_error[at * 9]) * t.info.std_error[at * 9];
      }
    const size_t r = (first + 3 * k) * 9;
    const double ref_v = vi.data[r], se = std::sqrt(fvar + double(vi.std_error[r]) * vi.std_error[r]);
    CAPTURE(points[k][0], points[k][1], f, ref_v, se);
    REQUIRE(ref_v > 0.05);  // a lit point: the check has something to lose
    CHECK(f > ref_v - 4 * se);
  }
  prt_transport_destroy(v);
  prt_scene_destroy(rs);
}

}  // namespace

TEST_CASE("Texels inside or behind geometry move out or go to the gutter: no dark line at contacts", "[texels]") {
  Context ctx;
  prt_bake_desc d = {sizeof d};
  d.order = 2, d.type = PRT_TRANSPORT_SHADOWED, d.samples = 256, d.sampler = PRT_SAMPLER_HEMISPHERE;
  const int W = 32;
  const double T = 1.0 / W;  // a texel
  // The floor [0, 1]^2 at z = 0, UV = (x, y): texel X = 32 x, Y = 32 (1 - y).
  UvMesh floor = floor_quad(1, 1, [](float x, float y) { return std::array<float, 2>{x, y}; });
  const TexelPlane floor_plane{{0, 1, 0}, {T, 0, 0}, {0, -T, 0}, {0, 0, 1}};
  auto stats_of = [](const Texels& t) {
    prt_bake_stats st = {sizeof st};
    REQUIRE(prt_transport_stats(t.t.get(), &st) == PRT_OK);
    return st;
  };
  SECTION("a box standing on a floor") {
    // Its sides at X = 8.3 and 15.6, Y = 16.4 and 23.7: centres 8.5 .. 15.5 each way are
    // under it (8 x 8); the ring of them within half a texel of a side (0.2 or 0.1) moves out,
    // the 6 x 6 inside are dropped.
    const double lo[3] = {8.3 * T, 1 - 23.7 * T, 0}, hi[3] = {15.6 * T, 1 - 16.4 * T, 0.25};
    Builder b = box(lo, hi);
    prt_scene* s = scene_with(ctx, {floor.desc(), b.desc()});
    Texels bare = bake_texels(ctx, s, d, W, W, PRT_GUTTER_NONE);
    const prt_bake_stats st = stats_of(bare);
    CHECK(st.texels_moved == 28);
    CHECK(st.texels_invalid == 36);
    CHECK(st.vertices == size_t(W * W - 36));
    for (int j = 16; j < 24; ++j)
      for (int i = 8; i < 16; ++i) {
        const bool ring = i == 8 || i == 15 || j == 16 || j == 23;
        CHECK(bare.info.coverage[size_t(j) * W + size_t(i)] == (ring ? 1.0f : 0.0f));
      }
    Texels t = bake_texels(ctx, s, d, W, W, 4);
    std::vector<std::array<double, 2>> edge;
    for (int k = 0; k < 8; ++k) {
      edge.push_back({8.3 - 0.02, 16.5 + k}), edge.push_back({15.6 + 0.02, 16.5 + k});
      edge.push_back({8.5 + k, 16.4 - 0.02}), edge.push_back({8.5 + k, 23.7 + 0.02});
    }
    check_contact(ctx, d, t, floor_plane, {b.desc()}, edge);
    prt_scene_destroy(s);
  }
  SECTION("a wall through a plane") {
    // A closed wall from below the plane to above it, X 12.2 .. 14.7, past the plane in y:
    // columns 12 and 14 of every row move out (0.3 and 0.2 from a side), column 13 is dropped.
    const double lo[3] = {12.2 * T, -0.1, -0.2}, hi[3] = {14.7 * T, 1.1, 0.5};
    Builder b = box(lo, hi);
    prt_scene* s = scene_with(ctx, {floor.desc(), b.desc()});
    Texels t = bake_texels(ctx, s, d, W, W, 4);
    const prt_bake_stats st = stats_of(t);
    CHECK(st.texels_moved == 64);
    CHECK(st.texels_invalid == 32);
    std::vector<std::array<double, 2>> edge;
    for (int k = 4; k < 28; k += 3) edge.push_back({12.2 - 0.02, 0.5 + k}), edge.push_back({14.7 + 0.02, 0.5 + k});
    check_contact(ctx, d, t, floor_plane, {b.desc()}, edge);
    prt_scene_destroy(s);
  }
  SECTION("a thin shelf against a wall") {
    // The wall: x in [0, 1], z in [0, 1] at y = 0, facing -y, UV = (x, z). The shelf, a third
    // of a texel thick (rows Y 15.35 .. 15.7), X 6.4 .. 25.6, into the wall by 0.02: the 20
    // texels of row 15 it covers move out (above or below it, or past its ends), none dropped.
    UvMesh wall;
    const double o[3] = {0, 0, 0}, u[3] = {1, 0, 0}, v[3] = {0, 0, 1}, n[3] = {0, -1, 0};
    wall.b.quad(o, u, v, n);
    for (size_t i = 0; i < wall.b.p.size() / 3; ++i) wall.uv.insert(wall.uv.end(), {wall.b.p[3 * i], wall.b.p[3 * i + 2]});
    const double lo[3] = {6.4 * T, -0.3, 1 - 15.7 * T}, hi[3] = {25.6 * T, 0.02, 1 - 15.35 * T};
    Builder b = box(lo, hi);
    prt_scene* s = scene_with(ctx, {wall.desc(), b.desc()});
    Texels t = bake_texels(ctx, s, d, W, W, 4);
    const prt_bake_stats st = stats_of(t);
    CHECK(st.texels_moved == 20);
    CHECK(st.texels_invalid == 0);
    const TexelPlane wall_plane{{0, 0, 1}, {T, 0, 0}, {0, 0, -T}, {0, -1, 0}};
    std::vector<std::array<double, 2>> edge;
    for (int k = 7; k < 25; k += 2) edge.push_back({0.5 + k, 15.35 - 0.02}), edge.push_back({0.5 + k, 15.7 + 0.02});
    check_contact(ctx, d, t, wall_plane, {b.desc()}, edge);
    prt_scene_destroy(s);
  }
}

TEST_CASE("A glTF baseColorTexture is sampled at each texel's point: a checker on a plane in closed form",
          "[texels][gltf]") {
  // The unit plane z = 0 (normal +z), TEXCOORD_0 = (x, y), baseColorFactor (0.5, 1, 1), and a
  // 4 x 4 checker texture of two sRGB colours. An 8 x 8 atlas puts each texel's point at glTF UV
  // ((i + 0.5) / 8, (j + 0.5) / 8) (texel row j is glTF's v, as the atlas is (u, 1 - v) of
  // OBJ's v up): a quarter texel of the texture off its texels' centres. Unshadowed in radiance
  // units, each texel is rho / pi x A_0 Y_00 = rho Y_00 in T0, rho the factor times the texture
  // there: under NEAREST the checker cell (i / 2, j / 2); under LINEAR the bilinear mix of the
  // decoded texels, weights 3/4 and 1/4 each way (clamped at the border).
  prt_test::TempDir dir("texels_checker");
  const unsigned char c0[3] = {200, 60, 30}, c1[3] = {40, 160, 220};
  unsigned char px[4 * 4 * 3];
  for (int b = 0; b < 4; ++b)
    for (int a = 0; a < 4; ++a) std::memcpy(&px[3 * (4 * b + a)], (a + b) % 2 ? c1 : c0, 3);
  REQUIRE(stbi_write_png(dir.file("checker.png").c_str(), 4, 4, 3, px, 12) != 0);
  const float buf[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0,   // POSITION
                       0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1,   // NORMAL
                       0, 0, 1, 0, 1, 1, 0, 1};              // TEXCOORD_0
  const uint32_t idx[] = {0, 1, 2, 0, 2, 3};
  {
    std::ofstream bin(dir.file("plane.bin"), std::ios::binary);
    bin.write(reinterpret_cast<const char*>(buf), sizeof buf);
    bin.write(reinterpret_cast<const char*>(idx), sizeof idx);
  }
  auto decode = [](double c) { c /= 255.0; return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); };
  const double factor[3] = {0.5, 1, 1};
  for (const char* filter : {"9728", "9729"}) {  // NEAREST, LINEAR
    INFO("magFilter " << filter);
    const bool nearest = std::string(filter) == "9728";
    {
      std::ofstream g(dir.file("plane.gltf"));
      g << R"({"asset":{"version":"2.0"},"buffers":[{"uri":"plane.bin","byteLength":152}],)"
        << R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":48},)"
        << R"({"buffer":0,"byteOffset":96,"byteLength":32},{"buffer":0,"byteOffset":128,"byteLength":24}],)"
        << R"("accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},)"
        << R"({"bufferView":1,"componentType":5126,"count":4,"type":"VEC3"},{"bufferView":2,"componentType":5126,"count":4,"type":"VEC2"},)"
        << R"({"bufferView":3,"componentType":5125,"count":6,"type":"SCALAR"}],)"
        << R"("meshes":[{"primitives":[{"attributes":{"POSITION":0,"NORMAL":1,"TEXCOORD_0":2},"indices":3,"material":0}]}],)"
        << R"("materials":[{"pbrMetallicRoughness":{"baseColorFactor":[0.5,1,1,1],"baseColorTexture":{"index":0}}}],)"
        << R"("textures":[{"source":0,"sampler":0}],"images":[{"uri":"checker.png"}],)"
        << R"("samplers":[{"magFilter":)" << filter << R"(,"wrapS":33071,"wrapT":33071}],)"
        << R"("nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})";
    }
    Context ctx;
    prt_scene* s = nullptr;
    REQUIRE(prt_scene_create(ctx, &s) == PRT_OK);
    INFO(prt_last_error(ctx));
    REQUIRE(prt_scene_load_mesh(s, dir.file("plane.gltf").c_str(), nullptr) == PRT_OK);
    REQUIRE(prt_scene_commit(s) == PRT_OK);
    prt_bake_desc d = {sizeof d};
    d.order = 1, d.type = PRT_TRANSPORT_UNSHADOWED, d.units = PRT_UNITS_RADIANCE;
    Texels t = bake_texels(ctx, s, d, 8, 8, PRT_GUTTER_NONE);
    REQUIRE(t.info.channels == 3);
    // The decoded texel (a, b) of the texture, channel k (clamped to the border).
    auto tex = [&](int a, int b, int k) {
      a = std::clamp(a, 0, 3), b = std::clamp(b, 0, 3);
      return decode(((a + b) % 2 ? c1 : c0)[k]);
    };
    const double y00 = 0.28209479177387814;
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i) {
        REQUIRE(t.info.coverage[size_t(j) * 8 + size_t(i)] == 1.0f);
        for (int k = 0; k < 3; ++k) {
          double rho;
          if (nearest) {
            rho = tex(i / 2, j / 2, k);
          } else {
            const double x = (i + 0.5) / 2 - 0.5, y = (j + 0.5) / 2 - 0.5;
            const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
            const double ax = x - x0, ay = y - y0;
            rho = (1 - ay) * ((1 - ax) * tex(x0, y0, k) + ax * tex(x0 + 1, y0, k)) +
                  ay * ((1 - ax) * tex(x0, y0 + 1, k) + ax * tex(x0 + 1, y0 + 1, k));
          }
          const double want = factor[k] * rho * y00;
          // float32 storage: within a few ulps of the closed form.
          CAPTURE(i, j, k);
          CHECK(t.info.data[(size_t(j) * 8 + size_t(i)) * 12 + size_t(k) * 4] == Approx(want).epsilon(1e-5));
        }
      }
    prt_scene_destroy(s);
  }
}

TEST_CASE("UV seams are stitched: the two sides' bilinear samples agree along them", "[texels]") {
  Context ctx;
  // The floor in two charts (floor_grid's), the second's UVs moved right by 1 + 0.37 texel and
  // u halved (a 2n-wide atlas): along the seam column the two sides' texels are baked at points
  // 0.37 texel apart, so under a box's shadow their bilinear samples along the seam differ.
  const int n = 16;
  UvMesh floor = floor_grid(n, 1.0 + 0.37 / (2.0 * n) * 2.0);
  for (size_t i = 0; i < floor.uv.size(); i += 2) floor.uv[i] *= 0.5f;
  const double lo[3] = {0.3, 0.2, 0.05}, hi[3] = {0.6, 0.8, 0.3};
  Builder occluder = box(lo, hi);
  prt_scene* s = scene_with(ctx, {floor.desc(), occluder.desc()});
  prt_bake_desc d = {sizeof d};
  d.order = 2, d.type = PRT_TRANSPORT_SHADOWED, d.samples = 256, d.sampler = PRT_SAMPLER_HEMISPHERE;
  Texels t = bake_texels(ctx, s, d, 2 * n, n, 4);
  prt_bake_stats st = {sizeof st};
  REQUIRE(prt_transport_stats(t.t.get(), &st) == PRT_OK);
  CHECK(st.seams == size_t(n - 1));  // the seam column's edges between its n vertices
  // The largest jump of T0 along the seam, measured here from the image (3 samples a texel, as
  // the stitch does): what the stats say after, and far below what they say before (0.37
  // texel of the shadow's gradient plus both sides' Monte Carlo error).
  const size_t W = 2 * n;
  auto bilinear = [&](double x, double y) {
    const double X = x - 0.5, Y = y - 0.5;
    const int i0 = int(std::floor(X)), j0 = int(std::floor(Y));
    double v = 0;
    for (int dj = 0; dj < 2; ++dj)
      for (int di = 0; di < 2; ++di) {
        const int i = std::clamp(i0 + di, 0, int(W) - 1), j = std::clamp(j0 + dj, 0, n - 1);
        v += (di ? X - i0 : 1 - (X - i0)) * (dj ? Y - j0 : 1 - (Y - j0)) * t.info.data[(size_t(j) * W + size_t(i)) * 9];
      }
    return v;
  };
  const int seam = n / 2 - 1;
  const double xa = (seam + 0.5) * 0.5 * 2 * n / n, shift = (1.0 + 0.37 / n) * 0.5 * 2 * n;  // texel x of the seam, chart 2's offset
  double worst = 0;
  for (int k = 0; k < 3 * (n - 1); ++k) {
    const double y = 0.5 + (k + 0.5) / 3.0;  // texel y along the seam (v = (j + 0.5) / n at the vertices)
    worst = std::max(worst, std::abs(bilinear(xa, y) - bilinear(xa + shift, y)));
  }
  CAPTURE(st.seam_jump_before, st.seam_jump_after, worst);
  CHECK(st.seam_jump_before > 0);
  CHECK(st.seam_jump_after < 0.02 * st.seam_jump_before);
  CHECK(worst < 0.05 * st.seam_jump_before);
  prt_scene_destroy(s);
}

TEST_CASE("Gutters fill the rings around the charts and nothing else", "[texels]") {
  Context ctx;
  // The chart covers texels [8, 16) x [8, 16) of a 32 x 32 atlas.
  const UvMesh quad = floor_quad(1, 1, [](float x, float y) { return std::array<float, 2>{0.25f + 0.25f * x, 0.5f + 0.25f * y}; });
  prt_scene* s = scene_with(ctx, {quad.desc()});
  prt_bake_desc d = {sizeof d};
  d.order = 1;
  for (int gutter : {PRT_GUTTER_NONE, 0, 2}) {
    const int rings = gutter == PRT_GUTTER_NONE ? 0 : gutter == 0 ? 4 : gutter;
    Texels t = bake_texels(ctx, s, d, 32, 32, gutter);
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        const size_t i = size_t(y) * 32 + size_t(x);
        const int dist = std::max({8 - x, x - 15, 8 - y, y - 15, 0});  // Chebyshev distance to the chart
        const float want = dist == 0 ? 1.0f : dist <= rings ? 0.5f : 0.0f;
        CAPTURE(gutter, x, y);
        REQUIRE(t.info.coverage[i] == want);
        // A flat chart has one value everywhere: the gutter copies it (the mean of equal values).
        if (want > 0) REQUIRE(t.info.data[4 * i] == t.info.data[4 * (12 * 32 + 12)]);
        else REQUIRE(t.info.data[4 * i] == 0.0f);
      }
  }
  prt_scene_destroy(s);
}

TEST_CASE("Overlapping UV charts are a warning with the texel count", "[texels]") {
  Context ctx;
  UvMesh two;
  const double o[3] = {0, 0, 0}, o2[3] = {3, 0, 0}, u[3] = {1, 0, 0}, v[3] = {0, 1, 0}, n[3] = {0, 0, 1};
  two.b.quad(o, u, v, n);
  two.b.quad(o2, u, v, n);
  for (size_t i = 0; i < two.b.p.size() / 3; ++i) {
    const float x = two.b.p[3 * i] >= 3 ? two.b.p[3 * i] - 3 : two.b.p[3 * i];
    two.uv.insert(two.uv.end(), {x, two.b.p[3 * i + 1]});  // both quads on the whole atlas
  }
  prt_scene* s = scene_with(ctx, {two.desc()});
  prt_bake_desc d = {sizeof d};
  d.order = 1;
  Texels t = bake_texels(ctx, s, d, 16, 16);
  const std::vector<std::string> w = warnings(ctx);
  REQUIRE(w.size() == 1);
  CHECK(w[0].find("256 texels have their centre in two or more triangles") != std::string::npos);
  prt_scene_destroy(s);
}

TEST_CASE("Texel bakes are deterministic over thread counts and write an EXR that reads back", "[texels]") {
  TempDir dir("texels_exr");
  UvMesh floor = floor_grid(12);
  const double lo[3] = {0.3, 0.3, 0.1}, hi[3] = {0.6, 0.6, 0.3};
  Builder occluder = box(lo, hi);
  std::vector<float> first;
  for (int threads : {1, 2}) {
    prt_context_desc cd = {sizeof cd};
    cd.threads = threads;
    prt_context* ctx = nullptr;
    REQUIRE(prt_context_create(&cd, &ctx) == PRT_OK);
    prt_scene* s = scene_with(ctx, {floor.desc(), occluder.desc()});
    prt_bake_desc d = {sizeof d};
    d.order = 2, d.type = PRT_TRANSPORT_SHADOWED, d.samples = 64;
    d.albedo[0] = 0.5f, d.albedo[1] = 0.25f, d.albedo[2] = 1.0f;  // three channels in radiance units
    Texels t = bake_texels(ctx, s, d, 12, 12);
    REQUIRE(t.info.channels == 3);
    const std::vector<float> data(t.info.data, t.info.data + 12 * 12 * 27);
    if (first.empty()) {
      first = data;
      REQUIRE(prt_transport_write_exr(ctx, t.t.get(), dir.file("t.exr").c_str()) == PRT_OK);
      Imf::InputFile in(dir.file("t.exr").c_str());
      const Imf::Header& h = in.header();
      CHECK(h.typedAttribute<Imf::IntAttribute>("prt.order").value() == 2);
      CHECK(h.typedAttribute<Imf::IntAttribute>("prt.channels").value() == 3);
      CHECK(h.typedAttribute<Imf::StringAttribute>("prt.units").value() == "radiance");
      CHECK(h.typedAttribute<Imf::StringAttribute>("prt.type").value() == "shadowed");
      int channels = 0;
      for (auto it = h.channels().begin(); it != h.channels().end(); ++it) ++channels;
      REQUIRE(channels == 28);  // R.T0..R.T8, G.T0.., B.T0.., coverage
      std::vector<float> px(12 * 12), cov(12 * 12);
      Imf::FrameBuffer fb;
      fb.insert("G.T4", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(px.data()), sizeof(float), 12 * sizeof(float)));
      fb.insert("coverage", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(cov.data()), sizeof(float), 12 * sizeof(float)));
      in.setFrameBuffer(fb);
      in.readPixels(0, 11);
      for (size_t i = 0; i < 144; ++i) {
        REQUIRE(std::memcmp(&px[i], &t.info.data[27 * i + 9 + 4], 4) == 0);  // bit for bit
        REQUIRE(cov[i] == t.info.coverage[i]);
      }
    } else {
      REQUIRE(std::memcmp(first.data(), data.data(), data.size() * 4) == 0);
    }
    prt_scene_destroy(s);
    prt_context_destroy(ctx);
  }
}

TEST_CASE("The texel EXR goes out chunk by chunk: the same bytes to a file, a pipe and memory", "[texels]") {
  // A transport of 150 x 131 texels (three blocks of writePixels, ten ZIP chunks of the last
  // one partial), its values and coverage a fixed pattern.
  TempDir dir("texels_stream");
  prt_transport t;
  t.order = 1, t.channels = 3, t.units = PRT_UNITS_RADIANCE, t.type = PRT_TRANSPORT_SHADOWED;
  t.texel_width = 150, t.texel_height = 131, t.vertex_count = 150 * 131, t.uv_set = 0, t.gutter = 4;
  t.data.resize(t.vertex_count * 12);
  t.coverage.resize(t.vertex_count);
  for (size_t i = 0; i < t.data.size(); ++i) t.data[i] = float(std::sin(0.37 * double(i)) * 3);
  for (size_t i = 0; i < t.coverage.size(); ++i) t.coverage[i] = i % 7 == 0 ? 0.0f : i % 5 == 0 ? 0.5f : 1.0f;
  const std::string memory = prt::texel_exr_bytes(t);
  // A file (through its temporary, whose table of offsets is patched in at the end).
  prt::write_texel_exr(dir.file("t.exr"), t);
  CHECK(read_file(dir.file("t.exr")) == memory);
  prt::write_texel_exr(dir.file("t2.exr"), t, 2);  // on OpenEXR's pool: the same bytes
  CHECK(read_file(dir.file("t2.exr")) == memory);
  // A pipe, which cannot seek back: made in memory, then written.
  int fd[2];
  REQUIRE(pipe(fd) == 0);
  std::string piped;
  std::thread reader([&] {
    char buf[65536];
    for (ssize_t n; (n = read(fd[0], buf, sizeof buf)) > 0;) piped.append(buf, size_t(n));
  });
  prt::write_texel_exr("/dev/fd/" + std::to_string(fd[1]), t);
  close(fd[1]);
  reader.join();
  close(fd[0]);
  CHECK(piped == memory);
  // And it reads back bit for bit.
  const auto back = prt::read_texel_exr(dir.file("t.exr"));
  REQUIRE(back->data.size() == t.data.size());
  CHECK(std::memcmp(back->data.data(), t.data.data(), t.data.size() * 4) == 0);
  CHECK(back->coverage == t.coverage);
}

TEST_CASE("Texel bake errors name the field", "[texels]") {
  Context ctx;
  UvMesh floor = floor_grid(4);
  Builder occluder;
  const double o[3] = {0, 0, 1}, u[3] = {1, 0, 0}, v[3] = {0, 1, 0}, nn[3] = {0, 0, -1};
  occluder.quad(o, u, v, nn);
  prt_scene* s = scene_with(ctx, {floor.desc(), occluder.desc()});
  prt_bake_desc d = {sizeof d};
  d.order = 2;
  auto fails = [&](prt_texel_desc td, prt_bake_desc bd, prt_status want, const std::string& text) {
    prt_transport* t = nullptr;
    CHECK(prt_bake_texels(s, &bd, &td, &t) == want);
    CHECK(t == nullptr);
    CHECK(std::string(prt_last_error(ctx)).find(text) != std::string::npos);
  };
  prt_texel_desc td = {sizeof td};
  td.width = 8, td.height = 8;
  prt_texel_desc w0 = td;
  w0.width = 0;
  fails(w0, d, PRT_ERROR_INVALID_ARGUMENT, "prt_texel_desc.width 0 is outside 1..16384");
  prt_texel_desc big = td;
  big.width = big.height = 16384;
  fails(big, d, PRT_ERROR_INVALID_ARGUMENT, "16384 x 16384 texels exceed 67108864");
  prt_texel_desc set = td;
  set.uv_set = 2;
  fails(set, d, PRT_ERROR_INVALID_ARGUMENT, "prt_texel_desc.uv_set 2 is neither 0 nor 1");
  prt_texel_desc g = td;
  g.gutter = 65;
  fails(g, d, PRT_ERROR_INVALID_ARGUMENT, "prt_texel_desc.gutter 65 is outside 1..64");
  set.uv_set = 1;
  fails(set, d, PRT_ERROR_BAD_INPUT, "no mesh of the scene has UV set 1");
  prt_bake_desc range = d;
  range.first_vertex = 3;
  fails(td, range, PRT_ERROR_INVALID_ARGUMENT, "prt_bake_desc.first_vertex and vertex_count must be 0");
  prt_bake_desc order = d;
  order.order = 99;
  fails(td, order, PRT_ERROR_INVALID_ARGUMENT, "order 99");
  // A per-vertex transport is not an EXR.
  prt_transport* pv = nullptr;
  REQUIRE(prt_bake(s, &d, &pv) == PRT_OK);
  TempDir dir("texels_err");
  CHECK(prt_transport_write_exr(ctx, pv, dir.file("v.exr").c_str()) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(!file_exists(dir.file("v.exr")));
  prt_transport_destroy(pv);
  prt_scene_destroy(s);
}

TEST_CASE("A texel bake meets a target error as a vertex bake does", "[texels]") {
  Context ctx;
  UvMesh floor = floor_grid(16);
  const double lo[3] = {0.3, 0.3, 0.1}, hi[3] = {0.7, 0.7, 0.4};
  Builder occluder = box(lo, hi);
  prt_scene* s = scene_with(ctx, {floor.desc(), occluder.desc()});
  prt_bake_desc d = {sizeof d};
  d.order = 2, d.type = PRT_TRANSPORT_SHADOWED, d.target_error = 0.01, d.min_samples = 16;
  Texels t = bake_texels(ctx, s, d, 16, 16);
  prt_bake_stats st = {sizeof st};
  REQUIRE(prt_transport_stats(t.t.get(), &st) == PRT_OK);
  CHECK(st.vertices == 256);  // the texels baked
  CHECK(st.passes > 1);       // the pilot's 16 directions do not reach 1%
  CHECK(st.estimated_error <= 0.01);
  CHECK(st.samples_max > st.samples_min);  // more where the error is: the box's shadow
  // The estimate is the texels' own: recomputed from their standard errors (coverage 1: no gutter).
  double var = 0, sq = 0;
  for (size_t i = 0; i < 256 * 9; ++i)
    var += double(t.info.std_error[i]) * t.info.std_error[i], sq += double(t.info.data[i]) * t.info.data[i];
  CHECK(std::abs(std::sqrt(var / sq) - st.estimated_error) < 1e-6);
  prt_scene_destroy(s);
}

namespace {
int cancel_at_half(void*, double fraction) { return fraction >= 0.5 ? 1 : 0; }
}  // namespace

TEST_CASE("A texel bake shares the scene's BVH: the scene traces the same after a failed bake", "[texels]") {
  Context ctx;
  UvMesh floor = floor_grid(8);
  const double lo[3] = {0.3, 0.3, 0.1}, hi[3] = {0.7, 0.7, 0.4};
  Builder occluder = box(lo, hi);
  prt_scene* s = scene_with(ctx, {floor.desc(), occluder.desc()});
  prt_bake_desc d = {sizeof d};
  d.order = 2, d.type = PRT_TRANSPORT_SHADOWED, d.samples = 64;
  const Texels first = bake_texels(ctx, s, d, 8, 8);
  const std::vector<float> bytes(first.info.data, first.info.data + 64 * 9);
  // Cancelled halfway: the error, and the scene still traces (its BVH shared, never moved).
  prt_bake_desc cancelled = d;
  cancelled.progress = cancel_at_half;
  prt_texel_desc td = {sizeof td};
  td.width = td.height = 8;
  prt_transport* t = nullptr;
  REQUIRE(prt_bake_texels(s, &cancelled, &td, &t) == PRT_ERROR_CANCELLED);
  REQUIRE(t == nullptr);
  prt_transport* v = nullptr;
  REQUIRE(prt_bake(s, &d, &v) == PRT_OK);
  prt_bake_stats st = {sizeof st};
  REQUIRE(prt_transport_stats(v, &st) == PRT_OK);
  CHECK(st.rays > 0);  // the box occludes the floor: rays were traced through the scene's BVH
  prt_transport_destroy(v);
  const Texels again = bake_texels(ctx, s, d, 8, 8);
  CHECK(std::memcmp(again.info.data, bytes.data(), bytes.size() * 4) == 0);  // the same bytes as before
  prt_scene_destroy(s);
}

TEST_CASE("An atlas whose every texel is enclosed has no points: prt_bake_texels and the atlas's finish agree",
          "[texels]") {
  // A floor of 8 x 8 texels inside a closed box (outward normals): every texel's 5 rays leave
  // through the box's back faces, so every texel is dropped and the atlas has no points.
  Context ctx;
  prt_bake_desc d = {sizeof d};
  d.order = 2, d.type = PRT_TRANSPORT_SHADOWED, d.samples = 16, d.sampler = PRT_SAMPLER_HEMISPHERE;
  UvMesh floor = floor_quad(1, 1, [](float x, float y) { return std::array<float, 2>{x, y}; });
  const double lo[3] = {-0.5, -0.5, -0.5}, hi[3] = {1.5, 1.5, 0.5};
  Builder b = box(lo, hi);
  prt_scene* s = scene_with(ctx, {floor.desc(), b.desc()});
  Texels whole = bake_texels(ctx, s, d, 8, 8, 2);
  prt_bake_stats st = {sizeof st};
  REQUIRE(prt_transport_stats(whole.t.get(), &st) == PRT_OK);
  CHECK(st.texels_invalid == 64);
  CHECK(st.vertices == 0);
  for (size_t i = 0; i < 64; ++i) CHECK(whole.info.coverage[i] == 0.0f);  // nothing to fill a gutter from

  prt_texel_desc td = {sizeof td};
  td.width = td.height = 8, td.gutter = 2;
  prt_texel_atlas* a = nullptr;
  REQUIRE(prt_texel_atlas_create(s, &d, &td, &a) == PRT_OK);
  prt_scene* points_scene = nullptr;
  size_t first = 0, points = 99;
  REQUIRE(prt_texel_atlas_scene(a, &points_scene, &first, &points) == PRT_OK);
  CHECK(points == 0);
  prt_transport* t = nullptr;
  INFO(prt_last_error(ctx));
  REQUIRE(prt_texel_atlas_finish(a, nullptr, &t) == PRT_OK);
  prt_transport_info info = {sizeof info};
  REQUIRE(prt_transport_get(t, &info) == PRT_OK);
  CHECK(info.vertex_count == whole.info.vertex_count);
  const size_t n = info.vertex_count * size_t(info.channels) * size_t(prt_sh_count(info.order));
  REQUIRE(size_t(whole.info.channels) == size_t(info.channels));
  CHECK(std::memcmp(info.data, whole.info.data, n * sizeof(float)) == 0);
  CHECK(std::memcmp(info.coverage, whole.info.coverage, info.vertex_count * sizeof(float)) == 0);
  prt_transport_destroy(t);
  prt_texel_atlas_destroy(a);
  prt_scene_destroy(s);
}
