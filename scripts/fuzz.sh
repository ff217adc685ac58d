#!/usr/bin/env bash
# Fuzzes relief's readers with libFuzzer + ASan/UBSan (clang from Debian's clang and
# libclang-rt-14-dev, installed by scripts/install-deps.sh). Targets (fuzz/):
#   fuzz_mesh         the OBJ and PLY readers
#   fuzz_gltf         the glTF 2.0 / GLB reader (JSON through TinyGLTF, relief's accessor checks)
#   fuzz_image        image reading and its validation as a height map and a normal map
#   fuzz_bake_height  `relief bake --height` end to end on tiny maps (the library's bake job)
# Usage: scripts/fuzz.sh [seconds per target] [target...]   (default 60, all four)
# Seeds: fuzz/corpus/<target>/ (in the repository) plus tests/data; findings are written to
# build-fuzz/findings/<target>/ (add each to fuzz/corpus/<target>/ once fixed).
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_mesh fuzz_gltf fuzz_image fuzz_bake_height)
# clang and its libFuzzer runtime are only needed here (not by the build or CI): installed on
# first use, like scripts/install-deps.sh installs the rest.
if ! command -v clang++ >/dev/null || ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO=sudo
  $SUDO apt-get update -q && $SUDO apt-get install -y -q --no-install-recommends clang libclang-rt-14-dev
fi
flags="-O1 -g -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DRELIEF_FUZZ=ON -DRELIEF_BUILD_TESTS=OFF -DRELIEF_BUILD_BENCH=OFF >/dev/null
cmake --build build-fuzz -j2 --target "${targets[@]}"
export ASAN_OPTIONS=detect_leaks=0:allocator_may_return_null=1
for t in "${targets[@]}"; do
  work=build-fuzz/work/$t findings=build-fuzz/findings/$t
  mkdir -p "$work" "$findings"
  case $t in
    fuzz_mesh) cp tests/data/*.obj tests/data/*.ply tests/data/bad/* tests/data/hostile/meshes/* "$work/" 2>/dev/null || true ;;
    *) : ;;
  esac
  echo "== $t: $secs s"
  build-fuzz/fuzz/$t -max_total_time="$secs" -max_len=65536 -rss_limit_mb=2048 -timeout=30 \
    -artifact_prefix="$findings/" -print_final_stats=1 "$work" "fuzz/corpus/$t" 2>&1 | tail -15
done
