// The one translation unit that compiles TinyGLTF's implementation (Debian's libtinygltf-dev
// 2.7 ships it as a header that needs TINYGLTF_IMPLEMENTATION in exactly one file; relief
// compiles it itself instead of linking Debian's libtinygltf.so so these switches apply,
// mesh/tinygltf_config.h):
//   - no image decoding or writing (no stb_image): relief reads only geometry, and image
//     decoders are the part of a loader hostile files attack first;
//   - no external image files read at all;
//   - no default file-system callbacks: mesh/gltf_reader.cpp installs its own, which read
//     only regular files (a buffer URI naming /dev/zero must not read forever);
//   - JSON through nlohmann-json (the Debian build's default).
// Third-party code: compiled without relief's warning flags (CMakeLists.txt).
#define TINYGLTF_IMPLEMENTATION
#include "mesh/tinygltf_config.h"
