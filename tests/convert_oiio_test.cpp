// relief convert beside OpenImageIO's own tools (openimageio-tools, installed by
// scripts/install-deps.sh): a plain format or depth change gives oiiotool's pixels exactly.
// (Resizing and MIP-mapping beside oiiotool --resize and maketx, whose vectors shrink, is in
// the ConvertResize suite, which shares its 2048^2 map and relief's outputs with them.)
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
