// Exact vertices (exact.hpp): a BVH over the vertex positions and, per vertex, a branch-and-bound
// search for a point above its tangent plane.
//
// A node's bound on (q - p).n over its points q takes the smaller of two: the box, (c - p).n +
// sum_i e_i |n_i| (c, e: the box's centre and half extent), and a slab along the node's mean
// normal m, (c - p).n + max_q (q - c).m + sum_i e_i |n_i - m_i|. The box alone is loose by about
// the node's size s, so on a convex surface a query visits every node within ~sqrt(s R) of p
// (R the curvature radius): O(sqrt V) per exact vertex, seconds at 1M vertices. Near p the slab
// is loose only by s |n - m| ~ s d / R (d the node's distance), which keeps O(1) nodes per level:
// O(log V) per vertex.
//
// Rounding safety: the bound is raised by 1e-12 (1 + |n|_1) (sum_i |c_i - p_i| + sum_i e_i), some
// thousand times the worst rounding of the bound and of exact_height at those magnitudes, so a
// node is skipped only when none of its points has exact_height(q, p, n) > eps as computed: the
// flags are exactly those of the brute force. (The margin is ~1e-12 x the scene's size, far below
// eps; it costs no extra descent in practice.) exact_height is evaluated in one fixed order
// (lib CMakeLists builds this file with -ffp-contract=off), so the brute force over it agrees
// bit for bit.
#include "bake/exact.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>
#include <thread>

#include "core/error.hpp"

namespace prt {

namespace {

constexpr uint32_t kLeafSize = 8;
// Vertices per work item of a thread; the flags do not depend on it.
constexpr size_t kChunk = 2048;
constexpr double kMargin = 1e-12;

struct Node {
  double c[3], e[3];  // box centre and half extent
  double m[3];        // the mean of the points' normals (0 when none is finite)
  double smax;        // max over the points of (q - c).m
  uint32_t begin, count;  // points [begin, begin + count) in BVH order
  uint32_t left;          // children left, left + 1; 0 for a leaf (the root is never a child)
};

struct Bvh {
  std::vector<Node> nodes;
  std::vector<double> x, y, z;  // the points in BVH order
};

Bvh build(const std::vector<float>& positions, const std::vector<float>& normals) {
  const size_t n = positions.size() / 3;
  Bvh b;
  if (n == 0) return b;
  std::vector<uint32_t> perm(n);
  for (size_t i = 0; i < n; ++i) perm[i] = uint32_t(i);
  b.nodes.reserve(n / 2 + 1);
  auto fresh = [](uint32_t begin, uint32_t count) {
    Node node{};
    node.begin = begin, node.count = count;
    return node;
  };
  b.nodes.push_back(fresh(0, uint32_t(n)));
  std::vector<uint32_t> todo = {0};
  while (!todo.empty()) {
    const uint32_t ni = todo.back();
    todo.pop_back();
    const uint32_t begin = b.nodes[ni].begin, count = b.nodes[ni].count;
    double lo[3], hi[3], m[3] = {0, 0, 0};
    for (int a = 0; a < 3; ++a) lo[a] = hi[a] = double(positions[3 * size_t(perm[begin]) + a]);
    for (uint32_t k = begin; k < begin + count; ++k) {
      const float* q = &positions[3 * size_t(perm[k])];
      const float* nq = &normals[3 * size_t(perm[k])];
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], double(q[a])), hi[a] = std::max(hi[a], double(q[a]));
      if (std::isfinite(nq[0]) && std::isfinite(nq[1]) && std::isfinite(nq[2]))
        for (int a = 0; a < 3; ++a) m[a] += nq[a];
    }
    const double ml = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    Node& node = b.nodes[ni];
    for (int a = 0; a < 3; ++a) {
      node.c[a] = 0.5 * (lo[a] + hi[a]);
      node.e[a] = std::max(hi[a] - node.c[a], node.c[a] - lo[a]);
      node.m[a] = ml > 1e-6 * count ? m[a] / ml : 0.0;
    }
    node.smax = -INFINITY;
    for (uint32_t k = begin; k < begin + count; ++k) {
      const float* q = &positions[3 * size_t(perm[k])];
      node.smax = std::max(node.smax, ((q[0] - node.c[0]) * node.m[0] + (q[1] - node.c[1]) * node.m[1]) +
                                          (q[2] - node.c[2]) * node.m[2]);
    }
    if (count <= kLeafSize) continue;
    int axis = 0;
    for (int a = 1; a < 3; ++a)
      if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
    const uint32_t half = count / 2;
    // Ties broken by index: the same tree whatever the standard library's nth_element does.
    std::nth_element(perm.begin() + begin, perm.begin() + begin + half, perm.begin() + begin + count,
                     [&](uint32_t u, uint32_t v) {
                       const float fu = positions[3 * size_t(u) + axis], fv = positions[3 * size_t(v) + axis];
                       return fu < fv || (fu == fv && u < v);
                     });
    const uint32_t left = uint32_t(b.nodes.size());
    b.nodes[ni].left = left;
    b.nodes.push_back(fresh(begin, half));
    b.nodes.push_back(fresh(begin + half, count - half));
    todo.push_back(left + 1);
    todo.push_back(left);
  }
  b.x.resize(n), b.y.resize(n), b.z.resize(n);
  for (size_t k = 0; k < n; ++k) {
    const float* q = &positions[3 * size_t(perm[k])];
    b.x[k] = q[0], b.y[k] = q[1], b.z[k] = q[2];
  }
  return b;
}

inline double height(double qx, double qy, double qz, const double p[3], const double n[3]) {
  return ((qx - p[0]) * n[0] + (qy - p[1]) * n[1]) + (qz - p[2]) * n[2];
}

// >= height(q) as computed for every point q of the node (see the top of the file); nf is
// kMargin (1 + |n|_1).
inline double bound(const Node& node, const double p[3], const double n[3], double nf) {
  double dc = 0, box = 0, slab = node.smax, scale = 0;
  for (int a = 0; a < 3; ++a) {
    const double d = node.c[a] - p[a];
    dc += d * n[a];
    box += node.e[a] * std::abs(n[a]);
    slab += node.e[a] * std::abs(n[a] - node.m[a]);
    scale += std::abs(d) + node.e[a];
  }
  return dc + std::min(box, slab) + nf * scale;
}

// Whether some point has height > eps (or a NaN height) above the plane of (p, n).
bool refuted(const Bvh& b, const double p[3], const double n[3], double eps) {
  if (b.nodes.empty()) return false;
  const double nf = kMargin * (1 + std::abs(n[0]) + std::abs(n[1]) + std::abs(n[2]));
  if (bound(b.nodes[0], p, n, nf) <= eps) return false;
  // The tree halves the point count at every level: depth <= 32, and a depth-first search holds
  // at most one pending sibling per level.
  uint32_t stack[72];
  int sp = 0;
  stack[sp++] = 0;
  while (sp > 0) {
    const Node& node = b.nodes[stack[--sp]];
    if (node.left == 0) {
      for (uint32_t k = node.begin; k < node.begin + node.count; ++k)
        if (!(height(b.x[k], b.y[k], b.z[k], p, n) <= eps)) return true;
      continue;
    }
    const double bl = bound(b.nodes[node.left], p, n, nf), br = bound(b.nodes[node.left + 1], p, n, nf);
    const bool ol = !(bl <= eps), orr = !(br <= eps);
    // The child with the larger bound on top: it holds the likeliest refuting point.
    if (ol && orr) {
      if (bl >= br) stack[sp++] = node.left + 1, stack[sp++] = node.left;
      else stack[sp++] = node.left, stack[sp++] = node.left + 1;
    } else if (ol) {
      stack[sp++] = node.left;
    } else if (orr) {
      stack[sp++] = node.left + 1;
    }
  }
  return false;
}

bool finite3(const float* v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

}  // namespace

double exact_height(const float* q, const float* p, const float* n) {
  const double pd[3] = {p[0], p[1], p[2]}, nd[3] = {n[0], n[1], n[2]};
  return height(q[0], q[1], q[2], pd, nd);
}

std::vector<uint8_t> open_hemisphere_vertices(const std::vector<float>& positions, const std::vector<float>& normals,
                                              size_t first, size_t count, double eps, unsigned threads) {
  if (positions.size() % 3 != 0 || normals.size() != positions.size())
    fail(PRT_ERROR_INVALID_ARGUMENT, "open_hemisphere_vertices: " + std::to_string(positions.size()) +
                                         " position floats and " + std::to_string(normals.size()) +
                                         " normal floats (want the same multiple of 3)");
  const size_t vertices = positions.size() / 3;
  if (first > vertices || count > vertices - first)
    fail(PRT_ERROR_INVALID_ARGUMENT, "open_hemisphere_vertices: vertices [" + std::to_string(first) + ", " +
                                         std::to_string(first) + " + " + std::to_string(count) + ") past " +
                                         std::to_string(vertices));
  if (vertices > size_t(UINT32_MAX))
    fail(PRT_ERROR_INVALID_ARGUMENT, "open_hemisphere_vertices: more than 2^32 - 1 vertices");
  std::vector<uint8_t> flags(count, 0);
  if (count == 0 || std::isnan(eps)) return flags;
  for (float v : positions)
    if (!std::isfinite(v)) return flags;

  const Bvh bvh = build(positions, normals);
  auto work = [&](size_t lo, size_t hi) {
    for (size_t i = lo; i < hi; ++i) {
      const float* pf = &positions[3 * (first + i)];
      const float* nf = &normals[3 * (first + i)];
      if (!finite3(nf) || (nf[0] == 0 && nf[1] == 0 && nf[2] == 0)) continue;
      const double p[3] = {pf[0], pf[1], pf[2]}, n[3] = {nf[0], nf[1], nf[2]};
      flags[i] = refuted(bvh, p, n, eps) ? 0 : 1;
    }
  };

  const size_t chunks = (count + kChunk - 1) / kChunk;
  unsigned t = threads ? threads : std::max(1u, std::thread::hardware_concurrency());
  t = unsigned(std::min<size_t>(t, chunks));
  std::atomic<size_t> next{0};
  auto run = [&] {
    for (size_t c; (c = next.fetch_add(1, std::memory_order_relaxed)) < chunks;)
      work(c * kChunk, std::min(count, (c + 1) * kChunk));
  };
  std::vector<std::thread> pool;
  for (unsigned k = 1; k < t; ++k) {
    try {
      pool.emplace_back(run);
    } catch (...) {
      break;  // fewer threads: the calling thread takes what is left
    }
  }
  run();
  for (auto& th : pool) th.join();
  return flags;
}

}  // namespace prt
