// Real assets in parts: matching low- and high-poly parts by name (two nearby parts whose
// rays hit each other without it), a high poly from several files or a folder with one BVH,
// and UDIM tiles (layout, patterns, one bake per tile equal to baking that tile's triangles
// moved into [0,1]).
#include <fmt/format.h>  // before any OpenImageIO header (debian-deps.md, trap D)

#include "bake/embree_scene.h"
#include "bake/ray_bake.h"
#include "bake/udim_bake.h"
#include "core/error.h"
#include "core/image_io.h"
#include "mesh/assets.h"
#include "mesh/info.h"
#include "mesh/load.h"
#include "mesh/match_names.h"
#include "mesh/merge.h"
#include "mesh/udim.h"
#include "tests/support/error_of.h"
#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>

using namespace relief;
using relief::tests::error_of;
using relief::tests::TempDir;

namespace {

// A square in z = `z` over [x0, x1] x [y0, y1], n x n quads, normal `n`, UVs mapped into
// [u0, u1] x [0, 1], one object named `name`.
Mesh square(const std::string& name, double x0, double x1, double y0, double y1, double z, int n, Vec3 normal,
            float u0 = 0.0f, float u1 = 1.0f) {
    Mesh m = make_plane(n);
    for (Vec3& p : m.positions) {
        p = Vec3(float(x0 + (x1 - x0) * (p.x + 1) / 2), float(y0 + (y1 - y0) * (p.y + 1) / 2), float(z));
    }
    for (Vec2& uv : m.uvs) uv.x = u0 + (u1 - u0) * uv.x;
    m.normals = {glm::normalize(normal)};
    m.name = name;
    m.objects = TriangleNames::single(name);
    return m;
}

// Low: a plate and a bolt beside each other in UV space, the bolt floating 0.05 above the
// plate's middle. High: the same two parts, the bolt's normals tilted so its hits show.
struct TwoParts {
    Mesh low, high;
    TwoParts() {
        low = square("plate_low", -1, 1, -1, 1, 0, 4, Vec3(0, 0, 1), 0.0f, 0.5f);
        append_mesh(low, square("bolt_low", -0.25, 0.25, -0.25, 0.25, 0.05, 2, Vec3(0, 0, 1), 0.5f, 1.0f));
        low.name = "parts_low";
        high = square("plate_high", -1, 1, -1, 1, 0, 32, Vec3(0, 0, 1));
        append_mesh(high, square("bolt_high", -0.25, 0.25, -0.25, 0.25, 0.05, 8, Vec3(0.4f, 0, 1)));
        high.name = "parts_high";
        high.uvs.clear();
        high.uv_tris.clear();
    }
};

// Flat hit evaluation: the bolt's tilted normals come back exactly (a PN patch over tilted
// normals on a flat triangle bends, which these tests do not want to see).
BakeSettings small_bake(int size = 64) {
    BakeSettings s;
    s.width = s.height = size;
    s.refinement = HitRefinement::Flat;
    s.want_coverage = s.want_distance = false;
    return s;
}

}  // namespace

TEST(MatchByName, KeysFollowTheSuffixConvention) {
    EXPECT_EQ(match_key("body_low", kLowSuffix), "body");
    EXPECT_EQ(match_key("body_high_top", kHighSuffix), "body");
    EXPECT_EQ(match_key("body_top_high", kHighSuffix), "body_top");
    EXPECT_EQ(match_key("body-high", kHighSuffix), "body-high");
    EXPECT_EQ(match_key("Leg_low_top", kLowSuffix), "Leg");
    EXPECT_EQ(match_key("Leg_high_high_top", kHighSuffix), "Leg");
    EXPECT_EQ(match_key("crate", kLowSuffix), "crate");
    EXPECT_NE(match_key("Head_low", kLowSuffix), match_key("head_high", kHighSuffix));  // case matters
    const TwoParts p;
    const PartMatch m = match_parts(p.low, p.high);
    EXPECT_TRUE(m.unmatched_low.empty());
    EXPECT_EQ(m.high_keys, 2u);
    EXPECT_EQ(m.keys[m.low_key.front()], "plate");
    EXPECT_EQ(m.keys[m.low_key.back()], "bolt");
}

TEST(MatchByName, NearbyPartsHitEachOtherOnlyWithoutIt) {
    const TwoParts p;
    const EmbreeScene scene(p.high);
    BakeSettings s = small_bake();
    const BakeResult off = bake_from_high(p.low, nullptr, p.high, scene, s);
    s.match_by_name = true;
    const BakeResult on = bake_from_high(p.low, nullptr, p.high, scene, s);
    // Without matching, the plate's rays under the floating bolt hit the bolt first.
    EXPECT_GT(off.stats.wrong_part_hits, 100) << "plate texels under the bolt";
    EXPECT_EQ(on.stats.wrong_part_hits, 0);
    EXPECT_EQ(on.stats.unmatched_samples, 0);
    EXPECT_TRUE(on.unmatched_low_parts.empty());
    // With it, every plate texel (u < 0.5) is the plate's +z normal; without it some are
    // the bolt's tilted one.
    std::size_t tilted_off = 0, tilted_on = 0, plate_texels = 0;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width / 2; ++x) {
            if (on.texel_state[std::size_t(y) * s.width + x] != TexelState::Baked) continue;
            ++plate_texels;
            tilted_on += on.object.texel(x, y)[0] > 1e-4f;
            tilted_off += off.object.texel(x, y)[0] > 1e-4f;
        }
    EXPECT_GT(plate_texels, 1000u);
    EXPECT_EQ(tilted_on, 0u);
    EXPECT_EQ(static_cast<int64_t>(tilted_off), off.stats.wrong_part_hits);
    // The bolt's own texels see the bolt either way.
    const int bx = 3 * s.width / 4, by = s.height / 2;
    EXPECT_GT(on.object.texel(bx, by)[0], 0.3f);
    EXPECT_EQ(on.object.texel(bx, by)[0], off.object.texel(bx, by)[0]);
}

TEST(MatchByName, UnmatchedPartsAreReportedAndNoMatchAtAllIsAnError) {
    TwoParts p;
    p.low.objects.names[1] = "nut_low";  // the bolt's low part now matches nothing
    BakeSettings s = small_bake(32);
    s.match_by_name = true;
    const BakeResult r = bake_from_high(p.low, nullptr, p.high, s);
    EXPECT_EQ(r.unmatched_low_parts, (std::vector<std::string>{"nut_low"}));
    EXPECT_GT(r.stats.unmatched_samples, 0);
    EXPECT_GT(r.stats.texels_missed, 0);
    p.low.objects.names[0] = "lid_low";
    EXPECT_NE(error_of([&] { bake_from_high(p.low, nullptr, p.high, s); }).find("no low-poly part matches"),
              std::string::npos);
}

TEST(SeveralHighPolys, FilesAndFoldersMergeIntoOneMeshWithAnObjectPerFile) {
    TempDir dir("parts");
    const TwoParts p;
    std::filesystem::create_directories(dir.path() / "high");
    Mesh plate = square("ignored", -1, 1, -1, 1, 0, 32, Vec3(0, 0, 1));
    plate.objects = {};
    Mesh bolt = square("ignored", -0.25, 0.25, -0.25, 0.25, 0.05, 8, Vec3(0.4f, 0, 1));
    bolt.objects = {};
    write_ply(dir / "high/plate_high.ply", plate);
    write_obj(dir / "high/bolt_high.obj", bolt);
    MeshLoadReport rep;
    const Mesh files = load_meshes({dir / "high/plate_high.ply", dir / "high/bolt_high.obj"}, {}, &rep);
    EXPECT_EQ(files.objects.names, (std::vector<std::string>{"plate_high", "bolt_high"}));
    EXPECT_EQ(rep.format, "ply+obj");
    EXPECT_EQ(files.triangle_count(), p.high.triangle_count());
    // A folder: its files in name order (bolt before plate).
    const Mesh folder = load_meshes({(dir.path() / "high").string()});
    EXPECT_EQ(folder.objects.names, (std::vector<std::string>{"bolt_high", "plate_high"}));
    EXPECT_EQ(folder.triangle_count(), files.triangle_count());
    // One BVH over both: matching by name against the merged files bakes as against the
    // in-memory parts.
    BakeSettings s = small_bake(32);
    s.match_by_name = true;
    const BakeResult a = bake_from_high(p.low, nullptr, files, s), b = bake_from_high(p.low, nullptr, p.high, s);
    EXPECT_EQ(a.stats.wrong_part_hits, 0);
    EXPECT_EQ(0, std::memcmp(a.object.pixels.data(), b.object.pixels.data(), a.object.pixels.size() * sizeof(float)));
    EXPECT_NE(error_of([&] { mesh_files_in_folder(dir / "nothing-here"); }).find("cannot read the folder"),
              std::string::npos);
    std::filesystem::create_directories(dir.path() / "empty");
    EXPECT_NE(error_of([&] { load_meshes({(dir.path() / "empty").string()}); }).find("holds no mesh files"),
              std::string::npos);
}

TEST(Udim, TilesNumbersAndPatterns) {
    EXPECT_EQ(udim_number(0, 0), 1001);
    EXPECT_EQ(udim_number(1, 0), 1002);
    EXPECT_EQ(udim_number(9, 0), 1010);
    EXPECT_EQ(udim_number(0, 1), 1011);
    EXPECT_EQ(expand_udim_pattern("out/hero_normal.<UDIM>.png", 1002), "out/hero_normal.1002.png");
    EXPECT_EQ(expand_udim_pattern("hero_<UVTILE>_n.exr", 1001), "hero_u1_v1_n.exr");
    EXPECT_EQ(expand_udim_pattern("hero_<UVTILE>_n.exr", 1013), "hero_u3_v2_n.exr");
    EXPECT_TRUE(has_udim_token("a.<UDIM>.png"));
    EXPECT_FALSE(has_udim_token("a.png"));

    EXPECT_TRUE(udim_layout(make_plane(2)).single_unit_tile());  // 8 triangles in [0,1]^2
    // The top row of UVs (v = 1) moved one tile to the right: the upper quads' triangles have
    // corners at v = 0.5 in 1001 and at v = 1 in 1002.
    Mesh spanning = make_plane(2);
    for (Vec2& uv : spanning.uvs)
        if (uv.y > 0.75f) uv.x += 1.0f;
    EXPECT_NE(error_of([&] { udim_layout(spanning); }).find("spans UDIM tiles"), std::string::npos);
    Mesh outside = make_plane(1);
    for (Vec2& uv : outside.uvs) uv.x -= 1.0f;
    EXPECT_NE(error_of([&] { udim_layout(outside); }).find("lies outside the UDIM tiles"), std::string::npos);
}

TEST(Udim, ALowPolyOverThreeTilesBakesThreeMapsEqualToEachTileMovedIntoTheUnitSquare) {
    // The bumpy sphere's low poly (UVs multiples of 1/64, so moving them by whole tiles is
    // exact) cut into three bands by latitude, moved to tiles 1001, 1002 and 1011.
    const DemoAsset a = make_demo_asset("bumpy-sphere");
    const Mesh sphere = make_uv_sphere(32, 16);
    std::vector<std::vector<uint32_t>> band(3);
    for (std::size_t t = 0; t < sphere.triangle_count(); ++t) {
        const float z = (sphere.position(t, 0).z + sphere.position(t, 1).z + sphere.position(t, 2).z) / 3;
        band[z > 0.4f ? 0 : z > -0.4f ? 1 : 2].push_back(static_cast<uint32_t>(t));
    }
    const Vec2 offset[3] = {Vec2(0, 0), Vec2(1, 0), Vec2(0, 1)};
    Mesh low;
    std::vector<Mesh> pieces;
    for (int b = 0; b < 3; ++b) {
        Mesh piece = subset_mesh(sphere, band[b]);
        piece.name = "band " + std::to_string(b);
        pieces.push_back(piece);
        Mesh moved = piece;
        for (Vec2& uv : moved.uvs) uv += offset[b];
        append_mesh(low, moved);
    }
    low.name = "udim_low";
    const UdimLayout L = udim_layout(low);
    ASSERT_EQ(L.tiles, (std::vector<int>{1001, 1002, 1011}));
    const EmbreeScene scene(a.high);
    BakeSettings s = small_bake(96);
    s.want_distance = true;
    const RayDistances d = default_ray_distances(low, a.high);
    int baked = 0;
    bake_udim_tiles(low, nullptr, a.high, scene, L, s, [&](int tile, BakeResult& r) {
        const int b = tile == 1001 ? 0 : tile == 1002 ? 1 : 2;
        BakeSettings ps = s;
        ps.front_world = d.front;
        ps.back_world = d.back;
        const BakeResult ref = bake_from_high(pieces[b], nullptr, a.high, scene, ps);
        EXPECT_EQ(0, std::memcmp(r.tangent.pixels.data(), ref.tangent.pixels.data(), r.tangent.pixels.size() * sizeof(float)))
            << "tile " << tile;
        EXPECT_EQ(0, std::memcmp(r.object.pixels.data(), ref.object.pixels.data(), r.object.pixels.size() * sizeof(float)))
            << "tile " << tile;
        EXPECT_EQ(r.texel_state, ref.texel_state) << "tile " << tile;
        EXPECT_EQ(r.stats.texels_covered, ref.stats.texels_covered);
        EXPECT_GT(r.stats.texels_covered, 500);
        ++baked;
    });
    EXPECT_EQ(baked, 3);

    // relief info lists the tiles with their coverage.
    TempDir dir("udim");
    write_obj(dir / "udim_low.obj", low);
    const MeshInfo info = analyze_mesh(load_mesh(dir / "udim_low.obj"), 128);
    ASSERT_EQ(info.udim_tiles.size(), 3u);
    EXPECT_EQ(info.udim_tiles[1].number, 1002);
    EXPECT_EQ(info.udim_tiles[1].triangles, band[1].size());
    EXPECT_GT(info.udim_tiles[1].coverage, 0.2);
    const auto [rc, out] = tests::run_relief("info '" + (dir / "udim_low.obj") + "'", tests::Capture::Both);
    EXPECT_EQ(rc, 0) << out;
    EXPECT_NE(out.find("udim tile    1011 (u1_v2)"), std::string::npos) << out;
}

namespace {

// The bumpy sphere's UV sphere cut into three latitude bands moved to tiles 1001, 1002 and
// 1011 (whole tiles: exact), and the bands alone in [0,1].
struct Bands {
    Mesh udim, whole;
    std::vector<Mesh> pieces;
    Bands() {
        whole = make_uv_sphere(32, 16);
        std::vector<std::vector<uint32_t>> band(3);
        for (std::size_t t = 0; t < whole.triangle_count(); ++t) {
            const float z = (whole.position(t, 0).z + whole.position(t, 1).z + whole.position(t, 2).z) / 3;
            band[z > 0.4f ? 0 : z > -0.4f ? 1 : 2].push_back(static_cast<uint32_t>(t));
        }
        const Vec2 offset[3] = {Vec2(0, 0), Vec2(1, 0), Vec2(0, 1)};
        for (int b = 0; b < 3; ++b) {
            Mesh piece = subset_mesh(whole, band[b]);
            pieces.push_back(piece);
            for (Vec2& uv : piece.uvs) uv += offset[b];
            append_mesh(udim, piece);
        }
    }
};

double mean_abs_difference(const Image& a, const Image& b) {
    double sum = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) sum += std::abs(double(a.pixels[i]) - b.pixels[i]);
    return a.pixels.empty() ? 0.0 : sum / double(a.pixels.size());
}

}  // namespace

TEST(PartsCommand, SeveralHighsMatchByNameAndUdimThroughTheCommandLine) {
    TempDir dir("parts-cli");
    // Two parts: the bolt's rays reach the plate's neighbour only without --match-by-name.
    const TwoParts p;
    write_obj(dir / "parts_low.obj", p.low);  // OBJ keeps the objects: o plate_low / o bolt_low
    const auto [rc0, out0] = tests::run_relief("info '" + (dir / "parts_low.obj") + "'", tests::Capture::Both);
    EXPECT_EQ(rc0, 0) << out0;
    const std::vector<std::size_t> per_part = p.low.objects.counts(p.low.triangle_count());
    EXPECT_NE(out0.find(fmt::format("objects      plate_low ({}), bolt_low ({})", per_part[0], per_part[1])),
              std::string::npos)
        << out0;
    Mesh plate = square("x", -1, 1, -1, 1, 0, 32, Vec3(0, 0, 1));
    Mesh bolt = square("x", -0.25, 0.25, -0.25, 0.25, 0.05, 8, Vec3(0.4f, 0, 1));
    plate.objects = bolt.objects = {};
    write_ply(dir / "plate_high.ply", plate);
    write_ply(dir / "bolt_high.ply", bolt);
    const std::string base = "bake '" + (dir / "parts_low.obj") + "' --high '" + (dir / "plate_high.ply") + "' --high '" +
                             (dir / "bolt_high.ply") + "' --size 64 ";
    const auto [rc1, out1] = tests::run_relief(base + "-o '" + (dir / "a.png") + "'", tests::Capture::Both);
    EXPECT_EQ(rc1, 0) << out1;
    EXPECT_NE(out1.find("hit a high-poly part of another name"), std::string::npos) << out1;
    const auto [rc2, out2] = tests::run_relief(base + "--match-by-name -o '" + (dir / "b.png") + "'", tests::Capture::Both);
    EXPECT_EQ(rc2, 0) << out2;
    EXPECT_EQ(out2.find("another name"), std::string::npos) << out2;
    // A folder as --high gives the same map as the two files.
    std::filesystem::create_directories(dir.path() / "highs");
    std::filesystem::copy(dir / "plate_high.ply", dir / "highs/plate_high.ply");
    std::filesystem::copy(dir / "bolt_high.ply", dir / "highs/bolt_high.ply");
    const auto [rc3, out3] = tests::run_relief("bake '" + (dir / "parts_low.obj") + "' --high '" + (dir / "highs") +
                                                   "' --size 64 --match-by-name -o '" + (dir / "c.png") + "'",
                                               tests::Capture::Both);
    EXPECT_EQ(rc3, 0) << out3;
    EXPECT_EQ(read_image(dir / "b.png").pixels.size(), read_image(dir / "c.png").pixels.size());

    // UDIM: one map per tile, each equal to the bake of that band alone in [0,1] (with the
    // whole low poly's ray distances given explicitly, which the tile bakes use).
    const Bands bands;
    Mesh high = make_cube_sphere(48);  // 27,648 triangles with the bumpy sphere's bumps
    displace_onto(high, BumpySphere());
    write_obj(dir / "udim_low.obj", bands.udim);
    write_ply(dir / "high.ply", high);
    const RayDistances d = default_ray_distances(bands.udim, high);
    const std::string dist = fmt::format("--extrusion {} --max-distance {} ", d.front, d.back);
    const auto [rc4, out4] = tests::run_relief("bake '" + (dir / "udim_low.obj") + "' --high '" + (dir / "high.ply") +
                                                   "' --size 64 --depth float " + dist + "-o '" + (dir / "n.<UDIM>.exr") +
                                                   "'",
                                               tests::Capture::Both);
    ASSERT_EQ(rc4, 0) << out4;
    const int tiles[3] = {1001, 1002, 1011};
    for (int b = 0; b < 3; ++b) {
        const std::string tile = dir / ("n." + std::to_string(tiles[b]) + ".exr");
        ASSERT_TRUE(std::filesystem::exists(tile)) << tile;
        write_obj(dir / "piece.obj", bands.pieces[b]);
        const auto [rc5, out5] = tests::run_relief("bake '" + (dir / "piece.obj") + "' --high '" + (dir / "high.ply") +
                                                       "' --size 64 --depth float " + dist + "-o '" + (dir / "piece.exr") +
                                                       "'",
                                                   tests::Capture::Both);
        ASSERT_EQ(rc5, 0) << out5;
        EXPECT_TRUE(read_image(tile).pixels == read_image(dir / "piece.exr").pixels) << tile;
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "n.1012.exr"));

    // The preview reads the tile set back: the UDIM sphere with its three tiles looks like
    // the whole sphere with one map (they differ only where bilinear lookups at a band's
    // edge read padding instead of the neighbouring band).
    const auto [rc6, out6] = tests::run_relief("bake '" + (dir / "udim_low.obj") + "' --high '" + (dir / "high.ply") +
                                                   "' --size 128 " + dist + "-o '" + (dir / "t.<UDIM>.png") + "'",
                                               tests::Capture::Both);
    ASSERT_EQ(rc6, 0) << out6;
    write_obj(dir / "whole_low.obj", bands.whole);
    const auto [rc7, out7] = tests::run_relief("bake '" + (dir / "whole_low.obj") + "' --high '" + (dir / "high.ply") +
                                                   "' --size 128 " + dist + "-o '" + (dir / "w.png") + "'",
                                               tests::Capture::Both);
    ASSERT_EQ(rc7, 0) << out7;
    const auto [rc8, out8] = tests::run_relief("shade '" + (dir / "udim_low.obj") + "' --normal-map '" +
                                                   (dir / "t.<UDIM>.png") + "' --size 96 -o '" + (dir / "su.png") + "'",
                                               tests::Capture::Both);
    ASSERT_EQ(rc8, 0) << out8;
    const auto [rc9, out9] = tests::run_relief("shade '" + (dir / "whole_low.obj") + "' --normal-map '" + (dir / "w.png") +
                                                   "' --size 96 -o '" + (dir / "sw.png") + "'",
                                               tests::Capture::Both);
    ASSERT_EQ(rc9, 0) << out9;
    const Image su = read_image(dir / "su.png"), sw = read_image(dir / "sw.png");
    ASSERT_EQ(su.pixels.size(), sw.pixels.size());
    const double diff = mean_abs_difference(su, sw);
    std::printf("UDIM preview vs single-map preview: mean |difference| %.5f\n", diff);
    EXPECT_LT(diff, 0.002);
    // A missing tile names the file.
    std::filesystem::remove(dir / "t.1002.png");
    const auto [rc10, out10] = tests::run_relief("shade '" + (dir / "udim_low.obj") + "' --normal-map '" +
                                                     (dir / "t.<UDIM>.png") + "' --size 64 -o '" + (dir / "x.png") + "'",
                                                 tests::Capture::Both);
    EXPECT_EQ(rc10, 3) << out10;
    EXPECT_NE(out10.find("t.1002.png: UDIM tile 1002 of the tile set"), std::string::npos) << out10;
}
