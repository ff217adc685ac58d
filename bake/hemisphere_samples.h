#pragma once
// Stratified, low-discrepancy ray directions over a hemisphere, cosine-weighted, for the
// ambient-occlusion, bent-normal and thickness rays of a bake (docs/maps.md, "Secondary
// rays"). Everything here is a pure function of its arguments, so a texel's rays depend on
// the texel and never on the thread that casts them.
//
//   points     the first two dimensions of the Sobol sequence (dimension 0 is the van der
//              Corput radical inverse in base 2), a (0, 2)-sequence: any 2^m consecutive
//              points from the start put exactly one point in every elementary interval of
//              area 2^-m, i.e. the set is stratified in every such grid at once
//   scrambling random digit scrambling (an XOR of each coordinate's 32 bits with a random
//              word) keeps that (0, m, 2)-net property and makes the estimate unbiased; the
//              two words come from a hash of (texel x, texel y, sub-sample, ray family)
//   rotation   the strata are squares in the sampler's axes, so the error of a texel
//              depends on how an occluder's horizon lies across them, and the tangent basis
//              turns with the normal: noise would vary in a pattern over a curved surface
//              (four blotches around the torus). A third hashed word turns the disk by a
//              random angle per sub-sample, which keeps the directions cosine-distributed
//              and makes the noise uniform
//   mapping    Shirley and Chiu's concentric square-to-disk map, lifted to the hemisphere
//              (Malley's method, z = sqrt(1 - x^2 - y^2)): density cos(theta) / pi, with
//              little distortion, so the stratification survives the mapping
//   frame      an orthonormal basis around the normal without a branch-induced seam
//              (Duff et al., "Building an Orthonormal Basis, Revisited", JCGT 6(1), 2017)
#include "core/math.h"

#include <array>
#include <cstdint>

namespace relief {

/// SplitMix64's finalizer: a bijective 64-bit mix (Steele, Lea, Flood 2014).
inline uint64_t mix64(uint64_t z) {
    z += 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

/// Which secondary rays a scramble is for: each family gets its own, independent points.
enum class RayFamily : uint32_t { AmbientOcclusion = 1, Thickness = 2 };

/// The scrambling words of one sub-sample of one texel, and its disk rotation (a turn
/// of 2 pi * rotation / 2^32).
struct Scramble {
    uint32_t x = 0, y = 0;
    uint32_t rotation = 0;
};
inline Scramble texel_scramble(int texel_x, int texel_y, int sub_sample, RayFamily family) {
    uint64_t h = mix64(uint32_t(texel_x));
    h = mix64(h ^ uint32_t(texel_y));
    h = mix64(h ^ uint32_t(sub_sample));
    h = mix64(h ^ uint64_t(family));
    return {uint32_t(h), uint32_t(h >> 32), uint32_t(mix64(h))};
}

/// Point i of the scrambled two-dimensional Sobol sequence, in [0, 1)^2.
inline DVec2 sobol_point(uint32_t i, Scramble s) {
    uint32_t a = i;  // dimension 0: bit reversal of i (van der Corput)
    a = (a << 16) | (a >> 16);
    a = ((a & 0x00ff00ffu) << 8) | ((a & 0xff00ff00u) >> 8);
    a = ((a & 0x0f0f0f0fu) << 4) | ((a & 0xf0f0f0f0u) >> 4);
    a = ((a & 0x33333333u) << 2) | ((a & 0xccccccccu) >> 2);
    a = ((a & 0x55555555u) << 1) | ((a & 0xaaaaaaaau) >> 1);
    uint32_t b = 0;  // dimension 1: direction numbers v_k = v_{k-1} ^ (v_{k-1} >> 1), v_0 = 2^31
    for (uint32_t v = 1u << 31, k = i; k != 0; k >>= 1, v ^= v >> 1)
        if (k & 1u) b ^= v;
    a ^= s.x;
    b ^= s.y;
    constexpr double kScale = 1.0 / 4294967296.0;  // 2^-32; + 0.5: the centre of the 2^-32 cell
    return DVec2((double(a) + 0.5) * kScale, (double(b) + 0.5) * kScale);
}

/// Shirley-Chiu concentric map of [0, 1)^2 onto the unit disk, turned by `turn` (cos, sin),
/// then up to the hemisphere z >= 0: a direction with density cos(theta) / pi about +z.
inline DVec3 cosine_hemisphere(const DVec2& u, const DVec2& turn = DVec2(1.0, 0.0)) {
    const double a = 2.0 * u.x - 1.0, b = 2.0 * u.y - 1.0;
    double r, phi;
    if (a == 0.0 && b == 0.0) return DVec3(0, 0, 1);
    if (std::abs(a) > std::abs(b)) {
        r = a;
        phi = (kPi / 4.0) * (b / a);
    } else {
        r = b;
        phi = kPi / 2.0 - (kPi / 4.0) * (a / b);
    }
    const double c = std::cos(phi), s = std::sin(phi);
    const double x = r * (c * turn.x - s * turn.y), y = r * (s * turn.x + c * turn.y);
    return DVec3(x, y, std::sqrt(std::max(0.0, 1.0 - r * r)));
}

/// (cos, sin) of a Scramble's rotation.
inline DVec2 disk_turn(const Scramble& s) {
    const double a = 2.0 * kPi * (double(s.rotation) / 4294967296.0);
    return DVec2(std::cos(a), std::sin(a));
}

/// Tangent and bitangent completing unit n to a right-handed orthonormal basis.
inline std::array<DVec3, 2> orthonormal_basis(const DVec3& n) {
    const double sign = std::copysign(1.0, n.z);
    const double a = -1.0 / (sign + n.z);
    const double b = n.x * n.y * a;
    return {DVec3(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x), DVec3(b, sign + n.y * n.y * a, -n.y)};
}

}  // namespace relief
