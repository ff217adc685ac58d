#include <fmt/format.h>

#include "bake/normal_map_curvature.h"

#include "core/error.h"
#include "core/parallel.h"

#include <algorithm>
#include <cmath>

namespace relief {

namespace {

// Component c of the normal at column x, row y, with taps outside the image resolved by the
// wrap mode (clamp: point reflection, f(-1) = 2 f(0) - f(1)).
double tap(const Image& n, int x, int y, int c, WrapMode wrap) {
    const int w = n.width, h = n.height;
    auto inside = [](int i, int size, WrapMode m, bool& reflect, int& mirror_of) {
        reflect = false;
        if (i >= 0 && i < size) return i;
        if (m == WrapMode::Periodic) return ((i % size) + size) % size;
        if (m == WrapMode::Mirror) {
            const int period = 2 * size;
            int j = ((i % period) + period) % period;
            return j < size ? j : period - 1 - j;
        }
        reflect = true;  // clamp
        mirror_of = i < 0 ? -i : 2 * (size - 1) - i;
        return i < 0 ? 0 : size - 1;
    };
    bool rx = false, ry = false;
    int mx = 0, my = 0;
    const int ix = inside(x, w, wrap, rx, mx), iy = inside(y, h, wrap, ry, my);
    if (!rx && !ry) return n.at(ix, iy, c);
    // Point reflection through the edge texel (only one tap away from the image is ever
    // asked for; a 1-texel-wide image reflects onto itself).
    const int ox = rx ? std::clamp(mx, 0, w - 1) : ix, oy = ry ? std::clamp(my, 0, h - 1) : iy;
    return 2.0 * n.at(ix, iy, c) - n.at(ox, oy, c);
}

}  // namespace

Image normal_map_mean_curvature(const Image& normals, const NormalMapCurvatureOptions& o) {
    if (normals.empty() || normals.channels < 3)
        throw Error(fmt::format("curvature from a normal map: need a non-empty image of at least 3 channels, got "
                                "{}x{} with {}", normals.width, normals.height, normals.channels),
                    ErrorKind::Usage);
    const int w = normals.width, h = normals.height;
    const double gy = o.green == GreenConvention::DirectX ? -1.0 : 1.0;  // y = +v again
    Image out(w, h, 1);
    parallel_for(0, h, 8, [&](int64_t y0, int64_t y1) {
        for (int y = int(y0); y < int(y1); ++y)
            for (int x = 0; x < w; ++x) {
                const double dxu = 0.5 * (tap(normals, x + 1, y, 0, o.wrap) - tap(normals, x - 1, y, 0, o.wrap));
                // +v is up: the row above minus the row below.
                const double dyv =
                    0.5 * gy * (tap(normals, x, y - 1, 1, o.wrap) - tap(normals, x, y + 1, 1, o.wrap));
                const double hm = 0.5 * (dxu + dyv);
                out.at(x, y) = std::isfinite(hm) ? static_cast<float>(hm) : 0.0f;
            }
    }, o.nthreads);
    return out;
}

float encode_curvature(double mean_curvature, double scale) {
    const double v = mean_curvature * scale;
    if (!std::isfinite(v)) return 0.5f;
    return static_cast<float>(0.5 + 0.5 * std::clamp(v, -1.0, 1.0));
}

Image curvature_map_from_normals(const Image& normals, double scale_texels, const NormalMapCurvatureOptions& o) {
    Image img = normal_map_mean_curvature(normals, o);
    for (float& v : img.pixels) v = encode_curvature(v, scale_texels);
    img.attributes["relief:kind"] = "curvature";
    img.attributes["relief:curvature-scale"] = fmt::format("{:.9g}", scale_texels);
    img.attributes["relief:curvature-units"] = "texels";
    return img;
}

}  // namespace relief
