#!/usr/bin/env python3
"""Plots bench/results/bake_trade.csv (written by bench_bake): RMS error against bake time.

Usage: python3 bench/plot_trade.py [bench/results/bake_trade.csv] [bench/results/bake_trade.png]
Needs matplotlib (pip install matplotlib)."""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

src = sys.argv[1] if len(sys.argv) > 1 else "bench/results/bake_trade.csv"
dst = sys.argv[2] if len(sys.argv) > 2 else "bench/results/bake_trade.png"
series = defaultdict(list)
with open(src) as f:
    for row in csv.DictReader(f):
        series[row["config"]].append((float(row["seconds"]), float(row["relative_rms_error"]), int(row["samples"])))
fig, ax = plt.subplots(figsize=(8, 5.5))
for name, pts in sorted(series.items()):
    pts.sort()
    style = "--" if "double" in name else "-"
    ax.loglog([p[0] for p in pts], [p[1] for p in pts], style, marker="o", ms=3, label=name)
ax.set_xlabel("bake time (s), 2 cores")
ax.set_ylabel("relative RMS error of T (order 2) vs 2^18-sample reference")
ax.set_title("Shadowed transport, bunny_5k: error against time (N = 64 ... 65536)")
ax.grid(True, which="both", alpha=0.3)
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(dst, dpi=110)
print("wrote", dst)
