"""Transport per texel against per vertex (README, "Transport per texel"): a unit floor under a box,
shadowed, order 2, hemisphere sampler. The texel bake of an N x N atlas on a floor of 2
triangles against the per-vertex bake of an N x N grid floor whose vertices are the texel
centres (the same points, so the same rays per point): the time of each (the best of 3, in one
run), their ratio,
and how far apart they are in units of their summed standard errors (1 = they differ by their
sampling error only). Prints a Markdown table.

    python3 bench/texels.py   (make bench runs it; the library: prt/_loader.py finds build/)
"""
import os
import sys
import time

import numpy as np

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.join(REPO, "bindings", "python"))
import prt  # noqa: E402


def box(lo, hi):
    """A closed box, 12 triangles, outward normals per face (24 vertices)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    p, n, f = [], [], []
    for axis in range(3):
        for side in (0, 1):
            u, v = (axis + 1) % 3, (axis + 2) % 3
            c = np.where(side, hi, lo)
            corners = []
            for a, b in ((0, 0), (1, 0), (1, 1), (0, 1)):
                q = c.copy()
                q[u] = lo[u] if a == 0 else hi[u]
                q[v] = lo[v] if b == 0 else hi[v]
                corners.append(q)
            nrm = np.zeros(3)
            nrm[axis] = 1 if side else -1
            base = len(p)
            p += corners
            n += [nrm] * 4
            tri = [[0, 1, 2], [0, 2, 3]]
            if np.dot(np.cross(corners[1] - corners[0], corners[2] - corners[0]), nrm) < 0:
                tri = [[0, 2, 1], [0, 3, 2]]
            f += [[base + i for i in t] for t in tri]
    return np.array(p, np.float32), np.array(f, np.uint32), np.array(n, np.float32)


def grid(n):
    x = (np.arange(n) + 0.5) / n
    X, Y = np.meshgrid(x, x)
    p = np.stack([X.ravel(), Y.ravel(), np.zeros(n * n)], 1).astype(np.float32)
    i = np.arange(n * n).reshape(n, n)
    a, b, c, d = i[:-1, :-1].ravel(), i[:-1, 1:].ravel(), i[1:, 1:].ravel(), i[1:, :-1].ravel()
    f = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]).astype(np.uint32)
    return p, f


def scene(ctx, floor_p, floor_f, uv=None):
    s = prt.Scene(ctx)
    s.add_mesh(floor_p, floor_f, normals=np.tile(np.float32([0, 0, 1]), (len(floor_p), 1)), uv=uv)
    bp, bf, bn = box([0.3, 0.3, 0.05], [0.7, 0.7, 0.4])
    s.add_mesh(bp, bf, normals=bn)
    s.commit()
    return s


def best_of(runs, call):
    """The result and the least time of `runs` calls (the machine's other work only adds)."""
    best = None
    for _ in range(runs):
        t0 = time.perf_counter()
        out = call()
        dt = time.perf_counter() - t0
        best = dt if best is None else min(best, dt)
    return out, best


def main():
    ctx = prt.Context()
    opts = dict(order=2, type="shadowed", samples=256, sampler="hemisphere")
    gp, gf = grid(8)
    scene(ctx, gp, gf).bake(**opts)  # the context's engine is made on first use: not timed
    print("| atlas | texels baked | texel bake (s) | per-vertex grid bake (s) | time ratio texel/vertex | "
          "mean sq. difference / summed variance |")
    print("|---|---|---|---|---|---|")
    for n in (64, 128, 256):
        # The texel bake: a 2-triangle floor over [0.5/n, 1 - 0.5/n]^2, UV = position.
        e = 0.5 / n
        quad = np.array([[e, e, 0], [1 - e, e, 0], [1 - e, 1 - e, 0], [e, 1 - e, 0]], np.float32)
        st = scene(ctx, quad, np.array([[0, 1, 2], [0, 2, 3]], np.uint32), uv=quad[:, :2])
        t, t_texel = best_of(3, lambda: st.bake_texels(n, n, gutter=0, **opts))
        # The per-vertex bake of the grid at the texel centres.
        gp, gf = grid(n)
        sv = scene(ctx, gp, gf)
        v, t_vertex = best_of(3, lambda: sv.bake(**opts))
        texels, coverage = t
        a = texels[::-1].reshape(n * n, 9)  # row 0 is v = 1: flip to the grid's order (y up)
        b = v.data[: n * n, 0, :]
        se_a = t.std_error.reshape(n, n, 9)[::-1].reshape(n * n, 9)
        se_b = v.std_error[: n * n, 0, :]
        ratio = float(((a - b) ** 2).sum() / (se_a.astype(float) ** 2 + se_b.astype(float) ** 2).sum())
        print("| %d x %d | %d | %.3f | %.3f | %.2f | %.2f |" % (
            n, n, int((coverage == 1).sum()), t_texel, t_vertex, t_texel / t_vertex, ratio))


if __name__ == "__main__":
    main()
