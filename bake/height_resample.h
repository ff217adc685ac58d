#pragma once
// Resampling a map to another size with OpenImageIO, honouring the height-map edge rules
// (WrapMode), so that a periodic map stays seamless. Used by height_to_normals for an output
// size other than the height map's own (docs/maps.md, "Other output sizes").
#include "bake/height_to_normal.h"
#include "core/image.h"

#include <optional>
#include <string_view>
#include <vector>

namespace relief {

/// The reconstruction filter and its width in texels of the finer of the two grids (OIIO's
/// Catmull-Rom: interpolating, and exact on linear and quadratic ramps, so resampled heights
/// keep their slopes; the filter is widened to the source footprint when shrinking, so it
/// also prefilters).
inline constexpr const char* kResampleFilter = "catmull-rom";
inline constexpr float kResampleFilterWidth = 4.0f;

/// Channels that hold a derivative along x or y: a mirrored copy (WrapMode::Mirror) of the
/// image negates them across the mirror line (-1 = none).
struct OddChannels {
    int along_x = -1;
    int along_y = -1;
};

/// Returns `img` (every channel) resampled to width x height, texel centres mapped onto
/// texel centres of the same [0,1]^2 square (x_out + 0.5 = (x_in + 0.5) * width / img.width).
/// Outside the image the filter reads what the edge rule `wrap` defines (as the derivative
/// filters do: periodic repeat, point reflection for clamp, mirrored repeat): the image is
/// padded by that rule before OIIO resamples it, so no texel sees OIIO's own edge handling;
/// `odd` names derivative channels, whose mirrored copies change sign.
/// Deterministic for any thread count. Throws relief::Error (Usage) for an empty image or a
/// size outside 1..16384, Internal if OIIO fails.
Image resample_image(const Image& img, int width, int height, WrapMode wrap, int nthreads = 0,
                     OddChannels odd = {});

/// Filters for data maps (relief convert --filter), applied separably along x then y:
///   box      each output texel is the mean of the source over its footprint, a square of
///            max(1, W / w) x max(1, H / h) source texels centred on it, each source texel
///            weighted by the area it shares with the footprint: at an integer factor the
///            plain block mean (a 2x2 mean per MIP level), when enlarging a linear blend of
///            the two nearest source texels
///   lanczos  Lanczos-3, L(t) = sinc(t) sinc(t / 3) for |t| < 3, t in source texels
///            divided by max(1, W / w) (interpolating when enlarging, a prefilter when
///            shrinking); weights normalized to sum 1
enum class ResampleFilter { Box, Lanczos };
std::string_view to_string(ResampleFilter f);
std::optional<ResampleFilter> parse_resample_filter(std::string_view s);

/// Like resample_image (the same texel-centre mapping, edge rules and odd channels), with
/// `filter`, separably: ~(taps along x + taps along y) per texel instead of OpenImageIO
/// warp's taps along x times along y, which for Lanczos-3 at 4:1 is 48 against 576. Sums in
/// double; deterministic for any thread count. Same size: a copy. Throws like resample_image.
Image resample_separable(const Image& img, int width, int height, ResampleFilter filter, WrapMode wrap,
                         int nthreads = 0, OddChannels odd = {});

/// The MIP levels below `top`, each made from the one above it: level k + 1 is level k
/// resampled with `filter` to max(1, floor(w / 2)) x max(1, floor(h / 2)), down to 1 x 1
/// (OpenEXR's ROUND_DOWN level sizes, which TIFF readers expect too). `top` itself is not
/// included; a 1 x 1 top has no levels below it.
std::vector<Image> mip_levels(const Image& top, ResampleFilter filter, WrapMode wrap, int nthreads = 0,
                              OddChannels odd = {});

}  // namespace relief
