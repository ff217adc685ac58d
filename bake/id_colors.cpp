#include "bake/id_colors.h"

#include <cmath>
#include <cstdio>

namespace relief {

uint64_t stable_name_hash(std::string_view name) {
    uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a offset basis and prime (64-bit)
    for (unsigned char c : name) {
        h ^= c;
        h *= 0x100000001b3ull;
    }
    return h;
}

std::array<float, 3> id_color(std::string_view name) {
    const uint64_t h = stable_name_hash(name);
    const double hue = double(h & 0xffffu) / 65536.0;
    const double s = 0.45 + 0.5 * double((h >> 16) & 0xffu) / 255.0;
    const double v = 0.6 + 0.4 * double((h >> 24) & 0xffu) / 255.0;
    // HSV -> RGB (hue in sixths of the circle).
    const double hh = hue * 6.0;
    const int sector = static_cast<int>(hh) % 6;
    const double f = hh - std::floor(hh);
    const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
    double r = v, g = t, b = p;
    switch (sector) {
        case 0: r = v; g = t; b = p; break;
        case 1: r = q; g = v; b = p; break;
        case 2: r = p; g = v; b = t; break;
        case 3: r = p; g = q; b = v; break;
        case 4: r = t; g = p; b = v; break;
        default: r = v; g = p; b = q; break;
    }
    auto step = [](double c) { return static_cast<float>(std::lround(c * 255.0) / 255.0); };
    return {step(r), step(g), step(b)};
}

std::array<char, 8> id_color_hex(std::string_view name) {
    const auto c = id_color(name);
    std::array<char, 8> out{};
    std::snprintf(out.data(), out.size(), "#%02x%02x%02x", int(std::lround(c[0] * 255)), int(std::lround(c[1] * 255)),
                  int(std::lround(c[2] * 255)));
    return out;
}

}  // namespace relief
