#pragma once
// A convert job: one relief texture (normal map, cosine map, height map, colour map or
// other data map) into another file: format and sample type, green convention, encoding,
// space and tangent frame (through a low poly), height to normal, size (filtered on the
// decoded vectors and renormalized), tiled MIP-mapped output with an optional length or
// Toksvig channel, colour conversions for colour maps only. docs/convert.md defines every
// option; convert_job_options() is the one table of them.
#include "bake/height_resample.h"
#include "bake/height_to_normal.h"
#include "bake/map_metadata.h"
#include "bake/padding.h"
#include "core/image_io.h"
#include "jobs/job.h"
#include "jobs/options.h"
#include "mesh/normal_interpolation.h"

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace relief::jobs {

struct Manifest;  // jobs/manifest.h

/// What the input holds. Auto: its relief:kind (normal, cosine, height; any other relief
/// kind is a data map), else a normal map (what other bakers write), or a data map when it
/// has one channel.
enum class MapKind { Auto, Normal, Cosine, Height, Color, Data };
std::string_view to_string(MapKind k);
std::optional<MapKind> parse_map_kind(std::string_view s);

/// How a normal map's channels encode it: the three bake/normal_encoding.h encodings and
/// the cosine lookup texture (bake/cosine_map.h).
enum class MapEncoding { Rgb, Polar, Octahedral, Cosine };
std::string_view to_string(MapEncoding e);
std::optional<MapEncoding> parse_map_encoding(std::string_view s);

/// What --store-variance writes in its extra channel.
enum class VarianceForm {
    Length,   ///< |mean of the unit normals over the texel's footprint| in [0, 1]
    Toksvig,  ///< Toksvig's factor L / (L + s (1 - L)) for the exponent s (--toksvig-exponent)
};
std::string_view to_string(VarianceForm v);
std::optional<VarianceForm> parse_variance_form(std::string_view s);

struct ConvertJob {
    std::string input;   ///< the map to convert
    std::string output;  ///< the file to write; its extension picks the format
    std::string mesh;    ///< low poly with UVs, for space and frame conversions

    // ---- what the input is (unset: its metadata, else other bakers' defaults) ----------
    MapKind input_kind = MapKind::Auto;
    std::optional<NormalSpace> input_space;
    std::optional<TangentFrame> input_frame;
    std::optional<GreenConvention> input_convention;
    std::optional<MapEncoding> input_encoding;
    bool assume_linear = false;  ///< read a data map tagged sRGB (or another curve) as linear

    // ---- height -> normal ----------------------------------------------------------------
    bool from_height = false;             ///< the input is a height map: make a normal map
    std::optional<double> scale;          ///< texels per stored 1.0; none: the map's metadata, else 1
    HeightFilter height_filter = HeightFilter::Sobel;
    int channel = 0;                      ///< the height map's channel holding the height
    WrapMode wrap = WrapMode::Clamp;      ///< edges: derivative filters, resizing, MIP levels

    // ---- what to write (unset: as the input) ---------------------------------------------
    std::optional<MapEncoding> encoding;
    std::optional<GreenConvention> convention;
    std::optional<NormalSpace> space;
    std::optional<TangentFrame> frame;
    std::optional<std::pair<int, int>> size;
    ResampleFilter filter = ResampleFilter::Box;
    std::optional<PixelType> depth;       ///< none: the input's if the format holds it, else the format's best
    bool no_dither = false;
    bool allow_lossy = false;             ///< let a data map go to JPEG (or another lossy format)
    bool mipmap = false;                  ///< tiled, MIP-mapped output (OpenEXR, TIFF)
    std::optional<int> tile;              ///< tile side; none: 64 with --mipmap, else scanlines
    bool store_variance = false;          ///< an extra channel with what each level's mean lost
    VarianceForm variance = VarianceForm::Length;
    double toksvig_exponent = 32.0;
    /// Instead of a normal map: the mean curvature of the relief the (tangent-space) map
    /// describes, one channel, 0.5 flat (bake/normal_map_curvature.h, docs/maps.md).
    bool to_curvature = false;
    double curvature_scale = 8.0;         ///< texels: |H| = 1 / this maps to 0 or 1

    // ---- frames through the low poly (--mesh) --------------------------------------------
    int samples = 1;
    NormalInterpolation low_normals = NormalInterpolation::Linear;
    int padding = 16;                     ///< texels outside the UV islands filled, or kInfinitePadding

    // ---- colour maps ---------------------------------------------------------------------
    std::string colorconfig;              ///< OCIO config file; empty: $OCIO, else relief's built-in sRGB one
    std::string from_colorspace;          ///< empty: the input's tag (sRGB, linear)
    std::string to_colorspace;            ///< empty: the input's space
};

/// The options of a convert job, in the order `relief convert --help` lists them.
const OptionTable<ConvertJob>& convert_job_options();

/// Checks what needs no file: an input and an output, option combinations. Throws
/// relief::Error (Usage).
void validate(const ConvertJob& job);
std::vector<std::string> output_paths(const ConvertJob& job);
std::vector<std::string> input_paths(const ConvertJob& job);
/// The up-to-date key (jobs/job_key.h) of the job.
std::string job_key(const ConvertJob& job);

/// Reads, converts and writes the map atomically. Throws relief::Error on bad input, usage
/// or output; writes nothing then.
JobResult run(const ConvertJob& job, const JobContext& ctx = {});

/// `relief convert IN... -o PATTERN`: one job per input with `proto`'s options, its output
/// the pattern with that input's placeholders substituted ({path}, {name}, {stem}, {ext},
/// {dir}, as in a batch manifest's foreach). Throws relief::Error (Usage) when two inputs
/// would write the same file (a pattern without placeholders for several inputs).
Manifest convert_manifest(const ConvertJob& proto, const std::vector<std::string>& inputs);

}  // namespace relief::jobs
