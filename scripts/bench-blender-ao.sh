#!/bin/sh
# relief's ambient-occlusion bake against Blender's (Cycles, CPU) on the demo's bumpy sphere
# (docs/bake.md, "Ambient occlusion speed"): 2048^2, 64 rays / samples per texel, the same AO
# distance and cage, 2 threads each, whole processes under GNU time, interleaved twice
# (relief, blender, relief, blender) so load drifts hit both alike. Then the agreement of the
# two maps over the texels relief bakes (its mask), and, at 512^2, each baker's own noise at
# 64 against 1024 rays / samples and the two converged maps against each other, and the
# converged maps of the torus (whose inner ring is occluded) at 256^2.
#
#   scripts/bench-blender-ao.sh BUILD_DIR [WORKDIR]
#
# A bench-only tool: needs blender (Debian's 3.4.1 was used), /usr/bin/time (`time`),
# oiiotool (openimageio-tools) and python3. Exits 2 if one is missing. Set NOISE=0 to skip
# the 512^2 noise study (about 3 minutes of it is Blender at 1024 samples), TORUS=0 to skip
# the torus (about 1 minute); SIZE=N bakes the timed maps at N^2 instead of 2048^2 (for
# trying the script out).
set -eu
usage="usage: scripts/bench-blender-ao.sh BUILD_DIR [WORKDIR]"
build=$(readlink -f "${1:?$usage}")
work=${2:-$(mktemp -d /tmp/relief-bench-blender-ao-XXXXXX)}
here=$(dirname "$(readlink -f "$0")")
relief="$build/relief"
blender=${BLENDER:-blender}
[ -x "$relief" ] || { echo "bench-blender-ao: $relief is not an executable" >&2; exit 2; }
command -v "$blender" >/dev/null || {
  echo "bench-blender-ao: blender is not installed (apt-get install blender); it is only needed for this comparison" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "bench-blender-ao: /usr/bin/time is missing (apt-get install time)" >&2; exit 2; }
command -v oiiotool >/dev/null || { echo "bench-blender-ao: oiiotool is not installed (openimageio-tools)" >&2; exit 2; }
command -v python3 >/dev/null || { echo "bench-blender-ao: python3 is not installed" >&2; exit 2; }
mkdir -p "$work"
cd "$work"
[ -f relief-demo/bumpy-sphere-high.ply ] || "$relief" demo >demo.log 2>&1 ||
  { cat demo.log >&2; echo "bench-blender-ao: relief demo failed" >&2; exit 1; }
low=relief-demo/bumpy-sphere-low.obj
high=relief-demo/bumpy-sphere-high.ply
size=${SIZE:-2048}
timefmt="%e s wall, %U + %S s CPU, %M KB peak"

# relief's automatic AO distance and cage offset, read from its log, are given to Blender.
probe() {  # LOW HIGH: sets distance and extrusion
  "$relief" bake "$1" --high "$2" -o probe.png --size 64 --maps ao --ao-rays 1 -j 2 >probe.log 2>&1 ||
    { cat probe.log >&2; echo "bench-blender-ao: relief's probe bake failed" >&2; exit 1; }
  distance=$(sed -n 's/.*ambient occlusion:.* distance \([0-9.e+-]*\) world units.*/\1/p' probe.log)
  extrusion=$(sed -n 's/.*offset cage \([0-9.e+-]*\) front.*/\1/p' probe.log)
  [ -n "$distance" ] && [ -n "$extrusion" ] ||
    { echo "bench-blender-ao: could not read the distances from relief's log" >&2; exit 1; }
}
probe "$low" "$high"
echo "AO distance $distance world units, cage $extrusion front and back (relief's automatic values, given to Blender)"

run_relief() {  # SIZE RAYS OUT
  /usr/bin/time -f "$timefmt" "$relief" bake "$low" --high "$high" -o "$3.png" --size "$1" \
    --maps ao,mask --ao-rays "$2" -j 2 >"$3.log" 2>&1 ||
    { cat "$3.log" >&2; echo "bench-blender-ao: relief's bake failed" >&2; exit 1; }
}
run_blender() {  # SIZE SAMPLES OUT
  /usr/bin/time -f "$timefmt" "$blender" -b --factory-startup --python "$here/blender/ao_bake.py" -- \
    "$low" "$high" "$3.png" "$1" "$2" "$distance" 2 "$extrusion" >"$3.log" 2>&1 ||
    { cat "$3.log" >&2; echo "bench-blender-ao: Blender's bake failed" >&2; exit 1; }
}

echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for r in 1 2; do
  run_relief "$size" 64 "relief$r"
  echo "round $r relief  ${size}^2, 64 rays, -j 2:    $(tail -n 1 "relief$r.log")  [$(grep -o '[0-9.]* s (load.*' "relief$r.log")]"
  run_blender "$size" 64 "blender$r"
  echo "round $r blender ${size}^2, 64 samples, 2 threads: $(tail -n 1 "blender$r.log")  [$(sed -n 's/^ao_bake.py: \(bake [0-9.]* s\).*/\1/p' "blender$r.log") in its bpy.ops.object.bake]"
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
if cmp -s relief1_ao.png relief2_ao.png; then echo "relief: both rounds wrote the same map"; fi
if cmp -s blender1.png blender2.png; then echo "blender: both rounds wrote the same map"; fi
python3 "$here/compare_ao.py" relief2_ao.png blender2.png relief2_mask.png "${size}^2 relief 64 (A) vs blender 64 (B)"

if [ "${NOISE:-1}" != 0 ]; then
  echo "noise study at 512^2 (load $(cut -d' ' -f1-3 /proc/loadavg)):"
  run_relief 512 64 r512_64
  run_relief 512 1024 r512_1024
  run_blender 512 64 b512_64
  run_blender 512 1024 b512_1024
  for f in r512_64 r512_1024 b512_64 b512_1024; do echo "  $f: $(tail -n 1 "$f.log")"; done
  python3 "$here/compare_ao.py" r512_64_ao.png r512_1024_ao.png r512_1024_mask.png "  relief 64 (A) vs relief 1024 (B)"
  python3 "$here/compare_ao.py" b512_64.png b512_1024.png r512_1024_mask.png "  blender 64 (A) vs blender 1024 (B)"
  python3 "$here/compare_ao.py" r512_64_ao.png b512_64.png r512_1024_mask.png "  relief 64 (A) vs blender 64 (B)"
  python3 "$here/compare_ao.py" r512_1024_ao.png b512_1024.png r512_1024_mask.png "  relief 1024 (A) vs blender 1024 (B)"
  echo "  load after: $(cut -d' ' -f1-3 /proc/loadavg)"
fi
if [ "${TORUS:-1}" != 0 ]; then
  # The bumpy sphere is nearly unoccluded (mean AO 0.999), which says little about how the
  # two bakers weigh and reach their rays; the torus's inner ring is darkened to 0.67.
  low=relief-demo/torus-low.obj
  high=relief-demo/torus-high.ply
  probe "$low" "$high"
  echo "torus at 256^2, 1024 rays / samples, AO distance $distance, cage $extrusion:"
  run_relief 256 1024 torus_r1024
  run_blender 256 1024 torus_b1024
  for f in torus_r1024 torus_b1024; do echo "  $f: $(tail -n 1 "$f.log")"; done
  python3 "$here/compare_ao.py" torus_r1024_ao.png torus_b1024.png torus_r1024_mask.png "  torus relief 1024 (A) vs blender 1024 (B)"
fi
# Side-by-side 512^2 copies of the 2048^2 maps for looking at (relief left, Blender right).
oiiotool relief2_ao.png --resize 512x512 blender2.png --resize 512x512 --mosaic 2x1 -o side-by-side.png
echo "outputs in $work (side-by-side.png: relief left, Blender right)"
