#pragma once
// Padding (edge dilation) of baked maps: texels no island covers, and covered texels whose
// rays missed, take values from the baked texels nearby, so mipmaps and bilinear lookups
// at island borders do not pull in black.
//
//   extend    (default) ring-by-ring dilation: ring k holds the unknown texels whose
//             nearest known texel is k steps away (8-neighbourhood, Chebyshev distance);
//             each gets the mean of its neighbours from rings < k. Values propagate
//             outward from each island, so a texel takes the colour of its nearest island
//             and two islands meet along a one-texel seam instead of being blended over a
//             wide band.
//   pushpull  OpenImageIO's ImageBufAlgo::fillholes_pushpull: smooth, but it averages over
//             ever larger neighbourhoods, so it blends neighbouring islands' values.
// Both are deterministic and independent of thread count.
#include "core/image.h"

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

namespace relief {

enum class PaddingMethod { Extend, PushPull };
std::string_view to_string(PaddingMethod m);
std::optional<PaddingMethod> parse_padding_method(std::string_view s);
std::vector<PaddingMethod> all_padding_methods();

/// radius_px value meaning "fill every hole" (to the next island or the border).
constexpr int kInfinitePadding = -1;

struct PaddingOptions {
    int radius_px = 16;  ///< texels of padding around each island; kInfinitePadding = all; 0 = none
    PaddingMethod method = PaddingMethod::Extend;
    /// Channels [0, unit_channels) hold a unit vector: renormalize them after averaging
    /// (3 for normal maps, 0 for anything else).
    int unit_channels = 0;
};

/// Fills, in place, the texels with known[i] == 0 (i = y * width + x) that lie within the
/// radius of a known texel. Returns the number of texels filled. Throws relief::Error
/// (Internal) if `known` does not have one entry per texel.
int64_t pad_image(Image& image, const std::vector<uint8_t>& known, const PaddingOptions& options);

/// One image of a set padded together, and how many of its leading channels are a unit vector.
struct PadTarget {
    Image* image = nullptr;
    int unit_channels = 0;
    /// Never blend: each padded texel copies one neighbour from an inner ring (the first
    /// in the order up-left, up, up-right, left, right, down-left, down, down-right), i.e.
    /// the value of a nearest island texel, whatever the padding method. For maps whose
    /// values are labels (ids), where a mean of two colours is a colour no island has.
    bool nearest = false;
};

/// Pads several images of the same size with one mask, computing the rings once (what a
/// bake's tangent, object and distance fields need). options.unit_channels is ignored;
/// each target has its own. Returns the texels filled per image.
int64_t pad_images(const std::vector<PadTarget>& targets, const std::vector<uint8_t>& known,
                   const PaddingOptions& options);

}  // namespace relief
