#pragma once
// Per-vertex mean curvature of a triangle mesh, signed: H = (k1 + k2) / 2 in 1 / world
// units, positive where the surface bulges towards its normals (convex: a sphere of radius
// r with outward normals has H = 1/r everywhere), negative in hollows. The bake's curvature
// map interpolates it at each hit (docs/maps.md, "curvature").
//
// Two estimators, measured against the sphere and the torus in tests/map_validation_test.cpp
// (CurvatureValidation):
//
//   divergence  (default) the mean curvature is half the surface divergence of the unit
//               normal field, H = div_S(n) / 2. On each triangle the vertex normals are
//               interpolated linearly, n(c) = sum c_i n_i, whose divergence in the
//               triangle's plane is exact and constant: div = sum_i grad(c_i) . n_i, with
//               grad(c_i) = (g x e_i) / (2 A) (g the unit face normal, e_i the edge opposite
//               corner i, A the area). A vertex takes the mean of its triangles' values,
//               weighted by its mixed Voronoi area in each (Meyer, Desbrun, Schroeder, Barr,
//               "Discrete Differential-Geometry Operators for Triangulated 2-Manifolds",
//               2003, section 3.3). This is the derivative of the normal field the bake
//               shades with (a first derivative of normals, like Rusinkiewicz's 2004
//               per-face fit, of which it is the trace), so the curvature map agrees with
//               the normal map, and it is not the second difference of positions that
//               makes the cotangent formula noisy on irregular meshes.
//   cotangent   Meyer et al.'s mean-curvature normal K = (1 / 2 A_mixed) sum_j (cot a_ij +
//               cot b_ij)(x_i - x_j) = 2 H n, and H = K . n / 2 with n the vertex normal:
//               from positions only (faceted meshes), but second-order, sensitive to
//               obtuse and sliver triangles, and wrong on open boundaries.
//
// Vertex normals for both: the normalized mean of the corner normals at each position
// (the mesh's own normals where it is smooth; averaged across hard edges, so a crease reads
// as the curvature of a one-triangle bevel instead of vanishing).
#include "mesh/mesh.h"

#include <optional>
#include <string_view>
#include <vector>

namespace relief {

enum class CurvatureMethod { Divergence, Cotangent };
std::string_view to_string(CurvatureMethod m);
std::optional<CurvatureMethod> parse_curvature_method(std::string_view s);
std::vector<CurvatureMethod> all_curvature_methods();

/// Mean curvature per entry of mesh.positions (0 at positions no triangle uses). Needs
/// normals (throws relief::Error naming the mesh otherwise). Deterministic for any thread
/// count.
std::vector<float> vertex_mean_curvature(const Mesh& mesh, CurvatureMethod method = CurvatureMethod::Divergence,
                                         int nthreads = 0);

}  // namespace relief
