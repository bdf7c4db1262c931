"""Filtered transport (issue 25; docs/accuracy.md section 7): the true error of raw and
denoise="auto" per-vertex and per-texel bakes against a high-sample reference, at equal rays and
at equal (target) error, and Intel Open Image Denoise as an optional comparator on the floor grid
of the floor-and-box scene and on the texel atlas (skipped, with the reason, when pyoidn cannot
be imported).

    PYTHONPATH=bindings/python python3 bench/denoise.py > bench/results/denoise.md   (make bench)

Scenes: bunny_5k (tests/data/meshes), the floor with a box of tests/test_denoise.cpp (a
48 x 48-cell floor, a box on it), and the texel demo scene (data/scenes/texels) at a 128 x 128
atlas. References: 2^14 samples per vertex, seed 99; their own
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


def print_time_saved(fixed_s, timed):
    """Time, not rays: each filtered fixed-N bake's seconds (the filter included) against the raw
    fixed-N bake's seconds interpolated to the same true error (a power law between its rows)."""
    print("\nTime at equal true error (wall seconds in this run, the filter's own cost included): " + "; ".join(
        "%d samples: raw %.3f s, filtered %.3f s%s" % (
            n, sr, sf, (", the raw bake at its error %.3f s (%.2fx)" % (rays_for(fixed_s, ef), rays_for(fixed_s, ef) / sf))
            if rays_for(fixed_s, ef) else "") for n, sr, sf, ef in timed) + ".")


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


TEXELS = os.path.join(REPO, "data", "scenes", "texels", "texels.obj")
ATLAS = 128


def oidn_rtlightmap(img, directional):
    """OIDN's RTLightmap filter on an (h, w, 3) float32 image: HDR (>= 0), or with directional
    on (values in [-1, 1])."""
    import pyoidn
    dev = pyoidn.Device()
    dev.commit()
    f = pyoidn.Filter(dev, "RTLightmap")
    src = np.ascontiguousarray(img, dtype=np.float32)
    out = np.zeros_like(src)
    f.set_image(pyoidn.OIDN_IMAGE_COLOR, src, pyoidn.OIDN_FORMAT_FLOAT3)
    f.set_image(pyoidn.OIDN_IMAGE_OUTPUT, out, pyoidn.OIDN_FORMAT_FLOAT3)
    f.set_bool("directional", bool(directional))
    f.commit()
    f.execute()
    f.release()
    dev.release()
    return out


def oidn_texels(texels, coverage):
    """OIDN RTLightmap on a texel atlas (height, width, channels, 9) as issue 25 names it: L0 as
    an HDR image, the bands >= 1 divided by L0 in directional mode and multiplied back. The
    ratios reach 1.6 here (a shadowed transport's band 1 against its L0), past directional
    mode's [-1, 1]: each triple is scaled by its largest ratio over the baked texels rather than
    clipped (clipping biased band 1 by 0.12, 8x the raw error at 64 samples). One channel is
    given as the three of a grey image."""
    h, w, ch, k = texels.shape
    out = texels.astype(np.float64).copy()
    for c in range(ch):
        l0 = np.maximum(texels[:, :, c, 0], 0.0)
        out[:, :, c, 0] = oidn_rtlightmap(np.repeat(l0[:, :, None], 3, axis=2), False)[:, :, 0]
        safe = np.where(l0 > 1e-6, l0, 1.0)
        for b0 in range(1, k, 3):
            part = texels[:, :, c, b0:b0 + 3] / safe[:, :, None]
            scale = max(1.0, float(np.abs(part[coverage == 1.0]).max()))
            den = oidn_rtlightmap(np.pad(part / scale, ((0, 0), (0, 0), (0, 3 - part.shape[2]))), True)
            out[:, :, c, b0:b0 + 3] = den[:, :, :part.shape[2]] * scale * out[:, :, c, 0:1]
    return out


def write_png(path, grey):
    """An 8-bit grey PNG of `grey` (values in [0, 1]), with the standard library alone."""
    import struct
    import zlib
    img = (np.clip(grey, 0.0, 1.0) * 255 + 0.5).astype(np.uint8)
    h, w = img.shape
    rows = b"".join(b"\0" + img[y].tobytes() for y in range(h))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b""))


def picture(path, panels, coverage, scale):
    """The panels' T0 (L0 of the geometric transport) side by side, each 2x, gamma 1/2.2 over a
    common scale; texels that are not baked are mid grey."""
    out = []
    for p in panels:
        g = np.where(coverage == 1.0, np.clip(p / scale, 0, 1) ** (1 / 2.2), 0.5)
        g = np.repeat(np.repeat(g, 2, axis=0), 2, axis=1)
        out += [g, np.ones((g.shape[0], 4))]
    write_png(path, np.concatenate(out[:-1], axis=1))


def oidn_texels_offset(texels, coverage):
    """OIDN RTLightmap on every coefficient's image as HDR, each triple offset to be >= 0 and
    back (as the floor grid's comparator above): no division by a noisy L0."""
    h, w, ch, k = texels.shape
    out = texels.astype(np.float64).copy()
    for c in range(ch):
        for b0 in range(0, k, 3):
            part = texels[:, :, c, b0:b0 + 3].astype(np.float32)
            lo = part[coverage == 1.0].min(axis=0)
            den = oidn_rtlightmap(np.pad(part - lo, ((0, 0), (0, 0), (0, 3 - part.shape[2]))), False)
            out[:, :, c, b0:b0 + 3] = den[:, :, :part.shape[2]] + lo
    return out


def texel_section(ctx, oidn):
    """The demo's texel scene at ATLAS^2: raw, prt's filter and OIDN on the same raw bakes."""
    s = prt.Scene(ctx)
    s.load_mesh(TEXELS)
    s.commit()

    def bake_t(**kw):
        t0 = time.perf_counter()
        t = s.bake_texels(ATLAS, ATLAS, type="shadowed", order=2, units="geometric", **kw)
        return t, time.perf_counter() - t0

    ref, rsec = bake_t(samples=REF_SAMPLES, seed=99)
    cov = np.asarray(ref.coverage).reshape(-1) == 1.0  # baked texels (not gutter, not empty)
    R = np.asarray(ref.data, np.float64).reshape(cov.size, -1)[cov]
    RV = (np.asarray(ref.std_error, np.float64).reshape(cov.size, -1)[cov]) ** 2

    def err(data):
        d = np.asarray(data, np.float64).reshape(cov.size, -1)[cov] - R
        return np.sqrt(max(0.0, float((d * d).sum() - RV.sum())) / float((R ** 2).sum()))

    print("## The texel demo scene (data/scenes/texels, %d x %d atlas, %d baked texels; reference %.1f s)\n"
          % (ATLAS, ATLAS, int(cov.sum()), rsec))
    print("The atlas is an image, so OIDN's RTLightmap runs on it as issue 25 names it: L0 as HDR, the bands "
          ">= 1 divided by L0 in directional mode (each triple scaled into [-1, 1] by its largest ratio, which "
          "reaches 1.6 here) and multiplied back by the denoised L0.\n")
    print("### Equal rays\n")
    print("| samples | rays | raw true | raw est | filtered true | filtered est | est/true | filtered/raw true "
          "| OIDN directional true | OIDN HDR per coefficient true |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    fixed, filtered, homework, fixed_s, timed = [], [], [], [], []
    for n in (16, 64, 256, 1024):
        raw, sr = bake_t(samples=n, seed=7)
        fil, sfil = bake_t(samples=n, seed=7, denoise="auto")
        hw, _ = bake_t(samples=n, seed=7, sampler="stratified", estimator="plain")  # the homework's method
        homework.append((hw.stats["rays"], err(hw.data)))
        if n == 16:  # the pictures: reference, raw, filtered, OIDN (offset HDR), the filtered error x 10
            t0 = lambda t: np.asarray(t, np.float64)[:, :, 0, 0]  # noqa: E731
            cv = np.asarray(ref.coverage)
            scale = float(np.percentile(t0(ref.texels)[cv == 1.0], 99))
            panels = [t0(ref.texels), t0(raw.texels), t0(fil.texels)]
            if not oidn:
                panels.append(oidn_texels_offset(np.asarray(raw.texels), raw.coverage)[:, :, 0, 0])
            panels.append(0.5 * scale + 10 * (t0(fil.texels) - t0(ref.texels)))
            picture(os.path.join(REPO, "bench", "results", "denoise_texels.png"), panels, cv, scale)
        er, ef = err(raw.data), err(fil.data)
        eo = "skipped | skipped" if oidn else "%.3e | %.3e" % (
            err(oidn_texels(np.asarray(raw.texels), raw.coverage)),
            err(oidn_texels_offset(np.asarray(raw.texels), raw.coverage)))
        fixed.append((raw.stats["rays"], er))
        fixed_s.append((sr, er))
        timed.append((n, sr, sfil, ef))
        filtered.append((n, fil.stats["rays"], ef))
        print("| %d | %d | %.3e | %.3e | %.3e | %.3e | %.2f | %.2f | %s |" % (
            n, raw.stats["rays"], er, raw.stats["estimated_error"], ef, fil.stats["estimated_error"],
            fil.stats["estimated_error"] / ef, ef / er, eo))
    hw, _ = bake_t(samples=4096, seed=7, sampler="stratified", estimator="plain")
    homework.append((hw.stats["rays"], err(hw.data)))
    print_time_saved(fixed_s, timed)
    print("\n![T0 at 16 samples: the 2^14-sample reference, raw, filtered, OIDN (offset HDR), and the "
          "filtered error x 10 about mid grey](denoise_texels.png)\n")
    print("The homework's method (stratified, plain) on the same atlas: " + ", ".join(
        "%d rays %.3e" % (r, e) for r, e in homework) + ".\n")
    print("### Rays saved at equal true error\n")
    print("| samples (filtered) | filtered rays | filtered true | raw fixed-N rays at that error | rays saved "
          "| the homework's method's rays at that error | rays saved against it |")
    print("|---|---|---|---|---|---|---|")
    for n, rays, ef in filtered:
        need, hneed = rays_for(fixed, ef), rays_for(homework, ef)
        print("| %d | %d | %.3e | %s | %s | %s | %s |" % (
            n, rays, ef, "%d" % need if need else "- (outside the raw rows)", "%.2fx" % (need / rays) if need else "-",
            "%d" % hneed if hneed else "- (outside its rows)", "%.2fx" % (hneed / rays) if hneed else "-"))
    print("\n### The filter's cost on larger atlases\n")
    print("| atlas | samples | raw s | filtered s | the filter's share |")
    print("|---|---|---|---|---|")
    for side in (512, 1024):
        for n in (16, 256):
            t0 = time.perf_counter()
            s.bake_texels(side, side, type="shadowed", order=2, units="geometric", samples=n, seed=7)
            t1 = time.perf_counter()
            s.bake_texels(side, side, type="shadowed", order=2, units="geometric", samples=n, seed=7, denoise="auto")
            t2 = time.perf_counter()
            print("| %d^2 | %d | %.2f | %.2f | %.0f%% |" % (side, n, t1 - t0, t2 - t1, 100 * (1 - (t1 - t0) / (t2 - t1))))
    print("\n### Equal error (`target_error`)\n")
    print("| target | raw rays | raw true | filtered rays | filtered true | filtered est | rays saved at the target |")
    print("|---|---|---|---|---|---|---|")
    for e in (2e-2, 1e-2, 5e-3):
        raw, _ = bake_t(target_error=e, seed=7)
        fil, _ = bake_t(target_error=e, seed=7, denoise="auto")
        print("| %.0e | %d | %.3e | %d | %.3e | %.3e | %.2fx |" % (
            e, raw.stats["rays"], err(raw.data), fil.stats["rays"], err(fil.data), fil.stats["estimated_error"],
            raw.stats["rays"] / fil.stats["rays"]))
    print()


def main():
    ctx = prt.Context()
    print("# Filtered transport (denoise=\"auto\"), per vertex and per texel\n")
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
        fixed, fixed_s = [], []  # (rays, raw true error), (seconds, raw true error) of the fixed-N raw bakes
        timed = []  # (n, seconds raw, seconds filtered, filtered true error)
        for n in (64, 256, 1024, 4096):
            raw, st, sr = bake(scene, samples=n, seed=7)
            fil, sf, sfil = bake(scene, samples=n, seed=7, denoise="auto")
            er, ef = true_error(raw, ref, ref_var), true_error(fil, ref, ref_var)
            fixed.append((st["rays"], er))
            fixed_s.append((sr, er))
            timed.append((n, sr, sfil, ef))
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
        print_time_saved(fixed_s, timed)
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
    texel_section(ctx, oidn)
    print("OIDN: %s." % (oidn or "pyoidn %s, RTLightmap filter on the floor's 49 x 49 vertex grid (the only part of "
                                  "the per-vertex scenes that is an image), the 9 SH coefficients as 3 offset HDR "
                                  "images, bunny_5k having no image to give it; and on the texel atlas, both as "
                                  "issue 25 names it (directional) and as offset HDR images per coefficient. "
                                  "Directional mode divides by a noisy L0: where the shadowed L0 is near 0 the "
                                  "ratios are noise, and at 16 samples its result is unusable" % _version("pyoidn")))


def _version(name):
    from importlib import metadata
    try:
        return metadata.version(name)
    except Exception:  # noqa: BLE001
        return "(version unknown)"


if __name__ == "__main__":
    main()
