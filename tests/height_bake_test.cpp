// `relief bake LOW --height IMG`: the height map's (u, v)-frame normals carried onto a low
// poly (bake_from_uv_normals), checked against the analytic normal of a ramp on planes
// whose UV frames are known exactly: object space, the normal-only frame, coverage and
// padding, and MikkTSpace output unchanged by LOW.
#include "bake/map_metadata.h"
#include "bake/normal_encoding.h"
#include "bake/ray_bake.h"
#include "core/image_io.h"
#include "mesh/assets.h"
#include "mesh/load.h"
#include "mesh/tangent_frames.h"
#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

using namespace relief;
namespace fs = std::filesystem;

namespace {

using HeightTempDir = relief::tests::TempDir;  // a unique directory per object

std::pair<int, std::string> bake(const std::string& args) {
    return tests::run_relief("bake " + args, tests::Capture::Both);
}

constexpr int kW = 64, kH = 32;
constexpr double kScale = 8.0;

// h = (x + 2 (kH - 1 - y)) / 128: with --scale 8 the slope is 1/16 per texel along +u and
// 1/8 along +v (up the image), so every normal in the (u, v) frame is normalize(-1/16, -1/8, 1)
// (clamp extends the ramp exactly to the border).
Image ramp() {
    Image h(kW, kH, 1);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) h.at(x, y) = static_cast<float>((x + 2.0 * (kH - 1 - y)) / 128.0);
    return h;
}
const DVec3 kUvNormal = glm::normalize(DVec3(-1.0 / 16, -1.0 / 8, 1.0));

// Float maps of normals computed in double: the maps equal the analytic normal to float
// precision (docs/bake.md: measured max 2e-6 deg on axis-aligned planes, 4e-6 generic, 6e-6
// through the normal-only frame). Bounds ~5x those.
constexpr double kObjectBound = 2e-5;
constexpr double kNormalOnlyBound = 3e-5;

void write_ramp(const std::string& path) {
    ImageWriteOptions w;
    w.pixel_type = PixelType::Float;
    write_image(path, ramp(), w);
}

// A quad P(u, v) = origin + u U + v V over the UV rectangle [0, umax] x [0, 1], normal
// cross(U, V) (unit U, V orthogonal: then MikkTSpace's T = U, B = V exactly).
void write_plane(const std::string& path, DVec3 U, DVec3 V, double umax = 1.0, bool rotate_uv = false) {
    const DVec3 n = glm::normalize(glm::cross(U, V));
    std::ofstream f(path);
    const double uv[4][2] = {{0, 0}, {umax, 0}, {umax, 1}, {0, 1}};
    for (const auto& c : uv) {
        const DVec3 p = c[0] * U + c[1] * V;
        f << fmt::format("v {:.17g} {:.17g} {:.17g}\n", p.x, p.y, p.z);
    }
    for (const auto& c : uv) {
        // rotate_uv: the same positions, texture coordinates turned 90 degrees, (u, v) ->
        // (v, 1 - u): then +u of the texture runs along V and +v along -U.
        if (rotate_uv) f << fmt::format("vt {:.17g} {:.17g}\n", c[1], 1.0 - c[0]);
        else f << fmt::format("vt {:.17g} {:.17g}\n", c[0], c[1]);
    }
    f << fmt::format("vn {:.17g} {:.17g} {:.17g}\n", n.x, n.y, n.z);
    f << "f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n";
}

// The object-space normal a MikkTSpace shader gets from the (u, v)-frame normal v on a
// plane with tangent T, bitangent B, normal N.
DVec3 expected_object(const DVec3& T, const DVec3& B, const DVec3& N, const DVec3& v = kUvNormal) {
    return glm::normalize(v.x * T + v.y * B + v.z * N);
}

DVec3 decode_rgb(const Image& img, int x, int y, bool tangent) {
    return DVec3(decode_normal(NormalEncoding::Rgb, tangent, img.texel(x, y)));
}

// The max angle, over the texels x in [x0, x1), between the decoded object map and `want`.
double max_object_error(const Image& img, const DVec3& want, int x0 = 0, int x1 = kW) {
    double worst = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = x0; x < x1; ++x) worst = std::max(worst, angle_deg(decode_rgb(img, x, y, false), want));
    return worst;
}

// A plane whose normal and UV axes are not aligned with the coordinate axes.
void generic_frame(DVec3& T, DVec3& B, DVec3& N) {
    N = glm::normalize(DVec3(1, 2, 3));
    const DVec3 a = glm::normalize(glm::cross(N, DVec3(0, 0, 1)));
    const DVec3 b = glm::cross(N, a);
    const double phi = 0.7;
    T = std::cos(phi) * a + std::sin(phi) * b;
    B = glm::cross(N, T);
}

}  // namespace

TEST(HeightBake, ObjectSpaceOnPlanesEqualsTheAnalyticNormal) {
    const HeightTempDir d;
    write_ramp(d / "ramp.exr");
    struct Plane {
        const char* name;
        DVec3 U, V;
        bool rotate_uv;
        DVec3 T, B;  // the texture's +u and +v directions in object space
    };
    DVec3 gT, gB, gN;
    generic_frame(gT, gB, gN);
    const Plane planes[] = {
        {"xy", {1, 0, 0}, {0, 1, 0}, false, {1, 0, 0}, {0, 1, 0}},       // facing +z
        {"yz", {0, 1, 0}, {0, 0, 1}, false, {0, 1, 0}, {0, 0, 1}},       // facing +x
        {"xy-rot", {1, 0, 0}, {0, 1, 0}, true, {0, 1, 0}, {-1, 0, 0}},   // UVs turned 90 degrees
        {"generic", gT, gB, false, gT, gB},
    };
    for (const Plane& p : planes) {
        write_plane(d / (std::string(p.name) + ".obj"), p.U, p.V, 1.0, p.rotate_uv);
        const DVec3 N = glm::normalize(glm::cross(p.U, p.V));
        const DVec3 want = expected_object(p.T, p.B, N);
        for (const char* extra : {"--maps object", "--space object --samples 3"}) {
            const std::string out = d / (std::string(p.name) + ".exr");
            const auto [rc, text] = bake(d / (std::string(p.name) + ".obj") + " --height " + d / "ramp.exr" +
                                         " --scale 8 --depth float -o " + out + " " + extra);
            ASSERT_EQ(rc, 0) << text;
            const bool space = std::string(extra).find("--space") != std::string::npos;
            const Image obj = read_image(space ? out : d / (std::string(p.name) + "_object.exr"));
            ASSERT_EQ(obj.width, kW);
            EXPECT_EQ(get_normal_map_info(obj, out).space, NormalSpace::Object);
            const double err = max_object_error(obj, want);
            std::printf("object map on %-8s %-27s max %.2g deg\n", p.name, extra, err);
            EXPECT_LT(err, kObjectBound) << p.name << " " << extra;
            EXPECT_NE(text.find("2,048 covered, 0 not covered"), std::string::npos) << text;
        }
    }
    // The rotated normals really differ: the same ramp on the +x-facing plane is not the
    // +z-facing answer.
    EXPECT_GT(angle_deg(expected_object({0, 1, 0}, {0, 0, 1}, {1, 0, 0}), expected_object({1, 0, 0}, {0, 1, 0}, {0, 0, 1})),
              45.0);
}

TEST(HeightBake, NormalOnlyDecodesToTheSameObjectNormal) {
    const HeightTempDir d;
    write_ramp(d / "ramp.exr");
    DVec3 T, B, N;
    generic_frame(T, B, N);
    write_plane(d / "g.obj", T, B);
    const DVec3 want = expected_object(T, B, N);
    const Frame f = normal_only_frame(Vec3(N));
    for (const char* conv : {"gl", "dx"}) {
        const std::string out = d / (std::string("no-") + conv + ".exr");
        const auto [rc, text] = bake(d / "g.obj" + " --height " + d / "ramp.exr" + " --scale 8 --depth float" +
                                     " --frame normal-only --maps normal,object,polar --convention " + conv +
                                     " -o " + out);
        ASSERT_EQ(rc, 0) << text;
        const Image n = read_image(out);
        const NormalMapInfo info = get_normal_map_info(n, out);
        EXPECT_EQ(info.frame, TangentFrame::NormalOnly);
        EXPECT_EQ(n.attribute(kMetaFrame), "normal-only");
        EXPECT_NE(n.attribute(kMetaOptions).find("low="), std::string::npos) << n.attribute(kMetaOptions);
        double worst = 0, worst_polar = 0;
        const Image polar = read_image(d / (std::string("no-") + conv + "_polar.exr"));
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x) {
                DVec3 v = decode_rgb(n, x, y, true);
                if (info.green == GreenConvention::DirectX) v.y = -v.y;
                worst = std::max(worst, angle_deg(DVec3(f.to_world(Vec3(v))), want));
                DVec3 vp(decode_normal(NormalEncoding::Polar, true, polar.texel(x, y)));
                if (info.green == GreenConvention::DirectX) vp.y = -vp.y;
                worst_polar = std::max(worst_polar, angle_deg(DVec3(f.to_world(Vec3(vp))), want));
            }
        const double worst_object = max_object_error(read_image(d / (std::string("no-") + conv + "_object.exr")), want);
        std::printf("normal-only %s: rgb %.2g, polar %.2g, object %.2g deg\n", conv, worst, worst_polar, worst_object);
        EXPECT_LT(worst, kNormalOnlyBound) << conv;
        EXPECT_LT(worst_polar, kNormalOnlyBound) << conv;
        EXPECT_LT(worst_object, kObjectBound) << conv;
        // Not the (u, v)-frame values: this plane's normal-only frame is another frame.
        EXPECT_GT(angle_deg(decode_rgb(n, 10, 10, true), kUvNormal), 1.0);
    }
}

TEST(HeightBake, UncoveredTexelsArePaddedAndCounted) {
    const HeightTempDir d;
    write_ramp(d / "ramp.exr");
    // The quad covers u in [0, 0.5]: texel columns 0..31 of 64, 1,024 of 2,048 texels.
    write_plane(d / "half.obj", {1, 0, 0}, {0, 1, 0}, 0.5);
    const DVec3 want = expected_object({1, 0, 0}, {0, 1, 0}, {0, 0, 1});
    {
        const auto [rc, text] = bake(d / "half.obj" + " --height " + d / "ramp.exr" +
                                     " --scale 8 --depth float --padding 4 --maps normal,object,mask -o " + d / "p.exr");
        ASSERT_EQ(rc, 0) << text;
        EXPECT_NE(text.find("1,024 covered, 1,024 not covered by its UVs (padded)"), std::string::npos) << text;
        const Image obj = read_image(d / "p_object.exr");
        const double island = max_object_error(obj, want, 0, 36);  // the island and its 4 padding columns
        std::printf("half plane: island + padding max %.2g deg\n", island);
        EXPECT_LT(island, kObjectBound);
        for (int y = 0; y < kH; ++y) ASSERT_GT(angle_deg(decode_rgb(obj, 40, y, false), want), 1.0) << y;  // beyond
        const Image mask = read_image(d / "p_mask.png");
        EXPECT_EQ(mask.at(31, 5), 1.0f);
        EXPECT_EQ(mask.at(32, 5), 0.0f);
        // The MikkTSpace map is the height map's own at every texel, covered or not.
        const Image n = read_image(d / "p.exr");
        for (int x = 0; x < kW; x += 3) EXPECT_LT(angle_deg(decode_rgb(n, x, 7, true), kUvNormal), kObjectBound) << x;
    }
    {
        const auto [rc, text] = bake(d / "half.obj" + " --height " + d / "ramp.exr" +
                                     " --scale 8 --depth float --padding inf --maps object -o " + d / "q.exr");
        ASSERT_EQ(rc, 0) << text;
        EXPECT_LT(max_object_error(read_image(d / "q_object.exr"), want), kObjectBound);
    }
    // The library: stats and texel states.
    const Mesh low = load_mesh(d / "half.obj");
    BakeSettings s;
    s.width = kW;
    s.height = kH;
    s.samples = 2;
    s.frame = TangentFrame::NormalOnly;
    Image uvn(kW, kH, 3);
    for (int i = 0; i < kW * kH; ++i)
        for (int c = 0; c < 3; ++c) uvn.pixels[3 * i + c] = static_cast<float>(kUvNormal[c]);
    const BakeResult r = bake_from_uv_normals(low, uvn, s);
    EXPECT_EQ(r.stats.texels, 2048);
    EXPECT_EQ(r.stats.texels_covered, 1024);
    EXPECT_EQ(r.stats.samples, 4096);
    EXPECT_EQ(r.stats.overlap_samples, 0);
    EXPECT_EQ(r.texel_state[5 * kW + 31], TexelState::Baked);
    EXPECT_EQ(r.texel_state[5 * kW + 32], TexelState::Outside);
    EXPECT_EQ(r.coverage.at(31, 5), 1.0f);
    EXPECT_EQ(r.coverage.at(32, 5), 0.0f);
    ASSERT_FALSE(r.tangent.empty());
    EXPECT_LT(angle_deg(DVec3(r.object.at(3, 3, 0), r.object.at(3, 3, 1), r.object.at(3, 3, 2)), want), kObjectBound);
}

TEST(HeightBake, MikkTSpaceOutputUnchangedByLowAndUsageErrorsWithoutIt) {
    const HeightTempDir d;
    write_ramp(d / "ramp.exr");
    DVec3 T, B, N;
    generic_frame(T, B, N);
    write_plane(d / "half.obj", T, B, 0.5);
    const auto [rc0, text0] = bake("--height " + d / "ramp.exr" + " --scale 8 -o " + d / "a.png");
    ASSERT_EQ(rc0, 0) << text0;
    for (const char* extra : {"", " --maps normal,object,cosine --padding inf", " --convention gl --alpha"}) {
        const auto [rc, text] = bake(d / "half.obj" + " --height " + d / "ramp.exr" + " --scale 8 -o " + d / "b.png" + extra);
        ASSERT_EQ(rc, 0) << text;
        const Image a = read_image(d / "a.png"), b = read_image(d / "b.png");
        ASSERT_EQ(a.width, b.width);
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x)
                for (int c = 0; c < 3; ++c) ASSERT_EQ(a.at(x, y, c), b.at(x, y, c)) << extra << " " << x << "," << y;
        EXPECT_EQ(b.attribute(kMetaFrame), "mikktspace");
    }
    const auto [rc1, text1] = bake(d / "half.obj" + " --height " + d / "ramp.exr" + " --scale 8 -o " + d / "c.png");
    EXPECT_EQ(rc1, 0);
    EXPECT_NE(text1.find("the low poly is not used"), std::string::npos) << text1;

    const std::string base = "--height " + d / "ramp.exr" + " -o " + d / "e.png ";
    for (const char* args : {"--maps object", "--space object", "--frame normal-only", "--maps normal,mask"}) {
        const auto [rc, text] = bake(base + args);
        EXPECT_EQ(rc, 2) << args << "\n" << text;
        EXPECT_NE(text.find("needs the low poly (LOW)"), std::string::npos) << args << "\n" << text;
        EXPECT_FALSE(fs::exists(d / "e.png")) << args;
    }
}

TEST(HeightBake, CurvedLowPolyGivesItsInterpolatedNormals) {
    // A flat height map on a curved low poly: every (u, v)-frame normal is (0, 0, 1), so the
    // object-space map is normalize(N), N the linear interpolation of the vertex normals at the
    // texel centre. The test finds each centre's triangle and barycentrics in the UV layout
    // itself (closed triangles: a centre on a shared edge has the same N from either side).
    // The ray bake of the mesh against itself with flat hits (each ray lands where it starts,
    // on the same triangle) must give the same map.
    const Mesh low = make_uv_sphere(24, 12);
    const int n = 96;
    BakeSettings s;
    s.width = s.height = n;
    s.refinement = HitRefinement::Flat;
    Image up(n, n, 3);
    for (std::size_t i = 0; i < up.pixels.size(); i += 3) up.pixels[i + 2] = 1.0f;
    const BakeResult from_height = bake_from_uv_normals(low, up, s);
    const BakeResult from_rays = bake_from_high(low, nullptr, low, s);
    ASSERT_FALSE(from_height.object.empty());
    ASSERT_FALSE(from_rays.object.empty());
    // Expected, per texel centre: the first triangle whose closed UV triangle holds it.
    std::vector<DVec3> want(std::size_t(n) * n, DVec3(0));
    std::vector<char> covered(want.size(), 0);
    for (std::size_t t = 0; t < low.triangles.size(); ++t) {
        const DVec2 a(low.uv(t, 0)), b(low.uv(t, 1)), c(low.uv(t, 2));
        const double area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
        if (area == 0) continue;
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const DVec2 p((x + 0.5) / n, 1.0 - (y + 0.5) / n);
                const double w1 = ((p.x - a.x) * (c.y - a.y) - (p.y - a.y) * (c.x - a.x)) / area;
                const double w2 = ((b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x)) / area;
                const double w0 = 1 - w1 - w2;
                const std::size_t i = std::size_t(y) * n + x;
                if (covered[i] || w0 < -1e-12 || w1 < -1e-12 || w2 < -1e-12) continue;
                covered[i] = 1;
                want[i] = glm::normalize(w0 * DVec3(low.normal(t, 0)) + w1 * DVec3(low.normal(t, 1)) +
                                         w2 * DVec3(low.normal(t, 2)));
            }
    }
    int compared = 0, coverage_mismatch = 0;
    double worst_height = 0, worst_rays = 0;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * n + x;
            coverage_mismatch += covered[i] != (from_height.texel_state[i] == TexelState::Baked);
            if (!covered[i] || from_height.texel_state[i] != TexelState::Baked) continue;
            auto at = [&](const Image& m) { return DVec3(m.at(x, y, 0), m.at(x, y, 1), m.at(x, y, 2)); };
            worst_height = std::max(worst_height, angle_deg(at(from_height.object), want[i]));
            if (from_rays.texel_state[i] == TexelState::Baked)
                worst_rays = std::max(worst_rays, angle_deg(at(from_rays.object), want[i]));
            ++compared;
        }
    std::printf("curved low poly: %d texels, max %.2g deg (height-map path), %.2g deg (ray bake)\n", compared,
                worst_height, worst_rays);
    EXPECT_EQ(coverage_mismatch, 0);  // the top-left rule only decides between triangles
    EXPECT_GT(compared, n * n * 8 / 10);
    // Float output of double arithmetic: measured 2.5e-6 / 4.6e-6 deg; bound 3e-5 (6.5x).
    EXPECT_LT(worst_height, 3e-5);
    EXPECT_LT(worst_rays, 3e-5);
}
