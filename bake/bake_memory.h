#pragma once
// What a bake will hold at its peak, estimated before it allocates (core/memory_budget.h
// checks it against --max-memory). Each term is a buffer the bake really allocates (the
// constants say which); the estimate is meant to be an upper bound within ~2x of the measured
// peak (tests/memory_estimate_test.cpp measures bakes against it).
#include <cstdint>

namespace relief {

struct BakeMemoryInputs {
    int64_t width = 0, height = 0;  ///< map size, texels
    int samples = 1;                ///< N (N x N per texel): per tile only, so barely counted
    /// Result fields filled (BakeSettings::want_*), and the record_texels arrays.
    bool tangent = true, object = true, coverage = false, distance = false, record_texels = false;
    /// The maps around a hit (bake/ray_bake.h BakeResult): floats per texel of the fields
    /// they fill (ao 1, bent-normal 3, thickness 1, curvature 1, position and world-position
    /// 3 together, ids 1), and whether the high poly's per-vertex mean curvature is computed.
    int hit_map_floats = 0;
    bool vertex_curvature = false;
    int maps_written = 1;      ///< files written (they are built and encoded concurrently)
    int write_threads = 1;     ///< how many maps are built at once (min(maps, threads))
    int64_t low_vertices = 0, low_triangles = 0;
    int64_t high_vertices = 0, high_triangles = 0;  ///< 0 for a height-map bake
    /// A height-map bake: the source image (read as float plus a native copy) and its
    /// resampling to width x height.
    int64_t height_width = 0, height_height = 0, height_channels = 0;
};

/// Peak bytes, including core's kProcessBaselineBytes.
uint64_t estimate_bake_memory(const BakeMemoryInputs& in);

}  // namespace relief
