#pragma once
// The project's triangle mesh: flat arrays, with UVs and normals indexed per corner, as in
// OBJ, so UV seams and hard edges survive (two corners at one position may carry
// different UVs or normals).
#include "core/math.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace relief {

using Tri = std::array<uint32_t, 3>;

/// A labelling of a mesh's triangles by name: OBJ objects (`o`), groups (`g`) or materials
/// (`usemtl`); glTF nodes, meshes or materials; one object named after the file for PLY,
/// OFF and STL. A small table of distinct names in order of first use and one index per
/// triangle, so consumers (relief info, ID maps, matching low- and high-poly parts by
/// name) look a triangle's name up in O(1) and iterate the names once.
struct TriangleNames {
    std::vector<std::string> names;
    /// One index into `names` per triangle; empty when every triangle has names[0] (the
    /// common single-object case costs no per-triangle memory).
    std::vector<uint32_t> of_triangle;

    bool empty() const { return names.empty(); }
    uint32_t index(std::size_t tri) const { return of_triangle.empty() ? 0 : of_triangle[tri]; }
    /// The triangle's name ("" when the table is empty).
    const std::string& name(std::size_t tri) const;
    /// Triangles per name, indexed like `names`.
    std::vector<std::size_t> counts(std::size_t triangle_count) const;
    /// A table with one name for every triangle.
    static TriangleNames single(std::string n) { TriangleNames t; t.names.push_back(std::move(n)); return t; }
};

struct Mesh {
    std::vector<Vec3> positions;
    std::vector<Tri> triangles;  ///< indices into positions, counter-clockwise front faces

    std::vector<Vec2> uvs;       ///< optional; (0,0) is the bottom-left of the texture (OBJ)
    std::vector<Tri> uv_tris;    ///< empty, or one per triangle, indices into uvs

    std::vector<Vec3> normals;   ///< optional unit normals
    std::vector<Tri> normal_tris;  ///< empty, or one per triangle, indices into normals

    /// Optional per-corner tangent frames stored in the file (glTF TANGENT), indexed
    /// 3 * triangle + corner: xyz unit tangent, w = +-1 bitangent sign (bitangent =
    /// w cross(N, T)). Empty when the file has none; then the bake uses MikkTSpace
    /// (mesh/tangent_frames.h, mesh_tangents()).
    std::vector<Vec4> tangents;

    /// Names per triangle (see TriangleNames). Empty tables mean "not named" (meshes built
    /// in code); the loaders always fill all three.
    TriangleNames objects, groups, materials;
    /// The mesh file each triangle came from (its stem: "statue" for dir/statue.obj), for
    /// ID maps by file of a high poly merged from several (mesh/merge.h fills it; empty for
    /// meshes built in code or loaded by load_mesh alone).
    TriangleNames files;

    std::string name;  ///< file path or asset name, for messages

    std::size_t triangle_count() const { return triangles.size(); }
    std::size_t vertex_count() const { return positions.size(); }
    bool has_uvs() const { return !uv_tris.empty(); }
    bool has_normals() const { return !normal_tris.empty(); }
    bool has_tangents() const { return !tangents.empty(); }

    Vec3 position(std::size_t tri, int corner) const { return positions[triangles[tri][corner]]; }
    Vec2 uv(std::size_t tri, int corner) const { return uvs[uv_tris[tri][corner]]; }
    Vec3 normal(std::size_t tri, int corner) const { return normals[normal_tris[tri][corner]]; }

    /// Geometric (face) normal of a triangle, unnormalized: twice its area in length.
    Vec3 face_normal_area(std::size_t tri) const {
        const Vec3 a = position(tri, 0), b = position(tri, 1), c = position(tri, 2);
        return glm::cross(b - a, c - a);
    }
    Bounds3 bounds() const {
        Bounds3 b;
        for (const Vec3& p : positions) b.add(p);
        return b;
    }
};

/// Sets normals to angle-weighted smooth normals (Thürmer & Wüthrich 1998): each corner's
/// face normal weighted by the corner angle, summed per position. Replaces any normals.
void compute_smooth_normals(Mesh& mesh);

/// Checks the invariants the stages rely on (index ranges, array sizes, finite values,
/// name tables and stored tangents sized to the triangles) and throws relief::Error naming
/// the mesh and the first offending element.
void check_mesh_invariants(const Mesh& mesh);

/// Keeps the triangles whose `keep` entry is non-zero (keep.size() == triangle count), in
/// order, with their UV, normal and tangent corners and their names; vertex, UV and normal
/// arrays are left as they are (unreferenced entries are harmless). Name tables keep all
/// their names.
void keep_triangles(Mesh& mesh, const std::vector<uint8_t>& keep);

/// A new mesh of the listed triangles of `mesh`, in that order, with only the vertices,
/// UVs and normals they use (renumbered in order of first use, so two meshes of the same
/// topology give subsets of the same topology), their stored tangents and their names
/// (all name tables kept whole).
Mesh subset_mesh(const Mesh& mesh, const std::vector<uint32_t>& triangles);

/// The file name without folders and extension ("out/hero_high.obj" -> "hero_high"): the
/// object name of a format that has no objects.
std::string mesh_stem(const std::string& path);

}  // namespace relief
