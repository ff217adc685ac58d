#pragma once
// A bake job: high poly -> low poly by ray casting, or height map -> normal map (with an
// optional low poly for object-space, normal-only and mask maps). docs/bake.md defines every
// option; bake_job_options() is the one table of them.
#include "bake/bake_maps.h"
#include "bake/embree_scene.h"
#include "bake/height_to_normal.h"
#include "bake/map_metadata.h"
#include "bake/padding.h"
#include "bake/ray_bake.h"
#include "core/image_io.h"
#include "jobs/job.h"
#include "jobs/options.h"
#include "mesh/normal_interpolation.h"

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace relief::jobs {

/// A length in world units, or (`percent`) a percentage of the high poly's bounding-box
/// diagonal: "0.25" or "10%".
struct BoundsLength {
    double value = 0.0;
    bool percent = false;
    double resolve(double diagonal) const { return percent ? value / 100.0 * diagonal : value; }
};

/// What the ids map colours by (docs/maps.md, "ids").
enum class IdSource { Material, Object, Group, Mesh };
std::string_view to_string(IdSource s);
std::optional<IdSource> parse_id_source(std::string_view s);

/// libpng row filters for --png-filter: one filter, or libpng's adaptive choice over all five.
enum class PngFilter { None, Sub, Up, Average, Paeth, Adaptive };
std::string_view to_string(PngFilter f);
std::optional<PngFilter> parse_png_filter(std::string_view s);
/// The "png:filter" value OpenImageIO passes to libpng (-1 for Adaptive: its default).
int png_filter_flags(PngFilter f);

struct BakeJob {
    std::string low;     ///< low-poly mesh with UVs (ray bake; optional with a height map)
    /// High-poly meshes (ray bake): files or folders of them, merged into one mesh with an
    /// object per file object (mesh/merge.h) and one BVH.
    std::vector<std::string> high;
    std::string height;  ///< height map (instead of `high`)
    std::string cage;    ///< cage mesh with the low poly's topology
    /// The normal map; other maps go beside it (bake_map_path). With <UDIM> or <UVTILE> in
    /// it, one map per UDIM tile the low poly's UVs occupy (mesh/udim.h).
    std::string output;
    std::string node;       ///< glTF low poly: only this node and its descendants
    std::string high_node;  ///< glTF high polys: only this node and its descendants
    int uv_set = 0;         ///< glTF low poly: TEXCOORD_n to bake into
    bool match_by_name = false;  ///< low-poly parts bake only their high-poly namesakes (mesh/match_names.h)
    std::optional<std::pair<int, int>> size;  ///< none: 1024, or the height map's own size
    std::vector<BakeMap> maps{BakeMap::Normal};
    int samples = 1;  ///< N x N per texel
    TangentFrame frame = TangentFrame::MikkTSpace;
    NormalSpace space = NormalSpace::Tangent;
    GreenConvention convention = GreenConvention::OpenGL;
    NormalInterpolation low_normals = NormalInterpolation::Linear;
    HitRefinement high_patch = HitRefinement::Flat;
    std::optional<double> extrusion;     ///< front distance, world units; none: auto
    std::optional<double> max_distance;  ///< back (and front unless extrusion); none: auto
    int padding = 16;                    ///< texels, or kInfinitePadding
    PaddingMethod padding_method = PaddingMethod::Extend;
    bool alpha = false;
    std::optional<PixelType> depth;      ///< none: by extension
    bool dither = false;
    std::optional<BvhQuality> bvh;       ///< none: auto (by rays per high-poly triangle)
    RayMode rays = RayMode::Packet16;
    double subdivide_deg = 0.0;          ///< 0 = off
    // maps from secondary rays and per-hit fields (docs/maps.md)
    int ao_rays = 64;
    std::optional<BoundsLength> ao_distance;         ///< none: kDefaultAoDistanceFraction of the diagonal
    bool ao_ignore_backfaces = false;
    GroundPlane ao_ground_plane = GroundPlane::None;
    int thickness_rays = 32;
    std::optional<BoundsLength> thickness_distance;  ///< none: kDefaultThicknessDistanceFraction
    std::optional<BoundsLength> curvature_scale;     ///< none: kDefaultCurvatureScalePercent of the diagonal
    CurvatureMethod curvature_method = CurvatureMethod::Divergence;
    IdSource ids = IdSource::Material;
    // PNG writing
    int png_compression = 1;
    PngFilter png_filter = PngFilter::Up;
    // height-map path
    std::optional<double> scale;         ///< texels per stored 1.0; none: the map's metadata, else 1
    HeightFilter filter = HeightFilter::Sobel;
    WrapMode wrap = WrapMode::Clamp;
    int channel = 0;
};

/// Default curvature scale: |H| = 1 / scale saturates the map; scale = this percentage of
/// the high poly's bounding-box diagonal (docs/maps.md says why).
constexpr double kDefaultCurvatureScalePercent = 2.0;

/// The options of a bake job, in the order `relief bake --help` lists them.
const OptionTable<BakeJob>& bake_job_options();

/// Checks what needs no file: exactly one of high and height, an output, option
/// combinations. Throws relief::Error (Usage).
void validate(const BakeJob& job);

/// Every file the job writes (the -o path and its siblings), in map order.
std::vector<std::string> output_paths(const BakeJob& job);
/// Every file the job reads.
std::vector<std::string> input_paths(const BakeJob& job);

/// Runs the bake: validates, loads (through ctx.cache when given), bakes, pads, writes every
/// map atomically. Throws relief::Error on bad input, usage or output; writes nothing then.
JobResult run(const BakeJob& job, const JobContext& ctx = {});

}  // namespace relief::jobs
