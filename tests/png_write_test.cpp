// relief's parallel PNG encoder (core/png_write.h) against libpng through OpenImageIO: the
// same pixels and metadata read back, for every channel count, depth, filter and a few
// zlib levels; the same bytes for any thread count; errors name the file.
#include "core/error.h"
#include "core/image_io.h"
#include "core/png_write.h"

#include "tests/support/temp_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

using namespace relief;
namespace fs = std::filesystem;

namespace {

// One scratch directory for the suite, removed at exit.
fs::path test_dir() {
    static const tests::TempDir d("png-write");
    return d.path();
}

// Smooth gradients with noise and edges: something every filter has work on. Height 150:
// two full strips of 64 rows and a partial one.
Image test_image(int channels) {
    Image img(97, 150, channels);
    uint32_t h = 12345;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x)
            for (int c = 0; c < channels; ++c) {
                h = h * 1664525u + 1013904223u;
                const float noise = float(h >> 8) / 16777216.0f;
                const float v = 0.5f + 0.4f * std::sin(0.07f * x + 0.11f * y + c) + 0.05f * noise;
                img.at(x, y, c) = (x > 60 && y < 30) ? 1.0f : v;
            }
    img.attributes["relief:kind"] = "test";
    img.attributes["relief:options"] = "a=1 b=two; c=3";
    return img;
}

std::string bytes_of(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
}

}  // namespace

TEST(PngWrite, ReadsBackLikeLibpngsForEveryLayout) {
    for (int channels = 1; channels <= 4; ++channels)
        for (PixelType type : {PixelType::UInt8, PixelType::UInt16})
            for (int filter : {8, 16, 32, 64, 128, -1})
                for (int level : {0, 1, 6}) {
                    const Image img = test_image(channels);
                    ImageWriteOptions o;
                    o.pixel_type = type;
                    o.color_space = "Linear";
                    o.png_compression = level;
                    o.png_filter = filter;
                    const fs::path mine = test_dir() / "mine.png", theirs = test_dir() / "theirs.png";
                    write_image(mine.string(), img, o);
                    o.png_via_oiio = true;
                    write_image(theirs.string(), img, o);
                    const Image a = read_image(mine.string()), b = read_image(theirs.string());
                    ASSERT_EQ(a.width, b.width);
                    ASSERT_EQ(a.height, b.height);
                    ASSERT_EQ(a.channels, b.channels);
                    EXPECT_EQ(a.pixels, b.pixels) << channels << " " << int(type) << " " << filter << " " << level;
                    EXPECT_EQ(a.attribute("relief:kind"), "test");
                    EXPECT_EQ(a.attribute("relief:options"), "a=1 b=two; c=3");
                    EXPECT_EQ(a.attribute("file:pixel_type"), b.attribute("file:pixel_type"));
                    for (const auto& [k, v] : b.attributes) {
                        if (k.rfind("relief:", 0) == 0) {
                            EXPECT_EQ(a.attribute(k), v) << k;
                        }
                    }
                    if (level == 6 && filter == -1 && channels == 3 && type == PixelType::UInt16)
                        std::printf("97x150 rgb16, level 6, adaptive: relief %ju bytes, libpng %ju bytes\n",
                                    std::uintmax_t(fs::file_size(mine)), std::uintmax_t(fs::file_size(theirs)));
                }
}

TEST(PngWrite, SameBytesForAnyThreadCountAndErrorsNameTheFile) {
    const Image img = test_image(3);
    std::vector<uint16_t> q(img.pixels.size());
    for (std::size_t i = 0; i < q.size(); ++i) q[i] = uint16_t(img.pixels[i] * 65535.0f);
    const std::span<const uint8_t> raw(reinterpret_cast<const uint8_t*>(q.data()), q.size() * 2);
    std::string first;
    for (int threads : {1, 2, 0}) {
        PngEncoding e;
        e.nthreads = threads;
        const fs::path p = test_dir() / ("t" + std::to_string(threads) + ".png");
        write_png(p.string(), img.width, img.height, 3, 16, raw, {{"relief:kind", "x"}}, true, e);
        if (first.empty()) {
            first = bytes_of(p);
        } else {
            EXPECT_EQ(bytes_of(p), first) << threads;
        }
    }
    try {
        write_png((test_dir() / "no-such-dir" / "x.png").string(), img.width, img.height, 3, 16, raw, {}, true, {});
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Output);
        EXPECT_NE(std::string(e.what()).find("no-such-dir"), std::string::npos) << e.what();
    }
    EXPECT_THROW(write_png((test_dir() / "bad.png").string(), 4, 4, 5, 16, raw, {}, true, {}), Error);
    EXPECT_THROW(write_png((test_dir() / "bad.png").string(), 4, 4, 3, 16, raw, {}, true, {}), Error);  // size
}
