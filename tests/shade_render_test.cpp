// Every fast method against its reference on the demo scenes (the embedded assets with
// normal maps baked from their high-detail meshes), rendered at 192^2 with 2x2 samples,
// specular exponent 32. Bounds are the measured NMSE x 1.3; `claim` records whether the
// seed's figure (digest 7: NMSE < 1e-4 for unit vectors and texturing, <= 2e-4 for the
// perturbed BRDF) holds here, and the test checks that verdict too (docs/shade.md).
//
// The NMSE figures are regression pins: an image NMSE of an approximation has no closed form.
// What makes them mean something is checked independently elsewhere: the reference renderer
// against the shading model (ShadeAnalytic), each method's formula and error against its
// closed form or the digest's figures (ShadeMethods), the maps against the analytic surfaces
// (RayBake, BakeAnalytic).
#include "mesh/assets.h"
#include "shade/compare.h"
#include "shade/demo_scenes.h"
#include "shade/maps.h"
#include "shade/renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <optional>

using namespace relief;

namespace {

struct TestScene {
    DemoShadeAsset asset;
    Texture normals, cosine;
    std::optional<Texture> height;
    ShadeScene scene;
};

const TestScene& demo(const std::string& name, TangentFrame frame = TangentFrame::MikkTSpace) {
    static std::map<std::pair<std::string, int>, std::unique_ptr<TestScene>> cache;
    auto& slot = cache[{name, static_cast<int>(frame)}];
    if (!slot) {
        slot = std::make_unique<TestScene>();
        slot->asset = make_demo_shade_asset(name, 256, frame);
        slot->normals = Texture(slot->asset.normals, 3);
        slot->cosine = cosine_map_from_normals(slot->normals, TextureWrap::Repeat);
        if (slot->asset.height) slot->height = Texture(*slot->asset.height, 1);
        slot->scene = make_shade_scene(slot->asset.mesh, &slot->normals, slot->asset.info, &slot->cosine,
                                       slot->height ? &*slot->height : nullptr);
    }
    return *slot;
}

ShadeSettings test_settings() {
    ShadeSettings s;
    s.width_px = s.height_px = 192;
    s.supersampling = 2;
    s.parallax.depth_scale_uv = demo_plane_depth_scale_uv();
    return s;
}

struct Measured {
    double nmse = 0;
    ShadeCounters counters;
};

// NMSE of `methods` against the reference of its relief method, same settings otherwise.
Measured measure(const ShadeScene& scene, const std::string& methods, ShadeSettings s = test_settings()) {
    ShadeSettings ref = s;
    s.methods = parse_method_set(methods);
    ref.methods = reference_methods(s.methods.relief);
    const ShadeResult a = render(scene, s), b = render(scene, ref);
    return {nmse_rgb(a.image, b.image), a.counters};
}

struct Case {
    const char* scene;
    const char* methods;
    double measured;  ///< NMSE measured at 192^2, 2x2, n = 32
    double claim;     ///< the seed's bound for this family (0: none)
};

void check(const Case& c, TangentFrame frame = TangentFrame::MikkTSpace) {
    const Measured m = measure(demo(c.scene, frame).scene, c.methods);
    const double bound = std::max(c.measured * 1.3, 1e-13);
    EXPECT_LE(m.nmse, bound) << c.scene << " " << c.methods;
    EXPECT_GE(m.nmse, c.measured * 0.7 - 1e-13) << c.scene << " " << c.methods << " (better than measured: update docs)";
    if (c.claim > 0 && std::abs(c.measured - c.claim) > 0.03 * c.claim) {
        // The verdict recorded in docs/shade.md must stay true (not checked within 3 % of
        // the bound, where it is a coin toss).
        EXPECT_EQ(m.nmse <= c.claim, c.measured <= c.claim) << c.scene << " " << c.methods << " NMSE " << m.nmse;
    }
}

}  // namespace

TEST(ShadeRender, UnitVectorMethodsAgainstExactNormalization) {
    // Digest Q9: NMSE < 1e-4. Holds for all but formula (1) and the barycentric formula on
    // the spheres (length errors of 0.35-0.5 % amplified by n = 32, as digest 10.4 predicts).
    const Case cases[] = {
        {"sphere", "reference,unit=rsqrt-newton", 5.338e-14, 1e-4},
        {"sphere", "reference,unit=linear", 6.631e-08, 1e-4},
        {"sphere", "reference,unit=formula1", 0.0001242, 1e-4},
        {"sphere", "reference,unit=dichotomy-printed", 4.775e-05, 1e-4},
        {"sphere", "reference,unit=dichotomy-unrounded", 2.725e-05, 1e-4},
        {"sphere", "reference,unit=dichotomy-average", 6.634e-08, 1e-4},
        {"sphere", "reference,unit=barycentric", 0.0001291, 1e-4},
        {"sphere", "reference,unit=barycentric-printed", 0.0002246, 1e-4},
        {"bumpy-sphere", "reference,unit=linear", 6.437e-08, 1e-4},
        {"bumpy-sphere", "reference,unit=formula1", 0.0001061, 1e-4},
        {"bumpy-sphere", "reference,unit=dichotomy-printed", 4.178e-05, 1e-4},
        {"bumpy-sphere", "reference,unit=dichotomy-unrounded", 2.331e-05, 1e-4},
        {"bumpy-sphere", "reference,unit=dichotomy-average", 6.44e-08, 1e-4},
        {"bumpy-sphere", "reference,unit=barycentric", 0.0001087, 1e-4},
        {"bumpy-sphere", "reference,unit=barycentric-printed", 0.0001968, 1e-4},
        {"torus", "reference,unit=formula1", 9.496e-05, 1e-4},
        {"torus", "reference,unit=dichotomy-printed", 3.606e-05, 1e-4},
        {"torus", "reference,unit=barycentric", 1.00007e-4, 1e-4},  // at the bound: fails it by 0.007 %
        {"torus", "reference,unit=barycentric-printed", 0.0001761, 1e-4},
        {"plane", "reference,unit=formula1", 9.897e-08, 1e-4},
        {"plane", "reference,unit=barycentric", 9.728e-08, 1e-4},
    };
    for (const Case& c : cases) check(c);
}

TEST(ShadeRender, TexcoordMethodsAgainstPerSampleDivision) {
    // Digest Q14: all but the quadratic method visually identical (NMSE < 1e-4); the
    // quadratic one in ]1e-4, 2.5e-4] on low-poly objects. On these meshes every span
    // covers part of one small triangle and all are far below 1e-4, the quadratic included.
    const Case cases[] = {
        {"sphere", "reference,texcoord=span16", 4.285e-15, 1e-4},
        {"bumpy-sphere", "reference,texcoord=span8", 1.704e-08, 1e-4},
        {"bumpy-sphere", "reference,texcoord=span16", 8.045e-08, 1e-4},
        {"bumpy-sphere", "reference,texcoord=additive", 9.013e-08, 1e-4},
        {"bumpy-sphere", "reference,texcoord=quadratic", 3.896e-12, 1e-4},
        {"bumpy-sphere", "reference,texcoord=bezier", 6.448e-14, 1e-4},
        {"torus", "reference,texcoord=span16", 6.453e-11, 1e-4},
        {"torus", "reference,texcoord=additive", 3.528e-10, 1e-4},
        {"plane", "reference,texcoord=additive", 2.582e-07, 1e-4},
        {"plane", "reference,texcoord=quadratic", 1.117e-13, 1e-4},
    };
    for (const Case& c : cases) check(c);
}

TEST(ShadeRender, SpecularApproximationsAgainstPow) {
    const Case cases[] = {
        {"bumpy-sphere", "reference,brdf=schlick", 0.004618, 0},
        {"bumpy-sphere", "reference,brdf=lyon4", 0.0001916, 0},
        {"bumpy-sphere", "reference,brdf=lyon16", 4.377e-06, 0},
        {"bumpy-sphere", "reference,brdf=w3", 0.0001236, 0},
        {"bumpy-sphere", "reference,brdf=w8", 1.339e-05, 0},
        {"bumpy-sphere", "reference,brdf=w16", 1.545e-06, 0},
        {"bumpy-sphere", "reference,brdf=w16-shift", 2.023e-06, 0},
        {"bumpy-sphere", "reference,brdf=w15-nk", 5.611e-06, 0},
        {"torus", "reference,brdf=w16", 1.192e-06, 0},
        {"plane", "reference,brdf=w16", 3.518e-08, 0},
    };
    for (const Case& c : cases) check(c);
}

TEST(ShadeRender, TangentTransformsOnNormalOnlyMaps) {
    // Digest Q20: quality not degraded. The seed's forms are the reference rotation computed
    // from N alone, so only float rounding differs.
    const Case cases[] = {
        {"bumpy-sphere", "reference,tangent=cartesian", 1.269e-14, 1e-4},
        {"bumpy-sphere", "reference,tangent=polar", 3.634e-14, 1e-4},
        {"bumpy-sphere", "reference,tangent=polar-dot", 6.981e-12, 1e-4},
        {"torus", "reference,tangent=polar-dot", 2.617e-10, 1e-4},
    };
    for (const Case& c : cases) check(c, TangentFrame::NormalOnly);
    // N near +-z (the sphere's pole, the plane everywhere) uses the reference frame, counted.
    // 28: a regression pin (the samples whose interpolated normal falls within 1.1 deg of the
    // pole depend on the rasterization of the pole fans); ShadeMethods.TangentTransforms*
    // checks the range test itself, and the plane below (every sample) is derived.
    EXPECT_EQ(measure(demo("bumpy-sphere", TangentFrame::NormalOnly).scene, "reference,tangent=cartesian")
                  .counters.tangent.fallback_samples,
              28);
    const Measured plane = measure(demo("plane", TangentFrame::NormalOnly).scene, "reference,tangent=polar");
    EXPECT_EQ(plane.counters.tangent.fallback_samples, plane.counters.tangent.samples);
    // A MikkTSpace map cannot use the normal-only forms.
    ShadeSettings s = test_settings();
    s.methods = parse_method_set("tangent=cartesian");
    EXPECT_THROW(render(demo("sphere").scene, s), Error);
}

TEST(ShadeRender, ReliefMethodsAgainstTheirReferences) {
    // Digest Q19: BRDF perturbation NMSE <= 2e-4. The exact-azimuth form meets it; the
    // literal formula (2) ignores the tilt's azimuth and fails it where the relief is not
    // aligned with u (visible seams where H or the tilt crosses the v axis).
    const Case cases[] = {
        {"sphere", "reference,relief=brdf-literal", 6.288e-12, 2e-4},
        {"bumpy-sphere", "reference,relief=brdf-literal", 0.0203, 2e-4},
        {"bumpy-sphere", "reference,relief=brdf-azimuth", 1.292e-06, 2e-4},
        {"torus", "reference,relief=brdf-literal", 8.119e-05, 2e-4},
        {"torus", "reference,relief=brdf-azimuth", 2.506e-09, 2e-4},
        {"plane", "reference,relief=brdf-literal", 0.004166, 2e-4},
        {"plane", "reference,relief=brdf-azimuth", 5.549e-05, 2e-4},
        {"plane", "reference,relief=parallax", 6.59e-05, 0},
        {"plane", "reference,relief=steep", 2.487e-05, 0},
    };
    for (const Case& c : cases) check(c);
    // Where the seed's parallax hands samples to pom: those seen at more than 60 deg from the
    // plane's normal. Both counts derived here from the render's camera: every sample centre's
    // ray meets z = 0 inside [-1, 1]^2 (a shaded sample), and V.z < cos 60 deg there (grazing).
    ShadeSettings ps = test_settings();
    ps.methods = parse_method_set("reference,relief=parallax");
    const ShadeResult pr = render(demo("plane").scene, ps);
    const int ws = ps.width_px * ps.supersampling, hs = ps.height_px * ps.supersampling;
    const DVec3 eye(pr.camera.eye), fwd = glm::normalize(DVec3(pr.camera.target) - eye);
    const DVec3 right = glm::normalize(glm::cross(fwd, DVec3(pr.camera.up))), up = glm::cross(right, fwd);
    const double focal = 0.5 * hs / std::tan(0.5 * pr.camera.fov_y_deg * kPi / 180);
    int64_t on_plane = 0, grazing = 0;
    for (int y = 0; y < hs; ++y)
        for (int x = 0; x < ws; ++x) {
            const DVec3 d = fwd + (x + 0.5 - 0.5 * ws) / focal * right + (0.5 * hs - (y + 0.5)) / focal * up;
            const double t = -eye.z / d.z;
            const DVec3 P = eye + t * d;
            if (!(t > 0) || std::abs(P.x) > 1 || std::abs(P.y) > 1) continue;
            ++on_plane;
            grazing += glm::normalize(eye - P).z < 0.5;
        }
    std::printf("plane parallax: %lld of %lld samples grazing (derived), %lld of %lld (counted)\n",
                static_cast<long long>(grazing), static_cast<long long>(on_plane),
                static_cast<long long>(pr.counters.relief.fallback_samples),
                static_cast<long long>(pr.counters.relief.samples));
    EXPECT_EQ(pr.counters.relief.samples, on_plane);
    EXPECT_EQ(pr.counters.relief.fallback_samples, grazing);
}

TEST(ShadeRender, DefaultMethodsAndCountersOnTheDemoScenes) {
    const Case cases[] = {
        {"sphere", "default", 1.582e-06, 1e-4},
        {"bumpy-sphere", "default", 1.684e-06, 1e-4},
        {"torus", "default", 1.352e-06, 1e-4},
        {"plane", "default", 3.516e-08, 1e-4},
    };
    for (const Case& c : cases) check(c);
    // No method of the default set leaves its range on the demo scenes.
    for (const char* name : {"sphere", "bumpy-sphere", "torus", "plane"}) {
        const ShadeCounters c = measure(demo(name).scene, "default").counters;
        EXPECT_EQ(c.unit.fallback_spans + c.unit.fallback_samples, 0) << name;
        EXPECT_EQ(c.texcoord.fallback_spans, 0) << name;
        EXPECT_EQ(c.brdf_fallback_samples, 0) << name;
    }
    // The additive method's step budget is exceeded on the minified spans near the silhouettes.
    // 187: a regression pin (span lengths follow the rasterization); the budget rule itself is
    // checked on constructed spans in ShadeMethods.TexcoordFallbacksOutsideTheirRanges.
    EXPECT_EQ(measure(demo("bumpy-sphere").scene, "reference,texcoord=additive").counters.texcoord.fallback_spans, 187);
}

TEST(ShadeRender, ResultsDoNotDependOnThreadCount) {
    ShadeSettings s = test_settings();
    s.methods = parse_method_set("unit=formula1,texcoord=bezier,brdf=w8");
    s.nthreads = 1;
    const ShadeResult a = render(demo("bumpy-sphere").scene, s);
    s.nthreads = 2;
    const ShadeResult b = render(demo("bumpy-sphere").scene, s);
    s.nthreads = 7;
    const ShadeResult c = render(demo("bumpy-sphere").scene, s);
    EXPECT_EQ(a.image.pixels, b.image.pixels);
    EXPECT_EQ(a.image.pixels, c.image.pixels);
    EXPECT_EQ(a.counters.unit.samples, c.counters.unit.samples);
    EXPECT_EQ(a.counters.spans, c.counters.spans);
    EXPECT_GT(a.counters.samples_shaded, 0);
}

namespace {

// A UV sphere of 4 segments and 3 rings: vertex normals 60 to 104 deg apart within a
// triangle, outside the ranges of the span methods (spans whose ends are more than 90 deg
// apart) and of the barycentric formula (30 deg). A flat normal map.
struct CoarseScene {
    Mesh mesh = make_uv_sphere(4, 3);
    Texture flat{Image(4, 4, 3, 0.0f), 3};
    ShadeScene scene;
    CoarseScene() {
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 4; ++x) flat.texel(x, y)[2] = 1.0f;
        scene = make_shade_scene(mesh, &flat, NormalMapInfo{});
    }
};

}  // namespace

TEST(ShadeRender, FallbacksEngageOutsideEachRange) {
    const CoarseScene coarse;
    // Spans whose ends are more than 90 deg apart (K < 0.5 inside): formula (1) and the
    // dichotomy methods compute those spans exactly; the barycentric formula falls back on
    // every triangle (vertex normals more than 30 deg apart).
    for (const char* m : {"reference,unit=formula1", "reference,unit=dichotomy-printed"}) {
        const Measured r = measure(coarse.scene, m);
        EXPECT_GT(r.counters.unit.fallback_spans, 0) << m;
        EXPECT_LT(r.nmse, 1e-2) << m;
    }
    const Measured bary = measure(coarse.scene, "reference,unit=barycentric");
    EXPECT_EQ(bary.counters.unit.fallback_triangles, bary.counters.unit.triangles);
    EXPECT_GT(bary.counters.unit.triangles, 0);
    EXPECT_LT(bary.nmse, 1e-12);  // every triangle exact
    // Neighbour angle over 23 deg: few samples per span (32^2, no supersampling).
    {
        ShadeSettings s = test_settings();
        s.width_px = s.height_px = 24;
        s.supersampling = 1;
        const Measured r = measure(coarse.scene, "reference,unit=dichotomy-average", s);
        EXPECT_GT(r.counters.unit.fallback_spans, 0);
    }
    // Grazing views: the plane seen 5 deg above its surface: all parallax samples use pom.
    {
        ShadeSettings s = test_settings();
        s.camera.elevation_deg = 5;
        const Measured r = measure(demo("plane").scene, "reference,relief=parallax", s);
        EXPECT_EQ(r.counters.relief.fallback_samples, r.counters.relief.samples);
        EXPECT_LT(r.nmse, 1e-14);
    }
    // Large depth ratios along spans: the plane seen from just above one corner.
    {
        ShadeSettings s = test_settings();
        s.camera = parse_camera_spec("eye=-1.05,-1.05,0.15:target=0.5,0.5,0:up=1,-1,0:fov=80");  // receding along rows
        for (const char* m : {"reference,texcoord=quadratic", "reference,texcoord=bezier", "reference,texcoord=span16"}) {
            const Measured r = measure(demo("plane").scene, m, s);
            EXPECT_GT(r.counters.texcoord.fallback_spans, 0) << m;
            EXPECT_LT(r.nmse, 1e-6) << m;  // measured 2.2e-7 (quadratic), 1.1e-9 (bezier), 4.4e-7 (span16)
        }
    }
    // n < k: the lobe is computed with pow.
    {
        ShadeSettings s = test_settings();
        s.material.exponent = 8;
        const Measured r = measure(demo("sphere").scene, "reference,brdf=w16", s);
        EXPECT_EQ(r.counters.brdf_fallback_samples, r.counters.brdf_samples);
        EXPECT_EQ(r.nmse, 0.0);
    }
}
