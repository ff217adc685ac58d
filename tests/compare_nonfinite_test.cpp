// relief compare and non-finite values: counted, reported, and deciding the verdict (a value
// non-finite in only one image fails; the same non-finite value in both is equal); JSON has
// numbers or null, never strings; usage errors exit 64, which no verdict uses; two normal
// maps are compared by angle by default.
#include "bake/map_metadata.h"
#include "core/image_io.h"
#include "shade/compare.h"
#include "tests/support/fork_relief.h"
#include "tests/support/scratch_dir.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <limits>

using namespace relief;
using relief::tests::fork_relief;
using relief::tests::ScratchDir;

namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

std::string read_bytes(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
}

Image ramp(int w, int h) {
    Image img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) img.at(x, y, c) = 0.1f + 0.01f * float(x + y + c);
    return img;
}
}  // namespace

TEST(CompareNonFinite, CountedAndLeftOutOfTheFigures) {
    Image a = ramp(8, 8), b = ramp(8, 8);
    a.at(1, 1, 0) = kNaN;  // only in A
    a.at(2, 2, 1) = kInf;  // in both, the same
    b.at(2, 2, 1) = kInf;
    a.at(3, 3, 2) = kNaN;  // both NaN
    b.at(3, 3, 2) = kNaN;
    b.at(4, 4, 0) = -kInf;  // +inf vs -inf
    a.at(4, 4, 0) = kInf;
    const CompareResult r = compare_images(a, b);
    EXPECT_EQ(r.nonfinite_a, 4);
    EXPECT_EQ(r.nonfinite_b, 3);
    EXPECT_EQ(r.nonfinite_matched, 2);
    EXPECT_EQ(r.nonfinite_mismatched, 2);
    EXPECT_EQ(r.nonfinite_x, 1);
    EXPECT_EQ(r.nonfinite_y, 1);
    EXPECT_EQ(r.values, 8 * 8 * 3 - 4);
    // Before, the NaN made max abs NaN and the Inf made NMSE -nan.
    EXPECT_TRUE(std::isfinite(r.nmse));
    EXPECT_EQ(r.max_abs, 0.0);
    EXPECT_TRUE(std::isinf(r.psnr_db));
}

TEST(CompareNonFinite, VerdictsJsonAndExitCodes) {
    ScratchDir dir("relief-compare");
    const std::string ref = dir.file("ref.exr"), nan = dir.file("holes.exr"), inf = dir.file("spikes.exr");
    // Written in a child: OpenEXR starts a thread pool, which a process that forks must not own.
    ASSERT_TRUE(relief::tests::in_child([&] {
        ImageWriteOptions f;
        f.pixel_type = PixelType::Float;
        Image base = ramp(16, 16);
        write_image(ref, base, f);
        Image with_nan = base;
        with_nan.at(5, 6, 1) = kNaN;
        write_image(nan, with_nan, f);
        Image with_inf = base;
        with_inf.at(7, 7, 0) = kInf;
        write_image(inf, with_inf, f);
    }));
    const std::string ref_bytes = read_bytes(ref);

    // NaN texels in A only: FAILURE (before: PASS with "max abs nan").
    auto r = fork_relief({"compare", nan, ref});
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    EXPECT_NE(r.out.find("non-finite 1 values in A, 0 in B"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;  // no "nan" figure anywhere
    // The same Inf in both: equal, PASS, no "-nan" (before: FAILURE with "nmse = -nan").
    r = fork_relief({"compare", inf, inf});
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
    // JSON: numbers, "inf" where a figure is infinite (docs/json.md): identical images' PSNR.
    r = fork_relief({"compare", inf, inf, "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["psnr_db"], "inf");
    EXPECT_EQ(j["nonfinite"]["matched"], 1);
    EXPECT_EQ(j["nonfinite"]["mismatched"], 0);
    for (const auto& [k, v] : j.items()) EXPECT_FALSE(v.is_null() || v == "nan" || v == "-nan") << k;
    r = fork_relief({"compare", nan, ref, "--json"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(nlohmann::json::parse(r.out)["result"], "FAILURE");
    // --warn nan --fail nan no longer passes any pair: usage error, exit 64 (no verdict's code).
    r = fork_relief({"compare", nan, ref, "--warn", "nan", "--fail", "nan"});
    EXPECT_EQ(r.exit_code, 64) << r.err;
    r = fork_relief({"compare", ref, ref, "--metric", "foo"});
    EXPECT_EQ(r.exit_code, 64) << r.err;  // before: 2, the same as FAIL
    EXPECT_NE(r.err.find("--metric 'foo'"), std::string::npos) << r.err;
    r = fork_relief({"compare", ref, ref, "--no-such-option"});
    EXPECT_EQ(r.exit_code, 64) << r.err;
    r = fork_relief({"compare", ref, ref, "--metric", "angle-max"});
    EXPECT_EQ(r.exit_code, 64) << r.err;
    // File errors stay 4; --diff over an input is refused and the input kept.
    r = fork_relief({"compare", dir.file("missing.png"), ref});
    EXPECT_EQ(r.exit_code, 4) << r.err;
    EXPECT_NE(r.err.find("missing.png"), std::string::npos) << r.err;
    r = fork_relief({"compare", nan, ref, "--diff", ref});
    EXPECT_EQ(r.exit_code, 64) << r.err;
    EXPECT_NE(r.err.find("--diff " + ref + ": is the input"), std::string::npos) << r.err;
    EXPECT_EQ(read_bytes(ref), ref_bytes);
}

TEST(CompareNonFinite, NormalMapsDefaultToTheAngularMetric) {
    ScratchDir dir("relief-compare");
    Image n(8, 8, 3);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            n.at(x, y, 0) = 0.5f;
            n.at(x, y, 1) = 0.5f;
            n.at(x, y, 2) = 1.0f;
        }
    NormalMapInfo info;
    set_normal_map_info(n, info);
    Image tilted = n;
    tilted.at(3, 3, 0) = 0.52f;  // ~2.3 degrees at one texel: mean ~0.036 degrees
    write_image(dir.file("a.png"), n);
    write_image(dir.file("b.png"), tilted);
    auto r = fork_relief({"compare", dir.file("b.png"), dir.file("a.png")});
    EXPECT_EQ(r.exit_code, 0) << r.out;
    EXPECT_NE(r.out.find("angle-mean = "), std::string::npos) << r.out;
    r = fork_relief({"compare", dir.file("b.png"), dir.file("a.png"), "--metric", "angle-max"});
    EXPECT_EQ(r.exit_code, 2) << r.out;  // 2.3 degrees > the 1 degree default
    r = fork_relief({"compare", dir.file("b.png"), dir.file("a.png"), "--metric", "nmse"});
    EXPECT_NE(r.out.find("nmse = "), std::string::npos) << r.out;
}
