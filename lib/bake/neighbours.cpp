// The filter's neighbourhoods (denoise.hpp's Denoiser): each vertex's mesh rings (or a texel's
// atlas neighbours), their distances and normal weights, built once per bake.
#include "bake/denoise.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>
#include "core/pmath.hpp"

namespace prt::bake_detail {

namespace {

// The normal weight: 1 for equal normals, exp(-(1 - cos) / 0.02) (0.47 at 10 degrees, 0.05 at
// 20), 0 past 25 degrees: a crease's other side is another surface.
constexpr double kNormalCos = 0.906;  // cos 25 degrees
constexpr double kNormalScale = 0.02;

// The widest linear bandwidth's square (2 edge lengths), where a neighbour keeps its weight g.
constexpr double kWidest = 4.0;

}  // namespace

Denoiser::Denoiser(const prt_scene& s, size_t base, size_t count, unsigned threads)
    : count_(count), threads_(threads), range_(s.neighbour_edges.empty()) {
  const float* p = s.positions.data() + 3 * base;
  const float* n = s.normals.data() + 3 * base;
  // Co-located vertices (the same position to the bit: a mesh's vertices split at UV seams or
  // normal creases) are one point of the surface: groups of them, each vertex in one.
  std::vector<uint32_t> order(count), group(count);
  for (size_t i = 0; i < count; ++i) order[i] = uint32_t(i);
  auto key = [&](uint32_t i) { return std::make_tuple(p[3 * i], p[3 * i + 1], p[3 * i + 2]); };
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return key(a) < key(b) || (key(a) == key(b) && a < b); });
  // Groups numbered in the order of their first vertex, so that the rings below, walked for
  // vertices in order, touch nearby memory (a texel's neighbours are a few rows away).
  std::vector<uint32_t> leader(count);  // [i]: the least vertex co-located with i
  for (size_t q = 0; q < count; ++q)
    leader[order[q]] = q > 0 && key(order[q]) == key(order[q - 1]) ? leader[order[q - 1]] : order[q];
  size_t groups = 0;
  for (size_t i = 0; i < count; ++i) group[i] = leader[i] == i ? uint32_t(groups++) : group[leader[i]];
  std::vector<size_t> gfirst(groups + 1, 0);
  for (size_t i = 0; i < count; ++i) ++gfirst[group[i] + 1];
  for (size_t g = 0; g < groups; ++g) gfirst[g + 1] += gfirst[g];
  std::vector<uint32_t> members(count);
  {
    std::vector<size_t> at(gfirst.begin(), gfirst.end() - 1);
    for (size_t i = 0; i < count; ++i) members[at[group[i]]++] = uint32_t(i);  // ascending within a group
  }
  // The edges between groups within the range, both ways, as rows adj[g] (sorted and unique;
  // flat: the rings below walk them for every vertex).
  const auto& tri = s.triangles;
  auto each_edge = [&](auto f) {
    auto take = [&](size_t a, size_t b) {
      if (a < base || b < base || a >= base + count || b >= base + count) return;
      const uint32_t ga = group[a - base], gb = group[b - base];
      if (ga != gb) f(ga, gb), f(gb, ga);
    };
    for (size_t t = 0; t + 2 < tri.size(); t += 3)
      for (int e = 0; e < 3; ++e) take(tri[t + size_t(e)], tri[t + size_t((e + 1) % 3)]);
    for (size_t e = 0; e + 1 < s.neighbour_edges.size(); e += 2) take(s.neighbour_edges[e], s.neighbour_edges[e + 1]);
  };
  std::vector<size_t> afirst(groups + 1, 0);
  each_edge([&](uint32_t ga, uint32_t) { ++afirst[ga + 1]; });
  for (size_t g = 0; g < groups; ++g) afirst[g + 1] += afirst[g];
  std::vector<uint32_t> alist(afirst[groups]);
  {
    std::vector<size_t> at(afirst.begin(), afirst.end() - 1);
    each_edge([&](uint32_t ga, uint32_t gb) { alist[at[ga]++] = gb; });
  }
  size_t kept = 0;
  for (size_t g = 0; g < groups; ++g) {  // each row sorted and unique, compacted in place
    const size_t lo = afirst[g], hi = afirst[g + 1];
    std::sort(alist.begin() + long(lo), alist.begin() + long(hi));
    afirst[g] = kept;
    for (size_t q = lo; q < hi; ++q)
      if (q == lo || alist[q] != alist[q - 1]) alist[kept++] = alist[q];
  }
  afirst[groups] = kept;
  alist.resize(kept);
  struct Row {
    const uint32_t *b, *e;
    const uint32_t* begin() const { return b; }
    const uint32_t* end() const { return e; }
    bool empty() const { return b == e; }
    size_t size() const { return size_t(e - b); }
  };
  auto adj = [&](size_t g) { return Row{alist.data() + afirst[g], alist.data() + afirst[g + 1]}; };
  auto d2 = [&](size_t i, size_t j) {
    double d = 0;
    for (int c = 0; c < 3; ++c) d += (double(p[3 * i + c]) - p[3 * j + c]) * (double(p[3 * i + c]) - p[3 * j + c]);
    return d;
  };
  scale_.assign(count, 0.0f);
  for (size_t i = 0; i < count; ++i) {
    const uint32_t g = group[i];
    double sum = 0;
    for (uint32_t h : adj(g)) sum += std::sqrt(d2(i, members[gfirst[h]]));
    scale_[i] = adj(g).empty() ? 0.0f : float(sum / double(adj(g).size()));
  }
  // Each vertex's rings over the groups, through the members on its side of any crease (normal
  // weight > 0), the nearest kept.
  // Each thread's vertices [lo, hi) into its own buffer, the buffers then joined in order.
  const size_t chunks = std::max<size_t>(1, std::min<size_t>(threads_, count / 256 + 1));
  std::vector<std::vector<Neighbour>> bufs(chunks);
  first_.assign(count + 1, 0);
  auto build = [&](size_t ch) {  // chunk ch: the vertices [lo, hi)
    const size_t lo = count * ch / chunks, hi = count * (ch + 1) / chunks;
    std::vector<Neighbour>& buf = bufs[ch];
    buf.reserve((hi - lo) * kMaxNeighbours);  // address space: only the pages written are resident
    std::vector<uint32_t> frontier, next;
    std::vector<uint32_t> seen(groups, UINT32_MAX);  // seen[g] == i: g is in i's rings
    std::vector<Neighbour> l;
    l.reserve(4 * kMaxNeighbours);
    for (size_t i = lo; i < hi; ++i) {
      l.clear();
      l.push_back({uint32_t(i), 0.0f, 1.0f});
      auto visit = [&](uint32_t g) {  // adds g's members on i's side; whether any was
        bool any = false;
        for (size_t q = gfirst[g]; q < gfirst[g + 1]; ++q) {
          const uint32_t j = members[q];
          if (j == i) {
            any = true;
            continue;
          }
          const double c = double(n[3 * i]) * n[3 * j] + double(n[3 * i + 1]) * n[3 * j + 1] +
                           double(n[3 * i + 2]) * n[3 * j + 2];
          if (c < kNormalCos) continue;  // not crossed
          l.push_back({j, float(d2(i, j)), c >= 1 ? 1.0f : float(pm::exp(-(1 - c) / kNormalScale))});  // g: d^2 until sorted
          any = true;
        }
        return any;
      };
      seen[group[i]] = uint32_t(i);
      frontier.assign(1, group[i]);
      visit(group[i]);
      for (int ring = 0; ring < kRings && !frontier.empty(); ++ring) {
        next.clear();
        for (uint32_t f : frontier)
          for (uint32_t g : adj(f)) {
            if (seen[g] == uint32_t(i)) continue;
            seen[g] = uint32_t(i);
            if (visit(g)) next.push_back(g);
          }
        frontier.swap(next);
      }
      if (l.size() > kMaxNeighbours)
        std::nth_element(l.begin() + 1, l.begin() + long(kMaxNeighbours), l.end(),
                         [](const Neighbour& a, const Neighbour& b) { return a.g < b.g || (a.g == b.g && a.j < b.j); }),
            l.resize(kMaxNeighbours);
      std::sort(l.begin() + 1, l.end(), [](const Neighbour& a, const Neighbour& b) { return a.j < b.j; });
      const double s2 = 2.0 * double(scale_[i]) * scale_[i] * kWidest;
      for (Neighbour& nb : l) nb.g = s2 > 0 ? float(pm::exp(-double(nb.g) / s2)) : (nb.g == 0 ? 1.0f : 0.0f);
      first_[i + 1] = l.size();
      buf.insert(buf.end(), l.begin(), l.end());
    }
  };
  denoise_parallel_for(chunks, chunks, [&](size_t c0, size_t c1) {
    for (size_t ch = c0; ch < c1; ++ch) build(ch);
  }, 1);
  for (size_t i = 0; i < count; ++i) first_[i + 1] += first_[i];
  nb_.reserve(first_[count]);
  for (auto& b : bufs) nb_.insert(nb_.end(), b.begin(), b.end()), std::vector<Neighbour>().swap(b);
}

}  // namespace prt::bake_detail
