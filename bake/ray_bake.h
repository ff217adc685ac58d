#pragma once
// High poly -> low poly normal baking by ray casting (Embree 3). docs/bake.md defines every
// term; in short, for every texel of the low poly's UV layout:
//
//   1. Coverage. Each low-poly triangle is rasterized in UV space at N x N times the map
//      resolution with the top-left rule (core/raster.h), so every sample point
//      (x + (i + 0.5) / N, y + (j + 0.5) / N) belongs to at most one triangle: no sample
//      baked twice, no gap inside an island. Overlapping UVs: the lowest triangle index wins.
//   2. Ray. At a sample with barycentrics c on low triangle t: P = sum c_i P_i (the flat
//      surface point), n = the low poly's interpolated normal (settings.low_normals,
//      normalized). Auto-cage: origin P + front n, direction -n, segment [0, front + back].
//      Cage mesh: origin C = sum c_i C_i on the cage triangle, direction (P - C) / |P - C|,
//      segment [0, |P - C| + back].
//   3. Hit. The first front-facing high-poly triangle along the segment, counted from the
//      cage ("first hit from the cage": floating details above the surface win over the
//      surface under them). If the segment meets only back faces, the first back face is
//      used (counted in BakeStats::backface_hits) so inside-out or mixed-winding high polys
//      still bake.
//   4. Normal. The high poly's shading normal at the hit: with refinement Flat, the hit on
//      the flat triangle and its linearly interpolated vertex normals (what Blender does;
//      the default); with PN, the hit moved onto the PN-triangle patch of the high triangle
//      (bake/pn_patch.h) and the patch's own surface normal there; PNQuadratic takes PN's
//      quadratic normal field at that point instead.
//   5. Frame. Object space: that normal. Tangent space (MikkTSpace): v = [T B N]^-1 n_high,
//      normalized, with T and N the linearly interpolated, unnormalized corner tangent and
//      vertex normal and B = sign cross(N, T), exactly the inverse of what a MikkTSpace
//      shader does. Normal-only: the seed's frame of the shading normal n (digest 5.3).
//   6. Texel value: the mean of its hit samples' normals, renormalized. A covered texel
//      none of whose samples hit is a miss: left as a hole for padding, flagged in
//      texel_state, counted.
// Every texel is computed independently, so the output bits do not depend on the thread
// count.
#include "bake/embree_scene.h"
#include "bake/map_metadata.h"
#include "bake/secondary_rays.h"
#include "bake/smooth_triangles.h"
#include "core/image.h"
#include "mesh/mean_curvature.h"
#include "mesh/mesh.h"
#include "mesh/normal_interpolation.h"

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace relief {

/// Where on the high poly a hit is evaluated and which normal it takes. One family (CLI
/// --high-patch):
///   flat          the flat triangle, linear interpolation of its vertex normals (the usual
///                 baker behaviour; the reference the others are measured against)
///   pn            the hit moved by Newton's method onto the triangle's cubic PN patch
///                 (Vlachos et al. 2001) and the patch's surface normal (cross product of its
///                 derivatives) there: the most accurate on smooth high polys (docs/bake.md)
///   pn-quadratic  the same hit, PN's quadratic normal field (continuous across edges,
///                 but half as accurate as pn on the demo assets)
///   auto          pn on the triangles that lie on a smooth surface their vertex normals
///                 describe, flat at creases (bake/smooth_triangles.h)
/// A triangle whose three normals are equal (flat shading) gives the flat result in all of them.
enum class HitRefinement { Flat, PN, PNQuadratic, Auto };
std::string_view to_string(HitRefinement r);
std::optional<HitRefinement> parse_hit_refinement(std::string_view s);
std::vector<HitRefinement> all_hit_refinements();

/// Front (cage offset) and back distances of the ray segments, world units.
struct RayDistances {
    double front = 0.0;
    double back = 0.0;
};

/// Defaults derived from the meshes' bounds: both distances are
///   max(2 % of the low poly's bounding-box diagonal D,
///       min(1.25 x the largest amount by which the high poly's box exceeds the low poly's,
///           D / 4))
/// so a high poly that sticks out of the low poly is reached from the cage, while one that is
/// misplaced far away is reported rather than reached by absurdly long rays.
RayDistances default_ray_distances(const Mesh& low, const Mesh& high);

/// Largest map side and samples per side the baker accepts.
constexpr int kMaxBakeSide = 16384;
constexpr int kMaxBakeSamples = 16;
/// Largest number of ambient-occlusion or thickness rays per sample.
constexpr int kMaxSecondaryRays = 4096;

/// Default reach of the ambient-occlusion rays and depth of the thickness map, as fractions
/// of the high poly's bounding-box diagonal (docs/maps.md says why these).
constexpr double kDefaultAoDistanceFraction = 0.5;
constexpr double kDefaultThicknessDistanceFraction = 0.25;

/// Ambient occlusion and bent normals (bake/secondary_rays.h).
struct AoSettings {
    int rays = 64;            ///< per sample (per hit), 1..kMaxSecondaryRays
    double distance = -1.0;   ///< world units; negative: kDefaultAoDistanceFraction x the high poly's diagonal
    bool ignore_backfaces = false;
    GroundPlane ground = GroundPlane::None;
};

/// The thickness map (bake/secondary_rays.h).
struct ThicknessSettings {
    int rays = 32;            ///< per sample, 1..kMaxSecondaryRays
    double distance = -1.0;   ///< world units; negative: kDefaultThicknessDistanceFraction x the diagonal
};

struct BakeSettings {
    int width = 1024;   ///< map width, texels
    int height = 1024;  ///< map height, texels
    /// N: N x N samples per texel at the centres of its N x N equal sub-squares. 1 samples
    /// the texel centre (docs/bake.md says why this is the default).
    int samples = 1;
    NormalInterpolation low_normals = NormalInterpolation::Linear;  ///< ray direction / normal-only frame
    TangentFrame frame = TangentFrame::MikkTSpace;
    GreenConvention green = GreenConvention::OpenGL;
    HitRefinement refinement = HitRefinement::Flat;  // what the artist sees (docs/bake.md, "High-poly normal")
    /// Cage offset (front distance) in world units; negative = default_ray_distances. Not
    /// used with a cage mesh.
    double front_world = -1.0;
    /// How far behind the low-poly surface (behind the cage's projection) rays still look,
    /// world units; negative = default_ray_distances.
    double back_world = -1.0;
    BvhQuality bvh_quality = BvhQuality::Medium;
    RayMode ray_mode = RayMode::Packet16;
    int nthreads = 0;  ///< 0 = all cores
    /// Which result fields to fill (the others stay empty; each costs memory bandwidth on
    /// big maps).
    bool want_tangent = true, want_object = true, want_coverage = true, want_distance = true;
    /// The maps of docs/maps.md computed in the same pass (off by default: each casts or
    /// evaluates more per hit).
    bool want_ao = false, want_bent = false, want_thickness = false, want_curvature = false;
    bool want_position = false, want_ids = false;
    AoSettings ao;
    ThicknessSettings thickness;
    CurvatureMethod curvature_method = CurvatureMethod::Divergence;
    /// For want_ids: one ID per high-poly triangle (its material, object, ... index), or
    /// empty for all 0. Not owned: must outlive the bake.
    std::span<const uint32_t> high_triangle_ids;
    /// Also fill BakeResult::texel_tri / texel_bary / texel_ray for each texel's first
    /// sample (the texel centre when samples = 1): what the validation tests re-trace.
    bool record_texels = false;
    /// Matching by name (mesh/match_names.h): each low-poly part's rays hit only the
    /// high-poly parts whose names match it ("body_low" <- "body_high*"); a low-poly part with
    /// no match is baked by no ray (its texels are misses, padded; listed in
    /// BakeResult::unmatched_low_parts). Off: every ray may hit every part, and hits on a
    /// part of another name are counted (BakeStats::wrong_part_hits).
    bool match_by_name = false;
    /// HitRefinement::Auto: which triangles count as smooth (bake/smooth_triangles.h).
    SmoothTriangleRule auto_rule;
    /// Called with the fraction done, in [0, 1], increasing; calls are serialized (never
    /// two at once) but may come from any worker thread.
    std::function<void(double)> progress;
};

/// Per-texel outcome.
enum class TexelState : uint8_t { Outside = 0, Missed = 1, Baked = 2 };

struct BakeStats {
    int64_t texels = 0;           ///< width * height
    int64_t texels_covered = 0;   ///< texels with at least one sample inside a triangle
    int64_t texels_missed = 0;    ///< covered texels none of whose samples hit
    int64_t samples = 0;          ///< covered samples = primary rays
    int64_t rays = 0;             ///< rays cast, including the front-face re-casts
    int64_t sample_misses = 0;    ///< samples whose ray hit nothing
    int64_t backface_hits = 0;    ///< samples that used a back face (no front face on the segment)
    int64_t overlap_samples = 0;  ///< samples claimed by more than one triangle (overlapping UVs)
    int64_t refine_fallbacks = 0; ///< PN refinement did not converge; flat hit kept
    int64_t ao_rays = 0;          ///< occlusion rays cast (ao, bent-normal; not counted in `rays`)
    int64_t thickness_rays = 0;   ///< thickness rays cast (not counted in `rays`)
    /// Samples whose hit lies on a high-poly part whose name does not match the sample's
    /// low-poly part, counted among the parts that have a match (so a bake whose names do
    /// not follow the convention counts nothing). Always 0 with match_by_name.
    int64_t wrong_part_hits = 0;
    int64_t unmatched_samples = 0; ///< match_by_name: samples of low-poly parts with no match
    double seconds_bvh = 0.0;     ///< BVH build (0 when a prebuilt scene was passed)
    double seconds_rays = 0.0;    ///< rasterization, ray casting and shading
    double seconds_curvature = 0.0;  ///< the high poly's per-vertex curvature (in seconds_rays)
};

struct BakeResult {
    /// Tangent-space unit normals (3 channels, green convention applied), object-space unit
    /// normals (3), coverage = fraction of the texel's samples that hit (1), and the signed
    /// distance from the low-poly surface point to the hit along the outward normal, world
    /// units (1). Texels that are not Baked hold zeros. Fields not wanted (BakeSettings::
    /// want_*) are empty.
    Image tangent, object, coverage, distance;
    /// With the want_* of the same names (docs/maps.md): ao = open fraction of the occlusion
    /// rays (1 channel), bent = tangent-space unit bent normals (3, same frame and green as
    /// `tangent`), thickness = mean capped depth / thickness distance (1), curvature = the
    /// high poly's mean curvature at the hits, 1 / world units (1), position = the hit
    /// points, world units (3), ids = the ID the most samples of the texel hit (1, exact
    /// integers as float; ties: the smaller ID). Texels that are not Baked hold zeros.
    Image ao, bent, thickness, curvature, position, ids;
    std::vector<TexelState> texel_state;  ///< width * height, row-major, top row first
    // With record_texels: per texel, the first sample's triangle (-1 if none), barycentrics
    // and ray.
    std::vector<int32_t> texel_tri;
    std::vector<DVec3> texel_bary;
    std::vector<SceneRay> texel_ray;
    RayDistances distances;
    double ao_distance = 0.0;         ///< world units, as used (want_ao or want_bent)
    double thickness_distance = 0.0;  ///< world units, as used (want_thickness)
    BakeStats stats;
    std::vector<std::string> unmatched_low_parts;  ///< match_by_name: low-poly parts with no match
};

/// Checks the inputs (UVs and normals on the low poly, normals on the high poly, a cage of
/// the same topology, sizes) and throws relief::Error (Usage for settings, Input for
/// meshes) naming what is wrong. Called by bake_from_high; exposed so a command can fail
/// before loading the high poly.
void check_bake_inputs(const Mesh& low, const Mesh* cage, const BakeSettings& settings);

/// Longest ray distance (front or back) accepted, in diagonals of the scene's bounding box
/// (low, high and cage together). Beyond one diagonal an auto-cage ray already starts outside
/// the scene, so longer rays hit the same surfaces; they only lose float precision (measured
/// on the bumpy sphere at 256^2: 10 x D matches the default to 0.0001 deg mean, 100 x D misses
/// 2 texels, 1000 x D 74, and 1e18 world units misses everything; 1e20 ended in an Embree
/// assertion). docs/bake.md.
constexpr double kMaxRayReachDiagonals = 10.0;
/// Largest |coordinate| (plus the ray reach) of a scene Embree is given.
constexpr double kMaxSceneCoordinate = 1e15;

/// Throws relief::Error (Usage) naming the limit when a ray distance exceeds
/// kMaxRayReachDiagonals x the scene's diagonal, and (Input) when the meshes' coordinates
/// are beyond kMaxSceneCoordinate. Called by bake_from_high.
void check_ray_extents(const Mesh& low, const Mesh* cage, const Mesh& high, double front, double back);

/// Bakes against a prebuilt scene of `high` (the same mesh the scene was built from).
/// Throws relief::Error if no ray hits the high poly at all, or no texel is covered.
BakeResult bake_from_high(const Mesh& low, const Mesh* cage, const Mesh& high, const EmbreeScene& scene,
                          const BakeSettings& settings);

/// Builds the scene (timed in stats.seconds_bvh) and bakes.
BakeResult bake_from_high(const Mesh& low, const Mesh* cage, const Mesh& high, const BakeSettings& settings);

/// A height map's normals (or any tangent-space map in the texture's (u, v) frame: x = +u,
/// y = +v, OpenGL green, unit, s.width x s.height x 3) carried onto the low poly: its UV
/// layout is sampled exactly as bake_from_high samples it (steps 1 and 6 above: N x N
/// samples per texel, top-left rule, lowest triangle wins), and at each sample with
/// barycentrics c on low triangle t the texel's normal v becomes
///   object       o = normalize(v.x T + v.y B + v.z N), T and N the linearly interpolated,
///                unnormalized MikkTSpace corner tangent and vertex normal,
///                B = sign cross(N, T): what a MikkTSpace shader reading v computes
///   normal-only  (s.frame == NormalOnly) o in normal_only_frame(n), n the interpolated
///                normal of s.low_normals, as bake_from_high's normal-only frame; green
///                convention applied
/// and a texel holds the mean of its samples' values, renormalized. Fills object
/// (want_object), tangent (want_tangent and the normal-only frame only: in MikkTSpace the
/// input itself is the map), coverage (want_coverage: the fraction of the texel's samples
/// inside a triangle) and texel_state (Baked where covered, else Outside, for padding);
/// stats.texels, texels_covered, samples, overlap_samples and seconds_rays. Throws
/// relief::Error like check_bake_inputs, and when no texel is covered.
BakeResult bake_from_uv_normals(const Mesh& low, const Image& uv_normals, const BakeSettings& settings);

/// The frame the per-texel normals given to bake_from_uv_normals are in.
enum class UvNormalsFrame {
    MikkTSpace,  ///< the texture's (u, v) frame (a height map's normals, a MikkTSpace map)
    NormalOnly,  ///< the seed's normal-only frame of the low poly's interpolated normal
    Object,      ///< object space
};

/// bake_from_uv_normals for normals in any frame (OpenGL green for the tangent frames): at
/// each sample the normal is carried into object space (MikkTSpace as above, the
/// normal-only frame of s.low_normals' interpolated normal, or as it is) and from there
/// into what is wanted: object (want_object) and the tangent frame s.frame (want_tangent,
/// with s.green applied; left empty when `from` is MikkTSpace and s.frame is too, where the
/// input is the map). The same sampling, means and errors as bake_from_uv_normals, which is
/// this with `from` = MikkTSpace. (relief convert: maps from one frame into another.)
BakeResult bake_from_uv_normals(const Mesh& low, const Image& normals, UvNormalsFrame from,
                                const BakeSettings& settings);

/// Pads r.tangent in place over every texel that is not Baked (infinite extend padding,
/// unit vectors renormalized), so bilinear lookups at seams never read zeros; returns it.
Image& pad_tangent_fully(BakeResult& r);

}  // namespace relief
