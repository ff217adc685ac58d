#pragma once
// The flat colours of an ID map: one per name (material, object, group or mesh file),
// a function of the name alone, so the same name gets the same colour in every bake, on
// every machine, whatever else the mesh holds (docs/maps.md, "ids").
//
//   hash   FNV-1a, 64 bits, over the name's bytes (UTF-8 as stored in the file)
//   colour HSV from the hash's low 32 bits: hue = bits 0-15 / 65536, saturation =
//          0.45 + 0.5 * bits 16-23 / 255, value = 0.6 + 0.4 * bits 24-31 / 255, to RGB, each
//          channel rounded to an 8-bit step (k / 255), so 8- and 16-bit files hold the same
//          colours and a picker reads them back exactly. Saturation and value stay away from
//          grey and black, which read as "no ID" in texturing tools.
// Two names can get similar colours, and (rarely) equal ones: the colour is 24 bits of a
// hash. The map's metadata lists every name with its colour, so a pipeline need not guess.
#include <array>
#include <cstdint>
#include <string_view>

namespace relief {

uint64_t stable_name_hash(std::string_view name);

/// RGB in [0, 1], each a multiple of 1/255.
std::array<float, 3> id_color(std::string_view name);

/// "#rrggbb" of id_color(name).
std::array<char, 8> id_color_hex(std::string_view name);

}  // namespace relief
