// Ray extents are checked against the scene's bounds before Embree sees them: a huge finite
// --extrusion or --max-distance used to end in Embree's `ray.valid()` assertion (SIGABRT, 1e20)
// or a misleading "misses entirely" (1e18).
#include "bake/ray_bake.h"
#include "core/error.h"
#include "mesh/assets.h"

#include <gtest/gtest.h>

#include <string>

using namespace relief;

namespace {
Mesh scaled(Mesh m, float s) {
    for (Vec3& p : m.positions) p *= s;
    return m;
}
}  // namespace

TEST(RayExtent, DistancesBeyondTenDiagonalsAreUsageErrors) {
    const Mesh low = make_uv_sphere(12, 6), high = make_cube_sphere(8);
    BakeSettings s;
    s.width = s.height = 32;
    const double diag = low.bounds().diagonal();  // the high sphere lies inside the low one's box
    for (double d : {1e18, 1e20, 1e30, 11.0 * diag}) {
        for (int which = 0; which < 2; ++which) {
            BakeSettings t = s;
            (which ? t.back_world : t.front_world) = d;
            try {
                bake_from_high(low, nullptr, high, t);
                ADD_FAILURE() << d << " accepted";
            } catch (const Error& e) {
                EXPECT_EQ(e.kind(), ErrorKind::Usage) << e.what();
                EXPECT_NE(std::string(e.what()).find("the limit is"), std::string::npos) << e.what();
            }
        }
    }
    s.front_world = 9.0 * diag;
    EXPECT_GT(bake_from_high(low, nullptr, high, s).stats.texels_covered, 0);
}

TEST(RayExtent, CoordinatesEmbreeCannotTraceAreInputErrors) {
    const Mesh low = scaled(make_uv_sphere(12, 6), 1e16f), high = scaled(make_cube_sphere(8), 1e16f);
    BakeSettings s;
    s.width = s.height = 16;
    try {
        bake_from_high(low, nullptr, high, s);
        FAIL() << "accepted coordinates of 1e16";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Input) << e.what();
        EXPECT_NE(std::string(e.what()).find("rescale"), std::string::npos) << e.what();
    }
}
