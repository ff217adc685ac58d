#pragma once
// Which high-poly triangles lie on a smooth surface their vertex normals describe (where a
// PN patch is more exact than the flat triangle) and which lie at or next to a crease, where
// vertex normals averaged across the crease describe no surface and the artist's shading is
// the flat triangle with interpolated normals. The `auto` hit evaluation (bake/ray_bake.h)
// uses PN on the first kind and flat on the second.
//
// The test is how closely the vertex normals follow the facets around each vertex: at a
// vertex v with normal N, every adjacent facet f deviates from N by an angle a_f; v is
// smooth when max_f a_f <= max_deviation_deg, and a triangle is smooth when its three
// vertices are. A fine tessellation of a smooth surface has small fans everywhere (the
// 388,800-triangle bumpy sphere: all triangles within 2 degrees), a crease puts the facets
// on its two sides far from the averaged normal (the creased sculpt's cell rims: 10-30
// degrees). Measured (docs/bake.md, "auto"): with 2 degrees, auto equals pn on the bumpy
// sphere and stays within 0.0016-0.0031 degrees (mean) of flat on the creased sculpts. A
// *coarse* tessellation of a smooth surface (a 16 x 8 sphere) has large fans too, so auto
// evaluates it flat: choose pn for those explicitly.
//
// (A scale-free variant was tried first: v smooth when its facets deviate alike, min a_f >=
// 0.35 max a_f. It keeps coarse smooth meshes on PN, but it also keeps most crease fans on
// PN, whose facets on each side deviate alike, and left auto 0.3-3.5 degrees (mean) from
// flat on the sculpts.)
#include "mesh/mesh.h"

#include <cstdint>
#include <vector>

namespace relief {

struct SmoothTriangleRule {
    double max_deviation_deg = 2.0;  ///< smooth vertex: every adjacent facet within this of its normal
};

/// One flag per triangle of `mesh` (which needs normals): 1 = smooth (PN), 0 = crease (flat).
/// A vertex is a normal index (corners sharing one share the normal; a hard edge gives a
/// position several vertices).
std::vector<uint8_t> smooth_triangles(const Mesh& mesh, const SmoothTriangleRule& rule = {}, int nthreads = 0);

}  // namespace relief
