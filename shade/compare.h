#pragma once
// Image comparison: the error figures `relief compare`, the tests and the docs use.
//
//   NMSE  = sum (A - B)^2 / sum B^2 over every compared value, B the reference (digest
//           10.4's definition; the seed does not define it). 0 when both are zero.
//   PSNR  = 10 log10(peak^2 / MSE) dB, MSE = mean (A - B)^2, peak = 1 (display and
//           normalized data); infinite when the images are equal.
//   max abs error, mean abs error, and the count of values differing by more than a
//   threshold (idiff-style).
//   For normal maps: the angle between the decoded unit normals per texel, mean and max.
// Compared values: the first min(3, channels) channels of each pixel (colour, not alpha),
// or all channels with CompareOptions::all_channels.
//
// Non-finite values (NaN, +-Inf) never enter the figures above. A pair where both images hold
// the same non-finite value (NaN and NaN, or the same infinity) is equal and counted in
// nonfinite_matched; a pair where only one is non-finite, or they differ (NaN vs Inf, +Inf vs
// -Inf), is counted in nonfinite_mismatched, and `relief compare` fails on any such pair
// whatever the metric (docs/shade.md).
#include "core/image.h"

#include <cstdint>

namespace relief {

struct CompareOptions {
    bool all_channels = false;
    double threshold = 1e-6;  ///< a value differs when |A - B| > threshold
};

struct CompareResult {
    int64_t values = 0;            ///< values compared (finite pairs; see nonfinite_*)
    int64_t differing = 0;         ///< |A - B| > threshold
    double nmse = 0;
    double psnr_db = 0;
    double mse = 0;
    double max_abs = 0;
    double mean_abs = 0;
    int max_x = 0, max_y = 0;      ///< where max_abs is
    int64_t nonfinite_a = 0;       ///< non-finite values among A's compared values
    int64_t nonfinite_b = 0;       ///< non-finite values among B's compared values
    int64_t nonfinite_matched = 0;     ///< pairs holding the same non-finite value
    int64_t nonfinite_mismatched = 0;  ///< pairs where only one is non-finite, or they differ
    int nonfinite_x = -1, nonfinite_y = -1;  ///< the first mismatched pair, row-major
    bool angles = false;           ///< the angular figures below are set
    double mean_angle_deg = 0;
    double max_angle_deg = 0;
};

/// Compares `a` against the reference `b`. Throws relief::Error (Usage) when the sizes or
/// channel counts differ.
CompareResult compare_images(const Image& a, const Image& b, const CompareOptions& options = {});

/// Adds the angular error between two images of decoded unit normals (3 channels); texels
/// where either normal is not finite are left out (the raw comparison counts them).
void compare_normals(const Image& a_normals, const Image& b_normals, CompareResult& result);

/// |A - B| per compared channel, times `scale`, as an RGB image (for looking at).
Image difference_image(const Image& a, const Image& b, double scale = 1.0);

/// NMSE of the first three channels, the quantity the shade tests assert on.
double nmse_rgb(const Image& a, const Image& reference);

}  // namespace relief
