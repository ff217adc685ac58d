#pragma once
// A UDIM tile set (mesh/udim.h) read back for the preview: the tiles a mesh's UVs occupy,
// read from a file pattern with <UDIM> or <UVTILE>, packed side by side into one texture,
// and a copy of the mesh whose UVs point into it, so the renderer samples each triangle's
// own tile. The packing uses only the tiles the mesh holds (a near-square grid of them, in
// tile order), so a sparse layout (1001 and 1091) costs two tiles, not a hundred.
// Bilinear lookups within half a texel of a tile's edge read the neighbouring tile's
// border texels; baked tiles are padded there (relief bake's --padding), so islands that
// keep off their tile's edge by a texel or more are unaffected.
#include "core/image.h"
#include "mesh/mesh.h"
#include "mesh/udim.h"

#include <string>
#include <vector>

namespace relief {

struct UdimAtlas {
    Image image;               ///< cols x rows tiles of tile_width x tile_height texels
    int cols = 0, rows = 0;
    int tile_width = 0, tile_height = 0;
    std::vector<int> tiles;    ///< tile number of each slot, slot = row * cols + col (row 0 at the top)
    std::vector<std::string> files;  ///< the file each slot was read from
};

/// Reads every tile of `layout` from `pattern` (expand_udim_pattern) into an atlas. Throws
/// relief::Error naming the file that is missing or unreadable, a tile whose size or
/// channel count differs from the first one's, or a total above 2^31 texels.
UdimAtlas read_udim_atlas(const std::string& pattern, const UdimLayout& layout);

/// `mesh` with each triangle's UVs moved from its tile into its slot of `atlas` (UVs are
/// made per corner, since one UV on a tile border may belong to two tiles), and the tangent
/// frames of the mesh with its own UVs kept as its stored tangents (mesh_tangents).
Mesh mesh_in_atlas(const Mesh& mesh, const UdimLayout& layout, const UdimAtlas& atlas);

}  // namespace relief
