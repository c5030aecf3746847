#!/usr/bin/python3
"""Plots bench/sweep.sh's CSV and fits the radius rule (issue #5).

Per scene: relative RMS error against total run time (log-log, one curve per estimator, each point
the best fixed radius for its photon count, plus tpde's default, a radius per vertex from the
pilot ("auto"), and the scene-wide rule ("sphere")), and the best radius per photon count. The best radius of a (scene, photon count) is the vertex of a parabola through the
lowest mean error (over seeds) and its two neighbours on the log-log grid; at the end of the grid
it is that end (marked as a bound). The rule r/R = c (N / 1e6)^(-1/6) (bias ~ r^2, noise ~
1 / (r sqrt(N)), so the mean squared error is least at r ~ N^(-1/6)) is fitted to the best radii
of the tpde CPU runs on the scenes whose error has a bias term (every scene but the furnace box,
whose exact answer is uniform: there the largest radius always wins).
Usage: plot_sweep.py sweep.csv out_prefix"""
import csv, math, sys
from collections import defaultdict
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

rows = list(csv.DictReader(open(sys.argv[1])))
prefix = sys.argv[2]
acc = defaultdict(list)  # (scene, estimator, photons, rule, radius fraction) -> [(time, error)]
for r in rows:
    rf = float(r["radius_fraction"])
    acc[(r["scene"], r["estimator"], int(r["photons"]), r["rule"], rf)].append((float(r["total_s"]), float(r["rel_rms"])))
mean = {k: (sum(t for t, _ in v) / len(v), sum(e for _, e in v) / len(v)) for k, v in acc.items()}
scenes = [s for s in ["light_over_floor", "small_squares", "low_occluder", "furnace_box"] if any(k[0] == s for k in mean)]


def best_radius(scene, est, n):
    """(best r/R, its interpolated error, time at the grid minimum, bound flag) over the fixed radii."""
    pts = sorted((k[4], v) for k, v in mean.items() if k[:4] == (scene, est, n, "fixed"))
    i = min(range(len(pts)), key=lambda j: pts[j][1][1])
    if i == 0 or i == len(pts) - 1:
        return pts[i][0], pts[i][1][1], pts[i][1][0], "<=" if i == 0 else ">="
    (x0, (_, y0)), (x1, (_, y1)), (x2, (_, y2)) = [(math.log(p[0]), p[1]) for p in pts[i - 1:i + 2]]
    y0, y1, y2 = math.log(y0), math.log(y1), math.log(y2)
    # parabola through three points (x, y): vertex x = x1 - 0.5 * num / den
    num = (x1 - x0) ** 2 * (y1 - y2) - (x1 - x2) ** 2 * (y1 - y0)
    den = (x1 - x0) * (y1 - y2) - (x1 - x2) * (y1 - y0)
    xv = x1 - 0.5 * num / den if den != 0 else x1
    xv = min(max(xv, x0), x2)
    a = ((y0 - y1) / (x0 - x1) - (y2 - y1) / (x2 - x1)) / (x0 - x2)
    b = (y0 - y1) / (x0 - x1) - a * (x0 + x1)
    yv = a * xv * xv + b * xv + (y1 - a * x1 * x1 - b * x1)
    return math.exp(xv), math.exp(yv), pts[i][1][0], ""


# Fit log c = mean over (scene, N) of log(best r/R) + log(N / 1e6) / 6, tpde on the CPU.
fit = [(s, n, *best_radius(s, "cpu", n)) for s in scenes if s != "furnace_box"
       for n in sorted({k[2] for k in mean if k[0] == s and k[1] == "cpu"})]
interior = [f for f in fit if f[5] == ""]
use = interior if interior else fit
c = math.exp(sum(math.log(f[2]) + math.log(f[1] / 1e6) / 6 for f in use) / len(use)) if use else float("nan")
print(f"radius rule fit: r/R = {c:.4f} (N / 1e6)^(-1/6) from {len(use)} interior optima (tpde cpu; furnace excluded)")
print()
print("| scene | photons | best fixed r/R | error at best | per vertex: median r/R, error, / best | sphere rule: r/R, error, / best |")
print("|---|---|---|---|---|---|")
for s in scenes:
    for n in sorted({k[2] for k in mean if k[0] == s and k[1] == "cpu"}):
        br, be, _, bound = best_radius(s, "cpu", n)
        cells = []
        for rule in ("auto", "sphere"):
            got = [(k[4], v) for k, v in mean.items() if k[:4] == (s, "cpu", n, rule)]
            if got:
                ar, (_, ae) = got[0]
                cells.append(f"{ar:.3f}, {100 * ae:.2f}%, {ae / be:.2f}")
            else:
                cells.append("-")
        print(f"| {s} | {n:.0e} | {bound}{br:.3f} | {100 * be:.2f}% | {cells[0]} | {cells[1]} |")

fig, axes = plt.subplots(2, len(scenes), figsize=(5 * len(scenes), 8.5), squeeze=False)
for j, scene in enumerate(scenes):
    for est in sorted({k[1] for k in mean if k[0] == scene}):
        ns = sorted({k[2] for k in mean if k[0] == scene and k[1] == est and k[3] == "fixed"})
        best = [best_radius(scene, est, n) for n in ns]
        axes[0][j].loglog([b[2] for b in best], [b[1] for b in best], "o-", label=f"{est}, best radius")
        axes[1][j].loglog(ns, [b[0] for b in best], "o-", label=est)
        for rule, mark, what in (("auto", "x--", "radius per vertex (default)"), ("sphere", "+:", "sphere rule")):
            got = sorted((k[2], v) for k, v in mean.items() if k[:2] == (scene, est) and k[3] == rule)
            if got and est != "photonmap":
                axes[0][j].loglog([v[0] for _, v in got], [v[1] for _, v in got], mark, label=f"{est}, {what}")
    if not math.isnan(c):
        ns = sorted({k[2] for k in mean if k[0] == scene})
        axes[1][j].loglog(ns, [c * (n / 1e6) ** (-1 / 6) for n in ns], "k--", label="sphere rule")
    axes[0][j].set(title=f"{scene}: error against time", xlabel="total seconds", ylabel="relative RMS error")
    axes[1][j].set(title=f"{scene}: best radius", xlabel="photons", ylabel="radius / bounding-sphere radius")
    for ax in (axes[0][j], axes[1][j]):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(prefix + ".png", dpi=80)
