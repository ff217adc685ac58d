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
    # Seed: a quad (POSITION, TEXCOORD_0, 16-bit indices) with its buffer in a data: URI;
    # the fuzzer mutates the JSON (and the GLB it finds by flipping the magic).
    cat > "$out/corpus-$target/quad.gltf" <<'JSON'
{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
 "nodes":[{"name":"quad_low","mesh":0,"translation":[1,0,0]}],
 "meshes":[{"name":"quad","primitives":[{"attributes":{"POSITION":0,"TEXCOORD_0":1},"indices":2,"material":0}]}],
 "materials":[{"name":"steel"}],
 "accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
  {"bufferView":1,"componentType":5126,"count":4,"type":"VEC2"},
  {"bufferView":2,"componentType":5123,"count":6,"type":"SCALAR"}],
 "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":32},
  {"buffer":0,"byteOffset":80,"byteLength":12}],
 "buffers":[{"byteLength":94,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAACAPwAAgD8AAAAAAAAAAAAAgD8AAAAAAAAAAAAAgD8AAIA/AACAPwAAgD8AAAAAAAAAAAAAAAAAAAEAAgAAAAIAAwAAAA=="}]}
JSON
    clang++ "${flags[@]}" fuzz/fuzz_gltf.cpp "${sources[@]}" "$out/tinygltf_impl.o" \
      -lOpenMeshCore -lfmt -ltbb -o "$out/fuzz_gltf"
    "$out/fuzz_gltf" -max_total_time="$secs" -max_len=65536 -rss_limit_mb=4096 "$out/corpus-$target"
    ;;
  *) echo "fuzz.sh: unknown target '$target' (mesh, gltf)" >&2; exit 2 ;;
esac
