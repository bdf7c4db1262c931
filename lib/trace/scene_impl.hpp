// trace.cpp's Scene::Impl and the faces a call's origin lies on, shared with origin.cpp.
// Private to lib/trace.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <vector>

#include "trace/embree.hpp"
#include "trace/trace.hpp"

namespace prt::trace {

// The faces a call's ray origin lies on (faces_at, blocked_at_origin): the traced triangles
// within `tol` (half the ray offset) of it, ascending, with their planes.
struct OnFaces {
  struct Face {
    double p0[3], e1[3], e2[3];  // p1 - p0, p2 - p0
    double n[3];                 // unit, (p1 - p0) x (p2 - p0)
    double d00, d01, d11, det;   // for barycentrics in its plane
  };
  double origin[3];
  double tol;
  std::vector<uint32_t> triangles;  // ascending
  std::vector<Face> faces;          // per triangle
};

struct Scene::Impl {
  RTCScene scene = nullptr;
  std::vector<size_t> mesh_first_triangle;
  // Per geometry, its vertex and index buffers (owned by the geometry, which the scene keeps):
  // closest() recomputes every hit's barycentrics from them.
  std::vector<const float*> vertices;
  std::vector<const uint32_t*> indices;
  std::vector<uint32_t> mesh_first_vertex;  // global index of each geometry's vertex 0
  size_t vertex_end = 0;                     // one past the last geometry's last vertex
  // Where a hit lies on an edge or a vertex, which triangle Embree reports is a tie its
  // traversal breaks, differently per ISA; closest() gives such a hit to one canonical
  // triangle instead (edge_snap). What it needs, made on the first closest():
  //   position[v]: an id per distinct position (vertices at the same point, such as the two
  //     sides of a UV seam or of a mirrored mesh, share it);
  //   incident[incident_first[p] ..]: the traced triangles touching position p, ascending.
  std::once_flag adjacency_once;
  std::vector<uint32_t> position, incident_first, incident;
  double snap = 0;  // the distance within which a hit point is on an edge or a vertex
  void build_adjacency();
  size_t geometry_of(uint32_t triangle) const {
    return size_t(std::upper_bound(mesh_first_triangle.begin(), mesh_first_triangle.end(), size_t(triangle)) -
                  mesh_first_triangle.begin()) - 1;
  }
  // The global vertex indices of a global triangle, and the vertex buffer they index locally.
  void corners(uint32_t triangle, uint32_t global[3], const float* p[3]) const {
    const size_t g = geometry_of(triangle);
    const uint32_t* tri = indices[g] + 3 * (size_t(triangle) - mesh_first_triangle[g]);
    for (int k = 0; k < 3; ++k) {
      global[k] = mesh_first_vertex[g] + tri[k];
      p[k] = vertices[g] + 3 * size_t(tri[k]);
    }
  }
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
  }
};

}  // namespace prt::trace
