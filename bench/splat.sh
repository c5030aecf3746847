#!/usr/bin/env bash
# tpde against a plain Embree disc splat (issue 19: "build + estimate no slower than a plain Embree
# BVH over the discs"). tpde-bench-splat traces the throughput room's photons (tpde-scene big-room,
# 4.5 M photons by default, r = 0.2, the pipeline's seed and sampler) and casts every segment through
# an Embree BVH of one oriented disc per vertex; tpde-cl then runs the same photons through its own
# CPU estimate (--refine none). Prints both tables and one comparison of the times and hit counts.
# Usage: bench/splat.sh [photons]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh -DTPDE_BUILD_BENCH=ON >/dev/null
mkdir -p build/bench
photons="${1:-4500000}"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load:$(uptime | sed 's/.*load average://')"
./build/tpde-scene big-room build/bench/big-room.obj
./build/tpde-bench-splat build/bench/big-room.obj --photons "$photons" --radius 0.2 --json build/bench/splat.json
./build/tpde-cl build/bench/big-room.obj -q --photons "$photons" --radius 0.2 --refine none --device cpu \
  -o build/bench/splat-tpde.ply --stats build/bench/splat-tpde.json
/usr/bin/python3 - <<'PY'
import json
sp = json.load(open("build/bench/splat.json"))
t = json.load(open("build/bench/splat-tpde.json"))
build = t["build_seconds"] - t["embree_seconds"] - t["pilot_seconds"]
print(f"tpde-cl ({t['device']}, corrections {t['corrections']}): {t['segments']} segments in {t['passes']} passes, "
      f"{t['vertices']} vertices, {t['clipped_vertices']} clipped by the crease correction, "
      f"{t['two_sided_vertices']} two-sided")
print("| | segments | build s | (clip s | bucket s | pair s) | query / estimate s | build + estimate s | hits | hits/s |")
print("|---|---|---|---|---|---|---|---|---|---|")
print(f"| Embree disc splat | {sp['segments']} | {sp['build_seconds']:.3f} | | | | {sp['query_seconds']:.2f} | "
      f"{sp['total_seconds']:.2f} | {sp['hits']} | {sp['hits'] / sp['total_seconds']:.3g} |")
tot = build + t["estimate_seconds"]
print(f"| tpde CPU | {t['segments']} | {build:.2f} | {t['clip_seconds']:.2f} | {t['bucket_seconds']:.2f} | "
      f"{t['pair_seconds']:.2f} | {t['estimate_seconds']:.2f} | {tot:.2f} | {t['hits']} | {t['hits'] / tot:.3g} |")
print(f"tpde / splat: time {tot / sp['total_seconds']:.2f}x; hits {t['hits']} against the splat's {sp['hits_sides']} on the "
      f"sides tpde estimates ({t['hits'] / max(sp['hits_sides'], 1):.4f}): fronts {t['hits'] - t['back_hits']} / "
      f"{sp['hits_front']}, backs {t['back_hits']} / {sp['hits_sides'] - sp['hits_front']}")
print(f"The splat also counts {sp['hits_back']} back crossings in all, most at one-sided vertices (tpde estimates the "
      f"back of the {t['two_sided_vertices']} two-sided vertices only), and Embree reported {sp['embree_hits']} discs "
      f"before the plane tolerance (departures from a disc's own surface at t ~ 0, ends just short of it).")
print("tpde's build is build_seconds less the Embree scene and the pilot (both shared with tracing). The splat counts raw "
      "crossings only: no crease clipping, no boundary or concave correction, no two-hit concave rule, so it is a lower "
      "bound on a full splat's work.")
PY
