#include "bake/normal_image.h"

#include "bake/normal_encoding.h"
#include "core/error.h"
#include "core/parallel.h"

#include <algorithm>
#include <atomic>
#include <cmath>

namespace relief {

Image normalize_vectors(const Image& v, Image* lengths, int nthreads) {
    if (v.channels != 3) throw Error("normalize_vectors: needs 3 channels", ErrorKind::Internal);
    Image out(v.width, v.height, 3);
    out.attributes = v.attributes;
    if (lengths) *lengths = Image(v.width, v.height, 1);
    const std::size_t n = static_cast<std::size_t>(v.width) * v.height;
    parallel_for(0, static_cast<int64_t>(n), 1 << 14, [&](int64_t b, int64_t e) {
        for (int64_t i = b; i < e; ++i) {
            const float* s = v.pixels.data() + 3 * i;
            float* d = out.pixels.data() + 3 * i;
            const double x = s[0], y = s[1], z = s[2];
            const double l = std::sqrt(x * x + y * y + z * z);
            if (l > 0.0 && std::isfinite(l)) {
                d[0] = static_cast<float>(x / l);
                d[1] = static_cast<float>(y / l);
                d[2] = static_cast<float>(z / l);
            } else {
                d[0] = 0.0f;
                d[1] = 0.0f;
                d[2] = 1.0f;
            }
            if (lengths) lengths->pixels[i] = static_cast<float>(std::isfinite(l) ? std::min(l, 1.0) : 0.0);
        }
    }, nthreads);
    return out;
}

Image encode_normal_image(const Image& normals, NormalEncoding encoding, NormalSpace space, GreenConvention green,
                          TangentFrame frame, bool pad_to_three, int64_t* clamped, int nthreads) {
    if (normals.channels != 3) throw Error("encode_normal_image: needs 3 channels", ErrorKind::Internal);
    const bool tangent = space == NormalSpace::Tangent;
    const int used = encoding_channels(encoding);
    const int nc = (used == 2 && pad_to_three) ? 3 : used;
    const bool hemisphere = encoding_is_hemispherical(encoding, tangent);
    Image out(normals.width, normals.height, nc);
    std::atomic<int64_t> below{0};
    const std::size_t n = static_cast<std::size_t>(normals.width) * normals.height;
    parallel_for(0, static_cast<int64_t>(n), 1 << 14, [&](int64_t b, int64_t e) {
        int64_t count = 0;
        float tmp[3];
        for (int64_t i = b; i < e; ++i) {
            const float* s = normals.pixels.data() + 3 * i;
            Vec3 v(s[0], s[1], s[2]);
            if (hemisphere && v.z < 0.0f) ++count;
            if (tangent) v = apply_green(green, v);
            encode_normal(encoding, tangent, v, tmp);
            float* d = out.pixels.data() + nc * i;
            for (int c = 0; c < used; ++c) d[c] = tmp[c];
            for (int c = used; c < nc; ++c) d[c] = 0.0f;
        }
        below += count;
    }, nthreads);
    if (clamped) *clamped = below.load();
    NormalMapInfo info;
    info.space = space;
    info.frame = frame;
    info.green = green;
    info.encoding = encoding;
    set_normal_map_info(out, info);
    return out;
}

Image append_channels(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height)
        throw Error("append_channels: the images differ in size", ErrorKind::Internal);
    Image out(a.width, a.height, a.channels + b.channels);
    out.attributes = a.attributes;
    const std::size_t n = static_cast<std::size_t>(a.width) * a.height;
    for (std::size_t i = 0; i < n; ++i) {
        float* d = out.pixels.data() + i * out.channels;
        std::copy_n(a.pixels.data() + i * a.channels, a.channels, d);
        std::copy_n(b.pixels.data() + i * b.channels, b.channels, d + a.channels);
    }
    return out;
}

}  // namespace relief
