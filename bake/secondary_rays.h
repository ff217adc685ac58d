#pragma once
// The rays a bake casts from its hits on the high poly, for the maps that look around the
// surface rather than at it (docs/maps.md, "Secondary rays"):
//
//   occlusion  (ao, bent-normal) R directions over the hemisphere of the shading normal,
//              cosine-weighted, from bake/hemisphere_samples.h; each segment of length
//              `distance` either meets the high poly (or the ground plane) or is open.
//              AO = open / R, bent normal = the normalized sum of the open directions.
//              Embree occlusion queries: a ray stops at the first triangle found.
//   thickness  R directions over the hemisphere of the inverted shading normal; each ray
//              finds the closest surface inside, at distance d, and measures the depth
//              reached along the inverted normal, d cos(theta), capped at `distance`
//              (no hit: `distance`). Thickness = mean depth / distance, in [0, 1].
//
// Origins: the hit on the flat high-poly triangle (what Embree intersects), moved off it
// along the triangle's geometric normal (outwards for occlusion, inwards for thickness) by
// offset_ray_origin (bake/ray_offset.h). Directions that the shading normal puts below the
// flat triangle's plane (shading and geometric normals differ by the facets' angle) are
// mirrored above it, so a smooth high poly does not shadow itself along its facets.
// Every ray is a function of (texel, sub-sample, ray index): the results do not depend on
// the thread count or on how samples are grouped.
#include "bake/embree_scene.h"
#include "bake/hemisphere_samples.h"
#include "core/math.h"

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace relief {

/// An infinite ground plane for ambient occlusion: through the bottom of the high poly's
/// bounding box along the up axis, facing up (Substance's and xNormal's "ground plane": an
/// object resting on the floor is darkened where it meets it).
enum class GroundPlane { None, X, Y, Z };
std::string_view to_string(GroundPlane g);  ///< "off", "x", "y", "z" (the up axis)
std::optional<GroundPlane> parse_ground_plane(std::string_view s);
std::vector<GroundPlane> all_ground_planes();

/// One hit that casts secondary rays.
struct SurfaceSample {
    Vec3 point;             ///< on the flat high-poly triangle
    Vec3 geometric_normal;  ///< unit, on the side of the shading normal
    DVec3 shading_normal;   ///< unit
    int texel_x = 0, texel_y = 0, sub_sample = 0;  ///< what seeds the directions
};

struct OcclusionParams {
    int rays = 64;
    float distance = 1.0f;          ///< world units
    bool ignore_backfaces = false;  ///< back faces (seen from the ray) do not occlude
    GroundPlane ground = GroundPlane::None;
    float ground_height = 0.0f;     ///< the plane's coordinate on the up axis
    RayMode mode = RayMode::Packet16;
};

struct OcclusionResult {
    int open = 0;          ///< rays that met nothing
    DVec3 open_sum{0.0};   ///< sum of their unit directions (world)
};

struct ThicknessParams {
    int rays = 32;
    double distance = 1.0;  ///< world units: the depth that maps to 1
    RayMode mode = RayMode::Packet16;
};

/// Buffers one thread reuses between calls.
struct SecondaryScratch {
    std::vector<SceneRay> rays;
    std::vector<uint32_t> owner;  // sample of each ray
    std::vector<uint8_t> blocked;
    std::vector<SceneHit> hits;
    std::vector<float> cosines;
};

/// out[i] for samples[i]; out.size() == samples.size(). Returns the rays cast into the
/// scene (rays the ground plane stops are not cast).
int64_t cast_occlusion_rays(const EmbreeScene& scene, std::span<const SurfaceSample> samples,
                            const OcclusionParams& p, std::span<OcclusionResult> out, SecondaryScratch& scratch);

/// out[i] = sum over samples[i]'s rays of min(depth, distance) / distance (divide by
/// p.rays for the sample's thickness). Returns the rays cast.
int64_t cast_thickness_rays(const EmbreeScene& scene, std::span<const SurfaceSample> samples,
                            const ThicknessParams& p, std::span<double> out, SecondaryScratch& scratch);

}  // namespace relief
