// The mesh loader (lib/mesh/mesh.cpp): OBJ/PLY/OFF/STL through OpenMesh, the vertex identity
// rule (a file vertex is one vertex per distinct (normal, albedo) it is used with; two file
// vertices are never merged), the vertex order, fan triangulation in file order, degenerate
// triangles, unused vertices and the error paths.
//
// Data: tests/data/meshes (see its README) and the homework's tests/data/games202/mary.obj. The
// small meshes are written by the tests into a temporary folder.

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "mesh/mesh.hpp"
#include "prt.h"
#include "support.hpp"

using prt::MeshData;
using prt_test::TempDir;
using prt_test::write_file;

namespace {

using Vec = std::array<float, 3>;

Vec position(const MeshData& m, uint32_t v) {
  return {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]};
}
Vec normal(const MeshData& m, uint32_t v) {
  return {m.normals[3 * v], m.normals[3 * v + 1], m.normals[3 * v + 2]};
}
Vec albedo(const MeshData& m, uint32_t v) {
  return {m.albedo[3 * v], m.albedo[3 * v + 1], m.albedo[3 * v + 2]};
}
// The position of corner k of file triangle t.
Vec corner(const MeshData& m, size_t t, int k) { return position(m, m.file_corners[3 * t + size_t(k)]); }

double length(const Vec& v) { return std::sqrt(double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2]); }

struct Outcome {
  prt_status status = PRT_OK;
  std::string message;
};

Outcome try_load(const std::string& path) {
  Outcome o;
  try {
    prt::load_mesh(path);
  } catch (const prt::Error& e) {
    o.status = e.status();
    o.message = e.what();
  }
  return o;
}

std::string vertex_line(const Vec& p) {
  std::ostringstream s;
  s.precision(9);
  s << "v " << p[0] << " " << p[1] << " " << p[2] << "\n";
  return s.str();
}

// The cube [-1, 1]^3: 8 shared vertices, 6 outward CCW quads, -z +z -y +y -x +x.
const Vec kCubeV[8] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                       {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
const int kCubeF[6][4] = {{1, 4, 3, 2}, {5, 6, 7, 8}, {1, 2, 6, 5},
                          {4, 8, 7, 3}, {1, 5, 8, 4}, {2, 3, 7, 6}};
const Vec kCubeN[6] = {{0, 0, -1}, {0, 0, 1}, {0, -1, 0}, {0, 1, 0}, {-1, 0, 0}, {1, 0, 0}};

std::string cube_obj(bool with_normals) {
  std::string s = "# unit cube\n";
  for (const Vec& v : kCubeV) s += vertex_line(v);
  if (with_normals)
    for (const Vec& n : kCubeN)
      s += "vn " + std::to_string(int(n[0])) + " " + std::to_string(int(n[1])) + " " +
           std::to_string(int(n[2])) + "\n";
  for (int f = 0; f < 6; ++f) {
    s += "f";
    for (int k = 0; k < 4; ++k) {
      s += " " + std::to_string(kCubeF[f][k]);
      if (with_normals) s += "//" + std::to_string(f + 1);
    }
    s += "\n";
  }
  return s;
}

void append_f32(std::string& s, float x) {
  unsigned char b[4];
  std::memcpy(b, &x, 4);  // the tests run on little-endian hosts (x86-64, arm64)
  s.append(reinterpret_cast<const char*>(b), 4);
}
void append_u32(std::string& s, uint32_t x) {
  for (int i = 0; i < 4; ++i) s.push_back(char((x >> (8 * i)) & 0xff));
}

}  // namespace

TEST_CASE("cornell box: negative indices and fan triangulation - usemtl Kd is the albedo", "[mesh]") {
  const MeshData m = prt::load_mesh(prt_test::data_path("meshes/cornell_box.obj"));
  // 18 quads written with negative indices (the front wall's face is commented out).
  REQUIRE(m.file_corners.size() == 3 * 36);
  REQUIRE(m.triangles.size() == 3 * 36);
  CHECK(m.degenerate_triangles == 0);
  // 76 `v`, the front wall's 4 are used by no face (kept in place). Every wall lists its own
  // vertices, so the computed normals stay flat and each `v` has one normal and one colour (no
  // split vertices): 76 vertices, in file order.
  CHECK(m.unused_vertices == 4);
  CHECK(m.positions.size() == 3 * 76);
  CHECK(m.normals_computed);
  CHECK(m.warnings.empty());
  REQUIRE(m.albedo.size() == m.positions.size());

  // File face 1, "f 8 7 6 5" (positive indices, written backwards): its first fan triangle.
  CHECK(corner(m, 2, 0) == Vec{290.0f, 0.0f, 114.0f});
  CHECK(corner(m, 2, 1) == Vec{240.0f, 0.0f, 272.0f});
  CHECK(corner(m, 2, 2) == Vec{82.0f, 0.0f, 225.0f});

  // File face 7 is the red wall, "f -4 -3 -2 -1" after its four `v` lines:
  //   v 552.8 0.0 0.0 / v 549.6 0.0 559.2 / v 556.0 548.8 559.2 / v 556.0 548.8 0.0
  const Vec red[4] = {{552.8f, 0.0f, 0.0f}, {549.6f, 0.0f, 559.2f}, {556.0f, 548.8f, 559.2f},
                      {556.0f, 548.8f, 0.0f}};
  CHECK(corner(m, 14, 0) == red[0]);
  CHECK(corner(m, 14, 1) == red[1]);
  CHECK(corner(m, 14, 2) == red[2]);
  CHECK(corner(m, 15, 0) == red[0]);
  CHECK(corner(m, 15, 1) == red[2]);
  CHECK(corner(m, 15, 2) == red[3]);
  for (size_t t = 14; t <= 15; ++t) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = m.file_corners[3 * t + size_t(k)];
      CHECK(albedo(m, v) == Vec{1.0f, 0.0f, 0.0f});  // cornell_box.mtl: newmtl red, Kd 1 0 0
      CHECK(normal(m, v)[0] < -0.999f);                // the wall faces into the box (-x)
    }
  }
  // File face 6, the green wall (Kd 0 1 0), at x = 0.
  for (size_t t = 12; t <= 13; ++t) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = m.file_corners[3 * t + size_t(k)];
      CHECK(position(m, v)[0] == 0.0f);
      CHECK(albedo(m, v) == Vec{0.0f, 1.0f, 0.0f});
    }
  }
  // The floor (white, Kd 1 1 1) and the light (Kd 1 1 1, its Ka 20 is not albedo).
  for (size_t t : {size_t(0), size_t(1), size_t(6), size_t(7)}) {
    for (int k = 0; k < 3; ++k) CHECK(albedo(m, m.file_corners[3 * t + size_t(k)]) == Vec{1, 1, 1});
  }
  CHECK(normal(m, m.file_corners[0]) == Vec{0.0f, 1.0f, 0.0f});  // the floor faces up, exactly
}

TEST_CASE("OBJ materials: Kd at full precision - undefined materials and a missing mtllib warn", "[mesh]") {
  TempDir dir("mesh-mtl");
  write_file(dir.file("m.mtl"), "# two materials\nnewmtl a\nKd 0.3 0.7 0.1\nnewmtl grey\nKd 0.25\n");
  write_file(dir.file("m.obj"),
             "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
             "usemtl a\nf 1 2 3\nusemtl grey\nf 2 4 3\nusemtl nothing\nf 1 3 4\n");
  const MeshData m = prt::load_mesh(dir.file("m.obj"));
  REQUIRE(m.albedo.size() == m.positions.size());
  // OpenMesh alone would give 77/255 = 0.30196 (it quantises Kd to 8 bits).
  CHECK(albedo(m, m.file_corners[0]) == Vec{0.3f, 0.7f, 0.1f});
  CHECK(albedo(m, m.file_corners[3]) == Vec{0.25f, 0.25f, 0.25f});  // "Kd r" is grey
  CHECK(albedo(m, m.file_corners[6]) == Vec{1.0f, 1.0f, 1.0f});     // no Kd: albedo 1
  // Material boundaries split vertices: 3 + 3 + 3 corners, all with distinct albedo.
  CHECK(m.positions.size() == 3 * 9);
  bool undefined = false, uncoloured = false;
  for (const auto& w : m.warnings) {
    undefined = undefined || w.find("nothing") != std::string::npos;
    uncoloured = uncoloured || w.find("1 faces have no material colour") != std::string::npos;
  }
  CHECK(undefined);
  CHECK(uncoloured);

  // A missing library is a warning, not an error, and gives no albedo.
  write_file(dir.file("n.obj"), "mtllib gone.mtl\nusemtl a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const MeshData n = prt::load_mesh(dir.file("n.obj"));
  CHECK(n.albedo.empty());
  REQUIRE(n.warnings.size() == 1);
  CHECK(n.warnings[0] == "mtllib gone.mtl not found: no albedo");
}

TEST_CASE("OBJ vertex colours (v x y z r g b) are the albedo, times Kd, 8-bit codes read as code / 255", "[mesh]") {
  // Issue 27: trimesh and MeshLab write vertex colours on the `v` lines; they were dropped.
  TempDir dir("mesh-vcolour");
  // 0.00392157 is 1/255 printed with 8 decimals: read as 1.0f / 255.0f, as a PLY's 8-bit colour.
  write_file(dir.file("c.obj"), "v 0 0 0 0.00392157 0.5 1\nv 1 0 0 0.25 0.25 0.25 # grey\nv 0 1 0 1 0 0\nf 1 2 3\n");
  const MeshData m = prt::load_mesh(dir.file("c.obj"));
  REQUIRE(m.albedo.size() == m.positions.size());
  CHECK(albedo(m, 0) == Vec{1.0f / 255.0f, 0.5f, 1.0f});
  CHECK(albedo(m, 1) == Vec{0.25f, 0.25f, 0.25f});
  CHECK(albedo(m, 2) == Vec{1.0f, 0.0f, 0.0f});
  CHECK(m.warnings.empty());
  // With a material: the product; a `v` line without a colour counts as 1 (a warning).
  write_file(dir.file("m.mtl"), "newmtl half\nKd 0.5 0.5 0.5\n");
  write_file(dir.file("k.obj"), "mtllib m.mtl\nv 0 0 0 1 0.5 0.25\nv 1 0 0\nv 0 1 0 1 1 1\nusemtl half\nf 1 2 3\n");
  const MeshData k = prt::load_mesh(dir.file("k.obj"));
  CHECK(albedo(k, 0) == Vec{0.5f, 0.25f, 0.125f});
  CHECK(albedo(k, 1) == Vec{0.5f, 0.5f, 0.5f});
  REQUIRE(k.warnings.size() == 1);
  CHECK(k.warnings[0].find("1 of 3 `v` lines have no colour: albedo 1 for them (times their face's Kd)") != std::string::npos);
  // A colour that is not a number is an error naming the file and line.
  write_file(dir.file("bad.obj"), "v 0 0 0\nv 1 0 0 1 nan? 1\nv 0 1 0\nf 1 2 3\n");
  CHECK_THROWS_WITH(prt::load_mesh(dir.file("bad.obj")), Catch::Contains("bad.obj: line 2: vertex 2: colour 'nan?' is not a number"));
}

TEST_CASE("a cube with per-face vn keeps its hard edges: 24 vertices", "[mesh]") {
  TempDir dir("mesh-cube");
  write_file(dir.file("cube.obj"), cube_obj(true));
  const MeshData m = prt::load_mesh(dir.file("cube.obj"));
  REQUIRE(m.file_corners.size() == 3 * 12);
  CHECK(m.triangles == m.file_corners);
  CHECK(m.positions.size() == 3 * 24);  // 8 positions x 3 normals each
  CHECK_FALSE(m.normals_computed);
  CHECK(m.albedo.empty());
  CHECK(m.warnings.empty());
  for (size_t t = 0; t < 12; ++t) {
    const Vec& face_normal = kCubeN[t / 2];  // two fan triangles per quad, in file order
    for (int k = 0; k < 3; ++k) CHECK(normal(m, m.file_corners[3 * t + size_t(k)]) == face_normal);
  }
  // Every vertex is used, and no two vertices share both position and normal.
  for (uint32_t a = 0; a < 24; ++a)
    for (uint32_t b = a + 1; b < 24; ++b)
      CHECK_FALSE((position(m, a) == position(m, b) && normal(m, a) == normal(m, b)));
}

TEST_CASE("the same cube without vn: 8 vertices with area-weighted (diagonal) normals", "[mesh]") {
  TempDir dir("mesh-cube");
  write_file(dir.file("cube.obj"), cube_obj(false));
  const MeshData m = prt::load_mesh(dir.file("cube.obj"));
  REQUIRE(m.positions.size() == 3 * 8);
  CHECK(m.file_corners.size() == 3 * 12);
  CHECK(m.normals_computed);
  const float d = float(1.0 / std::sqrt(3.0));
  for (uint32_t v = 0; v < 8; ++v) {
    const Vec p = position(m, v), n = normal(m, v);
    // Each quad adds its whole area once to each of its corners, so the three faces at a
    // corner weigh the same whatever the diagonal of the fan: exactly the diagonal.
    for (int i = 0; i < 3; ++i) CHECK(n[size_t(i)] == Approx(p[size_t(i)] * d).margin(1e-7));
    CHECK(length(n) == Approx(1.0).margin(1e-6));
  }
}

TEST_CASE("polygons are fan-triangulated from their first corner in file order", "[mesh]") {
  TempDir dir("mesh-fan");
  const Vec v[9] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},                   // quad
                    {3, 0, 0}, {4, 0, 0}, {4.5f, 1, 0}, {3.5f, 2, 0}, {2.5f, 1, 0}};  // pentagon
  std::string obj;
  for (const Vec& p : v) obj += vertex_line(p);
  obj += "f 1 2 3 4\nf 5 6 7 8 9\n";
  write_file(dir.file("fan.obj"), obj);
  const MeshData m = prt::load_mesh(dir.file("fan.obj"));
  // (v0 v1 v2) (v0 v2 v3) for the quad, then (v0 v1 v2) (v0 v2 v3) (v0 v3 v4) for the pentagon.
  const int expect[5][3] = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}, {4, 7, 8}};
  REQUIRE(m.file_corners.size() == 15);
  for (size_t t = 0; t < 5; ++t)
    for (int k = 0; k < 3; ++k) CHECK(corner(m, t, k) == v[expect[t][k]]);
  CHECK(m.triangles == m.file_corners);

  // The same through OFF (OpenMesh's OFF reader) and PLY.
  write_file(dir.file("fan.off"),
             "OFF\n9 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 0\n4 0 0\n4.5 1 0\n3.5 2 0\n2.5 1 0\n"
             "4 0 1 2 3\n5 4 5 6 7 8\n");
  const MeshData o = prt::load_mesh(dir.file("fan.off"));
  REQUIRE(o.file_corners.size() == 15);
  for (size_t t = 0; t < 5; ++t)
    for (int k = 0; k < 3; ++k) CHECK(corner(o, t, k) == v[expect[t][k]]);
}

TEST_CASE("degenerate triangles stay in file_corners and leave triangles", "[mesh]") {
  TempDir dir("mesh-degenerate");
  // bbox (0..2, 0..1, 0..1): d^2 = 6, so the threshold is area <= 6e-12.
  write_file(dir.file("d.obj"),
             "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nv 0 0 1\nv 0.5 1e-12 0\nv 0.5 1e-7 0\n"
             "f 1 2 3\n"   // fine
             "f 1 2 2\n"   // repeated vertex: OpenMesh drops this face, prt keeps its corners
             "f 1 2 4\n"   // collinear: zero area
             "f 1 2 6\n"   // area 5e-13: under the threshold
             "f 1 2 7\n"   // area 5e-8: a sliver, but kept
             "f 1 3 5\n");  // fine
  const MeshData m = prt::load_mesh(dir.file("d.obj"));
  REQUIRE(m.file_corners.size() == 3 * 6);
  CHECK(m.degenerate_triangles == 3);
  REQUIRE(m.triangles.size() == 3 * 3);
  CHECK(corner(m, 1, 0) == Vec{0, 0, 0});
  CHECK(corner(m, 1, 1) == Vec{1, 0, 0});
  CHECK(corner(m, 1, 2) == Vec{1, 0, 0});
  CHECK(corner(m, 2, 2) == Vec{2, 0, 0});
  // triangles = file triangles 0, 4 and 5, with the same vertex indices.
  const std::vector<uint32_t> kept = {m.file_corners[0],  m.file_corners[1],  m.file_corners[2],
                                      m.file_corners[12], m.file_corners[13], m.file_corners[14],
                                      m.file_corners[15], m.file_corners[16], m.file_corners[17]};
  CHECK(m.triangles == kept);
  CHECK(m.unused_vertices == 0);  // vertices of degenerate triangles are used (file_corners)
  for (size_t i = 0; i < m.normals.size() / 3; ++i) CHECK(length(normal(m, uint32_t(i))) == Approx(1.0));

  // A repeated index in PLY (OpenMesh passes it through), and a mesh with only degenerate
  // triangles is an error.
  write_file(dir.file("d.ply"),
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
             "property float z\nelement face 2\nproperty list uchar int vertex_indices\n"
             "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 1\n");
  const MeshData p = prt::load_mesh(dir.file("d.ply"));
  CHECK(p.file_corners.size() == 6);
  CHECK(p.triangles.size() == 3);
  CHECK(p.degenerate_triangles == 1);
  write_file(dir.file("flat.obj"), "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\nf 1 1 2\n");
  const Outcome o = try_load(dir.file("flat.obj"));
  CHECK(o.status == PRT_ERROR_BAD_INPUT);
  CHECK(o.message.find("degenerate") != std::string::npos);
}

TEST_CASE("unused vertices are kept in place, so the others keep their indices", "[mesh]") {
  TempDir dir("mesh-unused");
  write_file(dir.file("u.obj"), "v 0 0 0\nv 1 0 0\nv 5 5 5\nv 0 1 0\nf 1 2 4\n");
  const MeshData m = prt::load_mesh(dir.file("u.obj"));
  CHECK(m.unused_vertices == 1);
  REQUIRE(m.positions.size() == 12);
  CHECK(m.file_corners == std::vector<uint32_t>{0, 1, 3});
  CHECK(m.triangles == m.file_corners);
  CHECK(position(m, 2) == Vec{5, 5, 5});
  CHECK(position(m, 3) == Vec{0, 1, 0});
  CHECK(normal(m, 0) == Vec{0, 0, 1});
  CHECK(normal(m, 2) == Vec{0, 0, 1});  // on no face: (0, 0, 1), the file has no normal for it

  // PLY: a vertex on no face keeps the file's own normal and colour.
  write_file(dir.file("u.ply"),
             "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
             "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
             "property uchar red\nproperty uchar green\nproperty uchar blue\n"
             "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
             "0 0 0 0 0 1 255 255 255\n1 0 0 0 0 1 255 255 255\n5 5 5 0 3 0 0 255 0\n"
             "0 1 0 0 0 1 255 255 255\n3 0 1 3\n");
  const MeshData p = prt::load_mesh(dir.file("u.ply"));
  CHECK(p.unused_vertices == 1);
  REQUIRE(p.positions.size() == 12);
  CHECK(p.file_corners == std::vector<uint32_t>{0, 1, 3});
  CHECK(position(p, 2) == Vec{5, 5, 5});
  CHECK(normal(p, 2) == Vec{0, 1, 0});
  CHECK(albedo(p, 2) == Vec{0, 1, 0});
}

TEST_CASE("a zero normal in the file falls back to the area-weighted one", "[mesh]") {
  TempDir dir("mesh-zero-normal");
  write_file(dir.file("z.obj"),
             "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nvn 0 0 5\nf 1//1 2//2 3//2\n");
  const MeshData m = prt::load_mesh(dir.file("z.obj"));
  CHECK_FALSE(m.normals_computed);
  REQUIRE(m.positions.size() == 9);
  for (uint32_t v = 0; v < 3; ++v) CHECK(normal(m, v) == Vec{0, 0, 1});  // 5 is renormalised
  REQUIRE(m.warnings.size() == 1);
  CHECK(m.warnings[0].find("1 corners have a zero") != std::string::npos);
}

TEST_CASE("mesh errors: non-finite positions - missing file - unknown format - bad indices", "[mesh]") {
  TempDir dir("mesh-errors");
  SECTION("NaN and Inf positions name the vertex") {
    write_file(dir.file("nan.obj"), "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
    Outcome o = try_load(dir.file("nan.obj"));
    CHECK(o.status == PRT_ERROR_BAD_INPUT);
    CHECK(o.message.rfind(dir.file("nan.obj") + ": vertex 2 has a non-finite position", 0) == 0);
    write_file(dir.file("inf.obj"), "v 0 0 0\nv 1 0 0\nv 0 1e39 0\nf 1 2 3\n");  // > FLT_MAX
    o = try_load(dir.file("inf.obj"));
    CHECK(o.status == PRT_ERROR_BAD_INPUT);
    CHECK(o.message.find("vertex 3 has a non-finite position") != std::string::npos);
    // An unused vertex too.
    write_file(dir.file("unused.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv inf 0 0\nf 1 2 3\n");
    CHECK(try_load(dir.file("unused.obj")).message.find("vertex 4 has a non-finite") !=
          std::string::npos);
    // Binary PLY (the value reaches prt through OpenMesh; vertices count from 0 in PLY).
    std::string ply =
        "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
        "property float y\nproperty float z\nelement face 1\n"
        "property list uchar int vertex_indices\nend_header\n";
    const float xyz[9] = {0, 0, 0, std::nanf(""), 0, 0, 0, 1, 0};
    for (float x : xyz) append_f32(ply, x);
    ply.push_back(3);
    for (uint32_t i : {0u, 1u, 2u}) append_u32(ply, i);
    write_file(dir.file("nan.ply"), ply);
    o = try_load(dir.file("nan.ply"));
    CHECK(o.status == PRT_ERROR_BAD_INPUT);
    CHECK(o.message == dir.file("nan.ply") + ": vertex 1 has a non-finite position");
    write_file(dir.file("inf.off"), "OFF\n3 1 0\n0 0 0\n1 0 0\n0 inf 0\n3 0 1 2\n");
    o = try_load(dir.file("inf.off"));
    CHECK(o.status == PRT_ERROR_BAD_INPUT);
    CHECK(o.message == dir.file("inf.off") + ": vertex 2 has a non-finite position");
  }
  SECTION("a missing file is an I/O error and an unknown extension unsupported") {
    Outcome o = try_load(dir.file("missing.obj"));
    CHECK(o.status == PRT_ERROR_IO);
    CHECK(o.message == dir.file("missing.obj") + ": cannot open: " + std::strerror(ENOENT));
    write_file(dir.file("points.xyz"), "0 0 0\n1 0 0\n0 1 0\n");
    o = try_load(dir.file("points.xyz"));
    CHECK(o.status == PRT_ERROR_UNSUPPORTED);
    CHECK(o.message.rfind(dir.file("points.xyz") + ": unsupported mesh format '.xyz'", 0) == 0);
    CHECK(try_load(dir.path).status == PRT_ERROR_IO);  // a folder
  }
  SECTION("garbage and empty files are errors and not crashes") {
    std::mt19937 rng(202);
    std::string junk(4096, '\0');
    for (char& c : junk) c = char(rng() & 0xff);
    for (const char* ext : {".obj", ".ply", ".off", ".stl"}) {
      INFO(ext);
      write_file(dir.file(std::string("junk") + ext), junk);
      Outcome o = try_load(dir.file(std::string("junk") + ext));
      CHECK(o.status == PRT_ERROR_BAD_INPUT);
      CHECK(o.message.rfind(dir.file(std::string("junk") + ext) + ": ", 0) == 0);
      write_file(dir.file(std::string("empty") + ext), "");
      CHECK(try_load(dir.file(std::string("empty") + ext)).status == PRT_ERROR_BAD_INPUT);
    }
    Outcome o = try_load(dir.file("empty.obj"));
    CHECK(o.message == dir.file("empty.obj") + ": the mesh has no faces");
    o = try_load(dir.file("junk.ply"));
    CHECK(o.message.rfind(dir.file("junk.ply") + ": cannot read mesh (OpenMesh failed)", 0) == 0);
    write_file(dir.file("points.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    CHECK(try_load(dir.file("points.obj")).status == PRT_ERROR_BAD_INPUT);
  }
  SECTION("corrupt counts fail fast instead of looping in OpenMesh") {
    // OpenMesh would loop 4e9 times over this corner count (no end-of-file test there).
    write_file(dir.file("count.off"), "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4000000000 0 1 2\n");
    Outcome o = try_load(dir.file("count.off"));
    CHECK(o.status == PRT_ERROR_BAD_INPUT);
    CHECK(o.message.find("runs past the end of the file") != std::string::npos);
    write_file(dir.file("faces.off"), "OFF\n3 4000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    CHECK(try_load(dir.file("faces.off")).status == PRT_ERROR_BAD_INPUT);
    std::string ply =
        "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
        "property float y\nproperty float z\nelement face 1\n"
        "property list int int vertex_indices\nend_header\n";
    for (float x : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) append_f32(ply, x);
    append_u32(ply, 0x7ffffff0u);
    for (uint32_t i : {0u, 1u, 2u}) append_u32(ply, i);
    write_file(dir.file("count.ply"), ply);
    CHECK(try_load(dir.file("count.ply")).status == PRT_ERROR_BAD_INPUT);
    write_file(dir.file("count_ascii.ply"),
               "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
               "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
               "end_header\n0 0 0\n1 0 0\n0 1 0\n4000000000 0 1 2\n");
    CHECK(try_load(dir.file("count_ascii.ply")).status == PRT_ERROR_BAD_INPUT);
  }
  SECTION("indices out of range and malformed lines") {
    write_file(dir.file("range.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
    Outcome o = try_load(dir.file("range.obj"));
    CHECK(o.status == PRT_ERROR_BAD_INPUT);
    CHECK(o.message == dir.file("range.obj") +
                           ": line 4: face refers to vertex 9 (resolved), but the file has 3 vertices");
    write_file(dir.file("neg.obj"), "v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n");  // -3: none yet
    CHECK(try_load(dir.file("neg.obj")).status == PRT_ERROR_BAD_INPUT);
    write_file(dir.file("zero.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
    CHECK(try_load(dir.file("zero.obj")).message.find("malformed face corner '0'") !=
          std::string::npos);
    write_file(dir.file("vn.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//2 3//1\n");
    CHECK(try_load(dir.file("vn.obj")).message.find("normal 2") != std::string::npos);
    write_file(dir.file("short.obj"), "v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    CHECK(try_load(dir.file("short.obj")).message.find("vertex 1 has fewer than 3") !=
          std::string::npos);
    write_file(dir.file("range.ply"),
               "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
               "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
               "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
    o = try_load(dir.file("range.ply"));
    CHECK(o.status == PRT_ERROR_BAD_INPUT);
    CHECK(o.message == dir.file("range.ply") + ": face 0 refers to vertex 3, but the file has 3 vertices");
    // OFF face colours without the C prefix: OpenMesh would read them as more faces.
    write_file(dir.file("fc.off"), "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2 255 0 0\n3 0 2 3 0 255 0\n");
    CHECK(try_load(dir.file("fc.off")).status == PRT_ERROR_UNSUPPORTED);
  }
}

TEST_CASE("PLY vertex colours become albedo - OFF and STL (ASCII and binary) load", "[mesh]") {
  TempDir dir("mesh-formats");
  SECTION("PLY with uchar colours and normals") {
    write_file(dir.file("c.ply"),
               "ply\nformat ascii 1.0\ncomment a coloured quad\nelement vertex 4\n"
               "property float x\nproperty float y\nproperty float z\n"
               "property float nx\nproperty float ny\nproperty float nz\n"
               "property uchar red\nproperty uchar green\nproperty uchar blue\n"
               "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
               "0 0 0 0 0 2 255 0 0\n1 0 0 0 0 2 0 128 0\n1 1 0 0 0 2 0 0 255\n0 1 0 0 0 2 10 20 30\n"
               "4 0 1 2 3\n");
    const MeshData m = prt::load_mesh(dir.file("c.ply"));
    REQUIRE(m.positions.size() == 12);
    REQUIRE(m.albedo.size() == 12);
    CHECK(m.file_corners == std::vector<uint32_t>{0, 1, 2, 0, 2, 3});
    CHECK_FALSE(m.normals_computed);
    CHECK(albedo(m, 0) == Vec{1.0f, 0.0f, 0.0f});
    CHECK(albedo(m, 1) == Vec{0.0f, 128 / 255.0f, 0.0f});
    CHECK(albedo(m, 2) == Vec{0.0f, 0.0f, 1.0f});
    CHECK(albedo(m, 3) == Vec{10 / 255.0f, 20 / 255.0f, 30 / 255.0f});
    for (uint32_t v = 0; v < 4; ++v) CHECK(normal(m, v) == Vec{0, 0, 1});
  }
  SECTION("PLY float colours (OpenMesh quantises them to 8 bits by truncation)") {
    write_file(dir.file("f.ply"),
               "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
               "property float z\nproperty float red\nproperty float green\nproperty float blue\n"
               "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
               "0 0 0 0.5 0.25 1\n1 0 0 0.5 0.25 1\n0 1 0 0.5 0.25 1\n3 0 1 2\n");
    const MeshData m = prt::load_mesh(dir.file("f.ply"));
    REQUIRE(m.albedo.size() == 9);
    CHECK(albedo(m, 0)[0] == Approx(0.5).margin(1.0 / 255));
    CHECK(albedo(m, 0)[1] == Approx(0.25).margin(1.0 / 255));
    CHECK(albedo(m, 0)[2] == 1.0f);
  }
  SECTION("OFF and COFF") {
    // A tetrahedron, outward.
    write_file(dir.file("t.off"),
               "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
    const MeshData m = prt::load_mesh(dir.file("t.off"));
    CHECK(m.positions.size() == 12);
    CHECK(m.triangles.size() == 12);
    CHECK(m.normals_computed);
    CHECK(m.albedo.empty());
    for (uint32_t v = 0; v < 4; ++v) {
      const Vec p = position(m, v), n = normal(m, v);
      const double out = (p[0] - 0.25) * n[0] + (p[1] - 0.25) * n[1] + (p[2] - 0.25) * n[2];
      CHECK(out > 0);
    }
    write_file(dir.file("c.off"),
               "COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 0 1 2\n");
    const MeshData c = prt::load_mesh(dir.file("c.off"));
    REQUIRE(c.albedo.size() == 9);
    CHECK(albedo(c, 0) == Vec{1, 0, 0});
    CHECK(albedo(c, 2) == Vec{0, 0, 1});
  }
  SECTION("STL in ASCII and binary") {
    // Two facets sharing an edge: OpenMesh merges the equal points, 4 vertices.
    write_file(dir.file("a.stl"),
               "solid square\n"
               " facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n"
               "   vertex 1 1 0\n  endloop\n endfacet\n"
               " facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 1 0\n"
               "   vertex 0 1 0\n  endloop\n endfacet\nendsolid square\n");
    const MeshData a = prt::load_mesh(dir.file("a.stl"));
    CHECK(a.positions.size() == 12);
    CHECK(a.file_corners.size() == 6);
    CHECK(a.normals_computed);  // facet normals are face normals: not used
    CHECK(normal(a, 0) == Vec{0, 0, 1});
    std::string b(80, ' ');
    append_u32(b, 2);
    const float tris[2][12] = {{0, 0, 1, 0, 0, 0, 1, 0, 0, 1, 1, 0}, {0, 0, 1, 0, 0, 0, 1, 1, 0, 0, 1, 0}};
    for (const auto& t : tris) {
      for (float x : t) append_f32(b, x);
      b.append(2, '\0');
    }
    write_file(dir.file("b.STL"), b);  // upper-case extension
    const MeshData s = prt::load_mesh(dir.file("b.STL"));
    CHECK(s.positions == a.positions);
    CHECK(s.file_corners == a.file_corners);
  }
}

TEST_CASE("bunny_5k: one vertex per v/vn pair with unit outward normals", "[mesh]") {
  const MeshData m = prt::load_mesh(prt_test::data_path("meshes/bunny_5k.obj"));
  // "f a//a b//b c//c": every position has exactly one normal, so 2,501 `v` -> 2,501 vertices.
  CHECK(m.positions.size() == 3 * 2501);
  CHECK(m.triangles.size() == 3 * 4998);
  CHECK(m.file_corners == m.triangles);
  CHECK(m.degenerate_triangles == 0);
  CHECK(m.unused_vertices == 0);
  CHECK_FALSE(m.normals_computed);
  CHECK(m.albedo.empty());
  CHECK(m.warnings.empty());
  const size_t nv = m.positions.size() / 3;
  double c[3] = {0, 0, 0};
  for (size_t v = 0; v < nv; ++v)
    for (int i = 0; i < 3; ++i) c[i] += m.positions[3 * v + size_t(i)] / double(nv);
  double mean = 0;
  size_t outward = 0;
  for (uint32_t v = 0; v < nv; ++v) {
    const Vec n = normal(m, v), p = position(m, v);
    REQUIRE(length(n) == Approx(1.0).margin(1e-6));
    const double d = n[0] * (p[0] - c[0]) + n[1] * (p[1] - c[1]) + n[2] * (p[2] - c[2]);
    mean += d / double(nv);
    outward += d > 0;
  }
  CHECK(mean > 0);
  CHECK(outward > nv * 9 / 10);
}

TEST_CASE("mary.obj: the homework's corner count - a missing Marry.mtl is a warning", "[mesh]") {
  std::ostringstream err;
  std::streambuf* old = std::cerr.rdbuf(err.rdbuf());
  MeshData m;
  try {
    m = prt::load_mesh(prt_test::data_path("games202/mary.obj"));
  } catch (...) {
    std::cerr.rdbuf(old);
    throw;
  }
  std::cerr.rdbuf(old);
  CHECK(err.str().empty());  // OpenMesh's "Material file not found" is captured, not printed

  // 10174 triangles -> 30522 corner lines, as the homework's transport.txt has them.
  CHECK(m.file_corners.size() == 30522);
  // Two of them (file faces 171 and 1631) have two corners at the same position: degenerate.
  CHECK(m.degenerate_triangles == 2);
  CHECK(m.triangles.size() == 3 * 10172);
  CHECK(m.unused_vertices == 0);
  CHECK_FALSE(m.normals_computed);
  CHECK(m.albedo.empty());
  REQUIRE(m.warnings.size() == 1);
  CHECK(m.warnings[0] == "mtllib Marry.mtl not found: no albedo");
  // The file's 7419 `v` (1900 of them repeat an earlier one's position along seams, with the
  // same normal: never merged) and 486 split vertices (a `v` used with a second `vn`): 7905,
  // which is also nori's count of distinct v/vt/vn index triples.
  CHECK(m.positions.size() == 3 * 7905);
}

TEST_CASE("area_weighted_normals weighs each triangle by its area", "[mesh]") {
  // A (v0 v1 v2): normal +z, area 0.5. B (v0 v2 v3): normal -x, area 1. v4 is in no triangle.
  const std::vector<float> p = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, -2, 7, 7, 7};
  const std::vector<uint32_t> t = {0, 1, 2, 0, 2, 3};
  const std::vector<float> n = prt::area_weighted_normals(p, t);
  REQUIRE(n.size() == 15);
  const float s = float(1 / std::sqrt(5.0));
  for (int v : {0, 2}) {
    CHECK(n[3 * v] == Approx(-2 * s));
    CHECK(n[3 * v + 1] == Approx(0).margin(1e-7));
    CHECK(n[3 * v + 2] == Approx(s));
  }
  CHECK(std::vector<float>(n.begin() + 3, n.begin() + 6) == std::vector<float>{0, 0, 1});
  CHECK(std::vector<float>(n.begin() + 9, n.begin() + 12) == std::vector<float>{-1, 0, 0});
  CHECK(std::vector<float>(n.begin() + 12, n.end()) == std::vector<float>{0, 0, 1});
  try {
    prt::area_weighted_normals(p, {0, 1, 5});
    FAIL("no error for an index out of range");
  } catch (const prt::Error& e) {
    CHECK(e.status() == PRT_ERROR_INVALID_ARGUMENT);
  }
}

TEST_CASE("meshes load from several threads at once", "[mesh]") {
  // OpenMesh's readers keep global state; load_mesh serialises them.
  const std::string path = prt_test::data_path("meshes/cornell_box.obj");
  const MeshData ref = prt::load_mesh(path);
  std::vector<MeshData> got(4);
  std::vector<std::string> errors(4);
  std::vector<std::thread> threads;
  for (size_t i = 0; i < got.size(); ++i)
    threads.emplace_back([&, i] {
      try {
        got[i] = prt::load_mesh(i % 2 ? path : prt_test::data_path("meshes/bunny_5k.obj"));
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
    });
  for (auto& th : threads) th.join();
  for (size_t i = 0; i < got.size(); ++i) {
    INFO(errors[i]);
    CHECK(errors[i].empty());
    if (i % 2) {
      CHECK(got[i].file_corners == ref.file_corners);
      CHECK(got[i].albedo == ref.albedo);
    } else {
      CHECK(got[i].positions.size() == 3 * 2501);
    }
  }
}

// ------------------------------------------------------------------------------------------
// Vertex order (conventions section 5): vertex i is file vertex i, always (two file vertices
// are never merged); split vertices come after all the file's vertices, in order of first use.

namespace {

// Five file vertices whose first use in the faces (4 3 2 5 1, in OBJ's numbering) is not their
// file order, and a sixth on no face, in the middle of the list.
const Vec kOrderV[6] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {9, 9, 9}, {1, 1, 0}, {2, 0, 0}};
// Faces as 0-based file indices; vertex 3 is on none of them.
const int kOrderF[3][3] = {{4, 2, 1}, {5, 4, 1}, {0, 1, 2}};

void check_file_order(const MeshData& m, const std::string& format) {
  INFO(format);
  REQUIRE(m.positions.size() == 3 * 6);
  for (uint32_t i = 0; i < 6; ++i) CHECK(position(m, i) == kOrderV[i]);
  REQUIRE(m.file_corners.size() == 9);
  for (size_t t = 0; t < 3; ++t)
    for (int k = 0; k < 3; ++k) CHECK(m.file_corners[3 * t + size_t(k)] == uint32_t(kOrderF[t][k]));
  CHECK(m.triangles == m.file_corners);
  CHECK(m.unused_vertices == 1);
  // The vertex on no face keeps its place with a unit normal ((0, 0, 1): the file gives none).
  CHECK(normal(m, 3) == Vec{0, 0, 1});
  for (uint32_t i = 0; i < 6; ++i) CHECK(length(normal(m, i)) == Approx(1.0).margin(1e-6));
}

}  // namespace

TEST_CASE("vertex order: vertex i is file vertex i in OBJ, PLY and OFF, unused ones kept", "[mesh]") {
  TempDir dir("mesh-order");
  std::string obj;
  for (const Vec& p : kOrderV) obj += vertex_line(p);
  for (const auto& f : kOrderF)
    obj += "f " + std::to_string(f[0] + 1) + " " + std::to_string(f[1] + 1) + " " +
           std::to_string(f[2] + 1) + "\n";
  write_file(dir.file("order.obj"), obj);
  check_file_order(prt::load_mesh(dir.file("order.obj")), "obj");

  std::string body;
  for (const Vec& p : kOrderV)
    body += std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]) + "\n";
  std::string faces;
  for (const auto& f : kOrderF)
    faces += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + "\n";
  write_file(dir.file("order.ply"),
             "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\n"
             "property float z\nelement face 3\nproperty list uchar int vertex_indices\n"
             "end_header\n" + body + faces);
  check_file_order(prt::load_mesh(dir.file("order.ply")), "ply");
  write_file(dir.file("order.off"), "OFF\n6 3 0\n" + body + faces);
  check_file_order(prt::load_mesh(dir.file("order.off")), "off");

  // Through the C API: the scene's rows are the file's vertices.
  prt_test::Context ctx;
  prt_scene* s = nullptr;
  REQUIRE(prt_scene_create(ctx, &s) == PRT_OK);
  REQUIRE(prt_scene_load_mesh(s, dir.file("order.obj").c_str(), nullptr) == PRT_OK);
  prt_scene_data d = {sizeof d};
  REQUIRE(prt_scene_get_data(s, &d) == PRT_OK);
  REQUIRE(d.vertex_count == 6);
  for (size_t i = 0; i < 6; ++i)
    CHECK(Vec{d.positions[3 * i], d.positions[3 * i + 1], d.positions[3 * i + 2]} == kOrderV[i]);
  prt_scene_destroy(s);
}

TEST_CASE("vertex order: split vertices follow the file's, in order of first use", "[mesh]") {
  TempDir dir("mesh-split");
  // Two triangles folded along the edge 2-3, each with its own normal (a hard edge), listed
  // so that first use differs from file order: v4 and v3 appear with normal 2 first, then v2
  // and v3 again with normal 1. The file's 4 vertices keep their indices with the normal of
  // their first corner; v3 and v2 with normal 1 are split vertices 4 and 5 (first use: the
  // second face's corners in order, 3 then 2).
  write_file(dir.file("split.obj"),
             "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
             "vn 0 0 1\nvn 1 0 0\n"
             "f 4//2 3//2 2//2\n"
             "f 1//1 3//1 2//1\n");
  const MeshData m = prt::load_mesh(dir.file("split.obj"));
  REQUIRE(m.positions.size() == 3 * 6);
  const Vec file_v[4] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (uint32_t i = 0; i < 4; ++i) CHECK(position(m, i) == file_v[i]);
  CHECK(normal(m, 0) == Vec{0, 0, 1});
  for (uint32_t i = 1; i < 4; ++i) CHECK(normal(m, i) == Vec{1, 0, 0});
  CHECK(position(m, 4) == file_v[2]);
  CHECK(position(m, 5) == file_v[1]);
  CHECK(normal(m, 4) == Vec{0, 0, 1});
  CHECK(normal(m, 5) == Vec{0, 0, 1});
  CHECK(m.file_corners == std::vector<uint32_t>{3, 2, 1, 0, 4, 5});
}

TEST_CASE("vertex order: STL vertices are its distinct points in order of first appearance", "[mesh]") {
  TempDir dir("mesh-stl-order");
  // OpenMesh merges equal points; a facet whose points coincide is dropped, but its points are
  // vertices. Points in order of appearance: P=(0,0,0) Q=(1,0,0) S=(5,5,5) R=(0,1,0); the only
  // face left uses R first, and S is on no face.
  auto facet = [](const char* a, const char* b, const char* c) {
    return std::string(" facet normal 0 0 1\n  outer loop\n   vertex ") + a + "\n   vertex " + b +
           "\n   vertex " + c + "\n  endloop\n endfacet\n";
  };
  write_file(dir.file("o.stl"), "solid o\n" + facet("0 0 0", "0 0 0", "1 0 0") +
                                    facet("5 5 5", "5 5 5", "5 5 5") +
                                    facet("0 1 0", "0 0 0", "1 0 0") + "endsolid o\n");
  const MeshData m = prt::load_mesh(dir.file("o.stl"));
  REQUIRE(m.positions.size() == 3 * 4);
  const Vec pts[4] = {{0, 0, 0}, {1, 0, 0}, {5, 5, 5}, {0, 1, 0}};
  for (uint32_t i = 0; i < 4; ++i) CHECK(position(m, i) == pts[i]);
  CHECK(m.file_corners == std::vector<uint32_t>{3, 0, 1});
  CHECK(m.unused_vertices == 1);
}

TEST_CASE("vertex order: identical file vertices are never merged in OBJ, PLY and OFF", "[mesh]") {
  TempDir dir("mesh-identical");
  // Six `v`, where v3 repeats v1 and v5 repeats v2 (same position; used with the same normal
  // and the same material, so the same triple). Strict index identity: vertex i is file vertex
  // i whatever the triples; only the corners of ONE file vertex with the same normal and albedo
  // share a vertex (face 3 adds none), and a split belongs to its own file vertex (face 5's
  // split of v3 is not face 4's split of v1).
  const Vec file_v[6] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  write_file(dir.file("m.mtl"), "newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n");
  std::string obj = "mtllib m.mtl\n";
  for (const Vec& v : file_v) obj += vertex_line(v);
  obj += "vn 0 0 1\nvn 0 0 -1\nusemtl red\n"
         "f 1//1 2//1 3//1\n"   // 0 1 2
         "f 4//1 5//1 6//1\n"   // 3 4 5: v3, v5 are identical to v1, v2 and keep their own index
         "f 2//1 5//1 6//1\n"   // 1 4 5: the same triples of the same file vertices, no new vertex
         "f 1//2 3//2 2//2\n"   // splits of v0 v2 v1 (normal -z): 6 7 8
         "f 4//2 6//2 5//2\n"   // splits of v3 v5 v4: 9 10 11 (equal to 8 and 7, not merged)
         "usemtl blue\n"
         "f 4//1 5//1 6//1\n";  // splits by albedo of v3 v4 v5: 12 13 14
  write_file(dir.file("same.obj"), obj);
  SECTION("OBJ: same v, vn and Kd") {
    const MeshData m = prt::load_mesh(dir.file("same.obj"));
    REQUIRE(m.positions.size() == 3 * (6 + 9));
    for (uint32_t i = 0; i < 6; ++i) CHECK(position(m, i) == file_v[i]);
    CHECK(m.file_corners ==
          std::vector<uint32_t>{0, 1, 2, 3, 4, 5, 1, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14});
    const uint32_t split_of[9] = {0, 2, 1, 3, 5, 4, 3, 4, 5};
    for (uint32_t k = 0; k < 9; ++k) CHECK(position(m, 6 + k) == file_v[split_of[k]]);
    REQUIRE(m.albedo.size() == m.positions.size());
    for (uint32_t i = 0; i < 15; ++i) {
      INFO("vertex " << i);
      CHECK(normal(m, i) == (i >= 6 && i < 12 ? Vec{0, 0, -1} : Vec{0, 0, 1}));
      CHECK(albedo(m, i) == (i >= 12 ? Vec{0, 0, 1} : Vec{1, 0, 0}));
    }
    CHECK(m.unused_vertices == 0);
  }

  // PLY and COFF: per-vertex normals and colours, so no splits; v3 and v5 repeat v1 and v2 in
  // everything (position, normal, colour) and still keep their indices.
  const char* rows[6] = {"0 0 0", "1 0 0", "0 1 0", "1 0 0", "1 1 0", "0 1 0"};
  const std::string faces = "3 0 1 2\n3 3 4 5\n3 1 4 5\n";
  std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\n"
      "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      "element face 3\nproperty list uchar int vertex_indices\nend_header\n";
  std::string coff = "COFF\n6 3 0\n";
  for (const char* r : rows) {
    ply += std::string(r) + " 0 0 1 255 0 0\n";
    coff += std::string(r) + " 255 0 0 255\n";
  }
  write_file(dir.file("same.ply"), ply + faces);
  write_file(dir.file("same.off"), coff + faces);
  SECTION("PLY and COFF") {
    for (const char* name : {"same.ply", "same.off"}) {
      INFO(name);
      const MeshData f = prt::load_mesh(dir.file(name));
      CHECK(f.positions.size() == 3 * 6);  // the file's vertex count, no splits
      if (f.positions.size() != 3 * 6 || f.albedo.size() != f.positions.size()) continue;
      for (uint32_t i = 0; i < 6; ++i) {
        CHECK(position(f, i) == file_v[i]);
        CHECK(normal(f, i) == Vec{0, 0, 1});  // OFF: computed per file vertex, all faces face +z
        CHECK(albedo(f, i) == Vec{1, 0, 0});
      }
      CHECK(f.file_corners == std::vector<uint32_t>{0, 1, 2, 3, 4, 5, 1, 4, 5});
    }
  }

  SECTION("through the C API: the scene's rows are the file's vertices, then the splits") {
    prt_test::Context ctx;
    prt_scene* s = nullptr;
    REQUIRE(prt_scene_create(ctx, &s) == PRT_OK);
    uint32_t first = 99;
    REQUIRE(prt_scene_load_mesh(s, dir.file("same.obj").c_str(), &first) == PRT_OK);
    CHECK(first == 0);
    prt_scene_data d = {sizeof d};
    REQUIRE(prt_scene_get_data(s, &d) == PRT_OK);
    REQUIRE(d.vertex_count == 15);
    for (size_t i = 0; i < 6; ++i)
      CHECK(Vec{d.positions[3 * i], d.positions[3 * i + 1], d.positions[3 * i + 2]} == file_v[i]);
    prt_scene_destroy(s);
  }
}

TEST_CASE("vertex order: mary.obj's vertex i is its i-th `v` line, splits after", "[mesh]") {
  // The homework's mesh repeats 1900 of its `v` along seams (same position and normal): they
  // keep their indices, so arrays baked from it line up with the file's vertex list.
  const std::string path = prt_test::data_path("games202/mary.obj");
  std::ifstream in(path);
  REQUIRE(in);
  std::vector<Vec> v;
  std::vector<uint32_t> corner_v;  // 0-based file vertex of each corner, in face order
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) == 0) {
      Vec p;
      REQUIRE(std::sscanf(line.c_str() + 2, "%f %f %f", &p[0], &p[1], &p[2]) == 3);
      v.push_back(p);
    } else if (line.rfind("f ", 0) == 0) {
      std::istringstream f(line.substr(2));
      std::string c;
      int n = 0;
      while (f >> c) {
        corner_v.push_back(uint32_t(std::stoul(c.substr(0, c.find('/'))) - 1));  // all positive
        ++n;
      }
      REQUIRE(n == 3);  // Mary is all triangles: corner k of the file is file_corners[k]
    }
  }
  REQUIRE(v.size() == 7419);
  MeshData m;
  {
    std::ostringstream err;
    std::streambuf* old = std::cerr.rdbuf(err.rdbuf());
    try {
      m = prt::load_mesh(path);
    } catch (...) {
      std::cerr.rdbuf(old);
      throw;
    }
    std::cerr.rdbuf(old);
  }
  REQUIRE(m.positions.size() == 3 * (v.size() + 486));
  size_t wrong = 0;
  for (uint32_t i = 0; i < v.size(); ++i) wrong += position(m, i) != v[i];
  CHECK(wrong == 0);
  // Every corner is its file vertex, or a split vertex (numbered after them) at its position.
  REQUIRE(m.file_corners.size() == corner_v.size());
  size_t misplaced = 0;
  for (size_t k = 0; k < corner_v.size(); ++k) {
    const uint32_t got = m.file_corners[k];
    misplaced += got < v.size() ? got != corner_v[k] : position(m, got) != v[corner_v[k]];
  }
  CHECK(misplaced == 0);
}
