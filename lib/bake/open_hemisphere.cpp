// Open-hemisphere vertices (open_hemisphere.hpp): a BVH over the vertex positions and, per
// vertex, a branch-and-bound search for a point above its tangent plane.
//
// The bound of a node. Each node has an orthonormal frame (m, T1, T2) at a centre c (m: the mean
// of its points' normals, or its box's thinnest axis), in which a point is q = c + h m + w1 T1 +
// w2 T2, and a paraboloid fitted to its points (least squares, then made to hold for all of them):
//     b + beta.w + sum_k mu-_k w_k^2  <=  h  <=  a + beta.w - sum_k mu+_k w_k^2,   |w_k| <= rho_k
// (T1, T2 the principal directions of the fit, mu+ and mu- its curvatures of either sign, >= 0).
// For a query (p, n), with C = n.m and s_k = n.T_k, (q - p).n = (c - p).n + C h + s.w is then at
// most (c - p).n + C a + sum_k g(C mu+_k, s_k + C beta_k, rho_k) when C >= 0 (b and |C| mu- when
// C < 0), g(mu, sigma, rho) = max over |w| <= rho of sigma w - mu w^2, in closed form. This is
// exact on planes and loose by O(s^3) on smooth surfaces (s the node's size), so an exact vertex
// visits O(log V) nodes: ~20-40 at 1M vertices on spheres, ellipsoids, tori and cylinders. (A box
// or slab bound is loose by O(s) or O(s^2): on a sphere a query then visits O(sqrt V) nodes, ~75
// at 1M, and on a cylinder, whose tangent plane touches it along a whole line, every node along
// the line: O(V^1.5) in all.)
//
// Rounding safety: the bound is raised by kMargin (1 + |n|_1) (sum_i |c0_i - p_i| + e0_i) (c0,
// e0: the root box's centre and half extent), which bounds the magnitude of every term of every
// node's bound, at 1e-10 some thousands of times their worst rounding (the curvatures are clamped
// so that mu rho^2 stays within the node's size), so a node is skipped only when none of its
// points has exact_height(q, p, n) > eps as computed: the flags are exactly those of the brute
// force. (The margin is ~1e-9 x the scene's size, far below eps.) exact_height is evaluated in one
// fixed order (lib CMakeLists builds this file with -ffp-contract=off), so the brute force over
// it agrees bit for bit.
#include "bake/open_hemisphere.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>
#include <thread>

#include "core/error.hpp"
#include "core/pmath.hpp"

namespace prt {

namespace {

constexpr uint32_t kLeafSize = 16;
// Vertices (and nodes) per work item of a thread; the results do not depend on it.
constexpr size_t kChunk = 2048;
constexpr double kMargin = 1e-10;
// Points of a node used for its least-squares fit (evenly strided); the bound holds for all.
constexpr uint32_t kFitPoints = 64;

// 136 bytes: the frame in double (its orthonormality is part of the bound), the rest in float,
// rounded outward.
struct Node {
  double m[3], t1[3], t2[3];
  float c[3];
  float a, b;           // the paraboloids' offsets
  float beta[2];        // their slope along T1, T2
  float kappa[2];       // curvature along T1, T2: mu+ = max(kappa, 0), mu- = max(-kappa, 0)
  float rho[2];         // >= max |w_k| over the points
  uint32_t begin, count;  // points [begin, begin + count) in BVH order
  uint32_t first;         // children [first, first + children); the root is never a child
  uint32_t children;      // 2 to 4; 0 for a leaf
};

struct Point {
  float x[3];
  uint32_t id;
};

struct Bvh {
  std::vector<Node> nodes;
  std::vector<double> x, y, z;  // the points in BVH order
  std::vector<uint32_t> id;     // their vertex indices
  double c0[3] = {0, 0, 0}, e0[3] = {0, 0, 0};  // the root box
};

float round_up(double v) {
  float f = float(v);
  if (double(f) < v) f = std::nextafter(f, INFINITY);
  return f;
}
float round_down(double v) {
  float f = float(v);
  if (double(f) > v) f = std::nextafter(f, -INFINITY);
  return f;
}

double dot3(const double* u, const double* v) { return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]; }

// Solves the symmetric 6 x 6 system A x = y (Gaussian elimination, partial pivoting); false when
// it is singular to working precision.
bool solve6(double A[6][6], double y[6], double x[6]) {
  for (int i = 0; i < 6; ++i) {
    int piv = i;
    for (int r = i + 1; r < 6; ++r)
      if (std::abs(A[r][i]) > std::abs(A[piv][i])) piv = r;
    if (!(std::abs(A[piv][i]) > 1e-12)) return false;
    if (piv != i) {
      std::swap(A[piv], A[i]);
      std::swap(y[piv], y[i]);
    }
    for (int r = i + 1; r < 6; ++r) {
      const double f = A[r][i] / A[i][i];
      for (int k = i; k < 6; ++k) A[r][k] -= f * A[i][k];
      y[r] -= f * y[i];
    }
  }
  for (int i = 5; i >= 0; --i) {
    double v = y[i];
    for (int k = i + 1; k < 6; ++k) v -= A[i][k] * x[k];
    x[i] = v / A[i][i];
  }
  return true;
}

// The frame and paraboloids of one node (see the top of the file).
void fit_node(Node& node, const Bvh& b, const double normal_sum[3], const float lo[3], const float hi[3]) {
  const uint32_t begin = node.begin, count = node.count;
  double c[3], e[3];
  for (int i = 0; i < 3; ++i) {
    node.c[i] = float(0.5 * (double(lo[i]) + double(hi[i])));
    c[i] = node.c[i];
    e[i] = std::max(double(hi[i]) - c[i], c[i] - double(lo[i]));
  }
  // m: the mean normal where the normals agree, else the box's thinnest axis.
  double m[3] = {normal_sum[0], normal_sum[1], normal_sum[2]};
  double ml = std::sqrt(dot3(m, m));
  if (!(ml > 0.25 * count)) {
    int thin = 0;
    for (int i = 1; i < 3; ++i)
      if (e[i] < e[thin]) thin = i;
    m[0] = m[1] = m[2] = 0, m[thin] = 1, ml = 1;
  }
  for (double& v : m) v /= ml;
  // A tangent basis (u1, u2) of m.
  double u1[3] = {0, -m[2], m[1]};
  if (std::abs(m[0]) > 0.5) u1[0] = -m[1], u1[1] = m[0], u1[2] = 0;
  const double l1 = std::sqrt(dot3(u1, u1));
  for (double& v : u1) v /= l1;
  const double u2[3] = {m[1] * u1[2] - m[2] * u1[1], m[2] * u1[0] - m[0] * u1[2], m[0] * u1[1] - m[1] * u1[0]};
  const double radius = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
  const double inv_r = radius > 0 ? 1 / radius : 0;

  // Least squares of h ~ alpha + beta.w + w' K w over (some of) the points, w scaled by 1/radius.
  double A[6][6] = {}, y[6] = {}, sol[6] = {};
  const uint32_t stride = std::max<uint32_t>(1, count / kFitPoints);
  for (uint32_t k = begin; k < begin + count; k += stride) {
    const double d[3] = {b.x[k] - c[0], b.y[k] - c[1], b.z[k] - c[2]};
    const double h = dot3(d, m), w1 = dot3(d, u1) * inv_r, w2 = dot3(d, u2) * inv_r;
    const double f[6] = {1, w1, w2, w1 * w1, w1 * w2, w2 * w2};
    for (int i = 0; i < 6; ++i) {
      for (int j = i; j < 6; ++j) A[i][j] += f[i] * f[j];
      y[i] += f[i] * h * inv_r;
    }
  }
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < i; ++j) A[i][j] = A[j][i];
  double trace = 0;
  for (int i = 0; i < 6; ++i) trace += A[i][i];
  for (int i = 0; i < 6; ++i) A[i][i] += 1e-9 * trace;  // a touch of ridge: degenerate point sets
  double beta_u[2] = {0, 0}, K[3] = {0, 0, 0};  // K: k11, k12, k22 in the (u1, u2) basis, unscaled
  if (radius > 0 && solve6(A, y, sol)) {
    beta_u[0] = sol[1], beta_u[1] = sol[2];
    K[0] = sol[3] * inv_r, K[1] = 0.5 * sol[4] * inv_r, K[2] = sol[5] * inv_r;
  }
  // Principal directions: the eigenvectors of K; T1 = cos u1 + sin u2, T2 = -sin u1 + cos u2.
  const double th = 0.5 * pm::atan2(2 * K[1], K[0] - K[2]);
  const double cs = pm::cos(th), sn = pm::sin(th);
  double eig[2] = {cs * cs * K[0] + 2 * cs * sn * K[1] + sn * sn * K[2], sn * sn * K[0] - 2 * cs * sn * K[1] + cs * cs * K[2]};
  const double beta[2] = {cs * beta_u[0] + sn * beta_u[1], -sn * beta_u[0] + cs * beta_u[1]};
  for (int i = 0; i < 3; ++i) {
    node.m[i] = m[i];
    node.t1[i] = cs * u1[i] + sn * u2[i];
    node.t2[i] = -sn * u1[i] + cs * u2[i];
  }
  // Curvatures clamped to |kappa| radius^2 <= 2 radius (|kappa| rho^2 <= 2 radius for any rho) and
  // slopes to 16, so that every term of the bound stays within ~20 x the node's size (the margin).
  const double lim = radius > 1e-30 ? 2 * inv_r : 0.0;
  for (int k = 0; k < 2; ++k) {
    node.beta[k] = std::isfinite(beta[k]) && radius > 1e-30 ? float(std::max(-16.0, std::min(16.0, beta[k]))) : 0.0f;
    const double kap = std::isfinite(eig[k]) ? -eig[k] : 0.0;  // h = -w' K w
    node.kappa[k] = float(std::max(-lim, std::min(lim, kap)));
  }
  const double k1 = node.kappa[0], k2 = node.kappa[1], b1 = node.beta[0], b2 = node.beta[1];
  const double p1 = std::max(k1, 0.0), p2 = std::max(k2, 0.0), n1 = std::max(-k1, 0.0), n2 = std::max(-k2, 0.0);
  double rho[2] = {0, 0}, amax = -INFINITY, bmin = INFINITY;
  for (uint32_t k = begin; k < begin + count; ++k) {
    const double d[3] = {b.x[k] - c[0], b.y[k] - c[1], b.z[k] - c[2]};
    const double h = dot3(d, node.m), w1 = dot3(d, node.t1), w2 = dot3(d, node.t2);
    rho[0] = std::max(rho[0], std::abs(w1)), rho[1] = std::max(rho[1], std::abs(w2));
    const double lin = h - (b1 * w1 + b2 * w2), q1 = w1 * w1, q2 = w2 * w2;
    amax = std::max(amax, lin + (p1 * q1 + p2 * q2));
    bmin = std::min(bmin, lin - (n1 * q1 + n2 * q2));
  }
  node.rho[0] = round_up(rho[0]), node.rho[1] = round_up(rho[1]);
  node.a = round_up(amax);
  node.b = round_down(bmin);
  if (!std::isfinite(node.a) || !std::isfinite(node.b) || !std::isfinite(node.rho[0]) || !std::isfinite(node.rho[1])) {
    // Out of float range: a node never skipped (its bound is +inf or NaN).
    node.a = INFINITY, node.b = -INFINITY;
  }
}

// Runs f(i) for i in [0, n) on `threads` threads (the caller one of them), `chunk` at a time.
template <class F>
void parallel_for(size_t n, unsigned threads, size_t chunk, const F& f) {
  const size_t chunks = (n + chunk - 1) / chunk;
  const unsigned t = unsigned(std::min<size_t>(threads, chunks));
  std::atomic<size_t> next{0};
  auto run = [&] {
    for (size_t c; (c = next.fetch_add(1, std::memory_order_relaxed)) < chunks;)
      for (size_t i = c * chunk, end = std::min(n, (c + 1) * chunk); i < end; ++i) f(i);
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
}

// Runs f(begin, end) over the chunks of [0, n) on `threads` threads (as parallel_for).
template <class F>
void parallel_for_chunks(size_t n, unsigned threads, size_t chunk, const F& f) {
  const size_t chunks = (n + chunk - 1) / chunk;
  parallel_for(chunks, threads, 1, [&](size_t c) { f(c * chunk, std::min(n, (c + 1) * chunk)); });
}

Bvh build(const std::vector<float>& positions, const std::vector<float>& normals, unsigned threads) {
  const size_t n = positions.size() / 3;
  Bvh b;
  if (n == 0) return b;
  std::vector<Point> pts(n);
  for (size_t i = 0; i < n; ++i)
    pts[i] = Point{{positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]}, uint32_t(i)};
  // A binary tree of median splits along the longest axis of each box. Its shape depends on n
  // alone (a node of c points has children of c / 2 and c - c / 2), so it is laid out first,
  // breadth-first (parents before children, each level contiguous); then each level's nodes are
  // split in parallel, their point ranges disjoint.
  struct Split {
    uint32_t begin, count, left;  // left = 0: a leaf
    uint8_t depth;
  };
  std::vector<Split> bin = {{0, uint32_t(n), 0, 0}};
  bin.reserve(n / 4 + 2);
  std::vector<size_t> levels = {0};  // the first node of each level, then the end
  for (size_t ni = 0; ni < bin.size(); ++ni) {
    if (bin[ni].depth != bin[levels.back()].depth) levels.push_back(ni);
    const Split sp = bin[ni];
    if (sp.count <= kLeafSize) continue;
    bin[ni].left = uint32_t(bin.size());
    bin.push_back({sp.begin, sp.count / 2, 0, uint8_t(sp.depth + 1)});
    bin.push_back({sp.begin + sp.count / 2, sp.count - sp.count / 2, 0, uint8_t(sp.depth + 1)});
  }
  levels.push_back(bin.size());
  std::vector<float> boxes(6 * bin.size());  // lo, hi per binary node
  for (size_t l = 0; l + 1 < levels.size(); ++l)
    parallel_for(levels[l + 1] - levels[l], threads, 1, [&](size_t k) {
      const size_t ni = levels[l] + k;
      const uint32_t begin = bin[ni].begin, count = bin[ni].count;
      float* lo = &boxes[6 * ni];
      float* hi = lo + 3;
      for (int a = 0; a < 3; ++a) lo[a] = hi[a] = pts[begin].x[a];
      for (uint32_t j = begin + 1; j < begin + count; ++j)
        for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], pts[j].x[a]), hi[a] = std::max(hi[a], pts[j].x[a]);
      if (!bin[ni].left) return;
      int axis = 0;
      for (int a = 1; a < 3; ++a)
        if (double(hi[a]) - lo[a] > double(hi[axis]) - lo[axis]) axis = a;
      // Ties broken by index: the same tree whatever the standard library's nth_element does.
      std::nth_element(pts.begin() + begin, pts.begin() + begin + count / 2, pts.begin() + begin + count,
                       [axis](const Point& u, const Point& v) {
                         return u.x[axis] < v.x[axis] || (u.x[axis] == v.x[axis] && u.id < v.id);
                       });
    });
  b.x.resize(n), b.y.resize(n), b.z.resize(n), b.id.resize(n);
  for (size_t k = 0; k < n; ++k) b.x[k] = pts[k].x[0], b.y[k] = pts[k].x[1], b.z[k] = pts[k].x[2], b.id[k] = pts[k].id;
  pts = {};
  for (int a = 0; a < 3; ++a) {
    b.c0[a] = 0.5 * (double(boxes[a]) + double(boxes[3 + a]));
    b.e0[a] = 0.5 * (double(boxes[3 + a]) - double(boxes[a]));
  }
  // The searched tree: every other level of the binary one (children are grandchildren, or a
  // child that is a leaf), so half the nodes to fit and to pop.
  std::vector<uint32_t> of;  // the binary node of each node
  of.reserve(bin.size() / 2 + 2);
  auto fresh = [&](uint32_t bi) {
    Node node{};
    node.begin = bin[bi].begin, node.count = bin[bi].count;
    b.nodes.push_back(node);
    of.push_back(bi);
  };
  b.nodes.reserve(bin.size() / 2 + 2);
  fresh(0);
  for (size_t ni = 0; ni < b.nodes.size(); ++ni) {
    const Split& sp = bin[of[ni]];
    if (!sp.left) continue;
    b.nodes[ni].first = uint32_t(b.nodes.size());
    for (uint32_t c = sp.left; c < sp.left + 2; ++c) {
      if (!bin[c].left) {
        fresh(c);
      } else {
        fresh(bin[c].left);
        fresh(bin[c].left + 1);
      }
    }
    b.nodes[ni].children = uint32_t(b.nodes.size() - b.nodes[ni].first);
  }
  bin = {};
  // The sums of the (finite) normals, bottom-up.
  std::vector<double> sum(3 * b.nodes.size(), 0.0);
  for (size_t ni = b.nodes.size(); ni-- > 0;) {
    const Node& node = b.nodes[ni];
    double* s = &sum[3 * ni];
    if (node.children) {
      for (uint32_t c = node.first; c < node.first + node.children; ++c)
        for (int a = 0; a < 3; ++a) s[a] += sum[3 * c + a];
      continue;
    }
    for (uint32_t k = node.begin; k < node.begin + node.count; ++k) {
      const float* nq = &normals[3 * size_t(b.id[k])];
      if (std::isfinite(nq[0]) && std::isfinite(nq[1]) && std::isfinite(nq[2]))
        for (int a = 0; a < 3; ++a) s[a] += nq[a];
    }
  }
  parallel_for(b.nodes.size(), threads, 256, [&](size_t ni) {
    fit_node(b.nodes[ni], b, &sum[3 * ni], &boxes[6 * size_t(of[ni])], &boxes[6 * size_t(of[ni]) + 3]);
  });
  return b;
}

inline double height(double qx, double qy, double qz, const double p[3], const double n[3]) {
  return ((qx - p[0]) * n[0] + (qy - p[1]) * n[1]) + (qz - p[2]) * n[2];
}

// max over |w| <= rho of sigma w - mu w^2 (mu >= 0).
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
inline double g(double mu, double sigma, double rho) {
  const double as = std::abs(sigma);
  return mu > 0 && as < 2 * mu * rho ? sigma * sigma / (4 * mu) : as * rho - mu * rho * rho;
}

// >= height(q) - margin for every point q of the node (see the top of the file).
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
inline double bound(const Node& node, const double p[3], const double n[3]) {
  const double dc = (double(node.c[0]) - p[0]) * n[0] + (double(node.c[1]) - p[1]) * n[1] + (double(node.c[2]) - p[2]) * n[2];
  const double C = dot3(n, node.m), s1 = dot3(n, node.t1), s2 = dot3(n, node.t2);
  const double sg1 = s1 + C * double(node.beta[0]), sg2 = s2 + C * double(node.beta[1]);
  const double k1 = node.kappa[0], k2 = node.kappa[1];
  if (C >= 0)
    return dc + C * double(node.a) + g(C * std::max(k1, 0.0), sg1, node.rho[0]) + g(C * std::max(k2, 0.0), sg2, node.rho[1]);
  return dc + C * double(node.b) + g(-C * std::max(-k1, 0.0), sg1, node.rho[0]) + g(-C * std::max(-k2, 0.0), sg2, node.rho[1]);
}

// Whether some point has height > eps (or a NaN height) above the plane of (p, n). *hint: a
// point (its BVH position) tried first, and on return the point that refuted it: the queries of
// a texel bake come in texel order, and the point above one texel's plane is usually above its
// neighbour's too. Which point refutes does not change the answer.
bool refuted(const Bvh& b, const double p[3], const double n[3], double eps, uint32_t* hint = nullptr) {
  if (b.nodes.empty()) return false;
  if (hint && *hint < b.x.size() && !(height(b.x[*hint], b.y[*hint], b.z[*hint], p, n) <= eps)) return true;
  double scale = 0;
  for (int a = 0; a < 3; ++a) scale += std::abs(b.c0[a] - p[a]) + b.e0[a];
  // A node is skipped when bound + margin <= eps.
  const double t = eps - kMargin * (1 + std::abs(n[0]) + std::abs(n[1]) + std::abs(n[2])) * scale;
  if (bound(b.nodes[0], p, n) <= t) return false;
  // The binary tree halves the point count at every level: depth <= 32, 16 levels here, and a
  // depth-first search holds at most 3 pending siblings per level.
  uint32_t stack[64];
  int sp = 0;
  stack[sp++] = 0;
  while (sp > 0) {
    const Node& node = b.nodes[stack[--sp]];
    if (node.children == 0) {
      for (uint32_t k = node.begin; k < node.begin + node.count; ++k)
        if (!(height(b.x[k], b.y[k], b.z[k], p, n) <= eps)) {
          if (hint) *hint = k;
          return true;
        }
      continue;
    }
    // The open children, pushed by increasing bound: the largest (the likeliest to hold a
    // refuting point) is searched first.
    double bd[4];
    uint32_t id[4];
    int open = 0;
    for (uint32_t c = node.first; c < node.first + node.children; ++c) {
      const double v = bound(b.nodes[c], p, n);
      if (v <= t) continue;
      int j = open++;
      for (; j > 0 && bd[j - 1] > v; --j) bd[j] = bd[j - 1], id[j] = id[j - 1];
      bd[j] = v, id[j] = c;
    }
    for (int j = 0; j < open; ++j) stack[sp++] = id[j];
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
                                              size_t first, size_t count, double eps, unsigned threads,
                                              size_t geometry) {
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
  geometry = std::min(geometry, vertices);
  std::vector<uint8_t> flags(count, 0);
  if (count == 0 || std::isnan(eps)) return flags;
  for (float v : positions)
    if (!std::isfinite(v)) return flags;

  const unsigned t = threads ? threads : std::max(1u, std::thread::hardware_concurrency());
  // The tree over the geometry's points only: the positions past it are queries.
  const Bvh bvh = geometry == vertices ? build(positions, normals, t)
                                       : build(std::vector<float>(positions.begin(), positions.begin() + long(3 * geometry)),
                                               std::vector<float>(normals.begin(), normals.begin() + long(3 * geometry)), t);
  auto query = [&](size_t v, const double p[3], uint32_t* hint) {
    const float* nf = &normals[3 * v];
    if (!finite3(nf) || (nf[0] == 0 && nf[1] == 0 && nf[2] == 0)) return;
    const double n[3] = {nf[0], nf[1], nf[2]};
    flags[v - first] = refuted(bvh, p, n, eps, hint) ? 0 : 1;
  };
  // Queries of the tree's own points in BVH order (neighbours after one another, so their
  // searches share cached nodes), the others in index order; each flag written once at its own
  // index: the same flags for any thread count.
  if (first < geometry)
    parallel_for(geometry, t, kChunk, [&](size_t k) {
      const size_t v = bvh.id[k];
      if (v < first || v - first >= count) return;
      const double p[3] = {bvh.x[k], bvh.y[k], bvh.z[k]};
      query(v, p, nullptr);
    });
  const size_t from = std::max(first, geometry);
  if (first + count > from)
    parallel_for_chunks(first + count - from, t, kChunk, [&](size_t begin, size_t end) {
      uint32_t hint = UINT32_MAX;  // per run of queries: the flags do not depend on it
      for (size_t k = begin; k < end; ++k) {
        const float* q = &positions[3 * (from + k)];
        const double p[3] = {q[0], q[1], q[2]};
        query(from + k, p, &hint);
      }
    });
  return flags;
}

}  // namespace prt
