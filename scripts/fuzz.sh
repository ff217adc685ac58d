#!/usr/bin/env bash
# Fuzzes the mesh readers with libFuzzer + ASan/UBSan (clang from Debian's clang and
# libclang-rt-14-dev). Usage: scripts/fuzz.sh [seconds] [mesh|gltf]   (default 60 mesh)
#   mesh  the OBJ and PLY readers (fuzz/fuzz_mesh.cpp)
#   gltf  the glTF / GLB reader (fuzz/fuzz_gltf.cpp), seeded with small .gltf/.glb files
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-60}
target=${2:-mesh}
out=build-fuzz
mkdir -p "$out/corpus-$target"
flags=(-std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
       -DGLM_FORCE_XYZW_ONLY -DGLM_FORCE_CTOR_INIT -I.)
# What load_mesh links: every reader, the mesh type, memory-mapped files, parallel loops.
sources=(mesh/obj_reader.cpp mesh/ply_reader.cpp mesh/gltf_reader.cpp mesh/load.cpp mesh/mesh.cpp
         mesh/mapped_file.cpp mesh/openmesh_reader.cpp mesh/tangent_frames.cpp core/atomic_file.cpp
         core/parallel.cpp)
# TinyGLTF's implementation is third-party code: compiled once, without warnings.
clang++ "${flags[@]}" -w -c mesh/tinygltf_impl.cpp -o "$out/tinygltf_impl.o"
case "$target" in
  mesh)
    cp tests/data/*.obj tests/data/*.ply tests/data/bad/* "$out/corpus-$target/" 2>/dev/null || true
    clang++ "${flags[@]}" fuzz/fuzz_mesh.cpp "${sources[@]}" "$out/tinygltf_impl.o" \
      -lOpenMeshCore -lfmt -ltbb -o "$out/fuzz_mesh"
    "$out/fuzz_mesh" -max_total_time="$secs" -max_len=65536 -rss_limit_mb=4096 "$out/corpus-$target"
    ;;
  gltf)
    # Seeds: fuzz/corpus/fuzz_gltf/ (a quad with POSITION, TEXCOORD_0, 16-bit indices and a
    # material, as .gltf with a data: URI and as .glb).
    cp fuzz/corpus/fuzz_gltf/* "$out/corpus-$target/"
    clang++ "${flags[@]}" fuzz/fuzz_gltf.cpp "${sources[@]}" "$out/tinygltf_impl.o" \
      -lOpenMeshCore -lfmt -ltbb -o "$out/fuzz_gltf"
    "$out/fuzz_gltf" -max_total_time="$secs" -max_len=65536 -rss_limit_mb=4096 "$out/corpus-$target"
    ;;
  *) echo "fuzz.sh: unknown target '$target' (mesh, gltf)" >&2; exit 2 ;;
esac
