#include <fmt/format.h>

#include "shade/compare.h"

#include "core/error.h"
#include "core/math.h"

#include <cmath>
#include <limits>

namespace relief {
namespace {

void check_same_shape(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height)
        throw Error(fmt::format("images differ in size: {}x{} vs {}x{}", a.width, a.height, b.width, b.height),
                    ErrorKind::Usage);
    if (a.channels != b.channels)
        throw Error(fmt::format("images differ in channel count: {} vs {}", a.channels, b.channels), ErrorKind::Usage);
}

}  // namespace

namespace {
// Same non-finite value: both NaN, or the same infinity.
bool same_nonfinite(float a, float b) { return (std::isnan(a) && std::isnan(b)) || (std::isinf(a) && a == b); }
}  // namespace

CompareResult compare_images(const Image& a, const Image& b, const CompareOptions& o) {
    check_same_shape(a, b);
    const int nc = o.all_channels ? a.channels : std::min(3, a.channels);
    CompareResult r;
    double se = 0, ref2 = 0, abs_sum = 0;
    int64_t finite_pairs = 0;
    // Row sums first, then a fixed-order total: the result does not depend on anything
    // but the pixels.
    for (int y = 0; y < a.height; ++y) {
        double row_se = 0, row_ref = 0, row_abs = 0;
        for (int x = 0; x < a.width; ++x) {
            const float* pa = a.texel(x, y);
            const float* pb = b.texel(x, y);
            for (int c = 0; c < nc; ++c) {
                const bool fa = std::isfinite(pa[c]), fb = std::isfinite(pb[c]);
                if (!fa || !fb) {
                    r.nonfinite_a += !fa;
                    r.nonfinite_b += !fb;
                    if (!fa && !fb && same_nonfinite(pa[c], pb[c])) {
                        ++r.nonfinite_matched;
                    } else {
                        if (r.nonfinite_mismatched++ == 0) {
                            r.nonfinite_x = x;
                            r.nonfinite_y = y;
                        }
                    }
                    continue;
                }
                ++finite_pairs;
                const double d = static_cast<double>(pa[c]) - pb[c];
                const double ad = std::abs(d);
                row_se += d * d;
                row_ref += static_cast<double>(pb[c]) * pb[c];
                row_abs += ad;
                if (ad > o.threshold) ++r.differing;
                if (ad > r.max_abs) {
                    r.max_abs = ad;
                    r.max_x = x;
                    r.max_y = y;
                }
            }
        }
        se += row_se;
        ref2 += row_ref;
        abs_sum += row_abs;
    }
    r.values = finite_pairs;
    r.mse = r.values ? se / static_cast<double>(r.values) : 0.0;
    r.mean_abs = r.values ? abs_sum / static_cast<double>(r.values) : 0.0;
    r.nmse = ref2 > 0 ? se / ref2 : (se > 0 ? std::numeric_limits<double>::infinity() : 0.0);
    r.psnr_db = r.mse > 0 ? 10.0 * std::log10(1.0 / r.mse) : std::numeric_limits<double>::infinity();
    return r;
}

void compare_normals(const Image& a, const Image& b, CompareResult& r) {
    check_same_shape(a, b);
    if (a.channels < 3) throw Error("compare_normals: needs 3-channel decoded normals", ErrorKind::Internal);
    double sum = 0, mx = 0;
    int64_t n = 0;
    for (int y = 0; y < a.height; ++y) {
        double row = 0;
        for (int x = 0; x < a.width; ++x) {
            const float* pa = a.texel(x, y);
            const float* pb = b.texel(x, y);
            const DVec3 va(pa[0], pa[1], pa[2]), vb(pb[0], pb[1], pb[2]);
            if (!is_finite(Vec3(va)) || !is_finite(Vec3(vb))) continue;
            const double ang = angle_deg(va, vb);
            row += ang;
            mx = std::max(mx, ang);
            ++n;
        }
        sum += row;
    }
    r.angles = true;
    r.mean_angle_deg = sum / static_cast<double>(std::max<int64_t>(1, n));
    r.max_angle_deg = mx;
}

Image difference_image(const Image& a, const Image& b, double scale) {
    check_same_shape(a, b);
    Image d(a.width, a.height, 3);
    const int nc = std::min(3, a.channels);
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x)
            for (int c = 0; c < 3; ++c) {
                const int src = std::min(c, nc - 1);
                d.at(x, y, c) = static_cast<float>(std::abs(static_cast<double>(a.at(x, y, src)) - b.at(x, y, src)) * scale);
            }
    return d;
}

double nmse_rgb(const Image& a, const Image& reference) { return compare_images(a, reference).nmse; }

}  // namespace relief
