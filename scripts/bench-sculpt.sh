#!/bin/sh
# The whole-process bake of a 4-million-triangle sculpt (docs/bake.md, "Large high polys"):
# relief_make_sculpt's asset (once per WORKDIR), a 2048^2 normal map from the binary PLY and
# from the OBJ, with 2 threads and with -j1, ROUNDS rounds interleaved (so load drifts hit
# every case alike). Prints wall, CPU and peak memory (GNU time) and the in-process phases.
#
#   scripts/bench-sculpt.sh BUILD_DIR [ROUNDS] [WORKDIR]     (default ROUNDS = 2)
#
# Needs /usr/bin/time (Debian's `time` package). Run on a quiet machine; on a shared one say so.
set -eu
build=$(readlink -f "${1:?usage: scripts/bench-sculpt.sh BUILD_DIR [ROUNDS] [WORKDIR]}")
rounds=${2:-2}
work=${3:-$(mktemp -d /tmp/relief-bench-sculpt-XXXXXX)}
relief="$build/relief"
[ -x "$relief" ] || { echo "bench-sculpt: $relief is not an executable" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "bench-sculpt: /usr/bin/time is missing (apt-get install time)" >&2; exit 2; }
if [ ! -f "$work/sculpt-high.ply" ] || [ ! -f "$work/sculpt-high.obj" ] || [ ! -f "$work/sculpt-low.obj" ]; then
  "$build/bench/relief_make_sculpt" "$work"
fi
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
r=1
while [ "$r" -le "$rounds" ]; do
  for c in "ply 2" "ply 1" "obj 2" "obj 1"; do
    set -- $c
    summary=$(/usr/bin/time -f "%e s wall, %U + %S s CPU, %M KB peak" \
      "$relief" bake "$work/sculpt-low.obj" --high "$work/sculpt-high.$1" -o "$work/n.png" --size 2048 -j "$2" 2>&1 |
      grep -E 'texels|peak') || { echo "bench-sculpt: the $1 bake failed" >&2; exit 1; }
    phases=$(printf '%s\n' "$summary" | grep texels | sed 's/.*(load/(load/')
    timing=$(printf '%s\n' "$summary" | grep peak)
    echo "round $r  $1 -j$2: $timing  $phases"
  done
  r=$((r + 1))
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
