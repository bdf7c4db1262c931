#!/usr/bin/env python3
"""Bakes a mesh under an environment with the prt Python binding and plots the result.

    python3 examples/python/bake_and_plot.py [OUT_DIR] [--mesh M] [--env E] [--order L]

Writes to OUT_DIR (default out/python/):
  radiance.png           the mesh shaded by sum_k L_k T_k per vertex (RGB, and its luminance on a
                         colour scale), the shadowed/unshadowed ratio, and the environment as its
                         SH coefficients see it;
  error_vs_samples.png   RMS error of the shaded radiance against a high-sample reference, per
                         sampler and estimator, as the sample count grows.
Needs numpy and matplotlib (pip install matplotlib), and libprt (see bindings/python/README.md).
"""
import argparse
import os
import sys
import time

import numpy as np

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
try:
    import prt
except ImportError:  # not installed: use the source tree's binding
    sys.path.insert(0, os.path.join(REPO, "bindings", "python"))
    import prt

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402


def srgb(linear):
    """Linear radiance to display sRGB in [0, 1]."""
    c = np.clip(linear, 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055)


def draw_mesh(ax, positions, triangles, colours, title):
    """Orthographic front view (scenes are Y-up: looking down -Z), painter's algorithm."""
    corners = positions[triangles]                      # (T, 3, 3)
    depth = corners[:, :, 2].mean(axis=1)
    normal_z = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])[:, 2]
    keep = normal_z > 0                                 # front-facing triangles only
    order = np.argsort(depth[keep])                     # far (small z) first
    tris = corners[keep][order][:, :, :2]
    face_colours = colours[triangles[keep][order]].mean(axis=1)
    ax.add_collection(PolyCollection(tris, facecolors=face_colours, edgecolors=face_colours, linewidths=0.2))
    ax.set_xlim(positions[:, 0].min(), positions[:, 0].max())
    ax.set_ylim(positions[:, 1].min(), positions[:, 1].max())
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_title(title, fontsize=10)


def sh_environment(light, order, height=64):
    """The environment as the SH coefficients see it, as a lat-long image (conventions §2.2)."""
    rows, cols = np.meshgrid((np.arange(height) + 0.5) / height, (np.arange(2 * height) + 0.5) / (2 * height),
                             indexing="ij")
    phi, elev = 2 * np.pi * (cols - 0.5), np.pi * (0.5 - rows)
    dirs = np.stack([np.cos(elev) * np.cos(phi), np.sin(elev), np.cos(elev) * np.sin(phi)], axis=-1)
    basis = prt.sh_eval(order, dirs.reshape(-1, 3))     # (pixels, (order+1)^2)
    return (basis @ light).reshape(height, 2 * height, 3)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out", nargs="?", default=os.path.join("out", "python"), help="output folder")
    ap.add_argument("--mesh", default=os.path.join(REPO, "tests", "data", "meshes", "bunny_5k.obj"))
    ap.add_argument("--env", default=os.path.join(REPO, "data", "env", "studio.exr"))
    ap.add_argument("--order", type=int, default=4, help="highest SH band L")
    ap.add_argument("--samples", type=int, default=1024, help="directions per vertex of the shown bake")
    ap.add_argument("--reference-samples", type=int, default=16384)
    ap.add_argument("--max-samples", type=int, default=2048, help="largest count of the error sweep")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)

    ctx = prt.Context()
    print("prt %s on %s" % (prt.VERSION, ctx.device["device_name"]))
    light = ctx.project_file(args.env, order=args.order)
    scene = prt.Scene(ctx)
    scene.load_mesh(args.mesh)
    scene.commit()
    data = scene.data

    t0 = time.perf_counter()
    shadowed = scene.bake(order=args.order, type="shadowed", samples=args.samples, seed=1)
    unshadowed = scene.bake(order=args.order, type="unshadowed")
    print("baked %d vertices, order %d, %d samples in %.2f s"
          % (scene.vertex_count, args.order, args.samples, time.perf_counter() - t0))
    lit = shadowed.radiance(light)                      # (V, 3) outgoing radiance
    lit_unshadowed = unshadowed.radiance(light)
    exposure = 0.6 / np.percentile(lit_unshadowed.max(axis=1), 99)

    luminance = lit @ np.array([0.2126, 0.7152, 0.0722])
    # Clipped: where the unshadowed radiance is near zero, SH ringing makes the ratio meaningless.
    occlusion = np.clip(luminance / np.maximum(lit_unshadowed @ np.array([0.2126, 0.7152, 0.0722]), 1e-12), 0, 1)
    fig, axes = plt.subplots(2, 2, figsize=(11, 9))
    draw_mesh(axes[0, 0], data.positions, data.triangles, srgb(exposure * lit),
              "sum_k L_k T_k (RGB), shadowed, %d samples" % args.samples)
    cmap = plt.get_cmap("inferno")
    norm = matplotlib.colors.Normalize(luminance.min(), luminance.max())
    draw_mesh(axes[0, 1], data.positions, data.triangles, cmap(norm(luminance))[:, :3], "luminance of sum_k L_k T_k")
    fig.colorbar(matplotlib.cm.ScalarMappable(norm, cmap), ax=axes[0, 1], shrink=0.8, label="radiance")
    cmap_o = plt.get_cmap("viridis")
    norm_o = matplotlib.colors.Normalize(0.0, 1.0)
    draw_mesh(axes[1, 0], data.positions, data.triangles, cmap_o(norm_o(occlusion))[:, :3],
              "shadowed / unshadowed (what the rays took away)")
    fig.colorbar(matplotlib.cm.ScalarMappable(norm_o, cmap_o), ax=axes[1, 0], shrink=0.8)
    axes[1, 1].imshow(srgb(exposure * np.maximum(sh_environment(light, args.order), 0)), extent=(-180, 180, -90, 90))
    axes[1, 1].set_title("the light L: %s through SH order %d" % (os.path.basename(args.env), args.order), fontsize=10)
    axes[1, 1].set_xlabel("azimuth (deg, 0 = +X)")
    axes[1, 1].set_ylabel("elevation (deg, +Y up)")
    fig.suptitle("%s under %s, order %d" % (os.path.basename(args.mesh), os.path.basename(args.env), args.order))
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "radiance.png"), dpi=110)
    plt.close(fig)

    # Error against a high-sample reference (another seed, so its own error is independent).
    reference = scene.bake(order=args.order, type="shadowed", samples=args.reference_samples, seed=99).radiance(light)
    counts = [16 * 2 ** i for i in range(int(np.log2(args.max_samples / 16)) + 1)]
    fig, ax = plt.subplots(figsize=(6.5, 4.6))
    print("RMS error of the shaded radiance against %d samples:" % args.reference_samples)
    for sampler in ("random", "stratified", "fibonacci"):
        for estimator, style in (("plain", "--"), ("control_variate", "-")):
            errors = []
            for n in counts:
                est = scene.bake(order=args.order, type="shadowed", samples=n, seed=2, sampler=sampler,
                                 estimator=estimator).radiance(light)
                errors.append(np.sqrt(np.mean((est - reference) ** 2)))
            ax.loglog(counts, errors, style, marker="o", markersize=3, label="%s, %s" % (sampler, estimator))
            print("  %-10s %-15s %s" % (sampler, estimator, " ".join("%.2e" % e for e in errors)))
    ax.loglog(counts, errors[0] * (np.array(counts) / counts[0]) ** -0.5, ":", color="grey", label="N^-1/2")
    ax.set_xlabel("samples per vertex")
    ax.set_ylabel("RMS error of sum L T (radiance)")
    ax.set_title("%s, order %d, shadowed" % (os.path.basename(args.mesh), args.order), fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "error_vs_samples.png"), dpi=120)
    plt.close(fig)
    print("wrote %s and %s" % (os.path.join(args.out, "radiance.png"), os.path.join(args.out, "error_vs_samples.png")))


if __name__ == "__main__":
    main()
