#pragma once
// Where a secondary ray (ambient occlusion, thickness) leaving a surface point starts, so
// it neither hits the triangle it leaves (self-intersection, "shadow acne") nor skips a
// surface that is really close. Embree stores the high poly in float and intersects in
// float, so a point computed on a triangle lies on Embree's triangle only up to a few ulps
// of its coordinates: a fixed world-space epsilon is too small for a big model far from
// the origin and too large for a small one near it.
//
// The offset of Waechter and Binder ("A Fast and Robust Method for Avoiding
// Self-Intersection", Ray Tracing Gems, ch. 6, 2019): move the point along the geometric
// normal by kOffsetUlps units in the last place of each coordinate (integer arithmetic on
// the float's bits), i.e. by about kOffsetUlps * 2^-23 = 3.1e-5 of the coordinate's
// magnitude; coordinates closer to 0 than kOffsetOrigin, where ulps become tiny, move by
// the fixed kOffsetFloat * n instead (1.5e-5 world units). The ray then starts at t = 0.
// docs/maps.md gives the figures.
#include "core/math.h"

#include <bit>
#include <cstdint>

namespace relief {

inline constexpr float kOffsetOrigin = 1.0f / 32.0f;
inline constexpr float kOffsetFloat = 1.0f / 65536.0f;
inline constexpr float kOffsetUlps = 256.0f;

/// p moved off its surface along the unit geometric normal n (to the side n points to).
inline Vec3 offset_ray_origin(const Vec3& p, const Vec3& n) {
    Vec3 out;
    for (int a = 0; a < 3; ++a) {
        const int32_t of = static_cast<int32_t>(kOffsetUlps * n[a]);
        const int32_t bits = std::bit_cast<int32_t>(p[a]);
        const float moved = std::bit_cast<float>(bits + (p[a] < 0.0f ? -of : of));
        out[a] = std::abs(p[a]) < kOffsetOrigin ? p[a] + kOffsetFloat * n[a] : moved;
    }
    return out;
}

}  // namespace relief
