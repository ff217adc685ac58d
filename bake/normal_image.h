#pragma once
// Whole images of normals: the vectors of a field renormalized per texel (keeping the
// length they had, which a MIP level's mean loses), and encoded into a map's channels
// (bake/normal_encoding.h per texel). relief convert's encoder; decoding other bakers'
// maps is shade/maps.h's decode_normal_map.
#include "bake/map_metadata.h"
#include "core/image.h"

#include <cstdint>

namespace relief {

/// The unit vectors of a 3-channel field (zero or non-finite texels become (0, 0, 1)).
/// `lengths`, when given, receives each texel's length before, clamped to [0, 1]: for the
/// mean of unit normals over a footprint, 1 where they agree and less where they spread.
Image normalize_vectors(const Image& vectors, Image* lengths = nullptr, int nthreads = 0);

/// Unit normals (3 channels; tangent space in OpenGL green) encoded as `encoding` in
/// `space`, with `green` applied to tangent-space maps. rgb has 3 channels, polar and
/// octahedral 2 (3 with `pad_to_three`: a zero third channel, as the bake writes them
/// outside EXR so that no reader takes the second channel for alpha). Tangent-space polar
/// and octahedral hold the upper hemisphere only: texels with z < 0 are clamped to the
/// horizon and counted in `clamped`. The image carries set_normal_map_info's attributes.
Image encode_normal_image(const Image& normals, NormalEncoding encoding, NormalSpace space, GreenConvention green,
                          TangentFrame frame, bool pad_to_three, int64_t* clamped = nullptr, int nthreads = 0);

/// `a`'s channels followed by `b`'s (same size), with `a`'s attributes.
Image append_channels(const Image& a, const Image& b);

}  // namespace relief
