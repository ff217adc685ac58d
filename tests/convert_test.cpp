// relief convert (jobs/convert_job.*): round trips through encodings, conventions and
// frames on the demo assets, each within the documented error of what it passes through
// (docs/maps.md section 3; docs/convert.md has the table these tests print); resizing and
// MIP chains of a 2048^2 demo map, every texel unit length after decoding, checked against
// block means computed here; metadata; colour maps; bad input.
#include "bake/cosine_map.h"
#include "bake/normal_encoding.h"
#include "core/image_metadata.h"
#include "jobs/any_job.h"
#include "jobs/batch.h"
#include "jobs/job_key.h"
#include "jobs/manifest.h"
#include "mesh/load.h"
#include "tests/support/convert_maps.h"
#include "tests/support/error_of.h"
#include "tests/support/run_command.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <memory>

using namespace relief;
using namespace relief::tests;
namespace fs = std::filesystem;

namespace {

// docs/maps.md section 3, maximum angular error (degrees) of one store, tangent space.
struct Bound {
    double rgb, polar, oct, cosine;
};
constexpr Bound kMax8{0.3866, 0.7258, 0.5475, 0.316};
constexpr Bound kMax16{0.00149, 0.00283, 0.00213, 0.00127};

// The demo assets' maps, made once: the plane's relief (height field, 512^2) and the bumpy
// sphere asset's ray bake (its 388,800-triangle high poly onto the UV sphere, 512^2), each as
// 8- and 16-bit PNGs, and the bumpy sphere's low poly.
struct DemoMaps {
    Scratch dir;
    std::string plane8, plane16, sphere8, sphere16, sphere_low;
    std::vector<uint8_t> sphere_covered;  // texels whose centre the low poly's UVs cover
    Image sphere_object;                  // the bake's object-space field (float, unpadded)
};

const DemoMaps& demo_maps() {
    // A static object, not a leaked pointer: its folder is removed when the process ends.
    static const std::unique_ptr<DemoMaps> m = [] {
        auto d = std::make_unique<DemoMaps>();
        const Image plane = plane_relief_normals(512);
        d->plane8 = d->dir / "plane8.png";
        d->plane16 = d->dir / "plane16.png";
        write_normal_map(d->plane8, plane, PixelType::UInt8);
        write_normal_map(d->plane16, plane, PixelType::UInt16);
        const DemoAsset a = make_demo_asset("bumpy-sphere");
        BakeSettings s;
        s.width = s.height = 512;
        s.want_coverage = s.want_distance = false;
        BakeResult r = bake_from_high(a.low, nullptr, a.high, s);
        d->sphere_object = r.object;
        const Image& sphere = pad_tangent_fully(r);
        d->sphere8 = d->dir / "sphere8.png";
        d->sphere16 = d->dir / "sphere16.png";
        write_normal_map(d->sphere8, sphere, PixelType::UInt8);
        write_normal_map(d->sphere16, sphere, PixelType::UInt16);
        d->sphere_low = d->dir / "sphere-low.obj";
        write_obj(d->sphere_low, a.low);
        d->sphere_covered.resize(r.texel_state.size());
        for (std::size_t i = 0; i < r.texel_state.size(); ++i)
            d->sphere_covered[i] = r.texel_state[i] == TexelState::Baked;
        return d;
    }();
    return *m;
}

// in -> (options a) -> mid -> (options b) -> out; the angles between in and out.
template <class A, class B>
Spread round_trip(const std::string& in, const Scratch& dir, const std::string& mid_name, A&& first, B&& second,
                  const std::vector<uint8_t>& use = {}) {
    jobs::ConvertJob j1 = convert_job(in, dir / mid_name);
    first(j1);
    const jobs::JobResult r1 = convert(j1);
    for (const auto& [k, v] : r1.statistics)
        if (k == "clamped_below_horizon") {
            EXPECT_EQ(v, 0) << "a demo normal points below the surface";
        }
    jobs::ConvertJob j2 = convert_job(dir / mid_name, dir / ("back_" + mid_name));
    second(j2);
    convert(j2);
    return rgb_angles(read_image(in), read_image(dir / ("back_" + mid_name)), use);
}

void print_row(const char* name, const char* depth, const Spread& s, double bound) {
    std::printf("  %-40s %-7s mean %.5f max %.5f deg (bound %.5f)\n", name, depth, s.mean, s.max, bound);
}

}  // namespace

// ---- round trips ----------------------------------------------------------------------------

TEST(ConvertRoundTrip, EncodingsWithinTheirDocumentedError) {
    const DemoMaps& m = demo_maps();
    const Scratch dir;
    std::printf("round trips (angle between the input's and the result's decoded normals):\n");
    for (const auto& [name, in8, in16] : {std::tuple{"plane relief", m.plane8, m.plane16},
                                          std::tuple{"bumpy sphere bake", m.sphere8, m.sphere16}}) {
        for (int bits : {8, 16}) {
            const std::string& in = bits == 8 ? in8 : in16;
            const Bound& b = bits == 8 ? kMax8 : kMax16;
            const char* depth = bits == 8 ? "8-bit" : "16-bit";
            const std::string tag = fmt::format("{}{}", name[0], bits);
            auto to = [](jobs::MapEncoding e) { return [e](jobs::ConvertJob& j) { j.encoding = e; }; };
            const Spread polar =
                round_trip(in, dir, tag + "_polar.png", to(jobs::MapEncoding::Polar), to(jobs::MapEncoding::Rgb));
            print_row(fmt::format("{}: rgb -> polar -> rgb", name).c_str(), depth, polar, b.polar + b.rgb);
            EXPECT_LE(polar.max, b.polar + b.rgb);
            const Spread oct = round_trip(in, dir, tag + "_oct.png", to(jobs::MapEncoding::Octahedral),
                                          to(jobs::MapEncoding::Rgb));
            print_row(fmt::format("{}: rgb -> octahedral -> rgb", name).c_str(), depth, oct, b.oct + b.rgb);
            EXPECT_LE(oct.max, b.oct + b.rgb);
            const Spread cos = round_trip(in, dir, tag + "_cos.png", to(jobs::MapEncoding::Cosine),
                                          to(jobs::MapEncoding::Rgb));
            print_row(fmt::format("{}: rgb -> cosine -> rgb", name).c_str(), depth, cos, b.cosine + b.rgb);
            EXPECT_LE(cos.max, b.cosine + b.rgb);
            // gl -> dx -> gl flips the green channel in channel space: exact.
            const Spread green = round_trip(
                in, dir, tag + "_dx.png", [](jobs::ConvertJob& j) { j.convention = GreenConvention::DirectX; },
                [](jobs::ConvertJob& j) { j.convention = GreenConvention::OpenGL; });
            print_row(fmt::format("{}: gl -> dx -> gl", name).c_str(), depth, green, 0.0);
            EXPECT_EQ(green.max, 0.0);
            EXPECT_EQ(read_image(in).pixels, read_image(dir / ("back_" + tag + "_dx.png")).pixels);
            // dx really is the other convention: G' = 1 - G.
            const Image a = read_image(in), d = read_image(dir / (tag + "_dx.png"));
            EXPECT_EQ(d.attribute(kMetaGreen), "dx");
            const float step = bits == 8 ? 1.0f / 255 : 1.0f / 65535;
            for (std::size_t i = 0; i < a.pixels.size(); i += 3 * 997) EXPECT_NEAR(d.pixels[i + 1], 1.0f - a.pixels[i + 1], step / 4);
        }
    }
}

TEST(ConvertRoundTrip, FramesThroughTheBumpySphereLowPoly) {
    const DemoMaps& m = demo_maps();
    const Scratch dir;
    std::printf("frame round trips on the bumpy sphere asset's bake (texels its UVs cover; the others are padding):\n");
    for (int bits : {8, 16}) {
        const std::string& in = bits == 8 ? m.sphere8 : m.sphere16;
        const double bound = 2 * (bits == 8 ? kMax8.rgb : kMax16.rgb) + 1e-4;
        const char* depth = bits == 8 ? "8-bit" : "16-bit";
        const Spread obj = round_trip(
            in, dir, fmt::format("obj{}.png", bits),
            [&](jobs::ConvertJob& j) {
                j.space = NormalSpace::Object;
                j.mesh = m.sphere_low;
            },
            [&](jobs::ConvertJob& j) {
                j.space = NormalSpace::Tangent;
                j.mesh = m.sphere_low;
            },
            m.sphere_covered);
        print_row("tangent -> object -> tangent", depth, obj, bound);
        EXPECT_LE(obj.max, bound);
        EXPECT_EQ(obj.count, std::count(m.sphere_covered.begin(), m.sphere_covered.end(), 1));
        const Spread no = round_trip(
            in, dir, fmt::format("no{}.png", bits),
            [&](jobs::ConvertJob& j) {
                j.frame = TangentFrame::NormalOnly;
                j.mesh = m.sphere_low;
            },
            [&](jobs::ConvertJob& j) {
                j.frame = TangentFrame::MikkTSpace;
                j.mesh = m.sphere_low;
            },
            m.sphere_covered);
        print_row("mikktspace -> normal-only -> mikktspace", depth, no, bound);
        EXPECT_LE(no.max, bound);
    }
    // The object-space map carries its metadata, and equals the bake's own object-space map
    // of the same texels (the bake transforms the high poly's normals, convert the map's).
    const Image obj = read_image(dir / "obj16.png");
    EXPECT_EQ(obj.attribute(kMetaSpace), "object");
    EXPECT_EQ(obj.attribute("relief:source"), m.sphere16);
}

TEST(ConvertRoundTrip, ObjectSpaceMatchesTheBakesOwn) {
    // Tangent -> object through the low poly against the bake's object-space field of the
    // same bake: within the 16-bit storage of the tangent map and of the result.
    const DemoMaps& m = demo_maps();
    const Scratch dir;
    jobs::ConvertJob j = convert_job(m.sphere16, dir / "o.exr");
    j.space = NormalSpace::Object;
    j.mesh = m.sphere_low;
    j.depth = PixelType::Float;
    convert(j);
    const Image o = read_image(dir / "o.exr");
    Spread sp;
    for (std::size_t i = 0; i < m.sphere_covered.size(); ++i)
        if (m.sphere_covered[i]) {
            const float* e = m.sphere_object.pixels.data() + 3 * i;
            sp.add(angle_deg(raw_rgb(o, i), DVec3(e[0], e[1], e[2])));
        }
    sp.done();
    std::printf("  bumpy sphere: converted object-space map vs the bake's: mean %.5f max %.5f deg\n", sp.mean, sp.max);
    EXPECT_LE(sp.max, kMax16.rgb + 1e-4);
}

TEST(ConvertRoundTrip, FramesAtTheLargerSizeWhenResizing) {
    const DemoMaps& m = demo_maps();
    const Scratch dir;
    // Shrinking: the frames at the input's 512^2, then the 2 x 2 means, against the bake's own
    // object-space field's 2 x 2 means (blocks its UVs cover entirely).
    jobs::ConvertJob small = convert_job(m.sphere16, dir / "o256.exr");
    small.space = NormalSpace::Object;
    small.mesh = m.sphere_low;
    small.size = std::pair{256, 256};
    small.depth = PixelType::Float;
    convert(small);
    const Image o = read_image(small.output);
    Spread sp;
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 256; ++x) {
            DVec3 sum(0);
            bool full = true;
            for (int j = 0; j < 2; ++j)
                for (int i = 0; i < 2; ++i) {
                    const std::size_t t = std::size_t(2 * y + j) * 512 + 2 * x + i;
                    full = full && m.sphere_covered[t];
                    const float* e = m.sphere_object.pixels.data() + 3 * t;
                    sum += DVec3(e[0], e[1], e[2]);
                }
            if (full) sp.add(angle_deg(raw_rgb(o, std::size_t(y) * 256 + x), sum));
        }
    sp.done();
    std::printf("  512 tangent -> 256 object (frames, then 2x2 means) vs the bake's object field's means: mean %.5f "
                "max %.5f deg over %lld blocks\n", sp.mean, sp.max, static_cast<long long>(sp.count));
    EXPECT_LT(sp.max, kMax16.rgb + 1e-4);
    EXPECT_GT(sp.count, 50000);
    // Enlarging: resized first, the frames at the output's size: the same as doing the two
    // steps one after the other.
    jobs::ConvertJob big = convert_job(m.sphere16, dir / "o1024.exr");
    big.space = NormalSpace::Object;
    big.mesh = m.sphere_low;
    big.size = std::pair{1024, 1024};
    big.filter = ResampleFilter::Lanczos;
    big.depth = PixelType::Float;
    convert(big);
    jobs::ConvertJob step1 = convert_job(m.sphere16, dir / "t1024.exr");
    step1.size = std::pair{1024, 1024};
    step1.filter = ResampleFilter::Lanczos;
    step1.depth = PixelType::Float;
    convert(step1);
    jobs::ConvertJob step2 = convert_job(step1.output, dir / "o1024b.exr");
    step2.space = NormalSpace::Object;
    step2.mesh = m.sphere_low;
    step2.depth = PixelType::Float;
    convert(step2);
    const Image e1 = read_image(big.output), e2 = read_image(step2.output);
    EXPECT_LT(rgb_angles(e1, e2).max, 1e-4);  // float rounding of the intermediate file
}

// ---- sample types, dithering, two-channel maps -------------------------------------------------

TEST(ConvertFormats, DitherOnlyWhenReducingTheDepthAndNeverOnMasks) {
    const DemoMaps& m = demo_maps();
    const Scratch dir;
    jobs::ConvertJob d = convert_job(m.plane16, dir / "d.png");
    d.depth = PixelType::UInt8;
    convert(d);
    jobs::ConvertJob nd = d;
    nd.output = dir / "nd.png";
    nd.no_dither = true;
    convert(nd);
    const Image a = read_image(d.output), b = read_image(nd.output), src = read_image(m.plane16);
    std::size_t differ = 0, on_step = 0, on_step_moved = 0;
    double worst = 0, bias = 0, rounded_bias = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) {
        const double v = src.pixels[i] * 255.0, q = std::round(a.pixels[i] * 255.0), r = std::round(b.pixels[i] * 255.0);
        differ += q != r;
        worst = std::max(worst, std::abs(q - v));
        bias += q - v;
        rounded_bias += r - v;
        if (std::abs(v - std::round(v)) < 1e-9) {  // e.g. z = 1 of a flat normal
            ++on_step;
            on_step_moved += q != std::round(v);
        }
    }
    bias /= double(a.pixels.size());
    rounded_bias /= double(a.pixels.size());
    std::printf("  16 -> 8 bits dithered: %zu of %zu values differ from the rounded ones; error at most %.3f step, "
                "mean %.4f step (rounded: %.4f); %zu values on a step, %zu moved\n",
                differ, a.pixels.size(), worst, bias, rounded_bias, on_step, on_step_moved);
    EXPECT_GT(differ, a.pixels.size() / 20);
    EXPECT_LT(worst, 1.0);
    EXPECT_LT(std::abs(bias), 0.01);
    EXPECT_GT(on_step, 1000u);
    EXPECT_EQ(on_step_moved, 0u);
    // 8 -> 8: nothing to dither.
    jobs::ConvertJob same = convert_job(m.plane8, dir / "same.tif");
    convert(same);
    EXPECT_EQ(read_image(same.output).pixels, read_image(m.plane8).pixels);
    EXPECT_EQ(read_image(same.output).attribute("file:pixel_type"), "uint8");
    // A data map (mask) 16 -> 8 is rounded, not dithered.
    Image mask(64, 64, 1);
    for (std::size_t i = 0; i < mask.pixels.size(); ++i) mask.pixels[i] = float(i % 7) / 6;
    mask.attributes[kMetaKind] = "mask";
    ImageWriteOptions w;
    w.pixel_type = PixelType::UInt16;
    write_image(dir / "mask.png", mask, w);
    jobs::ConvertJob mk = convert_job(dir / "mask.png", dir / "mask8.png");
    mk.depth = PixelType::UInt8;
    convert(mk);
    const Image m8 = read_image(mk.output), m16 = read_image(dir / "mask.png");
    for (std::size_t i = 0; i < m8.pixels.size(); ++i)
        ASSERT_EQ(std::lround(m8.pixels[i] * 255.0), std::lround(m16.pixels[i] * 255.0)) << i;
    EXPECT_EQ(m8.attribute(kMetaKind), "mask");
}

TEST(ConvertFormats, TwoChannelXYMapsAndTiledSingleLevels) {
    const Scratch dir;
    const Image n = plane_relief_normals(32);
    Image xy(32, 32, 2);
    for (std::size_t i = 0; i < std::size_t(32) * 32; ++i)
        for (int c = 0; c < 2; ++c) xy.pixels[2 * i + c] = 0.5f + 0.5f * n.pixels[3 * i + c];
    ImageWriteOptions w;
    w.pixel_type = PixelType::Float;
    write_image(dir / "xy.exr", xy, w);
    // As it is (a format change): two channels, and no description relief has no word for.
    convert(convert_job(dir / "xy.exr", dir / "xy.tif"));
    const Image kept = read_image(dir / "xy.tif");
    EXPECT_EQ(kept.channels, 2);
    EXPECT_EQ(kept.attribute(kMetaKind), "");
    EXPECT_EQ(kept.pixels, read_image(dir / "xy.exr").pixels);
    // To rgb: Z reconstructed as sqrt(1 - X^2 - Y^2), with the warning.
    jobs::ConvertJob rgb = convert_job(dir / "xy.exr", dir / "rgb.exr");
    rgb.encoding = jobs::MapEncoding::Rgb;
    rgb.depth = PixelType::Float;
    const jobs::JobResult r = convert(rgb);
    ASSERT_FALSE(r.warnings.empty());
    EXPECT_NE(r.warnings.front().find("read as X, Y with Z = sqrt(1 - X^2 - Y^2)"), std::string::npos);
    const Image out = read_image(rgb.output);
    double worst = 0;
    for (std::size_t i = 0; i < std::size_t(32) * 32; ++i)
        worst = std::max(worst, angle_deg(raw_rgb(out, i), DVec3(n.pixels[3 * i], n.pixels[3 * i + 1],
                                                                   n.pixels[3 * i + 2])));
    EXPECT_LT(worst, 1e-3);
    // --tile alone: tiled, one level, with the texture attributes.
    jobs::ConvertJob t = convert_job(dir / "rgb.exr", dir / "tiled.tif");
    t.tile = 16;
    convert(t);
    const ImageFileInfo info = read_image_file_info(t.output);
    EXPECT_TRUE(info.tiled);
    EXPECT_EQ(info.mip_levels, 1);
    EXPECT_EQ(metadata_text(info, "textureformat"), "Plain Texture");
}

// ---- resizing and MIP levels ------------------------------------------------------------------

namespace {

// The 2048^2 plane relief as a 16-bit PNG, made once.
const std::string& big_map() {
    static const Scratch dir;  // a static object: removed when the process ends
    static const std::string path = [] {
        const std::string p = dir / "plane2048.png";
        write_normal_map(p, plane_relief_normals(2048), PixelType::UInt16);
        return p;
    }();
    return path;
}

// The mean of the decoded (unit) normals of `top` over each 2^k x 2^k block, for k = 0, 1,
// ...: level k + 1 from the 2 x 2 means of level k (the mean of four equal blocks' means is
// the mean of their union).
std::vector<std::vector<DVec3>> block_mean_pyramid(const Image& top) {
    std::vector<std::vector<DVec3>> p(1);
    int w = top.width, h = top.height;
    p[0].resize(std::size_t(w) * h);
    for (std::size_t i = 0; i < p[0].size(); ++i) p[0][i] = glm::normalize(raw_rgb(top, i));
    while (w > 1 && h > 1) {
        const std::vector<DVec3>& a = p.back();
        std::vector<DVec3> b(std::size_t(w / 2) * (h / 2));
        for (int y = 0; y < h / 2; ++y)
            for (int x = 0; x < w / 2; ++x)
                b[std::size_t(y) * (w / 2) + x] = (a[std::size_t(2 * y) * w + 2 * x] + a[std::size_t(2 * y) * w + 2 * x + 1] +
                                                   a[std::size_t(2 * y + 1) * w + 2 * x] +
                                                   a[std::size_t(2 * y + 1) * w + 2 * x + 1]) /
                                                  4.0;
        w /= 2;
        h /= 2;
        p.push_back(std::move(b));
    }
    return p;
}

// The mean of the decoded (unit) normals of `top` over each f x f block.
std::vector<DVec3> block_means(const Image& top, int f) {
    const int w = top.width / f, h = top.height / f;
    std::vector<DVec3> out(std::size_t(w) * h, DVec3(0));
    for (int y = 0; y < top.height; ++y)
        for (int x = 0; x < top.width; ++x)
            out[std::size_t(y / f) * w + x / f] += glm::normalize(raw_rgb(top, std::size_t(y) * top.width + x));
    for (DVec3& v : out) v /= double(f) * f;
    return out;
}

struct Lengths {
    double min = 1e9, max = 0, mean = 0, below_999 = 0;  // below_999: fraction shorter than 0.999
};
Lengths lengths_of(const Image& img) {
    Lengths l;
    const std::size_t n = std::size_t(img.width) * img.height;
    for (std::size_t i = 0; i < n; ++i) {
        const double len = glm::length(raw_rgb(img, i));
        l.min = std::min(l.min, len);
        l.max = std::max(l.max, len);
        l.mean += len;
        l.below_999 += len < 0.999;
    }
    l.mean /= double(n);
    l.below_999 /= double(n);
    return l;
}

}  // namespace

namespace {

// oiiotool and maketx (openimageio-tools) beside relief, where they are installed.
bool have_oiio_tools() {
    static const bool have = run_command("command -v oiiotool && command -v maketx").first == 0;
    return have;
}

void tool(const std::string& cmd) {
    const auto [rc, out] = run_command(cmd, Capture::Both);
    ASSERT_EQ(rc, 0) << cmd << "\n" << out;
}

}  // namespace

TEST(ConvertResize, To512StaysUnitLengthAndIsTheBlockMeanDirectionBesideOiiotool) {
    const Scratch dir;
    const Image top = read_image(big_map());
    const std::vector<DVec3> means = block_means(top, 4);
    std::printf("2048^2 demo normal map (plane relief, 16-bit PNG) -> 512^2, vector lengths after decoding "
                "(|2c - 1|):\n");
    auto print = [](const std::string& name, const Lengths& l) {
        std::printf("  %-40s min %.6f max %.6f mean %.5f shorter than 0.999: %5.2f%%\n", name.c_str(), l.min, l.max,
                    l.mean, 100 * l.below_999);
    };
    for (ResampleFilter f : {ResampleFilter::Box, ResampleFilter::Lanczos}) {
        jobs::ConvertJob j = convert_job(big_map(), dir / fmt::format("r_{}.exr", to_string(f)));
        j.size = std::pair{512, 512};
        j.filter = f;
        j.depth = PixelType::Float;
        j.store_variance = true;
        convert(j);
        const Image r = read_image(j.output);
        ASSERT_EQ(r.width, 512);
        ASSERT_EQ(r.channels, 4);  // rgb + length
        EXPECT_EQ(r.attribute("relief:variance-channel"), "3");
        const Lengths l = lengths_of(r);
        print(fmt::format("relief convert --filter {}", to_string(f)), l);
        EXPECT_GT(l.min, 1.0 - 1e-3);
        EXPECT_LT(l.max, 1.0 + 1e-3);
        if (f != ResampleFilter::Box) continue;
        // Box at 4:1 is the 4 x 4 block mean: its direction, and its length in channel 3.
        Spread dirs, lens;
        for (std::size_t i = 0; i < means.size(); ++i) {
            dirs.add(angle_deg(raw_rgb(r, i), means[i]));
            lens.add(std::abs(r.pixels[4 * i + 3] - glm::length(means[i])));
        }
        dirs.done();
        lens.done();
        EXPECT_LT(dirs.max, 1e-3) << "degrees from the block mean's direction";
        EXPECT_LT(lens.max, 1e-5) << "length channel vs |block mean|";
    }
    if (!have_oiio_tools()) {
        std::printf("  (oiiotool is not installed: openimageio-tools; its figures are not measured)\n");
        return;
    }
    // One oiiotool: its default filter for shrinking (lanczos3), then box. Its vectors shrink.
    tool(fmt::format("oiiotool '{}' --dup --resize 512x512 -d float -o '{}' --pop --resize:filter=box 512x512 -o '{}'",
                     big_map(), dir / "oiio_default.exr", dir / "oiio_box.exr"));
    for (const auto& [name, file] : {std::pair{"oiiotool --resize (default: lanczos3)", "oiio_default.exr"},
                                     std::pair{"oiiotool --resize:filter=box", "oiio_box.exr"}}) {
        const Lengths l = lengths_of(read_image(dir / file));
        print(name, l);
        EXPECT_LT(l.min, 0.99) << name << " renormalizes?";
    }
}

TEST(ConvertResize, MipChainEveryLevelUnitLengthWithTheBlockMeansLengthBesideMaketx) {
    // The 2048^2 map as a float EXR (beside maketx's); a 512^2 one as a 16-bit TIFF (TIFF keeps
    // levels as subimages).
    const Scratch dir;
    write_normal_map(dir / "plane512.png", plane_relief_normals(512), PixelType::UInt16);
    const bool maketx = have_oiio_tools();
    if (maketx) tool(fmt::format("maketx '{}' -d float -o '{}'", big_map(), dir / "maketx.exr"));  // box MIP filter
    for (const char* ext : {".exr", ".tif"}) {
        const bool exr = std::string(ext) == ".exr";
        const std::string in = exr ? big_map() : dir / "plane512.png";
        const std::vector<std::vector<DVec3>> means = block_mean_pyramid(read_image(in));
        jobs::ConvertJob j = convert_job(in, dir / (std::string("mip") + ext));
        j.mipmap = true;
        j.store_variance = true;
        if (exr) j.depth = PixelType::Float;
        convert(j);  // TIFF: 16-bit (the input's)
        const ImageFileInfo info = read_image_file_info(j.output);
        EXPECT_EQ(info.mip_levels, exr ? 12 : 10);  // 2048 .. 1, 512 .. 1
        EXPECT_TRUE(info.tiled);
        EXPECT_EQ(metadata_text(info, "textureformat"), "Plain Texture");
        EXPECT_EQ(metadata_text(info, "wrapmodes"), "clamp,clamp");
        EXPECT_EQ(metadata_text(info, "fovcot"), "1");
        const bool beside = exr && maketx;
        if (beside) {
            const ImageFileInfo m = read_image_file_info(dir / "maketx.exr");
            EXPECT_EQ(info.mip_levels, m.mip_levels);
            EXPECT_EQ(metadata_text(info, "textureformat"), metadata_text(m, "textureformat"));
            std::printf("MIP levels of the 2048^2 demo map, vector lengths after decoding; maketx's box means "
                        "against relief's (direction renormalized, length in the --store-variance channel):\n");
            std::printf("  level   size   relief min len   maketx min len  maketx mean len  maketx < 0.999   "
                        "max angle relief/maketx   max |L_relief - L_maketx|\n");
        }
        const double quant = exr ? 1e-5 : 2e-5;  // float / 16-bit channel step
        for (int k = 0; k < info.mip_levels; ++k) {
            const Image lv = read_image_level(j.output, k);
            ASSERT_EQ(lv.width, (exr ? 2048 : 512) >> k);
            const Lengths l = lengths_of(lv);
            EXPECT_GT(l.min, 1.0 - 1e-3) << ext << " level " << k;
            EXPECT_LT(l.max, 1.0 + 1e-3) << ext << " level " << k;
            double worst_len = 0;
            for (std::size_t i = 0; i < means[k].size(); ++i)
                worst_len = std::max(worst_len, double(std::abs(lv.pixels[4 * i + 3] - glm::length(means[k][i]))));
            EXPECT_LT(worst_len, quant) << ext << " level " << k << ": stored length vs |block mean|";
            if (!beside) continue;
            // Both are box means of the same top level: the same directions, and relief's
            // stored length is maketx's shortened vector (16-bit input: within 1e-4).
            const Image m = read_image_level(dir / "maketx.exr", k);
            ASSERT_EQ(m.width, lv.width);
            const Lengths ml = lengths_of(m);
            double angle = 0, dlen = 0;
            for (std::size_t i = 0; i < std::size_t(lv.width) * lv.height; ++i) {
                const DVec3 mv = raw_rgb(m, i);
                angle = std::max(angle, angle_deg(raw_rgb(lv, i), mv));
                dlen = std::max(dlen, std::abs(double(lv.pixels[4 * i + 3]) - glm::length(mv)));
            }
            std::printf("  %5d  %5d   %14.6f   %14.4f  %15.5f  %13.2f%%   %22.5f   %24.2e\n", k, lv.width, l.min,
                        ml.min, ml.mean, 100 * ml.below_999, angle, dlen);
            EXPECT_LT(angle, 0.01) << "level " << k;
            EXPECT_LT(dlen, 1e-4) << "level " << k;
            if (k >= 2) {
                EXPECT_LT(ml.min, 0.99) << "maketx level " << k;
            }
        }
    }
}

TEST(ConvertResize, LanczosMipsAndToksvigFactor) {
    const Scratch dir;
    write_normal_map(dir / "plane512.png", plane_relief_normals(512), PixelType::UInt16);
    jobs::ConvertJob j = convert_job(dir / "plane512.png", dir / "mip.exr");
    j.mipmap = true;
    j.filter = ResampleFilter::Lanczos;
    j.store_variance = true;
    j.variance = jobs::VarianceForm::Toksvig;
    j.toksvig_exponent = 64;
    j.depth = PixelType::Float;
    j.size = std::pair{384, 256};  // and not square: levels 384x256 .. 1x1
    convert(j);
    const ImageFileInfo info = read_image_file_info(j.output);
    ASSERT_EQ(info.mip_levels, 9);
    EXPECT_EQ(metadata_text(info, "fovcot"), "1.5");
    for (int k = 0; k < info.mip_levels; ++k) {
        const Image lv = read_image_level(j.output, k);
        EXPECT_EQ(lv.width, std::max(1, 384 >> k));
        EXPECT_EQ(lv.height, std::max(1, 256 >> k));
        const Lengths l = lengths_of(lv);
        EXPECT_GT(l.min, 1.0 - 1e-3) << "level " << k;
        EXPECT_LT(l.max, 1.0 + 1e-3) << "level " << k;
        for (std::size_t i = 0; i < std::size_t(lv.width) * lv.height; ++i) {
            const float t = lv.pixels[4 * i + 3];
            ASSERT_TRUE(t >= 0.0f && t <= 1.0f) << "Toksvig factor " << t;
        }
    }
    const Image top = read_image(j.output);
    EXPECT_EQ(top.attribute("relief:variance"), "toksvig");
    EXPECT_EQ(top.attribute("relief:toksvig-exponent"), "64");
}

// ---- what the file says -------------------------------------------------------------------------

TEST(ConvertMetadata, ReliefKeysUpdatedOtherMetadataCarriedJobKeyWritten) {
    const Scratch dir;
    // An EXR with its own metadata besides relief's: a string, a float, a matrix.
    Image n = plane_relief_normals(64);
    Image enc = encode_normal_image(n, NormalEncoding::Rgb, NormalSpace::Tangent, GreenConvention::OpenGL,
                                    TangentFrame::MikkTSpace, false);
    enc.attributes["relief:options"] = "source=height the bake's options";
    ImageWriteOptions w;
    w.pixel_type = PixelType::Half;
    w.metadata.push_back(MetadataItem::text("Artist", "a demanding user"));
    w.metadata.push_back(MetadataItem::text("owner", "studio"));
    w.metadata.push_back(MetadataItem::number("relief_test_float", 2.5f));
    write_image(dir / "in.exr", enc, w);

    jobs::ConvertJob j = convert_job(dir / "in.exr", dir / "out.png");
    j.encoding = jobs::MapEncoding::Octahedral;
    j.convention = GreenConvention::DirectX;
    j.size = std::pair{32, 32};
    const jobs::JobResult r = convert(j);
    const Image out = read_image(dir / "out.png");
    EXPECT_EQ(out.attribute(kMetaKind), "normal");
    EXPECT_EQ(out.attribute(kMetaEncoding), "octahedral");
    EXPECT_EQ(out.attribute(kMetaGreen), "dx");
    EXPECT_EQ(out.attribute(kMetaFrame), "mikktspace");
    EXPECT_EQ(out.attribute(kMetaSpace), "tangent");
    EXPECT_EQ(out.attribute("relief:size"), "32x32");
    EXPECT_EQ(out.attribute("relief:source"), dir / "in.exr");
    EXPECT_EQ(out.attribute("relief:options"), "source=height the bake's options");  // kept
    EXPECT_EQ(out.attribute("relief:conversion"), "encoding=octahedral convention=dx size=32x32");
    EXPECT_EQ(out.attribute(kMetaJobKey), jobs::job_key(j));
    EXPECT_EQ(out.channels, 3);  // octahedral outside EXR: a zero third channel
    // PNG keeps text metadata (its text chunks); OpenImageIO reads EXR's owner as Copyright.
    const ImageFileInfo info = read_image_file_info(dir / "out.png");
    EXPECT_EQ(metadata_text(info, "Artist"), "a demanding user");
    EXPECT_EQ(metadata_text(info, "Copyright"), "studio");
    // EXR and TIFF keep typed values.
    for (const char* ext : {".exr", ".tif"}) {
        jobs::ConvertJob t = convert_job(dir / "in.exr", dir / (std::string("typed") + ext));
        t.depth = PixelType::Float;
        convert(t);
        const ImageFileInfo ti = read_image_file_info(t.output);
        EXPECT_EQ(metadata_text(ti, "Artist"), "a demanding user") << ext;
        EXPECT_EQ(metadata_text(ti, "Copyright"), "studio") << ext;
        if (std::string(ext) == ".exr") {
            EXPECT_EQ(metadata_text(ti, "relief_test_float"), "2.5");
        }
    }
    EXPECT_EQ(jobs::recorded_job_key(dir / "out.png"), jobs::job_key(j));
    EXPECT_EQ(r.outputs, std::vector<std::string>{dir / "out.png"});

    // A second conversion keeps the first one's history.
    jobs::ConvertJob j2 = convert_job(dir / "out.png", dir / "out2.exr");
    j2.encoding = jobs::MapEncoding::Rgb;
    convert(j2);
    EXPECT_EQ(read_image(dir / "out2.exr").attribute("relief:conversion"),
              "encoding=octahedral convention=dx size=32x32 | encoding=rgb");
}

TEST(ConvertMetadata, HeightMapsResizeAsDataAndKeepTheirScale) {
    const Scratch dir;
    const ReliefHeightField field;
    Image h = height_field_image(field, 256);
    ImageWriteOptions w;
    w.pixel_type = PixelType::UInt16;
    write_image(dir / "h.png", h, w);
    jobs::ConvertJob j = convert_job(dir / "h.png", dir / "h128.exr");
    j.size = std::pair{128, 128};
    j.depth = PixelType::Float;
    convert(j);
    const Image r = read_image(dir / "h128.exr");
    EXPECT_EQ(r.channels, 1);
    EXPECT_EQ(r.attribute(kMetaKind), "height");
    EXPECT_EQ(r.attribute(kMetaHeightScale), h.attribute(kMetaHeightScale));
    EXPECT_EQ(r.attribute(kMetaExtent), h.attribute(kMetaExtent));
    // A box 2:1 is the 2 x 2 mean of the 16-bit heights.
    const Image h16 = read_image(dir / "h.png");
    double worst = 0;
    for (int y = 0; y < 128; ++y)
        for (int x = 0; x < 128; ++x) {
            const double m = (h16.at(2 * x, 2 * y) + h16.at(2 * x + 1, 2 * y) + h16.at(2 * x, 2 * y + 1) +
                              h16.at(2 * x + 1, 2 * y + 1)) / 4.0;
            worst = std::max(worst, std::abs(m - r.at(x, y)));
        }
    EXPECT_LT(worst, 1e-7);
    // And --from-height on it matches relief bake --height's normals at that size.
    jobs::ConvertJob n = convert_job(dir / "h.png", dir / "n.exr");
    n.from_height = true;
    n.depth = PixelType::Float;
    n.height_filter = HeightFilter::CentralDifference;
    convert(n);
    HeightToNormalOptions ho;
    ho.filter = HeightFilter::CentralDifference;
    // The scale the metadata gives, computed here: height_scale * width / extent texels.
    ho.scale_texels = std::stod(h16.attribute(kMetaHeightScale)) * h16.width / std::stod(h16.attribute(kMetaExtent));
    const Image expect = height_to_normals(h16, ho);
    const Image got = read_image(dir / "n.exr");
    double d = 0;
    for (std::size_t i = 0; i < expect.pixels.size(); ++i)
        d = std::max(d, std::abs(double(expect.pixels[i]) - (2.0 * got.pixels[i] - 1.0)));
    EXPECT_LT(d, 1e-6);
    EXPECT_EQ(got.attribute(kMetaKind), "normal");
    EXPECT_EQ(got.attribute(kMetaHeightScale), "");  // a height map's keys go with the kind
}

// ---- curvature from a normal map ---------------------------------------------------------------

TEST(ConvertCurvature, AParaboloidsMapGivesItsMeanCurvatureInBothConventions) {
    // h = -a (x^2 + y^2) / 2 texels about the centre: exact mean curvature
    // a (2 + a^2 r^2) / (2 (1 + a^2 r^2)^1.5) (docs/maps.md), written by the test.
    const Scratch dir;
    const int n = 96;
    const double a = 1.0 / 40.0, c = (n - 1) / 2.0, scale = 20.0;
    Image normals(n, n, 3);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const DVec3 nn = glm::normalize(DVec3(a * (x - c), a * (c - y), 1.0));  // +v up: rows run down
            for (int k = 0; k < 3; ++k) normals.at(x, y, k) = float(nn[k]);
        }
    for (GreenConvention g : {GreenConvention::OpenGL, GreenConvention::DirectX}) {
        Image enc = encode_normal_image(normals, NormalEncoding::Rgb, NormalSpace::Tangent, g,
                                        TangentFrame::MikkTSpace, false);
        ImageWriteOptions w;
        w.pixel_type = PixelType::UInt16;
        w.color_space = "Linear";
        write_image(dir / "n.png", enc, w);
        jobs::ConvertJob j = convert_job(dir / "n.png", dir / "k.exr");
        j.to_curvature = true;
        j.curvature_scale = scale;
        j.depth = PixelType::Float;
        convert(j);
        const Image k = read_image(dir / "k.exr");
        ASSERT_EQ(k.channels, 1);
        EXPECT_EQ(k.attribute(kMetaKind), "curvature");
        double worst = 0;
        for (int y = 1; y < n - 1; ++y)
            for (int x = 1; x < n - 1; ++x) {
                const double r2 = (x - c) * (x - c) + (c - y) * (c - y);
                const double h = a * (2 + a * a * r2) / (2 * std::pow(1 + a * a * r2, 1.5));
                worst = std::max(worst, std::abs(k.at(x, y) - (0.5 + 0.5 * std::min(1.0, h * scale))));
            }
        // Measured 1.74e-4 in both conventions: the 16-bit store (1.5e-5 per component,
        // through the central differences about 1.5e-5 in H, times scale / 2 = 10) plus the
        // differences' own error (3e-4 relative, bake/normal_map_curvature.h's test); bound 3x.
        EXPECT_LT(worst, 5e-4) << (g == GreenConvention::OpenGL ? "gl" : "dx");
        std::printf("convert --curvature of a paraboloid (%s): max |encoded - exact| %.2e\n",
                    g == GreenConvention::OpenGL ? "gl" : "dx", worst);
    }
    // Refusals before any pixel: a normal map's options, an object-space map.
    jobs::ConvertJob bad = convert_job(dir / "n.png", dir / "x.png");
    bad.to_curvature = true;
    bad.encoding = jobs::MapEncoding::Polar;
    EXPECT_NE(error_of([&] { convert(bad); }).find("--encoding describes a normal map"), std::string::npos);
    write_normal_map(dir / "o.png", normals, PixelType::UInt16, NormalSpace::Object);
    bad = convert_job(dir / "o.png", dir / "x.png");
    bad.to_curvature = true;
    EXPECT_NE(error_of([&] { convert(bad); }).find("is an object-space map; --curvature"), std::string::npos);
    bad = convert_job(dir / "n.png", dir / "x.png");
    bad.curvature_scale = 4;
    EXPECT_NE(error_of([&] { convert(bad); }).find("--curvature-scale needs --curvature"), std::string::npos);
    EXPECT_FALSE(fs::exists(dir / "x.png"));
}

// ---- colour maps ---------------------------------------------------------------------------------

namespace {
double srgb_to_linear(double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }
double linear_to_srgb(double v) { return v <= 0.0031308 ? v * 12.92 : 1.055 * std::pow(v, 1 / 2.4) - 0.055; }
}  // namespace

TEST(ConvertColour, SrgbToLinearAndFilteringInLinearPremultiplied) {
    const Scratch dir;
    Image c(4, 2, 4);
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 4; ++x) {
            float* t = c.texel(x, y);
            t[0] = float(x) / 3;
            t[1] = float(y);
            t[2] = 0.5f;
            t[3] = 1.0f;
        }
    // The right 2 x 2 block: one opaque red texel and three transparent green ones.
    for (int y = 0; y < 2; ++y)
        for (int x = 2; x < 4; ++x) {
            float* t = c.texel(x, y);
            t[0] = 0;
            t[1] = 1;
            t[2] = 0;
            t[3] = 0;
        }
    c.at(3, 1, 0) = 1;
    c.at(3, 1, 1) = 0;
    c.at(3, 1, 3) = 1;
    ImageWriteOptions w;
    w.pixel_type = PixelType::UInt16;
    w.color_space = "sRGB";
    write_image(dir / "albedo.png", c, w);
    const Image in = read_image(dir / "albedo.png");

    EXPECT_EQ(nonlinear_colour_tag(read_image_file_info(dir / "albedo.png")), "a PNG sRGB chunk");
    jobs::ConvertJob lin = convert_job(dir / "albedo.png", dir / "albedo.exr");
    lin.input_kind = jobs::MapKind::Color;
    lin.to_colorspace = "linear";
    lin.depth = PixelType::Float;
    convert(lin);
    const Image l = read_image(dir / "albedo.exr");
    for (std::size_t i = 0; i < l.pixels.size(); ++i) {
        const double expect = i % 4 == 3 ? in.pixels[i] : srgb_to_linear(in.pixels[i]);
        EXPECT_NEAR(l.pixels[i], expect, 2e-6) << i;
    }
    // The output is tagged with its space (a PNG: gAMA 1.0, no sRGB chunk).
    jobs::ConvertJob lin_png = lin;
    lin_png.output = dir / "albedo_linear.png";
    lin_png.depth = PixelType::UInt16;
    convert(lin_png);
    EXPECT_EQ(metadata_text(read_image_file_info(lin_png.output), "oiio:ColorSpace"), "linear");
    EXPECT_EQ(nonlinear_colour_tag(read_image_file_info(lin_png.output)), std::nullopt);

    // Halving it: filtered in linear light, premultiplied by alpha, back to sRGB.
    jobs::ConvertJob half = convert_job(dir / "albedo.png", dir / "small.exr");
    half.input_kind = jobs::MapKind::Color;
    half.size = std::pair{2, 1};
    half.depth = PixelType::Float;
    convert(half);
    const Image s = read_image(dir / "small.exr");
    ASSERT_EQ(s.width, 2);
    for (int ch = 0; ch < 3; ++ch) {
        double m = 0;
        for (int y = 0; y < 2; ++y)
            for (int x = 0; x < 2; ++x) m += srgb_to_linear(in.at(x, y, ch)) / 4;
        EXPECT_NEAR(s.at(0, 0, ch), linear_to_srgb(m), 2e-5) << ch;
    }
    EXPECT_NEAR(s.at(1, 0, 0), 1.0, 2e-5);  // only the opaque red texel has colour
    EXPECT_NEAR(s.at(1, 0, 1), 0.0, 2e-5);
    EXPECT_NEAR(s.at(1, 0, 3), 0.25, 1e-6);
    jobs::ConvertJob small_png = half;
    small_png.output = dir / "small.png";
    small_png.depth = PixelType::UInt16;
    convert(small_png);
    EXPECT_EQ(nonlinear_colour_tag(read_image_file_info(small_png.output)), "a PNG sRGB chunk");
}

// ---- bad input and refusals ------------------------------------------------------------------------

namespace {

// A PNG with the given chunks between IHDR and IDAT (4 x 4, RGB 8-bit, (128, 128, 255)).
void write_png_with_chunks(const std::string& path, const std::vector<std::pair<std::string, std::string>>& chunks);

uint32_t crc32(const std::string& s) {
    uint32_t c = 0xffffffffu;
    for (unsigned char b : s) {
        c ^= b;
        for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    }
    return ~c;
}

std::string be32(uint32_t v) {
    return {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
}

void write_png_with_chunks(const std::string& path, const std::vector<std::pair<std::string, std::string>>& chunks) {
    // Start from a PNG OpenImageIO writes, then splice the chunks in after IHDR.
    Image img(4, 4, 3);
    for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = i % 3 == 2 ? 1.0f : 128.0f / 255;
    ImageWriteOptions w;
    w.pixel_type = PixelType::UInt8;
    write_image(path, img, w);
    std::ifstream f(path, std::ios::binary);
    std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    // Drop relief's own gAMA chunk (it writes linear as gamma 1.0); keep everything else.
    std::string out = data.substr(0, 33);  // signature + IHDR
    std::size_t pos = 33;
    for (const auto& [type, body] : chunks) out += be32(uint32_t(body.size())) + type + body + be32(crc32(type + body));
    while (pos + 8 <= data.size()) {
        const uint32_t len = (uint32_t(uint8_t(data[pos])) << 24) | (uint32_t(uint8_t(data[pos + 1])) << 16) |
                             (uint32_t(uint8_t(data[pos + 2])) << 8) | uint8_t(data[pos + 3]);
        const std::string type = data.substr(pos + 4, 4);
        if (type != "gAMA") out += data.substr(pos, 12 + len);
        pos += 12 + len;
    }
    std::ofstream(path, std::ios::binary) << out;
}

// The error a job throws, and that it wrote nothing into `dir` but what was there.
std::string refused(const jobs::ConvertJob& j, const Scratch& dir) {
    const std::vector<std::string> before = dir.files();
    const std::string e = error_of([&] { convert(j); });
    EXPECT_EQ(dir.files(), before) << "something was written for: " << e;
    return e;
}

}  // namespace

TEST(ConvertErrors, ColourTaggedDataMapsAreRefusedNamingTheTag) {
    const Scratch dir;
    write_png_with_chunks(dir / "srgb.png", {{"sRGB", std::string(1, '\0')}});
    write_png_with_chunks(dir / "gamma.png", {{"gAMA", be32(45455)}});
    write_png_with_chunks(dir / "linear.png", {{"gAMA", be32(100000)}});
    write_png_with_chunks(dir / "icc.png", {{"iCCP", std::string("Display P3") + '\0' + '\0' + "x"}});
    write_png_with_chunks(dir / "untagged.png", {});
    EXPECT_NE(refused(convert_job(dir / "srgb.png", dir / "o.exr"), dir).find("srgb.png: is tagged as non-linear "
                                                                                  "colour (a PNG sRGB chunk)"),
              std::string::npos);
    EXPECT_NE(refused(convert_job(dir / "gamma.png", dir / "o.exr"), dir).find("a PNG gAMA chunk (gamma 2.2)"),
              std::string::npos);
    EXPECT_NE(refused(convert_job(dir / "icc.png", dir / "o.exr"), dir).find("ICC profile 'Display P3'"),
              std::string::npos);
    // OpenImageIO calls the untagged PNG sRGB too; it carries no tag, so it converts.
    EXPECT_EQ(metadata_text(read_image_file_info(dir / "untagged.png"), "oiio:ColorSpace"), "sRGB");
    EXPECT_EQ(error_of([&] { convert(convert_job(dir / "untagged.png", dir / "u.exr")); }), "");
    EXPECT_EQ(error_of([&] { convert(convert_job(dir / "linear.png", dir / "l.exr")); }), "");
    jobs::ConvertJob ok = convert_job(dir / "srgb.png", dir / "s.exr");
    ok.assume_linear = true;
    EXPECT_EQ(error_of([&] { convert(ok); }), "");
    // ... and the pixels are not colour-converted: 128/255 stays 128/255.
    EXPECT_NEAR(read_image(dir / "s.exr").pixels[0], 128.0 / 255, 1e-3);
    jobs::ConvertJob colour = convert_job(dir / "srgb.png", dir / "c.exr");
    colour.input_kind = jobs::MapKind::Color;
    EXPECT_EQ(error_of([&] { convert(colour); }), "");
}

TEST(ConvertErrors, BadInputAndImpossibleRequestsNameTheFileAndWriteNothing) {
    const Scratch dir;
    const Image n = plane_relief_normals(32);
    write_normal_map(dir / "n.png", n, PixelType::UInt16);
    write_normal_map(dir / "obj.png", n, PixelType::UInt16, NormalSpace::Object);
    {
        std::ofstream(dir / "text.png") << "not an image at all";
        std::ifstream f(dir / "n.png", std::ios::binary);
        std::string d((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
        std::ofstream(dir / "cut.png", std::ios::binary) << d.substr(0, d.size() / 2);
        // Whole chunks and header, garbled pixel data: refused only when the pixels are read.
        std::string g = d;
        const std::size_t idat = g.find("IDAT");
        for (std::size_t i = idat + 4 + 40; i < std::min(g.size(), idat + 4 + 240); ++i) g[i] = char(0x55);
        std::ofstream(dir / "garbled.png", std::ios::binary) << g;
    }
    struct Case {
        std::function<void(jobs::ConvertJob&)> set;
        std::string expect;
    };
    const std::vector<Case> cases = {
        {[&](jobs::ConvertJob& j) { j.input = dir / "missing.png"; }, "missing.png: no such file"},
        {[&](jobs::ConvertJob& j) { j.input = dir / "text.png"; }, "text.png: cannot read image"},
        {[&](jobs::ConvertJob& j) { j.input = dir / "cut.png"; }, "cut.png"},
        {[&](jobs::ConvertJob& j) { j.depth = PixelType::Float; }, "o.png: a png file cannot hold float samples"},
        {[&](jobs::ConvertJob& j) { j.output = dir / "o.jpg"; }, "o.jpg: jpg is a lossy format"},
        {[&](jobs::ConvertJob& j) { j.mipmap = true; }, "o.png: --mipmap writes tiled MIP-mapped OpenEXR or TIFF"},
        {[&](jobs::ConvertJob& j) { j.space = NormalSpace::Object; }, "needs the low poly (--mesh LOW)"},
        {[&](jobs::ConvertJob& j) { j.frame = TangentFrame::NormalOnly; }, "needs the low poly (--mesh LOW)"},
        {[&](jobs::ConvertJob& j) {
             j.input = dir / "obj.png";
             j.encoding = jobs::MapEncoding::Cosine;
         },
         "obj.png: is object space; a cosine map is a tangent-space map"},
        {[&](jobs::ConvertJob& j) { j.output = dir / "nowhere/o.png"; }, "nowhere"},
        {[&](jobs::ConvertJob& j) { j.output = dir / "n.png"; }, "n.png: -o names the input itself"},
        {[&](jobs::ConvertJob& j) {
             j.store_variance = true;
             j.encoding = jobs::MapEncoding::Cosine;
         },
         "o.png: a png file holds at most 4 channels; this map has 5"},
        {[&](jobs::ConvertJob& j) { j.to_colorspace = "linear"; }, "n.png: is a normal map; data maps (normals, "
                                                                   "heights, cosine maps, masks) are never "
                                                                   "colour-converted"},
        {[&](jobs::ConvertJob& j) {
             j.input_kind = jobs::MapKind::Color;
             j.encoding = jobs::MapEncoding::Polar;
         },
         "n.png: --encoding applies to normal maps; this is a colour map"},
        {[&](jobs::ConvertJob& j) {
             j.convention = GreenConvention::DirectX;
             j.space = NormalSpace::Object;
             j.mesh = dir / "n.png";
         },
         "--convention applies to tangent-space maps"},
        {[&](jobs::ConvertJob& j) {
             j.input = dir / "obj.png";
             j.space = NormalSpace::Tangent;
             j.mesh = dir / "missing.obj";
         },
         "missing.obj"},
        {[&](jobs::ConvertJob& j) { j.output = dir / "o.xyz"; }, "o.xyz: no image format writes this extension"},
        {[&](jobs::ConvertJob& j) {
             j.output = dir / "o.jpg";
             j.allow_lossy = true;
             j.depth = PixelType::UInt16;
         },
         "o.jpg: a jpeg file cannot hold uint16 samples"},
        {[&](jobs::ConvertJob& j) {
             j.output = dir / "o.tx";  // the format by its writer, not its extension: a .tx is a TIFF
             j.depth = PixelType::Float;
             j.input_kind = jobs::MapKind::Cosine;
         },
         "n.png: has 3 channels; a cosine map has 4"},
        // Refusals that the header decides come before the pixels are read: the garbled
        // file's header is whole, its pixels are not, and the refusal is what is reported.
        {[&](jobs::ConvertJob& j) { j.input = dir / "garbled.png"; }, "garbled.png: cannot read pixels"},
        {[&](jobs::ConvertJob& j) {
             j.input = dir / "garbled.png";
             j.output = dir / "o.jpg";
         },
         "o.jpg: jpg is a lossy format"},
        {[&](jobs::ConvertJob& j) {
             j.input = dir / "garbled.png";
             j.depth = PixelType::Half;
         },
         "o.png: a png file cannot hold half samples"},
        {[&](jobs::ConvertJob& j) {
             j.input = dir / "garbled.png";
             j.space = NormalSpace::Object;
         },
         "needs the low poly (--mesh LOW)"},
        {[&](jobs::ConvertJob& j) {
             j.input = dir / "garbled.png";
             j.space = NormalSpace::Object;
             j.mesh = dir / "missing.obj";
         },
         "missing.obj: no such file"},
        {[&](jobs::ConvertJob& j) {
             j.input = dir / "garbled.png";
             j.store_variance = true;
             j.encoding = jobs::MapEncoding::Cosine;
         },
         "o.png: a png file holds at most 4 channels; this map has 5"},
    };
    for (const Case& c : cases) {
        jobs::ConvertJob j = convert_job(dir / "n.png", dir / "o.png");
        c.set(j);
        const std::string e = refused(j, dir);
        EXPECT_NE(e.find(c.expect), std::string::npos) << "expected '" << c.expect << "' in '" << e << "'";
    }
    // Lossy output is allowed when asked for.
    jobs::ConvertJob jpg = convert_job(dir / "n.png", dir / "o.jpg");
    jpg.allow_lossy = true;
    EXPECT_EQ(error_of([&] { convert(jpg); }), "");
}

TEST(ConvertErrors, OptionValuesAreRefusedByTheTable) {
    jobs::AnyJob j = jobs::make_job("convert");
    for (const auto& [name, value, expect] :
         {std::tuple{"size", "64.7", "--size '64.7': expected W or WxH"},
          std::tuple{"depth", "32", "--depth '32': expected 8, 16, half or float"},
          std::tuple{"encoding", "spherical", "--encoding 'spherical': unknown value (valid: rgb, polar, "
                                              "octahedral, cosine)"},
          std::tuple{"tile", "24", "--tile '24': must be a multiple of 16"},
          std::tuple{"toksvig-exponent", "nan", "--toksvig-exponent 'nan': expected a finite number"},
          std::tuple{"filter", "mitchell", "--filter 'mitchell': unknown value (valid: box, lanczos)"}}) {
        const std::string e = error_of([&] { jobs::set_option(j, name, value); });
        EXPECT_NE(e.find(expect), std::string::npos) << e;
    }
}

// ---- the command, several inputs, batches, describe ------------------------------------------------

TEST(ConvertCommand, SeveralInputsToAPatternOneBadFileFailsAlone) {
    const Scratch dir;
    const Image n = plane_relief_normals(64);
    write_normal_map(dir / "a.png", n, PixelType::UInt16);
    write_normal_map(dir / "b.png", n, PixelType::UInt8);
    std::ofstream(dir / "bad.png") << "garbage";
    fs::create_directories(dir / "out");
    const auto [rc, text] = run_relief(fmt::format("convert '{}' '{}' '{}' -o '{}' --encoding polar --convention dx",
                                                   dir / "a.png", dir / "bad.png", dir / "b.png",
                                                   dir / "out/{stem}_dx.exr"),
                                       Capture::Both);
    EXPECT_EQ(rc, 3) << text;  // the bad file's class of failure
    EXPECT_NE(text.find("bad.png: cannot read image"), std::string::npos) << text;
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir / "out")) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    EXPECT_EQ(out, (std::vector<std::string>{"a_dx.exr", "b_dx.exr"}));
    EXPECT_EQ(read_image(dir / "out/a_dx.exr").attribute(kMetaEncoding), "polar");
    // Two inputs onto one name is refused before anything runs.
    const auto [rc2, text2] = run_relief(fmt::format("convert '{}' '{}' -o '{}'", dir / "a.png", dir / "b.png",
                                                     dir / "same.exr"),
                                         Capture::Both);
    EXPECT_EQ(rc2, 2);
    EXPECT_NE(text2.find("would both write"), std::string::npos) << text2;
    EXPECT_FALSE(fs::exists(dir / "same.exr"));
    // One input: as a single job; a usage error is exit 2.
    const auto [rc3, text3] = run_relief(fmt::format("convert '{}' -o '{}' --depth float", dir / "a.png",
                                                     dir / "x.png"),
                                         Capture::Both);
    EXPECT_EQ(rc3, 2);
    EXPECT_NE(text3.find("x.png: a png file cannot hold float samples"), std::string::npos) << text3;
}

TEST(ConvertCommand, BatchManifestsAndDescribeKnowTheKind) {
    const Scratch dir;
    const Image n = plane_relief_normals(32);
    write_normal_map(dir / "a_n.png", n, PixelType::UInt16);
    write_normal_map(dir / "b_n.png", n, PixelType::UInt16);
    std::ofstream(dir / "batch.json") << R"({"jobs": [{"kind": "convert", "foreach": "*_n.png", "input": "{path}",
        "output": "tx/{stem}.exr", "mipmap": true, "encoding": "octahedral"}]})";
    const jobs::Manifest m = jobs::load_manifest(dir / "batch.json");
    ASSERT_EQ(m.jobs.size(), 2u);
    jobs::BatchOptions bo;
    const jobs::BatchReport r = jobs::run_batch(m, bo);
    EXPECT_EQ(r.count(jobs::JobStatus::Done), 2);
    EXPECT_EQ(read_image_file_info(dir / "tx/a_n.exr").mip_levels, 6);
    const jobs::BatchReport again = jobs::run_batch(m, bo);
    EXPECT_EQ(again.count(jobs::JobStatus::Skipped), 2);  // up to date: the keys match

    const auto [rc, text] = run_relief("describe", Capture::Both);
    ASSERT_EQ(rc, 0);
    const auto j = nlohmann::json::parse(text.substr(text.find('{')));
    std::set<std::string> names;
    for (const auto& o : j["job_kinds"]["convert"]) names.insert(o["name"].get<std::string>());
    for (const char* want : {"convention", "encoding", "size", "depth", "no-dither", "mipmap", "mesh", "space",
                             "frame", "allow-lossy", "assume-linear", "store-variance", "filter", "from-height"})
        EXPECT_TRUE(names.count(want)) << want;
}
