#pragma once
// A sculpt-like high poly generated in code: a uniformly subdivided sphere with cells
// pressed into its surface (a Voronoi pattern of shallow dents with sloped rims), so it has
// creases that run across its triangles, and vertex normals computed from its facets
// (angle-weighted, what a DCC shows). It stands for the meshes artists sculpt, where the
// truth a baker must reproduce is the shading of flat triangles with interpolated vertex
// normals, not a smooth surface behind them (docs/bake.md, "High-poly normal"). Used by the
// hit-evaluation tests and, at 4 million triangles, by the loader benchmarks.
#include "mesh/mesh.h"

namespace relief {

struct CreasedSculptOptions {
    int cells = 48;          ///< Voronoi cells over the sphere
    double depth = 0.03;     ///< how far a cell's floor lies below the unit sphere
    double rim = 0.06;       ///< width of the sloped rim around each floor, radians
};

/// The sphere from a cube with n x n quads per face (12 n^2 triangles, 6 n^2 + 2 vertices,
/// watertight), each vertex moved to radius 1 + h(direction):
///   h = -depth * min(1, (a2 - a1) / rim),
/// a1, a2 the angles to the nearest and second-nearest of `cells` fixed seed directions.
/// The floor of each cell (h = -depth) meets its rim in a crease, and neighbouring rims meet
/// in a ridge crease (a1 = a2). Vertex normals: compute_smooth_normals. No UVs.
/// Deterministic; about 1 s for n = 578 (4,009,008 triangles).
Mesh make_creased_sculpt(int n, const CreasedSculptOptions& options = {});

/// The surface height h(direction) of make_creased_sculpt, for tests.
double creased_sculpt_height(const DVec3& unit_dir, const CreasedSculptOptions& options = {});

}  // namespace relief
