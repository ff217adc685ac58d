#pragma once
// The fuzz input as a file (relief's readers take paths): a per-process temporary whose
// extension is picked by the input's first byte, so every image reader OpenImageIO selects
// by extension is reached.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <unistd.h>

namespace relief::fuzz {

inline std::string input_file(const uint8_t* data, std::size_t size, const char* tag) {
    static const char* kExt[] = {".png", ".exr", ".tif", ".bmp", ".tga", ".hdr", ".jpg", ".pgm"};
    const char* ext = kExt[size ? data[0] % 8 : 0];
    const std::string path = "/tmp/relief-fuzz-" + std::string(tag) + "-" + std::to_string(::getpid()) + ext;
    if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
        if (size > 1) std::fwrite(data + 1, 1, size - 1, f);
        std::fclose(f);
    }
    return path;
}

}  // namespace relief::fuzz
