// Height map -> tangent-space normals. Kernels: central differences; Sobel and Scharr
// (anchors-methods.md section 7, "Height -> normal derivative kernels": Sobel / 8,
// Scharr as OpenCV's FILTER_SCHARR / 32); the multi-scale blend is relief's own (defined
// in the header and docs/maps.md). The normal of a height field z = h(u, v) is
// normalize(-dh/du, -dh/dv, 1) (anchors-methods.md section 7, "Height field in tangent
// space"). All arithmetic is in double on the float heights, so 16-bit and float inputs
// keep their full precision.
#include "bake/height_to_normal.h"

#include "bake/height_resample.h"
#include "bake/ray_bake.h"

#include "core/error.h"
#include "core/math.h"
#include "core/parallel.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

namespace relief {
namespace {

constexpr std::array<std::pair<HeightFilter, std::string_view>, 4> kFilterNames{{
    {HeightFilter::CentralDifference, "central"},
    {HeightFilter::Sobel, "sobel"},
    {HeightFilter::Scharr, "scharr"},
    {HeightFilter::MultiScale, "multiscale"},
}};
constexpr std::array<std::pair<WrapMode, std::string_view>, 3> kWrapNames{{
    {WrapMode::Periodic, "periodic"},
    {WrapMode::Clamp, "clamp"},
    {WrapMode::Mirror, "mirror"},
}};

template <class Table>
std::string join_names(const Table& t) {
    std::string s;
    for (const auto& [v, name] : t) {
        if (!s.empty()) s += ", ";
        s += name;
    }
    return s;
}

// Largest tap offset of each filter: the width of the border band that needs wrapping.
int filter_reach(HeightFilter f) { return f == HeightFilter::MultiScale ? 4 : 1; }

// Reads heights (one channel of an interleaved float image) at any integer position,
// applying the edge rule outside the image.
class HeightSampler {
public:
    HeightSampler(const Image& img, int channel, WrapMode wrap)
        : m_base(img.pixels.data() + channel), m_w(img.width), m_h(img.height),
          m_stride(img.channels), m_wrap(wrap) {}

    double inside(int x, int y) const {
        return m_base[(static_cast<std::size_t>(y) * m_w + x) * m_stride];
    }

    double get(int x, int y) const {
        if (x >= 0 && x < m_w && y >= 0 && y < m_h) return inside(x, y);
        if (m_wrap == WrapMode::Clamp) {
            // Point reflection, separably: rows first (clamp_row), then columns.
            if (y < 0) return 2.0 * clamp_row(x, 0) - clamp_row(x, std::min(-y, m_h - 1));
            if (y >= m_h) return 2.0 * clamp_row(x, m_h - 1) - clamp_row(x, std::max(2 * (m_h - 1) - y, 0));
            return clamp_row(x, y);
        }
        return inside(wrap_index(x, m_w), wrap_index(y, m_h));
    }

private:
    double clamp_row(int x, int y) const {
        if (x < 0) return 2.0 * inside(0, y) - inside(std::min(-x, m_w - 1), y);
        if (x >= m_w) return 2.0 * inside(m_w - 1, y) - inside(std::max(2 * (m_w - 1) - x, 0), y);
        return inside(x, y);
    }
    int wrap_index(int i, int n) const {
        if (m_wrap == WrapMode::Periodic) return ((i % n) + n) % n;
        const int m = ((i % (2 * n)) + 2 * n) % (2 * n);  // mirrored repeat, period 2n
        return m < n ? m : 2 * n - 1 - m;
    }

    const float* m_base;
    int m_w, m_h, m_stride;
    WrapMode m_wrap;
};

// Sobel-type 3x3 derivative with taps `s` apart and cross weights (a, b, a):
// returns (dh/dx, dh/drow) in height units per texel.
template <class H>
inline DVec2 sobel_type(const H& h, int s, double a, double b) {
    const double norm = 1.0 / (2.0 * (2.0 * a + b) * s);
    const double gx = a * (h(s, -s) - h(-s, -s)) + b * (h(s, 0) - h(-s, 0)) + a * (h(s, s) - h(-s, s));
    const double gy = a * (h(-s, s) - h(-s, -s)) + b * (h(0, s) - h(0, -s)) + a * (h(s, s) - h(s, -s));
    return DVec2(gx * norm, gy * norm);
}

template <class H>
inline DVec2 gradient(HeightFilter f, const H& h) {
    switch (f) {
        case HeightFilter::CentralDifference:
            return DVec2(0.5 * (h(1, 0) - h(-1, 0)), 0.5 * (h(0, 1) - h(0, -1)));
        case HeightFilter::Sobel: return sobel_type(h, 1, 1.0, 2.0);
        case HeightFilter::Scharr: return sobel_type(h, 1, 3.0, 10.0);
        case HeightFilter::MultiScale:
            return (4.0 * sobel_type(h, 1, 1.0, 2.0) + 2.0 * sobel_type(h, 2, 1.0, 2.0) +
                    sobel_type(h, 4, 1.0, 2.0)) / 7.0;
    }
    return DVec2(0.0);
}

// The normals of `height`'s channel `channel`, with the slopes scale_x * dvalue/dx and
// scale_y * dvalue/drow (height in texels of the source per texel of this image: see
// height_to_normals). With `slopes_only`, a 2-channel image of n.x / n.z and n.y / n.z
// instead (the surface's -dh/du and -dh/dv, dimensionless), for resampling.
Image differentiate(const Image& height, int channel, double scale_x, double scale_y, HeightFilter filter,
                    WrapMode wrap, int nthreads, bool slopes_only = false) {
    const int w = height.width, h = height.height;
    const HeightSampler sampler(height, channel, wrap);
    const int reach = filter_reach(filter);
    Image out(w, h, slopes_only ? 2 : 3);
    parallel_for(0, h, 8, [&](int64_t y0, int64_t y1) {
        for (int y = static_cast<int>(y0); y < static_cast<int>(y1); ++y) {
            const bool row_inside = y >= reach && y < h - reach;
            for (int x = 0; x < w; ++x) {
                DVec2 g;
                if (row_inside && x >= reach && x < w - reach) {
                    g = gradient(filter, [&](int dx, int dy) { return sampler.inside(x + dx, y + dy); });
                } else {
                    g = gradient(filter, [&](int dx, int dy) { return sampler.get(x + dx, y + dy); });
                }
                // +v is up the image, so -dh/dv = +dh/drow.
                const double nx = -scale_x * g.x, ny = scale_y * g.y;
                float* t = out.texel(x, y);
                if (slopes_only) {
                    t[0] = static_cast<float>(nx);
                    t[1] = static_cast<float>(ny);
                    continue;
                }
                // |scale| <= 1e30 * 16384 and |g| <= 2 * FLT_MAX, so |nx|, |ny| < 1e74 and the
                // squares cannot overflow.
                const double len = std::sqrt(nx * nx + ny * ny + 1.0);
                t[0] = static_cast<float>(nx / len);
                t[1] = static_cast<float>(ny / len);
                t[2] = static_cast<float>(1.0 / len);
            }
        }
    }, nthreads);
    return out;
}

}  // namespace

std::string_view to_string(HeightFilter f) {
    for (const auto& [v, name] : kFilterNames)
        if (v == f) return name;
    return "?";
}
std::string_view to_string(WrapMode w) {
    for (const auto& [v, name] : kWrapNames)
        if (v == w) return name;
    return "?";
}
std::optional<HeightFilter> parse_height_filter(std::string_view s) {
    for (const auto& [v, name] : kFilterNames)
        if (name == s) return v;
    return std::nullopt;
}
std::optional<WrapMode> parse_wrap_mode(std::string_view s) {
    for (const auto& [v, name] : kWrapNames)
        if (name == s) return v;
    return std::nullopt;
}
std::string height_filter_names() { return join_names(kFilterNames); }
std::string wrap_mode_names() { return join_names(kWrapNames); }

Image height_to_normals(const Image& height, const HeightToNormalOptions& o) {
    if (height.empty() || height.pixels.size() != static_cast<std::size_t>(height.width) * height.height * height.channels)
        throw Error(fmt::format("{}: height image is empty or inconsistent ({}x{}, {} channels)", o.source,
                                height.width, height.height, height.channels),
                    ErrorKind::Usage);
    if (o.channel < 0 || o.channel >= height.channels)
        throw Error(fmt::format("{}: height channel {} requested, but the image has {} channel{} (0..{})",
                                o.source, o.channel, height.channels, height.channels == 1 ? "" : "s",
                                height.channels - 1),
                    ErrorKind::Usage);
    if (!std::isfinite(o.scale_texels) || std::abs(o.scale_texels) > 1e30)
        throw Error(fmt::format("{}: height scale {} is not a finite value within +-1e30 texels", o.source,
                                o.scale_texels),
                    ErrorKind::Usage);
    if (o.width < 0 || o.height < 0 || o.width > kMaxBakeSide || o.height > kMaxBakeSide)
        throw Error(fmt::format("{}: output size {}x{} is outside 1..{} (0 = the height map's own)", o.source,
                                o.width, o.height, kMaxBakeSide),
                    ErrorKind::Usage);

    const int w = height.width, h = height.height;
    // First non-finite height in row order: each row records its first bad column, then the
    // rows are searched in order, so the texel named does not depend on thread count.
    std::vector<int> bad_x(static_cast<std::size_t>(h), -1);
    parallel_for(0, h, 64, [&](int64_t y0, int64_t y1) {
        for (int64_t y = y0; y < y1; ++y)
            for (int x = 0; x < w; ++x)
                if (!std::isfinite(height.at(x, static_cast<int>(y), o.channel))) {
                    bad_x[static_cast<std::size_t>(y)] = x;
                    break;
                }
    }, o.nthreads);
    for (int y = 0; y < h; ++y) {
        const int x = bad_x[static_cast<std::size_t>(y)];
        if (x < 0) continue;
        const float v = height.at(x, y, o.channel);
        throw Error(fmt::format("{}: height at texel ({}, {}) (channel {}) is {}", o.source, x, y, o.channel,
                                std::isnan(v) ? "NaN" : "infinite"));
    }

    const int out_w = o.width > 0 ? o.width : w, out_h = o.height > 0 ? o.height : h;
    if (out_w == w && out_h == h)
        return differentiate(height, o.channel, o.scale_texels, o.scale_texels, o.filter, o.wrap, o.nthreads);

    // Another size. Where to resample was measured (tests/height_to_normal_test.cpp,
    // HeightToNormal.OtherSizes*, docs/maps.md "Other output sizes"): on analytic fields,
    // resampling the heights and differentiating at the output size is 4x more accurate
    // than resampling the source-size normals when enlarging (the derivative filter's bias
    // shrinks with the finer texel), and 4x less accurate when shrinking (it grows with the
    // coarser one), where resampling the source-size slopes is best (slightly ahead of
    // resampled, renormalized normals: slopes are linear in the heights, so resampling them
    // is exactly the derivative of the prefiltered surface). So, per axis: heights are
    // enlarged to max(w, W) x max(h, H) and differentiated there, and the slopes are then
    // shrunk to W x H. Catmull-Rom is exact on linear ramps, so neither step loses slope.
    // The scale is in texels of the source: one texel of the intermediate grid is w / wi
    // source texels along x, so slopes per texel there are multiplied by wi / w (y alike).
    const int wi = std::max(w, out_w), hi = std::max(h, out_h);
    Image single(w, h, 1);
    for (std::size_t i = 0; i < single.pixels.size(); ++i)
        single.pixels[i] = height.pixels[i * static_cast<std::size_t>(height.channels) + o.channel];
    const Image heights = resample_image(single, wi, hi, o.wrap, o.nthreads);
    for (float v : heights.pixels)
        if (!std::isfinite(v))
            throw Error(fmt::format("{}: heights this close to the float range overflow when resampled to {}x{}",
                                    o.source, wi, hi));
    const double sx = o.scale_texels * wi / w, sy = o.scale_texels * hi / h;
    if (wi == out_w && hi == out_h) return differentiate(heights, 0, sx, sy, o.filter, o.wrap, o.nthreads);

    const Image slopes = differentiate(heights, 0, sx, sy, o.filter, o.wrap, o.nthreads, true);
    for (float v : slopes.pixels)
        if (!std::isfinite(v))
            throw Error(fmt::format("{}: slopes beyond the float range (scale {}) cannot be resampled", o.source,
                                    o.scale_texels),
                        ErrorKind::Usage);
    const Image shrunk = resample_image(slopes, out_w, out_h, o.wrap, o.nthreads, OddChannels{0, 1});
    Image out(out_w, out_h, 3);
    for (std::size_t t = 0; t < static_cast<std::size_t>(out_w) * out_h; ++t) {
        const double nx = shrunk.pixels[2 * t], ny = shrunk.pixels[2 * t + 1];
        const double len = std::sqrt(nx * nx + ny * ny + 1.0);  // |n| < FLT_MAX * 1.5: no overflow
        out.pixels[3 * t] = static_cast<float>(nx / len);
        out.pixels[3 * t + 1] = static_cast<float>(ny / len);
        out.pixels[3 * t + 2] = static_cast<float>(1.0 / len);
    }
    return out;
}

}  // namespace relief
