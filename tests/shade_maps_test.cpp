// Maps in and images out: a normal map from another baker (16-bit PNG, no relief
// metadata) renders with the defaults; bad maps give clear errors or counted warnings; the
// shade and compare commands' files and exit codes.
#include "core/error.h"
#include "core/image_io.h"
#include "mesh/assets.h"
#include "mesh/load.h"
#include "shade/compare.h"
#include "shade/demo_scenes.h"
#include "shade/maps.h"
#include "shade/output.h"
#include "shade/preview.h"
#include "shade/renderer.h"
#include "tests/support/error_of.h"
#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace relief;
using relief::tests::error_of;
using relief::tests::run_relief;
namespace fs = std::filesystem;

namespace {

// The bumpy sphere's baked map and mesh, written the way another baker would: an RGB
// 16-bit PNG with no relief metadata (MikkTSpace, OpenGL green), and an OBJ.
struct Files {
    tests::TempDir dir{"shade-maps-files"};
    DemoShadeAsset asset = make_demo_shade_asset("bumpy-sphere", 128);
    std::string map = dir / "foreign.png", mesh = dir / "bumpy.obj";
    Files() {
        Image enc(asset.normals.width, asset.normals.height, 3);
        for (std::size_t i = 0; i < asset.normals.pixels.size(); ++i) enc.pixels[i] = 0.5f * asset.normals.pixels[i] + 0.5f;
        ImageWriteOptions w;
        w.pixel_type = PixelType::UInt16;
        write_image(map, enc, w);
        write_obj(mesh, asset.mesh);
    }
};
const Files& files() {
    static const Files f;
    return f;
}

ShadeSettings small() {
    ShadeSettings s;
    s.width_px = s.height_px = 96;
    s.supersampling = 2;
    return s;
}

}  // namespace

TEST(ShadeMaps, ForeignSixteenBitMapRendersWithTheDefaults) {
    const Files& f = files();
    MapReport rep;
    const LoadedNormalMap m = load_normal_map(f.map, {}, TextureWrap::Repeat, rep);
    EXPECT_FALSE(m.info.from_metadata);
    EXPECT_EQ(m.info.space, NormalSpace::Tangent);
    EXPECT_EQ(m.info.frame, TangentFrame::MikkTSpace);
    EXPECT_EQ(m.info.green, GreenConvention::OpenGL);
    EXPECT_TRUE(rep.warnings.empty());
    // Same image as the in-memory bake, up to the 16-bit quantization of the file.
    const Texture mem(f.asset.normals, 3);
    const Mesh mesh = load_mesh(f.mesh);
    const ShadeScene a = make_shade_scene(mesh, &m.texture, m.info), b = make_shade_scene(f.asset.mesh, &mem, f.asset.info);
    const double foreign = nmse_rgb(render(a, small()).image, render(b, small()).image);
    // 16-bit quantization of the normals (0.0016 deg mean) in the image: measured 4.7e-11;
    // bound 3e-10 (6x).
    EXPECT_LT(foreign, 3e-10);
    // A DirectX-green copy read with --green dx gives the same normals.
    Image dx = read_image(f.map);
    for (int y = 0; y < dx.height; ++y)
        for (int x = 0; x < dx.width; ++x) dx.at(x, y, 1) = 1.0f - dx.at(x, y, 1);
    NormalMapOverrides o;
    o.green = GreenConvention::DirectX;
    const LoadedNormalMap d = decode_normal_map(dx, "dx", o, TextureWrap::Repeat, rep);
    for (int y = 0; y < 128; y += 17)
        for (int x = 0; x < 128; x += 13)
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(d.texture.texel(x, y)[c], m.texture.texel(x, y)[c], 1e-6f);
}

TEST(ShadeMaps, BadMapsGiveClearErrorsOrCountedWarnings) {
    const tests::TempDir dir("shade-maps");
    auto at = [&](const std::string& name) { return dir / name; };
    MapReport rep;
    // Missing file: the path in the message.
    EXPECT_NE(error_of([&] { load_normal_map(at("nope.png"), {}, TextureWrap::Repeat, rep); }).find("nope.png"),
              std::string::npos);
    // One channel: a height map, not a normal map.
    EXPECT_NE(error_of([&] { decode_normal_map(Image(4, 4, 1, 0.5f), "grey", {}, TextureWrap::Repeat, rep); })
                  .find("1 channel"),
              std::string::npos);
    // NaN texels: flat normals and a warning with the count.
    Image nan_map(8, 8, 3, 0.5f);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) nan_map.at(x, y, 2) = 1.0f;
    nan_map.at(1, 1, 0) = std::nanf("");
    nan_map.at(5, 2, 2) = INFINITY;
    nan_map.at(6, 6, 1) = std::nanf("");
    rep.warnings.clear();
    const LoadedNormalMap m = decode_normal_map(nan_map, "nan.png", {}, TextureWrap::Repeat, rep);
    ASSERT_EQ(rep.warnings.size(), 1u);
    EXPECT_NE(rep.warnings[0].find("3 of 64 texels are NaN"), std::string::npos) << rep.warnings[0];
    EXPECT_EQ(m.texture.texel(1, 1)[2], 1.0f);
    // Two channels without metadata: X, Y with Z reconstructed, said in a warning.
    rep.warnings.clear();
    const LoadedNormalMap xy = decode_normal_map(Image(4, 4, 2, 0.5f), "bc5.png", {}, TextureWrap::Repeat, rep);
    EXPECT_EQ(rep.warnings.size(), 1u);
    EXPECT_NEAR(xy.texture.texel(2, 2)[2], 1.0f, 1e-6f);
    // ... but a map whose metadata says RGB must have 3.
    Image meta(4, 4, 2, 0.5f);
    meta.attributes["relief:kind"] = "normal";
    meta.attributes["relief:encoding"] = "rgb";
    EXPECT_NE(error_of([&] { decode_normal_map(meta, "meta.exr", {}, TextureWrap::Repeat, rep); }).find("needs 3"),
              std::string::npos);
    // Cosine map with too few channels; cosine map of another size than the normal map.
    const std::string three = at("three.exr");
    write_image(three, Image(4, 4, 3, 0.5f));
    EXPECT_NE(error_of([&] { load_cosine_map(three, TextureWrap::Repeat, rep); }).find("cosine map has 4"),
              std::string::npos);
    EXPECT_NE(error_of([&] { check_same_size(Texture(Image(8, 8, 3)), "n.png", Texture(Image(4, 4, 4)), "c.png"); })
                  .find("8x8"),
              std::string::npos);
    // Height map with NaN and out-of-range texels: clamped and counted.
    Image h(4, 4, 1, 0.5f);
    h.at(0, 0) = std::nanf("");
    h.at(1, 0) = 1.5f;
    const std::string hp = at("h.exr");
    ImageWriteOptions fw;
    fw.pixel_type = PixelType::Float;
    write_image(hp, h, fw);
    rep.warnings.clear();
    const Texture ht = load_height_map(hp, TextureWrap::Clamp, rep);
    EXPECT_EQ(rep.warnings.size(), 2u);
    EXPECT_EQ(ht.texel(0, 0)[0], 1.0f);
    EXPECT_EQ(ht.texel(1, 0)[0], 1.0f);
}

TEST(ShadeMaps, MapsAgainstTheMeshUvLayout) {
    MapReport rep;
    Mesh plane = make_plane(2);
    const Texture map(Image(64, 64, 3, 0.5f), 3);
    check_map_against_mesh(plane, map, "n.png", rep);
    EXPECT_TRUE(rep.warnings.empty());
    // UVs beyond [0, 1]: counted.
    for (Vec2& uv : plane.uvs) uv *= 2.0f;
    check_map_against_mesh(plane, map, "n.png", rep);
    ASSERT_EQ(rep.warnings.size(), 1u);
    EXPECT_NE(rep.warnings[0].find("UV corners"), std::string::npos);
    // A 2x2 map on a 1,024-triangle sphere: coarser than its UV layout.
    rep.warnings.clear();
    check_map_against_mesh(make_uv_sphere(32, 17), Texture(Image(2, 2, 3), 3), "tiny.png", rep);
    ASSERT_EQ(rep.warnings.size(), 1u);
    EXPECT_NE(rep.warnings[0].find("texels per UV triangle"), std::string::npos);
    // No UVs at all: an error naming the mesh.
    Mesh bare = make_plane(2);
    bare.uvs.clear();
    bare.uv_tris.clear();
    bare.name = "bare.obj";
    EXPECT_NE(error_of([&] { check_map_against_mesh(bare, map, "n.png", rep); }).find("bare.obj"), std::string::npos);
    EXPECT_THROW(make_shade_scene(bare, &map, NormalMapInfo{}), Error);
}

TEST(ShadeMaps, OutputsAreLinearExrAndDisplayReferredPng) {
    const tests::TempDir dir("shade-maps");
    auto at = [&](const std::string& name) { return dir / name; };
    const Files& f = files();
    MapReport rep;
    const LoadedNormalMap m = load_normal_map(f.map, {}, TextureWrap::Repeat, rep);
    const ShadeScene scene = make_shade_scene(f.asset.mesh, &m.texture, m.info);
    const ShadeResult r = render(scene, small());
    write_preview(at("out.exr"), r.image);
    write_preview(at("out.png"), r.image);
    const Image exr = read_image(at("out.exr")), png = read_image(at("out.png"));
    ASSERT_EQ(exr.channels, 4);
    ASSERT_EQ(png.channels, 3);
    // EXR: the render itself (half precision); PNG: the sRGB display encoding of it.
    const int x = 48, y = 48;
    EXPECT_NEAR(exr.at(x, y, 0), r.image.at(x, y, 0), 2e-3f);
    const float lin = r.image.at(x, y, 0);
    const float srgb = lin <= 0.0031308f ? 12.92f * lin : 1.055f * std::pow(lin, 1 / 2.4f) - 0.055f;
    EXPECT_NEAR(png.at(x, y, 0), srgb, 1.0f / 255 + 1e-4f);
    // A config given by path (or $OCIO) replaces the built-in sRGB: a raw display here.
    const std::string cfg = at("raw.ocio");
    std::ofstream(cfg) << "ocio_profile_version: 2\n"
                          "roles: {default: linear, scene_linear: linear}\n"
                          "displays:\n  Raw:\n    - !<View> {name: Raw, colorspace: linear}\n"
                          "colorspaces:\n  - !<ColorSpace> {name: linear}\n";
    PreviewWriteOptions o;
    o.colour.config_path = cfg;
    write_preview(at("raw.png"), r.image, o);
    EXPECT_NEAR(read_image(at("raw.png")).at(x, y, 0), std::min(lin, 1.0f), 1.0f / 255 + 1e-4f);
    o.colour.config_path = at("missing.ocio");
    EXPECT_THROW(write_preview(at("never.png"), r.image, o), Error);
    EXPECT_FALSE(fs::exists(at("never.png")));
}

TEST(ShadeMaps, ShadeAndCompareCommands) {
    const tests::TempDir dir("shade-maps");
    auto at = [&](const std::string& name) { return dir / name; };
    const Files& f = files();
    const std::string out = at("cli.png"), ref = at("cli-ref.png");
    auto [rc, err] = run_relief("shade '" + f.mesh + "' --normal-map '" + f.map + "' -o '" + out + "' --size 80 --ss 2");
    EXPECT_EQ(rc, 0) << err;
    EXPECT_TRUE(fs::exists(out));
    std::tie(rc, err) = run_relief("shade '" + f.mesh + "' --normal-map '" + f.map + "' -o '" + ref +
                                   "' --size 80 --ss 2 --method reference --stats");
    EXPECT_EQ(rc, 0) << err;
    // Texture-space preview and a turntable sheet.
    std::tie(rc, err) = run_relief("shade --normal-map '" + f.map + "' -o '" + at("flat.png") + "'");
    EXPECT_EQ(rc, 0) << err;
    EXPECT_EQ(read_image(at("flat.png")).width, 128);
    std::tie(rc, err) = run_relief("shade '" + f.mesh + "' --normal-map '" + f.map + "' -o '" + at("sheet.png") +
                                   "' --size 40 --ss 1 --turntable 4");
    EXPECT_EQ(rc, 0) << err;
    EXPECT_EQ(read_image(at("sheet.png")).width, 80);
    // Bad input: missing map (3), unknown method (2), normal-only transform on a MikkTSpace map (2).
    std::tie(rc, err) = run_relief("shade '" + f.mesh + "' --normal-map '" + at("nope.png") + "' -o '" + at("x.png") + "'");
    EXPECT_EQ(rc, 3);
    EXPECT_NE(err.find("nope.png"), std::string::npos);
    std::tie(rc, err) = run_relief("shade '" + f.mesh + "' --normal-map '" + f.map + "' -o '" + at("x.png") + "' --method brdf=nope");
    EXPECT_EQ(rc, 2);
    EXPECT_NE(err.find("w16"), std::string::npos);
    std::tie(rc, err) = run_relief("shade '" + f.mesh + "' --normal-map '" + f.map + "' -o '" + at("x.png") +
                                   "' --method tangent=cartesian --size 16");
    EXPECT_EQ(rc, 2);
    EXPECT_FALSE(fs::exists(at("x.png")));
    // compare: idiff's exit codes.
    EXPECT_EQ(run_relief("compare '" + out + "' '" + out + "'").first, 0);
    EXPECT_EQ(run_relief("compare '" + out + "' '" + ref + "' --warn 1e-12 --fail 1").first, 1);
    EXPECT_EQ(run_relief("compare '" + out + "' '" + ref + "' --warn 1e-12 --fail 1e-11").first, 2);
    EXPECT_EQ(run_relief("compare '" + out + "' '" + at("flat.png") + "'").first, 3);
    EXPECT_EQ(run_relief("compare '" + out + "' '" + at("nope.png") + "'").first, 4);
    EXPECT_EQ(run_relief("compare '" + f.map + "' '" + f.map + "' --normals --metric angle-max --warn 0 --fail 0.01 "
                         "--diff '" + at("d.png") + "'").first, 0);
    EXPECT_TRUE(fs::exists(at("d.png")));
}
