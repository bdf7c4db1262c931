// Open-hemisphere vertices ("exact" in prt_bake_stats.exact_vertices): those whose shadowed
// transport needs no rays, because nothing of the scene lies in the open half-space above their
// tangent plane.
//
// A vertex p with unit normal n is exact when every scene point q has (q - p).n <= eps, i.e. p
// attains the scene's support function max_q q.n within eps in its own normal direction. Over
// triangles that maximum is attained at vertices, so q ranges over the vertex positions. A ray
// of the bake starts at p + offset n into a direction d with d.n > 0, so every point x on it has
// (x - p).n >= offset: with eps < offset (the bake uses eps = offset / 2) no such ray can hit
// anything, and the shadowed transport of p is the closed-form unshadowed one.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace prt {

// flags[i] = 1 when vertex `first + i` is exact, for i in [0, count): when for every vertex q of
// `positions`, exact_height(q, p, n) <= eps, with p and n the position and normal of vertex
// `first + i`. positions and normals: 3 floats per vertex, the same size, a multiple of 3.
// For finite positions and non-zero finite normals, exactly the flags of the O(V^2) brute force
// over exact_height (the pruning is rounding-safe, see open_hemisphere.cpp); deterministic and
// independent of thread count. threads: 0 = all cores.
// Conservative where it cannot certify: a vertex whose normal is not finite or is zero gets 0; a
// non-finite position anywhere makes every flag 0; so does a NaN eps (eps < 0: none is exact,
// the vertex itself is at height 0).
// The vertices need not lie on a traced triangle: every position counts as scene geometry, or
// with `geometry` below the vertex count only the first `geometry` positions do (the tree is
// built over them alone; the rest are queries only). A texel bake passes the scene's own
// vertices there: its points lie on the scene's triangles, where the height above a plane is
// linear, so at most its triangle's corners' (to float rounding, far below eps): counting them
// as geometry would only cost a tree over millions of points, each one also a query.
// Cost: a BVH over all the positions (O(V log V), built on every call: call it once for the
// whole range rather than per chunk), then a branch-and-bound query per vertex of the range (a
// vertex is usually refuted at once; an exact one descends only near itself): ~1 s of one core
// at 1M vertices, half of it the BVH; ~65 bytes per vertex while it runs.
// Throws prt::Error (PRT_ERROR_INVALID_ARGUMENT) on mismatched sizes or a range past the end.
std::vector<uint8_t> open_hemisphere_vertices(const std::vector<float>& positions, const std::vector<float>& normals,
                                              size_t first, size_t count, double eps, unsigned threads,
                                              size_t geometry = SIZE_MAX);

// The height of q above the tangent plane of (p, n): (q - p).n in double, evaluated exactly as
// open_hemisphere_vertices does: ((q0-p0) n0 + (q1-p1) n1) + (q2-p2) n2, no fused multiply-add.
// For brute-force checks of its flags.
double exact_height(const float* q, const float* p, const float* n);

}  // namespace prt
