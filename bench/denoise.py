"""Filtered transport (issue 25; docs/accuracy.md section 7): the true error of raw and
denoise="auto" per-vertex bakes against a high-sample reference, at equal rays and at equal
(target) error, and Intel Open Image Denoise as an optional comparator on the floor grid of the
floor-and-box scene (skipped, with the reason, when pyoidn cannot be imported).

    PYTHONPATH=bindings/python python3 bench/denoise.py > bench/results/denoise.md   (make bench)

Scenes: bunny_5k (tests/data/meshes) and the floor with a box of tests/test_denoise.cpp (a
48 x 48-cell floor, a box on it). References: 2^14 samples per vertex, seed 99; their own
estimated variance is taken out of each squared error.
"""
import os
import sys
import time

import numpy as np

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.join(REPO, "bindings", "python"))
import prt  # noqa: E402

BUNNY = os.path.join(REPO, "tests", "data", "meshes", "bunny_5k.obj")
REF_SAMPLES = 1 << 14


def grid(o, u, v, n, cells):
    s, t = np.meshgrid(np.arange(cells + 1) / cells, np.arange(cells + 1) / cells)
    p = o + s.reshape(-1, 1) * u + t.reshape(-1, 1) * v
    at = lambda i, j: j * (cells + 1) + i  # noqa: E731
    tris = []
    for j in range(cells):
        for i in range(cells):
            tris += [(at(i, j), at(i + 1, j), at(i + 1, j + 1)), (at(i, j), at(i + 1, j + 1), at(i, j + 1))]
    return p, np.tile(n, (len(p), 1)), np.array(tris)


def floor_and_box(ctx):
    s = prt.Scene(ctx)
    p, n, t = grid(np.array([-1.0, -1, 0]), np.array([2.0, 0, 0]), np.array([0, 2.0, 0]), np.array([0, 0, 1.0]), 48)
    s.add_mesh(p.astype(np.float32), t.astype(np.uint32), normals=n.astype(np.float32))
    h, z = 0.25, 0.5
    for o, u, v, nn in (((h, -h, 0), (0, 2 * h, 0), (0, 0, z), (1, 0, 0)), ((-h, h, 0), (0, -2 * h, 0), (0, 0, z), (-1, 0, 0)),
                        ((h, h, 0), (-2 * h, 0, 0), (0, 0, z), (0, 1, 0)), ((-h, -h, 0), (2 * h, 0, 0), (0, 0, z), (0, -1, 0)),
                        ((-h, -h, z), (2 * h, 0, 0), (0, 2 * h, 0), (0, 0, 1))):
        p, n, t = grid(*(np.array(x, float) for x in (o, u, v, nn)), 12)
        s.add_mesh(p.astype(np.float32), t.astype(np.uint32), normals=n.astype(np.float32))
    s.commit()
    return s


def bunny(ctx):
    s = prt.Scene(ctx)
    s.load_mesh(BUNNY)
    s.commit()
    return s


def bake(scene, **kw):
    t0 = time.perf_counter()
    t = scene.bake(type="shadowed", order=2, units="geometric", **kw)
    return np.array(t.data, np.float64), t.stats, time.perf_counter() - t0


def true_error(data, ref, ref_var, rows=slice(None)):
    d = data[rows] - ref[rows]
    return np.sqrt(max(0.0, float((d * d).sum() - ref_var[rows].sum())) / float((ref[rows] ** 2).sum()))


def rays_for(fixed, error):
    """The rays a fixed-N raw bake needs for `error`: a power law between the two fixed-N rows
    (rays, true error) that bracket it; None outside them."""
    for (r0, e0), (r1, e1) in zip(fixed, fixed[1:]):
        if e1 <= error <= e0:
            return r0 * (r1 / r0) ** (np.log(e0 / error) / np.log(e0 / e1))
    return None


def oidn_floor(raw, floor_cells=48):
    """OIDN (RTLightmap, HDR) on the floor's (cells+1)^2 grid, the 9 coefficients as 3 RGB
    images, each offset to be non-negative (OIDN takes HDR colours >= 0) and back."""
    import pyoidn
    side = floor_cells + 1
    out = raw.copy()
    img = raw[: side * side, 0, :].reshape(side, side, 9)
    for c in range(3):
        part = img[:, :, 3 * c: 3 * c + 3].astype(np.float32)
        lo = part.min(axis=(0, 1), keepdims=True)
        den = pyoidn.denoise(np.ascontiguousarray(part - lo), filter_type="RTLightmap") + lo
        out[: side * side, 0, 3 * c: 3 * c + 3] = den.reshape(-1, 3)
    return out


def main():
    ctx = prt.Context()
    print("# Filtered transport (denoise=\"auto\"), per vertex\n")
    print("One run, 2 shared cores, `PYTHONPATH=bindings/python python3 bench/denoise.py`. True error: relative RMS "
          "against a 2^14-sample reference (seed 99), its own estimated variance taken out. est: the bake's own "
          "estimate (`estimated_error`; for the filtered bake the cross-validated one). Order 2, geometric units, "
          "default sampler (cosine).\n")
    try:
        import pyoidn  # noqa: F401
        oidn = None
    except Exception as e:  # noqa: BLE001
        oidn = "pyoidn not importable (%s: %s)" % (type(e).__name__, e)
    for name, make, floor in (("bunny_5k", bunny, False), ("floor and box", floor_and_box, True)):
        scene = make(ctx)
        ref, rst, rsec = bake(scene, samples=REF_SAMPLES, seed=99)
        t = scene.bake(type="shadowed", order=2, units="geometric", samples=REF_SAMPLES, seed=99)
        ref_var = np.array(t.std_error, np.float64) ** 2
        print("## %s (%d vertices; reference %.1f s)\n" % (name, scene.vertex_count, rsec))
        print("### Equal rays\n")
        head = "| samples | rays | raw true | raw est | filtered true | filtered est | est/true | filtered/raw true |"
        if floor:
            head += " OIDN floor true | raw floor true | filtered floor true |"
        print(head)
        print("|" + "---|" * (head.count("|") - 1))
        fixed = []  # (rays, raw true error) of the fixed-N raw bakes
        for n in (64, 256, 1024, 4096):
            raw, st, _ = bake(scene, samples=n, seed=7)
            fil, sf, _ = bake(scene, samples=n, seed=7, denoise="auto")
            er, ef = true_error(raw, ref, ref_var), true_error(fil, ref, ref_var)
            fixed.append((st["rays"], er))
            line = "| %d | %d | %.3e | %.3e | %.3e | %.3e | %.2f | %.2f |" % (
                n, st["rays"], er, st["estimated_error"], ef, sf["estimated_error"], sf["estimated_error"] / ef, ef / er)
            if floor:
                rows = slice(0, 49 * 49)
                if oidn is None:
                    eo = true_error(oidn_floor(raw), ref, ref_var, rows)
                    line += " %.3e | %.3e | %.3e |" % (eo, true_error(raw, ref, ref_var, rows),
                                                      true_error(fil, ref, ref_var, rows))
                else:
                    line += " skipped | %.3e | %.3e |" % (true_error(raw, ref, ref_var, rows), true_error(fil, ref, ref_var, rows))
            print(line)
        print("\n### Equal error (`target_error`)\n")
        print("| target | raw rays | raw true | filtered rays | filtered true | filtered est | raw est of the filtered bake "
              "| rays saved at the target | raw fixed-N rays at the filtered true error | rays saved at equal true error |")
        print("|---|---|---|---|---|---|---|---|---|---|")
        for e in (2e-2, 1e-2, 5e-3):
            raw, st, _ = bake(scene, target_error=e, seed=7)
            fil, sf, _ = bake(scene, target_error=e, seed=7, denoise="auto")
            ef = true_error(fil, ref, ref_var)
            need = rays_for(fixed, ef)
            print("| %.0e | %d | %.3e | %d | %.3e | %.3e | %.3e | %.2fx | %s | %s |" % (
                e, st["rays"], true_error(raw, ref, ref_var), sf["rays"], ef, sf["estimated_error"],
                sf["estimated_error_raw"], st["rays"] / sf["rays"], "%d" % need if need else "-",
                "%.2fx" % (need / sf["rays"]) if need else "-"))
        print()
    print("OIDN: %s." % (oidn or "pyoidn %s, RTLightmap filter on the floor's 49 x 49 vertex grid (the only part of "
                                  "either scene that is an image), the 9 SH coefficients as 3 offset HDR images; "
                                  "bunny_5k has no image to give it" % _version("pyoidn")))


def _version(name):
    from importlib import metadata
    try:
        return metadata.version(name)
    except Exception:  # noqa: BLE001
        return "(version unknown)"


if __name__ == "__main__":
    main()
