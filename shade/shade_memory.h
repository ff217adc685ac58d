#pragma once
// What a render will hold at its peak, estimated before it allocates (core/memory_budget.h
// checks it against --max-memory). The renderer works in tiles of at most 256 x 16 samples per
// thread (shade/renderer.cpp), so supersampling costs time, not memory: the frame is what
// grows, and a turntable keeps every frame in its contact sheet.
#include <cstdint>
#include <vector>

namespace relief {

struct ShadeMemoryInputs {
    int64_t width = 0, height = 0;  ///< pixels of one frame
    int supersampling = 1;          ///< ss (ss^2 samples per pixel), per tile only
    int threads = 1;
    int turntable_views = 0;        ///< 0: one frame
    bool linear_output = false;     ///< also written in scene-linear float
    int64_t mesh_vertices = 0, mesh_triangles = 0;  ///< 0 for the texture-space preview
    struct Map {
        int64_t width = 0, height = 0, channels = 0;  ///< as stored in its file
        int64_t decoded_channels = 3;                  ///< what the texture keeps (normals 3, cosine 5, ...)
    };
    std::vector<Map> maps;
};

/// Peak bytes, including core's kProcessBaselineBytes.
uint64_t estimate_shade_memory(const ShadeMemoryInputs& in);

}  // namespace relief
