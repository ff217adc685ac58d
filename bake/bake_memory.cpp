#include "bake/bake_memory.h"

#include "core/memory_budget.h"

#include <algorithm>

namespace relief {

namespace {
// Bytes per element of what the stages keep (mesh/mesh.h, bake/ray_bake.cpp, jobs/bake_job.cpp).
constexpr uint64_t kMeshVertexBytes = 12 + 12 + 8 + 16;  // position, normal, uv, tangent (per corner at most)
constexpr uint64_t kMeshTriangleBytes = 3 * 12 + 3 * 16;  // position/uv/normal index triples, corner tangents
constexpr uint64_t kLowTriangleLayoutBytes = 512;         // prepared LowTri + tile bins (ray_bake.cpp UvLayout)
constexpr uint64_t kEmbreeTriangleBytes = 160;            // Embree's index copy + BVH nodes, measured upper bound
constexpr uint64_t kEmbreeVertexBytes = 16;
constexpr uint64_t kLoaderFactor = 2;                     // loading holds the parsed arrays and their sources
// mesh/mean_curvature.cpp: per position a summed normal (24), mixed area and accumulator (16),
// the cotangent method's vector (24) and the result (4); the result is kept for the bake.
constexpr uint64_t kVertexCurvatureBytes = 24 + 16 + 24 + 4;
}  // namespace

uint64_t estimate_bake_memory(const BakeMemoryInputs& in) {
    const uint64_t texels = mul_sat(uint64_t(std::max<int64_t>(in.width, 0)), uint64_t(std::max<int64_t>(in.height, 0)));
    // Result fields, floats: tangent 3, object 3, coverage 1, distance 1; texel state 1 byte,
    // and BakeFields' known/state bytes.
    uint64_t per_texel = (in.tangent ? 12 : 0) + (in.object ? 12 : 0) + (in.coverage ? 4 : 0) + (in.distance ? 4 : 0) + 3;
    if (in.record_texels) per_texel += 4 + 24 + 32;
    per_texel += 4 * uint64_t(std::max(in.hit_map_floats, 0));
    // Padding (bake/padding.cpp): a ring-distance array (4 bytes) and a working copy of the
    // widest field plus a weight (4 x 4 bytes).
    per_texel += 4 + 16;
    // Writing: each map being built holds its float image (up to 4 channels) and its
    // quantized copy (2 bytes per channel), plus the encoder's buffers (~1 byte per sample).
    const int concurrent = std::max(1, std::min(in.maps_written, in.write_threads));
    per_texel += uint64_t(concurrent) * (16 + 8 + 4);
    uint64_t bytes = mul_sat(texels, per_texel);
    // Meshes, loaded and prepared; the high poly also as Embree's scene.
    auto mesh = [](int64_t v, int64_t t) {
        return add_sat(mul_sat(uint64_t(std::max<int64_t>(v, 0)), kMeshVertexBytes * kLoaderFactor),
                       mul_sat(uint64_t(std::max<int64_t>(t, 0)), kMeshTriangleBytes * kLoaderFactor));
    };
    bytes = add_sat(bytes, mesh(in.low_vertices, in.low_triangles));
    bytes = add_sat(bytes, mul_sat(uint64_t(std::max<int64_t>(in.low_triangles, 0)), kLowTriangleLayoutBytes));
    bytes = add_sat(bytes, mesh(in.high_vertices, in.high_triangles));
    bytes = add_sat(bytes, add_sat(mul_sat(uint64_t(std::max<int64_t>(in.high_triangles, 0)), kEmbreeTriangleBytes),
                                   mul_sat(uint64_t(std::max<int64_t>(in.high_vertices, 0)), kEmbreeVertexBytes)));
    if (in.vertex_curvature)
        bytes = add_sat(bytes, mul_sat(uint64_t(std::max<int64_t>(in.high_vertices, 0)), kVertexCurvatureBytes));
    if (in.height_width > 0) {
        // The source read (float + native copy), one float channel of it, and the resampled or
        // differentiated heights and slopes at the map size (bake/height_to_normal.cpp).
        bytes = add_sat(bytes, estimate_image_read_bytes(in.height_width, in.height_height, in.height_channels, 2));
        bytes = add_sat(bytes, mul_sat(mul_sat(uint64_t(in.height_width), uint64_t(in.height_height)), 4));
        bytes = add_sat(bytes, mul_sat(texels, 4 + 4 + 12));
    }
    return add_sat(bytes, kProcessBaselineBytes);
}

}  // namespace relief
