#!/usr/bin/env python3
"""Plots bench/results/adaptive.csv (written by bench_adaptive): true relative RMS error against
bake time, one panel per mesh, one curve per method; the target-error bakes are marked with
their targets.

Usage: python3 bench/plot_adaptive.py [bench/results/adaptive.csv] [bench/results/adaptive.png]
Needs matplotlib (pip install matplotlib)."""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

src = sys.argv[1] if len(sys.argv) > 1 else "bench/results/adaptive.csv"
dst = sys.argv[2] if len(sys.argv) > 2 else "bench/results/adaptive.png"
data = defaultdict(lambda: defaultdict(list))
with open(src) as f:
    for row in csv.DictReader(f):
        data[row["mesh"]][row["method"]].append(
            (float(row["seconds"]), float(row["relative_error"]), float(row["estimated_error"]), float(row["target_error"])))
meshes = list(data)
fig, axes = plt.subplots(1, len(meshes), figsize=(5.2 * len(meshes), 4.8), squeeze=False)
for ax, mesh in zip(axes[0], meshes):
    for method, pts in sorted(data[mesh].items()):
        pts.sort()
        style = "-" if "target" in method else "--"
        ax.loglog([p[0] for p in pts], [p[1] for p in pts], style, marker="o", ms=3, label=method)
        if "target" in method:
            for t, e, _, target in pts:
                ax.annotate("E=%g" % target, (t, e), fontsize=7, xytext=(3, 3), textcoords="offset points")
    for e in (1e-2, 3e-3, 1e-3):
        ax.axhline(e, color="grey", lw=0.5, ls=":")
    ax.set_title("%s: shadowed, order 2" % mesh)
    ax.set_xlabel("bake time (s), 2 cores")
    ax.set_ylabel("true relative RMS error")
    ax.grid(True, which="both", alpha=0.3)
axes[0][0].legend(fontsize=7)
fig.tight_layout()
fig.savefig(dst, dpi=110)
print("wrote", dst)
