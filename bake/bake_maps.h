#pragma once
// The maps `relief bake` writes, built from the raw fields of a bake (unit normals per
// texel, coverage, distances) or of a height-map conversion: padding, encoding, metadata
// and file names. docs/bake.md lists each map with its channels and file name.
//
//   normal      -o itself: tangent-space (or, with space = object, object-space) normal map,
//               rgb encoding c = 0.5 n + 0.5
//   object      OUT_object.EXT: object-space rgb normal map
//   polar       OUT_polar.EXT: tangent-space normals in polar encoding (two angles,
//               bake/normal_encoding.h); in formats other than EXR a third, zero channel is
//               added so no reader mistakes the second channel for alpha
//   octahedral  OUT_octahedral.EXT: tangent-space hemi-octahedral encoding (same layout)
//   cosine      OUT_cosine.EXT: the 4-channel cosine map (bake/cosine_map.h)
//   height      OUT_height.exr: signed distance from the low-poly surface to the hit along
//               the outward normal, world units, float (EXR whatever -o is)
//   mask        OUT_mask.png: 8-bit, 255 = baked, 128 = covered but every ray missed (filled
//               by padding), 0 = outside every UV island
// and from the secondary rays and per-hit fields of a ray bake (docs/maps.md defines each):
//   ao              OUT_ao.EXT: ambient occlusion, 1 channel, 1 = unoccluded, linear
//   bent-normal     OUT_bent-normal.EXT: tangent-space rgb bent normals (frame and green of -o)
//   thickness       OUT_thickness.EXT: 1 channel, mean depth through the object / distance
//   curvature       OUT_curvature.EXT: 1 channel, 0.5 + 0.5 clamp(H * scale), H mean curvature
//   position        OUT_position.EXT: rgb, the hit point normalized to the high poly's box
//   world-position  OUT_world-position.exr: rgb float, the hit point in world units
//   world-normal    OUT_world-normal.EXT: rgb, the high poly's normal in world (= object) space
//   ids             OUT_ids.EXT: rgb flat colours, one per name (bake/id_colors.h)
#include "bake/map_metadata.h"
#include "bake/padding.h"
#include "bake/ray_bake.h"
#include "core/image.h"
#include "core/image_io.h"

#include "core/math.h"

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace relief {

enum class BakeMap {
    Normal, Object, Polar, Octahedral, Cosine, Height, Mask,
    Ao, BentNormal, Thickness, Curvature, Position, WorldPosition, WorldNormal, Ids
};
std::string_view to_string(BakeMap m);
std::optional<BakeMap> parse_bake_map(std::string_view s);
std::vector<BakeMap> all_bake_maps();
std::string bake_map_names();  ///< "normal, object, ..." for messages

/// Parses a comma-separated list ("normal,object,cosine"); duplicates are dropped, order
/// kept. Throws relief::Error (Usage) naming an unknown entry and listing the valid ones.
std::vector<BakeMap> parse_bake_map_list(std::string_view list);

/// Where a map is written, given the -o path: the path itself for Normal, otherwise
/// "<dir>/<stem>_<name><ext>" with ext = the -o extension, .exr for Height and WorldPosition,
/// .png for Mask.
std::string bake_map_path(const std::string& main_path, BakeMap map);

/// Raw per-texel fields the maps are made from. Vectors are unit length (or zero where
/// unknown); `known` marks the texels that hold real values (empty = all).
struct BakeFields {
    int width = 0, height = 0;
    Image tangent;                 ///< 3 channels, tangent-space unit normals, `green` applied
    Image object;                  ///< 3 channels, object-space unit normals (may be empty)
    Image coverage;                ///< 1 channel in [0,1] (may be empty)
    Image distance;                ///< 1 channel, world units (may be empty)
    std::vector<uint8_t> known;    ///< width * height, 1 = baked (empty = all baked)
    std::vector<uint8_t> state;    ///< width * height: 0 outside, 1 missed, 2 baked (may be empty)
    NormalMapInfo tangent_info;    ///< frame and green of `tangent`
    // From a ray bake's secondary rays and hits (BakeResult's fields of the same names; each
    // may be empty).
    Image ao, bent, thickness, curvature, position, ids;
    Bounds3 high_bounds;                ///< the position map's box
    std::vector<std::string> id_names;  ///< the name of each ID in `ids`
};

/// The fields of a ray bake's result (its arrays moved out of `r`), with the texel states,
/// the known mask and the tangent frame of `s`; the caller adds what the result does not
/// hold (bounds, ID names, ...).
BakeFields fields_from(BakeResult& r, const BakeSettings& s);


struct MapWriteOptions {
    NormalSpace space = NormalSpace::Tangent;  ///< what the Normal map (-o) holds
    PaddingOptions padding;                    ///< unit_channels is set per map
    bool alpha = false;         ///< add the coverage as a 4th channel to rgb normal maps
    bool dither = false;        ///< dither 8-bit output (core/image_io.h)
    std::optional<PixelType> pixel_type;  ///< default: by extension (PNG/TIFF 16-bit, EXR half)
    std::string options_text;   ///< stored as relief:options (the bake's settings)
    std::string job_key;        ///< stored as relief:job-key when not empty (jobs/job_key.h)
    int nthreads = 0;
    /// curvature: value = 0.5 + 0.5 clamp(H * scale), scale in world units (> 0).
    double curvature_scale = 1.0;
    /// PNG: zlib level 0..9 (-1: OpenImageIO's default, 6) and libpng row filters ("png:filter"
    /// bit set, -1: libpng's adaptive choice). docs/bake.md has the measured trade-off.
    int png_compression = 1;
    int png_filter = 32;
    /// Extra metadata per map (each map's own settings: AO rays and distance, ...).
    std::map<BakeMap, std::map<std::string, std::string>> map_attributes;
};

/// Which maps need which fields; throws relief::Error (Usage) when a requested map needs a
/// field `fields` lacks (e.g. object space from a height map).
void check_maps_available(const std::vector<BakeMap>& maps, const BakeFields& fields, const MapWriteOptions& o);

/// Pads the fields in place (normals renormalized after averaging). Returns the number of
/// texels filled in the tangent field.
int64_t pad_fields(BakeFields& fields, const PaddingOptions& padding);

/// Builds the encoded image of one map from (padded) fields, with its metadata. Values in
/// [0,1] except Height (world units).
Image build_map_image(BakeMap map, const BakeFields& fields, const MapWriteOptions& o,
                      const std::string& main_path);

/// Builds and writes each map (atomically, each to bake_map_path). Returns the paths.
std::vector<std::string> write_bake_maps(const std::vector<BakeMap>& maps, const BakeFields& fields,
                                         const std::string& main_path, const MapWriteOptions& o);

}  // namespace relief
