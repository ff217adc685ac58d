#include <fmt/format.h>  // before any OpenImageIO header (debian-deps.md, trap D)

#include "bake/padding.h"

#include "core/error.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace relief {

std::string_view to_string(PaddingMethod m) {
    switch (m) {
        case PaddingMethod::Extend: return "extend";
        case PaddingMethod::PushPull: return "pushpull";
    }
    return "?";
}
std::optional<PaddingMethod> parse_padding_method(std::string_view s) {
    for (PaddingMethod m : all_padding_methods())
        if (to_string(m) == s) return m;
    return std::nullopt;
}
std::vector<PaddingMethod> all_padding_methods() { return {PaddingMethod::Extend, PaddingMethod::PushPull}; }

namespace {

constexpr int kDx[8] = {-1, 0, 1, -1, 1, -1, 0, 1};
constexpr int kDy[8] = {-1, -1, -1, 0, 0, 1, 1, 1};

void renormalize(float* px, int n) {
    double l2 = 0;
    for (int c = 0; c < n; ++c) l2 += double(px[c]) * px[c];
    if (l2 > 0 && std::isfinite(l2)) {
        const double inv = 1.0 / std::sqrt(l2);
        for (int c = 0; c < n; ++c) px[c] = static_cast<float>(px[c] * inv);
    }
}

// Chebyshev ring index of every texel: 0 known, k >= 1 the ring, INT_MAX unreachable within
// `limit` rings. Breadth-first from the known texels, rings in row-major order inside.
std::vector<int32_t> ring_distance(int w, int h, const std::vector<uint8_t>& known, int limit,
                                   std::vector<std::vector<int32_t>>* rings) {
    const int32_t kFar = std::numeric_limits<int32_t>::max();
    std::vector<int32_t> dist(std::size_t(w) * h, kFar);
    std::vector<int32_t> frontier, next;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (known[std::size_t(y) * w + x]) dist[std::size_t(y) * w + x] = 0;
    // Ring 1: unknown texels with a known neighbour.
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const std::size_t i = std::size_t(y) * w + x;
            if (dist[i] == 0) continue;
            for (int k = 0; k < 8; ++k) {
                const int nx = x + kDx[k], ny = y + kDy[k];
                if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
                if (dist[std::size_t(ny) * w + nx] == 0) {
                    frontier.push_back(static_cast<int32_t>(i));
                    break;
                }
            }
        }
    for (int32_t i : frontier) dist[i] = 1;
    int ring = 1;
    while (!frontier.empty() && (limit < 0 || ring <= limit)) {
        if (rings) rings->push_back(frontier);
        next.clear();
        for (int32_t i : frontier) {
            const int x = i % w, y = i / w;
            for (int k = 0; k < 8; ++k) {
                const int nx = x + kDx[k], ny = y + kDy[k];
                if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
                const std::size_t j = std::size_t(ny) * w + nx;
                if (dist[j] == kFar) {
                    dist[j] = ring + 1;
                    next.push_back(static_cast<int32_t>(j));
                }
            }
        }
        std::sort(next.begin(), next.end());  // row-major order: deterministic, cache-friendly
        frontier.swap(next);
        ++ring;
    }
    if (limit >= 0)
        for (auto& d : dist)
            if (d != kFar && d > limit) d = kFar;
    return dist;
}

void extend_one(Image& img, const std::vector<int32_t>& dist, const std::vector<std::vector<int32_t>>& rings,
                int unit_channels, bool nearest) {
    const int w = img.width, h = img.height, nc = img.channels;
    std::vector<float> values;
    std::vector<double> sum(nc);
    for (std::size_t r = 0; r < rings.size(); ++r) {
        const int32_t ring = static_cast<int32_t>(r + 1);
        const auto& texels = rings[r];
        values.assign(texels.size() * nc, 0.0f);
        for (std::size_t t = 0; t < texels.size(); ++t) {
            const int x = texels[t] % w, y = texels[t] / w;
            std::fill(sum.begin(), sum.end(), 0.0);
            int count = 0;
            for (int k = 0; k < 8; ++k) {
                const int nx = x + kDx[k], ny = y + kDy[k];
                if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
                if (dist[std::size_t(ny) * w + nx] >= ring) continue;  // only from inner rings
                const float* p = img.texel(nx, ny);
                for (int c = 0; c < nc; ++c) sum[c] += p[c];
                ++count;
                if (nearest) break;  // the first inner neighbour, unblended
            }
            for (int c = 0; c < nc; ++c) values[t * nc + c] = static_cast<float>(sum[c] / std::max(1, count));
            if (unit_channels > 0) renormalize(&values[t * nc], std::min(unit_channels, nc));
        }
        for (std::size_t t = 0; t < texels.size(); ++t) {
            float* p = img.pixels.data() + std::size_t(texels[t]) * nc;
            for (int c = 0; c < nc; ++c) p[c] = values[t * nc + c];
        }
    }
}

int64_t pushpull_one(Image& img, const std::vector<uint8_t>& known, const std::vector<int32_t>& dist,
                     int unit_channels) {
    const int w = img.width, h = img.height, nc = img.channels;
    // The image's channels plus coverage as alpha, premultiplied (0 in holes).
    OIIO::ImageSpec spec(w, h, nc + 1, OIIO::TypeDesc::FLOAT);
    spec.alpha_channel = nc;
    OIIO::ImageBuf src(spec);
    std::vector<float> buf(std::size_t(w) * h * (nc + 1), 0.0f);
    for (std::size_t i = 0; i < std::size_t(w) * h; ++i) {
        if (!known[i]) continue;
        for (int c = 0; c < nc; ++c) buf[i * (nc + 1) + c] = img.pixels[i * nc + c];
        buf[i * (nc + 1) + nc] = 1.0f;
    }
    src.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, buf.data());
    OIIO::ImageBuf dst;
    if (!OIIO::ImageBufAlgo::fillholes_pushpull(dst, src))
        throw Error("padding: fillholes_pushpull failed: " + dst.geterror(), ErrorKind::Internal);
    dst.get_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, buf.data());
    int64_t filled = 0;
    const int32_t kFar = std::numeric_limits<int32_t>::max();
    for (std::size_t i = 0; i < std::size_t(w) * h; ++i) {
        if (known[i] || dist[i] == kFar) continue;
        const float a = buf[i * (nc + 1) + nc];
        float* p = img.pixels.data() + i * nc;
        for (int c = 0; c < nc; ++c) p[c] = a > 0 ? buf[i * (nc + 1) + c] / a : 0.0f;
        if (unit_channels > 0) renormalize(p, std::min(unit_channels, nc));
        ++filled;
    }
    return filled;
}

}  // namespace

int64_t pad_images(const std::vector<PadTarget>& targets, const std::vector<uint8_t>& known,
                   const PaddingOptions& options) {
    if (targets.empty()) return 0;
    const int w = targets[0].image->width, h = targets[0].image->height;
    for (const PadTarget& t : targets)
        if (t.image->width != w || t.image->height != h || known.size() != std::size_t(w) * h)
            throw Error(fmt::format("pad_images: {}x{} image with a mask of {} entries for {}x{}", t.image->width,
                                    t.image->height, known.size(), w, h),
                        ErrorKind::Internal);
    if (w <= 0 || h <= 0 || options.radius_px == 0) return 0;
    bool any_known = false, any_unknown = false;
    for (uint8_t k : known) (k ? any_known : any_unknown) = true;
    if (!any_known || !any_unknown) return 0;
    std::vector<std::vector<int32_t>> rings;
    const bool extend = options.method == PaddingMethod::Extend;
    const bool any_nearest = std::any_of(targets.begin(), targets.end(), [](const PadTarget& t) { return t.nearest; });
    const std::vector<int32_t> dist =
        ring_distance(w, h, known, options.radius_px, extend || any_nearest ? &rings : nullptr);
    int64_t filled = 0;
    for (const PadTarget& t : targets) {
        if (extend || t.nearest) {
            filled = 0;
            for (const auto& r : rings) filled += static_cast<int64_t>(r.size());
            extend_one(*t.image, dist, rings, t.unit_channels, t.nearest);
        } else {
            filled = pushpull_one(*t.image, known, dist, t.unit_channels);
        }
    }
    return filled;
}

int64_t pad_image(Image& image, const std::vector<uint8_t>& known, const PaddingOptions& options) {
    if (known.size() != std::size_t(image.width) * image.height)
        throw Error(fmt::format("pad_image: mask has {} entries for a {}x{} image", known.size(), image.width,
                                image.height),
                    ErrorKind::Internal);
    return pad_images({PadTarget{&image, options.unit_channels}}, known, options);
}

}  // namespace relief
