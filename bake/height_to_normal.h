#pragma once
// Height map -> tangent-space normal map, with the filters artists know (central
// differences, Sobel, Scharr) and a multi-scale blend, and explicit edge handling.
// docs/maps.md ("Height to normal") has the exact kernels and the measured accuracy.
//
// With h = scale_texels * value (height in texels), gx = dh/dx along +u (image right) and
// gv = dh/dv along +v (image up, i.e. minus the derivative down the rows), the normal is
//   n = normalize(-gx, -gv, 1).
// x-derivative kernels (the y kernel is the transpose), taps at texel offsets:
//   central     [-1 0 1] / 2
//   sobel       [-1 0 1; -2 0 2; -1 0 1] / 8
//   scharr      [-3 0 3; -10 0 10; -3 0 3] / 32
//   multiscale  (4 S1 + 2 S2 + S4) / 7, where S_s is the Sobel kernel with its taps s texels
//               apart, divided by 8 s (so every S_s, and the blend, is exact on a plane)
// Edges (what a tap outside the image reads):
//   periodic  the image repeats (texture REPEAT addressing)
//   clamp     the surface is extended by point reflection through the edge texel,
//             h(-i) = 2 h(0) - h(i): every kernel then reduces to one-sided differences at
//             the border and a plane (linear ramp) gives its exact normal up to the edge
//   mirror    mirrored repeat (GL_MIRRORED_REPEAT): h(-1) = h(0), h(-2) = h(1), ...; the
//             right normal for a map that is tiled mirrored
#include "core/image.h"

#include <optional>
#include <string>
#include <string_view>

namespace relief {

enum class HeightFilter { CentralDifference, Sobel, Scharr, MultiScale };
enum class WrapMode { Periodic, Clamp, Mirror };
/// CLI spellings: "central", "sobel", "scharr", "multiscale"; "periodic", "clamp", "mirror".
std::string_view to_string(HeightFilter f);
std::string_view to_string(WrapMode w);
std::optional<HeightFilter> parse_height_filter(std::string_view s);
std::optional<WrapMode> parse_wrap_mode(std::string_view s);
/// The valid spellings, comma separated, for "unknown name" messages.
std::string height_filter_names();
std::string wrap_mode_names();
/// Every filter / wrap mode, in declaration order (for tests and benchmarks).
inline constexpr HeightFilter kAllHeightFilters[] = {HeightFilter::CentralDifference, HeightFilter::Sobel,
                                                     HeightFilter::Scharr, HeightFilter::MultiScale};
inline constexpr WrapMode kAllWrapModes[] = {WrapMode::Periodic, WrapMode::Clamp, WrapMode::Mirror};

struct HeightToNormalOptions {
    /// Height in texels of a stored value of 1.0: slope = scale * dvalue / dtexel.
    /// (For a map covering W world units across `width` texels with value 1 = H world
    /// units, scale = H * width / W.) Negative values invert the relief; it must be
    /// finite with |scale| <= 1e30.
    double scale_texels = 1.0;
    HeightFilter filter = HeightFilter::Sobel;
    WrapMode wrap = WrapMode::Clamp;
    int channel = 0;  ///< which channel of the height image holds the height
    /// Output size in texels, 1..16384 per side; 0 = the height map's own. Another size is
    /// resampled (bake/height_resample.h) per axis where it was measured most accurate: the
    /// heights are enlarged and differentiated at the larger size, and those slopes are
    /// shrunk. scale_texels stays the height of a 1.0 in texels of the SOURCE, so the
    /// surface's slopes are kept: the filter uses scale_texels * fx along x and
    /// scale_texels * fy along y, fx, fy = max(1, out / source size) (docs/maps.md, "Other
    /// output sizes").
    int width = 0;
    int height = 0;
    int nthreads = 0;
    /// Name used in error messages (the height map's path).
    std::string source = "height map";
};

/// Returns a 3-channel float image of unit tangent-space normals (x right = +u, y up =
/// +v, OpenGL convention), not yet encoded (components in [-1,1]). Computed in double from
/// float heights, so 16-bit and float inputs produce no banding. Bit-identical for any
/// thread count. Throws relief::Error: Usage for an empty image, a channel it does not
/// have, a bad scale or an output size outside 0..16384; Input, naming `source` and the
/// first texel in row order, for a height that is NaN or infinite (or heights so close to
/// FLT_MAX that resampling overflows).
Image height_to_normals(const Image& height, const HeightToNormalOptions& options);

}  // namespace relief
