#include <fmt/format.h>

#include "mesh/sculpt_asset.h"

#include "core/error.h"
#include "core/parallel.h"

#include <array>
#include <cmath>
#include <vector>

namespace relief {
namespace {

// Seed directions on a Fibonacci spiral, each nudged by a fixed pseudo-random amount so the
// cells are irregular like a sculpted pattern (and no crease follows the cube's grid).
std::vector<DVec3> cell_seeds(int cells) {
    std::vector<DVec3> s(static_cast<std::size_t>(cells));
    const double golden = kPi * (3.0 - std::sqrt(5.0));
    uint32_t h = 0x9e3779b9u;
    auto next = [&h] {  // xorshift: deterministic on every platform
        h ^= h << 13;
        h ^= h >> 17;
        h ^= h << 5;
        return (h & 0xffffff) / double(0x1000000) - 0.5;
    };
    for (int i = 0; i < cells; ++i) {
        const double z = 1.0 - (2.0 * i + 1.0) / cells;
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
        const double phi = golden * i;
        DVec3 d(r * std::cos(phi), r * std::sin(phi), z);
        d += 0.35 / std::sqrt(double(cells)) * DVec3(next(), next(), next());
        s[i] = glm::normalize(d);
    }
    return s;
}

double height(const DVec3& d, const std::vector<DVec3>& seeds, const CreasedSculptOptions& o) {
    double best = -2.0, second = -2.0;
    for (const DVec3& s : seeds) {
        const double c = glm::dot(d, s);
        if (c > best) { second = best; best = c; }
        else if (c > second) second = c;
    }
    const double a1 = std::acos(std::clamp(best, -1.0, 1.0)), a2 = std::acos(std::clamp(second, -1.0, 1.0));
    return -o.depth * std::min(1.0, (a2 - a1) / o.rim);
}

}  // namespace

double creased_sculpt_height(const DVec3& unit_dir, const CreasedSculptOptions& options) {
    return height(unit_dir, cell_seeds(options.cells), options);
}

Mesh make_creased_sculpt(int n, const CreasedSculptOptions& o) {
    if (n < 1 || n > 4096) throw Error("make_creased_sculpt: n must be in 1..4096", ErrorKind::Usage);
    if (o.cells < 2 || !(o.depth >= 0.0) || !(o.rim > 0.0))
        throw Error("make_creased_sculpt: needs at least 2 cells, depth >= 0 and rim > 0", ErrorKind::Usage);
    Mesh m;
    m.name = fmt::format("creased-sculpt-{}", n);
    const std::size_t side = static_cast<std::size_t>(n) + 1;
    // Per cube face (axis, side) a grid of vertex indices; a lattice point on a cube edge or
    // corner takes the index its first face gave it, so the sphere is watertight.
    std::array<std::vector<uint32_t>, 6> grid;
    auto warp = [n](int i) { return i == 0 ? -1.0 : i == n ? 1.0 : std::tan(kPi / 4 * (2.0 * i / n - 1.0)); };
    std::vector<DVec3> dirs;
    dirs.reserve(6 * side * side);
    for (int f = 0; f < 6; ++f) {
        const int axis = f / 2, fixed = (f % 2) ? n : 0;
        const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
        grid[f].resize(side * side);
        for (int a = 0; a <= n; ++a)
            for (int b = 0; b <= n; ++b) {
                int co[3];
                co[axis] = fixed;
                co[ua] = a;
                co[va] = b;
                uint32_t idx = UINT32_MAX;
                for (int g = 0; g < f && idx == UINT32_MAX; ++g) {
                    const int gaxis = g / 2, gfixed = (g % 2) ? n : 0;
                    if (co[gaxis] != gfixed) continue;
                    const int ga = co[(gaxis + 1) % 3], gb = co[(gaxis + 2) % 3];
                    idx = grid[g][static_cast<std::size_t>(ga) * side + gb];
                }
                if (idx == UINT32_MAX) {
                    idx = static_cast<uint32_t>(dirs.size());
                    dirs.push_back(glm::normalize(DVec3(warp(co[0]), warp(co[1]), warp(co[2]))));
                }
                grid[f][static_cast<std::size_t>(a) * side + b] = idx;
            }
    }
    const std::vector<DVec3> seeds = cell_seeds(o.cells);
    m.positions.resize(dirs.size());
    parallel_for(0, static_cast<int64_t>(dirs.size()), 4096, [&](int64_t b, int64_t e) {
        for (int64_t i = b; i < e; ++i) m.positions[i] = Vec3(dirs[i] * (1.0 + height(dirs[i], seeds, o)));
    });
    m.triangles.reserve(12 * static_cast<std::size_t>(n) * n);
    for (int f = 0; f < 6; ++f) {
        const bool positive = f % 2;
        for (int a = 0; a < n; ++a)
            for (int b = 0; b < n; ++b) {
                auto q = [&](int da, int db) { return grid[f][static_cast<std::size_t>(a + da) * side + (b + db)]; };
                const uint32_t q0 = q(0, 0), q1 = q(1, 0), q2 = q(1, 1), q3 = q(0, 1);
                // (ua, va, axis) is right-handed: (q0, q1, q2) is counter-clockwise seen from +axis.
                if (positive) {
                    m.triangles.push_back({q0, q1, q2});
                    m.triangles.push_back({q0, q2, q3});
                } else {
                    m.triangles.push_back({q0, q2, q1});
                    m.triangles.push_back({q0, q3, q2});
                }
            }
    }
    compute_smooth_normals(m);
    return m;
}

}  // namespace relief
