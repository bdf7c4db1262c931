"""The enclosure of bench_enclosure against its infinite-bounce answer (issue 24 section 3).

Inside a sphere the form factor from a point to any patch of the sphere is the patch's area over
the sphere's (dF = dA / (4 pi R^2), independent of the point). So for the enclosure (a sphere of
radius 1 less a cap, the port, constant albedo rho) the gather of any transport T from a vertex
x is pi (1 - f(x)) T_bar, with f(x) the cosine-weighted fraction of x's hemisphere that leaves
through the port and T_bar the area mean of T over the surface; the infinite-bounce transport is

    T(x) = T_d(x) + rho (1 - f(x)) T_bar,   T_bar = mean(T_d) / (1 - rho mean(1 - f)),

with T_d the shadowed (direct) transport and f(x) = T_d,00(x) / (rho Y_00) in radiance units
(T_d,00 = rho / pi * integral over the port of Y_00 cos). No bounce is truncated, no bounce ray
is traced: the reference is the shadowed bake of the same mesh and this closed form.

What it leaves: the mesh is a polyhedron, not a sphere, so the identity holds to O(h^2). Part 1
measures that on a coarser sphere (30 rings) against prt's own fixed bake of 64 bounces at
16,384 samples; part 2 takes the reference at full size (68 rings, bench_enclosure's mesh) from
a shadowed bake of 65,536 samples and compares prt's auto-bounce bakes with it. The reference's
own sampling error (its estimate) is removed in quadrature: true^2 = measured^2 - reference^2
(the bakes' rays are independent of the reference's: other samplers' streams).

Usage: PYTHONPATH=bindings/python python3 bench/enclosure_reference.py [REFERENCE_SAMPLES]
"""
import math
import sys
import time

import numpy as np

import prt

Y00 = 0.5 / math.sqrt(math.pi)


def enclosure(rings):
    """bench_enclosure.cpp's mesh: a UV sphere, normals inward, less the triangles above z = 0.8."""
    lon = 2 * rings + 1
    i, j = np.meshgrid(np.arange(rings + 1), np.arange(lon), indexing="ij")
    th, ph = math.pi * i / rings, 2 * math.pi * j / lon
    p = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], -1).reshape(-1, 3)
    p = p.astype(np.float32)
    at = lambda a, b: a * lon + (b % lon)  # noqa: E731
    tris = []
    for a in range(rings):
        for b in range(lon):
            v0, v1, v2, v3 = at(a, b), at(a + 1, b), at(a + 1, b + 1), at(a, b + 1)
            for t in ((v0, v2, v1), (v0, v3, v2)):
                if (p[t[0], 2] + p[t[1], 2] + p[t[2], 2]) / np.float32(3) <= np.float32(0.8):
                    tris.append(t)
    return p, -p, np.array(tris, dtype=np.uint32)


def vertex_areas(p, tris):
    a = np.zeros(len(p))
    e1, e2 = p[tris[:, 1]] - p[tris[:, 0]], p[tris[:, 2]] - p[tris[:, 0]]
    ta = 0.5 * np.linalg.norm(np.cross(e1.astype(np.float64), e2.astype(np.float64)), axis=1)
    for k in range(3):
        np.add.at(a, tris[:, k], ta / 3)
    return a


def scene_of(ctx, rings):
    p, n, tris = enclosure(rings)
    s = prt.Scene(ctx)
    s.add_mesh(p, tris, normals=n)
    s.commit()
    return s, vertex_areas(p, tris)


def infinite_bounce(td, areas, rho):
    """The closed form above from the shadowed transport td (V, 1, K), radiance units."""
    used = areas > 0  # a vertex of the removed cap belongs to no triangle
    w = np.where(used, areas, 0.0)
    f = td[:, 0, 0].astype(np.float64) / (rho * Y00)
    mean = lambda x: np.tensordot(w, x, axes=(0, 0)) / w.sum()  # noqa: E731
    tbar = mean(td.astype(np.float64)) / (1 - rho * mean(1 - f))
    ref = td.astype(np.float64) + rho * (1 - f)[:, None, None] * tbar[None]
    return ref, used, tbar


def reference_error(t, ref, used, tbar):
    """The reference's relative RMS standard error, from the shadowed bake's standard errors:
    d ref_k = d T_d,k - d T_d,00 tbar_k / Y_00 (through f; the means' own noise is averaged
    away), the coefficients' covariances left out."""
    se = t.std_error.astype(np.float64)[used]
    var = se ** 2 + (se[:, :, :1] * tbar[None] / Y00) ** 2
    var[:, :, 0] = (se[:, :, 0] * (1 - tbar[None, :, 0] / Y00)) ** 2
    return math.sqrt(float(var.sum()) / float((ref[used] ** 2).sum()))


def rel_rms(a, b, used):
    d = (a - b)[used]
    return math.sqrt(float((d * d).sum()) / float((b[used] ** 2).sum()))


def main():
    ref_samples = int(sys.argv[1]) if len(sys.argv) > 1 else 65536
    ctx = prt.Context()
    rho = 0.9
    print("# enclosure_reference: prt %s, the enclosure of bench_enclosure against its infinite-bounce answer "
          "(the sphere's form-factor identity; bench/enclosure_reference.py), albedo %.1f, order 2, seed 1\n"
          % (prt.version(), rho))

    # Part 1: the identity on the polyhedron, against prt's own many-bounce bake.
    s, areas = scene_of(ctx, 30)
    n = 16384
    t0 = time.perf_counter()
    td = s.bake(order=2, type="shadowed", samples=n, seed=1, albedo=rho)
    ir = s.bake(order=2, type="interreflected", samples=n, seed=1, albedo=rho, bounces=64)
    ref, used, _ = infinite_bounce(td.data, areas, rho)
    tail = ir.stats.get("bounce_tail", -1) if isinstance(ir.stats, dict) else getattr(ir.stats, "bounce_tail", -1)
    print("identity check, 30 rings (%d vertices): prt's fixed bake (%d samples, 64 bounces, estimated error "
          "%.2e, tail %.1e) against the closed form from the shadowed bake of the same seed: %.2e relative RMS "
          "(%.0f s)\n" % (len(areas), n, stat(ir, "estimated_error"), tail, rel_rms(ir.data, ref, used),
                          time.perf_counter() - t0))

    # Part 2: full size.
    s, areas = scene_of(ctx, 68)
    t0 = time.perf_counter()
    td = s.bake(order=2, type="shadowed", samples=ref_samples, seed=7, albedo=rho)
    ref, used, tbar = infinite_bounce(td.data, areas, rho)
    ref_err = reference_error(td, ref, used, tbar)
    print("reference, 68 rings (%d vertices): shadowed %d samples (its estimated error %.2e), the reference's "
          "estimated error %.2e relative to its own sum (%.0f s)\n"
          % (len(areas), ref_samples, stat(td, "estimated_error"), ref_err, time.perf_counter() - t0))
    print("| bake | rays | bounces | estimated error (sampling + tail) | measured against the reference | "
          "true (reference removed) | time (s) |")
    print("|---|---|---|---|---|---|---|")
    for target in (1e-2, 3e-3):
        t0 = time.perf_counter()
        t = s.bake(order=2, type="interreflected", bounces="auto", target_error=target, seed=1, albedo=rho)
        sec = time.perf_counter() - t0
        m = rel_rms(t.data, ref, used)
        true = math.sqrt(max(0.0, m * m - ref_err * ref_err))
        est = stat(t, "estimated_error") + max(0.0, stat(t, "bounce_tail"))
        print("| --bounces auto --target-error %g | %.1f M | %d | %.2e | %.2e | %.2e | %.1f |"
              % (target, stat(t, "rays") / 1e6, stat(t, "bounces"), est, m, true, sec))
        sys.stdout.flush()


def stat(t, name):
    st = t.stats
    return st[name] if isinstance(st, dict) else getattr(st, name)


if __name__ == "__main__":
    main()
