#include <fmt/format.h>  // before any OpenImageIO header (debian-deps.md, trap D)

#include "shade/udim_atlas.h"

#include "core/error.h"
#include "core/image_io.h"
#include "mesh/tangent_frames.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace relief {

UdimAtlas read_udim_atlas(const std::string& pattern, const UdimLayout& layout) {
    if (layout.tiles.empty()) throw Error(pattern + ": no UDIM tiles to read", ErrorKind::Usage);
    UdimAtlas a;
    const int n = static_cast<int>(layout.tiles.size());
    a.cols = static_cast<int>(std::ceil(std::sqrt(double(n))));
    a.rows = (n + a.cols - 1) / a.cols;
    for (int i = 0; i < n; ++i) {
        const int tile = layout.tiles[static_cast<std::size_t>(i)];
        const std::string file = expand_udim_pattern(pattern, tile);
        std::error_code ec;
        if (!std::filesystem::exists(file, ec))
            throw Error(fmt::format("{}: UDIM tile {} of the tile set {} is missing (the mesh has triangles there)", file,
                                    tile, pattern));
        const Image img = read_image(file);
        if (i == 0) {
            a.tile_width = img.width;
            a.tile_height = img.height;
            if (int64_t(a.cols) * a.rows * img.width * img.height > (int64_t(1) << 31))
                throw Error(fmt::format("{}: {} UDIM tiles of {}x{} texels are more than the preview holds (2^31 texels)",
                                        pattern, n, img.width, img.height));
            a.image.width = a.cols * img.width;
            a.image.height = a.rows * img.height;
            a.image.channels = img.channels;
            a.image.pixels.assign(std::size_t(a.image.width) * a.image.height * img.channels, 0.0f);
            a.image.attributes = img.attributes;
        } else if (img.width != a.tile_width || img.height != a.tile_height || img.channels != a.image.channels) {
            throw Error(fmt::format("{}: {}x{} texels with {} channels, but UDIM tile {} ({}) has {}x{} with {}; the tiles "
                                    "of a set must match", file, img.width, img.height, img.channels, layout.tiles[0],
                                    a.files[0], a.tile_width, a.tile_height, a.image.channels));
        }
        const int col = i % a.cols, row = i / a.cols;
        for (int y = 0; y < img.height; ++y) {
            const float* src = img.pixels.data() + std::size_t(y) * img.width * img.channels;
            float* dst = a.image.pixels.data() +
                         ((std::size_t(row) * a.tile_height + y) * a.image.width + std::size_t(col) * a.tile_width) *
                             img.channels;
            std::copy(src, src + std::size_t(img.width) * img.channels, dst);
        }
        a.tiles.push_back(tile);
        a.files.push_back(file);
    }
    // Slots no tile uses hold a copy of the first tile (read only by bilinear lookups at a
    // neighbour's edge): zeros would decode to no normal at all.
    for (int slot = n; slot < a.cols * a.rows; ++slot) {
        const int col = slot % a.cols, row = slot / a.cols;
        for (int y = 0; y < a.tile_height; ++y) {
            const float* src = a.image.pixels.data() + std::size_t(y) * a.image.width * a.image.channels;
            float* dst = a.image.pixels.data() +
                         ((std::size_t(row) * a.tile_height + y) * a.image.width + std::size_t(col) * a.tile_width) *
                             a.image.channels;
            std::copy(src, src + std::size_t(a.tile_width) * a.image.channels, dst);
        }
    }
    return a;
}

Mesh mesh_in_atlas(const Mesh& mesh, const UdimLayout& layout, const UdimAtlas& atlas) {
    Mesh m = mesh;
    // The frames of the mesh with its own UVs (what the bake used), kept as stored tangents:
    // MikkTSpace on the atlas UVs would not weld corners that two tiles share.
    if (mesh.has_normals()) m.tangents = mesh_tangents(mesh);
    m.uvs.clear();
    m.uv_tris.assign(mesh.triangle_count(), Tri{});
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        const int tile = layout.tile_of_triangle[t];
        const auto it = std::find(atlas.tiles.begin(), atlas.tiles.end(), tile);
        if (it == atlas.tiles.end())
            throw Error(fmt::format("{}: UDIM tile {} is not in the tile set", mesh.name, tile), ErrorKind::Internal);
        const int slot = static_cast<int>(it - atlas.tiles.begin());
        const int col = slot % atlas.cols, row = slot / atlas.cols;
        // v = 0 is the bottom of a tile; the atlas's row 0 is at the top.
        const float u0 = float(udim_u_index(tile)), v0 = float(udim_v_index(tile));
        for (int k = 0; k < 3; ++k) {
            const Vec2 uv = mesh.uv(t, k) - Vec2(u0, v0);
            m.uv_tris[t][k] = static_cast<uint32_t>(m.uvs.size());
            m.uvs.push_back(Vec2((float(col) + uv.x) / float(atlas.cols), (float(atlas.rows - 1 - row) + uv.y) / float(atlas.rows)));
        }
    }
    return m;
}

}  // namespace relief
