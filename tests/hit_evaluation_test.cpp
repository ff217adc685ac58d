// Which high-poly hit evaluation is the default (issue 13): flat (what a sculptor sees:
// flat triangles, interpolated normals), pn (a curved patch, more exact on tessellations of
// smooth surfaces), auto (pn where the vertex normals follow the facets, flat at creases).
// On a creased sculpt of our own (mesh/sculpt_asset.h) pn departs from the flat reference by
// degrees; auto stays near it; on the analytic bumpy sphere auto is pn. docs/bake.md has the
// full-size figures (DISABLED_Figures prints them).
#include "bake/embree_scene.h"
#include "bake/ray_bake.h"
#include "bake/smooth_triangles.h"
#include "mesh/assets.h"
#include "mesh/sculpt_asset.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>

using namespace relief;

namespace {

struct Stats {
    double mean = 0, p99 = 0, max = 0;
    std::size_t n = 0;
};

Stats summarize(std::vector<double> v) {
    Stats s;
    s.n = v.size();
    if (v.empty()) return s;
    double sum = 0;
    for (double x : v) sum += x;
    s.mean = sum / double(v.size());
    std::sort(v.begin(), v.end());
    s.p99 = v[static_cast<std::size_t>(0.99 * double(v.size() - 1))];
    s.max = v.back();
    return s;
}

BakeResult bake(const Mesh& low, const Mesh& high, const EmbreeScene& scene, HitRefinement r, int size) {
    BakeSettings s;
    s.width = s.height = size;
    s.refinement = r;
    s.want_tangent = s.want_coverage = s.want_distance = false;
    s.record_texels = true;
    return bake_from_high(low, nullptr, high, scene, s);
}

// Angles between two bakes' object-space normals over the texels both baked.
Stats versus(const BakeResult& a, const BakeResult& b, int size) {
    std::vector<double> d;
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const std::size_t i = std::size_t(y) * size + x;
            if (a.texel_state[i] != TexelState::Baked || b.texel_state[i] != TexelState::Baked) continue;
            const float* p = a.object.texel(x, y);
            const float* q = b.object.texel(x, y);
            d.push_back(angle_deg(DVec3(p[0], p[1], p[2]), DVec3(q[0], q[1], q[2])));
        }
    return summarize(d);
}

// Angles to the exact surface's normal where each texel's own ray meets it.
Stats versus_exact(const BakeResult& r, const AnalyticSurface& surface, int size) {
    std::vector<double> d;
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const std::size_t i = std::size_t(y) * size + x;
            if (r.texel_state[i] != TexelState::Baked) continue;
            const SceneRay& ray = r.texel_ray[i];
            const DVec3 o(ray.org), dir(ray.dir);
            const auto t = surface.intersect(o, dir, 0.0, ray.tfar, 96);
            if (!t) continue;
            const float* p = r.object.texel(x, y);
            d.push_back(angle_deg(DVec3(p[0], p[1], p[2]), surface.normal(o + *t * dir)));
        }
    return summarize(d);
}

std::string text(const Stats& s) {
    char b[128];
    std::snprintf(b, sizeof b, "mean %.4f p99 %.4f max %.3f deg (%zu texels)", s.mean, s.p99, s.max, s.n);
    return b;
}

}  // namespace

TEST(HitEvaluation, DefaultIsFlatAndAutoFollowsTheSurfaceKind) {
    EXPECT_EQ(BakeSettings{}.refinement, HitRefinement::Flat);
    constexpr int kSize = 128;
    const Mesh low = make_uv_sphere(32, 17);
    // The creased sculpt (cells pressed 0.03 into the unit sphere, 49,152 triangles).
    const Mesh sculpt = make_creased_sculpt(64);
    const EmbreeScene sscene(sculpt);
    const BakeResult flat = bake(low, sculpt, sscene, HitRefinement::Flat, kSize);
    const Stats pn = versus(bake(low, sculpt, sscene, HitRefinement::PN, kSize), flat, kSize);
    const Stats au = versus(bake(low, sculpt, sscene, HitRefinement::Auto, kSize), flat, kSize);
    std::printf("creased sculpt 49,152 triangles, %d^2: pn vs flat %s\n", kSize, text(pn).c_str());
    std::printf("creased sculpt 49,152 triangles, %d^2: auto vs flat %s\n", kSize, text(au).c_str());
    // Measured at 128^2: pn 5.6 / 36 / 57, auto 0.0024 / 0.037 / 0.78 (bounds x ~1.3-2).
    EXPECT_GT(pn.mean, 3.0);
    EXPECT_GT(pn.p99, 20.0);
    EXPECT_LT(au.mean, 0.0045);
    EXPECT_LT(au.p99, 0.08);

    // The bumpy sphere's 388,800-triangle tessellation: every fan within 2 degrees, so auto
    // is pn to the bit, and both are more exact than flat.
    const DemoAsset a = make_demo_asset("bumpy-sphere");
    const std::vector<uint8_t> smooth = smooth_triangles(a.high);
    EXPECT_EQ(std::count(smooth.begin(), smooth.end(), uint8_t(1)), static_cast<std::ptrdiff_t>(smooth.size()));
    const EmbreeScene bscene(a.high);
    const BakeResult bf = bake(a.low, a.high, bscene, HitRefinement::Flat, kSize);
    const BakeResult bp = bake(a.low, a.high, bscene, HitRefinement::PN, kSize);
    const BakeResult ba = bake(a.low, a.high, bscene, HitRefinement::Auto, kSize);
    EXPECT_EQ(0, std::memcmp(bp.object.pixels.data(), ba.object.pixels.data(), bp.object.pixels.size() * sizeof(float)));
    const Stats ef = versus_exact(bf, *a.surface, kSize), ep = versus_exact(bp, *a.surface, kSize);
    std::printf("bumpy sphere %d^2 vs exact: flat %s\n", kSize, text(ef).c_str());
    std::printf("bumpy sphere %d^2 vs exact: pn   %s\n", kSize, text(ep).c_str());
    EXPECT_LT(ep.mean * 4, ef.mean);
}

TEST(HitEvaluation, DISABLED_Figures) {
    // docs/bake.md's table: run with --gtest_also_run_disabled_tests (several minutes).
    constexpr int kSize = 512;
    const Mesh low = make_uv_sphere(32, 17);
    struct Variant {
        const char* name;
        int n;
        CreasedSculptOptions o;
    };
    const Variant variants[] = {{"creased", 64, {}}, {"creased", 100, {}}, {"creased", 180, {}},
                                {"gentle", 100, {48, 0.01, 0.1}}, {"gentle", 180, {48, 0.01, 0.1}}};
    for (const Variant& v : variants) {
        const Mesh high = make_creased_sculpt(v.n, v.o);
        const EmbreeScene scene(high);
        const BakeResult flat = bake(low, high, scene, HitRefinement::Flat, kSize);
        std::printf("%s sculpt %zu triangles %d^2: pn vs flat   %s\n", v.name, high.triangle_count(), kSize,
                    text(versus(bake(low, high, scene, HitRefinement::PN, kSize), flat, kSize)).c_str());
        std::printf("%s sculpt %zu triangles %d^2: auto vs flat %s\n", v.name, high.triangle_count(), kSize,
                    text(versus(bake(low, high, scene, HitRefinement::Auto, kSize), flat, kSize)).c_str());
    }
    const DemoAsset a = make_demo_asset("bumpy-sphere");
    const EmbreeScene scene(a.high);
    for (HitRefinement r : {HitRefinement::Flat, HitRefinement::PN, HitRefinement::Auto})
        std::printf("bumpy sphere %d^2 %s vs exact: %s\n", kSize, std::string(to_string(r)).c_str(),
                    text(versus_exact(bake(a.low, a.high, scene, r, kSize), *a.surface, kSize)).c_str());
}
