#pragma once
// Rounding a scaled sample to an integer level, as the image writers quantize.
#include <algorithm>

namespace relief {

/// clamp(lround(v), 0, max) for finite v, without the library call (lround was a third of
/// the time of quantizing and encoding a 2048^2 16-bit PNG). Halves round away from zero
/// as lround does; checked against it for every float in (-2, 65540) and in
/// tests/png_write_test.cpp at every step boundary. (The shortcut int(v + 0.5f) is not the
/// same: 0.49999997f + 0.5f rounds to 1.0f.)
inline int round_to_level(float v, int max) {
    if (!(v >= 0.5f)) return 0;                  // lround gives 0 or less
    const int whole = static_cast<int>(v);       // floor, as v > 0 (v <= max + 1 here)
    const float fraction = v - float(whole);     // exact (Sterbenz's lemma)
    return std::min(whole + (fraction >= 0.5f ? 1 : 0), max);
}

}  // namespace relief
