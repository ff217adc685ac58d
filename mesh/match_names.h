#pragma once
// Matching low-poly parts to high-poly parts by name, the convention of Substance's bakers
// ("Match: By Mesh Name") and Marmoset's suffix grouping, so that rays of one part cannot
// hit its neighbour:
//   - a part's name is its object's name (OBJ `o`, glTF node, one per PLY/OFF/STL file);
//     a mesh with a single object but several groups (OBJ `g` only, as ZBrush writes
//     subtools) is named by its groups instead;
//   - its key is the name up to the first "_low" (low poly) or "_high" (high poly); a name
//     without the suffix is its own key. Case matters ("Head_low" matches "Head_high", not
//     "head_high");
//   - a low-poly part bakes only against the high-poly parts with the same key:
//     body_low  <- body_high, body_high_top, body_high_1, body_high.ply (file "body_high")
//     body_low  <-/- body_top_high (key "body_top"), body-high (key "body-high")
//     Leg_low_top <- Leg_high, Leg_high_top (key "Leg")
//     crate (no suffix) <- crate_high, crate.
#include "mesh/mesh.h"

#include <string>
#include <string_view>
#include <vector>

namespace relief {

inline constexpr std::string_view kLowSuffix = "_low";
inline constexpr std::string_view kHighSuffix = "_high";

/// The key of a part name: `name` up to the first occurrence of `suffix`, or all of it.
std::string match_key(const std::string& name, std::string_view suffix);

/// The name table whose names identify a mesh's parts (objects, or groups; see above).
const TriangleNames& part_names(const Mesh& mesh);

/// Low and high poly in one key space.
struct PartMatch {
    std::vector<std::string> keys;         ///< every key of either mesh
    std::vector<uint32_t> low_key;         ///< per low-poly triangle (empty: all keys[low_single])
    std::vector<uint32_t> high_key;        ///< per high-poly triangle
    std::vector<uint8_t> key_in_high;      ///< per key: some high-poly triangle has it
    std::vector<std::string> unmatched_low;  ///< low-poly part names with no high-poly match
    std::size_t high_keys = 0;             ///< distinct keys of the high poly
    uint32_t low(std::size_t tri) const { return low_key[tri]; }
};

/// Keys of both meshes' parts. A mesh without names counts as one part named after the mesh.
PartMatch match_parts(const Mesh& low, const Mesh& high);

}  // namespace relief
