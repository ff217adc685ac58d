#include <fmt/format.h>

#include "bake/udim_bake.h"

#include "core/error.h"
#include "mesh/tangent_frames.h"

namespace relief {

void bake_udim_tiles(const Mesh& low, const Mesh* cage, const Mesh& high, const EmbreeScene& scene,
                     const UdimLayout& layout, const BakeSettings& settings,
                     const std::function<void(int tile, BakeResult& result)>& done) {
    check_bake_inputs(low, cage, settings);
    BakeSettings s = settings;
    const RayDistances d = default_ray_distances(low, high);
    if (s.front_world < 0.0) s.front_world = d.front;
    if (s.back_world < 0.0) s.back_world = d.back;
    // The whole mesh's tangent frames, computed once (udim_tile_mesh would per tile).
    Mesh framed = low;
    if (!framed.has_tangents()) framed.tangents = compute_mikktspace_tangents(low);
    const std::size_t n = layout.tiles.size();
    for (std::size_t i = 0; i < n; ++i) {
        const int tile = layout.tiles[i];
        std::vector<uint32_t> tris;
        for (std::size_t t = 0; t < layout.tile_of_triangle.size(); ++t)
            if (layout.tile_of_triangle[t] == tile) tris.push_back(static_cast<uint32_t>(t));
        const Mesh tile_low = udim_tile_mesh(framed, layout, tile);
        Mesh tile_cage;
        if (cage) tile_cage = subset_mesh(*cage, tris);
        if (settings.progress)
            s.progress = [&settings, i, n](double f) { settings.progress((double(i) + f) / double(n)); };
        BakeResult r;
        try {
            r = bake_from_high(tile_low, cage ? &tile_cage : nullptr, high, scene, s);
        } catch (const Error& e) {
            throw Error(fmt::format("UDIM tile {}: {}", tile, e.what()), e.kind());
        }
        done(tile, r);
    }
}

}  // namespace relief
