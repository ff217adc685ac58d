#!/usr/bin/env bash
# Builds everything with AddressSanitizer (leak checks on) + UndefinedBehaviorSanitizer (gcc) in build-asan and
# runs the whole test suite (the bad-input corpus of tests/data/hostile included: its suite HostileCorpus runs every
# command over every file in forked children, each under the sanitizers) and `relief demo` under them; fails on any
# sanitizer report. Prints how long the build, the suite and the corpus took.
# Usage: scripts/sanitize.sh     (about 8 min build + 2 min tests on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
flags="-fsanitize=address,undefined -fno-omit-frame-pointer"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
t0=$(date +%s)
cmake --build build-asan -j2
t1=$(date +%s)
export ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1
log=build-asan/sanitize.log
ctest --test-dir build-asan -j2 --output-on-failure >"$log" 2>&1 || { tail -40 "$log"; exit 1; }
t2=$(date +%s)
grep -E "HostileCorpus|hostile corpus" "$log" | tail -2 || true
./build-asan/relief demo -o build-asan/demo --quiet >>"$log" 2>&1
if grep -q "runtime error\|ERROR: AddressSanitizer\|ERROR: LeakSanitizer" "$log"; then
  grep -m5 -A8 "runtime error\|ERROR: AddressSanitizer\|ERROR: LeakSanitizer" "$log"
  exit 1
fi
echo "sanitize: tests (the hostile corpus included) and demo clean under ASan + UBSan ($log); build $((t1 - t0)) s, suite $((t2 - t1)) s"
