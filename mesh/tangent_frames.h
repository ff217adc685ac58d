#pragma once
// Tangent frames for tangent-space normal maps.
//
// (a) MikkTSpace-compatible per-corner tangents, written from Mikkelsen's specification
//     (M. Mikkelsen, "Simulation of Wrinkled Surfaces Revisited", 2008; mikktspace.h):
//     corners are welded by (position, normal, UV) value; per-triangle tangents from UV
//     derivatives are projected into each corner's normal plane and summed, weighted by the
//     corner angle, over the group of triangles around the welded vertex that share the
//     vertex through welded edges and the same UV orientation. Shared corners get identical
//     tangents; degenerate-UV triangles take their neighbours' tangent (never NaN);
//     mirrored UVs give sign -1.
// (b) The seed's normal-only frame (digest 5.3, section 10.7): tangent and bitangent from
//     the normal alone, written with s = sqrt(Nx^2 + Ny^2) so it stays accurate in float
//     near Nz = +-1, with the sign chosen so it is a rotation (det +1), not a mirror.
#include "mesh/mesh.h"

#include <vector>

namespace relief {

/// Per-corner tangent: xyz unit tangent orthogonal to the corner normal, w = handedness
/// sign (+1 or -1) so that bitangent = w * cross(N, T).
using Tangent = Vec4;

/// MikkTSpace-compatible tangents, one per corner, indexed 3 * triangle + corner.
/// Requires UVs and unit normals (throws relief::Error naming the mesh, or the mesh and
/// face for a non-finite UV or normal). Welded corners (equal position, normal and UV) of
/// one group get bit-identical tangents; the result follows the reference implementation's
/// rules and float operation order (tangent_frames.cpp lists the steps). A corner that no
/// group of usable triangles reaches gets normal_only_frame(n).t with sign +1 (the
/// reference would emit (1, 0, 0), sign -1); never NaN or Inf.
std::vector<Tangent> compute_mikktspace_tangents(const Mesh& mesh);

/// The mesh's tangent frames for tangent-space maps: the ones its file stores
/// (Mesh::tangents, glTF TANGENT) when present, else compute_mikktspace_tangents(mesh) (what
/// the glTF specification prescribes when a file stores none).
std::vector<Tangent> mesh_tangents(const Mesh& mesh);

/// An orthonormal frame; columns of the object_from_tangent rotation.
struct Frame {
    Vec3 t, b, n;
    /// Object-space direction -> frame coordinates (x along t, y along b, z along n).
    Vec3 to_local(const Vec3& v) const { return Vec3(glm::dot(v, t), glm::dot(v, b), glm::dot(v, n)); }
    /// Frame coordinates -> object-space direction.
    Vec3 to_world(const Vec3& v) const { return v.x * t + v.y * b + v.z * n; }
};

/// The seed's normal-only frame for a unit normal n:
///   t = (-n.y, n.x, 0) / s,  b = (-n.z n.x / s, -n.z n.y / s, s),  s = sqrt(n.x^2 + n.y^2)
/// (digest 5.3 with L'_x = (L_y N_x - L_x N_y) / s, a proper rotation). When s is below
/// kNormalOnlyPoleEpsilon the azimuth is undefined and the fixed fallback
/// t = (1, 0, 0), b = cross(n, t) is used (continuous with the regular frame for n -> +-z
/// from the side x = 0, y < 0, where the regular t is (1, 0, 0) too),
/// with t made orthogonal to n (t = normalize((1,0,0) - n.x n): a change below 1e-6 there,
/// none at exactly +-z). b has the length of n; for unit n the frame is orthonormal, det +1.
Frame normal_only_frame(const Vec3& n);
constexpr float kNormalOnlyPoleEpsilon = 1e-6f;

/// True if the normal-only frame at n used the pole fallback.
inline bool normal_only_frame_is_singular(const Vec3& n) {
    return std::sqrt(n.x * n.x + n.y * n.y) < kNormalOnlyPoleEpsilon;
}

}  // namespace relief
