// glTF 2.0 input (lib/mesh/gltf.cpp): files made by the tools users run (gltfpack, trimesh;
// tests/data/gltf/README.md) against the OBJ they were made from, and small glTFs written here
// (data-URI buffers) for transforms, strips and fans, sparse accessors, albedo and warnings.
// The malformed glTF/GLB files and their messages are in tests/data/malformed (test_malformed).
#include <catch2/catch.hpp>

#include <stb_image_write.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "mesh/mesh.hpp"
#include "prt.h"
#include "support.hpp"

namespace {

std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const uint32_t v = uint32_t(uint8_t(in[i])) << 16 | uint32_t(uint8_t(in[i + 1])) << 8 | uint8_t(in[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out += k[(v >> s) & 63];
  }
  if (i + 1 == in.size()) {
    const uint32_t v = uint32_t(uint8_t(in[i])) << 16;
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    const uint32_t v = uint32_t(uint8_t(in[i])) << 16 | uint32_t(uint8_t(in[i + 1])) << 8;
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += k[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

// A glTF under construction: one data-URI buffer, its views and accessors; the caller writes
// meshes, nodes, materials... as JSON text.
struct Gltf {
  std::string bin;
  std::vector<std::string> views, accessors;

  int view(const void* p, size_t n) {
    while (bin.size() % 4) bin += '\0';
    views.push_back("{\"buffer\":0,\"byteOffset\":" + std::to_string(bin.size()) +
                    ",\"byteLength\":" + std::to_string(n) + "}");
    bin.append(static_cast<const char*>(p), n);
    return int(views.size() - 1);
  }
  int accessor(const std::string& json) {
    accessors.push_back(json);
    return int(accessors.size() - 1);
  }
  // Floats, `type` VEC2/VEC3/SCALAR (count from the size).
  int floats(const std::vector<float>& v, const char* type, int ncomp, const std::string& extra = "") {
    const int bv = view(v.data(), v.size() * sizeof(float));
    return accessor("{\"bufferView\":" + std::to_string(bv) + ",\"componentType\":5126,\"count\":" +
                    std::to_string(v.size() / size_t(ncomp)) + ",\"type\":\"" + type + "\"" + extra + "}");
  }
  int indices(const std::vector<uint16_t>& v) {
    const int bv = view(v.data(), v.size() * 2);
    return accessor("{\"bufferView\":" + std::to_string(bv) + ",\"componentType\":5123,\"count\":" +
                    std::to_string(v.size()) + ",\"type\":\"SCALAR\"}");
  }
  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + v[i];
    return s;
  }
  // The file: `rest` holds the other top-level members ("meshes":..., "nodes":..., ...).
  std::string text(const std::string& rest) const {
    return "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":" + std::to_string(bin.size()) +
           ",\"uri\":\"data:application/octet-stream;base64," + base64(bin) + "\"}],\"bufferViews\":[" +
           join(views) + "],\"accessors\":[" + join(accessors) + "]," + rest + "}";
  }
};

prt::MeshData load_text(const prt_test::TempDir& dir, const std::string& text, const std::string& name = "t.gltf") {
  const std::string path = dir.file(name);
  prt_test::write_file(path, text);
  return prt::load_mesh(path);
}

bool has_warning(const prt::MeshData& m, const std::string& part) {
  for (const auto& w : m.warnings)
    if (w.find(part) != std::string::npos) return true;
  return false;
}

// The unit triangle (0,0,0) (1,0,0) (0,1,0), counter-clockwise seen from +z.
const std::vector<float> kTri = {0, 0, 0, 1, 0, 0, 0, 1, 0};

// One node with `node_extra` (a transform) over one primitive of POSITION (+ NORMAL).
std::string one_node(Gltf& g, const std::vector<float>& pos, const std::vector<float>* nrm,
                     const std::string& node_extra) {
  const int p = g.floats(pos, "VEC3", 3);
  std::string attrs = "\"POSITION\":" + std::to_string(p);
  if (nrm) attrs += ",\"NORMAL\":" + std::to_string(g.floats(*nrm, "VEC3", 3));
  return g.text("\"meshes\":[{\"primitives\":[{\"attributes\":{" + attrs + "}}]}],\"nodes\":[{\"mesh\":0" +
                node_extra + "}],\"scenes\":[{\"nodes\":[0]}]");
}

// (b - a) x (c - a) of triangle t of m.
std::array<double, 3> face_normal(const prt::MeshData& m, size_t t) {
  const float* p = m.positions.data();
  const uint32_t* c = &m.triangles[3 * t];
  double e1[3], e2[3];
  for (int k = 0; k < 3; ++k) {
    e1[k] = p[3 * c[1] + k] - p[3 * c[0] + k];
    e2[k] = p[3 * c[2] + k] - p[3 * c[0] + k];
  }
  return {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
}

// For each vertex of `b`, the vertex of `a` nearest to it (brute force: a few thousand); of
// vertices at the same position (the teapot has one such pair), the one whose normal is nearest.
std::vector<uint32_t> nearest(const prt::MeshData& a, const prt::MeshData& b, double* worst) {
  const size_t na = a.positions.size() / 3, nb = b.positions.size() / 3;
  std::vector<uint32_t> out(nb);
  *worst = 0;
  for (size_t i = 0; i < nb; ++i) {
    double best = 1e300, best_n = 1e300;
    for (size_t j = 0; j < na; ++j) {
      double d = 0, dn = 0;
      for (int k = 0; k < 3; ++k) {
        const double x = double(b.positions[3 * i + k]) - a.positions[3 * j + k];
        const double y = double(b.normals[3 * i + k]) - a.normals[3 * j + k];
        d += x * x;
        dn += y * y;
      }
      if (d < best || (d == best && dn < best_n)) {
        best = d;
        best_n = dn;
        out[i] = uint32_t(j);
      }
    }
    *worst = std::max(*worst, std::sqrt(best));
  }
  return out;
}

double angle(const float* a, const float* b) {
  double d = 0;
  for (int k = 0; k < 3; ++k) d += double(a[k]) * b[k];
  return std::acos(std::min(1.0, std::max(-1.0, d)));
}

// Order-2 unshadowed transport (closed form, geometric units) of one mesh file.
std::vector<float> unshadowed(prt_context* ctx, const std::string& path) {
  prt_scene* scene = nullptr;
  REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
  INFO(prt_last_error(ctx));
  REQUIRE(prt_scene_load_mesh(scene, path.c_str(), nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(scene) == PRT_OK);
  prt_bake_desc d = {sizeof d};
  d.order = 2;
  d.type = PRT_TRANSPORT_UNSHADOWED;
  d.samples = 1;
  d.units = PRT_UNITS_GEOMETRIC;
  d.seed = 1;
  std::vector<float> t = prt_test::bake_floats(ctx, scene, d);
  prt_scene_destroy(scene);
  return t;
}

}  // namespace

TEST_CASE("gltf: gltfpack's quantised bunny gives the OBJ's mesh within the quantisation step", "[gltf]") {
  const prt::MeshData obj = prt::load_mesh(prt_test::data_path("meshes/bunny_5k.obj"));
  const std::string glb_path = prt_test::data_path("gltf/bunny_5k_gltfpack.glb");
  const prt::MeshData glb = prt::load_mesh(glb_path);
  const size_t n = obj.positions.size() / 3;
  REQUIRE(glb.positions.size() == obj.positions.size());  // 2501: gltfpack merges nothing here
  REQUIRE(glb.triangles.size() == obj.triangles.size());
  CHECK(glb.warnings.empty());
  double worst_pos = 0;
  const std::vector<uint32_t> to_obj = nearest(obj, glb, &worst_pos);
  // gltfpack stores positions as 14-bit integers on a grid of step s = 1.22167e-4 (the node's
  // scale, 2^-14 of the bunny's 2.0 extent): each coordinate is off by at most s/2, so a point
  // by at most sqrt(3) s/2 = 1.058e-4 (plus float rounding, far below). Measured: 1.014e-4.
  CHECK(worst_pos <= 1.06e-4);
  // The nearest OBJ vertex is a one-to-one matching (vertices are much further apart than s).
  std::vector<uint32_t> sorted = to_obj;
  std::sort(sorted.begin(), sorted.end());
  CHECK(std::unique(sorted.begin(), sorted.end()) == sorted.end());
  // Normals: 8-bit snorm components (step 1/127, each off by at most 1/254), renormalised: the
  // direction moves by at most about sqrt(3)/254 = 0.0068 rad. Measured: 0.00655.
  double worst_angle = 0;
  for (size_t i = 0; i < n; ++i)
    worst_angle = std::max(worst_angle, angle(&glb.normals[3 * i], &obj.normals[3 * to_obj[i]]));
  CHECK(worst_angle <= 0.0068);
  // The same triangles, with the same winding (gltfpack reorders them and their corners).
  std::vector<std::array<uint32_t, 3>> a, b;
  for (size_t t = 0; t < obj.triangles.size() / 3; ++t) {
    std::array<uint32_t, 3> x = {obj.triangles[3 * t], obj.triangles[3 * t + 1], obj.triangles[3 * t + 2]};
    std::rotate(x.begin(), std::min_element(x.begin(), x.end()), x.end());
    a.push_back(x);
    std::array<uint32_t, 3> y = {to_obj[glb.triangles[3 * t]], to_obj[glb.triangles[3 * t + 1]],
                                 to_obj[glb.triangles[3 * t + 2]]};
    std::rotate(y.begin(), std::min_element(y.begin(), y.end()), y.end());
    b.push_back(y);
  }
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  CHECK(a == b);

  // The unshadowed bake is a function of the normal alone: order-2 coefficients are at most
  // quadratic in n with gradients below 2.1 (|d/dn of pi Y_2m clamped-cosine terms|), so 0.0068
  // rad of normal moves a coefficient by at most 0.015. Measured: 0.0049.
  prt_test::Context ctx;
  const std::vector<float> to = unshadowed(ctx, prt_test::data_path("meshes/bunny_5k.obj"));
  const std::vector<float> tg = unshadowed(ctx, glb_path);
  REQUIRE(to.size() == tg.size());
  const size_t per = to.size() / n;
  double worst = 0;
  for (size_t i = 0; i < n; ++i)
    for (size_t k = 0; k < per; ++k)
      worst = std::max(worst, std::fabs(double(tg[i * per + k]) - to[to_obj[i] * per + k]));
  INFO("worst coefficient difference " << worst);
  CHECK(worst <= 0.015);
}

TEST_CASE("gltf: trimesh's and gltfpack -noq's teapots give the OBJ's mesh", "[gltf]") {
  const prt::MeshData obj = prt::load_mesh(prt_test::data_path("meshes/teapot_1k.obj"));
  // trimesh (process=False) keeps the OBJ's vertices, their order and the triangles, and writes
  // float32 positions: those are bit for bit the OBJ loader's. Its normals are its own
  // (make_trimesh.py): only unit length is checked.
  const prt::MeshData tm = prt::load_mesh(prt_test::data_path("gltf/teapot_1k_trimesh.glb"));
  CHECK(tm.positions == obj.positions);
  CHECK(tm.triangles == obj.triangles);
  CHECK(tm.file_corners == obj.file_corners);
  CHECK(tm.albedo.empty());  // no material, no COLOR_0
  CHECK(tm.warnings.empty());
  for (size_t i = 0; i < tm.normals.size() / 3; ++i) {
    const float* v = &tm.normals[3 * i];
    CHECK(std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) == Approx(1.0).margin(1e-6));
  }

  // gltfpack -noq: float data in an external .bin, vertices and triangles reordered. Positions
  // are the OBJ's floats (matched exactly); normals are gltfpack's float rewrite of the OBJ's
  // (measured: at most 3.7e-4 rad apart; bound 1e-3).
  const prt::MeshData gp = prt::load_mesh(prt_test::data_path("gltf/teapot_1k_gltfpack_noq.gltf"));
  REQUIRE(gp.positions.size() == obj.positions.size());
  double worst_pos = 1;
  const std::vector<uint32_t> to_obj = nearest(obj, gp, &worst_pos);
  CHECK(worst_pos == 0.0);
  double worst_angle = 0;
  for (size_t i = 0; i < gp.positions.size() / 3; ++i)
    worst_angle = std::max(worst_angle, angle(&gp.normals[3 * i], &obj.normals[3 * to_obj[i]]));
  CHECK(worst_angle <= 1e-3);
  CHECK(gp.triangles.size() == obj.triangles.size());
  // The closed-form unshadowed bake, row by matched row: 1e-5 on coefficients of size ~1
  // (measured: 3e-8).
  prt_test::Context ctx;
  const std::vector<float> to = unshadowed(ctx, prt_test::data_path("meshes/teapot_1k.obj"));
  const std::vector<float> tg = unshadowed(ctx, prt_test::data_path("gltf/teapot_1k_gltfpack_noq.gltf"));
  REQUIRE(to.size() == tg.size());
  const size_t n = gp.positions.size() / 3, per = to.size() / n;
  double worst = 0;
  for (size_t i = 0; i < n; ++i)
    for (size_t k = 0; k < per; ++k)
      worst = std::max(worst, std::fabs(double(tg[i * per + k]) - to[to_obj[i] * per + k]));
  INFO("worst coefficient difference " << worst << ", worst normal angle " << worst_angle);
  CHECK(worst <= 1e-5);
}

TEST_CASE("gltf: COLOR_0 from trimesh is the linear albedo", "[gltf]") {
  const prt::MeshData m = prt::load_mesh(prt_test::data_path("gltf/teapot_1k_colors_trimesh.glb"));
  const size_t n = m.positions.size() / 3;
  REQUIRE(n == 530);
  REQUIRE(m.albedo.size() == 3 * n);
  // make_trimesh.py gave vertex i the 8-bit colour (37 i, 91 i, 53 i) mod 256; COLOR_0 is
  // linear (spec 3.7.2.1), normalised UNSIGNED_BYTE: value / 255, to float rounding.
  for (size_t i = 0; i < n; ++i) {
    const double want[3] = {((37 * i) % 256) / 255.0, ((91 * i) % 256) / 255.0, ((53 * i) % 256) / 255.0};
    for (int k = 0; k < 3; ++k) REQUIRE(m.albedo[3 * i + size_t(k)] == Approx(want[k]).margin(1e-6));
  }
}

TEST_CASE("gltf: node transforms put the mesh in world space", "[gltf]") {
  prt_test::TempDir dir("gltf_transform");
  SECTION("translation rotation and scale (T R S)") {
    Gltf g;
    const std::vector<float> nrm = {0, 0, 1, 0, 0, 1, 0, 0, 1};
    // 90 degrees about z: (x, y) -> (-y, x); quaternion (0, 0, sin 45, cos 45).
    const prt::MeshData m = load_text(dir, one_node(g, kTri, &nrm,
        ",\"translation\":[1,2,3],\"rotation\":[0,0,0.7071067811865476,0.7071067811865476],\"scale\":[2,2,2]"));
    // p -> T + R (2 p): (0,0,0) -> (1,2,3), (1,0,0) -> (1,4,3), (0,1,0) -> (-1,2,3). 1e-6: the
    // rotation's float rounding (cos 45 to 16 digits), far below any real error.
    const float want[9] = {1, 2, 3, 1, 4, 3, -1, 2, 3};
    REQUIRE(m.positions.size() == 9);
    for (int i = 0; i < 9; ++i) CHECK(m.positions[size_t(i)] == Approx(want[i]).margin(1e-6));
    for (int i = 0; i < 3; ++i) CHECK(m.normals[size_t(3 * i + 2)] == Approx(1.0).margin(1e-6));
  }
  SECTION("normals go by the inverse transpose under a non-uniform scale") {
    Gltf g;
    // A triangle in the plane x + y = 1 with its normal (1, 1, 0)/sqrt 2; scale y by 2: the
    // plane becomes x + y/2 = 1, whose normal is (1, 1/2, 0)/|.|, not the scaled (1, 2, 0).
    const std::vector<float> pos = {1, 0, 0, 0, 1, 0, 0, 1, 1};
    const float s = float(1 / std::sqrt(2.0));
    const std::vector<float> nrm = {s, s, 0, s, s, 0, s, s, 0};
    const prt::MeshData m = load_text(dir, one_node(g, pos, &nrm, ",\"scale\":[1,2,1]"));
    const double len = std::sqrt(1.25);
    for (int i = 0; i < 3; ++i) {
      CHECK(m.normals[size_t(3 * i)] == Approx(1 / len).margin(1e-6));
      CHECK(m.normals[size_t(3 * i + 1)] == Approx(0.5 / len).margin(1e-6));
    }
    // And it is the scaled triangle's own normal (the check that matters for shading).
    const auto fn = face_normal(m, 0);
    const double fl = std::sqrt(fn[0] * fn[0] + fn[1] * fn[1] + fn[2] * fn[2]);
    CHECK(fn[0] / fl == Approx(1 / len).margin(1e-6));
    CHECK(fn[1] / fl == Approx(0.5 / len).margin(1e-6));
  }
  SECTION("a mirror (negative determinant) reverses the winding: normals still face out") {
    Gltf g;
    // A closed tetrahedron, outward winding, no NORMAL (computed), through a matrix that
    // mirrors x and translates: every face's winding normal and every vertex normal must point
    // away from the centroid, as before the mirror.
    const std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    const std::vector<uint16_t> idx = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    const int p = g.floats(pos, "VEC3", 3), ix = g.indices(idx);
    const prt::MeshData m = load_text(dir, g.text(
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(p) + "},\"indices\":" +
        std::to_string(ix) + "}]}],\"nodes\":[{\"mesh\":0,\"matrix\":[-1,0,0,0, 0,1,0,0, 0,0,1,0, 5,0,0,1]}],"
        "\"scenes\":[{\"nodes\":[0]}]"));
    REQUIRE(m.triangles.size() == 12);
    CHECK(m.positions[3] == 4.0f);  // (1,0,0) -> (-1,0,0) + (5,0,0)
    CHECK(has_warning(m, "mesh 0 primitive 0: no NORMAL attribute: area-weighted vertex normals computed"));
    const double c[3] = {5 - 0.25, 0.25, 0.25};
    for (size_t t = 0; t < 4; ++t) {
      const auto fn = face_normal(m, t);
      double out = 0;
      for (int k = 0; k < 3; ++k) out += fn[size_t(k)] * (m.positions[3 * m.triangles[3 * t] + size_t(k)] - c[k]);
      CHECK(out > 0);
    }
    for (size_t v = 0; v < 4; ++v) {
      double out = 0;
      for (int k = 0; k < 3; ++k) out += m.normals[3 * v + size_t(k)] * (m.positions[3 * v + size_t(k)] - c[k]);
      CHECK(out > 0);
    }
  }
  SECTION("children compose with their parents, in node order") {
    Gltf g;
    const int p = g.floats(kTri, "VEC3", 3);
    const prt::MeshData m = load_text(dir, g.text(
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(p) + "}}]}],"
        "\"nodes\":[{\"translation\":[10,0,0],\"children\":[1]},{\"mesh\":0,\"scale\":[1,1,3]},{\"mesh\":0}],"
        "\"scenes\":[{\"nodes\":[0,2]}]"));
    // Node 1 (under node 0: +10 in x) first, then node 2 (identity): 6 vertices.
    REQUIRE(m.positions.size() == 18);
    CHECK(m.positions[3] == 11.0f);
    CHECK(m.positions[9 + 3] == 1.0f);
  }
}

TEST_CASE("gltf: strips and fans give the triangles the spec numbers", "[gltf]") {
  prt_test::TempDir dir("gltf_modes");
  // Five vertices zigzagging up the z = 0 plane: no three consecutive ones collinear.
  const std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 2, 0};
  auto load = [&](int mode, bool indexed) {
    Gltf g;
    const int p = g.floats(pos, "VEC3", 3);
    std::string prim = "\"attributes\":{\"POSITION\":" + std::to_string(p) + "},\"mode\":" + std::to_string(mode);
    if (indexed) prim += ",\"indices\":" + std::to_string(g.indices({0, 1, 2, 3, 4}));
    return load_text(dir, g.text("\"meshes\":[{\"primitives\":[{" + prim +
                                 "}]}],\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}]"));
  };
  for (bool indexed : {false, true}) {
    INFO("indexed " << indexed);
    // TRIANGLE_STRIP: triangle i is (v_i, v_{i+1+i%2}, v_{i+2-i%2}) (spec 3.7.2.1).
    CHECK(load(5, indexed).file_corners == std::vector<uint32_t>{0, 1, 2, 1, 3, 2, 2, 3, 4});
    // TRIANGLE_FAN: triangle i is (v_{i+1}, v_{i+2}, v_0).
    CHECK(load(6, indexed).file_corners == std::vector<uint32_t>{1, 2, 0, 2, 3, 0, 3, 4, 0});
  }
  // Every strip triangle faces +z: the alternation keeps the winding.
  const prt::MeshData strip = load(5, false);
  for (size_t t = 0; t < strip.triangles.size() / 3; ++t) CHECK(face_normal(strip, t)[2] > 0);
}

TEST_CASE("gltf: sparse accessors substitute their values", "[gltf]") {
  prt_test::TempDir dir("gltf_sparse");
  Gltf g;
  // POSITION from a view holding the triangle with vertex 1 at (9,9,9); the sparse part puts
  // (1,0,0) there. A second accessor with no bufferView at all: zeros, then sparse values.
  const std::vector<float> bad = {0, 0, 0, 9, 9, 9, 0, 1, 0};
  const int base = g.view(bad.data(), bad.size() * 4);
  const uint16_t one = 1;
  const int si = g.view(&one, 2);
  const std::vector<float> fix = {1, 0, 0};
  const int sv = g.view(fix.data(), 12);
  const int p = g.accessor("{\"bufferView\":" + std::to_string(base) +
                           ",\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"sparse\":{\"count\":1,"
                           "\"indices\":{\"bufferView\":" + std::to_string(si) + ",\"componentType\":5123},"
                           "\"values\":{\"bufferView\":" + std::to_string(sv) + "}}}");
  const uint16_t two[2] = {1, 2};
  const int si2 = g.view(two, 4);
  const std::vector<float> fix2 = {0, 0, 2, 0, 2, 0};
  const int sv2 = g.view(fix2.data(), 24);
  const int q = g.accessor("{\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"sparse\":{\"count\":2,"
                           "\"indices\":{\"bufferView\":" + std::to_string(si2) + ",\"componentType\":5123},"
                           "\"values\":{\"bufferView\":" + std::to_string(sv2) + "}}}");
  const prt::MeshData m = load_text(dir, g.text(
      "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(p) + "}},"
      "{\"attributes\":{\"POSITION\":" + std::to_string(q) + "}}]}],\"nodes\":[{\"mesh\":0}],"
      "\"scenes\":[{\"nodes\":[0]}]"));
  const std::vector<float> want = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 2, 0, 2, 0};
  CHECK(m.positions == want);
}

TEST_CASE("gltf: albedo is baseColorFactor x baseColorTexture x COLOR_0", "[gltf]") {
  prt_test::TempDir dir("gltf_albedo");
  const std::vector<float> nrm = {0, 0, 1, 0, 0, 1, 0, 0, 1};
  SECTION("baseColorFactor times a float COLOR_0") {
    Gltf g;
    const int p = g.floats(kTri, "VEC3", 3), n = g.floats(nrm, "VEC3", 3);
    const int c = g.floats({1, 1, 1, 0.5f, 0.5f, 0.5f, 0, 1, 0.2f}, "VEC3", 3);
    const prt::MeshData m = load_text(dir, g.text(
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(p) + ",\"NORMAL\":" +
        std::to_string(n) + ",\"COLOR_0\":" + std::to_string(c) + "},\"material\":0}]}],"
        "\"materials\":[{\"pbrMetallicRoughness\":{\"baseColorFactor\":[0.5,0.25,1,1]}}],"
        "\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}]"));
    // Both linear, multiplied (spec 3.9.2); exact in float here.
    const std::vector<float> want = {0.5f, 0.25f, 1, 0.25f, 0.125f, 0.5f, 0, 0.25f, 0.2f};
    CHECK(m.albedo == want);
  }
  SECTION("baseColorTexture: sRGB texels decoded, sampled at the vertex UV, times the factor") {
    // A 2x2 PNG (row 0 on top = v in [0, 0.5]): 8-bit sRGB values.
    const unsigned char px[12] = {255, 0, 0, 0, 128, 0, 0, 0, 255, 188, 188, 188};
    REQUIRE(stbi_write_png(dir.file("tex.png").c_str(), 2, 2, 3, px, 6) != 0);
    auto decode = [](double c) { c /= 255.0; return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); };
    for (const char* filter : {"9728", "9729"}) {  // NEAREST, LINEAR
      Gltf g;
      const int p = g.floats(kTri, "VEC3", 3), n = g.floats(nrm, "VEC3", 3);
      // Vertex 0 at texel (1, 0)'s centre, vertex 1 at texel (1, 1)'s, vertex 2 in the middle.
      const int uv = g.floats({0.75f, 0.25f, 0.75f, 0.75f, 0.5f, 0.5f}, "VEC2", 2);
      const prt::MeshData m = load_text(dir, g.text(
          "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(p) + ",\"NORMAL\":" +
          std::to_string(n) + ",\"TEXCOORD_0\":" + std::to_string(uv) + "},\"material\":0}]}],"
          "\"materials\":[{\"pbrMetallicRoughness\":{\"baseColorFactor\":[0.5,1,1,1],\"baseColorTexture\":{\"index\":0}}}],"
          "\"textures\":[{\"source\":0,\"sampler\":0}],\"images\":[{\"uri\":\"tex.png\"}],"
          "\"samplers\":[{\"magFilter\":" + std::string(filter) + ",\"wrapS\":33071,\"wrapT\":33071}],"
          "\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}]"));
      INFO("magFilter " << filter);
      REQUIRE(m.albedo.size() == 9);
      // Per vertex, the texture averaged over the vertex's area (its barycentric cell). Under
      // NEAREST vertex 0's cell lies in texel (1, 0) and vertex 1's in texel (1, 1) (their
      // border is v = 0.5): each is that texel, decoded (1e-6: float rounding). Vertex 2's cell
      // straddles the two evenly: their mean, to the cell's sampling (about 1/8 of the difference).
      if (std::string(filter) == "9728") {
        CHECK(m.albedo[0] == Approx(0.5 * decode(0)).margin(1e-6));
        CHECK(m.albedo[1] == Approx(decode(128)).margin(1e-6));
        CHECK(m.albedo[3] == Approx(0.5 * decode(188)).margin(1e-6));
        CHECK(m.albedo[5] == Approx(decode(188)).margin(1e-6));
        CHECK(m.albedo[6] == Approx(0.5 * (decode(0) + decode(188)) / 2).margin(0.125 * 0.5 * decode(188)));
        CHECK(m.albedo[7] == Approx((decode(128) + decode(188)) / 2).margin(0.125 * (decode(188) - decode(128))));
      } else {
        // Under LINEAR, decoded before filtering: within the range of the four decoded texels'
        // values the triangle's bilinear field spans (the texel-level sampling of LINEAR is the
        // texel bake's checker test's, tests/test_texels.cpp).
        CHECK(m.albedo[1] > decode(0));
        CHECK(m.albedo[1] < decode(188));
      }
    }
  }
  SECTION("baseColorTexture per vertex: a fine checker averages to its mean, not a point's colour") {
    // A 64 x 64 checker of sRGB codes 40 and 220 over a quad of UV [0, 1]^2, NEAREST: every
    // vertex's cell (a third of each of its triangles) covers hundreds of the checker's squares,
    // so its average is the checker's mean to a few % of the contrast; a point sample would be
    // one of the two colours (half the contrast off).
    std::vector<unsigned char> px(64 * 64 * 3);
    for (int b = 0; b < 64; ++b)
      for (int a = 0; a < 64; ++a) std::memset(&px[3 * size_t(64 * b + a)], (a + b) % 2 ? 220 : 40, 3);
    REQUIRE(stbi_write_png(dir.file("checker.png").c_str(), 64, 64, 3, px.data(), 64 * 3) != 0);
    Gltf g;
    const int p = g.floats({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0, 1, 1, 0, 0, 1, 0}, "VEC3", 3);
    const int n = g.floats({0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}, "VEC3", 3);
    const int uv = g.floats({0, 0, 1, 0, 1, 1, 0, 0, 1, 1, 0, 1}, "VEC2", 2);
    const prt::MeshData m = load_text(dir, g.text(
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(p) + ",\"NORMAL\":" +
        std::to_string(n) + ",\"TEXCOORD_0\":" + std::to_string(uv) + "},\"material\":0}]}],"
        "\"materials\":[{\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":0}}}],"
        "\"textures\":[{\"source\":0,\"sampler\":0}],\"images\":[{\"uri\":\"checker.png\"}],"
        "\"samplers\":[{\"magFilter\":9728,\"wrapS\":33071,\"wrapT\":33071}],"
        "\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}]"));
    auto decode = [](double c) { c /= 255.0; return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); };
    const double lo = decode(40), hi = decode(220), mean = 0.5 * (lo + hi);
    REQUIRE(m.albedo.size() >= 3 * 4);
    for (size_t i = 0; i < m.albedo.size(); ++i) {
      CAPTURE(i);
      CHECK(std::abs(m.albedo[i] - mean) < 0.05 * (hi - lo));
    }
    // And the texture is kept in the mesh for the texel bake, with each corner's UV.
    REQUIRE(m.textures.size() == 1);
    CHECK(m.corner_texture == std::vector<int32_t>(6, 0));
    CHECK(m.corner_texture_uv.size() == 12);
  }
  SECTION("a primitive without material next to one with a factor gets albedo 1") {
    Gltf g;
    const int p = g.floats(kTri, "VEC3", 3);
    const prt::MeshData m = load_text(dir, g.text(
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(p) + "},\"material\":0},"
        "{\"attributes\":{\"POSITION\":" + std::to_string(p) + "}}]}],"
        "\"materials\":[{\"pbrMetallicRoughness\":{\"baseColorFactor\":[0.2,0.4,0.6,1]}}],"
        "\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}]"));
    REQUIRE(m.albedo.size() == 18);
    CHECK(m.albedo[0] == 0.2f);
    CHECK(m.albedo[2] == 0.6f);
    CHECK(m.albedo[9] == 1.0f);
  }
}

TEST_CASE("gltf: points and lines primitives are scene warnings", "[gltf]") {
  prt_test::TempDir dir("gltf_lines");
  Gltf g;
  const int p = g.floats(kTri, "VEC3", 3);
  const std::string path = dir.file("mixed.gltf");
  prt_test::write_file(path, g.text(
      "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(p) + "},\"mode\":1},"
      "{\"attributes\":{\"POSITION\":" + std::to_string(p) + "}},"
      "{\"attributes\":{\"POSITION\":" + std::to_string(p) + "},\"mode\":0}]}],"
      "\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}]"));
  prt_test::Context ctx;
  prt_scene* scene = nullptr;
  REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
  REQUIRE(prt_scene_load_mesh(scene, path.c_str(), nullptr) == PRT_OK);
  size_t nv = 0, nw = 0;
  REQUIRE(prt_scene_vertex_count(scene, &nv) == PRT_OK);
  CHECK(nv == 3);  // only the triangle primitive's vertices
  REQUIRE(prt_scene_warning_count(scene, &nw) == PRT_OK);
  std::vector<std::string> w;
  for (size_t i = 0; i < nw; ++i) {
    const char* s = nullptr;
    REQUIRE(prt_scene_warning(scene, i, &s) == PRT_OK);
    w.push_back(s);
  }
  auto has = [&](const std::string& part) {
    for (const auto& x : w)
      if (x.find(path) != std::string::npos && x.find(part) != std::string::npos) return true;
    return false;
  };
  CHECK(has("mesh 0 primitive 0: mode LINES has no triangles: skipped"));
  CHECK(has("mesh 0 primitive 2: mode POINTS has no triangles: skipped"));
  CHECK(has("mesh 0 primitive 1: no NORMAL attribute: area-weighted vertex normals computed"));
  prt_scene_destroy(scene);
}

TEST_CASE("gltf: errors name the file and the accessor or primitive", "[gltf]") {
  prt_test::TempDir dir("gltf_errors");
  auto message = [&](const std::string& text, prt_status want) {
    const std::string path = dir.file("bad.gltf");
    prt_test::write_file(path, text);
    try {
      prt::load_mesh(path);
    } catch (const prt::Error& e) {
      CHECK(e.status() == want);
      const std::string m = e.what();
      CHECK(m.rfind(path + ": ", 0) == 0);
      return m;
    }
    FAIL("no error");
    return std::string();
  };
  Gltf g;
  const int p = g.floats(kTri, "VEC3", 3);
  // NORMAL of the wrong type, and an index accessor of floats.
  const int n2 = g.floats({0, 0, 0, 0, 0, 0}, "VEC2", 2);
  CHECK_THAT(message(g.text("\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(p) +
                            ",\"NORMAL\":" + std::to_string(n2) + "}}]}],\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}]"),
                     PRT_ERROR_BAD_INPUT),
             Catch::Contains("mesh 0 primitive 0: accessor 1 (NORMAL) has type VEC2, not VEC3"));
  CHECK_THAT(message(g.text("\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(p) +
                            "},\"indices\":" + std::to_string(p) + "}]}],\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}]"),
                     PRT_ERROR_BAD_INPUT),
             Catch::Contains("mesh 0 primitive 0: accessor 0 (indices) has type VEC3, not SCALAR"));
  CHECK_THAT(message(g.text("\"extensionsRequired\":[\"KHR_texture_transform\"],\"meshes\":[],\"nodes\":[],\"scenes\":[]"),
                     PRT_ERROR_UNSUPPORTED),
             Catch::Contains("requires glTF extension KHR_texture_transform"));
  CHECK_THAT(message(g.text("\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(p) +
                            "},\"material\":3}]}],\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}]"),
                     PRT_ERROR_BAD_INPUT),
             Catch::Contains("mesh 0 primitive 0: material 3 does not exist"));
}
