#pragma once
// Baking a low poly whose UVs span UDIM tiles (mesh/udim.h): one bake per tile, each the
// bake of that tile's triangles moved into [0,1] (udim_tile_mesh), so every tile is an
// ordinary map with its own padding, against one scene of the high poly.
#include "bake/ray_bake.h"
#include "mesh/udim.h"

#include <functional>

namespace relief {

/// Bakes every tile of `layout` (udim_layout(low)) in ascending order and hands each
/// result to `done(tile, result)` before the next tile is baked (so only one tile's maps
/// are in memory). The ray distances are those of the whole low poly (default_ray_distances
/// of low and high, unless `settings` gives them), the same for every tile, so the tiles of
/// one surface meet without a step. `settings.progress` sees the whole job's fraction. A
/// cage must have the low poly's topology; each tile uses its triangles of it. Throws what
/// bake_from_high throws, naming the tile.
void bake_udim_tiles(const Mesh& low, const Mesh* cage, const Mesh& high, const EmbreeScene& scene,
                     const UdimLayout& layout, const BakeSettings& settings,
                     const std::function<void(int tile, BakeResult& result)>& done);

}  // namespace relief
