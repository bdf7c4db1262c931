"""What a band window costs (docs/lighting.md, "What a window costs"): for a synthetic sun and the
bundled studio.exr at orders 2, 4, 8 and 16, per window, the relative change of a diffuse
receiver's irradiance and of L00, and the ringing left (min / max of the radiance on the check
grid). Prints a Markdown table.

The irradiance change is the RMS over the sphere of E_window(n) - E_none(n) over the RMS of
E_none(n), E(n) = sum_lm A_l w_l L_lm Y_lm(n) summed over RGB; by Parseval (orthonormal Y) it is
sqrt(sum_l A_l^2 (1 - w_l)^2 e_l / sum_l A_l^2 e_l), e_l the band energy (prt.light_bands).

    python3 bench/window_cost.py   (make bench runs it; the library: prt/_loader.py finds build/)
"""
import math
import os
import sys
import warnings

import numpy as np

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.join(REPO, "bindings", "python"))
import prt  # noqa: E402


def sun_image(h=256, radius=0.05, sun=5000.0, sky=0.2):
    """A 2h x h lat-long: a cap of radius `radius` (rad) about (0.48, 0.6, 0.64) over a dim sky."""
    w = 2 * h
    phi = 2 * math.pi * ((np.arange(w) + 0.5) / w - 0.5)
    elev = math.pi * (0.5 - (np.arange(h) + 0.5) / h)
    ce = np.cos(elev)[:, None]
    d = np.stack([ce * np.cos(phi)[None, :], np.broadcast_to(np.sin(elev)[:, None], (h, w)),
                  ce * np.sin(phi)[None, :]], axis=-1)
    inside = d @ np.array([0.48, 0.6, 0.64]) > math.cos(radius)
    return (np.where(inside, sun, sky)[..., None] * np.array([1.0, 0.9, 0.7])).astype(np.float32)


def clamped_cosine(l):
    if l == 0:
        return math.pi
    if l == 1:
        return 2 * math.pi / 3
    if l % 2:
        return 0.0
    return 2 * math.pi * (-1) ** (l // 2 - 1) / ((l + 2) * (l - 1)) * math.comb(l, l // 2) / 2 ** l


def main():
    ctx = prt.Context(os.environ.get("PRT_DEVICE") or None)
    envs = [("sun (r = 0.05 rad, 5000 over 0.2)", lambda o, **k: ctx.project_latlong(sun_image(), order=o, **k)),
            ("data/env/studio.exr", lambda o, **k: ctx.project_file(os.path.join(REPO, "data", "env", "studio.exr"),
                                                                   order=o, **k))]
    print("| environment | order | window | parameter | irradiance change (RMS) | L00 change | min/max |")
    print("|---|---|---|---|---|---|---|")
    for name, project in envs:
        for order in (2, 4, 8, 16):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                raw = project(order)
            e, _ = prt.light_bands(raw)
            a2 = np.array([clamped_cosine(l) ** 2 for l in range(order + 1)])
            eb = e.sum(axis=1)
            for window in ("none", "hann", "lanczos", "nonneg"):
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    out, w, param = ctx.light_window(raw, window)
                irr = math.sqrt((a2 * (1 - w) ** 2 * eb).sum() / (a2 * eb).sum())
                l00 = np.abs(out[0] - raw[0]).max() / np.abs(raw[0]).max()
                lo, hi = prt.light_range(out)
                p = "-" if window == "none" else ("t = %.4g" % param if window == "nonneg" else "W = %g" % param)
                print("| %s | %d | %s | %s | %.2e | %.0e | %+.2e |" % (name, order, window, p, irr, l00,
                                                                       (lo / hi).min()))


if __name__ == "__main__":
    main()
