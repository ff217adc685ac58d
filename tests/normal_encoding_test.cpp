// Normal encodings: exact definitions, round trips, degenerate input, and the measured
// angular error after storage (the figures in docs/maps.md come from ErrorTable below).
#include "bake/normal_encoding.h"

#include "core/error.h"
#include "bake/height_to_normal.h"
#include "core/image_io.h"
#include "mesh/assets.h"

#include "tests/support/temp_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

using namespace relief;

namespace {

constexpr NormalEncoding kEncodings[] = {NormalEncoding::Rgb, NormalEncoding::Polar, NormalEncoding::Octahedral};
constexpr int64_t kSamples = 1 << 20;

const std::vector<Vec3>& hemisphere_normals() {
    static const std::vector<Vec3> v = random_unit_normals(kSamples, true, 1);
    return v;
}
const std::vector<Vec3>& sphere_normals() {
    static const std::vector<Vec3> v = random_unit_normals(kSamples, false, 2);
    return v;
}

EncodingError measure(NormalEncoding e, bool tangent, std::vector<ChannelStorage> st) {
    return measure_encoding_error(e, tangent, st, tangent ? hemisphere_normals() : sphere_normals());
}

Vec3 round_trip(NormalEncoding e, bool tangent, const Vec3& n) {
    float c[3];
    encode_normal(e, tangent, n, c);
    return decode_normal(e, tangent, c);
}

}  // namespace

TEST(NormalEncoding, ChannelsAndNames) {
    EXPECT_EQ(encoding_channels(NormalEncoding::Rgb), 3);
    EXPECT_EQ(encoding_channels(NormalEncoding::Polar), 2);
    EXPECT_EQ(encoding_channels(NormalEncoding::Octahedral), 2);
    for (NormalEncoding e : kEncodings) EXPECT_EQ(parse_normal_encoding(to_string(e)), e);
    EXPECT_FALSE(encoding_is_hemispherical(NormalEncoding::Rgb, true));
    EXPECT_TRUE(encoding_is_hemispherical(NormalEncoding::Polar, true));
    EXPECT_TRUE(encoding_is_hemispherical(NormalEncoding::Octahedral, true));
    EXPECT_FALSE(encoding_is_hemispherical(NormalEncoding::Octahedral, false));
}

// The definitions in docs/maps.md, checked value by value.
TEST(NormalEncoding, ExactDefinitions) {
    float c[3];
    const Vec3 n = glm::normalize(Vec3(0.3f, -0.4f, 0.8f));
    encode_normal(NormalEncoding::Rgb, true, n, c);
    for (int i = 0; i < 3; ++i) EXPECT_FLOAT_EQ(c[i], 0.5f * n[i] + 0.5f);

    // Polar: channel 0 = elevation (asin z), channel 1 = azimuth from +x towards +y.
    const double alpha = std::asin(static_cast<double>(n.z)), beta = std::atan2(n.y, n.x) + 2 * kPi;
    encode_normal(NormalEncoding::Polar, true, n, c);
    EXPECT_NEAR(c[0], alpha / (kPi / 2), 1e-6);
    EXPECT_NEAR(c[1], beta / (2 * kPi), 1e-6);
    encode_normal(NormalEncoding::Polar, false, n, c);
    EXPECT_NEAR(c[0], 0.5 + alpha / kPi, 1e-6);
    EXPECT_NEAR(c[1], beta / (2 * kPi), 1e-6);
    // Pole: elevation 1 (tangent) / 1 (sphere), azimuth 0; south pole 0.
    encode_normal(NormalEncoding::Polar, true, Vec3(0, 0, 1), c);
    EXPECT_EQ(c[0], 1.0f);
    EXPECT_EQ(c[1], 0.0f);
    encode_normal(NormalEncoding::Polar, false, Vec3(0, 0, -1), c);
    EXPECT_EQ(c[0], 0.0f);
    // Azimuth seam: 0 and 1 decode to the same direction.
    const float a0[2] = {0.5f, 0.0f}, a1[2] = {0.5f, 1.0f};
    EXPECT_LT(angle_deg(decode_normal(NormalEncoding::Polar, true, a0), decode_normal(NormalEncoding::Polar, true, a1)), 1e-5);

    // Hemi-octahedral: p = (x, y) / (|x| + |y| + z), c = 0.5 + 0.5 (px + py, px - py).
    const double s = std::abs(n.x) + std::abs(n.y) + n.z, px = n.x / s, py = n.y / s;
    encode_normal(NormalEncoding::Octahedral, true, n, c);
    EXPECT_NEAR(c[0], 0.5 + 0.5 * (px + py), 1e-6);
    EXPECT_NEAR(c[1], 0.5 + 0.5 * (px - py), 1e-6);
    // Full octahedral, upper half: c = 0.5 + 0.5 p; lower half folded.
    encode_normal(NormalEncoding::Octahedral, false, n, c);
    EXPECT_NEAR(c[0], 0.5 + 0.5 * px, 1e-6);
    EXPECT_NEAR(c[1], 0.5 + 0.5 * py, 1e-6);
    const Vec3 m(n.x, n.y, -n.z);
    encode_normal(NormalEncoding::Octahedral, false, m, c);
    EXPECT_NEAR(c[0], 0.5 + 0.5 * (1 - std::abs(py)) * (px >= 0 ? 1 : -1), 1e-6);
    EXPECT_NEAR(c[1], 0.5 + 0.5 * (1 - std::abs(px)) * (py >= 0 ? 1 : -1), 1e-6);
    // Corners of the square: the four horizon diagonals (hemi) / the south pole (full).
    const float corner[2] = {1.0f, 1.0f};
    EXPECT_LT(angle_deg(decode_normal(NormalEncoding::Octahedral, true, corner), Vec3(1, 0, 0)), 1e-5);
    EXPECT_LT(angle_deg(decode_normal(NormalEncoding::Octahedral, false, corner), Vec3(0, 0, -1)), 1e-5);
}

// Unquantized float round trips are exact to float precision, on the whole domain.
TEST(NormalEncoding, FloatRoundTrip) {
    for (NormalEncoding e : kEncodings)
        for (bool tangent : {true, false}) {
            const auto& normals = tangent ? hemisphere_normals() : sphere_normals();
            double worst = 0;
            for (std::size_t i = 0; i < normals.size(); i += 16)
                worst = std::max(worst, angle_deg(normals[i], round_trip(e, tangent, normals[i])));
            // float32 channels: measured 1.0e-4 deg (polar near the pole), 2e-5 otherwise.
            EXPECT_LT(worst, 2e-4) << to_string(e) << (tangent ? " tangent" : " object");
        }
    // Axes and octahedral folds, exactly.
    const Vec3 axes[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (NormalEncoding e : kEncodings)
        for (const Vec3& a : axes) {
            const bool tangent = a.z >= 0;
            EXPECT_LT(angle_deg(a, round_trip(e, tangent, a)), 1e-4) << to_string(e);
            EXPECT_LT(angle_deg(a, round_trip(e, false, a)), 1e-4) << to_string(e);
        }
}

TEST(NormalEncoding, DegenerateInputNeverNaN) {
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    const Vec3 bad[] = {Vec3(0), Vec3(nan, 0, 1), Vec3(inf, 0, 0), Vec3(0, 0, -inf), Vec3(1e-30f, 0, 0),
                        Vec3(3e38f, 3e38f, 3e38f), Vec3(0, 0, -1), Vec3(0.6f, 0.8f, -1e-9f)};
    for (NormalEncoding e : kEncodings)
        for (bool tangent : {true, false})
            for (const Vec3& v : bad) {
                float c[3] = {-1, -1, -1};
                encode_normal(e, tangent, v, c);
                for (int i = 0; i < encoding_channels(e); ++i) {
                    EXPECT_TRUE(c[i] >= 0.0f && c[i] <= 1.0f) << to_string(e) << " channel " << i;
                }
                const Vec3 d = decode_normal(e, tangent, c);
                EXPECT_TRUE(is_finite(d));
                EXPECT_NEAR(glm::length(d), 1.0f, 1e-6f);
            }
    // Zero, NaN and non-finite are encoded as +z; tangent-space z < 0 clamps to the horizon.
    for (NormalEncoding e : kEncodings) {
        EXPECT_LT(angle_deg(round_trip(e, true, Vec3(0)), Vec3(0, 0, 1)), 1e-4);
        EXPECT_LT(angle_deg(round_trip(e, false, Vec3(nan, 1, 1)), Vec3(0, 0, 1)), 1e-4);
    }
    EXPECT_LT(angle_deg(round_trip(NormalEncoding::Octahedral, true, Vec3(0.6f, 0.8f, -0.5f)), Vec3(0.6f, 0.8f, 0)), 1e-4);
    EXPECT_LT(angle_deg(round_trip(NormalEncoding::Polar, true, Vec3(0.6f, 0.8f, -0.5f)), Vec3(0.6f, 0.8f, 0)), 1e-4);
    EXPECT_LT(angle_deg(round_trip(NormalEncoding::Polar, true, Vec3(0, 0, -1)), Vec3(0, 0, 1)), 1e-4);
    // rgb keeps a tangent-space z < 0.
    EXPECT_LT(angle_deg(round_trip(NormalEncoding::Rgb, true, Vec3(0.6f, 0.8f, -0.5f)), Vec3(0.6f, 0.8f, -0.5f)), 1e-4);

    // Decode of garbage channel values.
    const float garbage[][3] = {{nan, 0.5f, 0.5f}, {0.5f, inf, 0.5f}, {-inf, -inf, -inf}, {0.5f, 0.5f, 0.5f},
                                {2.0f, -3.0f, 7.0f}, {0.5f, 0.5f, nan}};
    for (NormalEncoding e : kEncodings)
        for (bool tangent : {true, false})
            for (const auto& g : garbage) {
                const Vec3 d = decode_normal(e, tangent, g);
                EXPECT_TRUE(is_finite(d)) << to_string(e);
                EXPECT_NEAR(glm::length(d), 1.0f, 1e-6f) << to_string(e);
            }
}

// round_to_half against a real EXR half file, and against hand-checked values.
TEST(NormalEncoding, HalfRoundingMatchesExr) {
    EXPECT_EQ(round_to_half(1.0f), 1.0f);
    EXPECT_EQ(round_to_half(1.0f + 1.0f / 4096), 1.0f);                 // below half an ulp (2^-11)
    EXPECT_EQ(round_to_half(1.0f + 3.0f / 4096), 1.0f + 2.0f / 2048);   // above: rounds up
    EXPECT_EQ(round_to_half(1.0f + 1.0f / 2048 + 1.0f / 4096), 1.0f + 2.0f / 2048);  // tie -> even
    EXPECT_EQ(round_to_half(std::ldexp(1.0f, -25) * 1.5f), std::ldexp(1.0f, -24));   // subnormal
    EXPECT_EQ(round_to_half(70000.0f), std::numeric_limits<float>::infinity());
    EXPECT_EQ(round_to_half(65504.0f), 65504.0f);

    const int w = 256, h = 64;
    Image img(w, h, 1);
    const std::vector<Vec3> r = random_unit_normals(w * h, false, 7);
    for (int i = 0; i < w * h; ++i) {
        const float v = 0.5f + 0.5f * r[static_cast<std::size_t>(i)].x;  // [0,1], like channel values
        img.pixels[static_cast<std::size_t>(i)] = i < w ? std::ldexp(v, -20) : v;  // first row: subnormals
    }
    const relief::tests::TempDir dir("half-rounding");
    const std::string path = dir / "half.exr";
    ImageWriteOptions opt;
    opt.pixel_type = PixelType::Half;
    write_image(path, img, opt);
    const Image back = read_image(path);
    int mismatches = 0;
    for (int i = 0; i < w * h; ++i)
        mismatches += back.pixels[static_cast<std::size_t>(i)] != round_to_half(img.pixels[static_cast<std::size_t>(i)]);
    EXPECT_EQ(mismatches, 0);
}

// The 8/16-bit model is what write_image + read_image do.
TEST(NormalEncoding, UnormQuantizationMatchesPng) {
    const int w = 256, h = 16;
    Image img(w, h, 2);
    const std::vector<Vec3> r = random_unit_normals(w * h, true, 9);
    for (int i = 0; i < w * h; ++i) encode_normal(NormalEncoding::Octahedral, true, r[static_cast<std::size_t>(i)], &img.pixels[2 * static_cast<std::size_t>(i)]);
    const relief::tests::TempDir dir("unorm");
    for (int bits : {8, 16}) {
        const std::string path = dir / ("unorm" + std::to_string(bits) + ".tif");
        ImageWriteOptions opt;
        opt.pixel_type = bits == 8 ? PixelType::UInt8 : PixelType::UInt16;
        write_image(path, img, opt);
        const Image back = read_image(path);
        double worst = 0;
        for (std::size_t i = 0; i < img.pixels.size(); ++i)
            worst = std::max(worst, std::abs(double(back.pixels[i]) - quantize_channel(img.pixels[i], ChannelStorage::unorm(bits))));
        EXPECT_LT(worst, 1e-7) << bits;
    }
}

TEST(NormalEncoding, BadStudyArguments) {
    const std::vector<Vec3> n = {Vec3(0, 0, 1)};
    const std::vector<ChannelStorage> two = {ChannelStorage::unorm(8), ChannelStorage::unorm(8)};
    EXPECT_THROW(measure_encoding_error(NormalEncoding::Rgb, true, two, n), Error);
    const std::vector<ChannelStorage> deep = {ChannelStorage::unorm(30)};
    EXPECT_THROW(measure_encoding_error(NormalEncoding::Polar, true, deep, n), Error);
}

TEST(NormalEncoding, StudyIsThreadIndependent) {
    const std::vector<ChannelStorage> st = {ChannelStorage::unorm(8)};
    const auto& n = hemisphere_normals();
    const EncodingError a = measure_encoding_error(NormalEncoding::Polar, true, st, n, 1);
    const EncodingError b = measure_encoding_error(NormalEncoding::Polar, true, st, n, 2);
    EXPECT_EQ(a.mean_deg, b.mean_deg);
    EXPECT_EQ(a.max_deg, b.max_deg);
    EXPECT_EQ(a.rms_deg, b.rms_deg);
}

namespace {

// Tangent-space normals of a real relief: the plane asset's height field at 512^2, central
// differences (mostly flat, as tangent-space maps are).
std::vector<Vec3> relief_field_normals() {
    const ReliefHeightField field;
    const int n = 512;
    Image h(n, n, 1);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x)
            h.at(x, y) = static_cast<float>(field.height(2.0 * (x + 0.5) / n - 1.0, 1.0 - 2.0 * (y + 0.5) / n) /
                                            field.max_height());
    HeightToNormalOptions o;
    o.scale_texels = field.max_height() * n / 2;
    o.filter = HeightFilter::CentralDifference;
    const Image nm = height_to_normals(h, o);
    std::vector<Vec3> v;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) v.push_back(Vec3(nm.at(x, y, 0), nm.at(x, y, 1), nm.at(x, y, 2)));
    return v;
}

}  // namespace

// The measured errors (2^20 normals) against figures from outside this code: the session
// computation [M4] of anchors-methods.md (4 M random directions, round-to-nearest, given to 3
// digits) for the 8-bit two-channel encodings and rgb 8 x 3; rgb over the sphere has the
// hemisphere's statistics (the 8-bit grid is symmetric under z -> -z); 16 bits scale the 8-bit
// figures by the step ratio 255 / 65535 (quantization errors this small are linear in the
// step). Means within 1 % (M4's rounding: +-0.3 %); maxima from 0.98 to 1.005 x M4's (a random
// sample's maximum grows with the sample count: 2^20 here, 4 M there). Half: no external
// figure; a regression pin (the docs/maps.md table, +-3 %) whose storage model
// HalfRoundingMatchesExr checks against real EXR files.
TEST(NormalEncoding, MeasuredErrorBounds) {
    using S = ChannelStorage;
    struct M4 { NormalEncoding e; bool tangent; double mean, max; };
    const M4 m4[] = {
        {NormalEncoding::Rgb, true, 0.170, 0.387},        {NormalEncoding::Polar, true, 0.304, 0.727},
        {NormalEncoding::Octahedral, true, 0.239, 0.548}, {NormalEncoding::Rgb, false, 0.170, 0.387},
        {NormalEncoding::Polar, false, 0.355, 0.788},     {NormalEncoding::Octahedral, false, 0.336, 0.951},
    };
    const double step16 = 255.0 / 65535.0;
    for (const M4& r : m4) {
        const std::string what = std::string(to_string(r.e)) + (r.tangent ? " tangent" : " object");
        const EncodingError e8 = measure(r.e, r.tangent, {S::unorm(8)});
        EXPECT_NEAR(e8.mean_deg, r.mean, 0.01 * r.mean) << what << " 8-bit";
        EXPECT_GE(e8.max_deg, 0.98 * r.max) << what << " 8-bit";
        EXPECT_LE(e8.max_deg, 1.005 * r.max) << what << " 8-bit";
        const EncodingError e16 = measure(r.e, r.tangent, {S::unorm(16)});
        EXPECT_NEAR(e16.mean_deg, r.mean * step16, 0.02 * r.mean * step16) << what << " 16-bit";
        EXPECT_GE(e16.max_deg, 0.96 * r.max * step16) << what << " 16-bit";
        EXPECT_LE(e16.max_deg, 1.02 * r.max * step16) << what << " 16-bit";
    }
    struct Pin { NormalEncoding e; bool tangent; double mean, max; };
    const Pin half[] = {
        {NormalEncoding::Rgb, true, 0.0177, 0.0478},       {NormalEncoding::Polar, true, 0.0253, 0.0879},
        {NormalEncoding::Octahedral, true, 0.0203, 0.0681}, {NormalEncoding::Rgb, false, 0.0157, 0.0474},
        {NormalEncoding::Polar, false, 0.0311, 0.0977},    {NormalEncoding::Octahedral, false, 0.0296, 0.1178},
    };
    for (const Pin& r : half) {
        const EncodingError m = measure(r.e, r.tangent, {S::half()});
        const std::string what = std::string(to_string(r.e)) + (r.tangent ? " tangent" : " object") + " half";
        EXPECT_NEAR(m.mean_deg, r.mean, 0.03 * r.mean) << what;
        EXPECT_NEAR(m.max_deg, r.max, 0.03 * r.max) << what;
    }
}

// The equal-total-bits findings of docs/maps.md, as orderings of max error.
TEST(NormalEncoding, EqualBitsFindings) {
    using S = ChannelStorage;
    auto mx = [](NormalEncoding e, bool t, std::vector<S> st) { return measure(e, t, st).max_deg; };
    // Tangent space, 16 bits: hemi-octahedral 8+8 < polar 8+8 < rgb 5+6+5.
    const double oct16 = mx(NormalEncoding::Octahedral, true, {S::unorm(8)});
    const double pol16 = mx(NormalEncoding::Polar, true, {S::unorm(8)});
    const double rgb16 = mx(NormalEncoding::Rgb, true, {S::unorm(5), S::unorm(6), S::unorm(5)});
    EXPECT_LT(oct16, pol16);
    EXPECT_LT(pol16, rgb16 / 3);
    // 24 bits: two 12-bit channels beat rgb 8+8+8 by ~8x.
    const double pol24 = mx(NormalEncoding::Polar, true, {S::unorm(12)});
    const double rgb24 = mx(NormalEncoding::Rgb, true, {S::unorm(8)});
    EXPECT_LT(pol24 * 8, rgb24);
    // Object space, 8+8: polar has the smaller maximum, octahedral the smaller mean.
    const EncodingError po = measure(NormalEncoding::Polar, false, {S::unorm(8)});
    const EncodingError oo = measure(NormalEncoding::Octahedral, false, {S::unorm(8)});
    EXPECT_LT(po.max_deg, oo.max_deg);
    EXPECT_LT(oo.mean_deg, po.mean_deg);
}

// The flat normal (0, 0, 1), the commonest tangent-space texel: exact in polar (the pole is
// channel value 1); rgb and hemi-octahedral store 0.5 as 128/255.
TEST(NormalEncoding, FlatNormal) {
    auto err = [](NormalEncoding e, ChannelStorage s) {
        const std::vector<Vec3> flat = {Vec3(0, 0, 1)};
        const std::vector<ChannelStorage> st = {s};
        return measure_encoding_error(e, true, st, flat).max_deg;
    };
    EXPECT_NEAR(err(NormalEncoding::Rgb, ChannelStorage::unorm(8)), std::atan(std::sqrt(2.0) / 255) * kDegPerRad, 1e-4);
    EXPECT_NEAR(err(NormalEncoding::Octahedral, ChannelStorage::unorm(8)), std::atan(1.0 / 254) * kDegPerRad, 1e-4);
    EXPECT_LT(err(NormalEncoding::Polar, ChannelStorage::unorm(8)), 1e-12);  // cos(pi/2) in double
    EXPECT_LT(err(NormalEncoding::Polar, ChannelStorage::half()), 1e-12);
    EXPECT_EQ(err(NormalEncoding::Octahedral, ChannelStorage::half()), 0.0);  // 0.5 is a half value
}

// Filtering in channel space (what bilinear magnification halfway between texels and a
// 2x2 mip step do) against filtering the vectors: the relief field's normals, each 2x2 block
// averaged both ways. Polar breaks at the azimuth seam (averaging beta ~ 0 and ~ 2 pi) and
// at the pole; rgb and hemi-octahedral stay close.
struct FilterError { double mean = 0, max = 0; };
FilterError channel_filter_error(NormalEncoding e) {
    static const std::vector<Vec3> normals = relief_field_normals();
    const int n = 512;
    FilterError r;
    int blocks = 0;
    for (int by = 0; by < n; by += 2)
        for (int bx = 0; bx < n; bx += 2) {
            float avg[3] = {0, 0, 0};
            DVec3 sum(0);
            for (int k = 0; k < 4; ++k) {
                const Vec3& v = normals[static_cast<std::size_t>((by + k / 2) * n + bx + k % 2)];
                float c[3];
                encode_normal(e, true, v, c);
                for (int i = 0; i < 3; ++i) avg[i] += 0.25f * c[i];
                sum += DVec3(v);
            }
            const double err = angle_deg(DVec3(decode_normal(e, true, avg)), glm::normalize(sum));
            r.mean += err;
            r.max = std::max(r.max, err);
            ++blocks;
        }
    r.mean /= blocks;
    return r;
}

TEST(NormalEncoding, FilteringInChannelSpace) {
    const FilterError rgb = channel_filter_error(NormalEncoding::Rgb);
    const FilterError polar = channel_filter_error(NormalEncoding::Polar);
    const FilterError oct = channel_filter_error(NormalEncoding::Octahedral);
    std::printf("2x2 channel-space filtering vs vector filtering, mean / max deg: rgb %.5f %.5f  polar %.4f %.3f  "
                "octahedral %.5f %.5f\n", rgb.mean, rgb.max, polar.mean, polar.max, oct.mean, oct.max);
    // Measured: rgb 0 / 1e-5 (exact up to float: averaging then normalizing is the vector
    // filter); polar 0.0996 / 64.8; hemi-octahedral 0.0274 / 3.69.
    EXPECT_LT(rgb.max, 1e-4);
    EXPECT_LT(polar.mean, 0.115);
    EXPECT_GT(polar.max, 45.0);
    EXPECT_LT(oct.mean, 0.032);
    EXPECT_LT(oct.max, 4.3);
}

// Prints every table of docs/maps.md. Run by hand:
//   RELIEF_ENCODING_SAMPLES=4194304 relief_tests --gtest_also_run_disabled_tests
//       --gtest_filter=NormalEncoding.DISABLED_ErrorTable
// (2^20 normals by default: the figures MeasuredErrorBounds asserts).
TEST(NormalEncoding, DISABLED_ErrorTable) {
    using S = ChannelStorage;
    int64_t samples = kSamples;
    if (const char* env = std::getenv("RELIEF_ENCODING_SAMPLES")) samples = std::atoll(env);
    const std::vector<Vec3> hemi = random_unit_normals(samples, true, 1), sphere = random_unit_normals(samples, false, 2);
    const std::vector<Vec3> relief = relief_field_normals();
    struct Row { const char* label; NormalEncoding e; std::vector<S> st; };
    auto print = [&](const char* title, const std::vector<Vec3>& normals, bool tangent, const std::vector<Row>& rows) {
        std::printf("\n%s, %s, %zu normals: mean / max degrees\n", title,
                    tangent ? "tangent space" : "object space", normals.size());
        for (const Row& r : rows) {
            const EncodingError m = measure_encoding_error(r.e, tangent, r.st, normals);
            std::printf("| %-24s | %.5f | %.5f |\n", r.label, m.mean_deg, m.max_deg);
        }
    };
    const std::vector<Row> per_channel = {
        {"rgb 3x8", NormalEncoding::Rgb, {S::unorm(8)}},
        {"polar 2x8", NormalEncoding::Polar, {S::unorm(8)}},
        {"octahedral 2x8", NormalEncoding::Octahedral, {S::unorm(8)}},
        {"rgb 3x16", NormalEncoding::Rgb, {S::unorm(16)}},
        {"polar 2x16", NormalEncoding::Polar, {S::unorm(16)}},
        {"octahedral 2x16", NormalEncoding::Octahedral, {S::unorm(16)}},
        {"rgb 3xhalf", NormalEncoding::Rgb, {S::half()}},
        {"polar 2xhalf", NormalEncoding::Polar, {S::half()}},
        {"octahedral 2xhalf", NormalEncoding::Octahedral, {S::half()}},
        {"rgb 3xfloat", NormalEncoding::Rgb, {S::float32()}},
        {"polar 2xfloat", NormalEncoding::Polar, {S::float32()}},
        {"octahedral 2xfloat", NormalEncoding::Octahedral, {S::float32()}}};
    const std::vector<Row> equal_bits = {
        {"16: rgb 5+6+5", NormalEncoding::Rgb, {S::unorm(5), S::unorm(6), S::unorm(5)}},
        {"16: polar 8+8", NormalEncoding::Polar, {S::unorm(8)}},
        {"16: octahedral 8+8", NormalEncoding::Octahedral, {S::unorm(8)}},
        {"20: polar 10+10", NormalEncoding::Polar, {S::unorm(10)}},
        {"20: octahedral 10+10", NormalEncoding::Octahedral, {S::unorm(10)}},
        {"24: rgb 8+8+8", NormalEncoding::Rgb, {S::unorm(8)}},
        {"24: polar 12+12", NormalEncoding::Polar, {S::unorm(12)}},
        {"24: octahedral 12+12", NormalEncoding::Octahedral, {S::unorm(12)}},
        {"32: rgb 11+11+10", NormalEncoding::Rgb, {S::unorm(11), S::unorm(11), S::unorm(10)}},
        {"32: polar 16+16", NormalEncoding::Polar, {S::unorm(16)}},
        {"32: octahedral 16+16", NormalEncoding::Octahedral, {S::unorm(16)}},
        {"48: rgb 16+16+16", NormalEncoding::Rgb, {S::unorm(16)}},
        {"48: polar 24+24", NormalEncoding::Polar, {S::unorm(24)}},
        {"48: octahedral 24+24", NormalEncoding::Octahedral, {S::unorm(24)}}};
    print("Per-channel depth", hemi, true, per_channel);
    print("Equal total bits", hemi, true, equal_bits);
    print("Per-channel depth", sphere, false, per_channel);
    print("Equal total bits", sphere, false, equal_bits);
    print("Plane asset relief normals, per-channel depth", relief, true, per_channel);
    for (NormalEncoding e : kEncodings) {
        const FilterError f = channel_filter_error(e);
        std::printf("2x2 filtering in channel space, %s: mean %.5f max %.4f\n", std::string(to_string(e)).c_str(), f.mean, f.max);
    }
}
