#include <fmt/format.h>

#include "cli/commands.h"
#include "core/error.h"
#include "mesh/info.h"
#include "mesh/load.h"

#include <nlohmann/json.hpp>

#include <cstdio>

namespace relief::cli {

namespace {

nlohmann::json to_json(const std::string& path, const MeshLoadReport& rep, const MeshInfo& info) {
    nlohmann::json j;
    j["file"] = path;
    j["format"] = rep.format;
    j["vertices"] = info.vertices;
    j["triangles"] = info.triangles;
    j["faces_in_file"] = rep.faces_in_file;
    j["polygons_triangulated"] = rep.polygons_triangulated;
    j["degenerate_dropped"] = rep.degenerate_dropped;
    j["normals_computed"] = rep.normals_computed;
    j["bounds"] = {{"min", {info.bounds.lo.x, info.bounds.lo.y, info.bounds.lo.z}},
                   {"max", {info.bounds.hi.x, info.bounds.hi.y, info.bounds.hi.z}}};
    j["has_uvs"] = info.has_uvs;
    if (info.has_uvs) {
        j["uv_coverage"] = info.uv_coverage;
        j["uv_overlap"] = info.uv_overlap;
        j["uv_mirrored_triangles"] = info.uv_mirrored;
        j["uv_seam_edges"] = info.uv_seam_edges;
    }
    auto names = [](const std::vector<MeshInfo::NameCount>& v) {
        nlohmann::json a = nlohmann::json::array();
        for (const auto& n : v) a.push_back({{"name", n.name}, {"triangles", n.triangles}});
        return a;
    };
    j["objects"] = names(info.objects);
    j["groups"] = names(info.groups);
    j["materials"] = names(info.materials);
    j["stored_tangents"] = info.has_tangents;
    if (info.has_uvs) {
        nlohmann::json tiles = nlohmann::json::array();
        for (const auto& t : info.udim_tiles)
            tiles.push_back({{"tile", t.number}, {"triangles", t.triangles}, {"coverage", t.coverage}, {"overlap", t.overlap}});
        j["udim_tiles"] = tiles;
    }
    j["boundary_edges"] = info.boundary_edges;
    j["nonmanifold_edges"] = info.nonmanifold_edges;
    j["problems"] = info.problems;
    j["warnings"] = rep.warnings;
    return j;
}

void print_text(const std::string& path, const MeshLoadReport& rep, const MeshInfo& info) {
    std::string s = fmt::format("{}\n", path);
    s += fmt::format("  format       {} ({} faces in file, {} polygons triangulated)\n", rep.format,
                     rep.faces_in_file, rep.polygons_triangulated);
    s += fmt::format("  vertices     {}\n  triangles    {}\n", info.vertices, info.triangles);
    s += fmt::format("  normals      {}{}\n", info.normal_count, rep.normals_computed ? " (computed: angle-weighted)" : "");
    s += fmt::format("  bounds       ({:.6g}, {:.6g}, {:.6g}) .. ({:.6g}, {:.6g}, {:.6g})\n", info.bounds.lo.x,
                     info.bounds.lo.y, info.bounds.lo.z, info.bounds.hi.x, info.bounds.hi.y, info.bounds.hi.z);
    if (info.has_uvs) {
        s += fmt::format("  uvs          {} ({} seam edges, {} mirrored triangles)\n", info.uv_count,
                         info.uv_seam_edges, info.uv_mirrored);
        s += fmt::format("  uv coverage  {:.2f}% of [0,1]^2, overlap {:.2f}% (at {}^2)\n", 100 * info.uv_coverage,
                         100 * info.uv_overlap, info.uv_resolution);
    } else {
        s += "  uvs          none\n";
    }
    if (info.has_tangents) s += "  tangents     stored in the file (used as the bake's tangent frame)\n";
    for (const auto& t : info.udim_tiles)
        s += fmt::format("  udim tile    {} ({}): {} triangles, coverage {:.2f}%, overlap {:.2f}%\n", t.number,
                         fmt::format("u{}_v{}", (t.number - 1001) % 10 + 1, (t.number - 1001) / 10 + 1), t.triangles,
                         100 * t.coverage, 100 * t.overlap);
    // Names (a few of each; --json lists them all).
    auto names = [&s](const char* label, const std::vector<MeshInfo::NameCount>& v) {
        constexpr std::size_t kShown = 12;
        std::string line;
        for (std::size_t i = 0; i < v.size() && i < kShown; ++i)
            line += fmt::format("{}{} ({})", i ? ", " : "", v[i].name.empty() ? "(none)" : v[i].name, v[i].triangles);
        if (v.size() > kShown) line += fmt::format(", ... ({} in all)", v.size());
        s += fmt::format("  {:<12} {}\n", label, line);
    };
    names("objects", info.objects);
    names("groups", info.groups);
    names("materials", info.materials);
    s += fmt::format("  edges        {} boundary, {} non-manifold\n", info.boundary_edges, info.nonmanifold_edges);
    if (rep.degenerate_dropped) s += fmt::format("  dropped      {} degenerate triangles\n", rep.degenerate_dropped);
    for (const auto& p : info.problems) s += "  problem      " + p + "\n";
    for (const auto& w : rep.warnings) s += "  warning      " + w + "\n";
    std::fputs(s.c_str(), stdout);
}

}  // namespace

int run_info(const GlobalOptions&, const InfoOptions& o) {
    int status = kExitOk;
    nlohmann::json all = nlohmann::json::array();
    for (const auto& path : o.meshes) {
        try {
            MeshLoadReport rep;
            const Mesh mesh = load_mesh(path, {}, &rep);
            const MeshInfo info = analyze_mesh(mesh, o.uv_resolution);
            if (o.json) all.push_back(to_json(path, rep, info));
            else print_text(path, rep, info);
        } catch (const Error& e) {
            log_error(e.what());
            status = kExitInput;
        }
    }
    if (o.json) std::fputs((all.dump(2) + "\n").c_str(), stdout);
    return status;
}

namespace {

Action setup_info(CLI::App& app, const GlobalOptions& g) {
    auto o = std::make_shared<InfoOptions>();
    auto* cmd = app.add_subcommand("info", "Describe meshes: counts, bounds, UV coverage and overlap, problems");
    cmd->add_option("meshes", o->meshes, "Mesh files (.obj, .ply, .gltf, .glb, .off, .stl)")->required();
    cmd->add_flag("--json", o->json, "Print JSON instead of text");
    add_count_option(cmd, "--uv-resolution", o->uv_resolution, "Grid for UV coverage and overlap", 16, 8192);
    return [cmd, o, &g]() -> int { return *cmd ? run_info(g, *o) : -1; };
}

}  // namespace

RELIEF_REGISTER_COMMAND(info, 10, setup_info);

}  // namespace relief::cli
