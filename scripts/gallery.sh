#!/usr/bin/env bash
# Regenerates the gallery in docs/gallery/ (docs/gallery.md shows it): the Cornell box; the corrections on and off
# (paper figures 10 and 14); small squares, photon map against tpde (figure 19); the radius /
# photon-count trade-off (figures 2-4); Sponza and Sibenik from ../shared/scenes lit by a sky and a
# sun, from inside (skipped when absent). Usage: scripts/gallery.sh (after scripts/build.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh >/dev/null
out=docs/gallery
work=build/gallery
mkdir -p "$out" "$work"
T="./build/tpde-cl --device cpu -q --size 320x320"
# The paper's figures show the disc estimator alone: every bounce from the discs.
P="$T --direct photons"
CB=scenes/cornell-box.obj

$T $CB --photons 4000000 -o $work/cb.ply --image $out/cornell-box.png
# Figure 14: the room's creases without corrections, and with them.
$P $CB --photons 2000000 --no-concave-fix --no-boundary-fix --no-crease-fix -o $work/cb0.ply --image $out/cornell-no-corrections.png
$P $CB --photons 2000000 -o $work/cb1.ply --image $out/cornell-corrections.png
# Figure 10: inside a sphere (a concave mesh), looking at its wall from the centre.
# The accuracy bench writes the exact-answer scenes; one photon per run keeps it quick.
./build/tpde-bench-accuracy --photons 1 --dir $work/acc >/dev/null
SPH=$work/acc/sphere.obj
CAM="0,0,0;1,0,0;0,1,0;90"
$P $SPH --photons 500000 --radius 0.15 --no-concave-fix --no-boundary-fix --camera "$CAM" --image-quantity irradiance --exposure 0.3 -o $work/s0.ply --image $out/sphere-no-concave-fix.png
$P $SPH --photons 500000 --radius 0.15 --camera "$CAM" --image-quantity irradiance --exposure 0.3 -o $work/s1.ply --image $out/sphere-concave-fix.png
# Figure 19: 4 cm squares under a light, seen from above, r = 4 cm.
SQ=$work/acc/squares.obj
CAM="0,0.9,0;0,0,0;0,0,-1;70"
$P $SQ --photons 1000000 --radius 0.04 --camera "$CAM" --image-quantity irradiance --exposure 3 -o $work/q0.ply --image $out/squares-tpde.png
$P $SQ --photons 1000000 --radius 0.04 --estimator photonmap --camera "$CAM" --image-quantity irradiance --exposure 3 -o $work/q1.ply --image $out/squares-photonmap.png
# Figures 2-4: few photons and a small disc is noisy, a large disc is blurred, many photons and a small disc are right.
$P $CB --photons 100000 --radius 5 -o $work/t0.ply --image $out/tradeoff-100k-r5.png
$P $CB --photons 100000 --radius 30 -o $work/t1.ply --image $out/tradeoff-100k-r30.png
$P $CB --photons 4000000 --radius 5 -o $work/t2.ply --image $out/tradeoff-4M-r5.png
# Daylight (issue #14): the real scenes have no emitter. Sponza is lit through its open roof, Sibenik
# only through its glass windows (staklo: Tf 0.5). The default camera frames a scene from outside,
# so each gets one inside; Sibenik's nave is dim next to its sunlit outside, hence an exposure.
S=../shared/scenes
SKY="--sky 1,1.05,1.15"
D="./build/tpde-cl --device cpu -q --size 480x320"
if [ -f $S/sponza/sponza.obj ]; then
  $D $S/sponza/sponza.obj --photons 2000000 $SKY --sun 0.5,1,0.08:30,28,24 \
    --camera "-12,2.5,0;8,5,0;0,1,0;70" -o $work/sponza.ply --image $out/sponza-daylight.png
fi
if [ -f $S/sibenik/sibenik.obj ]; then
  $D $S/sibenik/sibenik.obj --photons 4000000 $SKY --sun 0.3,0.6,0.75:40,37,32 \
    --camera "-17,-11,0;10,-7,0;0,1,0;70" --exposure 1.5 -o $work/sibenik.ply --image $out/sibenik-daylight.png
fi
# Adaptive refinement: the same run with the mesh as loaded and with --refine auto (the default),
# at default photons and radius. McGuire's sphere box has two-triangle walls and Sponza a floor of
# 37 faces: without refinement their shadows fall between vertices. Vertex counts and times go to
# the --stats files in $work. Both images of a pair take the refined run's automatic exposure (read
# from its stats), so that they compare; the sphere box is seen from its open front.
image_exposure() { python3 -c "import json, sys; print(json.load(open(sys.argv[1]))['image_exposure'])" "$1"; }
CS=$S/cornell-box-sphere/CornellBox-Sphere.obj
CSCAM="0,1,3.9;0,1,0;0,1,0;37"
if [ -f $CS ]; then
  $T $CS --camera "$CSCAM" -o $work/cs1.ply --stats $work/cs1.json --image $out/cornell-sphere-refine-auto.png
  $T $CS --camera "$CSCAM" --exposure "$(image_exposure $work/cs1.json)" --refine none -o $work/cs0.ply \
    --stats $work/cs0.json --image $out/cornell-sphere-refine-none.png
fi
if [ -f $S/sponza/sponza.obj ]; then
  SP="$D $S/sponza/sponza.obj $SKY --sun 0.5,1,0.08:30,28,24 --camera -12,2.5,0;8,5,0;0,1,0;70"
  $SP --refine auto -o $work/sponza-auto.ply --stats $work/sponza-auto.json --image $out/sponza-refine-auto.png
  $SP --refine none --exposure "$(image_exposure $work/sponza-auto.json)" -o $work/sponza-none.ply \
    --stats $work/sponza-none.json --image $out/sponza-refine-none.png
fi
# Light groups: the generated furnished room's two ceiling lamps kept apart, then re-lit without
# solving again: the left one off, the right one warmer and half as bright again; and the
# direction its light comes from (--sh).
./build/tpde-scene furnished-room $work/room.obj >/dev/null
$D $work/room.obj --groups emitters --sh -o $work/room.ply --image $out/room-groups.png
./build/tpde-cl relight $work/room.ply -q --scale lamp1=0 --scale lamp0=1.5 --tint lamp0=1,0.55,0.25 --size 480x320 \
  -o $work/room-relit.ply --image $out/room-relit.png
# The same result's spherical harmonics: where each surface's light comes from, as a colour.
./build/tpde-cl render $work/room.ply -q --image-quantity direction --size 480x320 --image $out/room-direction.png
ls -l $out
