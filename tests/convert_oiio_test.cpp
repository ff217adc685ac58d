// relief convert beside OpenImageIO's own tools (openimageio-tools, installed by
// scripts/install-deps.sh): a plain format or depth change gives oiiotool's pixels exactly;
// resizing and MIP-mapping a normal map, oiiotool --resize and maketx average the channels
// and the vectors shrink, relief's stay unit length. The figures are printed (docs/convert.md).
// Skipped, saying why, when the tools are not on PATH.
#include "core/image_metadata.h"
#include "tests/support/convert_maps.h"
#include "tests/support/run_command.h"

#include <cstdio>
#include <optional>

using namespace relief;
using namespace relief::tests;

namespace {

bool have_tools() {
    return run_command("command -v oiiotool && command -v maketx").first == 0;
}

#define REQUIRE_TOOLS()                                                                      \
    do {                                                                                     \
        if (!have_tools()) GTEST_SKIP() << "oiiotool or maketx is not installed (openimageio-tools)"; \
    } while (0)

void tool(const std::string& cmd) {
    const auto [rc, out] = run_command(cmd, Capture::Both);
    ASSERT_EQ(rc, 0) << cmd << "\n" << out;
}

struct LengthStats {
    double min = 1e9, mean = 0, below = 0;  // below: fraction shorter than 0.999
};
LengthStats length_stats(const Image& img) {
    LengthStats s;
    const std::size_t n = std::size_t(img.width) * img.height;
    for (std::size_t i = 0; i < n; ++i) {
        const double l = glm::length(raw_rgb(img, i));
        s.min = std::min(s.min, l);
        s.mean += l;
        s.below += l < 0.999;
    }
    s.mean /= double(n);
    s.below /= double(n);
    return s;
}

// A 2048^2 16-bit demo normal map (the plane's relief), once per process.
const std::string& demo_2048() {
    static Scratch* dir = new Scratch;
    static const std::string p = [] {
        const std::string path = *dir / "plane2048.png";
        write_normal_map(path, plane_relief_normals(2048), PixelType::UInt16);
        return path;
    }();
    return p;
}

}  // namespace

TEST(ConvertVersusOiio, PlainFormatAndDepthChangesArePixelIdentical) {
    REQUIRE_TOOLS();
    const Scratch dir;
    const Image n = plane_relief_normals(128);
    write_normal_map(dir / "n16.png", n, PixelType::UInt16);
    write_normal_map(dir / "n8.png", n, PixelType::UInt8);
    write_normal_map(dir / "nh.exr", n, PixelType::Half);
    write_normal_map(dir / "nf.exr", n, PixelType::Float);
    write_normal_map(dir / "n16.tif", n, PixelType::UInt16);
    struct Case {
        std::string in, out;
        std::optional<PixelType> depth;
        std::string oiio_type;
    };
    const std::vector<Case> cases = {
        {"n16.png", "a.exr", std::nullopt, "half"},  // the throughput case: 16-bit PNG -> half EXR
        {"n16.png", "b.png", PixelType::UInt8, "uint8"},
        {"n8.png", "c.tif", PixelType::UInt16, "uint16"},
        {"n16.png", "d.tif", PixelType::Float, "float"},
        {"nh.exr", "e.png", PixelType::UInt16, "uint16"},
        {"nf.exr", "f.exr", PixelType::Half, "half"},
        {"n8.png", "g.exr", PixelType::Float, "float"},
        {"n16.tif", "h.png", std::nullopt, "uint16"},
        {"nf.exr", "i.tif", PixelType::UInt8, "uint8"},
    };
    // One oiiotool for all of them (each input, then -d and -o), one relief convert process
    // for the first (the command's path) and in-process jobs for the rest.
    std::string oiio = "oiiotool";
    for (const Case& c : cases) oiio += fmt::format(" '{}' -d {} -o '{}'", dir / c.in, c.oiio_type, dir / ("oiio_" + c.out));
    tool(oiio);
    const auto [rc, text] = run_relief(fmt::format("convert '{}' -o '{}'", dir / cases[0].in, dir / ("relief_" + cases[0].out)),
                                       Capture::Both);
    ASSERT_EQ(rc, 0) << text;
    for (std::size_t k = 1; k < cases.size(); ++k) {
        jobs::ConvertJob j = convert_job(dir / cases[k].in, dir / ("relief_" + cases[k].out));
        j.depth = cases[k].depth;
        j.no_dither = true;
        convert(j);
    }
    for (const Case& c : cases) {
        const Image a = read_image(dir / ("relief_" + c.out)), b = read_image(dir / ("oiio_" + c.out));
        ASSERT_EQ(a.pixels.size(), b.pixels.size()) << c.out;
        EXPECT_EQ(a.attribute("file:pixel_type"), b.attribute("file:pixel_type")) << c.out;
        std::size_t differ = 0;
        for (std::size_t i = 0; i < a.pixels.size(); ++i) differ += a.pixels[i] != b.pixels[i];
        EXPECT_EQ(differ, 0u) << c.in << " -> " << c.out;
    }
}

TEST(ConvertVersusOiio, ResizeLengthsBesideOiiotool) {
    REQUIRE_TOOLS();
    const Scratch dir;
    const std::string in = demo_2048();
    std::printf("2048^2 demo normal map (plane relief, 16-bit PNG) -> 512^2, vector lengths after decoding "
                "(|2c - 1|):\n");
    struct Row {
        std::string name, path;
    };
    std::vector<Row> rows;
    for (ResampleFilter f : {ResampleFilter::Box, ResampleFilter::Lanczos}) {
        jobs::ConvertJob j = convert_job(in, dir / fmt::format("relief_{}.exr", to_string(f)));
        j.size = std::pair{512, 512};
        j.filter = f;
        j.depth = PixelType::Float;
        convert(j);
        rows.push_back({fmt::format("relief convert --filter {}", to_string(f)), j.output});
    }
    // One oiiotool: its default filter for shrinking (lanczos3), then box.
    tool(fmt::format("oiiotool '{}' --dup --resize 512x512 -d float -o '{}' --pop --resize:filter=box 512x512 -o '{}'",
                     in, dir / "oiio_default.exr", dir / "oiio_box.exr"));
    rows.push_back({"oiiotool --resize (default: lanczos3)", dir / "oiio_default.exr"});
    rows.push_back({"oiiotool --resize:filter=box", dir / "oiio_box.exr"});
    std::vector<LengthStats> stats;
    for (const Row& r : rows) {
        const LengthStats s = length_stats(read_image(r.path));
        stats.push_back(s);
        std::printf("  %-36s min %.4f mean %.5f shorter than 0.999: %5.2f%%\n", r.name.c_str(), s.min, s.mean,
                    100 * s.below);
    }
    EXPECT_GT(stats[0].min, 1 - 1e-3);
    EXPECT_GT(stats[1].min, 1 - 1e-3);
    for (std::size_t i = 2; i < stats.size(); ++i) EXPECT_LT(stats[i].min, 0.99) << rows[i].name << " renormalizes?";
}

TEST(ConvertVersusOiio, MipLevelsBesideMaketx) {
    REQUIRE_TOOLS();
    const Scratch dir;
    const std::string in = demo_2048();
    const std::string ours = dir / "relief.exr", theirs = dir / "maketx.exr";
    jobs::ConvertJob j = convert_job(in, ours);
    j.mipmap = true;
    j.store_variance = true;
    j.depth = PixelType::Float;
    convert(j);
    tool(fmt::format("maketx '{}' -d float -o '{}'", in, theirs));  // maketx's default: box MIP filter
    const ImageFileInfo a = read_image_file_info(ours), b = read_image_file_info(theirs);
    ASSERT_EQ(a.mip_levels, b.mip_levels);
    // The attributes maketx writes are there too.
    for (const char* k : {"textureformat", "wrapmodes", "fovcot"}) EXPECT_NE(metadata_text(a, k), "") << k;
    EXPECT_EQ(metadata_text(a, "textureformat"), metadata_text(b, "textureformat"));
    std::printf("MIP levels of the 2048^2 demo map, vector lengths after decoding; maketx's box means against "
                "relief's (direction renormalized, length in the --store-variance channel):\n");
    std::printf("  level   size   relief min len   maketx min len  maketx mean len  maketx < 0.999   "
                "max angle relief/maketx   max |L_relief - L_maketx|\n");
    for (int k = 0; k < a.mip_levels; ++k) {
        const Image r = read_image_level(ours, k), m = read_image_level(theirs, k);
        ASSERT_EQ(r.width, m.width);
        const LengthStats rs = length_stats(r), ms = length_stats(m);
        double angle = 0, dlen = 0;
        for (std::size_t i = 0; i < std::size_t(r.width) * r.height; ++i) {
            const DVec3 mv = raw_rgb(m, i);
            angle = std::max(angle, angle_deg(raw_rgb(r, i), mv));
            dlen = std::max(dlen, std::abs(double(r.pixels[4 * i + 3]) - glm::length(mv)));
        }
        std::printf("  %5d  %5d   %14.6f   %14.4f  %15.5f  %13.2f%%   %22.5f   %24.2e\n", k, r.width, rs.min, ms.min,
                    ms.mean, 100 * ms.below, angle, dlen);
        EXPECT_GT(rs.min, 1 - 1e-3) << "level " << k;
        // Both are box means of the same top level: the same directions, and relief's stored
        // length is maketx's shortened vector (16-bit input: within 1e-4).
        EXPECT_LT(angle, 0.01) << "level " << k;
        EXPECT_LT(dlen, 1e-4) << "level " << k;
        if (k >= 2) {
            EXPECT_LT(ms.min, 0.99) << "maketx level " << k;
        }
    }
}
