#!/bin/sh
# ctest BatchGnuParallel: a manifest run as 4 shards through GNU parallel gives exactly the
# files of one unsharded run, byte for byte, and the shard reports merge into the whole.
# Usage: tests/batch_parallel.sh RELIEF_BINARY
set -eu
relief=$1
shift
work=$(mktemp -d "${TMPDIR:-/tmp}/relief-batch-parallel-XXXXXX")
trap 'rm -rf "$work"' EXIT INT TERM

command -v parallel >/dev/null || { echo "GNU parallel is not installed (scripts/install-deps.sh installs it)"; exit 1; }

# ---- the assets: 12 height maps (noise of different seeds and sizes) and 4 mesh pairs -------
mkdir -p "$work/a/in"
set --  # one oiiotool process writes all twelve (each process start costs ~0.4 s)
i=0
while [ $i -lt 12 ]; do
  size=$((32 + 16 * (i % 3)))
  set -- "$@" --pattern "noise:type=uniform:min=0.2:max=0.8:seed=$((i + 1))" ${size}x${size} 1 -d uint16 \
    -o "$work/a/in/h$i.png"
  i=$((i + 1))
done
oiiotool "$@"
# A low plane (2x2 quads, UVs) and a finer bumpy plane over it (n x n quads, sin bumps).
plane() {  # plane N AMPLITUDE > file.obj
  awk -v n="$1" -v a="$2" 'BEGIN {
    for (j = 0; j <= n; j++) for (i = 0; i <= n; i++) {
      x = -1 + 2 * i / n; y = -1 + 2 * j / n
      printf "v %.6f %.6f %.6f\nvt %.6f %.6f\n", x, y, a * sin(3 * x) * sin(2 * y), i / n, j / n
    }
    for (j = 0; j < n; j++) for (i = 0; i < n; i++) {
      k = j * (n + 1) + i + 1
      printf "f %d/%d %d/%d %d/%d\nf %d/%d %d/%d %d/%d\n", k, k, k + 1, k + 1, k + n + 2, k + n + 2, \
             k, k, k + n + 2, k + n + 2, k + n + 1, k + n + 1
    } }'
}
mkdir -p "$work/a/in/low" "$work/a/in/high"
for m in 0 1 2 3; do
  plane 2 0 > "$work/a/in/low/p$m.obj"
  plane $((16 + 8 * m)) "0.0$((m + 2))" > "$work/a/in/high/p$m.obj"
done
cat > "$work/a/m.json" <<'EOF'
{
  "relief-batch": 1,
  "defaults": { "bake": { "size": "48", "padding": 2 } },
  "jobs": [
    { "kind": "bake", "foreach": "in/h*.png", "height": "{path}", "output": "out/{stem}_n.png", "scale": 6 },
    { "kind": "bake", "foreach": "in/low/*.obj", "low": "{path}", "high": "in/high/{stem}.obj",
      "output": "out/{stem}_n.exr", "maps": "normal,object", "max-distance": 0.2 },
    { "kind": "shade", "normal-map": "out/h3_n.png", "output": "out/h3_lit.png" }
  ]
}
EOF
cp -r "$work/a" "$work/b"

# ---- one unsharded run, and 4 shards through GNU parallel --------------------------------
(cd "$work/a" && "$relief" -q -j 1 batch m.json --report full.json)
(cd "$work/b" && parallel --halt now,fail=1 "'$relief' -q -j 1 batch m.json --shard {}/4 --report r{}.json" ::: 0 1 2 3)
(cd "$work/b" && "$relief" -q batch --merge-reports r0.json r1.json r2.json r3.json --report merged.json)

# ---- the same files, byte for byte ----------------------------------------------------------
(cd "$work/a/out" && find . -type f | sort > "$work/a.list")
(cd "$work/b/out" && find . -type f | sort > "$work/b.list")
if ! cmp -s "$work/a.list" "$work/b.list"; then
  echo "sharded and unsharded runs wrote different file sets:"; diff "$work/a.list" "$work/b.list"; exit 1
fi
count=$(wc -l < "$work/a.list")
[ "$count" -eq 21 ] || { echo "expected 21 output files, got $count"; cat "$work/a.list"; exit 1; }
while read -r f; do
  cmp "$work/a/out/$f" "$work/b/out/$f" || { echo "differs: $f"; exit 1; }
done < "$work/a.list"
# Every shard ran some of the 17 jobs, and the merged report has all of them, all done.
for i in 0 1 2 3; do
  n=$(grep -c '"id"' "$work/b/r$i.json" || true)
  echo "shard $i/4: $n jobs"
done
grep -q '"done": 17' "$work/b/merged.json" || { echo "merged report does not count 17 done jobs"; cat "$work/b/merged.json" | head -40; exit 1; }
grep -q '"done": 17' "$work/a/full.json" || { echo "unsharded report does not count 17 done jobs"; exit 1; }
echo "BatchGnuParallel: 4 shards through GNU parallel = the unsharded run ($count files, byte for byte)"
