// Resampling with OpenImageIO under the height-map edge rules.
//
// Why ImageBufAlgo::warp with a scale-and-translate matrix and not ImageBufAlgo::resize:
// OIIO 2.4's resize maps the source's *full* (display) window onto the destination's and
// never reads past the source's full window: texels within the filter radius of the
// border see an edge-clamped source (measured: a linear ramp upsampled 2x with Catmull-Rom
// is exact inside and off by 0.09 texel in the first and last texels; pixels in an overscan
// data window are ignored). Padding only works if the padded source and destination windows
// keep the exact ratio W / w, i.e. a padding that is a multiple of w / gcd(w, W) texels: for
// coprime sizes a whole image on every side (9x the memory at 16384^2). warp takes any
// affine map, so the source is padded by the edge rule (a few texels) and mapped with an
// offset; its filtered_sample widens the filter per axis by max(1, source texels per
// destination texel) -- interpolation when enlarging, a prefilter when shrinking, separately
// along x and y, so non-uniform sizes need nothing special.
#include <fmt/format.h>  // before any OpenImageIO header (debian-deps.md, trap D)

#include "bake/height_resample.h"

#include "bake/ray_bake.h"
#include "core/error.h"
#include "core/parallel.h"

#include <Imath/ImathMatrix.h>
#include <OpenImageIO/filter.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

namespace relief {
namespace {

// Value of channel c at any integer position under the edge rule (the same rules as the
// derivative filters' HeightSampler, for every channel).
class EdgeReader {
public:
    EdgeReader(const Image& img, WrapMode wrap, OddChannels odd) : m_img(img), m_wrap(wrap), m_odd(odd) {}

    float get(int x, int y, int c) const {
        const int w = m_img.width, h = m_img.height;
        if (x >= 0 && x < w && y >= 0 && y < h) return m_img.at(x, y, c);
        if (m_wrap == WrapMode::Clamp) {
            // Point reflection through the edge texel, rows first, then columns.
            if (y < 0) return 2.0f * row(x, 0, c) - row(x, std::min(-y, h - 1), c);
            if (y >= h) return 2.0f * row(x, h - 1, c) - row(x, std::max(2 * (h - 1) - y, 0), c);
            return row(x, y, c);
        }
        if (m_wrap == WrapMode::Periodic) return m_img.at(wrap_index(x, w), wrap_index(y, h), c);
        bool flip_x = false, flip_y = false;
        const float v = m_img.at(mirror_index(x, w, flip_x), mirror_index(y, h, flip_y), c);
        return (c == m_odd.along_x && flip_x) != (c == m_odd.along_y && flip_y) ? -v : v;
    }

private:
    float row(int x, int y, int c) const {
        const int w = m_img.width;
        if (x < 0) return 2.0f * m_img.at(0, y, c) - m_img.at(std::min(-x, w - 1), y, c);
        if (x >= w) return 2.0f * m_img.at(w - 1, y, c) - m_img.at(std::max(2 * (w - 1) - x, 0), y, c);
        return m_img.at(x, y, c);
    }
    static int wrap_index(int i, int n) { return ((i % n) + n) % n; }
    static int mirror_index(int i, int n, bool& flipped) {
        const int m = ((i % (2 * n)) + 2 * n) % (2 * n);  // mirrored repeat, period 2n
        flipped = m >= n;
        return m < n ? m : 2 * n - 1 - m;
    }

    const Image& m_img;
    WrapMode m_wrap;
    OddChannels m_odd;
};

// Texels of padding along one axis: the filter's radius in source texels (OIIO widens it by
// max(1, n_in / n_out)), plus one for the floor/ceil of the footprint and one spare.
int padding_for(int n_in, int n_out, double filter_width = kResampleFilterWidth) {
    const double widen = std::max(1.0, double(n_in) / double(n_out));
    return static_cast<int>(std::ceil(0.5 * filter_width * widen)) + 2;
}

// The image with px texels on the left and right and py on top and bottom, filled by the
// edge rule.
std::vector<float> pad_by_rule(const Image& img, int px, int py, WrapMode wrap, OddChannels odd) {
    const int w = img.width, h = img.height, nc = img.channels;
    const int pw = w + 2 * px, ph = h + 2 * py;
    std::vector<float> padded(static_cast<std::size_t>(pw) * ph * nc);
    const EdgeReader edge(img, wrap, odd);
    for (int y = 0; y < ph; ++y)
        for (int x = 0; x < pw; ++x) {
            float* t = padded.data() + (static_cast<std::size_t>(y) * pw + x) * nc;
            if (x >= px && x < px + w && y >= py && y < py + h) {
                const float* s = img.texel(x - px, y - py);
                std::copy(s, s + nc, t);
            } else {
                for (int c = 0; c < nc; ++c) t[c] = edge.get(x - px, y - py, c);
            }
        }
    return padded;
}

void check_resample_args(const Image& img, int width, int height) {
    if (img.empty() || img.pixels.size() != static_cast<std::size_t>(img.width) * img.height * img.channels)
        throw Error("resample: the image is empty or inconsistent", ErrorKind::Usage);
    if (width < 1 || height < 1 || width > kMaxBakeSide || height > kMaxBakeSide)
        throw Error(fmt::format("resample: size {}x{} is outside 1..{}", width, height, kMaxBakeSide),
                    ErrorKind::Usage);
}

// One axis of a separable resampling: for each output texel the first padded source texel
// it reads and its normalized weights.
struct AxisWeights {
    std::vector<int> first;
    std::vector<int> count;
    std::vector<double> weights;  // count[i] entries from offset[i]
    std::vector<std::size_t> offset;
};

double lanczos3(double t) {
    t = std::abs(t);
    if (t >= 3.0) return 0.0;
    if (t < 1e-12) return 1.0;
    const double a = M_PI * t;
    return 3.0 * std::sin(a) * std::sin(a / 3.0) / (a * a);
}

// Output texel i's centre sits at source position u = (i + 0.5) n_in / n_out (source texel
// j spans [j, j + 1]); `pad` source texels precede the image in the padded buffer.
AxisWeights axis_weights(int n_in, int n_out, int pad, ResampleFilter filter) {
    const double ratio = double(n_in) / double(n_out);
    const double scale = std::max(1.0, ratio);
    const double radius = filter == ResampleFilter::Box ? 0.5 * scale : 3.0 * scale;
    AxisWeights a;
    a.first.resize(n_out);
    a.count.resize(n_out);
    a.offset.resize(n_out);
    for (int i = 0; i < n_out; ++i) {
        const double u = (i + 0.5) * ratio;
        const int j0 = static_cast<int>(std::floor(u - radius)), j1 = static_cast<int>(std::ceil(u + radius)) - 1;
        a.first[i] = j0 + pad;
        a.offset[i] = a.weights.size();
        double sum = 0.0;
        for (int j = j0; j <= j1; ++j) {
            double wgt;
            if (filter == ResampleFilter::Box)  // area of [j, j + 1] inside [u - r, u + r]
                wgt = std::max(0.0, std::min(double(j + 1), u + radius) - std::max(double(j), u - radius));
            else
                wgt = lanczos3((j + 0.5 - u) / scale);
            a.weights.push_back(wgt);
            sum += wgt;
        }
        a.count[i] = j1 - j0 + 1;
        for (int k = 0; k < a.count[i]; ++k) a.weights[a.offset[i] + k] /= sum;
    }
    return a;
}

}  // namespace

std::string_view to_string(ResampleFilter f) { return f == ResampleFilter::Box ? "box" : "lanczos"; }

std::optional<ResampleFilter> parse_resample_filter(std::string_view s) {
    if (s == "box") return ResampleFilter::Box;
    if (s == "lanczos") return ResampleFilter::Lanczos;
    return std::nullopt;
}

Image resample_separable(const Image& img, int width, int height, ResampleFilter filter, WrapMode wrap,
                         int nthreads, OddChannels odd) {
    check_resample_args(img, width, height);
    const int w = img.width, h = img.height, nc = img.channels;
    if (width == w && height == h) return img;
    const double fw = filter == ResampleFilter::Box ? 1.0 : 6.0;
    const int px = padding_for(w, width, fw), py = padding_for(h, height, fw);
    const int pw = w + 2 * px, ph = h + 2 * py;
    const std::vector<float> padded = pad_by_rule(img, px, py, wrap, odd);
    const AxisWeights ax = axis_weights(w, width, px, filter), ay = axis_weights(h, height, py, filter);

    // Along x, only the padded rows some output row reads.
    const int row0 = ay.first.front(), row1 = ay.first.back() + ay.count.back();  // [row0, row1)
    if (row0 < 0 || row1 > ph || ax.first.front() < 0 || ax.first.back() + ax.count.back() > pw)
        throw Error("resample: filter footprint outside the padding", ErrorKind::Internal);
    const int rows = row1 - row0;
    std::vector<float> tmp(static_cast<std::size_t>(rows) * width * nc);
    parallel_for(0, rows, 8, [&](int64_t r0, int64_t r1) {
        std::vector<double> acc(nc);
        for (int r = int(r0); r < int(r1); ++r) {
            const float* src = padded.data() + static_cast<std::size_t>(r + row0) * pw * nc;
            float* dst = tmp.data() + static_cast<std::size_t>(r) * width * nc;
            for (int x = 0; x < width; ++x) {
                std::fill(acc.begin(), acc.end(), 0.0);
                const double* wt = ax.weights.data() + ax.offset[x];
                const float* s = src + static_cast<std::size_t>(ax.first[x]) * nc;
                for (int k = 0; k < ax.count[x]; ++k)
                    for (int c = 0; c < nc; ++c) acc[c] += wt[k] * s[k * nc + c];
                for (int c = 0; c < nc; ++c) dst[x * nc + c] = static_cast<float>(acc[c]);
            }
        }
    }, nthreads);
    Image out(width, height, nc);
    const std::size_t row_len = static_cast<std::size_t>(width) * nc;
    parallel_for(0, height, 4, [&](int64_t y0, int64_t y1) {
        std::vector<double> acc(row_len);
        for (int y = int(y0); y < int(y1); ++y) {
            std::fill(acc.begin(), acc.end(), 0.0);
            const double* wt = ay.weights.data() + ay.offset[y];
            for (int k = 0; k < ay.count[y]; ++k) {
                const float* s = tmp.data() + static_cast<std::size_t>(ay.first[y] + k - row0) * row_len;
                for (std::size_t i = 0; i < row_len; ++i) acc[i] += wt[k] * s[i];
            }
            float* d = out.pixels.data() + static_cast<std::size_t>(y) * row_len;
            for (std::size_t i = 0; i < row_len; ++i) d[i] = static_cast<float>(acc[i]);
        }
    }, nthreads);
    return out;
}

Image resample_image(const Image& img, int width, int height, WrapMode wrap, int nthreads, OddChannels odd) {
    check_resample_args(img, width, height);
    const int w = img.width, h = img.height, nc = img.channels;
    if (width == w && height == h) return img;

    const int px = padding_for(w, width), py = padding_for(h, height);
    const int pw = w + 2 * px, ph = h + 2 * py;
    std::vector<float> padded = pad_by_rule(img, px, py, wrap, odd);

    Image out(width, height, nc);
    OIIO::ImageBuf src(OIIO::ImageSpec(pw, ph, nc, OIIO::TypeDesc::FLOAT), padded.data());
    OIIO::ImageBuf dst(OIIO::ImageSpec(width, height, nc, OIIO::TypeDesc::FLOAT), out.pixels.data());
    // Source (padded) to destination, row-vector convention: x_out = (x_pad - px) * fx.
    const float fx = static_cast<float>(double(width) / w), fy = static_cast<float>(double(height) / h);
    const Imath::M33f m(fx, 0.0f, 0.0f, 0.0f, fy, 0.0f, -px * fx, -py * fy, 1.0f);
    const std::unique_ptr<OIIO::Filter2D, void (*)(OIIO::Filter2D*)> filter(
        OIIO::Filter2D::create(kResampleFilter, kResampleFilterWidth, kResampleFilterWidth), OIIO::Filter2D::destroy);
    if (!filter) throw Error(fmt::format("resample: OpenImageIO has no '{}' filter", kResampleFilter), ErrorKind::Internal);
    // WrapClamp only matters at the padded buffer's edges, beyond every footprint.
    if (!OIIO::ImageBufAlgo::warp(dst, src, m, filter.get(), false, OIIO::ImageBuf::WrapClamp, dst.roi(), nthreads))
        throw Error("resample: OpenImageIO warp failed: " + dst.geterror(), ErrorKind::Internal);
    return out;
}

std::vector<Image> mip_levels(const Image& top, ResampleFilter filter, WrapMode wrap, int nthreads, OddChannels odd) {
    std::vector<Image> levels;
    const Image* above = &top;
    while (above->width > 1 || above->height > 1) {
        levels.push_back(resample_separable(*above, std::max(1, above->width / 2), std::max(1, above->height / 2),
                                            filter, wrap, nthreads, odd));
        above = &levels.back();
    }
    return levels;
}

}  // namespace relief
