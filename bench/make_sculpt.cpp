// relief_make_sculpt OUTDIR [N]: a sculpt-sized test asset for the whole-bake measurements
// of docs/bake.md ("Large high polys"): a cube-sphere with N x N quads per face (12 N^2
// triangles; N = 578: 4,009,008), displaced along its normals by a few octaves of sines
// (bumps from 0.3 down to 0.02 units across), with angle-weighted vertex normals, written
// as OBJ (sculpt-high.obj, ~330 MB) and binary PLY (sculpt-high.ply, ~96 MB), and a low
// poly with UVs (sculpt-low.obj, a 64 x 32 UV sphere). Deterministic.
#include <fmt/format.h>

#include "core/error.h"
#include "mesh/assets.h"
#include "mesh/load.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace {

double displacement(const relief::DVec3& d) {
    return 0.020 * std::sin(9.0 * d.x) * std::sin(11.0 * d.y) * std::sin(7.0 * d.z) +
           0.008 * std::sin(31.0 * d.x + 17.0 * d.y) * std::sin(23.0 * d.z) +
           0.003 * std::sin(97.0 * d.y + 41.0 * d.z) * std::sin(83.0 * d.x) +
           0.0012 * std::sin(263.0 * d.z + 151.0 * d.x) * std::sin(211.0 * d.y);
}

}  // namespace

int main(int argc, char** argv) {
    using namespace relief;
    if (argc < 2 || argc > 3) {
        std::fprintf(stderr, "usage: relief_make_sculpt OUTDIR [N (quads per cube face side, default 578)]\n");
        return 2;
    }
    const std::filesystem::path dir(argv[1]);
    const int n = argc == 3 ? std::atoi(argv[2]) : 578;
    if (n < 1 || n > 2000) {
        std::fprintf(stderr, "relief_make_sculpt: N must be 1..2000\n");
        return 2;
    }
    try {
        const auto t0 = std::chrono::steady_clock::now();
        Mesh high = make_cube_sphere(n);
        for (Vec3& p : high.positions) {
            const DVec3 d = glm::normalize(DVec3(p));
            p = Vec3(d * (1.0 + displacement(d)));
        }
        compute_smooth_normals(high);
        high.name = "sculpt-high";
        Mesh low = make_uv_sphere(64, 32);
        low.name = "sculpt-low";
        write_ply((dir / "sculpt-high.ply").string(), high);
        write_obj((dir / "sculpt-high.obj").string(), high);
        write_obj((dir / "sculpt-low.obj").string(), low);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::printf("relief_make_sculpt: %zu triangles, %zu vertices -> %s/sculpt-high.{obj,ply}, sculpt-low.obj "
                    "(%zu triangles), %.1f s\n",
                    high.triangles.size(), high.positions.size(), dir.string().c_str(), low.triangles.size(), s);
    } catch (const Error& e) {
        std::fprintf(stderr, "relief_make_sculpt: %s\n", e.what());
        return 3;
    }
    return 0;
}
