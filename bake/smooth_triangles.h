#pragma once
// Which high-poly triangles lie on a smooth surface their vertex normals describe (where a
// PN patch is more exact than the flat triangle) and which lie at a crease, where vertex
// normals averaged across the crease describe no surface and the artist's shading is the
// flat triangle with interpolated normals. The `auto` hit evaluation (bake/ray_bake.h) uses
// PN on the first kind and flat on the second.
//
// The test is how consistently the vertex normals follow the facets around each vertex. At
// a vertex v with normal N, every adjacent facet f deviates from N by an angle a_f. On a
// tessellation of a smooth surface the facets around v deviate alike (a_min / a_max near 1
// on regular meshes, the fan turning evenly), however coarse; next to a crease the facets
// on the crease's two sides deviate unlike (some almost 0, others by half the crease angle).
// v is smooth when a_max <= flat_deg (a nearly flat fan, where PN and flat agree anyway) or
// a_min >= consistency * a_max; a triangle is smooth when its three vertices are.
#include "mesh/mesh.h"

#include <cstdint>
#include <vector>

namespace relief {

struct SmoothTriangleRule {
    double flat_deg = 0.5;      ///< fans within this of their normal count as smooth
    double consistency = 0.35;  ///< smooth: a_min >= consistency * a_max
};

/// One flag per triangle of `mesh` (which needs normals): 1 = smooth (PN), 0 = crease (flat).
/// Vertices are positions; a corner's normal is its own (hard edges give a vertex several).
std::vector<uint8_t> smooth_triangles(const Mesh& mesh, const SmoothTriangleRule& rule = {}, int nthreads = 0);

}  // namespace relief
