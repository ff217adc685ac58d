#!/bin/sh
# Throughput of a plain conversion: a 4096^2 16-bit PNG normal map to a half EXR, by
# `relief convert` and by `oiiotool -d half`, alternately, in the same run. Prints each
# run's wall-clock and CPU seconds and MB/s of the input's pixel data (4096 x 4096 x 3
# x 2 bytes = 100.7 MB), the medians, their ratio, and checks that both outputs hold the
# same pixels (idiff).
#
#   scripts/bench-convert.sh RELIEF_BINARY [RUNS] [WORKDIR]     (default RUNS = 5)
#
# The input is made here once per WORKDIR: blurred noise heights (oiiotool) turned into a
# 1024^2 normal map (relief convert --from-height) and enlarged to 4096^2 with Lanczos-3.
# Both processes pay their start-up (~0.4 s: the shared libraries OpenImageIO pulls in);
# run on a quiet machine, and give ratios measured in one run.
set -eu
relief=$(readlink -f "${1:?usage: scripts/bench-convert.sh RELIEF_BINARY [RUNS] [WORKDIR]}")
runs=${2:-5}
work=${3:-$(mktemp -d /tmp/relief-bench-convert-XXXXXX)}
command -v oiiotool >/dev/null || { echo "bench-convert: oiiotool is not installed (openimageio-tools)" >&2; exit 2; }
mkdir -p "$work"
cd "$work"

if [ ! -f n4096.png ]; then
  oiiotool --pattern noise:type=uniform:min=0:max=1 1024x1024 1 --blur 25x25 -d uint16 -o height.png
  "$relief" -q convert height.png --from-height --scale 300 --height-filter central -o n1024.png
  "$relief" -q convert n1024.png --size 4096 --filter lanczos --depth 16 -o n4096.png
fi
bytes=$((4096 * 4096 * 3 * 2))
echo "input: n4096.png, $(stat -c %s n4096.png) bytes on disk, $bytes bytes of 16-bit pixels; $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"

# one LABEL COMMAND...: runs it, prints "LABEL wall user+sys MB/s", appends the wall time to LABEL.times
one() {
  label=$1
  shift
  /usr/bin/time -f "%e %U %S" -o time.txt "$@" >/dev/null 2>&1
  set -- $(cat time.txt)
  mbs=$(awk -v b=$bytes -v t="$1" 'BEGIN { printf "%.1f", b / 1e6 / t }')
  cpu=$(awk -v u="$2" -v s="$3" 'BEGIN { printf "%.2f", u + s }')
  printf "  %-8s %6.2f s wall  %6s s cpu  %7s MB/s\n" "$label" "$1" "$cpu" "$mbs"
  echo "$1" >> "$label.times"
}
rm -f relief.times oiiotool.times
i=0
while [ $i -lt "$runs" ]; do
  one relief "$relief" convert n4096.png -o relief.exr
  one oiiotool oiiotool n4096.png -d half -o oiiotool.exr
  i=$((i + 1))
done
median() { sort -n "$1" | awk '{ a[NR] = $1 } END { print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2 }'; }
mr=$(median relief.times)
mo=$(median oiiotool.times)
awk -v r="$mr" -v o="$mo" -v b=$bytes 'BEGIN {
  printf "median of %d: relief convert %.2f s (%.1f MB/s), oiiotool %.2f s (%.1f MB/s); relief / oiiotool speed %.2fx\n",
         '"$runs"', r, b / 1e6 / r, o, b / 1e6 / o, o / r }'
if idiff -q relief.exr oiiotool.exr >/dev/null 2>&1; then echo "outputs: the same pixels (idiff)"; else
  echo "outputs: DIFFER (idiff)"; exit 1; fi
"$relief" convert n4096.png -o relief.exr 2>&1 | tail -1
