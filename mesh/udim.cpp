#include <fmt/format.h>

#include "mesh/udim.h"

#include "core/error.h"
#include "mesh/tangent_frames.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <cmath>
#include <map>

namespace relief {

int udim_number(int u_index, int v_index) { return 1001 + u_index + 10 * v_index; }
int udim_u_index(int tile) { return (tile - 1001) % 10; }
int udim_v_index(int tile) { return (tile - 1001) / 10; }

UdimLayout udim_layout(const Mesh& mesh) {
    if (!mesh.has_uvs()) throw Error(mesh.name + ": the mesh has no texture coordinates, so no UDIM tiles");
    UdimLayout L;
    L.tile_of_triangle.resize(mesh.triangle_count());
    std::map<int, std::size_t> count;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        const Vec2 a = mesh.uv(t, 0), b = mesh.uv(t, 1), c = mesh.uv(t, 2);
        const double cu = (double(a.x) + b.x + c.x) / 3.0, cv = (double(a.y) + b.y + c.y) / 3.0;
        auto where = [&] {
            return fmt::format("{}: triangle {} (UVs ({:.6g}, {:.6g}) ({:.6g}, {:.6g}) ({:.6g}, {:.6g}))", mesh.name,
                               t + 1, a.x, a.y, b.x, b.y, c.x, c.y);
        };
        if (!std::isfinite(cu) || !std::isfinite(cv)) throw Error(where() + " has a non-finite UV");
        // The tile of the centroid; a triangle on the border line of two tiles (zero UV area)
        // goes to the lower one.
        int ui = static_cast<int>(std::floor(cu)), vi = static_cast<int>(std::floor(cv));
        auto inside = [&](int u0, int v0) {
            for (const Vec2& p : {a, b, c})
                if (p.x < u0 - kUdimTolerance || p.x > u0 + 1 + kUdimTolerance || p.y < v0 - kUdimTolerance ||
                    p.y > v0 + 1 + kUdimTolerance)
                    return false;
            return true;
        };
        if (!inside(ui, vi)) {
            if (inside(ui - 1, vi)) --ui;
            else if (inside(ui, vi - 1)) --vi;
        }
        if (!inside(ui, vi))
            throw Error(where() + " spans UDIM tiles (every triangle must lie in one tile's unit square)");
        if (ui < 0 || ui > 9 || vi < 0 || cu < -kUdimTolerance || cv < -kUdimTolerance)
            throw Error(where() + " lies outside the UDIM tiles (u in [0, 10), v >= 0)");
        if (vi > 9999) throw Error(where() + " lies beyond UDIM tile 100000");
        const int tile = udim_number(ui, vi);
        L.tile_of_triangle[t] = tile;
        ++count[tile];
    }
    for (const auto& [tile, n] : count) {
        L.tiles.push_back(tile);
        L.triangles.push_back(n);
    }
    return L;
}

Mesh udim_tile_mesh(const Mesh& mesh, const UdimLayout& layout, int tile) {
    std::vector<uint32_t> tris;
    for (std::size_t t = 0; t < layout.tile_of_triangle.size(); ++t)
        if (layout.tile_of_triangle[t] == tile) tris.push_back(static_cast<uint32_t>(t));
    if (tris.empty()) throw Error(fmt::format("{}: UDIM tile {} holds no triangle", mesh.name, tile), ErrorKind::Usage);
    Mesh whole_frames;
    const Mesh* frames = &mesh;
    if (!mesh.has_tangents() && mesh.has_normals()) {
        whole_frames.tangents = compute_mikktspace_tangents(mesh);
        frames = &whole_frames;
    }
    Mesh out = subset_mesh(mesh, tris);
    if (!frames->tangents.empty()) {
        out.tangents.clear();
        for (uint32_t t : tris)
            for (int k = 0; k < 3; ++k) out.tangents.push_back(frames->tangents[3 * std::size_t(t) + k]);
    }
    const float du = static_cast<float>(udim_u_index(tile)), dv = static_cast<float>(udim_v_index(tile));
    for (Vec2& uv : out.uvs) uv -= Vec2(du, dv);
    out.name = fmt::format("{} (UDIM {})", mesh.name, tile);
    return out;
}

std::vector<std::string> udim_files_matching(const std::string& pattern) {
    std::vector<std::string> out;
    // Every tile a file can name: 1001 .. 1000 + 10 * 10000 would be many stats; list the
    // folder instead and keep the names that some tile number expands to.
    const std::filesystem::path dir = std::filesystem::path(pattern).parent_path();
    std::error_code ec;
    std::filesystem::directory_iterator it(dir.empty() ? std::filesystem::path(".") : dir, ec);
    if (ec) return out;
    std::vector<std::pair<int, std::string>> found;
    for (const auto& e : it) {
        const std::string name = e.path().filename().string();
        // Candidate tile numbers: every run of 4+ digits in the name (<UDIM>), or u#_v# (<UVTILE>).
        for (std::size_t i = 0; i < name.size(); ++i) {
            if (!std::isdigit(static_cast<unsigned char>(name[i]))) continue;
            std::size_t j = i;
            while (j < name.size() && std::isdigit(static_cast<unsigned char>(name[j]))) ++j;
            const std::string digits = name.substr(i, j - i);
            auto try_tile = [&](int tile) {
                if (tile < 1001 || udim_u_index(tile) < 0) return;
                const std::string expect = expand_udim_pattern(pattern, tile);
                if (std::filesystem::path(expect).filename().string() == name) found.emplace_back(tile, e.path().string());
            };
            if (digits.size() >= 4 && digits.size() <= 6) try_tile(std::stoi(digits));
            // u<U>_v<V>
            if (i >= 1 && name[i - 1] == 'u' && j + 2 < name.size() && name[j] == '_' && name[j + 1] == 'v') {
                std::size_t k = j + 2;
                while (k < name.size() && std::isdigit(static_cast<unsigned char>(name[k]))) ++k;
                if (k > j + 2 && j - i <= 2 && k - (j + 2) <= 5)
                    try_tile(udim_number(std::stoi(digits) - 1, std::stoi(name.substr(j + 2, k - j - 2)) - 1));
            }
            i = j;
        }
    }
    std::sort(found.begin(), found.end());
    found.erase(std::unique(found.begin(), found.end()), found.end());
    for (auto& f : found) out.push_back(f.second);
    return out;
}

bool has_udim_token(const std::string& pattern) {
    return pattern.find("<UDIM>") != std::string::npos || pattern.find("<UVTILE>") != std::string::npos;
}

std::string expand_udim_pattern(const std::string& pattern, int tile) {
    std::string out = pattern;
    auto replace_all = [&out](const std::string& token, const std::string& value) {
        for (std::size_t at = out.find(token); at != std::string::npos; at = out.find(token, at + value.size()))
            out.replace(at, token.size(), value);
    };
    replace_all("<UDIM>", std::to_string(tile));
    replace_all("<UVTILE>", fmt::format("u{}_v{}", udim_u_index(tile) + 1, udim_v_index(tile) + 1));
    return out;
}

}  // namespace relief
