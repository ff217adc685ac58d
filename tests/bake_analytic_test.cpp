// Ray bakes of assets whose every texel the test predicts from the UV layout alone: texel
// centre -> UV -> low-poly position -> the ray of docs/bake.md -> the analytic high surface ->
// its exact normal in the texel's tangent frame. Nothing is taken from the baker (no recorded
// rays, triangles or barycentrics), so a flipped v, a half-texel shift, a wrong mirrored frame,
// a wrong overlap rule or a wrong reach changes texels these tests predict.
//
// BakeAnalytic: an asymmetric height field (no flip or shift maps it onto itself) under a low
// poly of two islands, one with mirrored UVs, and a third island whose UVs overlap the first;
// then the baked map shaded and compared with the shading of the exact surface.
// BakeReach: ray reach (--extrusion, --max-distance, default_ray_distances) at its
// boundaries, first hit from the cage with two surfaces in reach, back faces, mask and
// padding of missed texels, height-map values, every map kind's values through the CLI,
// --space object, --convention dx, --depth 8 and --dither.
#include "bake/map_metadata.h"
#include "bake/normal_encoding.h"
#include "bake/ray_bake.h"
#include "core/image_io.h"
#include "mesh/load.h"
#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <string>
#include <vector>

using namespace relief;
using relief::tests::TempDir;

namespace {

std::pair<int, std::string> bake(const std::string& args) {
    return tests::run_relief("bake " + args, tests::Capture::Both);
}

// ---- meshes built in the test ----------------------------------------------------------------

// A quad of the low poly: positions p[0..3] (counter-clockwise seen from +z), UVs uv[0..3],
// normal +z, as triangles (0, 1, 2) and (0, 2, 3).
struct Quad {
    DVec3 p[4];
    DVec2 uv[4];
};

Mesh low_poly(const std::vector<Quad>& quads, const std::string& name) {
    Mesh m;
    m.name = name;
    m.normals = {Vec3(0, 0, 1)};
    for (const Quad& q : quads) {
        const uint32_t b = static_cast<uint32_t>(m.positions.size());
        for (int k = 0; k < 4; ++k) {
            m.positions.push_back(Vec3(q.p[k]));
            m.uvs.push_back(Vec2(q.uv[k]));
        }
        for (const Tri& t : {Tri{b, b + 1, b + 2}, Tri{b, b + 2, b + 3}}) {
            m.triangles.push_back(t);
            m.uv_tris.push_back(t);
            m.normal_tris.push_back({0, 0, 0});
        }
    }
    return m;
}

// z = h(x, y) over [x0, x1] x [y0, y1] as an n x n grid with exact vertex normals.
Mesh height_field_mesh(const std::function<double(double, double)>& h,
                       const std::function<DVec2(double, double)>& grad, double x0, double x1, double y0, double y1,
                       int n) {
    Mesh m;
    m.name = "high";
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const double x = x0 + (x1 - x0) * i / n, y = y0 + (y1 - y0) * j / n;
            m.positions.push_back(Vec3(float(x), float(y), float(h(x, y))));
            const DVec2 g = grad(x, y);
            m.normals.push_back(Vec3(glm::normalize(DVec3(-g.x, -g.y, 1.0))));
        }
    auto id = [&](int i, int j) { return static_cast<uint32_t>(j * (n + 1) + i); };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
            m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    m.normal_tris = m.triangles;
    return m;
}

// ---- the asymmetric asset ----------------------------------------------------------------------

// Smooth, asymmetric in x and y, curved enough that the normal turns ~0.6 degrees per texel.
double field_h(double x, double y) { return 0.10 * std::sin(1.7 * x + 0.9 * y + 0.3) + 0.06 * x * y; }
DVec2 field_grad(double x, double y) {
    const double c = 0.10 * std::cos(1.7 * x + 0.9 * y + 0.3);
    return DVec2(1.7 * c + 0.06 * y, 0.9 * c + 0.06 * x);
}
DVec3 field_normal(double x, double y) {
    const DVec2 g = field_grad(x, y);
    return glm::normalize(DVec3(-g.x, -g.y, 1.0));
}

constexpr int kW = 48, kH = 32;

// Island A: x in [-1, 0], u = 0.05 + 0.4 (x + 1) (increasing with x); island B: x in [0, 1],
// u = 0.95 - 0.4 x (mirrored: decreasing with x). Both: y in [-1, 1], v = 0.1 + 0.4 (y + 1).
// Island C (last, so it loses where it overlaps): x in [0.2, 0.6], y in [-0.7, -0.3], UVs
// inside A's, u in [0.15, 0.35], v in [0.3, 0.5].
std::vector<Quad> asset_quads(bool with_overlap) {
    auto quad = [](double xa, double xb, double ya, double yb, double ua, double ub, double va, double vb) {
        Quad q;
        const double xs[4] = {xa, xb, xb, xa}, ys[4] = {ya, ya, yb, yb};
        const double us[4] = {ua, ub, ub, ua}, vs[4] = {va, va, vb, vb};
        for (int k = 0; k < 4; ++k) {
            q.p[k] = DVec3(xs[k], ys[k], 0);
            q.uv[k] = DVec2(us[k], vs[k]);
        }
        return q;
    };
    std::vector<Quad> q = {quad(-1, 0, -1, 1, 0.05, 0.45, 0.1, 0.9), quad(0, 1, -1, 1, 0.95, 0.55, 0.1, 0.9)};
    if (with_overlap) q.push_back(quad(0.2, 0.6, -0.7, -0.3, 0.15, 0.35, 0.3, 0.5));
    return q;
}

// Which island a UV belongs to (the lowest-numbered one, as documented), the low-poly point
// there, and the MikkTSpace tangent frame of the island (T along +u, B along +v; orthonormal
// on these planar, axis-aligned quads).
struct TexelTruth {
    int island = -1;  // -1: outside every island
    DVec3 P{0}, T{0}, B{0};
};
TexelTruth truth_at_uv(const DVec2& uv) {
    TexelTruth t;
    const double u = uv.x, v = uv.y;
    if (v < 0.1 || v > 0.9) return t;
    const double y = (v - 0.1) / 0.4 - 1.0;
    if (u > 0.05 && u < 0.45) {
        t = {0, DVec3((u - 0.05) / 0.4 - 1.0, y, 0), DVec3(1, 0, 0), DVec3(0, 1, 0)};
    } else if (u > 0.55 && u < 0.95) {
        t = {1, DVec3((0.95 - u) / 0.4, y, 0), DVec3(-1, 0, 0), DVec3(0, 1, 0)};
    }
    return t;
}
DVec2 texel_uv(double x, double y) { return DVec2((x + 0.5) / kW, 1.0 - (y + 0.5) / kH); }

// The exact tangent-space normal a texel at (fractional) texel coordinates holds: the ray
// from P + front n along -n (n = +z) meets z = h(x, y) at (P.x, P.y).
DVec3 expected_tangent(const TexelTruth& t) {
    const DVec3 n = field_normal(t.P.x, t.P.y);
    return DVec3(glm::dot(n, t.T), glm::dot(n, t.B), n.z);
}

struct AssetFiles {
    TempDir dir{"bake-analytic"};
    AssetFiles() {
        write_obj(dir / "low.obj", low_poly(asset_quads(true), "low"));
        write_obj(dir / "lowab.obj", low_poly(asset_quads(false), "lowab"));
        write_ply(dir / "high.ply", height_field_mesh(field_h, field_grad, -1.1, 1.1, -1.1, 1.1, 160));
    }
};
const AssetFiles& asset_files() {
    static const AssetFiles f;
    return f;
}

// The number after `key` ("front=") in a relief:options string, or NaN.
double option_value(const std::string& options, const std::string& key) {
    const std::size_t at = options.find(key);
    return at == std::string::npos ? std::nan("") : std::stod(options.substr(at + key.size()));
}

DVec3 decode_at(const Image& img, int x, int y, bool tangent) {
    return DVec3(decode_normal(NormalEncoding::Rgb, tangent, img.texel(x, y)));
}

}  // namespace

TEST(BakeAnalytic, EveryTexelOfAnAsymmetricAssetFromItsUvLayout) {
    const AssetFiles& f = asset_files();
    const auto [rc, text] = bake(f.dir.quoted("low.obj") + " --high " + f.dir.quoted("high.ply") +
                                 " --size 48x32 --maps normal,object,mask --depth float --padding 0 -o " +
                                 f.dir.quoted("t.exr"));
    ASSERT_EQ(rc, 0) << text;
    const Image tan = read_image(f.dir / "t.exr"), obj = read_image(f.dir / "t_object.exr");
    const Image mask = read_image(f.dir / "t_mask.png");
    ASSERT_EQ(tan.width, kW);
    ASSERT_EQ(tan.height, kH);
    // Coverage from the layout: islands A and B are 20 texel columns (centres inside
    // u in [0.05, 0.45] and [0.55, 0.95]) by 26 rows (v in [0.1, 0.9]); C lies inside A and
    // covers 10 x 6 texel centres (u in [0.15, 0.35], v in [0.3, 0.5]), every one of them an
    // overlapping sample (one sample per texel).
    int covered = 0;
    double worst_t = 0, worst_o = 0, sum_t = 0;
    double flip_mean = 0, shift_mean = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const TexelTruth t = truth_at_uv(texel_uv(x, y));
            ASSERT_EQ(mask.at(x, y), t.island >= 0 ? 1.0f : 0.0f) << x << "," << y;
            if (t.island < 0) continue;
            ++covered;
            const DVec3 want = expected_tangent(t);
            const DVec3 got = decode_at(tan, x, y, true);
            const double e = angle_deg(got, want);
            worst_t = std::max(worst_t, e);
            sum_t += e;
            worst_o = std::max(worst_o, angle_deg(decode_at(obj, x, y, false), field_normal(t.P.x, t.P.y)));
            // What a v-flipped layout or a half-texel shift would have given: far from it.
            const TexelTruth flipped = truth_at_uv(texel_uv(x, kH - 1 - y));
            const TexelTruth shifted = truth_at_uv(texel_uv(x + 0.5, y + 0.5));
            if (flipped.island >= 0) flip_mean += angle_deg(got, expected_tangent(flipped));
            if (shifted.island >= 0) shift_mean += angle_deg(got, expected_tangent(shifted));
        }
    flip_mean /= covered;
    shift_mean /= covered;
    std::printf("asymmetric asset: %d texels, tangent mean %.5f max %.5f deg, object max %.5f deg; a v flip would "
                "be %.3f deg off, a half-texel shift %.3f deg\n",
                covered, sum_t / covered, worst_t, worst_o, flip_mean, shift_mean);
    EXPECT_EQ(covered, 2 * 20 * 26);
    // The high poly is a 160^2 grid of the field with exact normals, refined on its PN patches:
    // measured max 0.00036 deg (tangent and object maps alike); bound 0.002 (5.5x: the
    // tessellation error depends on where each texel's ray lands in its triangle).
    EXPECT_LT(worst_t, 0.002);
    EXPECT_LT(worst_o, 0.002);
    // The test can fail: a flip or a half-texel shift is 100x beyond the bound.
    EXPECT_GT(flip_mean, 100 * 0.002);
    EXPECT_GT(shift_mean, 100 * 0.002);
    EXPECT_NE(text.find("60 samples lie in overlapping UV triangles"), std::string::npos) << text;
    // The bake used the documented default distances: max(2 % of the low box diagonal,
    // min(1.25 x the high box's overhang, diagonal / 4)); the overhang is the field's
    // highest point over the 160^2 grid's vertices.
    const Mesh high = load_mesh(f.dir / "high.ply");
    double top = 0, bottom = 0;
    for (const Vec3& p : high.positions) {
        top = std::max(top, double(p.z));
        bottom = std::min(bottom, double(p.z));
    }
    const double diag = std::sqrt(8.0), overhang = std::max({0.1, top, -bottom});
    const double d = std::max(0.02 * diag, std::min(1.25 * overhang, diag / 4));
    const std::string opts = tan.attribute(kMetaOptions);
    EXPECT_NEAR(option_value(opts, " front="), d, 1e-6) << opts;
    EXPECT_NEAR(option_value(opts, " back="), d, 1e-6) << opts;

    // --space object: -o itself holds the object-space normals (on the mirrored island B they
    // differ from the tangent-space values in x), and its metadata says so.
    const auto [rc2, text2] = bake(f.dir.quoted("low.obj") + " --high " + f.dir.quoted("high.ply") +
                                   " --size 48x32 --space object --depth float -o " + f.dir.quoted("so.exr"));
    ASSERT_EQ(rc2, 0) << text2;
    const Image so = read_image(f.dir / "so.exr");
    EXPECT_EQ(get_normal_map_info(so, "so.exr").space, NormalSpace::Object);
    double worst_so = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const TexelTruth t = truth_at_uv(texel_uv(x, y));
            if (t.island >= 0) worst_so = std::max(worst_so, angle_deg(decode_at(so, x, y, false), field_normal(t.P.x, t.P.y)));
        }
    EXPECT_LT(worst_so, 0.002);
}

TEST(BakeAnalytic, BakedMapShadedMatchesTheExactSurface) {
    // End to end: the default 16-bit PNG tangent map of the asset on the low poly (islands A and
    // B), rendered from straight above by `relief shade` with the reference methods, against
    // the documented shading model lit with the *exact* normal of the high surface at each
    // pixel's point. Catches orientation errors shared by bake and shade (a flipped v in one
    // and not the other, a mirrored island's frame, a half-texel offset).
    const AssetFiles& f = asset_files();
    auto [rc, text] = bake(f.dir.quoted("low.obj") + " --high " + f.dir.quoted("high.ply") +
                           " --size 48x32 -o " + f.dir.quoted("map.png"));
    ASSERT_EQ(rc, 0) << text;
    const int W = 64, H = 64;
    const DVec3 eye(0.02, -0.03, 3.5);
    const double fov = 40;
    const DVec3 L = glm::normalize(DVec3(-0.5, 0.35, 0.8));
    const double albedo = 0.6, ambient = 0.05, ks = 0.25, e = 8;
    std::tie(rc, text) = tests::run_relief(fmt::format(
        "shade {} --normal-map {} -o {} --size {} --ss 1 --camera eye={},{},{}:target={},{},0:up=0,1,0:fov={} "
        "--light dir={},{},{}:intensity=1 --albedo {},{},{} --ambient {} --specular {} --exponent {} "
        "--method reference --background 0,0,0",
        f.dir.quoted("lowab.obj"), f.dir.quoted("map.png"), f.dir.quoted("s.exr"), W, eye.x, eye.y, eye.z, eye.x,
        eye.y, fov, L.x, L.y, L.z, albedo, albedo, albedo, ambient, ks, e));
    ASSERT_EQ(rc, 0) << text;
    const Image img = read_image(f.dir / "s.exr");
    // The camera looks straight down (-z) from eye with up = +y: the pixel ray hits z = 0 at
    // eye.xy + depth (s.x, s.y) / focal.
    const double focal = 0.5 * H / std::tan(0.5 * fov * kPi / 180);
    auto shade = [&](const DVec3& P, const DVec3& nn) {
        const DVec3 V = glm::normalize(eye - P);
        const double nl = glm::dot(nn, L);
        double c = ambient * albedo;
        if (nl > 0) c += albedo * nl + ks * std::pow(std::max(0.0, glm::dot(nn, glm::normalize(L + V))), e);
        return c;
    };
    int n = 0;
    double worst = 0, flipped_mean = 0;
    for (int py = 0; py < H; ++py)
        for (int px = 0; px < W; ++px) {
            const double X = eye.x + eye.z * (px + 0.5 - 0.5 * W) / focal;
            const double Y = eye.y + eye.z * (0.5 * H - (py + 0.5)) / focal;
            // Away from the islands' borders (where bilinear lookups read padding).
            if (std::abs(X) > 0.97 || std::abs(Y) > 0.97 || std::abs(X) < 0.03) continue;
            const DVec3 P(X, Y, 0);
            const double want = shade(P, field_normal(X, Y));
            for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(double(img.at(px, py, k)) - want));
            // What the surface mirrored in y would look like here: the test can fail.
            flipped_mean += std::abs(shade(P, field_normal(X, -Y)) - want);
            ++n;
        }
    flipped_mean /= std::max(n, 1);
    std::printf("bake -> shade: %d pixels, max |render - exact-surface shading| %.3g (a y-flipped surface: mean %.4f)\n",
                n, worst, flipped_mean);
    EXPECT_GT(n, 2000);
    // Bilinear interpolation of the 48x32 map between texel centres (the normal turns ~0.6 deg
    // per texel: ~0.01 deg of curvature error), 16-bit storage (0.0016 deg) and the bake's
    // 0.0004 deg, through the shading's sensitivity to the normal (albedo + ks e ~ 2.6 per
    // radian): measured 3.4e-4 in values up to 0.9; bound 1e-3 (3x).
    EXPECT_LT(worst, 1e-3);
    EXPECT_GT(flipped_mean, 10 * 1e-3);
}

// ---- reach, hit choice, masks, padding, map values ---------------------------------------------

namespace {

// The reach asset: a low-poly square x, y in [-1, 1] (z = 0, normal +z) whose UVs fill
// u in [0, 1], v in [0.25, 0.75]; on a 40 x 8 map: columns k at x_k = -1 + (k + 0.5) / 20, rows
// 2..5 covered (y = 0.75, 0.25, -0.25, -0.75), rows 0, 1, 6, 7 outside.
constexpr int kRW = 40, kRH = 8;
double column_x(int k) { return -1.0 + (k + 0.5) / 20.0; }
bool row_covered(int r) { return r >= 2 && r <= 5; }

Mesh reach_low() {
    Quad q;
    const double xs[4] = {-1, 1, 1, -1}, ys[4] = {-1, -1, 1, 1};
    for (int k = 0; k < 4; ++k) {
        q.p[k] = DVec3(xs[k], ys[k], 0);
        q.uv[k] = DVec2((xs[k] + 1) / 2, 0.25 + 0.5 * (ys[k] + 1) / 2);
    }
    return low_poly({q}, "reach-low");
}

// A plane z = a + bx x + by y over [-e, e]^2 (two triangles; flipped: wound clockwise seen
// from +z, normals pointing down).
Mesh plane_mesh(double a, double bx, double by, double e = 1.2, bool flipped = false) {
    Mesh m;
    m.name = "plane";
    const double xs[4] = {-e, e, e, -e}, ys[4] = {-e, -e, e, e};
    for (int k = 0; k < 4; ++k) m.positions.push_back(Vec3(float(xs[k]), float(ys[k]), float(a + bx * xs[k] + by * ys[k])));
    const DVec3 n = glm::normalize(DVec3(-bx, -by, 1.0)) * (flipped ? -1.0 : 1.0);
    m.normals = {Vec3(n)};
    m.triangles = flipped ? std::vector<Tri>{{0, 2, 1}, {0, 3, 2}} : std::vector<Tri>{{0, 1, 2}, {0, 2, 3}};
    m.normal_tris.assign(2, Tri{0, 0, 0});
    return m;
}
Mesh merged(const Mesh& a, const Mesh& b) {
    Mesh m = a;
    const uint32_t np = static_cast<uint32_t>(a.positions.size()), nn = static_cast<uint32_t>(a.normals.size());
    m.positions.insert(m.positions.end(), b.positions.begin(), b.positions.end());
    m.normals.insert(m.normals.end(), b.normals.begin(), b.normals.end());
    for (Tri t : b.triangles) m.triangles.push_back({t[0] + np, t[1] + np, t[2] + np});
    for (Tri t : b.normal_tris) m.normal_tris.push_back({t[0] + nn, t[1] + nn, t[2] + nn});
    return m;
}

struct ReachFiles {
    TempDir dir{"bake-reach"};
    ReachFiles() {
        write_obj(dir / "low.obj", reach_low());
        write_ply(dir / "ramp.ply", plane_mesh(0, 0.25, 0));     // z = x / 4
        write_ply(dir / "steep.ply", plane_mesh(0, 0.8, 0, 1.0));  // z = 0.8 x, not wider than the low poly
        write_ply(dir / "generic.ply", plane_mesh(0.03, 0.2, 0.12));
    }
    std::string low() const { return dir.quoted("low.obj"); }
};
const ReachFiles& reach_files() {
    static const ReachFiles f;
    return f;
}

// Bakes `high` with `options` into OUT_height.exr and OUT_mask.png (+ normal map), float.
struct ReachBake {
    Image normal, height, mask;
    std::string log;
    BakeStats stats;  // library bakes only
};

// The same bake in process (bake_from_high with front and back distances), its fields as the
// command writes them with --padding 0: the distance field is the height map, the texel
// states are the mask (255 / 128 / 0), the tangent field rgb-encoded. Saves a process start
// where the command line adds nothing (the options' wiring is checked through it above).
ReachBake library_bake(const Mesh& high, double front, double back) {
    BakeSettings s;
    s.width = kRW;
    s.height = kRH;
    s.front_world = front;
    s.back_world = back;
    const BakeResult r = bake_from_high(reach_low(), nullptr, high, s);
    ReachBake b;
    b.stats = r.stats;
    b.height = r.distance;
    b.mask = Image(kRW, kRH, 1);
    b.normal = Image(kRW, kRH, 3);
    for (int i = 0; i < kRW * kRH; ++i) {
        b.mask.pixels[i] = r.texel_state[i] == TexelState::Baked ? 1.0f
                           : r.texel_state[i] == TexelState::Missed ? 128.0f / 255.0f
                                                                    : 0.0f;
        encode_normal(NormalEncoding::Rgb, true,
                      Vec3(r.tangent.pixels[3 * i], r.tangent.pixels[3 * i + 1], r.tangent.pixels[3 * i + 2]),
                      b.normal.pixels.data() + 3 * i);
    }
    return b;
}
ReachBake reach_bake(const std::string& high, const std::string& options, const std::string& out) {
    const ReachFiles& f = reach_files();
    const auto [rc, text] = bake(f.low() + " --high " + f.dir.quoted(high) + " --size 40x8 --depth float " +
                                 "--maps normal,height,mask -o " + f.dir.quoted(out + ".exr") + " " + options);
    EXPECT_EQ(rc, 0) << options << "\n" << text;
    ReachBake r;
    r.log = text;
    if (rc != 0) return r;
    r.normal = read_image(f.dir / (out + ".exr"));
    r.height = read_image(f.dir / (out + "_height.exr"));
    r.mask = read_image(f.dir / (out + "_mask.png"));
    return r;
}

// Checks a bake of z = slope x: texels whose surface point lies in [-back, front] (along +z)
// are baked (mask 255, height = z); the other covered ones missed (mask 128); rows outside the
// island 0. Returns the number of baked texels.
int check_reach(const ReachBake& r, double slope, double front, double back, const std::string& what) {
    int baked = 0;
    for (int row = 0; row < kRH; ++row)
        for (int k = 0; k < kRW; ++k) {
            const double z = slope * column_x(k);
            const bool hit = z <= front && z >= -back;
            const float want = !row_covered(row) ? 0.0f : hit ? 1.0f : 128.0f / 255.0f;
            EXPECT_EQ(r.mask.at(k, row), want) << what << " texel " << k << "," << row << " z " << z;
            if (row_covered(row) && hit) {
                ++baked;
                EXPECT_NEAR(r.height.at(k, row), z, 1e-6) << what << " texel " << k << "," << row;
            }
        }
    return baked;
}

}  // namespace

TEST(BakeReach, ExtrusionAndMaxDistanceAtTheirBoundaries) {
    // z = x / 4 at the texel centres is an odd multiple of 1/160 (0.00625); reaches that are
    // multiples of 0.0125 put the boundary halfway between two texel centres, so one texel lies
    // 0.00625 inside the reach and its neighbour 0.00625 outside.
    struct Case {
        const char* options;  // through the command; empty: bake_from_high in process
        double front, back;
        int baked_columns;
    };
    const Case cases[] = {
        {"--max-distance 0.1", 0.1, 0.1, 16},                      // |z| <= 0.1
        {"--extrusion 0.05 --max-distance 0.15", 0.05, 0.15, 16},  // front and back apart
        {"", 0.1125, 0.1125, 18},                                  // one more column on each side
        {"", 0.15, 0.05, 16},                                      // the other way round
        {"", 0.2375, 0.0125, 20},
    };
    int i = 0;
    for (const Case& c : cases) {
        const std::string what = fmt::format("front {} back {} {}", c.front, c.back, c.options);
        const bool cli = *c.options != 0;
        const ReachBake r = cli ? reach_bake("ramp.ply", std::string(c.options) + " --padding 0", fmt::format("r{}", i++))
                                : library_bake(plane_mesh(0, 0.25, 0), c.front, c.back);
        if (r.mask.empty()) continue;
        EXPECT_EQ(check_reach(r, 0.25, c.front, c.back, what), 4 * c.baked_columns) << what;
        // The summary counts the misses and warns about them.
        const int missed = 4 * (kRW - c.baked_columns);
        if (cli) {
            EXPECT_NE(r.log.find(fmt::format("{} misses ({} texels)", missed, missed)), std::string::npos) << r.log;
            EXPECT_NE(r.log.find("found no high-poly surface within the ray segment"), std::string::npos) << r.log;
        } else {
            EXPECT_EQ(r.stats.texels_missed, missed) << what;
        }
    }
}

TEST(BakeReach, DefaultRayDistancesFollowTheirFormula) {
    // docs/bake.md: front = back = max(2 % of the low box diagonal D, min(1.25 x the high box's
    // overhang beyond the low box, D / 4)), each regime here. D = sqrt(8) for the 2 x 2 square.
    const double D = std::sqrt(8.0);
    struct Case {
        Mesh high;
        double want;
        const char* regime;
    };
    const Case cases[] = {
        {plane_mesh(0.01, 0, 0, 1.0), 0.02 * D, "floor: 1.25 x 0.01 < 2 % of D"},
        {plane_mesh(0, 0.25, 0, 1.0), 1.25 * 0.25, "overhang: z reaches 0.25 at x = 1"},
        {plane_mesh(0, 0.25, 0, 1.2), 1.25 * 0.3, "overhang: the box sticks out 0.3 in z (0.2 in x, y)"},
        {plane_mesh(0, 0.8, 0, 1.0), D / 4, "cap: 1.25 x 0.8 > D / 4"},
    };
    for (const Case& c : cases) {
        const RayDistances d = default_ray_distances(reach_low(), c.high);
        EXPECT_NEAR(d.front, c.want, 1e-6) << c.regime;
        EXPECT_NEAR(d.back, c.want, 1e-6) << c.regime;
    }
    // Through the command, at the cap's boundary: z = 0.8 x is reached where |z| <= D / 4 =
    // 0.7071 (|x| <= 0.884: columns 2..37); the end columns (|z| = 0.74) miss.
    const ReachBake r = reach_bake("steep.ply", "--padding 0", "steep");
    if (!r.mask.empty()) {
        EXPECT_EQ(check_reach(r, 0.8, D / 4, D / 4, "default"), 4 * 36);
        EXPECT_NEAR(option_value(r.normal.attribute(kMetaOptions), " front="), D / 4, 1e-6);
        EXPECT_NEAR(option_value(r.normal.attribute(kMetaOptions), " back="), D / 4, 1e-6);
    }
}

TEST(BakeReach, FirstSurfaceFromTheCageAndBackFaces) {
    // Two surfaces in reach: the one met first coming in from the cage (the upper) is baked: its
    // distance 0.06 + 0.02 x and normal normalize(-0.02, 0, 1). With the upper one turned
    // inside out, its back face is skipped and the lower one (-0.06 - 0.02 x, normal
    // normalize(0.02, 0, 1)) is baked; with both inside out the first back face is used and
    // every sample is counted as a back-face hit.
    struct Case {
        const char* high;
        Mesh mesh;
        double a, b;  // expected z = a + b x
        bool backface_counted;
    };
    const Case cases[] = {
        {"both front", merged(plane_mesh(0.06, 0.02, 0), plane_mesh(-0.06, -0.02, 0)), 0.06, 0.02, false},
        {"upper inside out", merged(plane_mesh(0.06, 0.02, 0, 1.2, true), plane_mesh(-0.06, -0.02, 0)), -0.06, -0.02,
         false},
        {"both inside out", merged(plane_mesh(0.06, 0.02, 0, 1.2, true), plane_mesh(-0.06, -0.02, 0, 1.2, true)), 0.06,
         0.02, true}};
    for (const Case& c : cases) {
        const ReachBake r = library_bake(c.mesh, 0.2, 0.2);
        // Upper surface turned inside out: its (downward) normal is what the map holds.
        const DVec3 n = glm::normalize(DVec3(-c.b, 0, 1)) * (c.backface_counted ? -1.0 : 1.0);
        double worst = 0;
        for (int row = 2; row <= 5; ++row)
            for (int k = 0; k < kRW; ++k) {
                EXPECT_EQ(r.mask.at(k, row), 1.0f) << c.high;
                EXPECT_NEAR(r.height.at(k, row), c.a + c.b * column_x(k), 1e-6) << c.high << " " << k;
                worst = std::max(worst, angle_deg(decode_at(r.normal, k, row, true), n));
            }
        EXPECT_LT(worst, 1e-4) << c.high;  // float storage of a constant normal: measured 0
        EXPECT_EQ(r.stats.backface_hits, c.backface_counted ? 160 : 0) << c.high;
    }
}

TEST(BakeReach, MissedTexelsArePaddedFromTheirNearestBakedTexels) {
    // --max-distance 0.1 bakes columns 12..27 of z = x / 4. --padding 3 (extend: ring k takes
    // the mean of its neighbours in rings < k) fills columns 9..11 and 28..30 of the covered
    // rows with the values of columns 12 and 27 (z depends on the column only), the missed
    // texels' mask stays 128, and column 8 / 31 stay holes (0). The outside rows 0, 1 and 6, 7
    // (rings 1 and 2 above and below) take the value of their column.
    const ReachBake r = reach_bake("ramp.ply", "--max-distance 0.1 --padding 3", "pad");
    if (r.mask.empty()) return;
    const DVec3 n = glm::normalize(DVec3(-0.25, 0, 1));
    for (int row = 2; row <= 5; ++row)
        for (int k = 0; k < kRW; ++k) {
            const int nearest = std::clamp(k, 12, 27);
            const int ring = std::abs(k - nearest);
            const double want = ring <= 3 ? 0.25 * column_x(nearest) : 0.0;
            EXPECT_NEAR(r.height.at(k, row), want, 1e-6) << k << "," << row;
            if (ring <= 3) EXPECT_LT(angle_deg(decode_at(r.normal, k, row, true), n), 1e-4) << k << "," << row;
            else EXPECT_GT(angle_deg(decode_at(r.normal, k, row, true), n), 10.0) << k << "," << row;
            EXPECT_EQ(r.mask.at(k, row), ring == 0 ? 1.0f : 128.0f / 255.0f) << k << "," << row;
        }
    // Outside the island: rows 1 and 6 are ring 1, rows 0 and 7 ring 2. Where every
    // neighbour they average lies in the baked columns, a linear field is reproduced; columns
    // 8 and 31 are ring 4 in every row and stay holes.
    for (int row : {0, 1, 6, 7}) {
        for (int k = 14; k <= 25; ++k) EXPECT_NEAR(r.height.at(k, row), 0.25 * column_x(k), 1e-6) << k << "," << row;
        EXPECT_EQ(r.height.at(8, row), 0.0f) << row;
        EXPECT_EQ(r.height.at(31, row), 0.0f) << row;
        EXPECT_EQ(r.mask.at(20, row), 0.0f) << row;
    }
}

namespace {

// The generic plane z = 0.03 + 0.2 x + 0.12 y: one tangent-space normal everywhere (T = +x,
// B = +y on the reach low poly).
DVec3 generic_normal() { return glm::normalize(DVec3(-0.2, -0.12, 1.0)); }

// Map channel values from docs/maps.md's definitions, in double.
std::array<double, 2> polar_channels(const DVec3& n) {
    const double alpha = std::atan2(n.z, std::hypot(n.x, n.y));
    double beta = std::atan2(n.y, n.x);
    if (beta < 0) beta += 2 * kPi;
    return {alpha / (kPi / 2), beta / (2 * kPi)};
}
std::array<double, 2> hemi_octahedral_channels(const DVec3& n) {
    const double s = std::abs(n.x) + std::abs(n.y) + n.z, px = n.x / s, py = n.y / s;
    return {0.5 + 0.5 * (px + py), 0.5 + 0.5 * (px - py)};
}
std::array<double, 4> cosine_channels(const DVec3& n) {
    const double st = std::hypot(n.x, n.y);
    return {n.z, st, 0.5 + 0.5 * n.x / st, 0.5 + 0.5 * n.y / st};
}

}  // namespace

TEST(BakeReach, EveryMapKindHoldsItsDocumentedValues) {
    const ReachFiles& f = reach_files();
    const DVec3 n = generic_normal();
    for (const char* conv : {"gl", "dx"}) {
        const std::string out = fmt::format("m-{}", conv);
        const auto [rc, text] = bake(f.low() + " --high " + f.dir.quoted("generic.ply") +
                                     " --size 40x8 --depth float --padding 0 --convention " + conv +
                                     " --maps normal,object,polar,octahedral,cosine -o " + f.dir.quoted(out + ".exr"));
        ASSERT_EQ(rc, 0) << text;
        const bool dx = std::string(conv) == "dx";
        // The tangent field carries the green convention (y negated in DirectX); the cosine map
        // is built from OpenGL normals whatever the convention (docs/bake.md).
        const DVec3 stored(n.x, dx ? -n.y : n.y, n.z);
        const Image normal = read_image(f.dir / (out + ".exr")), object = read_image(f.dir / (out + "_object.exr"));
        const Image polar = read_image(f.dir / (out + "_polar.exr"));
        const Image oct = read_image(f.dir / (out + "_octahedral.exr"));
        const Image cosine = read_image(f.dir / (out + "_cosine.exr"));
        EXPECT_EQ(polar.channels, 2);  // EXR: two channels
        EXPECT_EQ(cosine.channels, 4);
        EXPECT_EQ(normal.attribute(kMetaGreen), dx ? "dx" : "gl");
        const auto pc = polar_channels(stored), oc = hemi_octahedral_channels(stored);
        const auto cc = cosine_channels(n);
        double worst = 0;
        for (int row = 2; row <= 5; ++row)
            for (int k = 0; k < kRW; ++k) {
                for (int c = 0; c < 3; ++c) {
                    worst = std::max(worst, std::abs(normal.at(k, row, c) - (0.5 * stored[c] + 0.5)));
                    worst = std::max(worst, std::abs(object.at(k, row, c) - (0.5 * n[c] + 0.5)));
                }
                for (int c = 0; c < 2; ++c) {
                    worst = std::max(worst, std::abs(polar.at(k, row, c) - pc[c]));
                    worst = std::max(worst, std::abs(oct.at(k, row, c) - oc[c]));
                }
                for (int c = 0; c < 4; ++c) worst = std::max(worst, std::abs(cosine.at(k, row, c) - cc[c]));
            }
        // Float storage of float normals: measured 6e-8; bound 1e-6.
        EXPECT_LT(worst, 1e-6) << conv;
    }
}

TEST(BakeReach, EightBitMapsRoundAndDitherAsDocumented) {
    const ReachFiles& f = reach_files();
    const DVec3 n = generic_normal();
    // --depth 8: each channel is round(255 c) / 255 of c = 0.5 n + 0.5 (the normal is constant).
    {
        const auto [rc, text] = bake(f.low() + " --high " + f.dir.quoted("generic.ply") +
                                     " --size 40x8 --depth 8 --padding 0 -o " + f.dir.quoted("e8.png"));
        ASSERT_EQ(rc, 0) << text;
        const Image img = read_image(f.dir / "e8.png");
        EXPECT_EQ(img.attribute("file:pixel_type"), "uint8");
        for (int c = 0; c < 3; ++c) {
            const double v = 255 * (0.5 * n[c] + 0.5);
            ASSERT_GT(std::abs(v - std::floor(v) - 0.5), 0.05) << "no rounding tie";
            for (int row = 2; row <= 5; ++row)
                for (int k = 0; k < kRW; ++k) {
                    const double q = 255.0 * img.at(k, row, c);
                    EXPECT_NEAR(q, std::round(q), 1e-3);  // an 8-bit value
                    EXPECT_EQ(std::lround(q), std::lround(v)) << k << "," << row << " channel " << c;
                }
        }
    }
    // --dither: a triangular dither of +-1 step before rounding, so every value is within 1.5
    // steps of 255 c, the values spread over neighbouring steps, and their mean is 255 c
    // (unbiased). 64 x 64 texels of one constant normal (the island fills the map's rows
    // 16..47: 2,048 texels per channel); the dither's standard deviation is sqrt(1/6) step and
    // rounding adds at most 1/sqrt(12), so the mean's is <= 0.7 / sqrt(2048) = 0.016: bound 0.08 (5 sigma).
    {
        const auto [rc, text] = bake(f.low() + " --high " + f.dir.quoted("generic.ply") +
                                     " --size 64 --depth 8 --dither --padding 0 -o " + f.dir.quoted("d8.png"));
        ASSERT_EQ(rc, 0) << text;
        const Image img = read_image(f.dir / "d8.png");
        for (int c = 0; c < 3; ++c) {
            const double v = 255 * (0.5 * n[c] + 0.5);
            double sum = 0;
            int count = 0, off_nearest = 0;
            for (int y = 16; y < 48; ++y)
                for (int x = 0; x < 64; ++x) {
                    const double q = 255.0 * img.at(x, y, c);
                    EXPECT_LE(std::abs(q - v), 1.5) << x << "," << y << " channel " << c;
                    sum += q - v;
                    off_nearest += std::round(q) != std::round(v);
                    ++count;
                }
            EXPECT_EQ(count, 2048);
            EXPECT_LT(std::abs(sum / count), 0.08) << "channel " << c << ": dither biased";
            EXPECT_GT(off_nearest, count / 10) << "channel " << c << ": no dither";
        }
    }
}
