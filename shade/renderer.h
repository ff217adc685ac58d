#pragma once
// The CPU preview renderer: a tiled scanline rasterizer with a visibility buffer, then
// per-span shading with the methods of ShadeSettings::methods, supersampling and a box
// resolve. Deterministic: tiles are independent and write only their own pixels, so the
// image and the counters are the same for any thread count.
#include "bake/map_metadata.h"
#include "core/image.h"
#include "mesh/mesh.h"
#include "mesh/tangent_frames.h"
#include "shade/settings.h"
#include "shade/texture.h"

#include <cstdint>
#include <string>
#include <vector>

namespace relief {

/// A mesh with what shading needs precomputed once (tangents), plus its maps. The
/// pointers are borrowed and must outlive the scene.
struct ShadeScene {
    const Mesh* mesh = nullptr;
    std::vector<Tangent> tangents;  ///< MikkTSpace, one per corner (empty when not needed)
    const Texture* normal_map = nullptr;  ///< decoded unit normals (3 channels), may be null
    NormalMapInfo normal_info;
    const Texture* cosine_map = nullptr;  ///< 5 channels decoded (see shade/maps.h), may be null
    const Texture* height_map = nullptr;  ///< 1 channel, 1 = top, may be null
    const Texture* color_map = nullptr;   ///< scene-linear RGB, may be null
    std::string normal_map_name;          ///< the normal (or cosine) map's file, for messages
};

/// Builds a scene, computing MikkTSpace tangents when a tangent-space MikkTSpace normal map
/// (or a cosine map derived from one) is used. Throws relief::Error when the mesh lacks the
/// UVs the maps need.
ShadeScene make_shade_scene(const Mesh& mesh, const Texture* normal_map, const NormalMapInfo& info,
                            const Texture* cosine_map = nullptr, const Texture* height_map = nullptr,
                            const Texture* color_map = nullptr);

/// Counters of work and fallbacks over a whole render, per family.
struct ShadeCounters {
    int64_t samples_total = 0;     ///< width x height x ss^2
    int64_t samples_shaded = 0;    ///< covered by a triangle
    int64_t spans = 0;
    int64_t triangles_drawn = 0;   ///< after culling and clipping
    int64_t triangles_clipped = 0;
    UnitVectorCounters unit;
    TexcoordCounters texcoord;
    TangentCounters tangent;
    ReliefCounters relief;
    int64_t brdf_samples = 0;
    int64_t brdf_fallback_samples = 0;  ///< lobe evaluated by pow because n < k
    ShadeCounters& operator+=(const ShadeCounters& o);
};

/// Wall-clock seconds per stage of one render.
struct ShadeTimings {
    double setup_s = 0;    ///< vertex transform, clipping, triangle setup, binning
    double tiles_s = 0;    ///< rasterization + shading + resolve of all tiles (parallel)
    double raster_s = 0;   ///< of which visibility (summed over threads)
    double shade_s = 0;    ///< of which span shading (summed over threads)
    double resolve_s = 0;  ///< of which the supersample resolve (summed over threads)
};

struct ShadeResult {
    Image image;  ///< width x height, 4 channels: scene-linear RGB over the background, A = coverage
    ShadeCounters counters;
    ShadeTimings timings;
    Camera camera;
};

/// Renders the scene. Throws relief::Error (Usage) for method combinations that cannot
/// apply (a normal-only tangent transform on a MikkTSpace map, a cosine-map method without
/// a normal or cosine map, parallax without a height map, ...).
ShadeResult render(const ShadeScene& scene, const ShadeSettings& settings);

/// One line per family: spans/samples and fallbacks, for logs and docs.
std::string describe_counters(const ShadeCounters& c);

}  // namespace relief
