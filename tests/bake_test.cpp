// Ray-cast baking against the exact answer: each texel's own ray is intersected with the
// embedded asset's analytic surface, and the analytic normal there is compared with what
// the baked map gives back through the same frame (the shader's direction: decode, then
// T x + B y + N z). Also determinism, seams, padding, the map writers and the command's
// handling of bad input.
#include "bake/bake_maps.h"
#include "bake/embree_scene.h"
#include "bake/normal_encoding.h"
#include "bake/padding.h"
#include "bake/pn_patch.h"
#include "bake/ray_bake.h"
#include "core/error.h"
#include "core/image_io.h"
#include "mesh/assets.h"
#include "mesh/load.h"
#include "mesh/tangent_frames.h"
#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>

using namespace relief;
namespace fs = std::filesystem;

namespace {

struct AngleStats {
    double mean = 0, p99 = 0, max = 0;
    int64_t n = 0;
};

AngleStats summarize(std::vector<double> e) {
    AngleStats s;
    s.n = static_cast<int64_t>(e.size());
    if (e.empty()) return s;
    std::sort(e.begin(), e.end());
    double sum = 0;
    for (double v : e) sum += v;
    s.mean = sum / e.size();
    s.p99 = e[static_cast<std::size_t>(0.99 * (e.size() - 1))];
    s.max = e.back();
    return s;
}

std::string describe(const AngleStats& s) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "mean %.4f deg, p99 %.4f deg, max %.4f deg over %lld texels", s.mean, s.p99,
                  s.max, static_cast<long long>(s.n));
    return buf;
}

// The embedded assets are deterministic and slow-ish to build (the bumpy sphere has 388,800
// triangles): build each once per process.
const DemoAsset& asset(const std::string& name) {
    static std::map<std::string, std::unique_ptr<DemoAsset>> cache;
    auto& slot = cache[name];
    if (!slot) slot = std::make_unique<DemoAsset>(make_demo_asset(name));
    return *slot;
}

// Texel centres of a size x size map inside at least one of the mesh's (closed) UV
// triangles, counted here from the UV layout (not by the baker's rasterizer): the texels a
// bake must cover. On the UV sphere no centre lies on an island's outline.
int64_t covered_texel_centres(const Mesh& m, int size) {
    std::vector<char> hit(std::size_t(size) * size, 0);
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
        const DVec2 a(m.uv(t, 0)), b(m.uv(t, 1)), c(m.uv(t, 2));
        const double area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
        if (area == 0) continue;
        const double lo_u = std::min({a.x, b.x, c.x}), hi_u = std::max({a.x, b.x, c.x});
        const double lo_v = std::min({a.y, b.y, c.y}), hi_v = std::max({a.y, b.y, c.y});
        for (int y = std::max(0, int((1 - hi_v) * size) - 1); y < std::min(size, int((1 - lo_v) * size) + 1); ++y)
            for (int x = std::max(0, int(lo_u * size) - 1); x < std::min(size, int(hi_u * size) + 1); ++x) {
                const DVec2 p((x + 0.5) / size, 1.0 - (y + 0.5) / size);
                const double w1 = ((p.x - a.x) * (c.y - a.y) - (p.y - a.y) * (c.x - a.x)) / area;
                const double w2 = ((b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x)) / area;
                if (w1 >= 0 && w2 >= 0 && w1 + w2 <= 1) hit[std::size_t(y) * size + x] = 1;
            }
    }
    int64_t n = 0;
    for (char h : hit) n += h;
    return n;
}

// What a shader reconstructs from a stored tangent-space value v at the texel's own
// low-poly point: MikkTSpace normalize(v.x T + v.y B + v.z N) with the interpolated,
// unnormalized T and N and B = sign cross(N, T); normal-only: the seed's frame.
DVec3 world_from_tangent(const Mesh& low, const std::vector<Tangent>& tangents, TangentFrame frame, int tri,
                         const DVec3& c, DVec3 v) {
    DVec3 N(0), T(0);
    for (int k = 0; k < 3; ++k) {
        N += c[k] * DVec3(low.normal(tri, k));
        if (frame == TangentFrame::MikkTSpace) T += c[k] * DVec3(Vec3(tangents[3 * tri + k]));
    }
    if (frame == TangentFrame::MikkTSpace) {
        const double sign = tangents[3 * tri].w < 0 ? -1.0 : 1.0;
        const DVec3 B = sign * glm::cross(N, T);
        return glm::normalize(v.x * T + v.y * B + v.z * N);
    }
    const Frame f = normal_only_frame(Vec3(glm::normalize(N)));
    return glm::normalize(v.x * DVec3(f.t) + v.y * DVec3(f.b) + v.z * DVec3(f.n));
}

struct Accuracy {
    AngleStats tangent;   ///< float tangent-space map through its frame
    AngleStats object;    ///< float object-space map
    int64_t reference_misses = 0;
    BakeStats stats;
};

// Compares each baked texel of `r` (baked from `a` with `s` and record_texels) with the
// analytic normal at the exact intersection of the texel's own ray. `storage`, when given,
// stores the tangent map with `encoding` and that channel storage first.
Accuracy evaluate(const DemoAsset& a, const BakeSettings& s, const BakeResult& r,
                  NormalEncoding encoding = NormalEncoding::Rgb, std::optional<ChannelStorage> storage = std::nullopt) {
    std::vector<Tangent> tangents;
    if (s.frame == TangentFrame::MikkTSpace) tangents = compute_mikktspace_tangents(a.low);
    std::vector<double> et, eo;
    Accuracy acc;
    acc.stats = r.stats;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            const std::size_t i = std::size_t(y) * s.width + x;
            if (r.texel_state[i] != TexelState::Baked) continue;
            const SceneRay& ray = r.texel_ray[i];
            const DVec3 o(ray.org), d(ray.dir);
            const auto t = a.surface->intersect(o, d, 0.0, ray.tfar, 96);
            if (!t) {
                ++acc.reference_misses;
                continue;
            }
            const DVec3 exact = a.surface->normal(o + *t * d);
            const float* tp = r.tangent.texel(x, y);
            Vec3 v(tp[0], tp[1], tp[2]);
            if (storage) {
                float ch[3], q[3];
                encode_normal(encoding, true, v, ch);
                for (int c = 0; c < encoding_channels(encoding); ++c) q[c] = quantize_channel(ch[c], *storage);
                v = decode_normal(encoding, true, q);
            }
            if (s.green == GreenConvention::DirectX) v.y = -v.y;
            const DVec3 world = world_from_tangent(a.low, tangents, s.frame, r.texel_tri[i], r.texel_bary[i], DVec3(v));
            et.push_back(angle_deg(world, exact));
            const float* op = r.object.texel(x, y);
            eo.push_back(angle_deg(DVec3(op[0], op[1], op[2]), exact));
        }
    acc.tangent = summarize(et);
    acc.object = summarize(eo);
    return acc;
}

Accuracy measure(const DemoAsset& a, BakeSettings s) {
    s.record_texels = true;
    return evaluate(a, s, bake_from_high(a.low, nullptr, a.high, s));
}

// ---- files and the command ----------------------------------------------------------------

using relief::tests::TempDir;  // a unique directory per object (tests/support/temp_dir.h)

// `relief bake args`: exit status, stdout and stderr.
std::pair<int, std::string> run(const std::string& args) { return tests::run_relief("bake " + args, tests::Capture::Both); }

// The sphere asset (49k-triangle high poly) written once for the command tests.
const TempDir& sphere_files() {
    static TempDir dir;
    static bool written = false;
    if (!written) {
        const DemoAsset& a = asset("sphere");
        write_obj(dir / "low.obj", a.low);
        write_ply(dir / "high.ply", a.high);
        Mesh far = a.high;
        for (Vec3& p : far.positions) p.x += 10.0f;
        write_ply(dir / "far.ply", far);
        write_obj(dir / "cage_other.obj", make_uv_sphere(16, 9));
        Mesh cage = a.low;
        for (Vec3& p : cage.positions) p *= 1.05f;
        write_obj(dir / "cage.obj", cage);
        written = true;
    }
    return dir;
}

}  // namespace

// ---- accuracy against the analytic surfaces ---------------------------------------------

TEST(RayBake, BumpySphereMikkTSpaceAt512) {
    // Issue 3's case (388,800-triangle high poly over the 1,024-triangle UV sphere) at 512^2;
    // 1024^2 and 2048^2 are in DISABLED_BumpySphereFullSize (docs/bake.md has the figures).
    BakeSettings s;
    s.width = s.height = 512;
    s.refinement = HitRefinement::PN;  // (the default is flat: docs/bake.md, "High-poly normal")
    const Accuracy pn = measure(asset("bumpy-sphere"), s);
    s.refinement = HitRefinement::Flat;
    const Accuracy flat = measure(asset("bumpy-sphere"), s);
    std::printf("bumpy-sphere 512^2 mikktspace pn:   %s\n", describe(pn.tangent).c_str());
    std::printf("bumpy-sphere 512^2 object pn:       %s\n", describe(pn.object).c_str());
    std::printf("bumpy-sphere 512^2 mikktspace flat: %s\n", describe(flat.tangent).c_str());
    EXPECT_EQ(pn.reference_misses, 0);
    EXPECT_EQ(pn.stats.sample_misses, 0);
    EXPECT_EQ(pn.stats.refine_fallbacks, 0);
    EXPECT_EQ(pn.tangent.n, covered_texel_centres(asset("bumpy-sphere").low, 512));
    // Issue 3: mean <= 0.12, p99 <= 0.5 degrees (Blender 3.4: 0.106 / 0.46). Measured:
    // pn 0.0014 / 0.0072 / max 0.0231, flat 0.0111 / 0.0309 / 0.0461.
    EXPECT_LT(pn.tangent.mean, 0.0017);
    EXPECT_LT(pn.tangent.p99, 0.0085);
    EXPECT_LT(pn.tangent.max, 0.028);
    EXPECT_LT(pn.object.mean, 0.0017);
    EXPECT_LT(pn.object.max, 0.028);
    EXPECT_LT(flat.tangent.mean, 0.013);
    EXPECT_LT(flat.tangent.p99, 0.036);
    EXPECT_LT(flat.tangent.max, 0.055);
}

TEST(RayBake, DISABLED_BumpySphereFullSize) {
    // The measurement; run with --gtest_also_run_disabled_tests (takes ~1 min).
    for (int size : {1024, 2048})
        for (HitRefinement ref : {HitRefinement::PN, HitRefinement::Flat})
            for (TangentFrame frame : {TangentFrame::MikkTSpace, TangentFrame::NormalOnly}) {
                BakeSettings s;
                s.width = s.height = size;
                s.refinement = ref;
                s.frame = frame;
                const Accuracy acc = measure(asset("bumpy-sphere"), s);
                std::printf("%d^2 %-4s %-11s tangent: %s\n", size, std::string(to_string(ref)).c_str(),
                            std::string(to_string(frame)).c_str(), describe(acc.tangent).c_str());
                if (frame == TangentFrame::MikkTSpace)
                    std::printf("%d^2 %-4s object:              %s\n", size, std::string(to_string(ref)).c_str(),
                                describe(acc.object).c_str());
                EXPECT_LT(acc.tangent.mean, 0.12);
                EXPECT_LT(acc.tangent.p99, 0.5);
            }
}

TEST(RayBake, EveryAssetFrameAndConvention) {
    // The other embedded assets at 256^2, each frame; the DirectX map is the OpenGL map with
    // green negated, bit for bit.
    struct Case {
        const char* asset;
        TangentFrame frame;
        double mean, p99, max;  // bounds (measured x ~1.2, rounded up)
    };
    const Case cases[] = {
        {"sphere", TangentFrame::MikkTSpace, 0.00015, 0.0005, 0.0008},
        {"sphere", TangentFrame::NormalOnly, 0.00015, 0.0005, 0.0008},
        {"torus", TangentFrame::MikkTSpace, 0.001, 0.0025, 0.0032},
        {"torus", TangentFrame::NormalOnly, 0.001, 0.0025, 0.0032},
        // The plane's high poly (a 256 x 256 grid) is coarse for its rivets and grooves: the
        // error here is its own tessellation's (flat: mean 0.29, p99 5.9, max 13.3).
        {"plane", TangentFrame::MikkTSpace, 0.18, 3.4, 9.2},
        {"plane", TangentFrame::NormalOnly, 0.18, 3.4, 9.2},
    };
    for (const Case& c : cases) {
        BakeSettings s;
        s.width = s.height = 256;
        s.frame = c.frame;
        s.refinement = HitRefinement::PN;  // the bounds are pn's (the default is flat)
        const Accuracy acc = measure(asset(c.asset), s);
        std::printf("%-6s %-11s tangent: %s\n", c.asset, std::string(to_string(c.frame)).c_str(),
                    describe(acc.tangent).c_str());
        std::printf("%-6s %-11s object:  %s\n", c.asset, std::string(to_string(c.frame)).c_str(),
                    describe(acc.object).c_str());
        EXPECT_EQ(acc.reference_misses, 0) << c.asset;
        EXPECT_EQ(acc.stats.sample_misses, 0) << c.asset;
        EXPECT_LT(acc.tangent.mean, c.mean) << c.asset;
        EXPECT_LT(acc.tangent.p99, c.p99) << c.asset;
        EXPECT_LT(acc.tangent.max, c.max) << c.asset;
        EXPECT_LT(acc.object.max, c.max) << c.asset;
    }
    BakeSettings s;
    s.width = s.height = 128;
    const DemoAsset& a = asset("torus");
    const BakeResult gl = bake_from_high(a.low, nullptr, a.high, s);
    s.green = GreenConvention::DirectX;
    const BakeResult dx = bake_from_high(a.low, nullptr, a.high, s);
    ASSERT_EQ(gl.tangent.pixels.size(), dx.tangent.pixels.size());
    for (std::size_t i = 0; i < gl.tangent.pixels.size(); ++i)
        ASSERT_EQ(gl.tangent.pixels[i], (i % 3 == 1 ? -1.0f : 1.0f) * dx.tangent.pixels[i]) << i;
}

TEST(RayBake, StoredEncodings) {
    // The bumpy sphere's tangent map stored in each encoding and depth, decoded and taken
    // through the MikkTSpace frame: the storage error on top of the bake's.
    struct Case {
        NormalEncoding enc;
        ChannelStorage storage;
        const char* name;
        double mean, p99;
    };
    const Case cases[] = {
        // Measured (mean / p99): rgb 8 0.174 / 0.297, 16 0.0016 / 0.0074, half 0.0164 / 0.0346;
        // polar 8 0.105 / 0.197, 16 0.0015 / 0.0073, half 0.0123 / 0.0245; octahedral 8
        // 0.147 / 0.274, 16 0.0015 / 0.0074. 16-bit adds nothing to the bake's own error.
        {NormalEncoding::Rgb, ChannelStorage::unorm(8), "rgb 8", 0.21, 0.36},
        {NormalEncoding::Rgb, ChannelStorage::unorm(16), "rgb 16", 0.002, 0.009},
        {NormalEncoding::Rgb, ChannelStorage::half(), "rgb half", 0.02, 0.042},
        {NormalEncoding::Polar, ChannelStorage::unorm(8), "polar 8", 0.13, 0.24},
        {NormalEncoding::Polar, ChannelStorage::unorm(16), "polar 16", 0.002, 0.009},
        {NormalEncoding::Polar, ChannelStorage::half(), "polar half", 0.015, 0.03},
        {NormalEncoding::Octahedral, ChannelStorage::unorm(8), "octahedral 8", 0.18, 0.33},
        {NormalEncoding::Octahedral, ChannelStorage::unorm(16), "octahedral 16", 0.002, 0.009},
    };
    BakeSettings s;
    s.width = s.height = 256;
    s.refinement = HitRefinement::PN;  // the figures are on top of pn's bake error (the default is flat)
    s.record_texels = true;
    const BakeResult r = bake_from_high(asset("bumpy-sphere").low, nullptr, asset("bumpy-sphere").high, s);
    for (const Case& c : cases) {
        const Accuracy acc = evaluate(asset("bumpy-sphere"), s, r, c.enc, c.storage);
        std::printf("bumpy-sphere 256^2 %-14s %s\n", c.name, describe(acc.tangent).c_str());
        EXPECT_LT(acc.tangent.mean, c.mean) << c.name;
        EXPECT_LT(acc.tangent.p99, c.p99) << c.name;
    }
}

TEST(RayBake, TexelsAcrossTheUvSeamAgree) {
    // The UV sphere's seam runs down u = 0 | u = 1: column 0 and column W-1 of a row are one
    // texel apart on the surface but belong to different triangles whose MikkTSpace tangents
    // are computed separately (unwelded corners), so the stored tangent-space values differ
    // across the seam by design. What must agree is what a shader reconstructs: each texel
    // decoded through its own frame. Extrapolating each row of reconstructed normals
    // linearly across the seam must predict the other side as well as it predicts the next
    // texel inside the same row.
    const DemoAsset& a = asset("bumpy-sphere");
    BakeSettings s;
    s.width = s.height = 256;
    s.record_texels = true;
    const BakeResult r = bake_from_high(a.low, nullptr, a.high, s);
    const std::vector<Tangent> tangents = compute_mikktspace_tangents(a.low);
    auto world = [&](int x, int y) {
        x = (x + 256) % 256;
        const std::size_t i = std::size_t(y) * 256 + x;
        const float* p = r.tangent.texel(x, y);
        return world_from_tangent(a.low, tangents, TangentFrame::MikkTSpace, r.texel_tri[i], r.texel_bary[i],
                                  DVec3(p[0], p[1], p[2]));
    };
    auto tangent_value = [&](int x, int y) {
        const float* p = r.tangent.texel((x + 256) % 256, y);
        return DVec3(p[0], p[1], p[2]);
    };
    double worst_ratio = 0, worst_raw_ratio = 0;
    for (int y = 16; y < 240; ++y) {  // away from the poles
        auto err = [&](auto&& f, int x) { return angle_deg(f(x, y), 2.0 * f(x - 1, y) - f(x - 2, y)); };
        double inside = 0, inside_raw = 0;
        for (int x = 2; x < 256; ++x) {
            inside = std::max(inside, err(world, x));
            inside_raw = std::max(inside_raw, err(tangent_value, x));
        }
        worst_ratio = std::max(worst_ratio, std::max(err(world, 0), err(world, 1)) / inside);
        worst_raw_ratio = std::max(worst_raw_ratio, std::max(err(tangent_value, 0), err(tangent_value, 1)) / inside_raw);
    }
    std::printf("seam: worst (across / inside) extrapolation error: %.3f reconstructed, %.3f raw tangent values\n",
                worst_ratio, worst_raw_ratio);
    EXPECT_LT(worst_ratio, 1.0);
    EXPECT_GT(worst_raw_ratio, 2.0);  // the frames do differ across the seam (the test can fail)
}

TEST(RayBake, DeterministicForAnyThreadCount) {
    const DemoAsset& a = asset("bumpy-sphere");
    BakeSettings s;
    s.width = s.height = 256;
    s.samples = 2;
    s.nthreads = 1;
    const BakeResult one = bake_from_high(a.low, nullptr, a.high, s);
    s.nthreads = 2;
    const BakeResult two = bake_from_high(a.low, nullptr, a.high, s);
    ASSERT_EQ(one.tangent.pixels.size(), two.tangent.pixels.size());
    EXPECT_EQ(0, std::memcmp(one.tangent.pixels.data(), two.tangent.pixels.data(), one.tangent.pixels.size() * 4));
    EXPECT_EQ(0, std::memcmp(one.object.pixels.data(), two.object.pixels.data(), one.object.pixels.size() * 4));
    EXPECT_EQ(0, std::memcmp(one.distance.pixels.data(), two.distance.pixels.data(), one.distance.pixels.size() * 4));
    EXPECT_EQ(one.stats.rays, two.stats.rays);
}

TEST(RayBake, SupersamplingCageAndBackfaces) {
    const DemoAsset& a = asset("sphere");
    BakeSettings s;
    s.width = s.height = 128;
    const BakeResult one = bake_from_high(a.low, nullptr, a.high, s);
    // 3 x 3 samples: 9 rays per interior texel, full coverage inside, and normals that differ
    // from the texel-centre ones only by the box filter's effect on a smooth sphere.
    s.samples = 3;
    const BakeResult nine = bake_from_high(a.low, nullptr, a.high, s);
    EXPECT_GT(nine.stats.samples, 8 * one.stats.samples);
    EXPECT_LE(nine.stats.samples, 9 * one.stats.samples + 9 * 2 * 128 * 4);
    double worst = 0;
    int64_t full = 0;
    for (int y = 9; y < 119; ++y)  // below the pole fans, whose UV teeth leave gaps
        for (int x = 1; x < 127; ++x) {
            const std::size_t i = std::size_t(y) * 128 + x;
            if (one.texel_state[i] != TexelState::Baked || nine.texel_state[i] != TexelState::Baked) continue;
            const float* p = one.object.pixels.data() + 3 * i;
            const float* q = nine.object.pixels.data() + 3 * i;
            worst = std::max(worst, angle_deg(Vec3(p[0], p[1], p[2]), Vec3(q[0], q[1], q[2])));
            // Inside the sphere's single island every sub-sample is covered and hits.
            EXPECT_EQ(nine.coverage.pixels[i], 1.0f) << x << "," << y;
            ++full;
        }
    EXPECT_EQ(full, (119 - 9) * (127 - 1));  // every texel of the window: no texel missed or uncovered
    std::printf("3x3 samples vs 1: worst difference %.3f deg\n", worst);
    EXPECT_LT(worst, 0.07);  // measured 0.051: the box filter over a texel of a smooth sphere

    // A cage: the low poly inflated by 5 % along its normals gives the same object normals.
    Mesh cage = a.low;
    for (std::size_t v = 0; v < cage.positions.size(); ++v) cage.positions[v] *= 1.05f;
    s.samples = 1;
    const BakeResult caged = bake_from_high(a.low, &cage, a.high, s);
    EXPECT_EQ(caged.stats.sample_misses, 0);
    double worst_cage = 0;
    for (std::size_t i = 0; i < one.texel_state.size(); ++i) {
        if (one.texel_state[i] != TexelState::Baked) continue;
        const float* p = one.object.pixels.data() + 3 * i;
        const float* q = caged.object.pixels.data() + 3 * i;
        worst_cage = std::max(worst_cage, angle_deg(Vec3(p[0], p[1], p[2]), Vec3(q[0], q[1], q[2])));
    }
    std::printf("cage vs auto-cage: worst difference %.6f deg\n", worst_cage);
    EXPECT_LT(worst_cage, 5e-5);  // measured 6e-6 deg (8x): the cage's and the auto-cage's rays land ~1e-7 apart

    // Inside-out high poly: only back faces on every segment; they are used, and counted.
    Mesh flipped = a.high;
    for (Tri& t : flipped.triangles) std::swap(t[1], t[2]);
    for (Tri& t : flipped.normal_tris) std::swap(t[1], t[2]);
    const BakeResult inside_out = bake_from_high(a.low, nullptr, flipped, s);
    EXPECT_EQ(inside_out.stats.backface_hits, inside_out.stats.samples);
    EXPECT_EQ(inside_out.stats.sample_misses, 0);
}

TEST(RayBake, BadInputsAreClearErrors) {
    const DemoAsset& a = asset("sphere");
    BakeSettings s;
    s.width = s.height = 64;
    auto message = [&](const Mesh& low, const Mesh* cage, const Mesh& high, const BakeSettings& st) -> std::string {
        try {
            bake_from_high(low, cage, high, st);
        } catch (const Error& e) {
            return e.what();
        }
        return "";
    };
    const Mesh other = make_uv_sphere(16, 9);
    EXPECT_NE(message(a.low, &other, a.high, s).find("the cage must have the low poly's topology"), std::string::npos);
    Mesh far = a.high;
    for (Vec3& p : far.positions) p.x += 10.0f;
    EXPECT_NE(message(a.low, nullptr, far, s).find("misses the low poly entirely"), std::string::npos);
    Mesh outside = a.low;
    for (Vec2& uv : outside.uvs) uv += Vec2(3.0f, 0.0f);
    EXPECT_NE(message(outside, nullptr, a.high, s).find("no texel"), std::string::npos);
    Mesh no_uv = a.low;
    no_uv.uv_tris.clear();
    EXPECT_NE(message(no_uv, nullptr, a.high, s).find("no texture coordinates"), std::string::npos);
    BakeSettings big = s;
    big.width = 100000;
    EXPECT_NE(message(a.low, nullptr, a.high, big).find("outside 1.."), std::string::npos);
    BakeSettings many = s;
    many.samples = 17;
    EXPECT_NE(message(a.low, nullptr, a.high, many).find("samples"), std::string::npos);
}

// ---- padding, scene, patch, map files ----------------------------------------------------

TEST(BakeMaps, PaddingFillsFromTheNearestIsland) {
    // Two constant islands (values 1 and 3) in a 32 x 8 strip, columns 2-5 and 26-29.
    Image img(32, 8, 1, 0.0f);
    std::vector<uint8_t> known(32 * 8, 0);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 32; ++x) {
            if (x >= 2 && x <= 5) { img.at(x, y) = 1.0f; known[y * 32 + x] = 1; }
            if (x >= 26 && x <= 29) { img.at(x, y) = 3.0f; known[y * 32 + x] = 1; }
        }
    PaddingOptions o;
    o.radius_px = 2;
    Image two = img;
    EXPECT_EQ(pad_image(two, known, o), 8 * (2 + 2 + 2 + 2));
    EXPECT_EQ(two.at(0, 3), 1.0f);
    EXPECT_EQ(two.at(7, 3), 1.0f);
    EXPECT_EQ(two.at(8, 3), 0.0f);   // 3 texels out: beyond the radius
    EXPECT_EQ(two.at(24, 3), 3.0f);
    EXPECT_EQ(two.at(31, 3), 3.0f);
    o.radius_px = kInfinitePadding;
    Image inf = img;
    EXPECT_EQ(pad_image(inf, known, o), 8 * (32 - 8));
    for (int x = 0; x < 32; ++x) {
        // Nearest island wins; the two fronts meet between columns 15 and 16.
        const float want = x <= 15 ? 1.0f : 3.0f;
        EXPECT_EQ(inf.at(x, 4), want) << x;
    }
    // Push-pull also fills everything, but blends the islands in between.
    o.method = PaddingMethod::PushPull;
    Image pp = img;
    EXPECT_EQ(pad_image(pp, known, o), 8 * (32 - 8));
    EXPECT_GT(pp.at(15, 4), 1.05f);
    EXPECT_LT(pp.at(15, 4), 2.95f);
    // Unit vectors stay unit.
    Image n(4, 1, 3, 0.0f);
    std::vector<uint8_t> k2 = {1, 0, 0, 1};
    n.texel(0, 0)[0] = 1.0f;
    n.texel(3, 0)[1] = 1.0f;
    PaddingOptions u;
    u.radius_px = kInfinitePadding;
    u.unit_channels = 3;
    pad_image(n, k2, u);
    for (int x = 0; x < 4; ++x) {
        const float* p = n.texel(x, 0);
        EXPECT_NEAR(p[0] * p[0] + p[1] * p[1] + p[2] * p[2], 1.0f, 1e-6f) << x;
    }
}

TEST(BakeMaps, EmbreeSceneModesAndBackfaceCulling) {
    Mesh tri;
    tri.name = "one triangle";
    tri.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};  // counter-clockwise seen from +z
    tri.triangles = {Tri{0, 1, 2}};
    const EmbreeScene scene(tri);
    SceneRay down{{0.25f, 0.25f, 1.0f}, 0.0f, {0, 0, -1}, 10.0f};  // sees the front face
    SceneRay up{{0.25f, 0.25f, -1.0f}, 0.0f, {0, 0, 1}, 10.0f};    // sees the back face
    for (RayMode m : all_ray_modes()) {
        SceneHit h[2];
        const SceneRay rays[2] = {down, up};
        scene.intersect(rays, h, m, false);
        EXPECT_TRUE(h[0].hit() && h[1].hit()) << to_string(m);
        EXPECT_FLOAT_EQ(h[0].t, 1.0f);
        EXPECT_FLOAT_EQ(h[0].u, 0.25f);
        EXPECT_GT(h[0].ng.z, 0.0f);  // Embree's Ng is the counter-clockwise normal
        scene.intersect(rays, h, m, true);
        EXPECT_TRUE(h[0].hit()) << to_string(m);
        EXPECT_FALSE(h[1].hit()) << to_string(m);
    }
    // The three ray APIs agree bit for bit on a real batch.
    const DemoAsset& a = asset("torus");
    BakeSettings s;
    s.width = s.height = 64;
    s.record_texels = true;
    const BakeResult r = bake_from_high(a.low, nullptr, a.high, s);
    std::vector<SceneRay> rays;
    for (std::size_t i = 0; i < r.texel_tri.size(); ++i)
        if (r.texel_tri[i] >= 0) rays.push_back(r.texel_ray[i]);
    const EmbreeScene torus(a.high);
    std::vector<SceneHit> ref(rays.size()), other(rays.size());
    torus.intersect(rays, ref, RayMode::Single);
    for (RayMode m : all_ray_modes()) {
        torus.intersect(rays, other, m);
        for (std::size_t i = 0; i < rays.size(); ++i) {
            ASSERT_EQ(ref[i].prim, other[i].prim) << to_string(m) << " ray " << i;
            ASSERT_EQ(ref[i].t, other[i].t) << to_string(m) << " ray " << i;
        }
    }
}

TEST(BakeMaps, PNPatchReproducesFlatAndSphere) {
    // Equal normals: the flat triangle exactly.
    const std::array<DVec3, 3> p{DVec3(0, 0, 0), DVec3(1, 0, 0), DVec3(0, 1, 0)};
    const std::array<DVec3, 3> up{DVec3(0, 0, 1), DVec3(0, 0, 1), DVec3(0, 0, 1)};
    const PNPatch flat = PNPatch::make(p, up);
    const DVec3 q = flat.position(0.2, 0.3);
    EXPECT_NEAR(q.x, 0.3, 1e-15);
    EXPECT_NEAR(q.y, 0.5, 1e-15);  // c1 P1 + c2 P2 + c3 P3 with c = (0.2, 0.3, 0.5)
    EXPECT_NEAR(q.z, 0.0, 1e-15);
    // A triangle on the unit sphere with exact normals: the patch interpolates the corners
    // and is far closer to the sphere than the flat triangle at its centre.
    const std::array<DVec3, 3> s{glm::normalize(DVec3(1, 0, 0)), glm::normalize(DVec3(1, 0.3, 0)),
                                 glm::normalize(DVec3(1, 0, 0.3))};
    const PNPatch curved = PNPatch::make(s, s);
    for (int k = 0; k < 3; ++k)
        EXPECT_LT(glm::length(curved.position(k == 0, k == 1) - s[k]), 1e-15);
    const DVec3 centre = curved.position(1.0 / 3, 1.0 / 3);
    const double flat_gap = 1.0 - glm::length((s[0] + s[1] + s[2]) / 3.0);
    EXPECT_LT(std::abs(1.0 - glm::length(centre)), 0.1 * flat_gap);
    // Newton from the flat hit lands on the patch.
    const DVec3 o = 1.2 * glm::normalize(s[0] + s[1] + s[2]), d = -glm::normalize(o);
    const auto x = curved.intersect(o, d, DVec3(1.0 / 3, 1.0 / 3, 0.0));
    ASSERT_TRUE(x.has_value());
    EXPECT_LT(glm::length(curved.position(x->c1, x->c2) - (o + x->t * d)), 1e-12);
}

TEST(BakeMaps, MapNamesPathsAndMetadata) {
    EXPECT_EQ(bake_map_path("out/a.png", BakeMap::Normal), "out/a.png");
    EXPECT_EQ(bake_map_path("out/a.png", BakeMap::Object), "out/a_object.png");
    EXPECT_EQ(bake_map_path("out/a.png", BakeMap::Height), "out/a_height.exr");
    EXPECT_EQ(bake_map_path("a.exr", BakeMap::Mask), "a_mask.png");
    EXPECT_EQ(parse_bake_map_list("normal, cosine,normal").size(), 2u);
    try {
        parse_bake_map_list("normal,bogus");
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("unknown map 'bogus'"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("octahedral"), std::string::npos);  // lists the valid names
    }
    // Written maps carry what shade/compare need to read them without flags.
    const DemoAsset& a = asset("sphere");
    BakeSettings s;
    s.width = s.height = 64;
    s.green = GreenConvention::DirectX;
    s.frame = TangentFrame::NormalOnly;
    BakeResult r = bake_from_high(a.low, nullptr, a.high, s);
    BakeFields f;
    f.width = f.height = 64;
    f.tangent = r.tangent;
    f.object = r.object;
    f.known.resize(r.texel_state.size());
    for (std::size_t i = 0; i < f.known.size(); ++i) f.known[i] = r.texel_state[i] == TexelState::Baked;
    f.tangent_info.frame = s.frame;
    f.tangent_info.green = s.green;
    pad_fields(f, PaddingOptions{});
    const TempDir dir;
    MapWriteOptions w;
    w.options_text = "test";
    const auto paths = write_bake_maps({BakeMap::Normal, BakeMap::Object, BakeMap::Polar, BakeMap::Cosine}, f,
                                       dir / "m.png", w);
    ASSERT_EQ(paths.size(), 4u);
    const Image normal = read_image(paths[0]);
    const NormalMapInfo ni = get_normal_map_info(normal, paths[0]);
    EXPECT_TRUE(ni.from_metadata);
    EXPECT_EQ(ni.space, NormalSpace::Tangent);
    EXPECT_EQ(ni.frame, TangentFrame::NormalOnly);
    EXPECT_EQ(ni.green, GreenConvention::DirectX);
    EXPECT_EQ(normal.attribute(kMetaOptions), "test");
    EXPECT_EQ(normal.attribute("file:pixel_type"), "uint16");
    const NormalMapInfo oi = get_normal_map_info(read_image(paths[1]), paths[1]);
    EXPECT_EQ(oi.space, NormalSpace::Object);
    const Image polar = read_image(paths[2]);
    EXPECT_EQ(get_normal_map_info(polar, paths[2]).encoding, NormalEncoding::Polar);
    EXPECT_EQ(polar.channels, 3);  // PNG: a zero third channel, never grey + alpha
    const Image cosine = read_image(paths[3]);
    EXPECT_EQ(cosine.attribute(kMetaKind), "cosine");
    EXPECT_EQ(cosine.channels, 4);
    // The stored normal decodes to the baked one within 16-bit quantization.
    for (int y = 8; y < 56; y += 7)
        for (int x = 0; x < 64; x += 9) {
            if (r.texel_state[std::size_t(y) * 64 + x] != TexelState::Baked) continue;
            const Vec3 dec = decode_normal(NormalEncoding::Rgb, true, normal.texel(x, y));
            const float* b = r.tangent.texel(x, y);
            EXPECT_LT(angle_deg(dec, Vec3(b[0], b[1], b[2])), 0.005) << x << "," << y;
        }
    // No temporary files are left behind.
    EXPECT_EQ(dir.file_count(), 4u);
}

// ---- the command --------------------------------------------------------------------------

TEST(BakeCommand, WritesTheRequestedMapsAndASummary) {
    const TempDir& in = sphere_files();
    const TempDir out;
    const auto [rc, text] = run(in / "low.obj" + " --high " + in / "high.ply" + " -o " + out / "n.png" +
                                " --size 96 --maps normal,object,polar,cosine,height,mask --padding inf");
    EXPECT_EQ(rc, 0) << text;
    for (const char* f : {"n.png", "n_object.png", "n_polar.png", "n_cosine.png", "n_height.exr", "n_mask.png"})
        EXPECT_TRUE(fs::exists(out / f)) << f << "\n" << text;
    EXPECT_EQ(out.file_count(), 6u);
    EXPECT_NE(text.find("texels"), std::string::npos) << text;
    EXPECT_NE(text.find("rays"), std::string::npos) << text;
    EXPECT_NE(text.find("misses"), std::string::npos) << text;
    EXPECT_NE(text.find("BVH"), std::string::npos) << text;
    const Image n = read_image(out / "n.png");
    EXPECT_EQ(n.width, 96);
    EXPECT_EQ(n.channels, 3);
    // Infinite padding: no texel of the normal map is left black.
    for (int y = 0; y < 96; ++y)
        for (int x = 0; x < 96; ++x) ASSERT_GT(n.at(x, y, 2), 0.4f) << x << "," << y;
    // The height-map path: a 16-bit ramp h = x / 64 with --scale 8 has slope 8 / 64 per texel
    // along +u, so every normal is normalize(-0.125, 0, 1).
    const TempDir hdir;
    Image ramp(64, 32, 1);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 64; ++x) ramp.at(x, y) = x / 64.0f;
    write_image(hdir / "ramp.png", ramp);
    const auto [rc2, text2] = run("--height " + hdir / "ramp.png" + " --scale 8 -o " + hdir / "h.exr" +
                                  " --maps normal,cosine --depth float");
    EXPECT_EQ(rc2, 0) << text2;
    const Image h = read_image(hdir / "h.exr");
    EXPECT_EQ(h.width, 64);
    EXPECT_EQ(h.height, 32);
    const Vec3 want = glm::normalize(Vec3(-0.125f, 0.0f, 1.0f));
    // The 16-bit PNG's rounding of the heights x / 64 is all that remains: measured 1.1e-4 deg
    // (docs/maps.md, PlaneIsExactToTheBorder: 1.2e-4); bound 5e-4 here and below (4.5x).
    constexpr double kOwnSize = 5e-4;
    for (int x = 0; x < 64; x += 5) {
        const Vec3 got = decode_normal(NormalEncoding::Rgb, true, h.texel(x, 16));
        EXPECT_LT(angle_deg(got, want), kOwnSize) << x;
    }
    EXPECT_TRUE(fs::exists(hdir / "h_cosine.exr"));
    EXPECT_NE(h.attribute(kMetaOptions).find("source-size=64x32 size=64x32 resample=none"), std::string::npos)
        << h.attribute(kMetaOptions);
    // --size resamples; the slope (in the height map's texels) and so the normal stay the
    // same at any size, non-uniform ones included, up to the border (clamp extends the ramp).
    for (const char* size : {"128x64", "32x16", "100x7"}) {
        const auto [rc4, text4] = run("--height " + hdir / "ramp.png" + " --scale 8 -o " + hdir / "r.exr" +
                                      " --depth float --size " + size);
        EXPECT_EQ(rc4, 0) << text4;
        const Image r = read_image(hdir / "r.exr");
        EXPECT_EQ(std::to_string(r.width) + "x" + std::to_string(r.height), size);
        // Resampled: measured max 0.0059 (128x64, 100x7) and 0.0029 deg (32x16), the float
        // arithmetic of OIIO's warp on the 16-bit heights; bound 0.01 (1.7x).
        for (int y = 0; y < r.height; ++y)
            for (int x = 0; x < r.width; ++x) {
                const Vec3 got = decode_normal(NormalEncoding::Rgb, true, r.texel(x, y));
                ASSERT_LT(angle_deg(got, want), 0.01) << size << " " << x << "," << y;
            }
        EXPECT_NE(r.attribute(kMetaOptions).find(std::string("source-size=64x32 size=") + size +
                                                 " resample=catmull-rom:heights-up,slopes-down"),
                  std::string::npos)
            << r.attribute(kMetaOptions);
        EXPECT_NE(text4.find("resampled to"), std::string::npos) << text4;
    }

    // Without --scale, a height map's relief:height_scale / relief:extent metadata (world
    // units of a stored 1.0, world width) give it: 0.5 * 64 / 4 = 8 texels, the same normals
    // as --scale 8 above; an explicit --scale wins; a map without the metadata gets 1.
    Image tagged = ramp;
    tagged.attributes["relief:height_scale"] = "0.5";
    tagged.attributes["relief:extent"] = "4";
    write_image(hdir / "tagged.png", tagged);
    const auto [rc5, text5] = run("--height " + hdir / "tagged.png" + " -o " + hdir / "t.exr" + " --depth float");
    EXPECT_EQ(rc5, 0) << text5;
    EXPECT_NE(text5.find("--scale 8 texels from"), std::string::npos) << text5;
    const Image t = read_image(hdir / "t.exr");
    for (int x = 0; x < 64; x += 7)
        EXPECT_LT(angle_deg(decode_normal(NormalEncoding::Rgb, true, t.texel(x, 16)), want), kOwnSize) << x;
    const auto [rc6, text6] = run("--height " + hdir / "tagged.png" + " --scale 16 -o " + hdir / "t16.exr" +
                                  " --depth float");
    EXPECT_EQ(rc6, 0) << text6;
    const Vec3 want16 = glm::normalize(Vec3(-0.25f, 0.0f, 1.0f));
    EXPECT_LT(angle_deg(decode_normal(NormalEncoding::Rgb, true, read_image(hdir / "t16.exr").texel(30, 16)), want16),
              2 * kOwnSize);  // twice the slope: twice the heights' rounding
    const auto [rc7, text7] = run("--height " + hdir / "ramp.png" + " -o " + hdir / "u.exr" + " --depth float");
    EXPECT_EQ(rc7, 0) << text7;
    EXPECT_NE(text7.find("--scale 1 (a stored 1.0 is one texel high)"), std::string::npos) << text7;
    const Vec3 want1 = glm::normalize(Vec3(-1.0f / 64, 0.0f, 1.0f));
    EXPECT_LT(angle_deg(decode_normal(NormalEncoding::Rgb, true, read_image(hdir / "u.exr").texel(30, 16)), want1),
              kOwnSize);

    // --alpha: a coverage channel, 1 inside the island, 0 in the padding (EXR keeps it as is).
    const auto [rc3, text3] = run(in / "low.obj" + " --high " + in / "high.ply" + " -o " + out / "a.exr" +
                                  " --size 64 --alpha");
    EXPECT_EQ(rc3, 0) << text3;
    const Image al = read_image(out / "a.exr");
    ASSERT_EQ(al.channels, 4);
    EXPECT_EQ(al.at(32, 32, 3), 1.0f);
    EXPECT_EQ(al.at(0, 0, 3), 0.0f);  // the north pole fan leaves the top-left corner uncovered
}

TEST(BakeCommand, BadInputsFailCleanlyAndWriteNothing) {
    const TempDir& in = sphere_files();
    const TempDir out;
    const std::string base = in / "low.obj" + " --high " + in / "high.ply" + " --size 64 -o ";
    struct Case {
        std::string args;
        int rc;
        const char* message;
    };
    // Height maps that are empty or claim to be huge (PGM headers are plain text).
    {
        std::ofstream(out / "zero.pgm", std::ios::binary) << "P5\n0 0\n255\n";
        std::ofstream(out / "huge.pgm", std::ios::binary) << "P5\n100000 100000\n255\n";
    }
    const Case cases[] = {
        {base + out / "a.png" + " --cage " + in / "cage_other.obj", 3, "the cage must have the low poly's topology"},
        {in / "low.obj" + " --high " + in / "far.ply" + " --size 64 -o " + out / "a.png", 3, "misses the low poly entirely"},
        {base + out / "missing/dir/a.png", 4, "does not exist"},
        {base + out / "a.png --maps normal,bogus", 2, "unknown map 'bogus'"},
        {base + out / "a.png --samples 0", 2, "--samples"},
        {base + out / "a.png --frame sideways", 2, "--frame"},
        {"--height " + out / "zero.pgm" + " -o " + out / "a.png", 3, "zero.pgm"},
        {"--height " + out / "huge.pgm" + " -o " + out / "a.png", 3, "exceeds the limit"},
        {"--height " + out / "huge.pgm" + " --high " + in / "high.ply" + " -o " + out / "a.png", 2, "exactly one"},
        {"--height " + out / "zero.pgm" + " -o " + out / "a.png --size 0", 2, "--size '0': expected W or WxH"},
        {"--height " + out / "zero.pgm" + " -o " + out / "a.png --size 20000", 2, "1 <= W, H <= 16384"},
        {"--height " + out / "zero.pgm" + " -o " + out / "a.png --size x", 2, "--size 'x'"},
        {"--height " + out / "zero.pgm" + " -o " + out / "a.png --size 64x0", 2, "--size '64x0'"},
    };
    for (const Case& c : cases) {
        const auto [rc, text] = run(c.args);
        EXPECT_EQ(rc, c.rc) << c.args << "\n" << text;
        EXPECT_NE(text.find(c.message), std::string::npos) << c.args << "\n" << text;
        EXPECT_EQ(out.file_count(), 2u) << "something was written by: " << c.args;  // only the two .pgm files
    }
    // A working cage bakes.
    const auto [rc, text] = run(base + out / "caged.png" + " --cage " + in / "cage.obj");
    EXPECT_EQ(rc, 0) << text;
    EXPECT_TRUE(fs::exists(out / "caged.png"));
}
