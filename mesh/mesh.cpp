#include <fmt/format.h>

#include "mesh/mesh.h"

#include "core/error.h"

#include <cmath>
#include <filesystem>

namespace relief {

const std::string& TriangleNames::name(std::size_t tri) const {
    static const std::string kNone;
    return names.empty() ? kNone : names[index(tri)];
}

std::vector<std::size_t> TriangleNames::counts(std::size_t triangle_count) const {
    std::vector<std::size_t> c(names.size(), 0);
    if (names.empty()) return c;
    if (of_triangle.empty()) {
        c[0] = triangle_count;
    } else {
        for (uint32_t i : of_triangle) ++c[i];
    }
    return c;
}

Mesh subset_mesh(const Mesh& mesh, const std::vector<uint32_t>& triangles) {
    Mesh out;
    out.name = mesh.name;
    auto remap = [](const std::vector<Tri>& tris, std::size_t count, const std::vector<uint32_t>& list,
                    std::vector<Tri>& out_tris, std::vector<uint32_t>& order) {
        std::vector<uint32_t> to(count, UINT32_MAX);
        out_tris.resize(list.size());
        for (std::size_t i = 0; i < list.size(); ++i)
            for (int k = 0; k < 3; ++k) {
                const uint32_t v = tris[list[i]][k];
                if (to[v] == UINT32_MAX) {
                    to[v] = static_cast<uint32_t>(order.size());
                    order.push_back(v);
                }
                out_tris[i][k] = to[v];
            }
    };
    for (uint32_t t : triangles)
        if (t >= mesh.triangles.size())
            throw Error(fmt::format("{}: subset_mesh: triangle {} out of range", mesh.name, t + 1), ErrorKind::Internal);
    std::vector<uint32_t> order;
    remap(mesh.triangles, mesh.positions.size(), triangles, out.triangles, order);
    for (uint32_t v : order) out.positions.push_back(mesh.positions[v]);
    if (mesh.has_uvs()) {
        order.clear();
        remap(mesh.uv_tris, mesh.uvs.size(), triangles, out.uv_tris, order);
        for (uint32_t v : order) out.uvs.push_back(mesh.uvs[v]);
    }
    if (mesh.has_normals()) {
        order.clear();
        remap(mesh.normal_tris, mesh.normals.size(), triangles, out.normal_tris, order);
        for (uint32_t v : order) out.normals.push_back(mesh.normals[v]);
    }
    if (mesh.has_tangents())
        for (uint32_t t : triangles)
            for (int k = 0; k < 3; ++k) out.tangents.push_back(mesh.tangents[3 * std::size_t(t) + k]);
    const TriangleNames* from[4] = {&mesh.objects, &mesh.groups, &mesh.materials, &mesh.files};
    TriangleNames* to[4] = {&out.objects, &out.groups, &out.materials, &out.files};
    for (int i = 0; i < 4; ++i) {
        to[i]->names = from[i]->names;
        if (!from[i]->of_triangle.empty())
            for (uint32_t t : triangles) to[i]->of_triangle.push_back(from[i]->of_triangle[t]);
    }
    return out;
}

std::string mesh_stem(const std::string& path) { return std::filesystem::path(path).stem().string(); }

void keep_triangles(Mesh& mesh, const std::vector<uint8_t>& keep) {
    const std::size_t n = mesh.triangles.size();
    if (keep.size() != n) throw Error(mesh.name + ": keep_triangles: mask size differs from the triangle count",
                                      ErrorKind::Internal);
    std::size_t kept = 0;
    for (std::size_t t = 0; t < n; ++t) {
        if (!keep[t]) continue;
        if (kept != t) {
            mesh.triangles[kept] = mesh.triangles[t];
            if (mesh.has_uvs()) mesh.uv_tris[kept] = mesh.uv_tris[t];
            if (mesh.has_normals()) mesh.normal_tris[kept] = mesh.normal_tris[t];
            if (mesh.has_tangents())
                for (int k = 0; k < 3; ++k) mesh.tangents[3 * kept + k] = mesh.tangents[3 * t + k];
            for (TriangleNames* names : {&mesh.objects, &mesh.groups, &mesh.materials, &mesh.files})
                if (!names->of_triangle.empty()) names->of_triangle[kept] = names->of_triangle[t];
        }
        ++kept;
    }
    mesh.triangles.resize(kept);
    if (mesh.has_uvs()) mesh.uv_tris.resize(kept);
    if (mesh.has_normals()) mesh.normal_tris.resize(kept);
    if (mesh.has_tangents()) mesh.tangents.resize(3 * kept);
    for (TriangleNames* names : {&mesh.objects, &mesh.groups, &mesh.materials, &mesh.files})
        if (!names->of_triangle.empty()) names->of_triangle.resize(kept);
}

void compute_smooth_normals(Mesh& mesh) {
    std::vector<DVec3> acc(mesh.positions.size(), DVec3(0.0));
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        const Tri& tri = mesh.triangles[t];
        const DVec3 p[3] = {DVec3(mesh.positions[tri[0]]), DVec3(mesh.positions[tri[1]]),
                            DVec3(mesh.positions[tri[2]])};
        const DVec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
        const double len = glm::length(n);
        if (!(len > 0.0)) continue;
        const DVec3 unit = n / len;
        for (int k = 0; k < 3; ++k) {
            const DVec3 e1 = p[(k + 1) % 3] - p[k], e2 = p[(k + 2) % 3] - p[k];
            const double angle = std::atan2(glm::length(glm::cross(e1, e2)), glm::dot(e1, e2));
            acc[tri[k]] += angle * unit;
        }
    }
    mesh.normals.resize(acc.size());
    for (std::size_t i = 0; i < acc.size(); ++i) {
        const double len = glm::length(acc[i]);
        mesh.normals[i] = len > 0.0 ? Vec3(acc[i] / len) : Vec3(0, 0, 1);
    }
    mesh.normal_tris = mesh.triangles;
}

void check_mesh_invariants(const Mesh& mesh) {
    const std::string& n = mesh.name;
    auto check_tris = [&](const std::vector<Tri>& tris, std::size_t count, const char* what) {
        for (std::size_t t = 0; t < tris.size(); ++t)
            for (uint32_t i : tris[t])
                if (i >= count)
                    throw Error(fmt::format("{}: face {}: {} index {} out of range (have {})", n,
                                            t + 1, what, i + 1, count));
    };
    check_tris(mesh.triangles, mesh.positions.size(), "vertex");
    if (mesh.has_uvs()) {
        if (mesh.uv_tris.size() != mesh.triangles.size())
            throw Error(n + ": UV faces do not match position faces", ErrorKind::Internal);
        check_tris(mesh.uv_tris, mesh.uvs.size(), "UV");
    }
    if (mesh.has_normals()) {
        if (mesh.normal_tris.size() != mesh.triangles.size())
            throw Error(n + ": normal faces do not match position faces", ErrorKind::Internal);
        check_tris(mesh.normal_tris, mesh.normals.size(), "normal");
    }
    for (std::size_t i = 0; i < mesh.positions.size(); ++i)
        if (!is_finite(mesh.positions[i]))
            throw Error(fmt::format("{}: vertex {} has a non-finite coordinate", n, i + 1));
    if (mesh.has_tangents() && mesh.tangents.size() != 3 * mesh.triangles.size())
        throw Error(n + ": stored tangents do not match the triangles (one per corner)", ErrorKind::Internal);
    const std::pair<const TriangleNames*, const char*> tables[] = {
        {&mesh.objects, "object"}, {&mesh.groups, "group"}, {&mesh.materials, "material"}, {&mesh.files, "file"}};
    for (const auto& [names, what] : tables) {
        if (!names->of_triangle.empty() && names->of_triangle.size() != mesh.triangles.size())
            throw Error(fmt::format("{}: the {} names do not match the triangles", n, what), ErrorKind::Internal);
        if (names->names.empty() && !names->of_triangle.empty())
            throw Error(fmt::format("{}: {} indices without a name table", n, what), ErrorKind::Internal);
        for (std::size_t t = 0; t < names->of_triangle.size(); ++t)
            if (names->of_triangle[t] >= names->names.size())
                throw Error(fmt::format("{}: face {}: {} index {} out of range (have {})", n, t + 1, what,
                                        names->of_triangle[t] + 1, names->names.size()),
                            ErrorKind::Internal);
    }
}

}  // namespace relief
