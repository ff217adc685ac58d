#pragma once
// Curvature from a tangent-space normal map alone, as Substance's "curvature from normal
// map": where a baked or painted normal map is all there is, the mean curvature of the
// relief it describes (docs/maps.md, "Curvature from a normal map").
//
// A tangent-space normal n = (x, y, z) (x = +u, y = +v, OpenGL green, unit) of a height
// field h(u, v) is (-h_u, -h_v, 1) / sqrt(1 + |grad h|^2), so its first two components are
// the exact unit-normal field of the graph projected to the plane, and the graph's mean
// curvature is half their divergence:
//   H = (d n_x / du + d n_y / dv) / 2      (1 / texels; > 0 on bumps, < 0 in dents)
// taken with central differences ([-1 0 1] / 2 along u, and along v = up, i.e. minus the
// derivative down the rows). Edges follow bake/height_to_normal.h's wrap modes: periodic,
// clamp (point reflection through the edge texel: one-sided differences at the border),
// mirror.
#include "bake/height_to_normal.h"
#include "bake/map_metadata.h"
#include "core/image.h"

namespace relief {

struct NormalMapCurvatureOptions {
    GreenConvention green = GreenConvention::OpenGL;  ///< of the input (DirectX: y is -v)
    WrapMode wrap = WrapMode::Clamp;
    int nthreads = 0;
};

/// Signed mean curvature, 1 / texels, one channel, from decoded unit tangent-space
/// normals (3 or more channels; the first three are x, y, z: decode an rgb map with
/// decode_normal first). Bit-identical for any thread count. Throws relief::Error
/// (Usage) for an empty image or fewer than 3 channels.
Image normal_map_mean_curvature(const Image& normals, const NormalMapCurvatureOptions& options = {});

/// The curvature map encoding shared with the bake (docs/maps.md): value =
/// 0.5 + 0.5 * clamp(H * scale, -1, 1), so 0.5 is flat, 1 convex and 0 concave at
/// |H| >= 1 / scale (scale in the units H is the inverse of: world units for a bake,
/// texels here). A non-finite H encodes as 0.5.
float encode_curvature(double mean_curvature, double scale);

/// normal_map_mean_curvature encoded with encode_curvature(H, scale_texels), one channel,
/// with relief:kind = curvature and relief:curvature-scale / relief:curvature-units.
Image curvature_map_from_normals(const Image& normals, double scale_texels,
                                 const NormalMapCurvatureOptions& options = {});

}  // namespace relief
