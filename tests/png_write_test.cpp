// relief's parallel PNG encoder (core/png_write.h) against libpng through OpenImageIO: the
// same pixels and metadata read back, for every channel count, depth, filter and a few
// zlib levels; the same bytes for any thread count; errors name the file.
#include "core/error.h"
#include "core/image_io.h"
#include "core/png_write.h"
#include "core/quantize.h"

#include "tests/support/temp_dir.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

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

// core/quantize.h against lround on every float of [0.25, 2] (where the first half step
// and its rounding traps are), on a million spread over [-2, 0.25), and on every float
// within 64 steps of each level's half in the 16-bit range. (Every float of (-2, 65540),
// 2.3 billion, was checked once outside the suite: none differ.)
TEST(PngWrite, RoundToLevelIsClampedLround) {
    auto check = [](float v) {
        const long expected = std::clamp(std::lround(v), 0L, 65535L);
        return round_to_level(v, 65535) == expected;
    };
    long wrong = 0, tried = 0;
    for (float v = 0.25f; v <= 2.0f; v = std::nextafter(v, 3.0f), ++tried)
        if (!check(v) && ++wrong <= 5) ADD_FAILURE() << v;
    for (int i = 0; i < 1000000; ++i, ++tried)
        if (const float v = -2.0f + 2.25f * float(i) / 1e6f; !check(v) && ++wrong <= 5) ADD_FAILURE() << v;
    for (int k = 0; k <= 65536; ++k) {
        float v = float(k) + 0.5f;
        for (int i = 0; i < 64; ++i) v = std::nextafter(v, 0.0f);
        for (int i = 0; i < 129; ++i, v = std::nextafter(v, 1e9f), ++tried)
            if (!check(v) && ++wrong <= 5) ADD_FAILURE() << v;
    }
    EXPECT_EQ(wrong, 0) << "of " << tried;
    EXPECT_EQ(round_to_level(std::nextafter(0.5f, 0.0f), 65535), 0);  // int(v + 0.5f) gives 1
    EXPECT_EQ(round_to_level(65535.6f, 65535), 65535);
    EXPECT_EQ(round_to_level(254.5f, 255), 255);
}

// The quantizer's rounding (core/image_io.cpp, without the library's lround) against
// clamp(lround(v * max)) at and beside every kind of step boundary, with NaN, infinities
// and values outside [0, 1]; through relief's encoder and through libpng alike.
TEST(PngWrite, QuantizesAsLroundAtEveryStepBoundary) {
    for (PixelType type : {PixelType::UInt8, PixelType::UInt16}) {
        const float max = type == PixelType::UInt8 ? 255.0f : 65535.0f;
        std::vector<float> values = {0.0f, 1.0f, -0.0f, -1e-9f, -3.0f, 1.0000001f, 7.0f, std::nanf(""),
                                     std::numeric_limits<float>::infinity(),
                                     -std::numeric_limits<float>::infinity(), 0.5f / max, 1.5f / max};
        for (int k = 0; k < int(max); k += (k < 300 ? 1 : 97)) {
            const float half = (float(k) + 0.5f) / max;
            values.push_back(half);
            values.push_back(std::nextafter(half, 0.0f));
            values.push_back(std::nextafter(half, 1.0f));
            values.push_back(float(k) / max);
            values.push_back(std::nextafter(float(k) / max, 0.0f));
        }
        Image img(int(values.size()), 2, 1);
        for (std::size_t i = 0; i < values.size(); ++i) img.at(int(i), 0) = img.at(int(i), 1) = values[i];
        for (bool via_libpng : {false, true}) {
            ImageWriteOptions o;
            o.pixel_type = type;
            o.color_space = "Linear";
            o.dither = false;
            o.png_via_oiio = via_libpng;
            const fs::path p = test_dir() / "rounding.png";
            write_image(p.string(), img, o);
            const Image back = read_image(p.string());
            ASSERT_EQ(back.width, img.width);
            int wrong = 0;
            for (std::size_t i = 0; i < values.size(); ++i) {
                float v = values[i];
                if (!std::isfinite(v)) v = 0.0f;
                const long expected = std::clamp(std::lround(std::clamp(v, 0.0f, 1.0f) * max), 0L, long(max));
                const long got = std::lround(back.at(int(i), 1) * max);
                if (got != expected && ++wrong <= 5)
                    ADD_FAILURE() << values[i] << ": " << got << " != " << expected << (via_libpng ? " libpng" : " relief");
            }
            EXPECT_EQ(wrong, 0);
        }
    }
}

// Strips whose sample shows no gain from deflate's match search are coded by run lengths
// (core/png_write.cpp, run_length_pays): on a map whose low bytes are noise the file is at
// least 1 % smaller than libpng's at the same level and filter, which always searches (2.6 %
// measured; 0.13 % with the search forced), and on a smooth map no strip loses (within
// 0.5 % of libpng's); both read back exactly.
TEST(PngWrite, NoisyStripsUseRunLengthsSmoothOnesTheSearch) {
    auto hash = [](uint32_t h) {
        h ^= h >> 16; h *= 0x7feb352du; h ^= h >> 15; h *= 0x846ca68bu; h ^= h >> 16;
        return h;
    };
    Image noisy(512, 256, 3), smooth(512, 256, 3);
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 512; ++x)
            for (int c = 0; c < 3; ++c) {
                const float base = 0.5f + 0.3f * std::sin(0.01f * x + 0.02f * y + c);
                // 16-bit noise of +-128 steps: the high byte follows the smooth base, the low one is noise.
                noisy.at(x, y, c) = base + (float(hash(uint32_t(x * 7919 + y * 104729 + c)) % 256) - 128.0f) / 65535.0f;
                smooth.at(x, y, c) = base;
            }
    for (const auto& [name, img, slack] : {std::tuple{"noisy", &noisy, 0.99}, std::tuple{"smooth", &smooth, 1.005}}) {
        ImageWriteOptions o;
        o.pixel_type = PixelType::UInt16;
        o.color_space = "Linear";
        o.png_compression = 1;
        o.png_filter = 32;
        const fs::path mine = test_dir() / "rle-mine.png", theirs = test_dir() / "rle-theirs.png";
        write_image(mine.string(), *img, o);
        o.png_via_oiio = true;
        write_image(theirs.string(), *img, o);
        const auto a = fs::file_size(mine), b = fs::file_size(theirs);
        std::printf("%s 512x256 rgb16 level 1 up: relief %ju bytes, libpng %ju bytes (%.4f)\n", name,
                    std::uintmax_t(a), std::uintmax_t(b), double(a) / double(b));
        EXPECT_LE(double(a), double(b) * slack) << name;
        EXPECT_EQ(read_image(mine.string()).pixels, read_image(theirs.string()).pixels) << name;
    }
}
