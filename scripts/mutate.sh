#!/usr/bin/env bash
# Mutation check of the test suite: applies small deliberate bugs (mutants) to shipping code one
# at a time, rebuilds, runs ctest (stopping at the first failing suite) and reports which
# mutants the suite killed and which survived. A surviving mutant is a bug no test would catch.
#
# Usage: scripts/mutate.sh [--list FILE] [--only ID[,ID...]] [--build DIR] [--no-baseline]
#                          [--timeout SECONDS] [--jobs N]
#   --list      the mutants (default scripts/mutants.txt; format described there)
#   --only      run only these mutants
#   --build     build directory (default build-mutate: a Release build of its own, so the usual
#               build/ is left alone; ccache makes each rebuild a one-file compile and two links)
#   --no-baseline  skip the unmutated build and suite run that checks every test passes first
#   --timeout   per-suite ctest timeout (default 300 s: a mutant that hangs counts as killed)
#   --jobs      parallel build and ctest jobs (default 2)
# A mutant's `tests:` hint (the suites meant to kill it) runs first; only if those pass does the
# whole suite run, so a hint saves time on a kill and never lets a mutant survive.
# CPU-heavy: on a shared machine run it as `nice -n 10 scripts/mutate.sh ... &`.
#
# Every mutated file is restored byte for byte (and with its modification time, so other build
# directories do not rebuild) after its mutant, also on Ctrl-C or any error (trap). The
# objects compiled from it in the mutation build are deleted so the next build recompiles the
# original (from ccache). Report: one line per mutant, then the score, in
# BUILD/mutate-report.txt as well.
set -uo pipefail

src="$(cd "$(dirname "$0")/.." && pwd)"
list="$src/scripts/mutants.txt"
build="$src/build-mutate"
only=""
baseline=1
timeout=300
jobs=2
while [ $# -gt 0 ]; do
  case "$1" in
    --list) list="$(cd "$(dirname "$2")" && pwd)/$(basename "$2")"; shift 2 ;;
    --only) only=",$2,"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    --no-baseline) baseline=0; shift ;;
    --timeout) timeout="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    -h|--help) sed -n '2,/^set /{/^#/p}' "$0"; exit 0 ;;
    *) echo "mutate.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
case "$build" in /*) ;; *) build="$src/$build" ;; esac
[ -f "$list" ] || { echo "mutate.sh: no mutant list $list" >&2; exit 2; }
command -v perl >/dev/null || { echo "mutate.sh: needs perl" >&2; exit 2; }

cd "$src"
mkdir -p "$build"
report="$build/mutate-report.txt"
backup="$build/mutate-backup"
log="$build/mutate-log"
mkdir -p "$log"
current=""  # the file currently mutated (relative to $src), restored by the trap

restore() {
  if [ -n "$current" ]; then
    cp -p "$backup" "$src/$current"
    # Objects built from the mutant: their depfiles name the file. Deleting them makes the
    # next build recompile the original.
    grep -rlF --include='*.o.d' "$current" "$build" 2>/dev/null | while read -r d; do rm -f "${d%.d}"; done
    current=""
  fi
}
trap 'restore' EXIT
trap 'f="$current"; restore; echo "mutate.sh: interrupted; ${f:-nothing} restored" >&2; exit 130' INT TERM

build_targets() {
  cmake --build "$build" -j "$jobs" --target relief relief_tests >"$1" 2>&1
}
run_suite() {  # $1: log file, $2: optional "A,B" suites to run (default: all); returns ctest's status
  local only=()
  [ -n "${2:-}" ] && only=(-R "^(${2//,/|})\$" --no-tests=ignore)
  ctest --test-dir "$build" -j "$jobs" --timeout "$timeout" --stop-on-failure --output-on-failure "${only[@]}" >"$1" 2>&1
}
first_failure() {  # the suites that failed, from a ctest log
  grep -E '\*\*\*(Failed|Timeout|Exception)|\(Failed\)|\(Timeout\)|\(Subprocess' "$1" |
    sed -E 's/.*Test +#[0-9]+: ([A-Za-z0-9_]+).*/\1/; s/^[[:space:]]*[0-9]+ - ([A-Za-z0-9_]+).*/\1/' |
    sort -u | tr '\n' ' ' | sed 's/ $//'
}

if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=Release -DRELIEF_BUILD_BENCH=OFF >"$log/configure.txt" 2>&1 ||
    { echo "mutate.sh: configure failed, see $log/configure.txt" >&2; exit 1; }
fi

# ---- parse the list: blocks of "@ id", "file:", "from:", "to:", "why:" lines ---------------
ids=(); files=(); froms=(); tos=(); whys=(); hints=()
id=""; file=""; from=""; to=""; why=""; hint=""
flush() {
  if [ -n "$id" ]; then
    if [ -z "$file" ] || [ -z "$from" ]; then echo "mutate.sh: mutant '$id' lacks file: or from:" >&2; exit 2; fi
    ids+=("$id"); files+=("$file"); froms+=("$from"); tos+=("$to"); whys+=("$why"); hints+=("$hint")
  fi
  id=""; file=""; from=""; to=""; why=""; hint=""
}
while IFS= read -r line || [ -n "$line" ]; do
  case "$line" in
    "@ "*) flush; id="${line#@ }" ;;
    "file: "*) file="${line#file: }" ;;
    "from: "*) from="${line#from: }" ;;
    "to: "*) to="${line#to: }" ;;
    "to:") to="" ;;
    "why: "*) why="${line#why: }" ;;
    "tests: "*) hint="${line#tests: }" ;;
    "#"*|"") ;;
    *) echo "mutate.sh: $list: cannot read line: $line" >&2; exit 2 ;;
  esac
done <"$list"
flush
n=${#ids[@]}
[ "$n" -gt 0 ] || { echo "mutate.sh: no mutants in $list" >&2; exit 2; }

# ---- baseline: the unmutated suite must pass ----------------------------------------------
{
  echo "mutation run $(date -u '+%Y-%m-%d %H:%M:%S UTC') on $(git -C "$src" rev-parse --short HEAD 2>/dev/null)$(git -C "$src" diff --quiet 2>/dev/null || echo '+changes'), list $list"
} >"$report"
if [ "$baseline" = 1 ]; then
  t0=$(date +%s)
  build_targets "$log/baseline-build.txt" || { echo "mutate.sh: the unmutated tree does not build ($log/baseline-build.txt)" >&2; exit 1; }
  if ! run_suite "$log/baseline-ctest.txt"; then
    echo "mutate.sh: the unmutated suite fails ($(first_failure "$log/baseline-ctest.txt")); fix that first" >&2
    exit 1
  fi
  echo "baseline: builds, suite passes ($(( $(date +%s) - t0 )) s)" | tee -a "$report"
fi

# ---- the mutants ------------------------------------------------------------------------
killed=0; survived=0; invalid=0; survivors=""
printf '%-28s %-10s %6s  %s\n' "mutant" "result" "secs" "killed by / note" | tee -a "$report"
for ((i = 0; i < n; i++)); do
  id="${ids[$i]}"; file="${files[$i]}"
  if [ -n "$only" ] && [[ "$only" != *",$id,"* ]]; then continue; fi
  t0=$(date +%s)
  if [ ! -f "$src/$file" ]; then
    printf '%-28s %-10s %6s  %s\n' "$id" "invalid" 0 "no file $file" | tee -a "$report"; invalid=$((invalid + 1)); continue
  fi
  count=$(FROM="${froms[$i]}" perl -0777 -ne '$c = () = /\Q$ENV{FROM}\E/g; print $c' "$src/$file")
  if [ "$count" != 1 ]; then
    printf '%-28s %-10s %6s  %s\n' "$id" "invalid" 0 "'from' text found $count times in $file (must be 1)" | tee -a "$report"
    invalid=$((invalid + 1)); continue
  fi
  cp -p "$src/$file" "$backup"
  current="$file"
  FROM="${froms[$i]}" TO="${tos[$i]}" perl -0777 -pi -e 's/\Q$ENV{FROM}\E/$ENV{TO}/' "$src/$file"
  if cmp -s "$backup" "$src/$file"; then
    restore
    printf '%-28s %-10s %6s  %s\n' "$id" "invalid" 0 "replacement changes nothing" | tee -a "$report"
    invalid=$((invalid + 1)); continue
  fi
  if ! build_targets "$log/$id-build.txt"; then
    restore
    printf '%-28s %-10s %6s  %s\n' "$id" "invalid" $(( $(date +%s) - t0 )) "does not compile ($log/$id-build.txt)" | tee -a "$report"
    invalid=$((invalid + 1)); continue
  fi
  # The suites meant to kill it first (quick); only if they pass, the whole suite.
  if [ -n "${hints[$i]}" ] && ! run_suite "$log/$id-ctest.txt" "${hints[$i]}"; then
    result=killed; note="$(first_failure "$log/$id-ctest.txt")"; killed=$((killed + 1))
  elif run_suite "$log/$id-ctest.txt"; then
    result=SURVIVED; note="${whys[$i]}"; survived=$((survived + 1)); survivors="$survivors $id"
  else
    result=killed; note="$(first_failure "$log/$id-ctest.txt")"; killed=$((killed + 1))
  fi
  restore
  printf '%-28s %-10s %6s  %s\n' "$id" "$result" $(( $(date +%s) - t0 )) "$note" | tee -a "$report"
done

total=$((killed + survived))
score=0
[ "$total" -gt 0 ] && score=$((100 * killed / total))
{
  echo "score: $killed of $total mutants killed ($score%), $invalid invalid (not counted)"
  [ -n "$survivors" ] && echo "survivors:$survivors"
} | tee -a "$report"
echo "report: $report"
[ "$survived" -eq 0 ]
