// Exact vertices (lib/bake/open_hemisphere.hpp): vertices with nothing above their tangent plane, whose
// shadowed transport needs no rays. The BVH search against the O(V^2) brute force, closed-form
// cases (convex shapes, a cube, planes, a cube with a box above it), degenerate inputs, and the
// claim itself: no ray of the bake from an exact vertex hits anything (Embree).
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "bake/open_hemisphere.hpp"
#include "core/error.hpp"
#include "prt.h"
#include "scene/scene.hpp"
#include "support.hpp"
#include "trace/trace.hpp"

namespace {

const double kPi = 3.14159265358979323846;

struct Cloud {
  std::vector<float> p, n;
  size_t size() const { return p.size() / 3; }
  void add(double x, double y, double z, double nx, double ny, double nz) {
    const double l = std::sqrt(nx * nx + ny * ny + nz * nz);
    p.insert(p.end(), {float(x), float(y), float(z)});
    n.insert(n.end(), {float(nx / l), float(ny / l), float(nz / l)});
  }
};

// The bake's default: eps = offset / 2, offset = 1e-5 x the bounding-box diagonal.
double default_eps(const std::vector<float>& p) {
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (size_t i = 0; i < p.size(); ++i) lo[i % 3] = std::min(lo[i % 3], double(p[i])), hi[i % 3] = std::max(hi[i % 3], double(p[i]));
  double d2 = 0;
  for (int a = 0; a < 3; ++a) d2 += p.empty() ? 0 : (hi[a] - lo[a]) * (hi[a] - lo[a]);
  return 0.5 * 1e-5 * std::max(std::sqrt(d2), 1e-30);
}

std::vector<uint8_t> brute_force(const std::vector<float>& p, const std::vector<float>& n, double eps) {
  const size_t v = p.size() / 3;
  std::vector<uint8_t> f(v, 1);
  for (size_t i = 0; i < v; ++i)
    for (size_t j = 0; j < v && f[i]; ++j)
      if (!(prt::exact_height(&p[3 * j], &p[3 * i], &n[3 * i]) <= eps)) f[i] = 0;
  return f;
}

size_t ones(const std::vector<uint8_t>& f) {
  size_t c = 0;
  for (uint8_t x : f) c += x;
  return c;
}

// A UV sphere (rings x segments, poles included as single vertices) with exact outward normals.
void add_sphere(Cloud& c, double cx, double cy, double cz, double r, int rings, int segments) {
  c.add(cx, cy, cz + r, 0, 0, 1);
  c.add(cx, cy, cz - r, 0, 0, -1);
  for (int i = 1; i < rings; ++i) {
    const double th = kPi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double ph = 2 * kPi * j / segments;
      const double x = std::sin(th) * std::cos(ph), y = std::sin(th) * std::sin(ph), z = std::cos(th);
      c.add(cx + r * x, cy + r * y, cz + r * z, x, y, z);
    }
  }
}

// Box [lo, hi], each face a g x g grid of its own vertices with the face's flat normal. Vertices
// of face f (0..5: -x +x -y +y -z +z) are [first + f g^2, first + (f+1) g^2).
void add_box(Cloud& c, const double lo[3], const double hi[3], int g) {
  for (int f = 0; f < 6; ++f) {
    const int a = f / 2, u = (a + 1) % 3, v = (a + 2) % 3;
    const double s = f % 2 ? 1 : -1;
    for (int i = 0; i < g; ++i)
      for (int j = 0; j < g; ++j) {
        double q[3], nn[3] = {0, 0, 0};
        q[a] = s > 0 ? hi[a] : lo[a];
        q[u] = lo[u] + (hi[u] - lo[u]) * i / (g - 1);
        q[v] = lo[v] + (hi[v] - lo[v]) * j / (g - 1);
        nn[a] = s;
        c.add(q[0], q[1], q[2], nn[0], nn[1], nn[2]);
      }
  }
}

std::vector<uint8_t> all_flags(const Cloud& c, unsigned threads = 0) {
  return prt::open_hemisphere_vertices(c.p, c.n, 0, c.size(), default_eps(c.p), threads);
}

struct Loaded {
  explicit Loaded(prt_context* ctx, const char* mesh) {
    REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
    INFO(prt_last_error(ctx));
    REQUIRE(prt_scene_load_mesh(scene, prt_test::data_path(mesh).c_str(), nullptr) == PRT_OK);
    REQUIRE(prt_scene_commit(scene) == PRT_OK);
    prt_scene_data d = {sizeof d};
    REQUIRE(prt_scene_get_data(scene, &d) == PRT_OK);
    p.assign(d.positions, d.positions + 3 * d.vertex_count);
    n.assign(d.normals, d.normals + 3 * d.vertex_count);
  }
  ~Loaded() { prt_scene_destroy(scene); }
  prt_scene* scene = nullptr;
  std::vector<float> p, n;
};

// Casts rays of the bake (origin p + offset n, Embree) from every flagged vertex into `dirs`
// directions around its normal, grazing ones included; returns how many hit anything.
size_t hits_from_exact(const Loaded& s, const std::vector<uint8_t>& flags, double offset, int dirs) {
  prt::trace::Stream stream;
  size_t hits = 0;
  std::vector<float> x, y, z;
  std::vector<uint32_t> which;
  std::vector<uint8_t> blocked;
  for (size_t i = 0; i < flags.size(); ++i) {
    if (!flags[i]) continue;
    const double nn[3] = {s.n[3 * i], s.n[3 * i + 1], s.n[3 * i + 2]};
    // An orthonormal frame (t, b, n).
    double t[3] = {0, -nn[2], nn[1]};
    if (std::abs(nn[0]) > 0.5) t[0] = -nn[1], t[1] = nn[0], t[2] = 0;
    const double tl = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    for (double& e : t) e /= tl;
    const double b[3] = {nn[1] * t[2] - nn[2] * t[1], nn[2] * t[0] - nn[0] * t[2], nn[0] * t[1] - nn[1] * t[0]};
    x.clear(), y.clear(), z.clear(), which.clear();
    for (int k = 0; k < dirs; ++k) {
      // Elevations from grazing (1e-4) to the pole, azimuths by the golden angle.
      const double ct = k == 0 ? 1e-4 : double(k) / dirs, st = std::sqrt(1 - ct * ct);
      const double ph = k * 2.399963229728653;
      double d[3];
      for (int a = 0; a < 3; ++a) d[a] = st * (std::cos(ph) * t[a] + std::sin(ph) * b[a]) + ct * nn[a];
      x.push_back(float(d[0])), y.push_back(float(d[1])), z.push_back(float(d[2]));
      which.push_back(uint32_t(k));
    }
    blocked.assign(which.size(), 0);
    s.scene->bvh->occluded(prt::trace::Origin{&s.p[3 * i], &s.n[3 * i], offset}, x.data(), y.data(), z.data(),
                           which.data(), which.size(), stream, blocked.data());
    for (uint8_t bk : blocked) hits += bk;
  }
  return hits;
}

}  // namespace

TEST_CASE("exact vertices: bunny_5k and the Cornell box as the brute force, and no ray from them hits", "[exact]") {
  prt_test::Context ctx;
  for (const char* mesh : {"meshes/bunny_5k.obj", "meshes/cornell_box.obj"}) {
    Loaded s(ctx, mesh);
    const size_t v = s.p.size() / 3;
    const double eps = default_eps(s.p);
    CHECK(eps == Approx(0.5e-5 * s.scene->diagonal()).epsilon(1e-6));
    const auto t0 = std::chrono::steady_clock::now();
    const auto flags = prt::open_hemisphere_vertices(s.p, s.n, 0, v, eps, 0);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const auto bf = brute_force(s.p, s.n, eps);
    REQUIRE(flags.size() == v);
    CHECK(flags == bf);
    CHECK(prt::open_hemisphere_vertices(s.p, s.n, 0, v, eps, 1) == flags);
    CHECK(prt::open_hemisphere_vertices(s.p, s.n, 0, v, eps, 7) == flags);
    // A range is the slice of the whole.
    const size_t first = v / 3, count = v / 2;
    CHECK(prt::open_hemisphere_vertices(s.p, s.n, first, count, eps, 2) ==
          std::vector<uint8_t>(flags.begin() + first, flags.begin() + first + count));
    std::printf("exact vertices, %s: %zu of %zu (%.2f ms)\n", mesh, ones(flags), v, ms);
    CHECK(ones(flags) > 0);
    CHECK(ones(flags) < v);
    // The claim: with eps = offset / 2, no ray of the bake leaves an exact vertex blocked.
    CHECK(hits_from_exact(s, flags, 2 * eps, 64) == 0);
  }
}

TEST_CASE("exact vertices: every vertex of a convex shape", "[exact]") {
  Cloud sphere;
  add_sphere(sphere, 0.3, -0.2, 0.1, 1.5, 40, 64);
  CHECK(ones(all_flags(sphere)) == sphere.size());

  // An ellipsoid (normals: the gradient of x^2/a^2 + y^2/b^2 + z^2/c^2).
  Cloud ell;
  const double ax = 3, by = 1, cz = 0.25;
  for (int i = 0; i <= 30; ++i)
    for (int j = 0; j < 48; ++j) {
      const double th = kPi * i / 30, ph = 2 * kPi * j / 48;
      const double x = ax * std::sin(th) * std::cos(ph), y = by * std::sin(th) * std::sin(ph), z = cz * std::cos(th);
      ell.add(x, y, z, x / (ax * ax), y / (by * by), z / (cz * cz));
    }
  CHECK(ones(all_flags(ell)) == ell.size());

  // A tessellated cube: flat faces, split vertices, interior face vertices.
  Cloud cube;
  const double lo[3] = {-1, -0.5, 2}, hi[3] = {1, 1.5, 3};
  add_box(cube, lo, hi, 9);
  CHECK(ones(all_flags(cube)) == cube.size());
  CHECK(all_flags(cube) == brute_force(cube.p, cube.n, default_eps(cube.p)));
}

TEST_CASE("exact vertices: a cube with a box above one face", "[exact]") {
  Cloud c;
  const int g = 7, face = g * g;
  const double lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
  add_box(c, lo, hi, g);
  const double blo[3] = {-0.3, -0.2, 1.2}, bhi[3] = {0.3, 0.4, 1.5};
  add_box(c, blo, bhi, 3);
  const auto f = all_flags(c);
  REQUIRE(f == brute_force(c.p, c.n, default_eps(c.p)));
  // Cube: the +z face (index 5) sees the box above its plane, every vertex of it, also those not
  // under the box (a face's vertices share one tangent plane); the other faces see nothing.
  for (int fi = 0; fi < 6; ++fi)
    for (int k = 0; k < face; ++k) CHECK(f[fi * face + k] == (fi == 5 ? 0 : 1));
  // Box: its top is the scene's top; its sides see the cube's top face beyond them, its bottom
  // the whole cube.
  for (int fi = 0; fi < 6; ++fi)
    for (int k = 0; k < 9; ++k) CHECK(f[6 * face + fi * 9 + k] == (fi == 5 ? 1 : 0));

  // The box lowered onto the face (touching it): the same, the contact counts as within eps.
  Cloud d;
  add_box(d, lo, hi, g);
  const double clo[3] = {-0.3, -0.2, 1.0}, chi[3] = {0.3, 0.4, 1.5};
  add_box(d, clo, chi, 3);
  const auto fd = all_flags(d);
  CHECK(fd == f);
}

TEST_CASE("exact vertices: a sphere under a box, a cap of vertices sees it", "[exact]") {
  Cloud c;
  add_sphere(c, 0, 0, 0, 1, 48, 96);
  const size_t sphere = c.size();
  const double blo[3] = {0.5, -0.1, 2.5}, bhi[3] = {0.7, 0.1, 2.7};
  add_box(c, blo, bhi, 2);
  const double eps = default_eps(c.p);
  const auto f = all_flags(c);
  REQUIRE(f == brute_force(c.p, c.n, eps));
  // Sphere vertex with normal n at p ~ n: not exact iff some box corner has q.n > 1 + eps.
  size_t seen = 0;
  for (size_t i = 0; i < sphere; ++i) {
    double best = -1e300;
    for (int k = 0; k < 8; ++k) {
      const double q[3] = {k & 1 ? bhi[0] : blo[0], k & 2 ? bhi[1] : blo[1], k & 4 ? bhi[2] : blo[2]};
      best = std::max(best, prt::exact_height(std::vector<float>{float(q[0]), float(q[1]), float(q[2])}.data(), &c.p[3 * i],
                                              &c.n[3 * i]));
    }
    const bool margin = std::abs(best - eps) > 1e-3;  // away from the cap's rim
    if (margin) CHECK(f[i] == (best > eps ? 0 : 1));
    seen += f[i] == 0;
  }
  CHECK(f[0] == 0);  // the north pole sees the box
  CHECK(f[1] == 1);  // the south pole does not
  CHECK(seen > 0);
  CHECK(seen < sphere / 2);
}

TEST_CASE("exact vertices: planes alone", "[exact]") {
  Cloud flat;
  for (int i = 0; i < 50; ++i)
    for (int j = 0; j < 50; ++j) flat.add(i * 0.2 - 5, j * 0.2 - 5, 0.75, 0, 0, 1);
  CHECK(ones(all_flags(flat)) == flat.size());
  // The back side too: nothing below it either.
  for (size_t i = 2; i < flat.n.size(); i += 3) flat.n[i] = -1;
  CHECK(ones(all_flags(flat)) == flat.size());

  // A tilted plane, off the axes, positions rounded to float: coplanar points stay within eps.
  Cloud tilt;
  const double nn[3] = {1 / std::sqrt(14.0), 2 / std::sqrt(14.0), 3 / std::sqrt(14.0)};
  const double e1[3] = {2 / std::sqrt(5.0), -1 / std::sqrt(5.0), 0};
  const double e2[3] = {nn[1] * e1[2] - nn[2] * e1[1], nn[2] * e1[0] - nn[0] * e1[2], nn[0] * e1[1] - nn[1] * e1[0]};
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) {
      const double u = i * 0.37 - 7, v = j * 0.29 - 5;
      tilt.add(10 + u * e1[0] + v * e2[0], -3 + u * e1[1] + v * e2[1], 4 + u * e1[2] + v * e2[2], nn[0], nn[1], nn[2]);
    }
  CHECK(ones(all_flags(tilt)) == tilt.size());
  CHECK(all_flags(tilt) == brute_force(tilt.p, tilt.n, default_eps(tilt.p)));
}

TEST_CASE("exact vertices: degenerate inputs", "[exact]") {
  const std::vector<float> none;
  CHECK(prt::open_hemisphere_vertices(none, none, 0, 0, 1e-5, 0).empty());

  Cloud one;
  one.add(1, 2, 3, 0, 1, 0);
  CHECK(prt::open_hemisphere_vertices(one.p, one.n, 0, 1, 1e-5, 0) == std::vector<uint8_t>{1});
  CHECK(prt::open_hemisphere_vertices(one.p, one.n, 1, 0, 1e-5, 0).empty());
  // eps = 0 still counts the vertex itself (height exactly 0) as not above.
  CHECK(prt::open_hemisphere_vertices(one.p, one.n, 0, 1, 0.0, 0) == std::vector<uint8_t>{1});
  // eps < 0: nothing is exact; NaN eps: nothing is certified.
  CHECK(prt::open_hemisphere_vertices(one.p, one.n, 0, 1, -1e-9, 0) == std::vector<uint8_t>{0});
  CHECK(prt::open_hemisphere_vertices(one.p, one.n, 0, 1, std::nan(""), 0) == std::vector<uint8_t>{0});

  // All points equal (eps from a zero diagonal is tiny but positive): every direction is exact.
  Cloud same;
  for (int i = 0; i < 1000; ++i) same.add(0.5, 0.5, 0.5, std::cos(i * 0.7) + 0.1, std::sin(i * 1.3), std::cos(i * 2.1));
  CHECK(ones(all_flags(same)) == same.size());
  CHECK(ones(prt::open_hemisphere_vertices(same.p, same.n, 0, same.size(), 0.0, 3)) == same.size());

  // Bad normals get 0, the others are unaffected; a non-finite position anywhere gives all 0.
  Cloud bad;
  add_sphere(bad, 0, 0, 0, 1, 8, 8);
  bad.n[3 * 3 + 0] = std::nanf(""), bad.n[3 * 4 + 0] = bad.n[3 * 4 + 1] = bad.n[3 * 4 + 2] = 0;
  bad.n[3 * 5 + 2] = INFINITY;
  auto f = all_flags(bad);
  CHECK(ones(f) == bad.size() - 3);
  CHECK((f[3] == 0 && f[4] == 0 && f[5] == 0));
  bad.p[7] = INFINITY;
  CHECK(ones(prt::open_hemisphere_vertices(bad.p, bad.n, 0, bad.size(), 1e-5, 0)) == 0);
  bad.p[7] = std::nanf("");
  CHECK(ones(prt::open_hemisphere_vertices(bad.p, bad.n, 0, bad.size(), 1e-5, 0)) == 0);

  // Mismatched sizes and ranges past the end.
  CHECK_THROWS_AS(prt::open_hemisphere_vertices(one.p, none, 0, 0, 1e-5, 0), prt::Error);
  CHECK_THROWS_AS(prt::open_hemisphere_vertices(std::vector<float>{1, 2}, std::vector<float>{1, 2}, 0, 0, 1e-5, 0),
                  prt::Error);
  CHECK_THROWS_AS(prt::open_hemisphere_vertices(one.p, one.n, 0, 2, 1e-5, 0), prt::Error);
  CHECK_THROWS_AS(prt::open_hemisphere_vertices(one.p, one.n, 2, 0, 1e-5, 0), prt::Error);
  CHECK_THROWS_AS(prt::open_hemisphere_vertices(one.p, one.n, 1, SIZE_MAX, 1e-5, 0), prt::Error);
}

// Knife-edge scenes against the brute force: surfaces with noise of the order of eps (many
// neighbours within rounding of the threshold), far from the origin, mixed scales, random clouds.
TEST_CASE("exact vertices: noisy and awkward scenes as the brute force", "[exact]") {
  std::mt19937_64 rng(20240611);
  auto uni = [&] { return double(rng() >> 11) * 0x1p-53; };  // [0, 1), the same on every platform
  auto check = [&](const Cloud& c, double eps, const char* what) {
    INFO(what);
    const auto f = prt::open_hemisphere_vertices(c.p, c.n, 0, c.size(), eps, 0);
    CHECK(f == brute_force(c.p, c.n, eps));
    CHECK(prt::open_hemisphere_vertices(c.p, c.n, 0, c.size(), eps, 1) == f);
    return ones(f);
  };
  for (int round = 0; round < 3; ++round) {
    const double scale = round == 0 ? 1 : round == 1 ? 1e-3 : 50;
    const double ox = round == 2 ? 1000 : 0, oy = round == 1 ? -3 : 0, oz = round == 2 ? 200 : 0;
    const double eps = 0.5e-5 * 2 * std::sqrt(3.0) * scale;
    // A sphere whose radius wobbles by about its nearest neighbours' drop below the tangent plane.
    Cloud sph;
    for (int i = 0; i < 2500; ++i) {
      const double z = 2 * uni() - 1, ph = 2 * kPi * uni(), r = std::sqrt(1 - z * z);
      const double x = r * std::cos(ph), y = r * std::sin(ph), rad = scale * (1 + 3e-4 * (uni() - 0.5));
      sph.add(ox + rad * x, oy + rad * y, oz + rad * z, x, y, z);
    }
    const size_t es = check(sph, eps, "noisy sphere");
    // A cylinder (its tangent planes touch it along lines), noisy, with caps.
    Cloud cyl;
    for (int i = 0; i < 2000; ++i) {
      const double ph = 2 * kPi * uni(), z = 4 * uni() - 2, rad = scale * (1 + 4e-5 * (uni() - 0.5));
      cyl.add(ox + rad * std::cos(ph), oy + rad * std::sin(ph), oz + scale * z, std::cos(ph), std::sin(ph), 0);
    }
    for (int i = 0; i < 400; ++i) {
      const double r = std::sqrt(uni()) * scale, ph = 2 * kPi * uni(), zs = i % 2 ? 2 : -2;
      cyl.add(ox + r * std::cos(ph), oy + r * std::sin(ph), oz + scale * zs, 0, 0, zs);
    }
    const size_t ec = check(cyl, eps, "noisy cylinder");
    // A plane with noise of +-eps and normals tilted by ~1e-5.
    Cloud pl;
    for (int i = 0; i < 2500; ++i)
      pl.add(ox + scale * (4 * uni() - 2), oy + scale * (4 * uni() - 2), oz + 2 * eps * (uni() - 0.5),
             1e-5 * (uni() - 0.5), 1e-5 * (uni() - 0.5), 1);
    const size_t ep = check(pl, eps, "noisy plane");
    // A random cloud with random normals; two clusters of very different sizes.
    Cloud cl;
    for (int i = 0; i < 2000; ++i) {
      const double sz = i % 3 ? scale : scale * 1e-3;
      cl.add(ox + sz * uni(), oy + sz * uni(), oz + sz * uni(), uni() - 0.5, uni() - 0.5, uni() - 0.5);
    }
    const size_t er = check(cl, eps, "random cloud");
    std::printf("exact vertices, knife-edge round %d: sphere %zu/2500, cylinder %zu/2400, plane %zu/2500, cloud %zu/2000\n",
                round, es, ec, ep, er);
    // Other eps: none, tiny, coarse.
    for (double e : {0.0, eps * 1e-6, eps * 30}) {
      check(sph, e, "noisy sphere, other eps");
      check(pl, e, "noisy plane, other eps");
    }
  }
}

// A ~1M-vertex sphere: all exact. On the 2-core build machine (Release) this call takes ~0.5 s
// on 2 threads, ~0.9 s on one, ~0.3 s of it the BVH (bench/results/exact.md, bench_exact); the
// test asserts no time.
TEST_CASE("exact vertices: a 1M-vertex sphere, all exact", "[exact]") {
  Cloud c;
  c.p.reserve(3 * 1000002), c.n.reserve(3 * 1000002);
  add_sphere(c, 0, 0, 0, 2, 1001, 1000);
  REQUIRE(c.size() == 1000002);
  const auto t0 = std::chrono::steady_clock::now();
  const auto f = all_flags(c);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("exact vertices, 1M-vertex sphere: %zu of %zu (%.1f ms)\n", ones(f), c.size(), ms);
  CHECK(ones(f) == c.size());
}

TEST_CASE("exact vertices: points past the geometry are queries only, as the brute force over the geometry",
          "[exact]") {
  // The geometry: a sphere under a box. The queries: points on the box's top face and on the
  // sphere (as a texel bake's points lie on the scene's triangles), and a few above the box.
  Cloud c;
  add_sphere(c, 0, 0, 0, 1, 16, 24);
  const double lo[3] = {-0.5, -0.5, 1.5}, hi[3] = {0.5, 0.5, 2.0};
  add_box(c, lo, hi, 4);
  const size_t geometry = c.size();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.45, 0.45), a(0, 2 * kPi), z(-1, 1);
  for (int i = 0; i < 400; ++i) c.add(u(rng), u(rng), 2.0, 0, 0, 1);  // on the top face: exact
  for (int i = 0; i < 400; ++i) {
    const double zz = z(rng), ph = a(rng), r = std::sqrt(1 - zz * zz);
    c.add(0.999 * r * std::cos(ph), 0.999 * r * std::sin(ph), 0.999 * zz, r * std::cos(ph), r * std::sin(ph), zz);
  }
  for (int i = 0; i < 50; ++i) c.add(u(rng), u(rng), 2.5, 0, 0, -1);  // above the box, looking down: refuted
  const double eps = default_eps(c.p);
  // The brute force over the geometry's points only.
  std::vector<uint8_t> want(c.size(), 1);
  for (size_t i = 0; i < c.size(); ++i)
    for (size_t j = 0; j < geometry && want[i]; ++j)
      if (!(prt::exact_height(&c.p[3 * j], &c.p[3 * i], &c.n[3 * i]) <= eps)) want[i] = 0;
  const auto flags = prt::open_hemisphere_vertices(c.p, c.n, 0, c.size(), eps, 2, geometry);
  CHECK(flags == want);
  // Each kind of query as its closed form says: the top face exact, the points above refuted.
  for (size_t i = geometry; i < geometry + 400; ++i) CHECK(flags[i] == 1);
  for (size_t i = geometry + 800; i < c.size(); ++i) CHECK(flags[i] == 0);
  // A range of the queries alone, and any thread count: the same flags.
  CHECK(prt::open_hemisphere_vertices(c.p, c.n, geometry, c.size() - geometry, eps, 1, geometry) ==
        std::vector<uint8_t>(want.begin() + long(geometry), want.end()));
  CHECK(prt::open_hemisphere_vertices(c.p, c.n, 10, c.size() - 10, eps, 3, geometry) ==
        std::vector<uint8_t>(want.begin() + 10, want.end()));
}
