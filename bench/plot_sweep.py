#!/usr/bin/python3
"""Plots bench/sweep.sh's CSV: relative RMS error against total run time (log-log, one curve per
estimator, each point the best radius for its photon count), and the best radius per photon
count. Usage: plot_sweep.py sweep.csv out_prefix"""
import csv, sys
from collections import defaultdict
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

rows = list(csv.DictReader(open(sys.argv[1])))
prefix = sys.argv[2]
# mean over seeds of (time, error) per (scene, estimator, photons, radius)
acc = defaultdict(list)
for r in rows:
    acc[(r["scene"], r["estimator"], int(r["photons"]), float(r["radius_fraction"]))].append(
        (float(r["total_s"]), float(r["rel_rms"])))
mean = {k: (sum(t for t, _ in v) / len(v), sum(e for _, e in v) / len(v)) for k, v in acc.items()}
scenes = sorted({k[0] for k in mean})
fig, axes = plt.subplots(2, len(scenes), figsize=(6 * len(scenes), 9), squeeze=False)
print("scene,estimator,photons,best_radius_fraction,rel_rms,total_s")
for j, scene in enumerate(scenes):
    for est in sorted({k[1] for k in mean if k[0] == scene}):
        best = {}
        for (s, e, n, rf), (t, err) in mean.items():
            if s == scene and e == est and (n not in best or err < best[n][1]):
                best[n] = (rf, err, t)
        ns = sorted(best)
        axes[0][j].loglog([best[n][2] for n in ns], [best[n][1] for n in ns], "o-", label=est)
        axes[1][j].loglog(ns, [best[n][0] for n in ns], "o-", label=est)
        for n in ns:
            print(f"{scene},{est},{n},{best[n][0]},{best[n][1]:.5f},{best[n][2]:.3f}")
    axes[0][j].set(title=f"{scene}: error against time (best radius)", xlabel="total seconds", ylabel="relative RMS error")
    axes[1][j].set(title=f"{scene}: best radius", xlabel="photons", ylabel="radius / bounding-sphere radius")
    for ax in (axes[0][j], axes[1][j]):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
fig.tight_layout()
fig.savefig(prefix + ".png", dpi=80)
