// Cosine maps: the exact layout, the inverse, the two reconstruction forms the shade stage
// uses, the sign test after storage, and bad input.
#include "bake/cosine_map.h"

#include "bake/map_metadata.h"
#include "bake/normal_encoding.h"
#include "core/error.h"
#include "core/image_io.h"

#include "tests/support/temp_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

using namespace relief;

namespace {

Image normal_image(const std::vector<Vec3>& normals, int width) {
    const int height = static_cast<int>(normals.size()) / width;
    Image img(width, height, 3);
    for (int i = 0; i < width * height; ++i)
        for (int c = 0; c < 3; ++c) img.pixels[3 * static_cast<std::size_t>(i) + c] = normals[static_cast<std::size_t>(i)][c];
    return img;
}

Image stored(const Image& img, ChannelStorage s) {
    Image q = img;
    for (float& v : q.pixels) v = quantize_channel(v, s);
    return q;
}

double max_angle(const Image& a, const Image& b) {
    double worst = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            const float *p = a.texel(x, y), *q = b.texel(x, y);
            worst = std::max(worst, angle_deg(Vec3(p[0], p[1], p[2]), Vec3(q[0], q[1], q[2])));
        }
    return worst;
}

}  // namespace

TEST(CosineMap, ExactLayout) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const Vec3 n = glm::normalize(Vec3(0.3f, -0.4f, 0.8f));
    const std::vector<Vec3> texels = {n, Vec3(0, 0, 1), Vec3(0), Vec3(nan, 0, 1), Vec3(0.6f, 0.8f, -0.5f),
                                      Vec3(0, 0, -2), Vec3(-1e-30f, 0.0f, 1.0f), Vec3(0, 5, 0)};
    Image in = normal_image(texels, static_cast<int>(texels.size()));
    in.attributes[kMetaFrame] = "normal-only";
    int64_t clamped = -1;
    const Image c = make_cosine_map(in, &clamped);
    ASSERT_EQ(c.channels, kCosineMapChannels);
    EXPECT_EQ(clamped, 2);
    EXPECT_EQ(c.attribute(kMetaKind), kCosineMapKind);
    EXPECT_EQ(c.attribute(kMetaLayout), kCosineMapLayout);
    EXPECT_EQ(c.attribute(kMetaFrame), "normal-only");
    const double s = std::hypot(double(n.x), double(n.y));
    const float* t = c.texel(0, 0);
    EXPECT_NEAR(t[kCosTilt], n.z, 1e-7);
    EXPECT_NEAR(t[kSinTilt], s, 1e-7);
    EXPECT_NEAR(t[kCosAzimuth], 0.5 + 0.5 * n.x / s, 1e-7);
    EXPECT_NEAR(t[kSinAzimuth], 0.5 + 0.5 * n.y / s, 1e-7);
    // Flat, zero and NaN texels: no tilt, azimuth 0.
    for (int x : {1, 2, 3}) {
        const float* f = c.texel(x, 0);
        EXPECT_EQ(f[0], 1.0f);
        EXPECT_EQ(f[1], 0.0f);
        EXPECT_EQ(f[2], 1.0f);
        EXPECT_EQ(f[3], 0.5f);
    }
    // Below the horizon: clamped to a 90-degree tilt in the same azimuth; straight down -> flat.
    const float* b = c.texel(4, 0);
    EXPECT_NEAR(b[kCosTilt], 0.0, 1e-7);
    EXPECT_NEAR(b[kSinTilt], 1.0, 1e-7);
    EXPECT_NEAR(b[kCosAzimuth], 0.5 + 0.5 * 0.6, 1e-6);
    EXPECT_NEAR(b[kSinAzimuth], 0.5 + 0.5 * 0.8, 1e-6);
    EXPECT_EQ(c.texel(5, 0)[kCosTilt], 1.0f);
    // A vanishing negative x keeps its sign: B stays below 0.5.
    EXPECT_LT(c.texel(6, 0)[kCosAzimuth], 0.5f);
    EXPECT_FALSE(read_cosine_texel(c.texel(6, 0)).tilt_plus_u);
    // Horizon along +v.
    EXPECT_NEAR(c.texel(7, 0)[kSinAzimuth], 1.0, 1e-7);
    EXPECT_TRUE(read_cosine_texel(c.texel(7, 0)).tilt_plus_u);
    // Every value is in [0, 1], as unorm files need.
    for (float v : c.pixels) EXPECT_TRUE(v >= 0.0f && v <= 1.0f);
}

TEST(CosineMap, BadInput) {
    EXPECT_THROW(make_cosine_map(Image(4, 4, 4)), Error);
    EXPECT_THROW(make_cosine_map(Image()), Error);
    EXPECT_THROW(normals_from_cosine_map(Image(4, 4, 3)), Error);
}

// make_cosine_map then normals_from_cosine_map, in float and after 8/16-bit and half storage.
TEST(CosineMap, InverseRoundTrip) {
    const std::vector<Vec3> n = random_unit_normals(512 * 256, true, 11);
    const Image normals = normal_image(n, 512);
    const Image c = make_cosine_map(normals);
    const double ef = max_angle(normals, normals_from_cosine_map(c));
    EXPECT_LT(ef, 5e-5);  // float storage of the four channels: measured 5.9e-6 deg (8.5x)
    const double e8 = max_angle(normals, normals_from_cosine_map(stored(c, ChannelStorage::unorm(8))));
    const double e16 = max_angle(normals, normals_from_cosine_map(stored(c, ChannelStorage::unorm(16))));
    const double eh = max_angle(normals, normals_from_cosine_map(stored(c, ChannelStorage::half())));
    std::printf("cosine map inverse, max error: 8-bit %.4f  16-bit %.6f  half %.4f deg\n", e8, e16, eh);
    // Measured 0.3163, 0.001270, 0.0388 degrees (rgb 3x8 on the same hemisphere: 0.387).
    EXPECT_LT(e8, 0.36);
    EXPECT_LT(e16, 0.0015);
    EXPECT_LT(eh, 0.045);
    // Same results for any thread count.
    EXPECT_EQ(make_cosine_map(normals, nullptr, 1).pixels, make_cosine_map(normals, nullptr, 2).pixels);
}

// The sign test (B >= 0.5) <=> (x >= 0) survives 8- and 16-bit storage exactly.
TEST(CosineMap, SignSurvivesStorage) {
    std::vector<Vec3> n;
    for (float x : {-1e-20f, -1e-9f, -3e-8f, -1e-6f, -1e-3f, 0.0f, -0.0f, 1e-20f, 1e-9f, 1e-6f, 1e-3f})
        for (float y : {-0.5f, 0.0f, 0.7f}) n.push_back(Vec3(x, y, 0.6f));
    const Image c = make_cosine_map(normal_image(n, static_cast<int>(n.size())));
    for (ChannelStorage s : {ChannelStorage::unorm(8), ChannelStorage::unorm(16), ChannelStorage::float32()}) {
        const Image q = stored(c, s);
        for (std::size_t i = 0; i < n.size(); ++i) {
            const bool plus_u = !(n[i].x < 0.0f);
            EXPECT_EQ(read_cosine_texel(q.texel(static_cast<int>(i), 0)).tilt_plus_u, plus_u)
                << "x = " << n[i].x << " bits " << s.bits;
        }
    }
}

// Exact-azimuth form = n'.H; literal form = n'.H when n' and H lie in the u-z plane,
// and its error elsewhere.
TEST(CosineMap, ReconstructionForms) {
    const std::vector<Vec3> n = random_unit_normals(256 * 256, true, 21);
    const std::vector<Vec3> hs = random_unit_normals(256 * 256, true, 22);
    const Image c = make_cosine_map(normal_image(n, 256));
    const Image c8 = stored(c, ChannelStorage::unorm(8));
    std::vector<Vec3> in_plane;
    for (const Vec3& v : n) in_plane.push_back(glm::normalize(Vec3(v.x, 0.0f, v.z)));
    const Image cp = make_cosine_map(normal_image(in_plane, 256));
    double exact_err = 0, exact_err8 = 0, literal_err = 0, literal_mean = 0, plane_err = 0;
    for (std::size_t i = 0; i < n.size(); ++i) {
        const int x = static_cast<int>(i % 256), y = static_cast<int>(i / 256);
        const Vec3 h = hs[i];
        const double truth = glm::dot(DVec3(n[i]), DVec3(h));
        const CosineTexel t = read_cosine_texel(c.texel(x, y));
        exact_err = std::max(exact_err, std::abs(perturbed_cos_exact(t, h) - truth));
        exact_err8 = std::max(exact_err8, std::abs(perturbed_cos_exact(read_cosine_texel(c8.texel(x, y)), h) - truth));
        const float cos_g = h.z, sin_g = std::hypot(h.x, h.y);
        const double lit = perturbed_cos_literal(t, cos_g, sin_g, h.x >= 0.0f);
        literal_err = std::max(literal_err, std::abs(lit - truth));
        literal_mean += std::abs(lit - truth);
        // Both in the u-z plane: literal = exact.
        const CosineTexel tp = read_cosine_texel(cp.texel(x, y));
        const Vec3 hp = glm::normalize(Vec3(h.x, 0.0f, h.z));
        const float sin_p = std::abs(hp.x);  // not sqrt(1 - cos^2): that cancels in float near the pole
        plane_err = std::max(plane_err, std::abs(double(perturbed_cos_literal(tp, hp.z, sin_p, hp.x >= 0.0f)) -
                                                 glm::dot(DVec3(in_plane[i]), DVec3(hp))));
    }
    literal_mean /= static_cast<double>(n.size());
    std::printf("exact form max |err| float %.3g, 8-bit %.4f; literal form in u-z plane %.3g, general mean %.4f max %.4f\n",
                exact_err, exact_err8, plane_err, literal_mean, literal_err);
    // Measured: 1.71e-7 (float), 0.00665 (8-bit), 1.89e-7 (literal, coplanar); the literal
    // form over independent random n', H: mean |error| 0.366, max 1.99.
    EXPECT_LT(exact_err, 4e-7);
    EXPECT_LT(exact_err8, 0.0077);
    EXPECT_LT(plane_err, 4e-7);
    EXPECT_GT(literal_mean, 0.33);
    EXPECT_LT(literal_mean, 0.40);
}

// Through real files: TIFF 16-bit and EXR half hold the four channels unchanged.
TEST(CosineMap, FileRoundTrip) {
    const std::vector<Vec3> n = random_unit_normals(64 * 64, true, 31);
    const Image c = make_cosine_map(normal_image(n, 64));
    const relief::tests::TempDir dir("cosine-map");
    for (const char* ext : {".tif", ".exr"}) {
        const std::string path = dir / (std::string("cosine") + ext);
        ImageWriteOptions o;
        o.pixel_type = std::string(ext) == ".exr" ? PixelType::Half : PixelType::UInt16;
        write_image(path, c, o);
        const Image back = read_image(path);
        ASSERT_EQ(back.channels, 4);
        EXPECT_EQ(back.attribute(kMetaKind), kCosineMapKind) << ext;
        const Image expect = stored(c, o.pixel_type == PixelType::Half ? ChannelStorage::half() : ChannelStorage::unorm(16));
        double worst = 0;
        for (std::size_t i = 0; i < c.pixels.size(); ++i)
            worst = std::max(worst, std::abs(double(back.pixels[i]) - expect.pixels[i]));
        EXPECT_LT(worst, 1e-7) << ext;
    }
}

// PNG stores channel 3 as alpha; core/image_io keeps it unassociated on read and write
// (OpenImageIO premultiplies by default: a texel with sin psi = -1, A = 0, would read back
// as (0, 0, 0, 0)).
TEST(CosineMap, PngRoundTrip) {
    const std::vector<Vec3> n = random_unit_normals(64 * 64, true, 32);
    Image c = make_cosine_map(normal_image(n, 64));
    const relief::tests::TempDir dir("cosine-map");
    const std::string path = dir / "cosine.png";
    ImageWriteOptions o;
    o.pixel_type = PixelType::UInt16;
    write_image(path, c, o);
    const Image back = read_image(path);
    ASSERT_EQ(back.channels, 4);
    const Image expect = stored(c, ChannelStorage::unorm(16));
    double worst = 0;
    for (std::size_t i = 0; i < c.pixels.size(); ++i)
        worst = std::max(worst, std::abs(double(back.pixels[i]) - expect.pixels[i]));
    EXPECT_LT(worst, 1e-7);
}
