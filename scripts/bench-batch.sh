#!/bin/sh
# Throughput of a batch: N small assets (a ~1k-triangle low poly, a ~50k-triangle high poly,
# 512^2 maps) baked as one `relief batch` against N `relief bake` processes, with 1 and 2
# worker threads. Prints wall-clock seconds, assets per second and the ratios.
#
#   scripts/bench-batch.sh RELIEF_BINARY [N] [WORKDIR]     (default N = 200)
#
# The assets are generated here (awk: displaced planes, every one different), once per
# WORKDIR; run on a quiet machine.
set -eu
relief=$(readlink -f "${1:?usage: scripts/bench-batch.sh RELIEF_BINARY [N] [WORKDIR]}")
n=${2:-200}
work=${3:-$(mktemp -d /tmp/relief-bench-batch-XXXXXX)}
mkdir -p "$work/low" "$work/high"
cd "$work"

plane() {  # plane QUADS AMPLITUDE FREQUENCY: an OBJ on stdout, UVs in [0,1]^2
  awk -v n="$1" -v a="$2" -v f="$3" 'BEGIN {
    for (j = 0; j <= n; j++) for (i = 0; i <= n; i++) {
      x = -1 + 2 * i / n; y = -1 + 2 * j / n
      printf "v %.6f %.6f %.6f\nvt %.6f %.6f\n", x, y, a * sin(f * x) * cos(0.7 * f * y), i / n, j / n
    }
    for (j = 0; j < n; j++) for (i = 0; i < n; i++) {
      k = j * (n + 1) + i + 1
      printf "f %d/%d %d/%d %d/%d\nf %d/%d %d/%d %d/%d\n", k, k, k + 1, k + 1, k + n + 2, k + n + 2, \
             k, k, k + n + 2, k + n + 2, k + n + 1, k + n + 1
    } }'
}
if [ ! -f "$work/.generated-$n" ]; then
  i=0
  while [ $i -lt "$n" ]; do
    name=$(printf "a%03d" $i)
    plane 22 0 1 > "low/$name.obj"                                             # 968 triangles
    plane 158 "0.0$((2 + i % 7))" "$((3 + i % 11))" > "high/$name.obj"         # 49,928 triangles
    i=$((i + 1))
  done
  touch "$work/.generated-$n"
fi
cat > batch.json <<'EOF'
{ "relief-batch": 1,
  "jobs": [ { "kind": "bake", "foreach": "low/*.obj", "low": "{path}", "high": "high/{stem}.obj",
              "output": "out/{stem}_n.png", "size": "512", "max-distance": 0.2 } ] }
EOF

now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", b - a }'; }
run_batch() {  # THREADS
  rm -rf out; t0=$(now)
  "$relief" -q -j "$1" batch batch.json --force
  elapsed "$t0" "$(now)"
}
run_processes() {  # THREADS_EACH CONCURRENT
  rm -rf out; mkdir -p out; t0=$(now)
  ls low | sed 's/\.obj$//' | xargs -P "$2" -I{} "$relief" -q -j "$1" bake low/{}.obj --high high/{}.obj \
    -o out/{}_n.png --size 512 --max-distance 0.2
  elapsed "$t0" "$(now)"
}
b1=$(run_batch 1)
p1=$(run_processes 1 1)
b2=$(run_batch 2)
t0=$(now); "$relief" -q -j 2 batch batch.json; s2=$(elapsed "$t0" "$(now)")   # all up to date
p2=$(run_processes 1 2)
p2s=$(run_processes 2 1)
awk -v n="$n" -v s2="$s2" -v b1="$b1" -v p1="$p1" -v b2="$b2" -v p2="$p2" -v p2s="$p2s" 'BEGIN {
  printf "%d assets (968-triangle low, 49,928-triangle high, 512^2), wall clock:\n", n
  printf "  1 thread : relief batch -j 1 %7.2f s (%5.1f assets/s)  %d x relief bake -j 1          %7.2f s (%5.1f/s)  batch %.2fx faster\n", b1, n / b1, n, p1, n / p1, p1 / b1
  printf "  2 threads: relief batch -j 2 %7.2f s (%5.1f assets/s)  %d x relief bake -j 1, 2 at once %7.2f s (%5.1f/s)  batch %.2fx faster\n", b2, n / b2, n, p2, n / p2, p2 / b2
  printf "             %d x relief bake -j 2, one at a time %7.2f s (%5.1f/s)\n", n, p2s, n / p2s
  printf "  relief batch 1 -> 2 threads: %.2fx\n", b1 / b2
  printf "  second run, every job up to date: %.2f s (%.1f %% of the first -j 2 run)\n", s2, 100 * s2 / b2 }'
echo "(assets in $work)"
