// OPENMESH 9.0 QUIRKS, and what lib/mesh does about them (here: the Recorder and the log
// capture; obj.cpp: the OBJ scan; layout_check.cpp: the OFF/PLY checks):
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
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>

namespace prt::mesh_detail {

using OpenMesh::Vec3d;
using OpenMesh::Vec3f;

// An importer that records the reader's calls.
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

// Runs OpenMesh's reader for `path` into rec, one read at a time, with omerr/omlog captured.
// `file_size` bounds what it may read (Recorder::limit). Errors: PRT_ERROR_BAD_INPUT "<path>:
// cannot read mesh (OpenMesh failed)[: its first message line]" (PRT_ERROR_UNSUPPORTED when
// that says "Unsupported..."), PRT_ERROR_OUT_OF_MEMORY.
void read_with_openmesh(const std::string& path, Recorder& rec, OpenMesh::IO::Options opt,
                        size_t file_size);

}  // namespace prt::mesh_detail
