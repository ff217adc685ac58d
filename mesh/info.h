#pragma once
// What `relief info` reports about a mesh: counts, bounds, UV use and problems found.
#include "mesh/mesh.h"

#include <string>
#include <vector>

namespace relief {

struct MeshInfo {
    std::size_t vertices = 0;
    std::size_t triangles = 0;
    std::size_t uv_count = 0;
    std::size_t normal_count = 0;
    Bounds3 bounds;
    bool has_uvs = false;
    /// Fraction of the [0,1]^2 UV square covered by at least one triangle (texel centres
    /// of a `uv_resolution`^2 grid), and the fraction of covered texels covered twice or more.
    double uv_coverage = 0.0;
    double uv_overlap = 0.0;
    int uv_resolution = 0;
    std::size_t uv_outside_unit = 0;   ///< triangles with a UV outside [0,1]^2
    std::size_t uv_degenerate = 0;     ///< triangles with zero UV area (no tangent frame)
    std::size_t uv_mirrored = 0;       ///< triangles whose UV winding opposes the majority
    std::size_t boundary_edges = 0;    ///< edges used by one triangle
    std::size_t nonmanifold_edges = 0; ///< edges used by more than two triangles
    std::size_t uv_seam_edges = 0;     ///< interior edges whose two sides carry different UVs
    std::size_t isolated_vertices = 0;
    /// Names with their triangle counts, in the mesh's table order.
    struct NameCount {
        std::string name;
        std::size_t triangles = 0;
    };
    std::vector<NameCount> objects, groups, materials;
    bool has_tangents = false;          ///< the file stores tangent frames (glTF TANGENT)
    /// UDIM tiles (mesh/udim.h) when the UVs lie in more tiles than 1001 (empty when all
    /// are in [0,1]^2): per tile its
    /// triangles, the fraction of the tile covered and of covered texels covered twice
    /// (same grid as uv_coverage).
    struct Tile {
        int number = 0;
        std::size_t triangles = 0;
        double coverage = 0.0, overlap = 0.0;
    };
    std::vector<Tile> udim_tiles;
    std::string udim_problem;           ///< why the UVs are not a UDIM layout ("" if they are)
    std::vector<std::string> problems; ///< human-readable, one per kind of problem found
};

/// Analyses a mesh; `uv_resolution` is the grid for coverage and overlap.
MeshInfo analyze_mesh(const Mesh& mesh, int uv_resolution = 512);

}  // namespace relief
