// The convert job: option table, validation and the run (docs/convert.md).
#include <fmt/format.h>

#include "jobs/convert_job.h"

#include "bake/cosine_map.h"
#include "bake/normal_encoding.h"
#include "bake/normal_image.h"
#include "bake/ray_bake.h"
#include "bake/normal_map_curvature.h"
#include "core/name_table.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_metadata.h"
#include "core/memory_budget.h"
#include "core/parallel.h"
#include "core/version.h"
#include "jobs/cache.h"
#include "jobs/common_options.h"
#include "jobs/job_key.h"
#include "jobs/manifest.h"
#include "jobs/report_format.h"
#include "mesh/load.h"
#include "shade/colour.h"
#include "shade/maps.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <set>

namespace relief::jobs {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }


constexpr std::array<std::pair<MapKind, std::string_view>, 6> kKinds{{{MapKind::Auto, "auto"},
                                                                       {MapKind::Normal, "normal"},
                                                                       {MapKind::Cosine, "cosine"},
                                                                       {MapKind::Height, "height"},
                                                                       {MapKind::Color, "color"},
                                                                       {MapKind::Data, "data"}}};
constexpr std::array<std::pair<MapEncoding, std::string_view>, 4> kEncodings{{{MapEncoding::Rgb, "rgb"},
                                                                               {MapEncoding::Polar, "polar"},
                                                                               {MapEncoding::Octahedral, "octahedral"},
                                                                               {MapEncoding::Cosine, "cosine"}}};
constexpr std::array<std::pair<VarianceForm, std::string_view>, 2> kVariances{
    {{VarianceForm::Length, "length"}, {VarianceForm::Toksvig, "toksvig"}}};

}  // namespace

std::string_view to_string(MapKind k) { return name_in(kKinds, k); }
std::optional<MapKind> parse_map_kind(std::string_view s) { return parse_in(kKinds, s); }
std::string_view to_string(MapEncoding e) { return name_in(kEncodings, e); }
std::optional<MapEncoding> parse_map_encoding(std::string_view s) { return parse_in(kEncodings, s); }
std::string_view to_string(VarianceForm v) { return name_in(kVariances, v); }
std::optional<VarianceForm> parse_variance_form(std::string_view s) { return parse_in(kVariances, s); }

namespace {

std::vector<MapEncoding> all_encodings() {
    return {MapEncoding::Rgb, MapEncoding::Polar, MapEncoding::Octahedral, MapEncoding::Cosine};
}

OptionTable<ConvertJob> make_convert_options() {
    using J = ConvertJob;
    OptionTable<J> t;
    auto add = [&t](Option<J> o) -> Option<J>& {
        t.push_back(std::move(o));
        return t.back();
    };
    add(string_option<J>("input", &J::input,
                         "The map to convert (any format OpenImageIO reads); several: relief convert IN... -o PATTERN",
                         PathRole::Input))
        .positional = true;
    add(string_option<J>("output", &J::output,
                         "Output file; its extension picks the format. With several inputs a pattern: {stem}, "
                         "{name}, {ext}, {dir}, {path}",
                         PathRole::Output))
        .alias = "-o";
    add(choice_option<J>("input-kind", &J::input_kind,
                         std::vector{MapKind::Auto, MapKind::Normal, MapKind::Cosine, MapKind::Height, MapKind::Color,
                                     MapKind::Data},
                         parse_map_kind, [](MapKind v) { return to_string(v); },
                         "What the input holds (auto: its relief:kind, else a normal map; one channel: data). "
                         "color maps get colour conversions, nothing else does"));
    {
        Option<J> o = flag_option<J>("from-height", &J::from_height,
                                     "The input is a height map: write the normal map of its relief (the bake's "
                                     "filters: --height-filter, --scale, --wrap, --channel)");
        add(std::move(o));
    }
    add(string_option<J>("mesh", &J::mesh,
                         "Low poly with UVs: carries the map between tangent (MikkTSpace or normal-only) and object "
                         "space through its UV layout, as the bake samples it",
                         PathRole::Input));
    add(optional_choice_option<J>("encoding", &J::encoding, all_encodings(), parse_map_encoding,
                                  [](MapEncoding v) { return to_string(v); },
                                  "Output encoding (default: the input's; rgb for --from-height)"));
    add(optional_choice_option<J>("convention", &J::convention,
                                  std::vector{GreenConvention::OpenGL, GreenConvention::DirectX},
                                  parse_green_convention, [](GreenConvention v) { return to_string(v); },
                                  "Output green convention (default: the input's)"));
    add(optional_choice_option<J>("space", &J::space, std::vector{NormalSpace::Tangent, NormalSpace::Object},
                                  parse_normal_space, [](NormalSpace v) { return to_string(v); },
                                  "Output space (default: the input's; another needs --mesh)"));
    add(optional_choice_option<J>("frame", &J::frame, std::vector{TangentFrame::MikkTSpace, TangentFrame::NormalOnly},
                                  parse_tangent_frame, [](TangentFrame v) { return to_string(v); },
                                  "Output tangent frame (default: the input's; another needs --mesh)"));
    add(size_option<J>("size", &J::size, kMaxBakeSide,
                       fmt::format("Output size N or WxH, 1..{} (default: the input's); normal maps are filtered as "
                                   "decoded vectors and renormalized",
                                   kMaxBakeSide)));
    add(choice_option<J>("filter", &J::filter, std::vector{ResampleFilter::Box, ResampleFilter::Lanczos},
                         parse_resample_filter, [](ResampleFilter v) { return to_string(v); },
                         "Resize and MIP filter: box (footprint mean) or lanczos (Lanczos-3)"));
    add(depth_option<J>(&J::depth, "Sample type (default: the input's if the format holds it, else PNG/TIFF 16, EXR half); one "
                 "the format cannot hold is an error"));
    add(flag_option<J>("no-dither", &J::no_dither,
                       "Do not dither when reducing the depth (16 or float to 8, float or half to 16)"));
    add(flag_option<J>("mipmap", &J::mipmap,
                       "Tiled, MIP-mapped output (OpenEXR, TIFF), each level from the decoded vectors of the one "
                       "above, renormalized"));
    {
        Option<J> o;
        o.name = "tile";
        o.type = OptionType::Integer;
        o.help = "Tile side in texels, a multiple of 16 in 16..4096 (default 64 with --mipmap; alone: tiled, "
                 "one level)";
        o.set = [](J& j, const std::string& v) {
            const long long n = parse_integer_value("tile", v, 16, 4096);
            if (n % 16 != 0)
                throw Error(option_error_prefix("tile", v) + "must be a multiple of 16 (TIFF's tiles are)",
                            ErrorKind::Usage);
            j.tile = static_cast<int>(n);
        };
        o.get = [](const J& j) { return j.tile ? std::to_string(*j.tile) : std::string(); };
        add(std::move(o));
    }
    add(flag_option<J>("store-variance", &J::store_variance,
                       "Add a channel with what each texel's mean lost (--variance): for specular anti-aliasing"));
    add(choice_option<J>("variance", &J::variance, std::vector{VarianceForm::Length, VarianceForm::Toksvig},
                         parse_variance_form, [](VarianceForm v) { return to_string(v); },
                         "What --store-variance stores: length (of the mean unit normal) or toksvig (factor for "
                         "--toksvig-exponent)"));
    add(number_option<J>("toksvig-exponent", &J::toksvig_exponent, 1e-3, 1e6,
                         "Specular exponent s of --variance toksvig: factor L / (L + s (1 - L))"));
    add(flag_option<J>("curvature", &J::to_curvature,
                       "Write the mean curvature of the relief the tangent-space map describes (one channel, 0.5 "
                       "flat, brighter on bumps) instead of a normal map"));
    add(number_option<J>("curvature-scale", &J::curvature_scale, 1e-3, 1e6,
                         "--curvature: texels; a mean curvature of 1 / this (a bump of that radius) maps to 1, "
                         "its negative to 0"));
    add(flag_option<J>("allow-lossy", &J::allow_lossy,
                       "Allow a lossy format (JPEG, WebP, ...) for a normal, height or data map"));
    add(flag_option<J>("assume-linear", &J::assume_linear,
                       "Read a data map tagged sRGB (or with a gamma or ICC profile) as the linear data it holds"));
    add(optional_choice_option<J>("input-encoding", &J::input_encoding, all_encodings(), parse_map_encoding,
                                  [](MapEncoding v) { return to_string(v); },
                                  "Input encoding (default: its metadata, else rgb)"));
    add(optional_choice_option<J>("input-convention", &J::input_convention,
                                  std::vector{GreenConvention::OpenGL, GreenConvention::DirectX},
                                  parse_green_convention, [](GreenConvention v) { return to_string(v); },
                                  "Input green convention (default: its metadata, else gl)"));
    add(optional_choice_option<J>("input-space", &J::input_space, std::vector{NormalSpace::Tangent, NormalSpace::Object},
                                  parse_normal_space, [](NormalSpace v) { return to_string(v); },
                                  "Input space (default: its metadata, else tangent)"));
    add(optional_choice_option<J>("input-frame", &J::input_frame,
                                  std::vector{TangentFrame::MikkTSpace, TangentFrame::NormalOnly}, parse_tangent_frame,
                                  [](TangentFrame v) { return to_string(v); },
                                  "Input tangent frame (default: its metadata, else mikktspace)"));
    add(optional_number_option<J>("scale", &J::scale, -1e9, 1e9,
                                  "--from-height: height in texels of a stored value of 1 (default: from the map's "
                                  "relief:height_scale and relief:extent metadata, else 1)"));
    add(choice_option<J>("height-filter", &J::height_filter,
                         std::vector{HeightFilter::CentralDifference, HeightFilter::Sobel, HeightFilter::Scharr,
                                     HeightFilter::MultiScale},
                         parse_height_filter, [](HeightFilter v) { return to_string(v); },
                         "--from-height: derivative filter (the bake's --filter)"));
    add(integer_option<J>("channel", &J::channel, 0, 63, "--from-height: the channel holding the height"));
    add(choice_option<J>("wrap", &J::wrap, std::vector{WrapMode::Periodic, WrapMode::Clamp, WrapMode::Mirror},
                         parse_wrap_mode, [](WrapMode v) { return to_string(v); },
                         "Edges, for the height filters, resizing and MIP levels (and the texture's wrap modes)"));
    add(integer_option<J>("samples", &J::samples, 1, kMaxBakeSamples,
                          "--mesh: N x N samples per texel of the UV layout"));
    add(choice_option<J>("low-normals", &J::low_normals, all_normal_interpolations(), parse_normal_interpolation,
                         [](NormalInterpolation v) { return to_string(v); },
                         "--mesh: the low poly's normal interpolation (the normal-only frame)"));
    add(padding_option<J>(&J::padding, "--mesh: texels filled around the UV islands, or 'inf'"));
    add(string_option<J>("colorconfig", &J::colorconfig,
                         "Colour maps: OCIO config (default: $OCIO, else relief's built-in sRGB config)",
                         PathRole::Input));
    add(string_option<J>("from-colorspace", &J::from_colorspace,
                         "Colour maps: the input's colour space (default: its tag, as OpenImageIO reports it)"));
    add(string_option<J>("to-colorspace", &J::to_colorspace,
                         "Colour maps: the output's colour space (default: the input's)"));
    return t;
}

}  // namespace

const OptionTable<ConvertJob>& convert_job_options() {
    static const OptionTable<ConvertJob> table = make_convert_options();
    return table;
}

void validate(const ConvertJob& o) {
    if (o.input.empty()) throw Error("relief convert needs an input map (IN)", ErrorKind::Usage);
    if (o.output.empty()) throw Error("-o OUT is required", ErrorKind::Usage);
    if (o.from_height && o.input_kind != MapKind::Auto && o.input_kind != MapKind::Height)
        throw Error(fmt::format("--from-height reads a height map, but --input-kind says {}", to_string(o.input_kind)),
                    ErrorKind::Usage);
    if (o.encoding == MapEncoding::Cosine && o.space == NormalSpace::Object)
        throw Error("--encoding cosine is a tangent-space map (tilt from the surface normal); it has no object-space "
                    "form", ErrorKind::Usage);
    if (o.encoding == MapEncoding::Cosine && o.convention == GreenConvention::DirectX)
        throw Error("--encoding cosine has no green convention: its azimuth always runs from +u towards +v "
                    "(docs/maps.md section 4)", ErrorKind::Usage);
    if (o.variance == VarianceForm::Toksvig && !o.store_variance)
        throw Error("--variance toksvig needs --store-variance", ErrorKind::Usage);
    if (o.to_curvature) {
        for (const auto& [given, name] : {std::pair{o.encoding.has_value(), "--encoding"},
                                          {o.convention.has_value(), "--convention"},
                                          {o.store_variance, "--store-variance"},
                                          {o.mipmap, "--mipmap"}})
            if (given)
                throw Error(fmt::format("--curvature writes a one-channel curvature map; {} describes a normal map",
                                        name), ErrorKind::Usage);
        if (o.space == NormalSpace::Object)
            throw Error("--curvature reads the relief of a tangent-space map; --space object has none",
                        ErrorKind::Usage);
    } else if (o.curvature_scale != 8.0) {
        throw Error("--curvature-scale needs --curvature", ErrorKind::Usage);
    }
}

std::vector<std::string> output_paths(const ConvertJob& job) { return {job.output}; }

std::vector<std::string> input_paths(const ConvertJob& job) {
    return option_paths(convert_job_options(), job, PathRole::Input);
}

std::string job_key(const ConvertJob& job) {
    return job_key_of("convert", canonical_options(convert_job_options(), job, false), input_paths(job));
}

Manifest convert_manifest(const ConvertJob& proto, const std::vector<std::string>& inputs) {
    if (inputs.empty()) throw Error("relief convert needs an input map (IN)", ErrorKind::Usage);
    Manifest m;
    m.path = "relief convert";
    std::map<std::string, std::string> writer_of;  // canonical output -> input
    for (std::size_t i = 0; i < inputs.size(); ++i) {
        ConvertJob job = proto;
        job.input = inputs[i];
        const std::string where = fmt::format("relief convert: input {} ({})", i + 1, inputs[i]);
        job.output = substitute_placeholders(proto.output, file_placeholders(inputs[i]), where);
        validate(job);
        const std::string canonical = fs::weakly_canonical(job.output).string();
        const auto [it, fresh] = writer_of.emplace(canonical, inputs[i]);
        if (!fresh)
            throw Error(fmt::format("-o '{}': {} and {} would both write {}{}", proto.output, it->second, inputs[i],
                                    job.output,
                                    proto.output.find('{') == std::string::npos
                                        ? " (give a pattern such as out/{stem}.exr for several inputs)"
                                        : ""),
                        ErrorKind::Usage);
        m.jobs.push_back({"convert:" + job.output, where, AnyJob(std::move(job))});
    }
    return m;
}

// ---- the run ----------------------------------------------------------------------------

namespace {

std::string lower_ext(const std::string& path) {
    std::string e = fs::path(path).extension().string();
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
    return e;
}

bool lossy_format(const std::string& path) {
    static const std::set<std::string> kLossy{".jpg", ".jpeg", ".jpe",  ".jfif", ".jif", ".webp",
                                              ".heic", ".heif", ".avif", ".jp2",  ".j2k", ".j2c"};
    return kLossy.count(lower_ext(path)) > 0;
}

int max_channels(const std::string& path) {
    const std::string e = lower_ext(path);
    if (e == ".png") return 4;
    if (lossy_format(path) || e == ".bmp") return 3;
    return 64;
}

std::optional<PixelType> pixel_type_named(const std::string& name) {
    if (name == "uint8") return PixelType::UInt8;
    if (name == "uint16") return PixelType::UInt16;
    if (name == "half") return PixelType::Half;
    if (name == "float") return PixelType::Float;
    return std::nullopt;
}

bool is_integer(PixelType t) { return t == PixelType::UInt8 || t == PixelType::UInt16; }
int bits_of(PixelType t) { return t == PixelType::UInt8 ? 8 : t == PixelType::Float ? 32 : 16; }

// The tangent frame of a map, as the bake's frame code knows it.
UvNormalsFrame frame_of(NormalSpace space, TangentFrame frame) {
    if (space == NormalSpace::Object) return UvNormalsFrame::Object;
    return frame == TangentFrame::MikkTSpace ? UvNormalsFrame::MikkTSpace : UvNormalsFrame::NormalOnly;
}

std::string wrap_mode_name(WrapMode w) {
    switch (w) {
        case WrapMode::Periodic: return "periodic";
        case WrapMode::Clamp: return "clamp";
        case WrapMode::Mirror: return "mirror";
    }
    return "clamp";
}

// How a normal map is laid out: its space, tangent frame, green convention and encoding.
struct NormalLayout {
    NormalSpace space = NormalSpace::Tangent;
    TangentFrame frame = TangentFrame::MikkTSpace;
    GreenConvention green = GreenConvention::OpenGL;
    MapEncoding encoding = MapEncoding::Rgb;
};

std::string describe(const NormalLayout& l) {
    if (l.encoding == MapEncoding::Cosine) return fmt::format("cosine, {}", to_string(l.frame));
    if (l.space == NormalSpace::Object) return fmt::format("object {}", to_string(l.encoding));
    return fmt::format("tangent {} {} {}", to_string(l.frame), to_string(l.encoding), to_string(l.green));
}

// Everything the run decides before it converts anything.
struct Plan {
    MapKind kind = MapKind::Normal;     // of the input, resolved
    NormalLayout in, out;               // normal and cosine maps
    int in_w = 0, in_h = 0, out_w = 0, out_h = 0;
    PixelType out_type = PixelType::UInt16;
    bool dither = false;
    bool resize = false, mip = false;
    int tile = 0;
    // Normal and cosine maps (plan_layouts):
    bool same_frame = true;        // no frame or space change (no --mesh needed)
    bool same_green = true;
    bool xy_to_rgb = false;        // a two-channel X, Y map made rgb
    bool unchanged_texels = true;  // the channels as read (at most a green flip)
};

// The texel's stored length L, or Toksvig's factor L / (L + s (1 - L)) (Toksvig 2005).
float variance_value(float length, const ConvertJob& o) {
    if (o.variance == VarianceForm::Length) return length;
    const double l = length, s = o.toksvig_exponent;
    const double d = l + s * (1.0 - l);
    return d > 0.0 ? static_cast<float>(l / d) : 0.0f;
}

// The first `n` channels of an image.
Image first_channels(const Image& img, int n) {
    if (img.channels == n) return img;
    Image out(img.width, img.height, n);
    out.attributes = img.attributes;
    const std::size_t texels = static_cast<std::size_t>(img.width) * img.height;
    for (std::size_t i = 0; i < texels; ++i)
        std::copy_n(img.pixels.data() + i * img.channels, n, out.pixels.data() + i * n);
    return out;
}

Image channel_of(const Image& img, int c) {
    Image out(img.width, img.height, 1);
    const std::size_t texels = static_cast<std::size_t>(img.width) * img.height;
    for (std::size_t i = 0; i < texels; ++i) out.pixels[i] = img.pixels[i * img.channels + c];
    return out;
}

std::shared_ptr<const CachedMesh> load_low(const JobContext& ctx, const std::string& path) {
    MeshLoadOptions lo;
    lo.require_uvs = true;
    if (ctx.cache) return ctx.cache->mesh(path, lo);
    auto m = std::make_shared<CachedMesh>();
    m->mesh = load_mesh(path, lo, &m->report);
    return m;
}

// Unit normals (OpenGL green) carried from one frame into another through the low poly's
// UV layout, sampled as the bake samples it (bake_from_uv_normals); texels outside its UV
// islands are padded by --padding.
Image convert_frames(const Image& normals, const NormalLayout& from, const NormalLayout& to, const Mesh& low,
                     const ConvertJob& o, const JobContext& ctx, const JobLog& log, JobResult& result) {
    BakeSettings s;
    s.width = normals.width;
    s.height = normals.height;
    s.samples = o.samples;
    s.frame = to.frame;
    s.green = GreenConvention::OpenGL;
    s.low_normals = o.low_normals;
    s.nthreads = ctx.threads;
    s.want_object = to.space == NormalSpace::Object;
    s.want_tangent = to.space == NormalSpace::Tangent;
    s.want_coverage = false;
    s.want_distance = false;
    s.progress = [&ctx](double) { check_stop(ctx); };
    BakeResult r = bake_from_uv_normals(low, normals, frame_of(from.space, from.frame), s);
    Image out = std::move(to.space == NormalSpace::Object ? r.object : r.tangent);
    std::vector<uint8_t> known(r.texel_state.size());
    for (std::size_t i = 0; i < known.size(); ++i) known[i] = r.texel_state[i] == TexelState::Baked;
    PaddingOptions po;
    po.radius_px = o.padding;
    const int64_t padded = pad_images({{&out, 3}}, known, po);
    if (r.stats.overlap_samples > 0)
        log.warning(fmt::format("{}: {} samples lie in overlapping UV triangles; the lowest-numbered triangle was "
                                "used there", o.mesh, group_digits(r.stats.overlap_samples)));
    log.info(fmt::format("relief convert: {} -> {} through {}'s UV layout: {} of {} texels covered, {} padded",
                         describe(from), describe(to), o.mesh, group_digits(r.stats.texels_covered),
                         group_digits(r.stats.texels), group_digits(padded)));
    result.statistics.push_back({"texels_covered", double(r.stats.texels_covered)});
    result.statistics.push_back({"texels_padded", double(padded)});
    return out;
}

// Options that only mean something for normal maps, named for the error a colour or data
// map gets when one is given.
std::vector<std::string> normal_map_options_given(const ConvertJob& o) {
    std::vector<std::string> v;
    if (o.encoding) v.push_back("--encoding");
    if (o.convention) v.push_back("--convention");
    if (o.space) v.push_back("--space");
    if (o.frame) v.push_back("--frame");
    if (!o.mesh.empty()) v.push_back("--mesh");
    if (o.store_variance) v.push_back("--store-variance");
    if (o.to_curvature) v.push_back("--curvature");
    if (o.input_encoding) v.push_back("--input-encoding");
    if (o.input_convention) v.push_back("--input-convention");
    if (o.input_space) v.push_back("--input-space");
    if (o.input_frame) v.push_back("--input-frame");
    return v;
}

// The input's kind, and why: the options, its relief:kind, its channel count, or the default.
std::pair<MapKind, std::string> resolve_kind(const ConvertJob& o, const ImageFileInfo& info) {
    if (o.from_height) return {MapKind::Height, "--from-height"};
    if (o.input_kind != MapKind::Auto) return {o.input_kind, "--input-kind"};
    if (o.input_encoding == MapEncoding::Cosine) return {MapKind::Cosine, "--input-encoding cosine"};
    const auto it = info.relief.find(kMetaKind);
    const std::string k = it == info.relief.end() ? std::string() : it->second;
    const std::string why = fmt::format("its relief:kind '{}'", k);
    if (k == "normal") return {MapKind::Normal, why};
    if (k == kCosineMapKind) return {MapKind::Cosine, why};
    if (k == "height") return {MapKind::Height, why};
    if (!k.empty()) return {MapKind::Data, why};
    if (info.channels == 1) return {MapKind::Data, "it has one channel"};
    return {MapKind::Normal, "no relief metadata: other bakers' normal map"};
}

std::string kind_text(MapKind k, bool from_height) {
    if (from_height) return "height map (to a normal map)";
    switch (k) {
        case MapKind::Normal: return "normal map";
        case MapKind::Cosine: return "cosine map";
        case MapKind::Height: return "height map";
        case MapKind::Color: return "colour map";
        default: return "data map";
    }
}

// The input's layout: its metadata (cosine maps: tangent space, their frame, no green),
// overridden by --input-*.
NormalLayout input_layout(const ConvertJob& o, const ImageFileInfo& info, MapKind kind) {
    Image raw;  // the header's relief attributes: the layout is known before any pixel is read
    raw.attributes = info.relief;
    NormalLayout l;
    if (kind == MapKind::Cosine) {
        if (o.input_space == NormalSpace::Object)
            throw Error(o.input + ": a cosine map is a tangent-space map; --input-space object does not apply",
                        ErrorKind::Usage);
        if (o.input_convention == GreenConvention::DirectX)
            throw Error(o.input + ": a cosine map has no green convention (its azimuth runs from +u towards +v); "
                                  "--input-convention dx does not apply",
                        ErrorKind::Usage);
        l.encoding = MapEncoding::Cosine;
        const std::string f = raw.attribute(kMetaFrame);
        if (!f.empty()) {
            const auto pf = parse_tangent_frame(f);
            if (!pf) throw Error(o.input + ": unknown relief:frame value '" + f + "'");
            l.frame = *pf;
        }
        if (o.input_frame) l.frame = *o.input_frame;
        return l;
    }
    if (raw.attribute(kMetaKind) != "normal") raw.attributes.erase(kMetaKind);  // --input-kind normal
    const NormalMapInfo ni = get_normal_map_info(raw, o.input);
    l.space = o.input_space.value_or(ni.space);
    l.frame = o.input_frame.value_or(ni.frame);
    l.green = o.input_convention.value_or(ni.green);
    l.encoding = ni.encoding == NormalEncoding::Rgb          ? MapEncoding::Rgb
                 : ni.encoding == NormalEncoding::Polar      ? MapEncoding::Polar
                                                             : MapEncoding::Octahedral;
    if (o.input_encoding) l.encoding = *o.input_encoding;
    return l;
}

NormalEncoding normal_encoding(MapEncoding e) {
    return e == MapEncoding::Polar ? NormalEncoding::Polar
           : e == MapEncoding::Octahedral ? NormalEncoding::Octahedral
                                          : NormalEncoding::Rgb;
}

// The input's and the output's layouts of a normal or cosine map, and what changes between
// them, from the header alone: a conversion relief refuses reads no pixels.
void plan_layouts(const ConvertJob& o, const ImageFileInfo& info, Plan& p) {
    if (o.from_height) p.in = NormalLayout{};  // height_to_normals: MikkTSpace (u, v), OpenGL green
    else p.in = input_layout(o, info, p.kind);
    if (p.in.encoding == MapEncoding::Cosine && info.channels < kCosineMapChannels)
        throw Error(fmt::format("{}: has {} channels; a cosine map has {} (bake/cosine_map.h)", o.input, info.channels,
                                kCosineMapChannels));
    p.out.encoding = o.encoding.value_or(o.from_height ? MapEncoding::Rgb : p.in.encoding);
    p.out.space = o.space.value_or(p.in.space);
    p.out.frame = o.frame.value_or(p.in.frame);
    p.out.green = o.convention.value_or(p.in.green);
    if (p.out.encoding == MapEncoding::Cosine) {
        if (p.out.space == NormalSpace::Object)
            throw Error(fmt::format("{}: is object space; a cosine map is a tangent-space map: add --space "
                                    "tangent (with --mesh)", o.input), ErrorKind::Usage);
        if (o.convention == GreenConvention::DirectX)
            throw Error("--encoding cosine has no green convention", ErrorKind::Usage);
        p.out.green = GreenConvention::OpenGL;
    }
    if (p.out.space == NormalSpace::Object && o.convention)
        throw Error("--convention applies to tangent-space maps; the output is object space", ErrorKind::Usage);
    if (p.in.encoding == MapEncoding::Cosine && p.out.encoding != MapEncoding::Cosine && !o.convention)
        p.out.green = GreenConvention::OpenGL;
    const bool tangent_out = p.out.space == NormalSpace::Tangent;
    p.same_frame = p.out.space == p.in.space && (!tangent_out || p.out.frame == p.in.frame);
    p.same_green = !tangent_out || p.out.green == p.in.green;
    // A two-channel X, Y map (rgb without Z) becomes rgb when --encoding says so.
    p.xy_to_rgb = !o.from_height && p.in.encoding == MapEncoding::Rgb && info.channels == 2 && o.encoding.has_value();
    p.unchanged_texels = p.same_frame && !p.resize && !p.mip && !o.store_variance && !o.from_height &&
                         p.out.encoding == p.in.encoding && !p.xy_to_rgb && !o.to_curvature;
    if (o.to_curvature && p.out.space != NormalSpace::Tangent)
        throw Error(fmt::format("{}: is an object-space map; --curvature reads the relief of a tangent-space map "
                                "(add --space tangent --mesh LOW to convert it first)", o.input),
                    ErrorKind::Usage);
    if (!p.same_frame && o.mesh.empty())
        throw Error(fmt::format("{} -> {} needs the low poly (--mesh LOW): the tangent frames come from its UV "
                                "layout", describe(p.in), describe(p.out)),
                    ErrorKind::Usage);
    if (!p.same_frame && !o.mesh.empty() && !fs::exists(o.mesh))
        throw Error(o.mesh + ": no such file (--mesh)", ErrorKind::Input);
}

// The output's channel count, from the plan (what the run below makes of the input's channels).
int output_channels(const ConvertJob& o, const ImageFileInfo& info, const Plan& p, bool normal_kind) {
    if (!normal_kind || p.unchanged_texels) return info.channels;  // the channels as read
    if (o.to_curvature) return 1;
    const bool exr = lower_ext(o.output) == ".exr";
    int n = p.out.encoding == MapEncoding::Cosine ? kCosineMapChannels
            : p.out.encoding == MapEncoding::Rgb  ? 3
            : exr || o.store_variance            ? 2
                                                  : 3;  // a zero third channel (encode_normal_image)
    if (!o.from_height && p.in.encoding == MapEncoding::Rgb && p.out.encoding == MapEncoding::Rgb && info.channels >= 4)
        ++n;  // rgb's alpha goes along
    if (o.store_variance) ++n;
    return n;
}

void check_channel_count(const ConvertJob& o, int channels) {
    if (channels > max_channels(o.output))
        throw Error(fmt::format("{}: a {} file holds at most {} channels; this map has {}{} (write .exr or .tif)",
                                o.output, lower_ext(o.output).substr(1), max_channels(o.output), channels,
                                o.store_variance ? " with its variance channel" : ""),
                    ErrorKind::Usage);
}

// Decoded unit normals (3 channels, OpenGL green) of a normal or cosine map.
Image decode_input(const ConvertJob& o, Image&& raw, const NormalLayout& in, const JobLog& log) {
    if (in.encoding == MapEncoding::Cosine) {
        if (raw.channels < kCosineMapChannels)
            throw Error(fmt::format("{}: has {} channels; a cosine map has {} (bake/cosine_map.h)", o.input,
                                    raw.channels, kCosineMapChannels));
        return normals_from_cosine_map(first_channels(raw, kCosineMapChannels));
    }
    NormalMapOverrides ov;
    ov.space = in.space;
    ov.frame = in.frame;
    ov.green = in.green;
    // Not for a plain rgb map: a two-channel one without relief metadata is then read as
    // X, Y with Z reconstructed (shade/maps.h), as relief shade reads it.
    if (in.encoding != MapEncoding::Rgb || o.input_encoding) ov.encoding = normal_encoding(in.encoding);
    MapReport report;
    if (raw.attribute(kMetaKind) != "normal") raw.attributes.erase(kMetaKind);  // --input-kind normal
    const LoadedNormalMap m = decode_normal_map(std::move(raw), o.input, ov, TextureWrap::Clamp, report);
    for (const std::string& w : report.warnings) log.warning(w);
    return texture_to_image(m.texture);
}

// The green flip of a tangent-space map done on its channels, exactly: rgb 1 - G, polar's
// azimuth 1 - c1 (beta -> 2 pi - beta), hemi-octahedral's two channels swapped.
void flip_green_in_channels(Image& img, MapEncoding e) {
    const std::size_t n = static_cast<std::size_t>(img.width) * img.height;
    const int c = img.channels;
    for (std::size_t i = 0; i < n; ++i) {
        float* t = img.pixels.data() + i * c;
        if (e == MapEncoding::Octahedral) std::swap(t[0], t[1]);
        else t[1] = 1.0f - t[1];
    }
}

// Premultiplies (or un-premultiplies) the colour channels of an RGBA image by its alpha:
// colour maps with alpha are filtered premultiplied, so transparent texels add no colour.
void premultiply(Image& img, bool forward) {
    if (img.channels < 4) return;
    const std::size_t n = static_cast<std::size_t>(img.width) * img.height;
    for (std::size_t i = 0; i < n; ++i) {
        float* t = img.pixels.data() + i * img.channels;
        const float a = t[3];
        for (int c = 0; c < 3; ++c) {
            if (forward) t[c] *= a;
            else t[c] = a > 0.0f ? t[c] / a : 0.0f;
        }
    }
}

// An OpenImageIO colour-space name as the colour config spells it.
std::string config_space_name(const std::string& reported, const ColourOptions& colour) {
    std::string l = reported;
    std::transform(l.begin(), l.end(), l.begin(), [](unsigned char c) { return std::tolower(c); });
    if (l.empty() || l == "linear" || l == "scene_linear" || l == "scene-linear") return scene_linear_space(colour);
    if (l == "srgb") return "sRGB";
    return reported;
}

// Rough peak memory of a conversion, bytes, beyond the process's baseline: the input as
// float, its decoded vectors twice (texture and image), the output's vectors, encoded levels
// and one quantized copy; what OpenImageIO holds while reading (one native copy) on top.
// Measured against the peak RSS in docs/convert.md ("Memory").
uint64_t estimate_convert_bytes(const ImageFileInfo& info, int out_w, int out_h, bool mip) {
    const double in = double(info.width) * info.height, out = double(out_w) * out_h * (mip ? 4.0 / 3.0 : 1.0);
    const double floats = 4.0 * (in * (info.channels + 4 + 3) + out * (3 + 3 + 6)) + 2.0 * out * 6;
    const double native = in * info.channels * 4.0;  // at most a float copy while decoding
    const double total = floats + native;
    return total >= 1.8e19 ? UINT64_MAX : static_cast<uint64_t>(total);
}

// Refuses, before anything is read or allocated, a conversion that does not fit the memory
// budget (core/memory_budget.h: --max-memory, by default 75 % of the machine's or cgroup's).
void check_memory(const ImageFileInfo& info, int out_w, int out_h, bool mip) {
    check_memory_budget(add_sat(kProcessBaselineBytes, estimate_convert_bytes(info, out_w, out_h, mip)),
                        fmt::format("converting {} ({}x{} to {}x{}{})", info.path, info.width, info.height, out_w,
                                    out_h, mip ? " with MIP levels" : ""));
}

// The relief:* metadata of the output: the input's, updated.
void finish_metadata(Image& top, const Image& raw, const ConvertJob& o, const Plan& p, bool normal_out,
                     const std::string& options_text, int levels) {
    std::map<std::string, std::string> a;
    for (const auto& [k, v] : raw.attributes)
        if (k.rfind("relief:", 0) == 0) a[k] = v;
    // What described the input's extra channels and levels is made again below (or gone).
    for (const char* k : {"relief:variance", "relief:variance-channel", "relief:toksvig-exponent", "relief:mip-levels"})
        a.erase(k);
    if (normal_out) {
        // The output's description (top's own keys) replaces the input's; keys of another
        // kind of map (a height map's scale) go with a change of kind.
        const bool kind_changed = raw.attribute(kMetaKind) != top.attribute(kMetaKind);
        for (const char* k : {kMetaKind, kMetaSpace, kMetaFrame, kMetaGreen, kMetaEncoding, kMetaLayout}) a.erase(k);
        if (kind_changed)
            for (const char* k : {"relief:height_scale", "relief:extent", "relief:units"}) a.erase(k);
        for (const auto& [k, v] : top.attributes) a[k] = v;
    }
    a[kMetaGenerator] = std::string("relief ") + version();
    a["relief:size"] = fmt::format("{}x{}", p.out_w, p.out_h);
    a["relief:source"] = o.input;
    const auto old = raw.attributes.find("relief:conversion");
    a["relief:conversion"] = old == raw.attributes.end() ? options_text : old->second + " | " + options_text;
    if (levels > 1) a["relief:mip-levels"] = std::to_string(levels);
    top.attributes = std::move(a);
}

}  // namespace

JobResult run(const ConvertJob& o, const JobContext& ctx) {
    const auto t_all = Clock::now();
    JobResult result;
    const JobLog log(ctx, result);
    validate(o);

    // ---- everything that needs no pixels --------------------------------------------------
    check_writable_path(o.output);
    if (!can_write_image_format(o.output))
        throw Error(o.output + ": no image format writes this extension (use .png, .exr, .tif, ...)",
                    ErrorKind::Usage);
    if (o.mipmap && !can_write_mipmaps(o.output))
        throw Error(o.output + ": --mipmap writes tiled MIP-mapped OpenEXR or TIFF files (.exr, .tif, .tx)",
                    ErrorKind::Usage);
    {
        std::error_code ec;
        if (fs::exists(o.output, ec) && fs::equivalent(o.input, o.output, ec))
            throw Error(fmt::format("{}: -o names the input itself; write the conversion to another file",
                                    o.output), ErrorKind::Usage);
    }
    auto t0 = Clock::now();
    const ImageFileInfo info = read_image_file_info(o.input);

    Plan p;
    p.in_w = info.width;
    p.in_h = info.height;
    std::tie(p.out_w, p.out_h) = o.size.value_or(std::pair<int, int>{info.width, info.height});
    p.resize = p.out_w != p.in_w || p.out_h != p.in_h;
    p.mip = o.mipmap;
    p.tile = o.tile.value_or(o.mipmap ? 64 : 0);
    check_memory(info, p.out_w, p.out_h, p.mip);
    const std::optional<PixelType> in_type = pixel_type_named(info.pixel_type);
    if (o.depth) {
        check_pixel_type(o.output, *o.depth);
        p.out_type = *o.depth;
    } else {
        p.out_type = default_pixel_type(o.output);
        if (in_type) {
            try {
                check_pixel_type(o.output, *in_type);
                p.out_type = *in_type;
            } catch (const Error&) {
                log.info(fmt::format("relief convert: {} cannot hold the input's {} samples; writing {} (--depth "
                                     "chooses)", o.output, info.pixel_type, to_string(p.out_type)));
            }
        }
    }
    if (p.tile > 0 && !o.mipmap && !can_write_mipmaps(o.output))
        throw Error(o.output + ": --tile writes tiled OpenEXR or TIFF files (.exr, .tif, .tx)", ErrorKind::Usage);
    if (info.mip_levels > 1)
        log.info(fmt::format("relief convert: {} has {} MIP levels; its top level is read{}", o.input, info.mip_levels,
                             o.mipmap ? " and the levels are made again from it" : ""));

    // ---- what the input is -------------------------------------------------------------------
    std::string kind_reason;
    std::tie(p.kind, kind_reason) = resolve_kind(o, info);
    const bool normal_kind = p.kind == MapKind::Normal || p.kind == MapKind::Cosine || o.from_height;
    const std::string what = kind_text(p.kind, o.from_height);
    if (!normal_kind) {
        const std::vector<std::string> given = normal_map_options_given(o);
        if (!given.empty())
            throw Error(fmt::format("{}: {} applies to normal maps; this is a {} ({}){}", o.input,
                                    join_words(given), what, kind_reason,
                                    p.kind == MapKind::Height ? "; --from-height makes a normal map of it"
                                                              : "; --input-kind normal if it is one"),
                        ErrorKind::Usage);
    }
    if (p.kind != MapKind::Color && (!o.from_colorspace.empty() || !o.to_colorspace.empty() || !o.colorconfig.empty()))
        throw Error(fmt::format("{}: is a {}; data maps (normals, heights, cosine maps, masks) are never "
                                "colour-converted (--input-kind color for a colour map)",
                                o.input, what),
                    ErrorKind::Usage);
    if (p.kind != MapKind::Color && !o.assume_linear)
        if (const auto tag = nonlinear_colour_tag(info))
            throw Error(fmt::format("{}: is tagged as non-linear colour ({}), but a {} holds data, which relief never "
                                    "colour-converts. If its values are linear data (as normal maps' are, whatever "
                                    "the tag says), pass --assume-linear; for a colour map, --input-kind color",
                                    o.input, *tag, what));
    if (p.kind != MapKind::Color && lossy_format(o.output) && !o.allow_lossy)
        throw Error(fmt::format("{}: {} is a lossy format: it would change a {}'s values by more than their "
                                "quantization (and JPEG's chroma subsampling mixes neighbouring texels); write PNG, "
                                "TIFF or EXR, or pass --allow-lossy",
                                o.output, lower_ext(o.output).substr(1), what),
                    ErrorKind::Usage);
    if (p.kind == MapKind::Color && o.store_variance)
        throw Error("--store-variance applies to normal maps", ErrorKind::Usage);
    p.dither = !o.no_dither && is_integer(p.out_type) && p.kind != MapKind::Data &&
               (!in_type || !is_integer(*in_type) || bits_of(*in_type) > bits_of(p.out_type));
    if (normal_kind) plan_layouts(o, info, p);
    check_channel_count(o, output_channels(o, info, p, normal_kind));

    Image raw = read_image(o.input);
    const double t_read = seconds_since(t0);
    check_stop(ctx);
    log.progress(0.2);

    // relief:conversion: the options that differ from the defaults (the input is relief:source).
    const std::string options_text = [&] {
        const ConvertJob defaults;
        std::string s;
        for (const auto& opt : convert_job_options()) {
            if (opt.role == PathRole::Output || opt.name == "input") continue;
            const std::string v = opt.get(o);
            if (v.empty() || v == opt.get(defaults)) continue;
            s += (s.empty() ? "" : " ") + opt.name + "=" + v;
        }
        return s.empty() ? std::string("(format change)") : s;
    }();

    t0 = Clock::now();
    std::vector<Image> levels;  // the output, top level first
    std::string colour_space = "Linear";
    bool colour_changed = false;
    std::string layout_text;
    int64_t clamped = 0;

    if (normal_kind) {
        // ---- normal maps: decoded, carried, resized, MIP-mapped, encoded -------------------------
        Image vectors;  // at some stage: unit normals, or means of them (OpenGL green)
        bool curvature_out = false;  // --curvature: levels holds the curvature map
        if (o.from_height) {
            HeightToNormalOptions h;
            h.filter = o.height_filter;
            h.wrap = o.wrap;
            h.channel = o.channel;
            h.nthreads = ctx.threads;
            h.source = o.input;
            h.width = p.out_w;
            h.height = p.out_h;
            if (o.scale) {
                h.scale_texels = *o.scale;
            } else {
                // As relief bake --height: height_scale * width / extent texels (docs/maps.md section 1).
                const HeightMapScale m = read_height_map_scale(raw, o.input);
                for (const auto& problem : m.problems) log.warning(problem);
                if (m.height_scale && m.extent) {
                    h.scale_texels = *m.height_scale * raw.width / *m.extent;
                    log.info(fmt::format("relief convert: --scale {:.6g} texels from {}'s metadata (height_scale "
                                         "{:.6g}, extent {:.6g}, {} texels wide)",
                                         h.scale_texels, o.input, *m.height_scale, *m.extent, raw.width));
                } else {
                    h.scale_texels = 1.0;
                    log.info(fmt::format("relief convert: {} has {} relief:height_scale/relief:extent metadata; "
                                         "--scale 1 (a stored 1.0 is one texel high)",
                                         o.input, m.problems.empty() ? "no" : "incomplete or invalid"));
                }
            }
            vectors = height_to_normals(raw, h);  // MikkTSpace (u, v) frame, OpenGL green, output size
            layout_text = fmt::format("height -> normal (filter {}, scale {:.6g}, wrap {})", to_string(o.height_filter),
                                      h.scale_texels, to_string(o.wrap));
        }
        const bool same_frame = p.same_frame, same_green = p.same_green, unchanged_texels = p.unchanged_texels;
        if (same_frame && !o.mesh.empty())
            log.info("relief convert: --mesh is not used: the map stays in its own space and frame");
        if (layout_text.empty()) layout_text = describe(p.in) + " -> " + describe(p.out);
        else layout_text += ", " + describe(p.out);

        if (unchanged_texels && same_green) {
            // A plain format or depth change: the texels as read.
            levels.push_back(std::move(raw));
            raw = Image();
            raw.attributes = levels.front().attributes;
        } else if (unchanged_texels && p.out.encoding != MapEncoding::Cosine) {
            // Only the green convention: flipped in channel space, exactly (no renormalization).
            Image img = raw;
            flip_green_in_channels(img, p.out.encoding);
            levels.push_back(std::move(img));
        } else {
            Image alpha;  // rgb's 4th channel (a bake's coverage) goes along to rgb outputs
            if (!o.from_height) {
                const int used = p.in.encoding == MapEncoding::Rgb      ? 3
                                 : p.in.encoding == MapEncoding::Cosine ? 4
                                                                        : 2;
                const int spare = raw.channels - used - (used == 2 && raw.channels == 3 ? 1 : 0);
                if (spare > 0 && !(p.in.encoding == MapEncoding::Rgb && p.out.encoding == MapEncoding::Rgb))
                    log.info(fmt::format("relief convert: {}'s {} channel(s) after the {} encoding's {} are not "
                                         "carried into a {} map", o.input, spare, to_string(p.in.encoding), used,
                                         to_string(p.out.encoding)));
                if (p.in.encoding == MapEncoding::Rgb && p.out.encoding == MapEncoding::Rgb && raw.channels >= 4)
                    alpha = channel_of(raw, 3);
                // The decoder takes the pixels; `raw` keeps the description.
                Image pixels;
                pixels.width = raw.width;
                pixels.height = raw.height;
                pixels.channels = raw.channels;
                pixels.pixels = std::move(raw.pixels);
                pixels.attributes = raw.attributes;
                vectors = decode_input(o, std::move(pixels), p.in, log);
            }
            check_stop(ctx);
            NormalLayout at = p.in;  // the layout `vectors` are in
            auto odd_of = [](const NormalLayout& l) {
                // A mirrored copy of a tangent-space map flips its normals' x (y) across the mirror line.
                return l.space == NormalSpace::Tangent ? OddChannels{0, 1} : OddChannels{};
            };
            std::shared_ptr<const CachedMesh> low;
            if (!same_frame) {
                low = load_low(ctx, o.mesh);
                for (const auto& w : low->report.warnings) log.warning(w);
            }
            // Frames where the map has more texels (before shrinking, after enlarging); sizes
            // change on the decoded vectors, never on the channels.
            const bool frames_first = !same_frame && double(p.out_w) * p.out_h <= double(vectors.width) * vectors.height;
            if (frames_first) {
                vectors = convert_frames(vectors, at, p.out, low->mesh, o, ctx, log, result);
                at = p.out;
            }
            if (vectors.width != p.out_w || vectors.height != p.out_h) {
                if (o.filter == ResampleFilter::Box && p.out_w > vectors.width)
                    log.info("relief convert: enlarging with --filter box blends the two nearest texels; "
                             "--filter lanczos keeps more detail");
                vectors = resample_separable(vectors, p.out_w, p.out_h, o.filter, o.wrap, ctx.threads, odd_of(at));
                if (!alpha.empty()) alpha = resample_separable(alpha, p.out_w, p.out_h, o.filter, o.wrap, ctx.threads);
            }
            if (!same_frame && !frames_first) {
                vectors = convert_frames(normalize_vectors(vectors, nullptr, ctx.threads), at, p.out, low->mesh, o, ctx,
                                         log, result);
                at = p.out;
            }
            const OddChannels odd = odd_of(at);
            if (o.to_curvature) {
                // The relief's mean curvature from the unit normals at the output's size
                // (the decoded vectors are OpenGL green whatever the map's convention).
                NormalMapCurvatureOptions co;
                co.wrap = o.wrap;
                co.nthreads = ctx.threads;
                levels.push_back(curvature_map_from_normals(normalize_vectors(vectors, nullptr, ctx.threads),
                                                            o.curvature_scale, co));
                layout_text += fmt::format(" -> mean curvature (--curvature-scale {} texels)",
                                           number_text(o.curvature_scale));
                curvature_out = true;
            } else {
                check_stop(ctx);
                log.progress(0.5);
                std::vector<Image> means;  // per level: the mean of the top level's unit normals
                means.push_back(std::move(vectors));
                std::vector<Image> alphas;
                if (!alpha.empty()) alphas.push_back(std::move(alpha));
                if (p.mip) {
                    for (Image& l : mip_levels(means.front(), o.filter, o.wrap, ctx.threads, odd))
                        means.push_back(std::move(l));
                    if (!alphas.empty())
                        for (Image& l : mip_levels(alphas.front(), o.filter, o.wrap, ctx.threads)) alphas.push_back(std::move(l));
                }
                check_stop(ctx);
                const bool exr = lower_ext(o.output) == ".exr";
                for (std::size_t k = 0; k < means.size(); ++k) {
                    Image lengths;
                    const Image unit = normalize_vectors(means[k], o.store_variance ? &lengths : nullptr, ctx.threads);
                    means[k] = Image();  // done with it
                    Image enc;
                    int64_t below = 0;
                    if (p.out.encoding == MapEncoding::Cosine) {
                        enc = make_cosine_map(unit, &below, ctx.threads);
                        enc.attributes.insert_or_assign(kMetaFrame, std::string(to_string(p.out.frame)));
                    } else {
                        enc = encode_normal_image(unit, normal_encoding(p.out.encoding), p.out.space, p.out.green,
                                                  p.out.frame, !exr && !o.store_variance, &below, ctx.threads);
                    }
                    if (k == 0) clamped = below;
                    if (!alphas.empty()) enc = append_channels(enc, alphas[k]);
                    if (o.store_variance) {
                        for (float& v : lengths.pixels) v = variance_value(v, o);
                        enc = append_channels(enc, lengths);
                    }
                    levels.push_back(std::move(enc));
                }
                if (clamped > 0)
                    log.warning(fmt::format("{}: {} texels point below the surface (z < 0); a {} map holds the upper "
                                            "hemisphere only and clamps them to the horizon",
                                            o.input, group_digits(clamped), to_string(p.out.encoding)));
                if (o.store_variance) {
                    const int c = levels.front().channels - 1;
                    levels.front().attributes["relief:variance"] = std::string(to_string(o.variance));
                    levels.front().attributes["relief:variance-channel"] = std::to_string(c);
                    if (o.variance == VarianceForm::Toksvig)
                        levels.front().attributes["relief:toksvig-exponent"] = number_text(o.toksvig_exponent);
                }
            }
        }
        if (curvature_out) {
            finish_metadata(levels.front(), raw, o, p, true, options_text, 1);
        } else {
            // The output's description; with --store-variance, its channel's keys too. A
            // two-channel X, Y map that keeps its texels keeps no description: relief has no
            // encoding for it, and readers reconstruct Z as they did.
            Image& top = levels.front();
            std::map<std::string, std::string> keys;
            for (const char* k : {"relief:variance", "relief:variance-channel", "relief:toksvig-exponent"})
                if (top.attributes.count(k)) keys[k] = top.attributes[k];
            top.attributes.clear();
            const bool xy_kept = unchanged_texels && p.in.encoding == MapEncoding::Rgb && top.channels == 2;
            if (xy_kept) {
                log.info(fmt::format("relief convert: {} has two channels (X, Y) and no relief metadata; written as "
                                     "it is, without a description", o.input));
            } else if (p.out.encoding == MapEncoding::Cosine) {
                top.attributes[kMetaKind] = kCosineMapKind;
                top.attributes[kMetaLayout] = kCosineMapLayout;
                top.attributes[kMetaFrame] = std::string(to_string(p.out.frame));
            } else {
                NormalMapInfo ni;
                ni.space = p.out.space;
                ni.frame = p.out.frame;
                ni.green = p.out.green;
                ni.encoding = normal_encoding(p.out.encoding);
                set_normal_map_info(top, ni);
            }
            for (const auto& [k, v] : keys) top.attributes[k] = v;
            finish_metadata(top, raw, o, p, true, options_text, int(levels.size()));
        }
    } else if (p.kind == MapKind::Color) {
        // ---- colour maps: OCIO, filtered in scene-linear, premultiplied -------------------------
        ColourOptions colour;
        colour.config_path = o.colorconfig;
        if (ctx.cache) colour.loaded = ctx.cache->colour_config(colour);  // once per batch
        const std::string reported = metadata_text(info, "oiio:ColorSpace");
        const std::string from = o.from_colorspace.empty() ? config_space_name(reported, colour) : o.from_colorspace;
        const std::string to = o.to_colorspace.empty() ? from : o.to_colorspace;
        colour_space = to;
        Image img = std::move(raw);
        raw = Image();
        raw.attributes = img.attributes;
        const bool filtering = p.resize || p.mip;
        if ((filtering || from != to) && img.channels < 3)
            throw Error(fmt::format("{}: has {} channel(s); colour conversion needs RGB", o.input, img.channels),
                        ErrorKind::Usage);
        const std::string linear = filtering ? scene_linear_space(colour) : to;
        if (from != linear) {
            convert_colour_space(img, from, linear, colour);
            colour_changed = true;
        }
        if (filtering) {
            premultiply(img, true);
            if (p.resize) img = resample_separable(img, p.out_w, p.out_h, o.filter, o.wrap, ctx.threads);
            levels.push_back(std::move(img));
            if (p.mip)
                for (Image& l : mip_levels(levels.front(), o.filter, o.wrap, ctx.threads)) levels.push_back(std::move(l));
            for (Image& l : levels) {
                premultiply(l, false);
                if (linear != to) convert_colour_space(l, linear, to, colour);
            }
            colour_changed = colour_changed || linear != to;
        } else {
            levels.push_back(std::move(img));
        }
        layout_text = from == to ? fmt::format("colour {}", to) : fmt::format("colour {} -> {}", from, to);
        if (filtering) layout_text += fmt::format(" (filtered in {}{})", linear,
                                                  levels.front().channels >= 4 ? ", premultiplied" : "");
        finish_metadata(levels.front(), raw, o, p, false, options_text, int(levels.size()));
    } else {
        // ---- heights, masks and other data maps: every channel as it is -------------------------
        Image img = std::move(raw);
        raw = Image();
        raw.attributes = img.attributes;
        if (p.resize) img = resample_separable(img, p.out_w, p.out_h, o.filter, o.wrap, ctx.threads);
        levels.push_back(std::move(img));
        if (p.mip)
            for (Image& l : mip_levels(levels.front(), o.filter, o.wrap, ctx.threads)) levels.push_back(std::move(l));
        layout_text = fmt::format("{}, {} channel(s)", what, levels.front().channels);
        finish_metadata(levels.front(), raw, o, p, false, options_text, int(levels.size()));
    }
    const double t_convert = seconds_since(t0);
    check_stop(ctx);
    log.progress(0.8);

    // ---- write ---------------------------------------------------------------------------------
    Image& top = levels.front();
    check_channel_count(o, top.channels);  // as predicted before the read (output_channels)
    ImageWriteOptions w;
    w.pixel_type = p.out_type;
    w.dither = p.dither;
    w.dither_noise = ImageWriteOptions::DitherNoise::Rectangular;  // values on a step stay there
    w.color_space = colour_space;
    if (!ctx.job_key.empty()) w.attributes[kMetaJobKey] = ctx.job_key;
    w.metadata = carried_metadata(info, colour_changed);
    if (const std::string d = metadata_text(info, "ImageDescription");
        !d.empty() && d.rfind("relief-metadata ", 0) != 0)
        top.attributes["relief:source-description"] = d;
    if (p.kind != MapKind::Color) {
        // Data maps: zlib level 1 and the "up" filter (as the bake writes them).
        w.png_compression = 1;
        w.png_filter = 32;
    }
    const std::vector<Image> below(std::make_move_iterator(levels.begin() + 1), std::make_move_iterator(levels.end()));
    if (p.tile > 0) {
        w.tile_width = w.tile_height = p.tile;
        // The attributes maketx writes, so OpenImageIO's TextureSystem and renderers take it
        // as a texture.
        w.metadata.push_back(MetadataItem::text("textureformat", "Plain Texture"));
        w.metadata.push_back(
            MetadataItem::text("wrapmodes", wrap_mode_name(o.wrap) + "," + wrap_mode_name(o.wrap)));
        w.metadata.push_back(MetadataItem::number("fovcot", float(double(p.out_w) / p.out_h)));
        if (!below.empty()) {
            const Image& last = below.back();
            std::string avg;
            for (int c = 0; c < last.channels; ++c) avg += (c ? "," : "") + fmt::format("{:.6g}", last.pixels[c]);
            w.metadata.push_back(MetadataItem::text("oiio:AverageColor", avg));
        }
    }
    if (!below.empty()) w.mip_levels = &below;
    t0 = Clock::now();
    write_image(o.output, top, w);
    const double t_write = seconds_since(t0);
    result.outputs.push_back(o.output);
    const double total = seconds_since(t_all);
    log.progress(1.0);

    result.summary = fmt::format(
        "relief convert: {} ({}x{} {} {}) -> {} ({}x{} {}{}{}), {}; {:.2f} s (read {:.2f}, convert {:.2f}, "
        "write {:.2f})",
        o.input, p.in_w, p.in_h, info.pixel_type, info.format, o.output, p.out_w, p.out_h, to_string(p.out_type),
        levels.size() > 1 ? fmt::format(", {} MIP levels", levels.size()) : std::string(),
        p.tile > 0 ? fmt::format(", {}x{} tiles", p.tile, p.tile) : std::string(), layout_text, total, t_read,
        t_convert, t_write);
    result.statistics.insert(result.statistics.begin(),
                             {{"texels_in", double(info.width) * info.height},
                              {"texels_out", double(p.out_w) * p.out_h},
                              {"levels", double(levels.size())},
                              {"clamped_below_horizon", double(clamped)}});
    result.timings = {{"read", t_read}, {"convert", t_convert}, {"write", t_write}, {"total", total}};
    return result;
}

}  // namespace relief::jobs
