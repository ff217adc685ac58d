#include "shade/shade_memory.h"

#include "core/memory_budget.h"

#include <algorithm>

namespace relief {

uint64_t estimate_shade_memory(const ShadeMemoryInputs& in) {
    const uint64_t frame_px = mul_sat(uint64_t(std::max<int64_t>(in.width, 0)), uint64_t(std::max<int64_t>(in.height, 0)));
    const uint64_t frame = mul_sat(frame_px, 16);  // RGBA float (ShadeResult::image)
    const uint64_t views = uint64_t(std::max(1, in.turntable_views));
    // The picture written: the frame (or the sheet of all views), its display-converted copy
    // and the quantized copy (up to 2 bytes x 4 channels), the linear output's own copy.
    const uint64_t picture = mul_sat(frame, views);
    uint64_t bytes = add_sat(frame, mul_sat(picture, 2));
    bytes = add_sat(bytes, mul_sat(mul_sat(frame_px, views), 8));
    if (in.linear_output) bytes = add_sat(bytes, picture);
    // Tile buffers per thread: depth, id, planar colour per sample, plus a row accumulator.
    bytes = add_sat(bytes, mul_sat(uint64_t(std::max(1, in.threads)), 256ull * 16 * (4 + 4 + 12) + 256 * 16));
    // The mesh: its arrays, MikkTSpace tangents per corner, the triangle setup and bins.
    bytes = add_sat(bytes, mul_sat(uint64_t(std::max<int64_t>(in.mesh_vertices, 0)), 2 * (12 + 12 + 8)));
    bytes = add_sat(bytes, mul_sat(uint64_t(std::max<int64_t>(in.mesh_triangles, 0)), 2 * 36 + 3 * 16 + 384));
    // Maps: the read (float + native copy) while the decoded texture is built beside it.
    for (const auto& m : in.maps) {
        bytes = add_sat(bytes, estimate_image_read_bytes(m.width, m.height, m.channels, 2));
        bytes = add_sat(bytes, mul_sat(mul_sat(uint64_t(std::max<int64_t>(m.width, 0)), uint64_t(std::max<int64_t>(m.height, 0))),
                                       uint64_t(std::max<int64_t>(m.decoded_channels, 1)) * 4));
    }
    return add_sat(bytes, kProcessBaselineBytes);
}

}  // namespace relief
