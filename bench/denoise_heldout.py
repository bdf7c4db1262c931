"""Held-out honesty of the filtered transport (denoise="auto"; issue 25, docs/accuracy.md section 7):
against 2^18-sample references of four scenes (bunny_5k on a floor, Mary, the tessellated Cornell
box, the texel demo scene's 128 x 128 atlas), whether the filtered bake's true error is within
1.5x of its own estimate and within 1.25 E under target_error=E (E = 1e-2, 3e-3); the rays (and
seconds) it saves at equal true error against the homework's method (sampler="stratified",
estimator="plain") and against prt's raw fixed-N bake; and, on the floors of the bunny and the
Cornell box, the per-vertex error maps at the contact shadows.

    PYTHONPATH=bindings/python python3 bench/denoise_heldout.py > bench/results/denoise_heldout.md   (make bench)

The references (samples=2^18, seed=99, raw) are cached in bench/.cache/ as .npz, keyed by the
scene, the samples, the seed and a hash of the library file, the scene's files and its geometry;
delete the folder to bake them again. Helpers (grid, true_error, rays_for, write_png) are
bench/denoise.py's.
"""
import hashlib
import os
import platform
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from denoise import ATLAS, BUNNY, REPO, TEXELS, grid, prt, rays_for, true_error, write_png  # noqa: E402

MARY = os.path.join(REPO, "tests", "data", "games202", "mary.obj")
CORNELL = os.path.join(REPO, "tests", "data", "meshes", "cornell_box_tess.obj")
CACHE = os.path.join(REPO, "bench", ".cache")
RESULTS = os.path.join(REPO, "bench", "results")
REF_SAMPLES = 1 << 18
REF_SEED = 99
SEED = 7
TARGETS = (1e-2, 3e-3)
FIXED_N = (64, 256, 1024, 4096)  # extended by 4x either way until the rows bracket the filtered errors
FLOOR_CELLS = 48
CONTACT_CELLS = 3  # "near the contact": floor vertices outside the footprint within this many cells of it
BAKE = dict(type="shadowed", order=2, units="geometric")


# --- scenes ------------------------------------------------------------------------------------

class Floor:
    """A scene's floor as a regular grid of rows (image shape (nj, ni)), its occluders' footprint
    (2-D triangles in the floor's plane, x and z), and its cell size."""

    def __init__(self, rows, shape, xz, footprint, cell):
        self.rows, self.shape, self.xz, self.footprint, self.cell = rows, shape, xz, footprint, cell
        inside, dist = _footprint_distance(xz, footprint)
        self.under = inside
        self.contact = ~inside & (dist <= CONTACT_CELLS * cell)
        self.rest = ~inside & ~self.contact


def _footprint_distance(p, tris):
    """Per point of p (N, 2): inside any triangle of tris (T, 3, 2), and the distance to the
    nearest triangle (0 inside)."""
    inside = np.zeros(len(p), bool)
    dist = np.full(len(p), np.inf)
    for lo in range(0, len(tris), 256):
        t = tris[lo:lo + 256]
        a, b, c = (t[None, :, k, :] for k in range(3))
        q = p[:, None, :]
        cross = lambda u, v: u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]  # noqa: E731
        s0, s1, s2 = cross(b - a, q - a), cross(c - b, q - b), cross(a - c, q - c)
        inside |= (((s0 >= 0) & (s1 >= 0) & (s2 >= 0)) | ((s0 <= 0) & (s1 <= 0) & (s2 <= 0))).any(axis=1)
        for u, v in ((a, b), (b, c), (c, a)):
            e = v - u
            f = np.clip(((q - u) * e).sum(-1) / np.maximum((e * e).sum(-1), 1e-30), 0, 1)
            d = np.sqrt((((u + f[..., None] * e) - q) ** 2).sum(-1))
            dist = np.minimum(dist, d.min(axis=1))
    dist[inside] = 0.0
    return inside, dist


def bunny_on_floor(ctx):
    """bunny_5k (rows 0 ..) on a 48 x 48-cell floor (the last rows) at the bunny's lowest point,
    normal +y, a square of twice the bunny's larger horizontal extent about its centre."""
    s = prt.Scene(ctx)
    s.load_mesh(BUNNY)
    d = s.data
    bp, btri = np.array(d.positions, np.float64), np.array(d.corners)
    lo, hi = bp.min(axis=0), bp.max(axis=0)
    side = 2.0 * max(hi[0] - lo[0], hi[2] - lo[2])
    cx, cz = 0.5 * (lo[0] + hi[0]), 0.5 * (lo[2] + hi[2])
    # u along z, v along x: u x v = +y, the floor's normal
    p, n, t = grid(np.array([cx - side / 2, lo[1], cz - side / 2]), np.array([0, 0, side]), np.array([side, 0, 0]),
                   np.array([0, 1.0, 0]), FLOOR_CELLS)
    first = s.add_mesh(p.astype(np.float32), t.astype(np.uint32), normals=n.astype(np.float32))
    s.commit()
    side_n = FLOOR_CELLS + 1
    rows = np.arange(first, first + side_n * side_n)
    # the footprint: the bunny's triangles lying within 0.05 of the floor (its flat base; the
    # bunny is 1.98 tall), projected on the floor
    low = bp[:, 1][btri].max(axis=1) < lo[1] + 0.05
    fp = bp[btri[low]][:, :, [0, 2]]
    xz = np.asarray(s.data.positions, np.float64)[rows][:, [0, 2]]
    return s, Floor(rows, (side_n, side_n), xz, fp, side / FLOOR_CELLS), (
        "bunny_5k (%d vertices) on a %d x %d-cell floor of side %.2f at y = %.4f (the bunny's lowest point), "
        "normal +y; %d floor vertices" % (first, FLOOR_CELLS, FLOOR_CELLS, side, lo[1], len(rows)))


def cornell(ctx):
    """The tessellated Cornell box. Its floor is the file's first 36 x 36 vertices (normal +y,
    y = 0; a regular grid of the floor quad, rows along x, then z); the blocks' bottoms (normal
    -y, y = 0, in the file's floor group) are the footprint."""
    s = prt.Scene(ctx)
    s.load_mesh(CORNELL)
    s.commit()
    d = s.data
    p, nrm, tri = np.asarray(d.positions, np.float64), np.asarray(d.normals), np.asarray(d.triangles)
    up = (np.abs(p[:, 1]) < 1e-3) & (nrm[:, 1] > 0.99)
    down = (np.abs(p[:, 1]) < 1e-3) & (nrm[:, 1] < -0.99)
    rows = np.nonzero(up)[0]
    side_n = int(round(np.sqrt(len(rows))))
    assert side_n * side_n == len(rows) and rows[0] == 0 and rows[-1] == len(rows) - 1, "the floor is not a grid"
    g = p[rows].reshape(side_n, side_n, 3)
    assert np.allclose(g[:, :, 2], g[:, :1, 2]) and np.all(np.diff(g[:, 0, 2]) > 0), "the floor is not a grid"
    fp = p[tri[down[tri].all(axis=1)]][:, :, [0, 2]]
    cell = float(np.mean(np.abs(np.diff(g[:, :, 0], axis=1))))
    return s, Floor(rows, (side_n, side_n), p[rows][:, [0, 2]], fp, cell), (
        "%s (%d vertices); floor: its %d x %d vertices of normal +y at y = 0 (cell %.1f), the blocks' "
        "bottoms (%d triangles of normal -y) their footprint" % (
            os.path.relpath(CORNELL, REPO), s.vertex_count, side_n, side_n, cell, len(fp)))


def mary(ctx):
    s = prt.Scene(ctx)
    s.load_mesh(MARY)
    s.commit()
    return s, None, "%s (%d vertices; no floor)" % (os.path.relpath(MARY, REPO), s.vertex_count)


def texels(ctx):
    s = prt.Scene(ctx)
    s.load_mesh(TEXELS)
    s.commit()
    return s, None, "%s at a %d x %d atlas (%d vertices)" % (os.path.relpath(TEXELS, REPO), ATLAS, ATLAS,
                                                             s.vertex_count)


SCENES = (("bunny on a floor", bunny_on_floor, (BUNNY,), False),
          ("Mary", mary, (MARY,), False),
          ("the Cornell box", cornell, (CORNELL,), False),
          ("the texel demo scene", texels, (TEXELS, TEXELS[:-4] + ".mtl"), True))


# --- bakes -------------------------------------------------------------------------------------

class Baked:
    """One bake: rows (N, K) float64 (texel bakes: the baked texels only, coverage == 1), its
    per-value std_error, stats and seconds."""

    def __init__(self, data, se, stats, seconds):
        self.data, self.se, self.stats, self.seconds = data, se, stats, seconds


def run_bake(scene, is_texels, **kw):
    t0 = time.perf_counter()
    t = scene.bake_texels(ATLAS, ATLAS, **BAKE, **kw) if is_texels else scene.bake(**BAKE, **kw)
    sec = time.perf_counter() - t0
    data = np.asarray(t.data, np.float64)
    se = np.asarray(t.std_error, np.float64)
    n = data.shape[0]
    data, se = data.reshape(n, -1), se.reshape(n, -1)
    cov = np.asarray(t.coverage).reshape(-1) == 1.0 if is_texels else None
    return Baked(data, se, dict(t.stats), sec), cov


def _sha(paths, scene):
    h = hashlib.sha256()
    for p in paths:
        with open(p, "rb") as f:
            h.update(f.read())
    d = scene.data
    for a in (d.positions, d.normals, d.corners):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:16]


def reference(name, scene, files, is_texels):
    """The 2^18-sample raw bake (seed 99), cached; returns (Baked, coverage mask or None, cached)."""
    key = _sha((prt.library_path,) + tuple(files), scene)
    slug = "".join(c if c.isalnum() else "_" for c in name)
    path = os.path.join(CACHE, "%s_s%d_seed%d_%s%s.npz" % (slug, REF_SAMPLES, REF_SEED, key, "_t%d" % ATLAS if is_texels else ""))
    if os.path.exists(path):
        z = np.load(path)
        return (Baked(z["data"], z["se"], {"estimated_error": float(z["est"]), "rays": int(z["rays"])}, float(z["seconds"])),
                z["coverage"] if is_texels else None, True)
    b, cov = run_bake(scene, is_texels, samples=REF_SAMPLES, seed=REF_SEED)
    os.makedirs(CACHE, exist_ok=True)
    tmp = path + ".tmp.npz"
    np.savez_compressed(tmp, data=b.data, se=b.se, est=b.stats["estimated_error"], rays=b.stats["rays"],
                        seconds=b.seconds, coverage=cov if cov is not None else np.zeros(0, bool))
    os.replace(tmp, path)
    return b, cov, False


def fixed_ladder(scene, is_texels, cov, err, lo_err, hi_err, **kw):
    """Fixed-N bakes at FIXED_N, extended by 4x up (to 65536) while the smallest row's error is
    above lo_err and down (to 4) while the largest's is below hi_err. Rows (N, rays, true, est,
    seconds), by N."""
    rows = {}

    def one(n):
        b, c = run_bake(scene, is_texels, samples=n, seed=SEED, **kw)
        if cov is not None:
            assert np.array_equal(c, cov)
            b.data, b.se = b.data[cov], b.se[cov]
        rows[n] = (n, b.stats["rays"], err(b), b.stats["estimated_error"], b.seconds)

    for n in FIXED_N:
        one(n)
    n = max(rows)
    while rows[n][2] > lo_err and n < 65536:
        n *= 4
        one(n)
    n = min(rows)
    while rows[n][2] < hi_err and n > 4:
        n //= 4
        one(n)
    return [rows[k] for k in sorted(rows)]


# --- the report --------------------------------------------------------------------------------

def fmt_ratio(x):
    return "%.2fx" % x if x else "-"


def pf(ok):
    return "PASS" if ok else "**FAIL**"


def scene_section(ctx, name, make, files, is_texels, summary):
    t_setup = time.perf_counter()
    scene, floor, what = make(ctx)
    ref, cov, cached = reference(name, scene, files, is_texels)
    if cov is not None:
        ref.data, ref.se = ref.data[cov], ref.se[cov]
    ref_var = ref.se ** 2

    def err(b, rows=slice(None)):
        return true_error(b.data, ref.data, ref_var, rows)

    print("## %s\n" % (name[0].upper() + name[1:]))
    print(what + ".\n")
    print("Reference: %d samples per %s, seed %d, raw: %d rays, %.1f s%s; its own relative standard error "
          "(estimated_error) %.2e%s.\n" % (
              REF_SAMPLES, "texel" if is_texels else "vertex", REF_SEED, ref.stats["rays"], ref.seconds,
              " (cached: the time is the bake's when it was made)" if cached else "", ref.stats["estimated_error"],
              "; the errors below are over its %d baked texels (coverage 1)" % int(cov.sum()) if is_texels else ""))

    def target(e, **kw):
        b, c = run_bake(scene, is_texels, target_error=e, seed=SEED, **kw)
        if cov is not None:
            assert np.array_equal(c, cov)
            b.data, b.se = b.data[cov], b.se[cov]
        return b

    # honesty at target_error E
    print("### Honesty under `target_error` (seed %d)\n" % SEED)
    print("| E | bake | rays | seconds | passes | true | est | est/true | true/E | true within 1.5x of est "
          "| true <= 1.25 E |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    targets = {}
    for e in TARGETS:
        for label, kw in (("raw", {}), ("filtered", {"denoise": "auto"})):
            b = target(e, **kw)
            tr, est = err(b), b.stats["estimated_error"]
            targets[(e, label)] = (b, tr)
            within = 1 / 1.5 <= est / tr <= 1.5
            ok = tr <= 1.25 * e
            summary.append((name, e, label, b.stats["rays"], tr, est, within, ok))
            print("| %.0e | %s | %d | %.2f | %d | %.3e | %.3e | %.2f | %.2f | %s | %s |" % (
                e, label, b.stats["rays"], b.seconds, b.stats["passes"], tr, est, est / tr, tr / e, pf(within), pf(ok)))
        fb = targets[(e, "filtered")][0]
        print("|  | (filtered: its raw estimate `estimated_error_raw` %.3e) | | | | | | | | | |"
              % fb.stats["estimated_error_raw"])
    print()

    # fixed-N ladders
    fil_errs = [targets[(e, "filtered")][1] for e in TARGETS]
    lo_err, hi_err = min(fil_errs), max(fil_errs)
    hw = fixed_ladder(scene, is_texels, cov, err, lo_err, hi_err, sampler="stratified", estimator="plain")
    raw = fixed_ladder(scene, is_texels, cov, err, lo_err, hi_err)
    print("### Fixed N (seed %d): the homework's method (`sampler=\"stratified\", estimator=\"plain\"`) and prt's raw "
          "bake (default sampler)\n" % SEED)
    print("rays: `stats[\"rays\"]`, the rays traced; the homework's method's are about half its samples.\n")
    print("| samples | homework rays | homework true | homework est | homework s | prt raw rays | prt raw true "
          "| prt raw est | prt raw s |")
    print("|---|---|---|---|---|---|---|---|---|")
    by_n = {r[0]: r for r in raw}
    for h in hw:
        r = by_n.get(h[0])
        print("| %d | %d | %.3e | %.3e | %.2f | %s |" % (
            h[0], h[1], h[2], h[3], h[4], "%d | %.3e | %.3e | %.2f" % r[1:] if r else "- | - | - | -"))
    for r in raw:
        if r[0] not in {h[0] for h in hw}:
            print("| %d | - | - | - | - | %d | %.3e | %.3e | %.2f |" % r)
    print()

    print("### Rays and seconds saved at equal true error (power law between the bracketing fixed-N rows)\n")
    print("| E | filtered rays | filtered s | filtered true | homework rays there | rays saved vs homework "
          "| homework s there | time saved vs homework | prt raw rays there | rays saved vs raw | prt raw s there "
          "| time saved vs raw |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for e in TARGETS:
        b, tr = targets[(e, "filtered")]
        row = [b.stats["rays"], b.seconds, tr]
        for ladder in (hw, raw):
            need = rays_for([(r[1], r[2]) for r in ladder], tr)
            sec = rays_for([(r[4], r[2]) for r in ladder], tr)
            row += [need, need / b.stats["rays"] if need else None, sec, sec / b.seconds if sec else None]
            if ladder is hw:
                summary.append((name, e, "saved", need / b.stats["rays"] if need else None,
                                sec / b.seconds if sec else None))
        print("| %.0e | %d | %.2f | %.3e | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            e, row[0], row[1], row[2],
            "%d" % row[3] if row[3] else "- (outside the rows)", fmt_ratio(row[4]),
            "%.2f" % row[5] if row[5] else "-", fmt_ratio(row[6]),
            "%d" % row[7] if row[7] else "- (outside the rows)", fmt_ratio(row[8]),
            "%.2f" % row[9] if row[9] else "-", fmt_ratio(row[10])))
    rt, ft = targets[(TARGETS[-1], "raw")][0], targets[(TARGETS[-1], "filtered")][0]
    print("\nAt the %.0e target the raw bake took %d rays (%.2f s), the filtered %d (%.2f s): raw / filtered "
          "rays %.2fx, seconds %.2fx (above 1: the filtered bake was cheaper).\n" % (TARGETS[-1], rt.stats["rays"], rt.seconds, ft.stats["rays"], ft.seconds,
                                   rt.stats["rays"] / ft.stats["rays"], rt.seconds / ft.seconds))

    if floor is not None:
        contact_section(name, floor, ref, targets)
    print("(scene total %.0f s)\n" % (time.perf_counter() - t_setup))


def contact_section(name, floor, ref, targets):
    rows = floor.rows
    R, RV = ref.data[rows], ref.se[rows] ** 2
    slug = "bunny" if "bunny" in name else "cornell"
    raw, fil = targets[(TARGETS[-1], "raw")][0], targets[(TARGETS[-1], "filtered")][0]
    # a float-rounding floor for the z scores: where a bake's error and its std_error are both at
    # float32 rounding (~1e-8: the floor under the Cornell box's blocks, all rays occluded), their
    # ratio means nothing
    eps = 1e-6 * float(np.abs(R[:, 0]).max())
    print("### The floor at the contact (the %.0e targets)\n" % TARGETS[-1])
    print("Regions of the floor's %d vertices: under the occluder's footprint, the contact (outside it, within %d "
          "cells = %.3g of it), the rest. true: the RMS of (bake - reference), absolute, the reference's own "
          "variance taken out; own se: the RMS of the bake's per-value `std_error` (in brackets its plain mean); "
          "se/true < 1: the error map under-reads there; |z| > 3: the share of values whose error exceeds 3 x "
          "sqrt(se^2 + ref se^2 + (%.1e)^2) (the reference's own std_error, and a float-rounding floor of 1e-6 x "
          "the floor's largest T0); for a calibrated raw bake about 5.8%% (its per-value se comes from 4 "
          "replicates: Student's t with 3 degrees of freedom), 0.3%% for a Gaussian; se 0, off: values whose "
          "std_error is exactly 0 while their error is over 3 x sqrt(ref se^2 + floor^2) (the map says exact, "
          "the reference says not), and the largest such error. The global true errors of the two bakes are "
          "in the honesty table above (they are not equal: each stopped at its own estimate).\n"
          % (len(rows), CONTACT_CELLS, CONTACT_CELLS * floor.cell, eps))
    regions = (("under the footprint", floor.under), ("contact", floor.contact), ("rest of the floor", floor.rest),
               ("whole floor", np.ones(len(rows), bool)))
    for what, cols in (("all 9 coefficients", slice(None)), ("T0 alone (the pictures)", slice(0, 1))):
        print("**%s**\n" % (what[0].upper() + what[1:]))
        print("| region | vertices | RMS ref | ref se | raw true | raw own se (mean) | raw se/true | raw abs z > 3 "
              "| raw se 0, off (max error) | filtered true | filtered own se (mean) | filtered se/true "
              "| filtered abs z > 3 | filtered se 0, off (max error) |")
        print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for label, m in regions:
            if not m.any():
                print("| %s | 0 |" % label + " |" * 12)
                continue
            rv = RV[m][:, cols]
            cells = ["%s | %d | %.3e | %.2e" % (label, m.sum(), np.sqrt((R[m][:, cols] ** 2).mean()), np.sqrt(rv.mean()))]
            for b in (raw, fil):
                d = b.data[rows][m][:, cols] - R[m][:, cols]
                se = b.se[rows][m][:, cols]
                tr = np.sqrt(max(0.0, float((d * d).mean() - rv.mean())))
                rse = np.sqrt((se ** 2).mean())
                z = np.abs(d) / np.sqrt(se ** 2 + rv + eps ** 2)
                off = (se == 0) & (np.abs(d) > 3 * np.sqrt(rv + eps ** 2))
                cells.append("%.3e | %.3e (%.3e) | %s | %.1f%% | %d (%s)" % (
                    tr, rse, se.mean(), "%.2f" % (rse / tr) if tr > 0 else "-", 100.0 * float((z > 3).mean()),
                    off.sum(), "%.1e" % np.abs(d[off]).max() if off.any() else "-"))
            print("| " + " | ".join(cells) + " |")
        print()
    # the picture: reference T0, raw and filtered signed T0 error, and each over its own std_error
    nj, ni = floor.shape
    img = lambda a: a.reshape(nj, ni)  # noqa: E731
    r0 = img(R[:, 0])
    e_raw, e_fil = img(raw.data[rows, 0] - R[:, 0]), img(fil.data[rows, 0] - R[:, 0])
    z_raw, z_fil = (img((b.data[rows, 0] - R[:, 0]) / np.sqrt(b.se[rows, 0] ** 2 + RV[:, 0] + eps ** 2))
                    for b in (raw, fil))
    scale = 3.0 * float(np.sqrt((e_raw ** 2).mean()))
    tone = float(np.percentile(r0, 99)) or 1.0
    panels = [np.clip(r0 / tone, 0, 1) ** (1 / 2.2), 0.5 + 0.5 * e_raw / scale, 0.5 + 0.5 * e_fil / scale,
              0.5 + 0.5 * z_raw / 4.0, 0.5 + 0.5 * z_fil / 4.0]
    k = max(1, 240 // max(nj, ni))
    out = []
    for p in panels:
        p = np.repeat(np.repeat(np.clip(p, 0, 1), k, axis=0), k, axis=1)
        out += [p, np.ones((p.shape[0], 6))]
    fname = "denoise_heldout_%s.png" % slug
    write_png(os.path.join(RESULTS, fname), np.concatenate(out[:-1], axis=1))
    print("![%s: the floor's T0, the reference; the raw and the filtered %.0e bakes' signed error; the same errors "
          "over their own std_error](%s)\n" % (name, TARGETS[-1], fname))
    print("Panels, left to right (the floor's vertex grid, %s): reference T0 (gamma 1/2.2, white = its 99th "
          "percentile %.3g); the raw bake's T0 error; the filtered bake's (both mid grey = 0, black/white = "
          "-/+%.2e, 3x the raw floor RMS); the raw error over sqrt(se^2 + ref se^2 + floor^2); the filtered one's "
          "(both black/white = -/+4). T0 over the floor: raw RMS error %.2e, filtered %.2e.\n" % (
              "rows along x, columns along z" if slug == "bunny" else "rows along z, columns along -x",
              tone, scale, float(np.sqrt((e_raw ** 2).mean())), float(np.sqrt((e_fil ** 2).mean()))))


def main():
    t_all = time.perf_counter()
    ctx = prt.Context()
    commit = subprocess.run(["git", "-C", REPO, "describe", "--always", "--dirty"], capture_output=True, text=True).stdout.strip()
    load0 = os.getloadavg()
    print("# Filtered transport (denoise=\"auto\"), held out: honesty and rays saved\n")
    print("One run of `bench/denoise_heldout.py` (commit %s, prt %s, %s, %d cores shared; load average at the start "
          "%.2f %.2f %.2f). Order 2, `type=\"shadowed\"`, `units=\"geometric\"`. True error: relative RMS against a "
          "2^%d-sample raw reference (seed %d), its own estimated variance (std_error^2) taken out of the squared "
          "error, as bench/denoise.py. est: the bake's own `estimated_error` (for the filtered bake the "
          "cross-validated one). Criteria: the filtered (and, for comparison, raw) bake's true error within 1.5x of "
          "its estimate either way, and <= 1.25 E under `target_error=E`. Seconds are wall time of each bake on this "
          "shared machine (noisy).\n" % (
              commit, prt.version(), platform.processor() or platform.machine(), os.cpu_count(), *load0,
              int(np.log2(REF_SAMPLES)), REF_SEED))
    summary = []
    for name, make, files, is_texels in SCENES:
        scene_section(ctx, name, make, files, is_texels, summary)
    print("## Summary\n")
    print("| scene | E | bake | rays | true | est | est/true | within 1.5x | <= 1.25 E |")
    print("|---|---|---|---|---|---|---|---|---|")
    for s in summary:
        if s[2] != "saved":
            print("| %s | %.0e | %s | %d | %.3e | %.3e | %.2f | %s | %s |" % (s[0], s[1], s[2], s[3], s[4], s[5],
                                                                            s[5] / s[4], pf(s[6]), pf(s[7])))
    print("\n| scene | E | rays saved vs the homework's method at equal true error | time saved | >= 10x |")
    print("|---|---|---|---|---|")
    for s in summary:
        if s[2] == "saved":
            print("| %s | %.0e | %s | %s | %s |" % (s[0], s[1], fmt_ratio(s[3]), fmt_ratio(s[4]),
                                                   "-" if s[3] is None else ("yes" if s[3] >= 10 else "no")))
    print("\nTotal %.0f s; load average at the end %.2f %.2f %.2f.\n" % (time.perf_counter() - t_all, *os.getloadavg()))


if __name__ == "__main__":
    main()
