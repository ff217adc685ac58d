// libFuzzer entry point for the glTF 2.0 reader (JSON .gltf and binary .glb): the parse
// function `relief info` and `relief bake` call through load_mesh. Any input must give a
// mesh or a relief::Error, never a crash, a hang or an allocation the input cannot justify.
// Build and run: scripts/fuzz.sh [seconds] gltf
#include "core/error.h"
#include "mesh/load.h"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    try {
        relief::MeshLoadReport rep;
        relief::MeshLoadOptions o;
        o.nthreads = 1;
        // External buffers resolve next to this name: a folder that holds no .bin files.
        const relief::Mesh m = relief::parse_gltf(bytes, "fuzz/input.gltf", o, &rep);
        relief::check_mesh_invariants(m);
    } catch (const relief::Error&) {
    }
    return 0;
}
