// Mesh loading through OpenMesh 9 (OBJ, PLY, OFF, STL).
//
// VERTEX IDENTITY RULE. Every corner of every face gets a (position, normal, albedo) triple:
//   position: the file vertex's position;
//   normal:   the file's normal for that corner (OBJ `vn` per corner, PLY/OFF per vertex),
//             renormalised; where the file has none, or a zero/non-finite one, the
//             area-weighted normal of the file vertex (below);
//   albedo:   the corner's face material Kd (OBJ, usemtl + mtllib; a face without one gets 1,
//             with a warning), or the vertex colour (PLY, COFF; 8-bit values / 255), clamped to
//             [0, 1]; or none at all (albedo empty) when the file has no colour.
// The corners of ONE file vertex (one `v` line, one PLY/OFF vertex) with the same normal and
// albedo (exact float equality, -0 == +0) are one prt vertex; each other (normal, albedo) it is
// used with is a split vertex. Two file vertices are never merged, not even when their triples
// are identical (a file that repeats a `v` line along a seam keeps both): the file's indices are
// the scene's. So hard edges (`f 1//1 2//1 ...` with a different vn per face) and material
// boundaries keep their own normals and albedo, and a smooth mesh that shares its `v` lines
// stays one vertex per `v`. Where normals are computed, they are computed per file vertex, so
// the file's own sharing decides what is smooth: a cube written with 8 shared `v` has 8
// vertices with diagonal normals, the Cornell box (every wall lists its own `v`) stays flat.
//
// VERTEX ORDER: vertex i is file vertex i for every i below the file's vertex count, always,
// with the (normal, albedo) of its first corner (first in the order the fan triangles, in face
// order, use corners). Then the split vertices (a file vertex used with a second normal or
// albedo), numbered from the file's vertex count up in order of first use by those corners.
// STL has no shared vertices: OpenMesh's reader merges equal points, so its vertices are the
// distinct points in order of first appearance in the file (points of a dropped facet
// included); their normals are computed per point and STL has no colour, so there are no split
// vertices.
//
// AREA-WEIGHTED NORMALS (files without normals): each polygon adds its vector area (the sum of
// the cross products of its non-degenerate fan triangles) to each of its distinct vertices, so
// the triangulation of a polygon does not bias the result (a cube's corners get exactly the
// diagonal). A vertex with no non-degenerate triangle gets (0, 0, 1). area_weighted_normals()
// does the same with each triangle as its own polygon.
//
// DEGENERATE TRIANGLES: whether a fan triangle is degenerate is decided by traceable_triangles()
// (mesh.hpp, where the rule is written; prt_mesh_desc uses it too), with the file's vertex
// indices. Degenerate triangles are kept in file_corners (the homework's transport.txt has a line
// per corner of them) and left out of `triangles`; degenerate_triangles counts them. Faces with fewer than 3 corners
// have no triangle at all: they are skipped, with a warning.
//
// UNUSED VERTICES: file vertices on no face of 3 or more corners are kept in their place
// (counted in unused_vertices, for a warning), so that the indices of the others hold. They are
// in no triangle, so they are never hit and never change another vertex's normal. Each gets the
// file's own vertex normal where it has one (PLY, OFF; renormalised), else (0, 0, 1) (what
// area_weighted_normals and prt_mesh_desc give a vertex on no triangle); and, when the mesh has
// albedo, the file's vertex colour (PLY, COFF), else 1. A bake gives them a row like any vertex.
//
// ERRORS: a file that cannot be opened -> PRT_ERROR_IO (strerror); an extension other than .obj
// .ply .off .stl -> PRT_ERROR_UNSUPPORTED; a non-finite position (any vertex, used or not) ->
// PRT_ERROR_BAD_INPUT "<path>: vertex N has a non-finite position[ (line L)]" (N as the file
// numbers it: from 1 in OBJ, from 0 in PLY/OFF/STL); a face index out of range, a malformed OBJ
// line, no faces, or no non-degenerate triangle -> PRT_ERROR_BAD_INPUT; OpenMesh refusing the
// file -> PRT_ERROR_BAD_INPUT "<path>: cannot read mesh (OpenMesh failed)[: its message]", or
// PRT_ERROR_UNSUPPORTED when its message says "Unsupported..." (e.g. a PLY list count of type
// uint). A missing .mtl, undefined materials, faces with < 3 corners and repaired normals are
// warnings (MeshData::warnings), not errors.
//
// OPENMESH 9.0 QUIRKS, and what this file does about them:
// * read_mesh() goes through ImporterT, which drops faces with a repeated vertex ("Face has
//   equal vertices") and gives the vertices of non-manifold faces new copies; halfedge normals
//   would tie per-corner normals to that connectivity. So the readers are driven here with our
//   own BaseImporter (IOManager().read(), which is all read_mesh() does): it records the
//   reader's vertices, normals, colours and faces in file order, with no connectivity.
// * The OBJ reader keeps one normal per vertex (set_normal(vertex) per corner, the last one
//   wins); per-corner normals are recovered from the order of its set_normal() calls, which it
//   makes corner by corner just before each face.
// * The OBJ reader removes repeated indices from a face and drops faces left with fewer than 3
//   ("f 1 2 2" vanishes), skips `v`/`vn` lines it cannot parse (nan, inf, 1e99, two coordinates)
//   while still counting them for negative indices (every later index shifts), and quantises the
//   MTL Kd to 8 bits (Vec3uc face colours). It reports a missing .mtl only on omerr. So OBJ files
//   are also scanned here (light, no allocation per line): the scan names bad vertices, checks the
//   face indices, keeps the faces OpenMesh drops, takes usemtl/mtllib and reads Kd from the .mtl
//   at full precision, and its results are checked against what OpenMesh read (a disagreement
//   is a BAD_INPUT error naming the line, never silent).
// * The PLY reader turns float colours into 8 bits by truncation (0.5 -> 127): PLY albedo is
//   c / 255 of OpenMesh's value, within 1/255 of a float colour in the file.
// * The STL reader merges equal points and drops facets whose points coincide (they do not reach
//   file_corners); its facet normals are face normals and are not used (STL normals are
//   computed). Face colours (PLY, COFF) are not asked for; only vertex colours are used. The
//   OFF reader reads the rest of a face's line only under a C prefix, so a face colour in a
//   plain OFF file would be read as the next faces: that is refused (PRT_ERROR_UNSUPPORTED).
// * The OFF and PLY readers loop over corner counts read from the file with no end-of-file test
//   (and in binary files go on with uninitialised values past the end); a layout check here
//   rejects face lists that run past the end of the file before OpenMesh sees them, and the
//   importer refuses more vertices/faces/corners than the file has bytes. OFF/PLY text files
//   with nan/inf or non-numbers as coordinates (which OpenMesh's stream reads would turn into
//   garbage) are errors naming the vertex.
// * OpenMesh's readers share global state (the OBJ reader keeps its materials in a singleton),
//   so reads are serialised by a mutex. omerr/omlog are redirected into a buffer during a read
//   (their text goes into the error message of a failed read, and nowhere otherwise); a few PLY
//   messages are written to std::cerr directly and cannot be caught. (mostream::disconnect()
//   leaks its target, so the streams' buffers are swapped instead.)
#include "mesh/mesh.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <mutex>
#include <new>
#include <sstream>
#include <string_view>
#include <sys/stat.h>
#include <unordered_map>

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include "core/error.hpp"

namespace prt {
namespace {

using OpenMesh::Vec3d;
using OpenMesh::Vec3f;

// ------------------------------------------------------------------------------------------
// What a file says, in file order, before the identity rule.

struct FileMesh {
  std::vector<float> points;            // 3 per file vertex
  std::vector<uint32_t> face_start;     // face f has corners [face_start[f], face_start[f+1])
  std::vector<uint32_t> corner_vertex;  // file vertex of each corner (validated)
  std::vector<float> corner_normal;     // 3 per corner, or empty: the file has no normals
  std::vector<uint8_t> corner_has_normal;
  std::vector<float> corner_albedo;     // 3 per corner, or empty: no colour in the file
  std::vector<uint8_t> corner_has_albedo;
  // Per file vertex, for the vertices on no face (which have no corner): the file's own vertex
  // normal and colour (PLY, OFF), or empty.
  std::vector<float> vertex_normal;     // 3 per file vertex
  std::vector<uint8_t> vertex_has_normal;
  std::vector<float> vertex_albedo;     // 3 per file vertex, clamped to [0, 1]
  std::vector<uint8_t> vertex_has_albedo;
  int vertex_base = 0;                  // how the file numbers vertices (OBJ 1, others 0)
};

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// ------------------------------------------------------------------------------------------
// The OpenMesh side: an importer that records the reader's calls.

class Recorder : public OpenMesh::IO::BaseImporter {
 public:
  std::vector<float> points;
  std::vector<float> vnormal;       // 3 per vertex: the last normal set on it
  std::vector<uint8_t> has_vnormal;
  std::vector<float> vcolor;        // 3 per vertex
  std::vector<uint8_t> has_vcolor;
  bool any_vnormal = false, any_vcolor = false;
  // Every set_normal(vertex) call in order (the OBJ reader makes one per corner with a `vn`).
  std::vector<int> normal_log_vertex;
  std::vector<float> normal_log;
  std::vector<uint32_t> face_start{0};
  std::vector<int> face_index;  // raw, possibly out of range
  bool bad_handle = false;      // a set_* call on a vertex that does not exist
  // No file holds more vertices, faces or corners than it has bytes: a reader that goes past
  // that is looping on a count from a corrupt header (OpenMesh's OFF reader loops over the
  // header's face count without an end-of-file test). Exceeding it throws TooMany.
  size_t limit = std::numeric_limits<size_t>::max();
  struct TooMany {};

  OpenMesh::VertexHandle add_vertex(const Vec3f& p) override {
    OpenMesh::VertexHandle vh = add_vertex();
    set_point(vh, p);
    return vh;
  }
  OpenMesh::VertexHandle add_vertex(const Vec3d& p) override {
    return add_vertex(Vec3f(float(p[0]), float(p[1]), float(p[2])));
  }
  OpenMesh::VertexHandle add_vertex() override {
    const size_t n = n_vertices();
    if (n >= limit || n >= size_t(std::numeric_limits<int>::max())) throw TooMany();
    points.insert(points.end(), 3, 0.0f);
    vnormal.insert(vnormal.end(), 3, 0.0f);
    has_vnormal.push_back(0);
    vcolor.insert(vcolor.end(), 3, 0.0f);
    has_vcolor.push_back(0);
    return OpenMesh::VertexHandle(int(n));
  }
  OpenMesh::HalfedgeHandle add_edge(OpenMesh::VertexHandle, OpenMesh::VertexHandle) override {
    return OpenMesh::HalfedgeHandle();
  }
  OpenMesh::FaceHandle add_face(const VHandles& vhs) override {
    if (n_faces() >= limit || face_index.size() + vhs.size() > limit ||
        face_index.size() + vhs.size() > std::numeric_limits<uint32_t>::max())
      throw TooMany();
    for (const auto& vh : vhs) face_index.push_back(vh.idx());
    face_start.push_back(uint32_t(face_index.size()));
    return OpenMesh::FaceHandle(int(n_faces() - 1));
  }
  OpenMesh::FaceHandle add_face(OpenMesh::HalfedgeHandle) override {
    return OpenMesh::FaceHandle();
  }
  void add_face_texcoords(OpenMesh::FaceHandle, OpenMesh::VertexHandle,
                          const std::vector<OpenMesh::Vec2f>&) override {}
  void add_face_texcoords(OpenMesh::FaceHandle, OpenMesh::VertexHandle,
                          const std::vector<Vec3f>&) override {}
  void set_face_texindex(OpenMesh::FaceHandle, int) override {}
  void set_point(OpenMesh::VertexHandle vh, const Vec3f& p) override {
    if (!valid(vh)) return;
    std::copy(p.data(), p.data() + 3, points.begin() + 3 * size_t(vh.idx()));
  }
  void set_halfedge(OpenMesh::VertexHandle, OpenMesh::HalfedgeHandle) override {}
  void set_normal(OpenMesh::VertexHandle vh, const Vec3f& n) override {
    normal_log_vertex.push_back(vh.idx());
    normal_log.insert(normal_log.end(), n.data(), n.data() + 3);
    if (!valid(vh)) return;
    std::copy(n.data(), n.data() + 3, vnormal.begin() + 3 * size_t(vh.idx()));
    has_vnormal[size_t(vh.idx())] = 1;
    any_vnormal = true;
  }
  void set_normal(OpenMesh::VertexHandle vh, const Vec3d& n) override {
    set_normal(vh, Vec3f(float(n[0]), float(n[1]), float(n[2])));
  }
  void set_color(OpenMesh::VertexHandle vh, const OpenMesh::Vec3uc& c) override {
    color(vh, c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f);
  }
  void set_color(OpenMesh::VertexHandle vh, const OpenMesh::Vec4uc& c) override {
    color(vh, c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f);
  }
  void set_color(OpenMesh::VertexHandle vh, const Vec3f& c) override { color(vh, c[0], c[1], c[2]); }
  void set_color(OpenMesh::VertexHandle vh, const OpenMesh::Vec4f& c) override {
    color(vh, c[0], c[1], c[2]);
  }
  void set_texcoord(OpenMesh::VertexHandle, const OpenMesh::Vec2f&) override {}
  void set_status(OpenMesh::VertexHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_next(OpenMesh::HalfedgeHandle, OpenMesh::HalfedgeHandle) override {}
  void set_face(OpenMesh::HalfedgeHandle, OpenMesh::FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(OpenMesh::HalfedgeHandle, const OpenMesh::Vec2f&) override {}
  void set_texcoord(OpenMesh::VertexHandle, const Vec3f&) override {}
  void set_texcoord(OpenMesh::HalfedgeHandle, const Vec3f&) override {}
  void set_status(OpenMesh::HalfedgeHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(OpenMesh::EdgeHandle, const Vec3f&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec4f&) override {}
  void set_status(OpenMesh::EdgeHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  // Face normals (STL facets) and face colours (OBJ Kd, quantised) are not used.
  void set_normal(OpenMesh::FaceHandle, const Vec3f&) override {}
  void set_normal(OpenMesh::FaceHandle, const Vec3d&) override {}
  void set_color(OpenMesh::FaceHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(OpenMesh::FaceHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(OpenMesh::FaceHandle, const Vec3f&) override {}
  void set_color(OpenMesh::FaceHandle, const OpenMesh::Vec4f&) override {}
  void set_status(OpenMesh::FaceHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}
  // reserve() is not forwarded: its counts come from file headers (a garbage PLY header could
  // ask for billions of vertices); the vectors grow with what is actually read.
  size_t n_vertices() const override { return has_vnormal.size(); }
  size_t n_faces() const override { return face_start.size() - 1; }
  size_t n_edges() const override { return 0; }

 private:
  bool valid(OpenMesh::VertexHandle vh) {
    if (vh.idx() >= 0 && size_t(vh.idx()) < n_vertices()) return true;
    bad_handle = true;
    return false;
  }
  void color(OpenMesh::VertexHandle vh, float r, float g, float b) {
    if (!valid(vh)) return;
    float* c = &vcolor[3 * size_t(vh.idx())];
    c[0] = r;
    c[1] = g;
    c[2] = b;
    has_vcolor[size_t(vh.idx())] = 1;
    any_vcolor = true;
  }
};

// OpenMesh's readers keep global state; one read at a time.
std::mutex& openmesh_mutex() {
  static std::mutex m;
  return m;
}

// Sends omerr/omlog into a buffer for the duration of a read (they go to std::cerr/std::clog by
// default) by swapping their stream buffers; mostream::connect/disconnect are not used, because
// OpenMesh's disconnect() leaks the target it removes.
class OpenMeshLogCapture {
 public:
  OpenMeshLogCapture() {
    omerr().flush();
    omlog().flush();
    old_err_ = omerr().rdbuf(&text_);
    old_log_ = omlog().rdbuf(&text_);
  }
  ~OpenMeshLogCapture() {
    omerr().rdbuf(old_err_);
    omlog().rdbuf(old_log_);
  }
  OpenMeshLogCapture(const OpenMeshLogCapture&) = delete;
  OpenMeshLogCapture& operator=(const OpenMeshLogCapture&) = delete;
  // The first non-empty line of what OpenMesh wrote, trimmed.
  std::string first_line() {
    std::istringstream in(text_.str());
    std::string line;
    while (std::getline(in, line)) {
      const size_t a = line.find_first_not_of(" \t\r");
      if (a == std::string::npos) continue;
      const size_t b = line.find_last_not_of(" \t\r");
      return line.substr(a, b - a + 1);
    }
    return "";
  }

 private:
  std::stringbuf text_;
  std::streambuf* old_err_ = nullptr;
  std::streambuf* old_log_ = nullptr;
};

void read_with_openmesh(const std::string& path, Recorder& rec, OpenMesh::IO::Options opt,
                        size_t file_size) {
  rec.limit = file_size + 16;
  std::lock_guard<std::mutex> lock(openmesh_mutex());
  OpenMeshLogCapture capture;
  bool ok = false;
  try {
    ok = OpenMesh::IO::IOManager().read(path, rec, opt);
  } catch (const Recorder::TooMany&) {
    fail(PRT_ERROR_BAD_INPUT, path + ": cannot read mesh (OpenMesh failed): it reads more "
                                     "elements than the file has bytes (corrupt counts)");
  } catch (const std::bad_alloc&) {
    fail(PRT_ERROR_OUT_OF_MEMORY, path + ": cannot read mesh (OpenMesh ran out of memory)");
  } catch (const std::exception& e) {
    fail(PRT_ERROR_BAD_INPUT, path + ": cannot read mesh (OpenMesh failed): " + e.what());
  }
  if (!ok) {
    const std::string why = capture.first_line();
    // "Unsupported Index type for property list: uint" and the like: a valid file OpenMesh
    // does not handle.
    const prt_status status =
        why.compare(0, 11, "Unsupported") == 0 ? PRT_ERROR_UNSUPPORTED : PRT_ERROR_BAD_INPUT;
    fail(status, path + ": cannot read mesh (OpenMesh failed)" + (why.empty() ? "" : ": " + why));
  }
}

// ------------------------------------------------------------------------------------------
// The OBJ scan.

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// Splits a line into whitespace-separated tokens (views into the line).
void tokenize(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_blank(line[i])) ++i;
    const size_t a = i;
    while (i < line.size() && !is_blank(line[i])) ++i;
    if (i > a) out.push_back(line.substr(a, i - a));
  }
}

// A float token, the whole token. Out of float range counts as non-finite.
bool parse_float(std::string_view t, float& v) {
  if (!t.empty() && t[0] == '+') {  // from_chars takes no '+'
    t.remove_prefix(1);
    if (t.empty() || t[0] == '-' || t[0] == '+') return false;
  }
  if (t.empty()) return false;
  const char* end = t.data() + t.size();
  auto r = std::from_chars(t.data(), end, v);
  if (r.ptr != end) return false;
  if (r.ec == std::errc::result_out_of_range) {
    // Overflow (1e99) or underflow (1e-99): decide which by parsing as double.
    double d = 0;
    auto rd = std::from_chars(t.data(), end, d);
    v = (rd.ec == std::errc() && std::fabs(d) < 1.0) ? 0.0f
                                                    : std::numeric_limits<float>::infinity();
    return true;
  }
  return r.ec == std::errc();
}

bool parse_int(std::string_view t, long long& v) {
  if (t.empty()) return false;
  const char* end = t.data() + t.size();
  auto r = std::from_chars(t.data(), end, v);
  return r.ec == std::errc() && r.ptr == end;
}

struct ObjScan {
  std::vector<float> v;  // 3 per `v`
  std::vector<float> vn;
  size_t v_count = 0, vn_count = 0;
  size_t file_size = 0;
  std::vector<uint32_t> face_start{0};
  std::vector<size_t> face_line;
  std::vector<int> face_material;    // index into material_names, -1: none
  std::vector<long long> corner_v;   // 0-based, resolved, not yet range-checked
  std::vector<long long> corner_vn;  // 0-based, resolved, or kNone
  std::vector<std::string> material_names;
  std::vector<std::pair<std::string, size_t>> mtllibs;  // name as written, line
  static constexpr long long kNone = std::numeric_limits<long long>::min();
};

[[noreturn]] void obj_fail(const std::string& path, size_t line, const std::string& what) {
  fail(PRT_ERROR_BAD_INPUT, path + ": line " + std::to_string(line) + ": " + what);
}

std::string read_whole_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(PRT_ERROR_IO, path + ": cannot open: " + std::strerror(errno));
  std::string s;
  f.seekg(0, std::ios::end);
  const std::streamoff n = f.tellg();
  f.seekg(0, std::ios::beg);
  if (n > 0) {
    s.resize(size_t(n));
    f.read(&s[0], n);
    if (f.gcount() != n) fail(PRT_ERROR_IO, path + ": read error");
  }
  return s;
}

ObjScan scan_obj(const std::string& path) {
  const std::string text = read_whole_file(path);
  ObjScan s;
  s.file_size = text.size();
  std::unordered_map<std::string, int> material_id;
  int current_material = -1;
  std::vector<std::string_view> tok;
  size_t line_no = 0, pos = 0;
  while (pos < text.size()) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    std::string_view line(text.data() + pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    // Cheap rejection of lines the scan does not need.
    size_t a = 0;
    while (a < line.size() && is_blank(line[a])) ++a;
    if (a == line.size() || line[a] == '#') continue;
    const char c0 = line[a];
    if (c0 != 'v' && c0 != 'f' && c0 != 'm' && c0 != 'u') continue;
    tokenize(line, tok);
    const std::string_view key = tok[0];
    if (key == "v" || key == "vn") {
      const bool is_v = key == "v";
      const size_t number = (is_v ? s.v_count : s.vn_count) + 1;
      if (tok.size() < 4)
        obj_fail(path, line_no,
                 std::string(is_v ? "vertex " : "normal ") + std::to_string(number) +
                     " has fewer than 3 coordinates");
      float x[3];
      for (int k = 0; k < 3; ++k) {
        if (!parse_float(tok[1 + k], x[k]))
          obj_fail(path, line_no,
                   std::string(is_v ? "vertex " : "normal ") + std::to_string(number) +
                       ": '" + std::string(tok[1 + k]) + "' is not a number");
      }
      if (!std::isfinite(x[0]) || !std::isfinite(x[1]) || !std::isfinite(x[2])) {
        if (is_v)
          fail(PRT_ERROR_BAD_INPUT, path + ": vertex " + std::to_string(number) +
                                        " has a non-finite position (line " +
                                        std::to_string(line_no) + ")");
        // OpenMesh cannot read it either, and would shift every later normal index.
        obj_fail(path, line_no, "normal " + std::to_string(number) + " is not finite");
      }
      std::vector<float>& dst = is_v ? s.v : s.vn;
      dst.insert(dst.end(), x, x + 3);
      (is_v ? s.v_count : s.vn_count)++;
    } else if (key == "f") {
      const size_t face_first_corner = s.corner_v.size();
      for (size_t k = 1; k < tok.size(); ++k) {
        std::string_view t = tok[k];
        if (t[0] == '#') {  // a comment after the face
          // OpenMesh does not stop at '#': a "/vt" or "//vn" token there, with no vertex read
          // yet on the line, trips its assert(!vhandles.empty()) (Debian builds OpenMesh with
          // assertions: an abort, found by fuzz/fuzz_mesh).
          if (s.corner_v.size() == face_first_corner)
            for (size_t r = k + 1; r < tok.size(); ++r)
              if (tok[r][0] == '/')
                obj_fail(path, line_no, "malformed face corner '" + std::string(tok[r]) +
                                            "' (no vertex index) after a comment");
          break;
        }
        // v, v/vt, v//vn, v/vt/vn
        const size_t s1 = t.find('/');
        const std::string_view tv = t.substr(0, s1);
        std::string_view tvn;
        bool ok = true;
        if (s1 != std::string_view::npos) {
          const std::string_view rest = t.substr(s1 + 1);
          const size_t s2 = rest.find('/');
          const std::string_view tvt = rest.substr(0, s2);
          long long dummy;
          if (!tvt.empty() && !parse_int(tvt, dummy)) ok = false;
          if (s2 != std::string_view::npos) tvn = rest.substr(s2 + 1);
        }
        long long iv = 0, ivn = ObjScan::kNone;
        if (!ok || !parse_int(tv, iv) || iv == 0 || (!tvn.empty() && !parse_int(tvn, ivn)) ||
            ivn == 0)
          obj_fail(path, line_no, "malformed face corner '" + std::string(t) + "'");
        // Negative indices count back from the last `v`/`vn` read so far; positive ones may
        // point forward (OpenMesh accepts that too). Ranges are checked after the scan.
        s.corner_v.push_back(iv < 0 ? (long long)s.v_count + iv : iv - 1);
        if (ivn == ObjScan::kNone) s.corner_vn.push_back(ObjScan::kNone);
        else s.corner_vn.push_back(ivn < 0 ? (long long)s.vn_count + ivn : ivn - 1);
      }
      if (s.corner_v.size() > std::numeric_limits<uint32_t>::max())
        fail(PRT_ERROR_OVERFLOW, path + ": too many face corners");
      s.face_start.push_back(uint32_t(s.corner_v.size()));
      s.face_line.push_back(line_no);
      s.face_material.push_back(current_material);
    } else if (key == "usemtl") {
      // OpenMesh takes the first word as the name; so does this.
      if (tok.size() < 2) {
        current_material = -1;
        continue;
      }
      const std::string name(tok[1]);
      auto it = material_id.find(name);
      if (it == material_id.end()) {
        it = material_id.emplace(name, int(s.material_names.size())).first;
        s.material_names.push_back(name);
      }
      current_material = it->second;
    } else if (key == "mtllib") {
      // The rest of the line is the file name (as OpenMesh reads it).
      std::string_view rest = line.substr(a + 6);
      while (!rest.empty() && is_blank(rest.front())) rest.remove_prefix(1);
      while (!rest.empty() && is_blank(rest.back())) rest.remove_suffix(1);
      if (!rest.empty()) s.mtllibs.emplace_back(std::string(rest), line_no);
    }
  }
  // Ranges.
  for (size_t f = 0; f + 1 < s.face_start.size(); ++f) {
    for (uint32_t c = s.face_start[f]; c < s.face_start[f + 1]; ++c) {
      if (s.corner_v[c] < 0 || s.corner_v[c] >= (long long)s.v_count)
        obj_fail(path, s.face_line[f],
                 "face refers to vertex " +
                     std::to_string(s.corner_v[c] < 0 ? s.corner_v[c] : s.corner_v[c] + 1) +
                     " (resolved), but the file has " + std::to_string(s.v_count) +
                     " vertices");
      const long long n = s.corner_vn[c];
      if (n != ObjScan::kNone && (n < 0 || n >= (long long)s.vn_count))
        obj_fail(path, s.face_line[f],
                 "face refers to normal " + std::to_string(n < 0 ? n : n + 1) +
                     " (resolved), but the file has " + std::to_string(s.vn_count) + " normals");
    }
  }
  return s;
}

// newmtl/Kd of one .mtl file into `kd` (name -> rgb). False when the file cannot be opened.
bool read_mtl(const std::string& file, std::unordered_map<std::string, std::array<float, 3>>& kd,
              std::vector<std::string>& warnings, const std::string& display) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return false;
  std::string line, current;
  std::vector<std::string_view> tok;
  size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    tokenize(line, tok);
    if (tok.empty() || tok[0][0] == '#') continue;
    if (tok[0] == "newmtl") {
      current = tok.size() > 1 ? std::string(tok[1]) : std::string();
    } else if (tok[0] == "Kd" && !current.empty()) {
      float rgb[3];
      size_t n = 0;
      for (size_t k = 1; k < tok.size() && n < 3; ++k, ++n)
        if (!parse_float(tok[k], rgb[n])) break;
      if (n == 1) rgb[1] = rgb[2] = rgb[0];  // "Kd r": the spec's grey shorthand
      if (n != 1 && n != 3) {
        warnings.push_back(display + " line " + std::to_string(line_no) + ": Kd of material " +
                           current + " is not 1 or 3 numbers: ignored");
        continue;
      }
      bool finite = true, clamped = false;
      for (float& x : rgb) {
        if (!std::isfinite(x)) finite = false;
        else if (x < 0.0f || x > 1.0f) {
          x = std::min(1.0f, std::max(0.0f, x));
          clamped = true;
        }
      }
      if (!finite) {
        warnings.push_back(display + " line " + std::to_string(line_no) + ": Kd of material " +
                           current + " is not finite: ignored");
        continue;
      }
      if (clamped)
        warnings.push_back(display + " line " + std::to_string(line_no) + ": Kd of material " +
                           current + " clamped to [0, 1]");
      kd[current] = {rgb[0], rgb[1], rgb[2]};
    }
  }
  return true;
}

bool same_bits(const float* a, const float* b) { return std::memcmp(a, b, 3 * sizeof(float)) == 0; }

FileMesh load_obj(const std::string& path, std::vector<std::string>& warnings) {
  ObjScan s = scan_obj(path);

  Recorder rec;
  read_with_openmesh(path, rec, OpenMesh::IO::Options::VertexNormal, s.file_size);

  // OpenMesh must have read the same vertices.
  if (rec.n_vertices() != s.v_count)
    fail(PRT_ERROR_BAD_INPUT, path + ": OpenMesh read " + std::to_string(rec.n_vertices()) +
                                  " vertices, the file has " + std::to_string(s.v_count) +
                                  " `v` lines");
  for (size_t i = 0; i < s.v_count; ++i)
    if (!same_bits(&rec.points[3 * i], &s.v[3 * i]))
      fail(PRT_ERROR_BAD_INPUT, path + ": vertex " + std::to_string(i + 1) +
                                    " is read differently by OpenMesh");

  FileMesh m;
  m.vertex_base = 1;
  m.points = std::move(rec.points);
  const size_t n_faces = s.face_line.size();
  const size_t n_corners = s.corner_v.size();
  m.face_start = s.face_start;
  m.corner_vertex.resize(n_corners);
  for (size_t c = 0; c < n_corners; ++c) m.corner_vertex[c] = uint32_t(s.corner_v[c]);

  // Faces: OpenMesh's face k is our next face with >= 3 distinct vertices, deduplicated.
  size_t om_face = 0;
  std::vector<uint32_t> dedup;
  for (size_t f = 0; f < n_faces; ++f) {
    dedup.clear();
    for (uint32_t c = s.face_start[f]; c < s.face_start[f + 1]; ++c)
      if (std::find(dedup.begin(), dedup.end(), m.corner_vertex[c]) == dedup.end())
        dedup.push_back(m.corner_vertex[c]);
    if (dedup.size() < 3) continue;
    bool same = om_face < rec.n_faces() &&
                rec.face_start[om_face + 1] - rec.face_start[om_face] == dedup.size();
    for (size_t k = 0; same && k < dedup.size(); ++k)
      same = rec.face_index[rec.face_start[om_face] + k] == int(dedup[k]);
    if (!same) obj_fail(path, s.face_line[f], "face is read differently by OpenMesh");
    ++om_face;
  }
  if (om_face != rec.n_faces())
    fail(PRT_ERROR_BAD_INPUT, path + ": OpenMesh read " + std::to_string(rec.n_faces()) +
                                  " faces, expected " + std::to_string(om_face));

  // Normals: OpenMesh calls set_normal(vertex, normal) once per corner that has a `vn`, in
  // order, just before the face. Those calls, matched to our corners, are the per-corner normals.
  if (s.vn_count > 0) {
    m.corner_normal.assign(3 * n_corners, 0.0f);
    m.corner_has_normal.assign(n_corners, 0);
    size_t log = 0;
    for (size_t f = 0; f < n_faces; ++f) {
      for (uint32_t c = s.face_start[f]; c < s.face_start[f + 1]; ++c) {
        if (s.corner_vn[c] == ObjScan::kNone) continue;
        const float* expect = &s.vn[3 * size_t(s.corner_vn[c])];
        if (log >= rec.normal_log_vertex.size() ||
            rec.normal_log_vertex[log] != int(m.corner_vertex[c]) ||
            !same_bits(&rec.normal_log[3 * log], expect))
          obj_fail(path, s.face_line[f], "face normals are read differently by OpenMesh");
        std::copy(&rec.normal_log[3 * log], &rec.normal_log[3 * log] + 3, &m.corner_normal[3 * c]);
        m.corner_has_normal[c] = 1;
        ++log;
      }
    }
    if (log != rec.normal_log_vertex.size())
      fail(PRT_ERROR_BAD_INPUT, path + ": OpenMesh set " + std::to_string(rec.normal_log_vertex.size()) +
                                    " corner normals, expected " + std::to_string(log));
  }

  // Materials: Kd from the .mtl files (relative to the obj's folder, as OpenMesh looks for
  // them), read here at full precision.
  std::unordered_map<std::string, std::array<float, 3>> kd;
  std::vector<std::string> missing;
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
  for (const auto& lib : s.mtllibs) {
    const std::string file = !lib.first.empty() && lib.first[0] == '/' ? lib.first : dir + lib.first;
    if (!read_mtl(file, kd, warnings, lib.first)) missing.push_back(lib.first);
  }
  std::vector<const std::array<float, 3>*> face_kd(n_faces, nullptr);
  size_t with_kd = 0;
  std::vector<uint8_t> undefined_reported(s.material_names.size(), 0);
  for (size_t f = 0; f < n_faces; ++f) {
    const int mat = s.face_material[f];
    if (mat < 0) continue;
    auto it = kd.find(s.material_names[size_t(mat)]);
    if (it != kd.end()) {
      face_kd[f] = &it->second;
      ++with_kd;
    } else if (!undefined_reported[size_t(mat)] && missing.empty() && !s.mtllibs.empty()) {
      undefined_reported[size_t(mat)] = 1;
      warnings.push_back("material " + s.material_names[size_t(mat)] +
                         " has no Kd in the material library: no colour from it");
    }
  }
  for (const auto& name : missing)
    warnings.push_back("mtllib " + name + " not found: " +
                       (with_kd ? "its materials have no colour" : "no albedo"));
  if (with_kd > 0) {
    m.corner_albedo.assign(3 * n_corners, 1.0f);
    m.corner_has_albedo.assign(n_corners, 0);
    for (size_t f = 0; f < n_faces; ++f) {
      if (!face_kd[f]) continue;
      for (uint32_t c = s.face_start[f]; c < s.face_start[f + 1]; ++c) {
        std::copy(face_kd[f]->begin(), face_kd[f]->end(), &m.corner_albedo[3 * c]);
        m.corner_has_albedo[c] = 1;
      }
    }
    if (with_kd < n_faces)
      warnings.push_back(std::to_string(n_faces - with_kd) +
                         " faces have no material colour: albedo 1 for them");
  }
  return m;
}


// ------------------------------------------------------------------------------------------
// OFF and PLY layout checks. OpenMesh's OFF and PLY readers loop over a face's corner count
// as read from the file, with no end-of-file test inside the loop (and in binary files they
// read garbage past the end): a corrupt count of 3e9 spins for minutes and takes gigabytes.
// These checks walk the face lists the way OpenMesh will read them and reject a face list
// that runs past the end of the file. Anything else odd is left to OpenMesh to report.

// Whitespace-separated tokens, as `istream >> x` reads them.
struct TokenCursor {
  const std::string& s;
  size_t pos;
  bool next(std::string_view& t) {
    while (pos < s.size() && std::isspace(static_cast<unsigned char>(s[pos]))) ++pos;
    if (pos >= s.size()) return false;
    const size_t a = pos;
    while (pos < s.size() && !std::isspace(static_cast<unsigned char>(s[pos]))) ++pos;
    t = std::string_view(s.data() + a, pos - a);
    return true;
  }
  bool skip(unsigned long long n) {
    std::string_view t;
    for (unsigned long long i = 0; i < n; ++i)
      if (!next(t)) return false;
    return true;
  }
  void skip_line() {  // what getline does after a token
    while (pos < s.size() && s[pos] != '\n') ++pos;
    if (pos < s.size()) ++pos;
  }
};

// An unsigned count as `istream >> unsigned` reads it ("-1" wraps around). False: not a number.
bool parse_count(std::string_view t, unsigned long long& n) {
  bool neg = false;
  if (!t.empty() && (t[0] == '-' || t[0] == '+')) {
    neg = t[0] == '-';
    t.remove_prefix(1);
  }
  size_t i = 0;
  n = 0;
  while (i < t.size() && t[i] >= '0' && t[i] <= '9') {
    n = std::min<unsigned long long>(n * 10 + unsigned(t[i] - '0'), 1ull << 40);
    ++i;
  }
  if (i == 0) return false;
  if (neg && n != 0) n = 1ull << 40;  // wraps to a huge unsigned
  return true;
}

// A coordinate token of vertex v (0-based) of an OFF/PLY text file: OpenMesh's stream read
// would fail on nan/inf/garbage and go on with uninitialised values, so they are errors here.
void check_coordinate(const std::string& path, unsigned long long v, std::string_view t) {
  float x = 0;
  if (!parse_float(t, x))
    fail(PRT_ERROR_BAD_INPUT, path + ": vertex " + std::to_string(v) + ": '" + std::string(t) +
                                  "' is not a number");
  if (!std::isfinite(x))
    fail(PRT_ERROR_BAD_INPUT, path + ": vertex " + std::to_string(v) + " has a non-finite position");
}

[[noreturn]] void truncated(const std::string& path, unsigned long long face) {
  fail(PRT_ERROR_BAD_INPUT, path + ": face " + std::to_string(face) +
                                " runs past the end of the file (corrupt corner or face count)");
}

uint32_t read_u32_le(const std::string& s, size_t at) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(s[at + size_t(i)]);
  return v;
}

void check_off(const std::string& path, const std::string& s) {
  // Header as OpenMesh parses it: [ST][C][N][4][n]OFF[ BINARY]
  size_t p = 0;
  bool st = false, c = false, n = false;
  if (s.compare(p, 2, "ST") == 0) st = true, p += 2;
  if (p < s.size() && s[p] == 'C') c = true, ++p;
  if (p < s.size() && s[p] == 'N') n = true, ++p;
  if (s.compare(p, 3, "OFF") != 0) return;  // OpenMesh will refuse it
  // (compare() throws std::out_of_range past the end: a file that is just "OFF" must not.)
  const bool binary = s.size() >= p + 10 && s.compare(p + 4, 6, "BINARY") == 0;
  const size_t eol = s.find('\n');
  if (eol == std::string::npos)  // OpenMesh's header line would be the whole file
    fail(PRT_ERROR_BAD_INPUT, path + ": malformed OFF header: no line after the OFF line");
  const size_t body = eol + 1;
  // OpenMesh reads the counts into uninitialised variables and loops over them without an
  // end-of-file test, and a face's corner count that it fails to read keeps the previous value
  // (the vertex count, at the first face): a missing count, a vertex list that ends early or a
  // corner count that is not a number make it push billions of corners (found by
  // fuzz/fuzz_mesh). So each of these is an error here.
  if (binary) {
    if (body + 12 > s.size())
      fail(PRT_ERROR_BAD_INPUT, path + ": truncated OFF header (no vertex, face and edge counts)");
    const unsigned long long nv = read_u32_le(s, body), nf = read_u32_le(s, body + 4);
    const unsigned long long vbytes = 12 + (n ? 12 : 0) + (c ? 12 : 0) + (st ? 8 : 0);
    unsigned long long at = body + 12 + nv * vbytes;
    for (unsigned long long f = 0; f < nf; ++f) {
      if (at + 4 > s.size()) truncated(path, f);
      const unsigned long long k = read_u32_le(s, size_t(at));
      at += 4 + 4 * k;
      if (at > s.size()) truncated(path, f);
    }
    return;
  }
  TokenCursor t{s, body};
  std::string_view tok;
  // An unsigned 32-bit count, the whole token (what `istream >> unsigned` reads without failing
  // or wrapping).
  auto count = [](std::string_view x, unsigned long long& v) {
    if (!x.empty() && x[0] == '+') x.remove_prefix(1);
    v = 0;
    for (char ch : x) {
      if (ch < '0' || ch > '9') return false;
      v = std::min<unsigned long long>(v * 10 + unsigned(ch - '0'), 1ull << 40);
    }
    return !x.empty() && v <= 0xffffffffull;
  };
  unsigned long long nv = 0, nf = 0, ne = 0;
  if (!t.next(tok) || !count(tok, nv) || !t.next(tok) || !count(tok, nf) || !t.next(tok) ||
      !count(tok, ne))
    fail(PRT_ERROR_BAD_INPUT, path + ": malformed OFF header: expected the vertex, face and edge "
                                     "counts after the OFF line");
  auto ends = [&](unsigned long long v) {
    fail(PRT_ERROR_BAD_INPUT, path + ": the file ends inside vertex " + std::to_string(v) +
                                  " (the header says " + std::to_string(nv) + " vertices)");
  };
  for (unsigned long long v = 0; v < nv; ++v) {
    for (int k = 0; k < 3; ++k) {
      if (!t.next(tok)) ends(v);
      check_coordinate(path, v, tok);
    }
    if (n && !t.skip(3)) ends(v);
    t.skip_line();
  }
  for (unsigned long long f = 0; f < nf; ++f) {
    unsigned long long k = 0;
    if (!t.next(tok)) truncated(path, f);
    if (!count(tok, k))
      fail(PRT_ERROR_BAD_INPUT, path + ": face " + std::to_string(f) + ": corner count '" +
                                    std::string(tok.substr(0, 32)) + "' is not a number");
    if (!t.skip(k)) truncated(path, f);
    if (c) {
      t.skip_line();
      continue;
    }
    // Without the C prefix OpenMesh does not read the rest of a face's line: a face colour
    // there would be read as the next faces (it is legal OFF, but OpenMesh cannot take it).
    for (size_t q = t.pos; q < s.size() && s[q] != '\n'; ++q)
      if (!std::isspace(static_cast<unsigned char>(s[q])))
        fail(PRT_ERROR_UNSUPPORTED,
             path + ": face " + std::to_string(f) +
                 " has values after its corners (a face colour?): OpenMesh reads them only "
                 "in a COFF file");
  }
}

void check_ply(const std::string& path, const std::string& s) {
  struct Prop {
    bool list = false;
    int count_size = 0, value_size = 0;
    bool count_signed = false;
    bool indices = false;
    bool coordinate = false;  // x, y or z
    bool real = false;        // float or double values (else integers)
  };
  struct Element {
    std::string name;
    unsigned long long count = 0;
    std::vector<Prop> props;
  };
  auto type_size = [](std::string_view t, bool* is_signed) -> int {
    if (is_signed) *is_signed = t == "char" || t == "int8" || t == "short" || t == "int16" ||
                                t == "int" || t == "int32";
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" ||
        t == "float32")
      return 4;
    if (t == "double" || t == "float64") return 8;
    return 0;
  };
  std::vector<Element> elements;
  int format = -1;  // 0 ascii, 1 little endian, 2 big endian
  size_t pos = 0, body = std::string::npos;
  std::vector<std::string_view> tok;
  // OpenMesh reads the header keyword by keyword and loops forever once its stream fails
  // before end_header (no end_header, "element vertex banana", "property list uchar" eating
  // end_header as a type name: found by fuzz/fuzz_mesh), so every header line must have the
  // exact shape of its keyword here, and the header must end.
  size_t line_no = 0;
  auto bad_header = [&](std::string_view line) {
    std::string text(line.substr(0, 80));
    for (char& ch : text)
      if (static_cast<unsigned char>(ch) < 0x20 || static_cast<unsigned char>(ch) > 0x7e) ch = '?';
    fail(PRT_ERROR_BAD_INPUT, path + ": malformed PLY header at line " + std::to_string(line_no) +
                                  ": '" + text + "'");
  };
  // What `istream >> unsigned` (OpenMesh's element count) takes without failing: an optional
  // sign and at most 2^32 - 1.
  auto count_ok = [](std::string_view t) {
    if (!t.empty() && (t[0] == '-' || t[0] == '+')) t.remove_prefix(1);
    unsigned long long v = 0;
    for (char ch : t) {
      if (ch < '0' || ch > '9') return false;
      v = std::min<unsigned long long>(v * 10 + unsigned(ch - '0'), 1ull << 40);
    }
    return !t.empty() && v <= 0xffffffffull;
  };
  // A plain decimal version ("1.0"), which `istream >> float` always takes.
  auto version_ok = [](std::string_view t) {
    if (!t.empty() && (t[0] == '-' || t[0] == '+')) t.remove_prefix(1);
    size_t digits = 0, dots = 0;
    for (char ch : t) {
      if (ch >= '0' && ch <= '9') ++digits;
      else if (ch == '.') ++dots;
      else return false;
    }
    return digits > 0 && digits <= 16 && dots <= 1;
  };
  while (pos < s.size()) {
    size_t eol = s.find('\n', pos);
    if (eol == std::string::npos) eol = s.size();
    const std::string_view line(s.data() + pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    tokenize(line, tok);
    if (tok.empty()) continue;
    if (line_no == 1 && (tok[0] != "ply" || tok.size() != 1)) {
      // OpenMesh takes "PLY" too, and then loops on the header, logging until memory runs out
      // (found by fuzz/fuzz_mesh); anything else it refuses by itself.
      if (lower(std::string(line.substr(0, 3))) == "ply")
        fail(PRT_ERROR_BAD_INPUT, path + ": not a PLY file (the first line is not \"ply\")");
      return;
    }
    if (tok[0] == "end_header") {
      if (tok.size() != 1) bad_header(line);
      body = std::min(pos, s.size());
      break;
    }
    if (tok[0] == "comment" || tok[0] == "obj_info") continue;  // OpenMesh skips the line
    const bool shaped = (tok[0] == "ply" && tok.size() == 1 && line_no == 1) ||
                        (tok[0] == "format" && tok.size() == 3 && version_ok(tok[2])) ||
                        (tok[0] == "element" && tok.size() == 3 && count_ok(tok[2])) ||
                        (tok[0] == "property" && tok.size() >= 3 && tok.size() == (tok[1] == "list" ? 5u : 3u));
    if (!shaped) bad_header(line);
    // OpenMesh adds a property to its last element without looking: one before any element
    // writes through an invalid pointer (a crash, found by fuzz/fuzz_mesh).
    if (tok[0] == "property" && elements.empty())
      fail(PRT_ERROR_BAD_INPUT, path + ": malformed PLY header at line " + std::to_string(line_no) +
                                    ": a property before any element");
    if (tok[0] == "format" && tok.size() > 1) {
      format = tok[1] == "ascii" ? 0 : tok[1] == "binary_little_endian" ? 1
               : tok[1] == "binary_big_endian"                          ? 2
                                                                        : -1;
    } else if (tok[0] == "element" && tok.size() > 2) {
      Element e;
      e.name = std::string(tok[1]);
      if (!parse_count(tok[2], e.count)) return;
      elements.push_back(e);
    } else if (tok[0] == "property" && !elements.empty()) {
      Prop pr;
      if (tok.size() > 4 && tok[1] == "list") {
        pr.list = true;
        pr.count_size = type_size(tok[2], &pr.count_signed);
        pr.value_size = type_size(tok[3], nullptr);
        pr.indices = tok[4] == "vertex_indices" || tok[4] == "vertex_index";
        pr.real = tok[3] == "float" || tok[3] == "float32" || tok[3] == "double" || tok[3] == "float64";
      } else if (tok.size() > 2) {
        pr.value_size = type_size(tok[1], nullptr);
        pr.coordinate = tok[2] == "x" || tok[2] == "y" || tok[2] == "z";
        pr.real = tok[1] == "float" || tok[1] == "float32" || tok[1] == "double" || tok[1] == "float64";
      }
      // An unknown type leaves the layout (and so where OpenMesh's reads go) undefined.
      if (pr.value_size == 0 || (pr.list && pr.count_size == 0))
        fail(PRT_ERROR_UNSUPPORTED, path + ": PLY header line " + std::to_string(line_no) +
                                        ": unknown property type in '" + std::string(line.substr(0, 80)) + "'");
      elements.back().props.push_back(pr);
    }
  }
  if (body == std::string::npos)
    fail(PRT_ERROR_BAD_INPUT, path + ": the PLY header has no end_header line");
  if (format < 0) return;  // OpenMesh will refuse it
  // OpenMesh's layout: in the face element, the properties before vertex_indices are dropped;
  // elsewhere, and after it, every property (a list too) is one scalar of its value type.
  for (Element& e : elements) {
    if (e.name != "face") continue;
    auto it = std::find_if(e.props.begin(), e.props.end(), [](const Prop& p) { return p.indices; });
    if (it == e.props.end()) return;  // no corner lists: nothing loops
    e.props.erase(e.props.begin(), it);
    for (auto q = e.props.begin() + 1; q != e.props.end(); ++q) q->indices = false;
  }
  if (format == 0) {
    // Every value OpenMesh will read must be a number of its type that `istream >>` takes: once
    // one read fails, its stream fails for good, and the face loop goes on with a stale corner
    // count (billions of corners from a few bytes; found by fuzz/fuzz_mesh). So are the ends.
    TokenCursor t{s, body};
    std::string_view tk;
    auto bad_value = [&](const Element& e, unsigned long long i, const char* what) {
      fail(PRT_ERROR_BAD_INPUT, path + ": " + e.name + " " + std::to_string(i) + ": " +
                                    (tk.empty() ? std::string("the file ends") : "'" + std::string(tk.substr(0, 32)) + "' " + what));
    };
    auto integer = [](std::string_view x) {
      if (!x.empty() && (x[0] == '-' || x[0] == '+')) x.remove_prefix(1);
      if (x.empty() || x.size() > 10) return false;
      long long v = 0;
      for (char ch : x) {
        if (ch < '0' || ch > '9') return false;
        v = v * 10 + (ch - '0');
      }
      return v <= 2147483647LL;
    };
    for (const Element& e : elements) {
      if (e.props.empty()) continue;
      for (unsigned long long i = 0; i < e.count; ++i) {
        for (const Prop& pr : e.props) {
          if (e.name != "face" || !pr.indices) {
            tk = {};
            if (!t.next(tk)) bad_value(e, i, "");
            if (e.name == "vertex" && pr.coordinate) check_coordinate(path, i, tk);
            float f = 0;
            if (pr.real ? !(parse_float(tk, f) && std::isfinite(f)) : !integer(tk))
              bad_value(e, i, pr.real ? "is not a finite number" : "is not an integer");
            continue;
          }
          unsigned long long k = 0;
          if (!t.next(tk)) truncated(path, i);
          if (!integer(tk) || tk[0] == '-' || !parse_count(tk, k)) bad_value(e, i, "is not a corner count");
          for (unsigned long long c = 0; c < k; ++c) {
            if (!t.next(tk)) truncated(path, i);
            if (!integer(tk)) bad_value(e, i, "is not a vertex index");
          }
        }
      }
      if (e.name == "face") return;  // OpenMesh stops after the faces
    }
    return;
  }
  unsigned long long at = body;
  for (const Element& e : elements) {
    if (e.props.empty()) continue;
    for (unsigned long long i = 0; i < e.count; ++i) {
      if (at >= s.size()) return;  // OpenMesh tests for the end before each element
      for (const Prop& pr : e.props) {
        if (e.name != "face" || !pr.indices) {
          at += unsigned(pr.value_size);
          continue;
        }
        if (pr.count_size == 0 || pr.value_size == 0) return;  // OpenMesh refuses the type
        if (at + unsigned(pr.count_size) > s.size()) truncated(path, i);
        unsigned long long k = 0;
        for (int b = 0; b < pr.count_size; ++b) {
          const size_t byte = size_t(at) + size_t(format == 1 ? pr.count_size - 1 - b : b);
          k = (k << 8) | static_cast<unsigned char>(s[byte]);
        }
        if (pr.count_signed && pr.count_size == 4 && k >= 0x80000000ull) k = 1ull << 40;
        at += unsigned(pr.count_size) + k * unsigned(pr.value_size);
        if (at > s.size()) truncated(path, i);
      }
    }
    if (e.name == "face") return;
  }
}

FileMesh load_other(const std::string& path, const std::string& ext,
                    std::vector<std::string>& warnings) {
  size_t file_size = 0;
  {
    const std::string text = read_whole_file(path);
    file_size = text.size();
    if (ext == ".off") check_off(path, text);
    if (ext == ".ply") check_ply(path, text);
  }
  Recorder rec;
  read_with_openmesh(path, rec,
                     OpenMesh::IO::Options::VertexNormal | OpenMesh::IO::Options::VertexColor,
                     file_size);
  if (rec.bad_handle)
    fail(PRT_ERROR_BAD_INPUT, path + ": cannot read mesh (OpenMesh set data on a vertex that "
                                     "does not exist)");
  FileMesh m;
  m.vertex_base = 0;
  const size_t nv = rec.n_vertices();
  for (size_t i = 0; i < rec.face_index.size(); ++i) {
    const int v = rec.face_index[i];
    if (v < 0 || size_t(v) >= nv) {
      const size_t f = size_t(std::upper_bound(rec.face_start.begin(), rec.face_start.end(),
                                               uint32_t(i)) -
                              rec.face_start.begin()) - 1;
      fail(PRT_ERROR_BAD_INPUT, path + ": face " + std::to_string(f) + " refers to vertex " +
                                    std::to_string(unsigned(v)) + ", but the file has " +
                                    std::to_string(nv) + " vertices");
    }
  }
  m.points = std::move(rec.points);
  m.face_start = std::move(rec.face_start);
  m.corner_vertex.assign(rec.face_index.begin(), rec.face_index.end());
  const size_t n_corners = m.corner_vertex.size();
  if (rec.any_vnormal) {
    m.corner_normal.resize(3 * n_corners);
    m.corner_has_normal.resize(n_corners);
    for (size_t c = 0; c < n_corners; ++c) {
      const uint32_t v = m.corner_vertex[c];
      std::copy(&rec.vnormal[3 * v], &rec.vnormal[3 * v] + 3, &m.corner_normal[3 * c]);
      m.corner_has_normal[c] = rec.has_vnormal[v];
    }
  }
  if (rec.any_vcolor) {
    m.corner_albedo.resize(3 * n_corners);
    m.corner_has_albedo.resize(n_corners);
    size_t without = 0;
    for (size_t c = 0; c < n_corners; ++c) {
      const uint32_t v = m.corner_vertex[c];
      std::copy(&rec.vcolor[3 * v], &rec.vcolor[3 * v] + 3, &m.corner_albedo[3 * c]);
      m.corner_has_albedo[c] = rec.has_vcolor[v];
      if (!rec.has_vcolor[v]) {
        std::fill(&m.corner_albedo[3 * c], &m.corner_albedo[3 * c] + 3, 1.0f);
        ++without;
      }
    }
    if (without) warnings.push_back(std::to_string(without) + " corners have no colour: albedo 1");
    // Colours as read (8-bit values / 255, or floats) are clamped to [0, 1].
    for (float& x : m.corner_albedo) x = std::isfinite(x) ? std::min(1.0f, std::max(0.0f, x)) : 1.0f;
    m.vertex_albedo = std::move(rec.vcolor);
    m.vertex_has_albedo = std::move(rec.has_vcolor);
    for (float& x : m.vertex_albedo) x = std::isfinite(x) ? std::min(1.0f, std::max(0.0f, x)) : 1.0f;
  }
  if (rec.any_vnormal) {
    m.vertex_normal = std::move(rec.vnormal);
    m.vertex_has_normal = std::move(rec.has_vnormal);
  }
  return m;
}

// ------------------------------------------------------------------------------------------
// From the file's data to MeshData.

// Each polygon (corner lists, as vertex indices) adds its vector area to each of its distinct
// vertices. `use` says which fan triangles count (nullptr: all).
std::vector<double> polygon_normal_sums(const std::vector<float>& p, size_t nv,
                                        const std::vector<uint32_t>& face_start,
                                        const std::vector<uint32_t>& corner_vertex,
                                        const std::vector<uint8_t>* tri_ok) {
  std::vector<double> acc(3 * nv, 0.0);
  size_t tri = 0;
  std::vector<uint32_t> distinct;
  for (size_t f = 0; f + 1 < face_start.size(); ++f) {
    const uint32_t b = face_start[f], e = face_start[f + 1];
    if (e - b < 3) continue;
    double s[3] = {0, 0, 0};
    const uint32_t v0 = corner_vertex[b];
    for (uint32_t k = b + 1; k + 1 < e; ++k, ++tri) {
      if (tri_ok && !(*tri_ok)[tri]) continue;
      const uint32_t v1 = corner_vertex[k], v2 = corner_vertex[k + 1];
      const double ax = double(p[3 * v1]) - p[3 * v0], ay = double(p[3 * v1 + 1]) - p[3 * v0 + 1],
                   az = double(p[3 * v1 + 2]) - p[3 * v0 + 2];
      const double bx = double(p[3 * v2]) - p[3 * v0], by = double(p[3 * v2 + 1]) - p[3 * v0 + 1],
                   bz = double(p[3 * v2 + 2]) - p[3 * v0 + 2];
      s[0] += ay * bz - az * by;
      s[1] += az * bx - ax * bz;
      s[2] += ax * by - ay * bx;
    }
    distinct.clear();
    for (uint32_t k = b; k < e; ++k)
      if (std::find(distinct.begin(), distinct.end(), corner_vertex[k]) == distinct.end())
        distinct.push_back(corner_vertex[k]);
    for (uint32_t v : distinct)
      for (int i = 0; i < 3; ++i) acc[3 * size_t(v) + size_t(i)] += s[i];
  }
  return acc;
}

// Unit float normal from a double sum; false when the sum has no direction.
bool unit(const double* s, float* out) {
  const double len = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
  if (!(len > 0) || !std::isfinite(len)) return false;
  for (int i = 0; i < 3; ++i) out[i] = float(s[i] / len);
  return true;
}

struct KeyHash {
  size_t operator()(const std::array<uint32_t, 7>& k) const noexcept {
    uint64_t h = 1469598103934665603ull;
    for (uint32_t x : k) {
      h ^= x;
      h *= 1099511628211ull;
      h ^= h >> 29;
    }
    return size_t(h);
  }
};

uint32_t float_key(float x) {
  if (x == 0.0f) x = 0.0f;  // -0 == +0
  uint32_t u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}

MeshData build(const std::string& path, FileMesh& m, std::vector<std::string> warnings) {
  MeshData out;
  const size_t nv = m.points.size() / 3;
  const size_t n_faces = m.face_start.size() - 1;

  // Non-finite positions, any vertex (the OBJ scan has named them already, with the line).
  for (size_t i = 0; i < nv; ++i)
    if (!std::isfinite(m.points[3 * i]) || !std::isfinite(m.points[3 * i + 1]) ||
        !std::isfinite(m.points[3 * i + 2]))
      fail(PRT_ERROR_BAD_INPUT, path + ": vertex " + std::to_string(i + size_t(m.vertex_base)) +
                                    " has a non-finite position");

  // Faces with fewer than 3 corners have no triangle.
  size_t short_faces = 0, n_tris = 0;
  for (size_t f = 0; f < n_faces; ++f) {
    const uint32_t n = m.face_start[f + 1] - m.face_start[f];
    if (n < 3) ++short_faces;
    else n_tris += n - 2;
  }
  if (short_faces)
    warnings.push_back(std::to_string(short_faces) +
                       " faces with fewer than 3 corners skipped");
  if (n_tris == 0) fail(PRT_ERROR_BAD_INPUT, path + ": the mesh has no faces");
  if (3 * n_tris > std::numeric_limits<uint32_t>::max())
    fail(PRT_ERROR_OVERFLOW, path + ": too many triangles");

  // Fan triangles as corner triples, and which vertices they use.
  std::vector<uint32_t> tri_corner;
  tri_corner.reserve(3 * n_tris);
  std::vector<uint8_t> used(nv, 0);
  for (size_t f = 0; f < n_faces; ++f) {
    const uint32_t b = m.face_start[f], e = m.face_start[f + 1];
    if (e - b < 3) continue;
    for (uint32_t k = b + 1; k + 1 < e; ++k) {
      tri_corner.push_back(b);
      tri_corner.push_back(k);
      tri_corner.push_back(k + 1);
    }
    for (uint32_t k = b; k < e; ++k) used[m.corner_vertex[k]] = 1;
  }

  // Degenerate triangles (the rule is traceable_triangles', shared with prt_mesh_desc).
  const float* p = m.points.data();
  std::vector<uint8_t> tri_ok;
  {
    std::vector<uint32_t> tri_vertex(tri_corner.size());
    for (size_t i = 0; i < tri_corner.size(); ++i) tri_vertex[i] = m.corner_vertex[tri_corner[i]];
    tri_ok = traceable_triangles(p, tri_vertex.data(), n_tris);
  }
  size_t good = 0;
  for (uint8_t ok : tri_ok) good += ok;
  out.degenerate_triangles = n_tris - good;
  if (good == 0)
    fail(PRT_ERROR_BAD_INPUT, path + ": all " + std::to_string(n_tris) +
                                  " triangles are degenerate (zero area or a repeated vertex)");

  // Area-weighted normals per file vertex, computed only where some corner needs one.
  const bool file_normals = !m.corner_normal.empty();
  const size_t n_corners = m.corner_vertex.size();
  std::vector<float> corner_n(3 * n_corners);
  std::vector<double> sums;
  auto computed = [&](uint32_t v, float* dst) {
    if (sums.empty()) sums = polygon_normal_sums(m.points, nv, m.face_start, m.corner_vertex, &tri_ok);
    if (!unit(&sums[3 * size_t(v)], dst)) {
      dst[0] = 0.0f;
      dst[1] = 0.0f;
      dst[2] = 1.0f;
    }
  };
  size_t repaired = 0;
  for (size_t c = 0; c < n_corners; ++c) {
    const uint32_t v = m.corner_vertex[c];
    if (!used[v]) continue;  // a corner of a face with < 3 corners
    float* dst = &corner_n[3 * c];
    if (file_normals && m.corner_has_normal[c]) {
      const double s[3] = {m.corner_normal[3 * c], m.corner_normal[3 * c + 1],
                           m.corner_normal[3 * c + 2]};
      if (unit(s, dst)) continue;
    }
    if (file_normals) ++repaired;
    computed(v, dst);
  }
  out.normals_computed = !file_normals;
  if (repaired)
    warnings.push_back(std::to_string(repaired) +
                       " corners have a zero, non-finite or missing normal in the file: "
                       "area-weighted normal used");

  // The identity rule, numbered in file order (see VERTEX ORDER above). The key is (file vertex,
  // normal, albedo): corners of one file vertex with equal normal and albedo share a vertex, two
  // file vertices never do.
  const bool has_albedo = !m.corner_albedo.empty();
  std::unordered_map<std::array<uint32_t, 7>, uint32_t, KeyHash> index;
  index.reserve(nv + n_corners / 4);
  std::array<uint32_t, 7> key{};
  auto number = [&](uint32_t v, const float* nrm, const float* alb) {
    key[0] = v;
    for (int i = 0; i < 3; ++i) {
      key[size_t(1 + i)] = float_key(nrm[i]);
      key[size_t(4 + i)] = alb ? float_key(alb[i]) : 0u;
    }
    auto ins = index.emplace(key, uint32_t(out.positions.size() / 3));
    if (ins.second) {
      const float* pos = &p[3 * size_t(v)];
      out.positions.insert(out.positions.end(), pos, pos + 3);
      out.normals.insert(out.normals.end(), nrm, nrm + 3);
      if (alb) out.albedo.insert(out.albedo.end(), alb, alb + 3);
    }
    return ins.first->second;
  };
  const uint32_t kNone = std::numeric_limits<uint32_t>::max();
  // Each file vertex's first corner, in the order the fan triangles use corners.
  std::vector<uint32_t> first_corner(nv, kNone);
  for (uint32_t c : tri_corner)
    if (first_corner[m.corner_vertex[c]] == kNone) first_corner[m.corner_vertex[c]] = c;
  std::vector<uint32_t> corner_out(n_corners, kNone);
  // 1. The file's vertices in file order: file vertex v is vertex v, always.
  const float kUp[3] = {0.0f, 0.0f, 1.0f}, kWhite[3] = {1.0f, 1.0f, 1.0f};
  for (size_t v = 0; v < nv; ++v) {
    const uint32_t c = first_corner[v];
    if (c != kNone) {
      corner_out[c] = number(uint32_t(v), &corner_n[3 * size_t(c)],
                             has_albedo ? &m.corner_albedo[3 * size_t(c)] : nullptr);
      continue;
    }
    // On no face: the file's vertex normal and colour where it has them.
    float nrm[3] = {kUp[0], kUp[1], kUp[2]};
    if (!m.vertex_normal.empty() && m.vertex_has_normal[v]) {
      const double s3[3] = {m.vertex_normal[3 * v], m.vertex_normal[3 * v + 1],
                            m.vertex_normal[3 * v + 2]};
      if (!unit(s3, nrm)) std::copy(kUp, kUp + 3, nrm);
    }
    const float* alb = nullptr;
    if (has_albedo)
      alb = !m.vertex_albedo.empty() && m.vertex_has_albedo[v] ? &m.vertex_albedo[3 * v] : kWhite;
    number(uint32_t(v), nrm, alb);
  }
  // 2. The other triples (split vertices), in order of first use by the triangles' corners.
  out.file_corners.reserve(3 * n_tris);
  out.triangles.reserve(3 * good);
  for (size_t t = 0; t < n_tris; ++t) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t c = tri_corner[3 * t + size_t(k)];
      if (corner_out[c] == kNone)
        corner_out[c] = number(m.corner_vertex[c], &corner_n[3 * size_t(c)],
                               has_albedo ? &m.corner_albedo[3 * size_t(c)] : nullptr);
      out.file_corners.push_back(corner_out[c]);
    }
    if (tri_ok[t])
      out.triangles.insert(out.triangles.end(), out.file_corners.end() - 3, out.file_corners.end());
  }
  size_t n_used = 0;
  for (uint8_t u : used) n_used += u;
  out.unused_vertices = nv - n_used;
  out.warnings = std::move(warnings);
  return out;
}

}  // namespace

std::vector<uint8_t> traceable_triangles(const float* p, const uint32_t* corners,
                                         size_t triangle_count) {
  // Scale: the bounding box of the vertices the triangles use.
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (size_t i = 0; i < 3 * triangle_count; ++i) {
    const float* v = p + 3 * size_t(corners[i]);
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], double(v[k]));
      hi[k] = std::max(hi[k], double(v[k]));
    }
  }
  const double d2 = triangle_count == 0 ? 0.0
                                        : (hi[0] - lo[0]) * (hi[0] - lo[0]) +
                                              (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                              (hi[2] - lo[2]) * (hi[2] - lo[2]);
  const double min_area = 1e-12 * d2;
  std::vector<uint8_t> ok(triangle_count, 0);
  for (size_t t = 0; t < triangle_count; ++t) {
    const uint32_t a = corners[3 * t], b = corners[3 * t + 1], c = corners[3 * t + 2];
    if (a == b || b == c || a == c) continue;
    const double ax = double(p[3 * b]) - p[3 * a], ay = double(p[3 * b + 1]) - p[3 * a + 1],
                 az = double(p[3 * b + 2]) - p[3 * a + 2];
    const double bx = double(p[3 * c]) - p[3 * a], by = double(p[3 * c + 1]) - p[3 * a + 1],
                 bz = double(p[3 * c + 2]) - p[3 * a + 2];
    const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
    const double area = 0.5 * std::sqrt(cx * cx + cy * cy + cz * cz);
    ok[t] = area > min_area ? 1 : 0;
  }
  return ok;
}

std::vector<float> area_weighted_normals(const std::vector<float>& positions,
                                         const std::vector<uint32_t>& triangles) {
  if (positions.size() % 3 != 0 || triangles.size() % 3 != 0)
    fail(PRT_ERROR_INVALID_ARGUMENT, "area_weighted_normals: array sizes are not multiples of 3");
  const size_t nv = positions.size() / 3;
  for (uint32_t v : triangles)
    if (v >= nv)
      fail(PRT_ERROR_INVALID_ARGUMENT, "area_weighted_normals: triangle index " +
                                           std::to_string(v) + " out of range (" +
                                           std::to_string(nv) + " vertices)");
  std::vector<uint32_t> face_start(triangles.size() / 3 + 1);
  for (size_t f = 0; f < face_start.size(); ++f) face_start[f] = uint32_t(3 * f);
  const std::vector<double> sums = polygon_normal_sums(positions, nv, face_start, triangles, nullptr);
  std::vector<float> n(3 * nv);
  for (size_t v = 0; v < nv; ++v) {
    if (!unit(&sums[3 * v], &n[3 * v])) {
      n[3 * v] = 0.0f;
      n[3 * v + 1] = 0.0f;
      n[3 * v + 2] = 1.0f;
    }
  }
  return n;
}

MeshData load_mesh(const std::string& path) {
  // The file first (missing -> IO), then the format.
  struct stat st;
  if (::stat(path.c_str(), &st) != 0)
    fail(PRT_ERROR_IO, path + ": cannot open: " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) fail(PRT_ERROR_IO, path + ": cannot open: " + std::strerror(EISDIR));
  {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) fail(PRT_ERROR_IO, path + ": cannot open: " + std::strerror(errno));
    std::fclose(f);
  }
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  const std::string ext =
      dot == std::string::npos || (slash != std::string::npos && dot < slash)
          ? std::string()
          : lower(path.substr(dot));
  if (ext != ".obj" && ext != ".ply" && ext != ".off" && ext != ".stl")
    fail(PRT_ERROR_UNSUPPORTED,
         path + ": unsupported mesh format '" + ext + "' (supported: .obj .ply .off .stl)");

  std::vector<std::string> warnings;
  FileMesh m = ext == ".obj" ? load_obj(path, warnings) : load_other(path, ext, warnings);
  return build(path, m, std::move(warnings));
}

}  // namespace prt
