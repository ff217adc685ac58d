#pragma once
// UDIM tiles: UV space cut into unit squares numbered as Mari and Blender number them,
//   tile = 1001 + u_index + 10 v_index,  u_index = floor(u) in 0..9, v_index = floor(v) >= 0,
// so [0,1]^2 is 1001, [1,2] x [0,1] is 1002 and [0,1] x [1,2] is 1011. One texture per tile
// that holds any triangle; a file name pattern says where each goes: `<UDIM>` becomes the
// number (hero_normal.<UDIM>.png -> hero_normal.1002.png) and `<UVTILE>` becomes
// u<u_index+1>_v<v_index+1> (Blender's and Mari's 1-based form: 1001 -> u1_v1).
//
// A triangle belongs to the tile whose closed square holds its three UVs (to 1e-6, so
// corners on a tile's border, as UV layouts put them, are inside); a triangle spanning two
// tiles or lying outside u in [0, 10), v >= 0 is an error naming it. Each tile bakes like a
// [0,1] map of its own triangles moved into [0,1] (udim_tile_mesh); padding stays inside
// the tile's own image.
#include "mesh/mesh.h"

#include <string>
#include <vector>

namespace relief {

/// 1001 + u + 10 v (u in 0..9, v >= 0).
int udim_number(int u_index, int v_index);
int udim_u_index(int tile);  ///< (tile - 1001) % 10
int udim_v_index(int tile);  ///< (tile - 1001) / 10

/// Slack with which a UV on a tile's border still counts as inside the tile.
constexpr double kUdimTolerance = 1e-6;

struct UdimLayout {
    std::vector<int> tiles;               ///< tile numbers that hold triangles, ascending
    std::vector<std::size_t> triangles;   ///< triangles per tile (like `tiles`)
    std::vector<int> tile_of_triangle;    ///< per triangle of the mesh, its tile number
    bool single_unit_tile() const { return tiles.size() == 1 && tiles[0] == 1001; }
};

/// The tiles a mesh's triangles occupy. Throws relief::Error naming the mesh and the first
/// triangle (1-based, with its UVs) that spans tiles or lies outside the UDIM range, or the
/// mesh when it has no UVs.
UdimLayout udim_layout(const Mesh& mesh);

/// The triangles of `tile`, in order, as a mesh of their own (subset_mesh) with their UVs
/// moved into [0,1] (u - u_index, v - v_index). The tangent frames are those of the whole
/// mesh (its stored tangents, else MikkTSpace computed on the whole mesh with its UDIM UVs,
/// which is what a renderer of the whole mesh uses) kept as stored tangents, so a tile's
/// map decodes seamlessly against its neighbours. Throws if the tile holds no triangle.
Mesh udim_tile_mesh(const Mesh& mesh, const UdimLayout& layout, int tile);

/// The existing files a pattern names, any tile, in tile order (for up-to-date keys and
/// listings; empty when the folder cannot be read).
std::vector<std::string> udim_files_matching(const std::string& pattern);

/// True if `pattern` holds <UDIM> or <UVTILE>.
bool has_udim_token(const std::string& pattern);
/// `pattern` with every <UDIM> replaced by the tile number and every <UVTILE> by
/// u<u+1>_v<v+1>.
std::string expand_udim_pattern(const std::string& pattern, int tile);

}  // namespace relief
