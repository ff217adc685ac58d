// Height map -> normal map: analytic surfaces against their exact normals, per filter;
// edge rules; precision of 16-bit and float heights; bad input.
#include "bake/height_to_normal.h"
#include "bake/height_resample.h"

#include "core/error.h"
#include "core/image_io.h"
#include "mesh/assets.h"

#include "tests/support/temp_dir.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

using namespace relief;

namespace {

struct ErrorStats {
    double mean = 0, p99 = 0, max = 0;
};

// Angular error of `normals` against exact(x, y) over texels at least `border` from the edge.
ErrorStats compare(const Image& normals, const std::function<DVec3(int, int)>& exact, int border = 0) {
    std::vector<double> e;
    for (int y = border; y < normals.height - border; ++y)
        for (int x = border; x < normals.width - border; ++x) {
            const float* t = normals.texel(x, y);
            e.push_back(angle_deg(DVec3(t[0], t[1], t[2]), exact(x, y)));
        }
    ErrorStats s;
    for (double v : e) s.mean += v;
    s.mean /= static_cast<double>(e.size());
    std::sort(e.begin(), e.end());
    s.p99 = e[static_cast<std::size_t>(0.99 * static_cast<double>(e.size() - 1))];
    s.max = e.back();
    return s;
}

// Heights h(X, Y) over [-1,1]^2 sampled at texel centres as the demo writes them (row 0 at
// the top, value 1 = `unit` world units), and the scale that makes the normals those of
// the world surface: scale_texels = unit * W / 2.
Image sample_field(int size, double unit, const std::function<double(double, double)>& h) {
    Image img(size, size, 1);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const double X = 2.0 * (x + 0.5) / size - 1.0, Y = 1.0 - 2.0 * (y + 0.5) / size;
            img.at(x, y) = static_cast<float>(h(X, Y) / unit);
        }
    return img;
}
DVec3 texel_xy(int size, int x, int y) {
    return DVec3(2.0 * (x + 0.5) / size - 1.0, 1.0 - 2.0 * (y + 0.5) / size, 0.0);
}

Image quantized(const Image& img, int bits) {
    Image q = img;
    const double m = std::ldexp(1.0, bits) - 1.0;
    for (float& v : q.pixels) v = static_cast<float>(std::round(std::clamp(double(v), 0.0, 1.0) * m) / m);
    return q;
}

Image run(const Image& h, double scale, HeightFilter f, WrapMode w, int threads = 0) {
    HeightToNormalOptions o;
    o.scale_texels = scale;
    o.filter = f;
    o.wrap = w;
    o.nthreads = threads;
    return height_to_normals(h, o);
}

std::string name(HeightFilter f) { return std::string(to_string(f)); }

}  // namespace

TEST(HeightToNormal, Names) {
    for (HeightFilter f : kAllHeightFilters) EXPECT_EQ(parse_height_filter(to_string(f)), f);
    for (WrapMode w : kAllWrapModes) EXPECT_EQ(parse_wrap_mode(to_string(w)), w);
    EXPECT_FALSE(parse_height_filter("Sobel"));
    EXPECT_FALSE(parse_wrap_mode("repeat"));
    EXPECT_EQ(height_filter_names(), "central, sobel, scharr, multiscale");
    EXPECT_EQ(wrap_mode_names(), "periodic, clamp, mirror");
}

// A plane z = a X + b Y: every filter is exact; with clamp right up to the border.
TEST(HeightToNormal, PlaneIsExactToTheBorder) {
    const int n = 64;
    const double a = 0.7, b = -0.35;
    const Image h = sample_field(n, 1.0, [&](double X, double Y) { return a * X + b * Y; });
    const DVec3 exact = glm::normalize(DVec3(-a, -b, 1));
    for (HeightFilter f : kAllHeightFilters) {
        const Image c = run(h, n / 2.0, f, WrapMode::Clamp);
        EXPECT_LT(compare(c, [&](int, int) { return exact; }).max, 2e-4) << name(f);
        // Mirror: exact inside; at the border the mirrored surface has a crease.
        const Image m = run(h, n / 2.0, f, WrapMode::Mirror);
        EXPECT_LT(compare(m, [&](int, int) { return exact; }, 4).max, 2e-4) << name(f);
        EXPECT_GT(compare(m, [&](int, int) { return exact; }).max, 5.0) << name(f);
    }
}

// The three edge rules, value by value at the first column (central differences, so the
// normal's x component is -s (h[x+1] - h[x-1]) / 2 / len).
TEST(HeightToNormal, EdgeRules) {
    Image h(5, 3, 1);
    const float row[5] = {0.10f, 0.30f, 0.20f, 0.25f, 0.90f};
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 5; ++x) h.at(x, y) = row[x];
    auto slope_x = [&](WrapMode w, int x) {
        const Image n = run(h, 1.0, HeightFilter::CentralDifference, w);
        const float* t = n.texel(x, 1);
        return -t[0] / t[2];  // = s dh/dx
    };
    EXPECT_NEAR(slope_x(WrapMode::Periodic, 0), (0.30 - 0.90) / 2, 1e-6);  // left neighbour = last column
    EXPECT_NEAR(slope_x(WrapMode::Clamp, 0), 0.30 - 0.10, 1e-6);           // one-sided
    EXPECT_NEAR(slope_x(WrapMode::Mirror, 0), (0.30 - 0.10) / 2, 1e-6);    // h[-1] = h[0]
    EXPECT_NEAR(slope_x(WrapMode::Periodic, 4), (0.10 - 0.25) / 2, 1e-6);
    EXPECT_NEAR(slope_x(WrapMode::Clamp, 4), 0.90 - 0.25, 1e-6);
    EXPECT_NEAR(slope_x(WrapMode::Mirror, 4), (0.90 - 0.25) / 2, 1e-6);
    EXPECT_NEAR(slope_x(WrapMode::Clamp, 2), (0.25 - 0.30) / 2, 1e-6);     // inside: no edge rule

    // Multi-scale reaches 4 texels: mirrored repeat of a 5-wide row at offsets -4..-1 reads
    // columns 3, 2, 1, 0; the vertical rows are all equal so only the x weights matter.
    const Image ms = run(h, 1.0, HeightFilter::MultiScale, WrapMode::Mirror);
    auto at = [&](int i) { const int m = ((i % 10) + 10) % 10; return double(row[m < 5 ? m : 9 - m]); };
    const double s1 = (at(1) - at(-1)) / 2, s2 = (at(2) - at(-2)) / 4, s4 = (at(4) - at(-4)) / 8;
    const float* t = ms.texel(0, 1);
    EXPECT_NEAR(-t[0] / t[2], (4 * s1 + 2 * s2 + s4) / 7, 1e-6);
    // +v is up: heights rising down the rows give a normal tilted towards +v.
    Image g(3, 3, 1);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 3; ++x) g.at(x, y) = 0.1f * y;
    const Image gn = run(g, 1.0, HeightFilter::Sobel, WrapMode::Clamp);
    EXPECT_NEAR(gn.at(1, 1, 1) / gn.at(1, 1, 2), 0.1, 1e-6);
    EXPECT_NEAR(gn.at(1, 1, 0), 0.0, 1e-7);
}

// The plane asset's height field (bevelled panel, rivets, grooves) at 512^2 against its
// analytic gradient, per filter: float heights, and 16- and 8-bit quantizations of them.
// Values are offset so they stay in [0,1]: the field dips below 0 where three grooves
// cross near (0.43, -0.34) (to -0.139 max_height).
TEST(HeightToNormal, ReliefFieldMatchesAnalyticNormals) {
    const ReliefHeightField field;
    const int n = 512;
    const double lo = -0.01, unit = field.max_height() - lo;
    const Image h = sample_field(n, unit, [&](double X, double Y) { return field.height(X, Y) - lo; });
    const Image h16 = quantized(h, 16), h8 = quantized(h, 8);
    auto exact = [&](int x, int y) {
        const DVec3 p = texel_xy(n, x, y);
        const DVec2 g = field.gradient(p.x, p.y);
        return glm::normalize(DVec3(-g.x, -g.y, 1.0));
    };
    // Bounds: measured (float heights: mean / p99 / max; 8-bit: mean) x ~1.15, docs/maps.md.
    struct Bound { HeightFilter f; double mean, p99, max, mean8; };
    const Bound bounds[] = {
        {HeightFilter::CentralDifference, 0.115, 1.79, 9.6, 0.205},  // 0.0997 1.551 8.345; 0.1779
        {HeightFilter::Sobel, 0.139, 2.20, 11.6, 0.210},             // 0.1208 1.908 10.08; 0.1817
        {HeightFilter::Scharr, 0.133, 2.08, 11.1, 0.206},            // 0.1150 1.803 9.639; 0.1784
        {HeightFilter::MultiScale, 0.40, 4.73, 17.9, 0.417},         // 0.3444 4.112 15.58; 0.3622
    };
    double central_mean = 0;
    for (const Bound& b : bounds) {
        const ErrorStats e = compare(run(h, unit * n / 2, b.f, WrapMode::Clamp), exact, 4);
        const ErrorStats e16 = compare(run(h16, unit * n / 2, b.f, WrapMode::Clamp), exact, 4);
        const ErrorStats e8 = compare(run(h8, unit * n / 2, b.f, WrapMode::Clamp), exact, 4);
        std::printf("relief %-10s float %.4f %.4f %.4f | 16-bit %.4f %.4f %.4f | 8-bit %.4f %.4f %.4f\n",
                    name(b.f).c_str(), e.mean, e.p99, e.max, e16.mean, e16.p99, e16.max, e8.mean, e8.p99, e8.max);
        EXPECT_LT(e.mean, b.mean) << name(b.f);
        EXPECT_LT(e.p99, b.p99) << name(b.f);
        EXPECT_LT(e.max, b.max) << name(b.f);
        EXPECT_LT(e8.mean, b.mean8) << name(b.f);
        // 16-bit heights are as good as float (measured: means equal to 4 digits).
        EXPECT_LT(e16.mean, e.mean * 1.01) << name(b.f);
        EXPECT_LT(e16.p99, e.p99 * 1.01) << name(b.f);
        if (b.f == HeightFilter::CentralDifference) central_mean = e.mean;
        else EXPECT_GT(e.mean, central_mean) << "central differences are the most accurate on clean heights";
    }
}

// A smooth periodic field, h = A sin(2 pi 3 X') cos(2 pi 2 Y') over the unit square: with
// periodic wrap the border is as good as the inside; clamp and mirror are not.
TEST(HeightToNormal, PeriodicSineField) {
    const int n = 256;
    const double A = 0.02;  // world units over a square of side 1
    const double kx = 2 * kPi * 3, ky = 2 * kPi * 2;
    Image h(n, n, 1);
    auto world = [&](int x, int y) { return DVec2((x + 0.5) / n, 1.0 - (y + 0.5) / n); };
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const DVec2 p = world(x, y);
            h.at(x, y) = static_cast<float>(0.5 + 0.5 * std::sin(kx * p.x) * std::cos(ky * p.y));
        }
    const double scale = 2 * A * n;  // value 1 = 2A world units; n texels per world unit
    auto exact = [&](int x, int y) {
        const DVec2 p = world(x, y);
        const double gx = A * kx * std::cos(kx * p.x) * std::cos(ky * p.y);
        const double gy = -A * ky * std::sin(kx * p.x) * std::sin(ky * p.y);
        return glm::normalize(DVec3(-gx, -gy, 1.0));
    };
    // Bounds: measured (periodic, all texels: mean / max; clamp: max) x ~1.15.
    struct Bound { HeightFilter f; double mean, max, clamp_max; };
    const Bound bounds[] = {
        {HeightFilter::CentralDifference, 0.0098, 0.0197, 0.41},  // 0.00844 0.01709; 0.3530
        {HeightFilter::Sobel, 0.0213, 0.0328, 0.41},              // 0.01852 0.02847; 0.3521
        {HeightFilter::Scharr, 0.0184, 0.0295, 0.41},             // 0.01594 0.02562; 0.3523
        {HeightFilter::MultiScale, 0.085, 0.131, 0.69},           // 0.07365 0.11327; 0.5966
    };
    for (const Bound& b : bounds) {
        const Image periodic = run(h, scale, b.f, WrapMode::Periodic);
        const ErrorStats all = compare(periodic, exact);
        const ErrorStats inner = compare(periodic, exact, 8);
        const ErrorStats clamp = compare(run(h, scale, b.f, WrapMode::Clamp), exact);
        const ErrorStats mirror = compare(run(h, scale, b.f, WrapMode::Mirror), exact);
        std::printf("sine %-10s periodic all %.5f %.5f %.5f inner max %.5f | clamp max %.4f | mirror max %.4f\n",
                    name(b.f).c_str(), all.mean, all.p99, all.max, inner.max, clamp.max, mirror.max);
        EXPECT_LT(all.mean, b.mean) << name(b.f);
        EXPECT_LT(all.max, b.max) << name(b.f);
        EXPECT_LE(all.max, inner.max * 1.0001) << name(b.f) << ": periodic borders are as good as the inside";
        EXPECT_LT(clamp.max, b.clamp_max) << name(b.f);
        EXPECT_GT(clamp.max, 4 * all.max) << name(b.f);
        EXPECT_GT(mirror.max, 9.0) << name(b.f) << ": the mirrored field has a crease at the border";
    }
}

// A sphere cap of radius 300 texels stored as 16-bit, 8-bit and float heights: 16-bit
// keeps the normals smooth (no terracing), through a real PNG file as well.
TEST(HeightToNormal, SixteenBitHeightsHaveNoBanding) {
    const int n = 256;
    const double R = 300, zc = std::sqrt(R * R - 2 * 128.0 * 128.0);  // cap: heights >= 0 in the square
    const double unit = R - zc;                                          // value 1 = unit texels
    Image h(n, n, 1);
    auto rel = [&](int x, int y) { return DVec2(x + 0.5 - n / 2.0, -(y + 0.5 - n / 2.0)); };
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const DVec2 p = rel(x, y);
            h.at(x, y) = static_cast<float>((std::sqrt(R * R - glm::dot(p, p)) - zc) / unit);
        }
    auto exact = [&](int x, int y) {
        const DVec2 p = rel(x, y);
        return glm::normalize(DVec3(p.x, p.y, std::sqrt(R * R - glm::dot(p, p))));
    };
    const relief::tests::TempDir dir("h2n");
    const std::string path = dir / "cap16.png";
    ImageWriteOptions wo;
    wo.pixel_type = PixelType::UInt16;
    write_image(path, h, wo);
    const Image h16file = read_image(path);
    // Bounds: measured max (float, 16-bit PNG) x ~1.15; 8-bit heights terrace (max > 4 deg).
    struct Bound { HeightFilter f; double max_float, mean16, max16; };
    const Bound bounds[] = {
        {HeightFilter::CentralDifference, 0.00034, 0.0144, 0.040},  // 0.00029; 0.01251 0.03467
        {HeightFilter::Sobel, 0.00057, 0.0087, 0.0263},             // 0.00049; 0.00754 0.02285
        {HeightFilter::Scharr, 0.00051, 0.0097, 0.029},             // 0.00044; 0.00836 0.02511
        {HeightFilter::MultiScale, 0.00225, 0.0052, 0.016},         // 0.00195; 0.00450 0.01395
    };
    double best8 = 1e9;
    HeightFilter best8_filter = HeightFilter::Sobel;
    for (const Bound& b : bounds) {
        const ErrorStats ef = compare(run(h, unit, b.f, WrapMode::Clamp), exact, 4);
        const ErrorStats e16 = compare(run(h16file, unit, b.f, WrapMode::Clamp), exact, 4);
        const ErrorStats e8 = compare(run(quantized(h, 8), unit, b.f, WrapMode::Clamp), exact, 4);
        std::printf("cap %-10s float %.6f %.6f %.6f | 16-bit %.5f %.5f %.5f | 8-bit %.4f %.4f %.4f\n", name(b.f).c_str(),
                    ef.mean, ef.p99, ef.max, e16.mean, e16.p99, e16.max, e8.mean, e8.p99, e8.max);
        EXPECT_LT(ef.max, b.max_float) << name(b.f);
        EXPECT_LT(e16.mean, b.mean16) << name(b.f);
        EXPECT_LT(e16.max, b.max16) << name(b.f);
        EXPECT_GT(e8.max, 4.0) << name(b.f);
        if (e8.mean < best8) { best8 = e8.mean; best8_filter = b.f; }
    }
    EXPECT_EQ(best8_filter, HeightFilter::MultiScale) << "the multi-scale blend is the most robust to quantized heights";
}

TEST(HeightToNormal, DeterministicAndChannelSelection) {
    const ReliefHeightField field;
    const int n = 200;
    Image h(n, n, 3, 0.25f);  // height in channel 1, noise elsewhere
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const DVec3 p = texel_xy(n, x, y);
            h.at(x, y, 1) = static_cast<float>(field.height(p.x, p.y) / field.max_height());
            h.at(x, y, 0) = static_cast<float>((x * 7 + y * 13) % 5);
        }
    for (HeightFilter f : kAllHeightFilters)
        for (WrapMode w : kAllWrapModes) {
            HeightToNormalOptions o;
            o.filter = f;
            o.wrap = w;
            o.channel = 1;
            o.scale_texels = 5.0;
            o.nthreads = 1;
            const Image a = height_to_normals(h, o);
            o.nthreads = 2;
            const Image b = height_to_normals(h, o);
            EXPECT_EQ(a.pixels, b.pixels) << name(f);
            // Channel 1 alone gives the same normals.
            Image single(n, n, 1);
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x) single.at(x, y) = h.at(x, y, 1);
            o.channel = 0;
            EXPECT_EQ(height_to_normals(single, o).pixels, a.pixels) << name(f);
        }
}

TEST(HeightToNormal, TinyImagesAndUnitNormals) {
    for (int w : {1, 2, 3, 5})
        for (int hgt : {1, 2, 4}) {
            Image h(w, hgt, 1);
            for (int y = 0; y < hgt; ++y)
                for (int x = 0; x < w; ++x) h.at(x, y) = static_cast<float>(0.3 * x - 0.2 * y * y);
            for (HeightFilter f : kAllHeightFilters)
                for (WrapMode m : kAllWrapModes) {
                    const Image nm = run(h, 50.0, f, m);
                    for (int y = 0; y < hgt; ++y)
                        for (int x = 0; x < w; ++x) {
                            const Vec3 v(nm.at(x, y, 0), nm.at(x, y, 1), nm.at(x, y, 2));
                            ASSERT_TRUE(is_finite(v));
                            EXPECT_NEAR(glm::length(v), 1.0f, 1e-6f);
                            EXPECT_GT(v.z, 0.0f);
                        }
                }
        }
    // A 1x1 map is flat whatever the rule.
    const Image one = run(Image(1, 1, 1, 0.7f), 1e6, HeightFilter::MultiScale, WrapMode::Clamp);
    EXPECT_EQ(one.at(0, 0, 2), 1.0f);
    // Extreme but finite scale and heights: still unit normals, no overflow.
    Image big(3, 3, 1);
    big.at(2, 1) = 3e38f;
    const Image nb = run(big, 1e30, HeightFilter::Sobel, WrapMode::Clamp);
    for (float v : nb.pixels) EXPECT_TRUE(std::isfinite(v));
    EXPECT_NEAR(nb.at(1, 1, 0), -1.0f, 1e-6f);
}

TEST(HeightToNormal, BadInputIsAClearError) {
    Image h(8, 6, 2, 0.5f);
    HeightToNormalOptions o;
    o.source = "bumps.exr";
    auto message = [&](const Image& img, const HeightToNormalOptions& opt) -> std::string {
        try {
            height_to_normals(img, opt);
        } catch (const Error& e) {
            return std::string(e.what()) + (e.kind() == ErrorKind::Usage ? " [usage]" : " [input]");
        }
        return "no error";
    };
    o.channel = 2;
    EXPECT_EQ(message(h, o), "bumps.exr: height channel 2 requested, but the image has 2 channels (0..1) [usage]");
    o.channel = -1;
    EXPECT_NE(message(h, o).find("channel -1"), std::string::npos);
    o.channel = 1;
    Image bad = h;
    bad.at(5, 3, 1) = std::numeric_limits<float>::quiet_NaN();
    bad.at(7, 4, 1) = std::numeric_limits<float>::infinity();
    bad.at(2, 2, 0) = std::numeric_limits<float>::quiet_NaN();  // other channel: ignored
    EXPECT_EQ(message(bad, o), "bumps.exr: height at texel (5, 3) (channel 1) is NaN [input]");
    bad.at(5, 3, 1) = 0.0f;
    EXPECT_EQ(message(bad, o), "bumps.exr: height at texel (7, 4) (channel 1) is infinite [input]");
    o.scale_texels = std::numeric_limits<double>::quiet_NaN();
    EXPECT_NE(message(h, o).find("scale"), std::string::npos);
    o.scale_texels = 1e31;
    EXPECT_NE(message(h, o).find("scale"), std::string::npos);
    o.scale_texels = 1;
    EXPECT_NE(message(Image(), o).find("empty"), std::string::npos);
    Image inconsistent(4, 4, 1);
    inconsistent.pixels.resize(3);
    EXPECT_NE(message(inconsistent, o).find("empty or inconsistent"), std::string::npos);
}

// ---- other output sizes (HeightToNormalOptions::width / height) -----------------------------

namespace {

Image run_sized(const Image& h, double scale, HeightFilter f, WrapMode w, int out_w, int out_h, int threads = 0) {
    HeightToNormalOptions o;
    o.scale_texels = scale;
    o.filter = f;
    o.wrap = w;
    o.width = out_w;
    o.height = out_h;
    o.nthreads = threads;
    return height_to_normals(h, o);
}

// The two alternatives to resampling the heights, for the measurements that justify it:
// the source-size normals resampled and renormalized, or the source-size slopes (n.x / n.z,
// n.y / n.z) resampled and turned into normals.
Image resampled_normals(const Image& n, int out_w, int out_h, WrapMode w) {
    Image r = resample_image(n, out_w, out_h, w);
    for (std::size_t i = 0; i < r.pixels.size(); i += 3) {
        const DVec3 v = glm::normalize(DVec3(r.pixels[i], r.pixels[i + 1], r.pixels[i + 2]));
        for (int c = 0; c < 3; ++c) r.pixels[i + c] = static_cast<float>(v[c]);
    }
    return r;
}
Image resampled_slopes(const Image& n, int out_w, int out_h, WrapMode w) {
    Image s(n.width, n.height, 2);
    for (std::size_t t = 0; t < std::size_t(n.width) * n.height; ++t) {
        s.pixels[2 * t] = n.pixels[3 * t] / n.pixels[3 * t + 2];
        s.pixels[2 * t + 1] = n.pixels[3 * t + 1] / n.pixels[3 * t + 2];
    }
    const Image r = resample_image(s, out_w, out_h, w);
    Image out(out_w, out_h, 3);
    for (std::size_t t = 0; t < std::size_t(out_w) * out_h; ++t) {
        const DVec3 v = glm::normalize(DVec3(r.pixels[2 * t], r.pixels[2 * t + 1], 1.0));
        for (int c = 0; c < 3; ++c) out.pixels[3 * t + c] = static_cast<float>(v[c]);
    }
    return out;
}

struct SizeCase {
    int w, h;
};

}  // namespace

// The resampler on functions it must reproduce, against their exact values at the output
// texel centres (x_out + 0.5 = (x_in + 0.5) w_out / w_in): enlarging, Catmull-Rom interpolates
// and is exact on linear and quadratic ramps (bake/height_resample.h); shrinking by whole
// factors, the widened filter's footprint is symmetric about each output centre, so a linear
// ramp is exact; the clamp rule (point reflection) extends a ramp exactly, so the borders are
// exact too. Not the shipped conversion's own comparisons: values from the formulas.
TEST(HeightToNormal, ResamplerIsExactOnRamps) {
    const int n = 40;
    auto source = [&](const std::function<double(double, double)>& f) {
        Image img(n, n, 1);
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) img.at(x, y) = static_cast<float>(f((x + 0.5) / n, (y + 0.5) / n));
        return img;
    };
    auto worst = [&](const Image& r, const std::function<double(double, double)>& f, int border) {
        double e = 0;
        for (int y = border; y < r.height - border; ++y)
            for (int x = border; x < r.width - border; ++x)
                e = std::max(e, std::abs(r.at(x, y) - f((x + 0.5) / r.width, (y + 0.5) / r.height)));
        return e;
    };
    const auto ramp = [](double X, double Y) { return 0.2 + 0.5 * X - 0.3 * Y; };
    const auto quadratic = [](double X, double Y) { return 0.1 + 0.4 * X * X + 0.2 * X * Y - 0.3 * Y * Y; };
    struct Case {
        const char* what;
        std::function<double(double, double)> f;
        int w, h, border;
    };
    const Case cases[] = {
        {"ramp 2x", ramp, 80, 80, 0},       {"ramp 3x1.5", ramp, 120, 60, 0},
        {"quadratic 2x", quadratic, 80, 80, 4},  // clamp's reflection is not quadratic: inside only
        {"ramp 1/2", ramp, 20, 20, 0},     {"ramp 1/4 x 1/2", ramp, 10, 20, 0},
    };
    for (const Case& c : cases) {
        const Image r = resample_image(source(c.f), c.w, c.h, WrapMode::Clamp);
        ASSERT_EQ(r.width, c.w);
        ASSERT_EQ(r.height, c.h);
        const double e = worst(r, c.f, c.border);
        std::printf("resampler %-16s max error %.3g\n", c.what, e);
        EXPECT_LT(e, 2e-6) << c.what;  // float arithmetic on values ~0.5: measured <= 2.8e-7 (7x)
    }
    // Mirror wrap negates an odd (derivative) channel across the mirror line: a constant
    // x-slope channel becomes a ramp through 0 outside, and resampling near the border reads it.
    Image slope(n, n, 1, 0.25f);
    const Image rm = resample_image(slope, 80, 80, WrapMode::Mirror, 0, OddChannels{0, -1});
    EXPECT_LT(rm.at(0, 40), 0.25f - 0.01f);  // the border texel blends +0.25 with its mirrored -0.25
    EXPECT_NEAR(rm.at(40, 40), 0.25f, 1e-6f);
}

// The smooth periodic field of PeriodicSineField (256^2 source, periodic) converted at its
// own size, 2x, 0.5x and a non-uniform size (fx = 1.5, fy = 0.625), against the exact normal
// at every output texel centre; and the two alternatives measured beside it.
TEST(HeightToNormal, OtherSizesSmoothField) {
    const int n = 256;
    const double A = 0.02, kx = 2 * kPi * 3, ky = 2 * kPi * 2;
    Image h(n, n, 1);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const double X = (x + 0.5) / n, Y = 1.0 - (y + 0.5) / n;
            h.at(x, y) = static_cast<float>(0.5 + 0.5 * std::sin(kx * X) * std::cos(ky * Y));
        }
    const double scale = 2 * A * n;
    const SizeCase sizes[] = {{256, 256}, {512, 512}, {128, 128}, {384, 160}};
    // Bounds on the max error: measured x ~1.15 (docs/maps.md, "Other output sizes").
    const double bounds_central[] = {0.0197, 0.0051, 0.0198, 0.0134};  // 0.01709 0.00440 0.01721 0.01158
    const double bounds_sobel[] = {0.0328, 0.0083, 0.0329, 0.0263};    // 0.02847 0.00718 0.02858 0.02279
    for (HeightFilter f : {HeightFilter::CentralDifference, HeightFilter::Sobel}) {
        const Image src_normals = run(h, scale, f, WrapMode::Periodic);
        for (const SizeCase& sz : sizes) {
            auto exact = [&](int x, int y) {
                const double X = (x + 0.5) / sz.w, Y = 1.0 - (y + 0.5) / sz.h;
                const double gx = A * kx * std::cos(kx * X) * std::cos(ky * Y);
                const double gy = -A * ky * std::sin(kx * X) * std::sin(ky * Y);
                return glm::normalize(DVec3(-gx, -gy, 1.0));
            };
            const ErrorStats eh = compare(run_sized(h, scale, f, WrapMode::Periodic, sz.w, sz.h), exact);
            const ErrorStats en = compare(resampled_normals(src_normals, sz.w, sz.h, WrapMode::Periodic), exact);
            const ErrorStats es = compare(resampled_slopes(src_normals, sz.w, sz.h, WrapMode::Periodic), exact);
            // Only heights: resampled to the output size and differentiated there (uniform sizes).
            ErrorStats eo;
            if (sz.w == sz.h)
                eo = compare(run(resample_image(h, sz.w, sz.h, WrapMode::Periodic), scale * sz.w / n, f,
                                 WrapMode::Periodic), exact);
            std::printf("sine %-7s %3dx%-3d relief %.5f %.5f %.5f | heights %.5f %.5f | normals %.5f %.5f %.5f | "
                        "slopes %.5f %.5f %.5f\n", name(f).c_str(), sz.w, sz.h, eh.mean, eh.p99, eh.max, eo.mean,
                        eo.max, en.mean, en.p99, en.max, es.mean, es.p99, es.max);
            const double bound = f == HeightFilter::Sobel ? bounds_sobel[&sz - sizes] : bounds_central[&sz - sizes];
            EXPECT_LT(eh.max, bound) << name(f) << " " << sz.w << "x" << sz.h;
            // Enlarging, the shipped conversion (heights resampled) is neither alternative, so it
            // is measured against both; shrinking, it *is* alternative (c) (slopes resampled),
            // and the analytic bound above is the check (resample_image itself is checked
            // against exact functions in ResamplerIsExactOnRamps).
            if (sz.w > n && sz.h > n) {
                EXPECT_LE(eh.mean, std::min(en.mean, es.mean) * 1.001) << name(f) << " " << sz.w << "x" << sz.h;
            }
            if (sz.w == sz.h) {
                EXPECT_LE(eh.mean, eo.mean * 1.001) << name(f) << " " << sz.w << "x" << sz.h;
            }
        }
    }
}

// The plane asset's relief (sharp rivets and grooves) at 512^2, clamp, at 2x, 0.5x and
// non-uniform sizes.
TEST(HeightToNormal, OtherSizesReliefField) {
    const ReliefHeightField field;
    const int n = 512;
    const double lo = -0.01, unit = field.max_height() - lo;
    const Image h = sample_field(n, unit, [&](double X, double Y) { return field.height(X, Y) - lo; });
    const SizeCase sizes[] = {{512, 512}, {1024, 1024}, {256, 256}, {768, 320}};
    // Bounds: measured mean / p99 / max x ~1.15 (docs/maps.md, "Other output sizes").
    struct Bound { double mean, p99, max; };
    const Bound bounds_central[] = {{0.117, 1.85, 9.6},     // 0.1014 1.6077 8.3445
                                    {0.056, 1.36, 7.4},     // 0.0485 1.1785 6.4188
                                    {0.227, 4.27, 12.8},    // 0.1971 3.7130 11.1389
                                    {0.093, 1.51, 6.9}};    // 0.0809 1.3098 5.9627
    const Bound bounds_sobel[] = {{0.141, 2.28, 11.6},      // 0.1227 1.9786 10.0799
                                  {0.062, 1.37, 7.9},       // 0.0535 1.1859 6.8980
                                  {0.247, 4.27, 13.9},      // 0.2144 3.7130 12.0757
                                  {0.109, 1.68, 8.2}};      // 0.0947 1.4568 7.0733
    for (HeightFilter f : {HeightFilter::CentralDifference, HeightFilter::Sobel}) {
        const Image src_normals = run(h, unit * n / 2, f, WrapMode::Clamp);
        for (const SizeCase& sz : sizes) {
            auto exact = [&](int x, int y) {
                const DVec2 g = field.gradient(2.0 * (x + 0.5) / sz.w - 1.0, 1.0 - 2.0 * (y + 0.5) / sz.h);
                return glm::normalize(DVec3(-g.x, -g.y, 1.0));
            };
            const int border = 4 * std::max(sz.w, sz.h) / n + 4;
            const ErrorStats eh = compare(run_sized(h, unit * n / 2, f, WrapMode::Clamp, sz.w, sz.h), exact, border);
            const ErrorStats en = compare(resampled_normals(src_normals, sz.w, sz.h, WrapMode::Clamp), exact, border);
            const ErrorStats es = compare(resampled_slopes(src_normals, sz.w, sz.h, WrapMode::Clamp), exact, border);
            ErrorStats eo;
            if (sz.w == sz.h)
                eo = compare(run(resample_image(h, sz.w, sz.h, WrapMode::Clamp), unit * sz.w / 2, f, WrapMode::Clamp),
                             exact, border);
            std::printf("relief %-7s %4dx%-4d relief %.4f %.4f %.4f | heights %.4f %.4f %.4f | normals %.4f %.4f "
                        "%.4f | slopes %.4f %.4f %.4f\n", name(f).c_str(), sz.w, sz.h, eh.mean, eh.p99, eh.max,
                        eo.mean, eo.p99, eo.max, en.mean, en.p99, en.max, es.mean, es.p99, es.max);
            const Bound& b = (f == HeightFilter::Sobel ? bounds_sobel : bounds_central)[&sz - sizes];
            EXPECT_LT(eh.mean, b.mean) << name(f) << " " << sz.w << "x" << sz.h;
            EXPECT_LT(eh.p99, b.p99) << name(f) << " " << sz.w << "x" << sz.h;
            EXPECT_LT(eh.max, b.max) << name(f) << " " << sz.w << "x" << sz.h;
            // Enlarging, the shipped conversion (heights resampled) is neither alternative, so it
            // is measured against both; shrinking, it *is* alternative (c) (slopes resampled),
            // and the analytic bound above is the check (resample_image itself is checked
            // against exact functions in ResamplerIsExactOnRamps).
            if (sz.w > n && sz.h > n) {
                EXPECT_LE(eh.mean, std::min(en.mean, es.mean) * 1.001) << name(f) << " " << sz.w << "x" << sz.h;
            }
            if (sz.w == sz.h) {
                EXPECT_LE(eh.mean, eo.mean * 1.001) << name(f) << " " << sz.w << "x" << sz.h;
            }
        }
    }
}

// A periodic field stays seamless at another size: with periodic wrap the texels along the
// wrap are as accurate as the inside (clamp, for contrast, is not), and the normals across
// the seam (last column to first, last row to first) change no more than between any two
// neighbours inside.
TEST(HeightToNormal, OtherSizesPeriodicStaysSeamless) {
    const int n = 200;
    const double A = 0.03, kx = 2 * kPi * 2, ky = 2 * kPi * 3;
    Image h(n, n, 1);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const double X = (x + 0.5) / n, Y = 1.0 - (y + 0.5) / n;
            h.at(x, y) = static_cast<float>(0.5 + 0.5 * std::sin(kx * X + 0.3) * std::cos(ky * Y + 1.1));
        }
    const double scale = 2 * A * n;
    for (const SizeCase& sz : {SizeCase{333, 333}, SizeCase{150, 410}}) {
        auto exact = [&](int x, int y) {
            const double X = (x + 0.5) / sz.w, Y = 1.0 - (y + 0.5) / sz.h;
            const double gx = A * kx * std::cos(kx * X + 0.3) * std::cos(ky * Y + 1.1);
            const double gy = -A * ky * std::sin(kx * X + 0.3) * std::sin(ky * Y + 1.1);
            return glm::normalize(DVec3(-gx, -gy, 1.0));
        };
        const Image p = run_sized(h, scale, HeightFilter::CentralDifference, WrapMode::Periodic, sz.w, sz.h);
        const Image c = run_sized(h, scale, HeightFilter::CentralDifference, WrapMode::Clamp, sz.w, sz.h);
        const ErrorStats all = compare(p, exact), inner = compare(p, exact, 8), clamp = compare(c, exact);
        std::printf("seam %dx%d periodic all %.5f %.5f inner max %.5f | clamp max %.4f\n", sz.w, sz.h, all.mean,
                    all.max, inner.max, clamp.max);
        EXPECT_LT(all.max, 0.05) << sz.w << "x" << sz.h;
        EXPECT_LE(all.max, inner.max * 1.05) << sz.w << "x" << sz.h << ": the wrap is as good as the inside";
        EXPECT_GT(clamp.max, 4 * all.max) << sz.w << "x" << sz.h;
        auto nrm = [&](int x, int y) { return DVec3(p.at(x, y, 0), p.at(x, y, 1), p.at(x, y, 2)); };
        double seam = 0, inside = 0;
        for (int y = 0; y < sz.h; ++y) {
            seam = std::max(seam, angle_deg(nrm(sz.w - 1, y), nrm(0, y)));
            for (int x = 1; x < sz.w; ++x) inside = std::max(inside, angle_deg(nrm(x - 1, y), nrm(x, y)));
        }
        for (int x = 0; x < sz.w; ++x) {
            seam = std::max(seam, angle_deg(nrm(x, sz.h - 1), nrm(x, 0)));
            for (int y = 1; y < sz.h; ++y) inside = std::max(inside, angle_deg(nrm(x, y - 1), nrm(x, y)));
        }
        EXPECT_LE(seam, inside * 1.001) << sz.w << "x" << sz.h;
    }
}

// Enlarging a 16-bit height map keeps it free of banding (the cap of
// SixteenBitHeightsHaveNoBanding, 2x), results are bit-identical for any thread count, and
// sizes outside 0..16384 are usage errors.
TEST(HeightToNormal, OtherSizesPrecisionDeterminismAndBadSizes) {
    const int n = 128;
    const double R = 150, zc = std::sqrt(R * R - 2 * 64.0 * 64.0), unit = R - zc;
    Image h(n, n, 1);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const DVec2 q(x + 0.5 - n / 2.0, -(y + 0.5 - n / 2.0));
            h.at(x, y) = static_cast<float>((std::sqrt(R * R - glm::dot(q, q)) - zc) / unit);
        }
    const Image h16 = quantized(h, 16);
    for (const SizeCase& sz : {SizeCase{256, 256}, SizeCase{64, 64}, SizeCase{256, 96}}) {
        auto exact = [&](int x, int y) {  // in source texels
            const DVec2 q((x + 0.5) * n / sz.w - n / 2.0, -((y + 0.5) * n / sz.h - n / 2.0));
            return glm::normalize(DVec3(q.x, q.y, std::sqrt(R * R - glm::dot(q, q))));
        };
        const Image a = run_sized(h16, unit, HeightFilter::CentralDifference, WrapMode::Clamp, sz.w, sz.h, 1);
        const Image b = run_sized(h16, unit, HeightFilter::CentralDifference, WrapMode::Clamp, sz.w, sz.h, 2);
        EXPECT_EQ(a.pixels, b.pixels) << sz.w << "x" << sz.h;
        const ErrorStats e = compare(a, exact, 4 * std::max(sz.w, sz.h) / n + 2);
        std::printf("cap16 %dx%d %.5f %.5f %.5f\n", sz.w, sz.h, e.mean, e.p99, e.max);
        EXPECT_LT(e.max, 0.05) << sz.w << "x" << sz.h;
    }
    auto usage = [&](int w, int hh) {
        HeightToNormalOptions o;
        o.width = w;
        o.height = hh;
        try {
            height_to_normals(h, o);
        } catch (const Error& err) {
            return err.kind() == ErrorKind::Usage && std::string(err.what()).find("output size") != std::string::npos;
        }
        return false;
    };
    EXPECT_TRUE(usage(-1, 10));
    EXPECT_TRUE(usage(20000, 10));
    EXPECT_TRUE(usage(10, 16385));
    EXPECT_FALSE(usage(0, 0));  // 0 = own size
    // The source's own size is the plain conversion: docs/maps.md's Sobel kernel
    // ([-1 0 1; -2 0 2; -1 0 1] / 8, y = up the image: gv = -d/drow) with the mirror rule
    // (h(-1) = h(0), h(-2) = h(1)), n = normalize(-s gx, -s gv, 1), written out here.
    auto mirrored = [&](int x, int y) {
        auto fold = [](int i, int size) { return i < 0 ? -i - 1 : i >= size ? 2 * size - 1 - i : i; };
        return double(h.at(fold(x, n), fold(y, n)));
    };
    double worst_own = 0;
    for (const Image& sized : {run_sized(h, 3.0, HeightFilter::Sobel, WrapMode::Mirror, n, n),
                               run(h, 3.0, HeightFilter::Sobel, WrapMode::Mirror)})
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                double gx = 0, grow = 0;
                for (int d = -1; d <= 1; ++d) {
                    const double w = d == 0 ? 2 : 1;
                    gx += w * (mirrored(x + 1, y + d) - mirrored(x - 1, y + d));
                    grow += w * (mirrored(x + d, y + 1) - mirrored(x + d, y - 1));
                }
                const DVec3 want = glm::normalize(DVec3(-3.0 * gx / 8, 3.0 * grow / 8, 1.0));
                const float* t = sized.texel(x, y);
                worst_own = std::max(worst_own, angle_deg(DVec3(t[0], t[1], t[2]), want));
            }
    std::printf("own size vs the documented Sobel/mirror: max %.3g deg\n", worst_own);
    EXPECT_LT(worst_own, 2e-6);  // float output of a double computation: measured 2.5e-7 (8x)
    // 1x1 and extreme factors: finite unit normals.
    for (const SizeCase& sz : {SizeCase{1, 1}, SizeCase{1, 300}, SizeCase{2000, 3}}) {
        const Image r = run_sized(h, 30.0, HeightFilter::MultiScale, WrapMode::Mirror, sz.w, sz.h);
        ASSERT_EQ(r.width, sz.w);
        ASSERT_EQ(r.height, sz.h);
        for (std::size_t i = 0; i < r.pixels.size(); i += 3) {
            const Vec3 v(r.pixels[i], r.pixels[i + 1], r.pixels[i + 2]);
            ASSERT_TRUE(is_finite(v));
            EXPECT_NEAR(glm::length(v), 1.0f, 1e-5f);
        }
    }
}
