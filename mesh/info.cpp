#include <fmt/format.h>

#include "mesh/info.h"

#include "core/error.h"
#include "core/raster.h"
#include "mesh/udim.h"

#include <algorithm>
#include <unordered_map>

namespace relief {

MeshInfo analyze_mesh(const Mesh& mesh, int uv_resolution) {
    MeshInfo info;
    info.vertices = mesh.positions.size();
    info.triangles = mesh.triangles.size();
    info.uv_count = mesh.uvs.size();
    info.normal_count = mesh.normals.size();
    info.bounds = mesh.bounds();
    info.has_uvs = mesh.has_uvs();

    // Edge use: key (min, max) position index -> (count, first triangle, its UV pair).
    struct EdgeUse { uint32_t count = 0; uint32_t tri = 0; Vec2 uv_a, uv_b; bool seam = false; };
    std::unordered_map<uint64_t, EdgeUse> edges;
    edges.reserve(mesh.triangles.size() * 2);
    std::vector<uint8_t> used(mesh.positions.size(), 0);
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        for (int k = 0; k < 3; ++k) {
            uint32_t a = mesh.triangles[t][k], b = mesh.triangles[t][(k + 1) % 3];
            used[a] = 1;
            Vec2 ua, ub;
            if (mesh.has_uvs()) { ua = mesh.uv(t, k); ub = mesh.uv(t, (k + 1) % 3); }
            if (a > b) { std::swap(a, b); std::swap(ua, ub); }
            EdgeUse& e = edges[(uint64_t(a) << 32) | b];
            if (e.count == 0) { e.tri = static_cast<uint32_t>(t); e.uv_a = ua; e.uv_b = ub; }
            else if (mesh.has_uvs() && (ua != e.uv_a || ub != e.uv_b)) e.seam = true;
            ++e.count;
        }
    }
    for (const auto& [key, e] : edges) {
        if (e.count == 1) ++info.boundary_edges;
        else if (e.count > 2) ++info.nonmanifold_edges;
        if (e.count >= 2 && e.seam) ++info.uv_seam_edges;
    }
    info.isolated_vertices = static_cast<std::size_t>(std::count(used.begin(), used.end(), uint8_t(0)));

    if (mesh.has_uvs()) {
        std::size_t positive = 0, negative = 0;
        std::vector<int8_t> sign(mesh.triangles.size(), 0);
        for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
            const Vec2 a = mesh.uv(t, 0), b = mesh.uv(t, 1), c = mesh.uv(t, 2);
            for (const Vec2& p : {a, b, c})
                if (p.x < 0.0f || p.x > 1.0f || p.y < 0.0f || p.y > 1.0f) { ++info.uv_outside_unit; break; }
            const double area = (double(b.x) - a.x) * (double(c.y) - a.y) - (double(b.y) - a.y) * (double(c.x) - a.x);
            if (area == 0.0) ++info.uv_degenerate;
            else if (area > 0) { ++positive; sign[t] = 1; }
            else { ++negative; sign[t] = -1; }
        }
        info.uv_mirrored = std::min(positive, negative);

        const int n = std::max(16, uv_resolution);
        info.uv_resolution = n;
        // Coverage of one unit square (offset: the tile's lower-left corner in UV).
        auto coverage = [&](const std::vector<uint32_t>* tris, Vec2 offset, double& cov, double& over) {
            std::vector<uint16_t> hits(static_cast<std::size_t>(n) * n, 0);
            const std::size_t count = tris ? tris->size() : mesh.triangles.size();
            for (std::size_t i = 0; i < count; ++i) {
                const std::size_t t = tris ? (*tris)[i] : i;
                rasterize_triangle(uv_to_pixel(mesh.uv(t, 0) - offset, n, n), uv_to_pixel(mesh.uv(t, 1) - offset, n, n),
                                   uv_to_pixel(mesh.uv(t, 2) - offset, n, n), n, n,
                                   [&](int x, int y, double, double, double) {
                                       uint16_t& h = hits[static_cast<std::size_t>(y) * n + x];
                                       if (h < 65535) ++h;
                                   });
            }
            std::size_t covered = 0, overlapped = 0;
            for (uint16_t h : hits) { covered += h > 0; overlapped += h > 1; }
            cov = double(covered) / double(hits.size());
            over = covered ? double(overlapped) / double(covered) : 0.0;
        };
        coverage(nullptr, Vec2(0.0f), info.uv_coverage, info.uv_overlap);
        try {
            const UdimLayout L = udim_layout(mesh);
            if (!L.single_unit_tile()) {
                for (std::size_t i = 0; i < L.tiles.size(); ++i) {
                    std::vector<uint32_t> tris;
                    for (std::size_t t = 0; t < L.tile_of_triangle.size(); ++t)
                        if (L.tile_of_triangle[t] == L.tiles[i]) tris.push_back(static_cast<uint32_t>(t));
                    MeshInfo::Tile tile;
                    tile.number = L.tiles[i];
                    tile.triangles = L.triangles[i];
                    coverage(&tris, Vec2(float(udim_u_index(tile.number)), float(udim_v_index(tile.number))),
                             tile.coverage, tile.overlap);
                    info.udim_tiles.push_back(tile);
                }
            }
        } catch (const Error& e) {
            info.udim_problem = e.what();
        }
    }
    auto names = [&](const TriangleNames& table, std::vector<MeshInfo::NameCount>& out) {
        const std::vector<std::size_t> c = table.counts(mesh.triangles.size());
        for (std::size_t i = 0; i < table.names.size(); ++i) out.push_back({table.names[i], c[i]});
    };
    names(mesh.objects, info.objects);
    names(mesh.groups, info.groups);
    names(mesh.materials, info.materials);
    info.has_tangents = mesh.has_tangents();

    auto& p = info.problems;
    if (!mesh.has_uvs()) p.push_back("no texture coordinates (fine for a high poly; a bake target needs them)");
    if (info.nonmanifold_edges) p.push_back(fmt::format("{} non-manifold edge(s) (used by more than two triangles)", info.nonmanifold_edges));
    if (info.isolated_vertices) p.push_back(fmt::format("{} isolated vertex/vertices (used by no triangle)", info.isolated_vertices));
    if (info.uv_degenerate) p.push_back(fmt::format("{} triangle(s) with zero UV area (no tangent frame; they bake nothing)", info.uv_degenerate));
    if (info.uv_outside_unit) {
        if (!info.udim_tiles.empty())
            p.push_back(fmt::format("{} triangle(s) with UVs outside [0,1]: a UDIM layout of {} tiles (a bake of [0,1] "
                                    "alone bakes tile 1001 only)", info.uv_outside_unit, info.udim_tiles.size()));
        else
            p.push_back(fmt::format("{} triangle(s) with UVs outside [0,1] (those parts are not baked; not a UDIM layout: "
                                    "{})", info.uv_outside_unit, info.udim_problem));
    }
    if (info.uv_overlap > 0.0) p.push_back(fmt::format("{:.2f}% of covered texels are covered by overlapping triangles", 100.0 * info.uv_overlap));
    return info;
}

}  // namespace relief
