// The bake job: option table, validation and the run (docs/bake.md).
#include <fmt/format.h>

#include "jobs/bake_job.h"

#include "bake/height_resample.h"
#include "bake/bake_memory.h"
#include "core/atomic_file.h"
#include "core/image_io.h"
#include "core/memory_budget.h"
#include "core/parallel.h"
#include "core/error.h"
#include "jobs/bake_ids.h"
#include "jobs/cache.h"
#include "jobs/common_options.h"
#include "jobs/report_format.h"
#include "jobs/subdivide_step.h"
#include "mesh/assets.h"
#include "bake/udim_bake.h"
#include "mesh/load.h"
#include "mesh/merge.h"
#include "mesh/subdivide.h"
#include "mesh/udim.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <limits>

namespace relief::jobs {

std::string_view to_string(IdSource s) {
    switch (s) {
        case IdSource::Material: return "material";
        case IdSource::Object: return "object";
        case IdSource::Group: return "group";
        case IdSource::Mesh: return "mesh";
    }
    return "?";
}
std::optional<IdSource> parse_id_source(std::string_view s) {
    for (IdSource v : {IdSource::Material, IdSource::Object, IdSource::Group, IdSource::Mesh})
        if (to_string(v) == s) return v;
    return std::nullopt;
}

namespace {
constexpr std::array<std::pair<PngFilter, std::string_view>, 6> kPngFilters{{{PngFilter::None, "none"},
                                                                             {PngFilter::Sub, "sub"},
                                                                             {PngFilter::Up, "up"},
                                                                             {PngFilter::Average, "average"},
                                                                             {PngFilter::Paeth, "paeth"},
                                                                             {PngFilter::Adaptive, "adaptive"}}};
}  // namespace
std::string_view to_string(PngFilter f) {
    for (const auto& [v, n] : kPngFilters)
        if (v == f) return n;
    return "?";
}
std::optional<PngFilter> parse_png_filter(std::string_view s) {
    for (const auto& [v, n] : kPngFilters)
        if (n == s) return v;
    return std::nullopt;
}
int png_filter_flags(PngFilter f) {
    switch (f) {  // libpng's PNG_FILTER_* bits
        case PngFilter::None: return 8;
        case PngFilter::Sub: return 16;
        case PngFilter::Up: return 32;
        case PngFilter::Average: return 64;
        case PngFilter::Paeth: return 128;
        case PngFilter::Adaptive: return -1;
    }
    return -1;
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// "D" world units or "P%" of the high poly's diagonal, positive and finite.
BoundsLength parse_bounds_length(const std::string& option, const std::string& text) {
    BoundsLength l;
    std::string number = text;
    if (!number.empty() && number.back() == '%') {
        number.pop_back();
        l.percent = true;
    }
    l.value = parse_number_value(option, number, 0.0, l.percent ? 1e6 : std::numeric_limits<double>::max());
    if (!(l.value > 0.0))
        throw Error(option_error_prefix(option, text) + "must be greater than 0", ErrorKind::Usage);
    return l;
}

Option<BakeJob> bounds_length_option(std::string name, std::optional<BoundsLength> BakeJob::*field,
                                     std::string help) {
    Option<BakeJob> o;
    o.name = name;
    o.type = OptionType::String;
    o.help = std::move(help);
    o.set = [name, field](BakeJob& j, const std::string& v) { j.*field = parse_bounds_length(name, v); };
    o.get = [field](const BakeJob& j) {
        if (!(j.*field)) return std::string();
        return number_text((j.*field)->value) + ((j.*field)->percent ? "%" : "");
    };
    return o;
}

OptionTable<BakeJob> make_bake_options() {
    using J = BakeJob;
    OptionTable<J> t;
    auto add = [&t](Option<J> o) -> Option<J>& {
        t.push_back(std::move(o));
        return t.back();
    };
    add(string_option<J>("low", &J::low,
                         "Low-poly mesh with UVs (.obj, .ply, ...); with --height, for object-space, normal-only and "
                         "mask maps",
                         PathRole::Input))
        .positional = true;
    {
        Option<J> o;
        o.name = "high";
        o.type = OptionType::Path;
        o.role = PathRole::Input;
        o.repeatable = true;
        o.help = "High-poly mesh to bake from; repeat it, or name a folder, for a high poly in several files "
                 "(one BVH over all; each file's objects keep their names)";
        o.set = [](J& j, const std::string& v) {
            if (v.empty()) throw Error(option_error_prefix("high", v) + "empty path", ErrorKind::Usage);
            j.high.push_back(v);
        };
        o.get = [](const J& j) { return join_words(j.high, "\n"); };
        o.clear = [](J& j) { j.high.clear(); };
        add(std::move(o));
    }
    add(string_option<J>("height", &J::height, "Height map to convert instead (any format OpenImageIO reads)",
                         PathRole::Input));
    add(string_option<J>("output", &J::output,
                         "Output normal map; its extension picks the format. <UDIM> (1001, 1002, ...) or <UVTILE> "
                         "(u1_v1, ...) in it: one map per UDIM tile of the low poly",
                         PathRole::Output))
        .alias = "-o";
    add(flag_option<J>("match-by-name", &J::match_by_name,
                       "Each low-poly part bakes only the high-poly parts of its name (body_low <- body_high*; "
                       "docs/bake.md)"));
    add(string_option<J>("node", &J::node, "glTF low poly: bake only this node (and its children)"));
    add(string_option<J>("high-node", &J::high_node, "glTF high poly: use only this node (and its children)"));
    add(integer_option<J>("uv-set", &J::uv_set, 0, 31, "glTF low poly: which TEXCOORD_n set to bake into"));
    add(size_option<J>("size", &J::size, kMaxBakeSide,
                       fmt::format("Map size W or WxH in texels, 1..{} (default 1024; a height map: its own size)",
                                   kMaxBakeSide)));
    {
        Option<J> o;
        o.name = "maps";
        o.type = OptionType::List;
        o.help = "Maps to write: " + bake_map_names() + " (default: normal)";
        for (BakeMap m : all_bake_maps()) o.allowed.emplace_back(to_string(m));
        o.set = [](J& j, const std::string& v) {
            try {
                j.maps = parse_bake_map_list(v);
            } catch (const Error& e) {
                throw Error(option_error_prefix("maps", v) + e.what(), ErrorKind::Usage);
            }
        };
        o.get = [](const J& j) {
            std::vector<std::string> names;
            for (BakeMap m : j.maps) names.emplace_back(to_string(m));
            return join_words(names, ",");
        };
        add(std::move(o));
    }
    add(number_option<J>("subdivide", &J::subdivide_deg, 0.0, 179.0,
                         "Refine the low poly first until its normal field is within DEG degrees of the flat mesh "
                         "(0 = off)"));
    add(integer_option<J>("samples", &J::samples, 1, kMaxBakeSamples, "N: N x N stratified samples per texel"));
    add(choice_option<J>("frame", &J::frame, std::vector{TangentFrame::MikkTSpace, TangentFrame::NormalOnly},
                         parse_tangent_frame, [](TangentFrame v) { return to_string(v); },
                         "Tangent frame of tangent-space maps"));
    add(choice_option<J>("space", &J::space, std::vector{NormalSpace::Tangent, NormalSpace::Object}, parse_normal_space,
                         [](NormalSpace v) { return to_string(v); }, "What -o holds"));
    add(choice_option<J>("convention", &J::convention, std::vector{GreenConvention::OpenGL, GreenConvention::DirectX},
                         parse_green_convention, [](GreenConvention v) { return to_string(v); },
                         "Green channel: gl (+Y = +bitangent) or dx"));
    add(choice_option<J>("low-normals", &J::low_normals, all_normal_interpolations(), parse_normal_interpolation,
                         [](NormalInterpolation v) { return to_string(v); }, "Low-poly normal interpolation"));
    add(choice_option<J>("high-patch", &J::high_patch, all_hit_refinements(), parse_hit_refinement,
                         [](HitRefinement v) { return to_string(v); },
                         "High-poly hit evaluation: flat (what the artist sees; default), pn (curved patch: coarse "
                         "tessellations of smooth surfaces), pn-quadratic, auto (pn where fans are smooth)"));
    add(string_option<J>("cage", &J::cage, "Cage mesh (the low poly's topology); rays start on it", PathRole::Input));
    add(optional_number_option<J>("extrusion", &J::extrusion, 0.0, std::numeric_limits<double>::max(),
                                  "Auto-cage offset (front distance), world units (default: auto)"));
    add(optional_number_option<J>("max-distance", &J::max_distance, 0.0, std::numeric_limits<double>::max(),
                                  "Ray reach behind the low-poly surface (and in front of it unless --extrusion), "
                                  "world units (default: auto)"));
    add(padding_option<J>(&J::padding, "Padding in texels around islands, or 'inf'"));
    add(choice_option<J>("padding-method", &J::padding_method, all_padding_methods(), parse_padding_method,
                         [](PaddingMethod v) { return to_string(v); }, "Padding algorithm"));
    add(flag_option<J>("alpha", &J::alpha, "Add a coverage channel (alpha) to rgb normal maps"));
    add(depth_option<J>(&J::depth, "Sample type (default: PNG/TIFF 16, EXR half)"));
    add(flag_option<J>("dither", &J::dither, "Dither 8-bit output"));
    {
        Option<J> o;
        o.name = "bvh";
        o.type = OptionType::Choice;
        o.allowed = {"auto", "low", "medium", "high"};
        o.help = "BVH build quality (auto: low below 16 rays per high-poly triangle, else medium)";
        o.set = [](J& j, const std::string& v) {
            if (v == "auto") {
                j.bvh.reset();
                return;
            }
            const auto q = parse_bvh_quality(v);
            if (!q) throw Error(option_error_prefix("bvh", v) + "unknown value (valid: auto, low, medium, high)",
                                ErrorKind::Usage);
            j.bvh = *q;
        };
        o.get = [](const J& j) { return j.bvh ? std::string(to_string(*j.bvh)) : std::string("auto"); };
        add(std::move(o));
    }
    add(choice_option<J>("rays", &J::rays, all_ray_modes(), parse_ray_mode, [](RayMode v) { return to_string(v); },
                         "Embree ray API"));
    add(integer_option<J>("ao-rays", &J::ao_rays, 1, kMaxSecondaryRays,
                          "ao, bent-normal: occlusion rays per sample (cosine-weighted, stratified)"));
    add(bounds_length_option("ao-distance", &J::ao_distance,
                             fmt::format("ao, bent-normal: how far occluders count, world units or P% of the high "
                                         "poly's box diagonal (default {}%)", 100 * kDefaultAoDistanceFraction)));
    add(flag_option<J>("ao-ignore-backfaces", &J::ao_ignore_backfaces,
                       "ao, bent-normal: back faces (seen from the ray) do not occlude"));
    add(choice_option<J>("ao-ground-plane", &J::ao_ground_plane, all_ground_planes(), parse_ground_plane,
                         [](GroundPlane v) { return to_string(v); },
                         "ao, bent-normal: a ground plane under the high poly's box, facing up this axis"));
    add(integer_option<J>("thickness-rays", &J::thickness_rays, 1, kMaxSecondaryRays,
                          "thickness: rays into the surface per sample"));
    add(bounds_length_option("thickness-distance", &J::thickness_distance,
                             fmt::format("thickness: the depth that maps to white, world units or P% of the high "
                                         "poly's box diagonal (default {}%)", 100 * kDefaultThicknessDistanceFraction)));
    add(bounds_length_option("curvature-scale", &J::curvature_scale,
                             fmt::format("curvature: mean curvature 1/S maps to white (convex) or black (concave); "
                                         "S in world units or P% of the high poly's box diagonal (default {}%)",
                                         kDefaultCurvatureScalePercent)));
    add(choice_option<J>("curvature-method", &J::curvature_method, all_curvature_methods(), parse_curvature_method,
                         [](CurvatureMethod v) { return to_string(v); },
                         "curvature: per-vertex estimate (divergence of the normals, or cotangent Laplacian)"));
    add(choice_option<J>("ids", &J::ids, std::vector{IdSource::Material, IdSource::Object, IdSource::Group,
                                                     IdSource::Mesh},
                         parse_id_source, [](IdSource v) { return to_string(v); },
                         "ids: one colour per material, object, group or mesh file of the high poly"));
    add(integer_option<J>("png-compression", &J::png_compression, 0, 9,
                          "PNG zlib level (0 none .. 9 smallest; 1, the default, writes a 2048^2 16-bit normal map 10x faster than OpenImageIO's default, 6, for 2.3 % more bytes)"));
    add(choice_option<J>("png-filter", &J::png_filter,
                         std::vector{PngFilter::None, PngFilter::Sub, PngFilter::Up, PngFilter::Average,
                                     PngFilter::Paeth, PngFilter::Adaptive},
                         parse_png_filter, [](PngFilter v) { return to_string(v); },
                         "PNG row filter (adaptive: libpng's choice per row among all five)"));
    add(optional_number_option<J>("scale", &J::scale, -1e9, 1e9,
                                  "Height map: height in texels of a stored value of 1 (default: from the map's "
                                  "relief:height_scale and relief:extent metadata, else 1)"));
    add(choice_option<J>("filter", &J::filter,
                         std::vector{HeightFilter::CentralDifference, HeightFilter::Sobel, HeightFilter::Scharr,
                                     HeightFilter::MultiScale},
                         parse_height_filter, [](HeightFilter v) { return to_string(v); },
                         "Height map derivative filter"));
    add(choice_option<J>("wrap", &J::wrap, std::vector{WrapMode::Periodic, WrapMode::Clamp, WrapMode::Mirror},
                         parse_wrap_mode, [](WrapMode v) { return to_string(v); }, "Height map edges"));
    add(integer_option<J>("channel", &J::channel, 0, 63, "Height map channel holding the height"));
    return t;
}

// --scale when not given. A height map that says what a stored 1.0 is in world units
// (relief:height_scale) and how wide it is in world units (relief:extent), as relief demo's
// do, has scale = height_scale * width / extent texels (docs/maps.md section 1); any other
// map gets 1, as before, and the log says so. Metadata that is present but invalid (a NaN
// scale, a zero extent) is warned about, naming the file and the key, and ignored.
double scale_from_metadata(const JobLog& log, const Image& height, const std::string& path) {
    const HeightMapScale m = read_height_map_scale(height, path);
    for (const auto& p : m.problems) log.warning(p);
    if (m.height_scale && m.extent) {
        const double scale = *m.height_scale * height.width / *m.extent;
        log.info(fmt::format("relief bake: --scale {:.6g} texels from {}'s metadata (height_scale {:.6g}, "
                             "extent {:.6g}, {} texels wide)", scale, path, *m.height_scale, *m.extent, height.width));
        return scale;
    }
    if (m.problems.empty())
        log.info(fmt::format("relief bake: {} has no relief:height_scale/relief:extent metadata; --scale 1 "
                             "(a stored 1.0 is one texel high)", path));
    else
        log.info(fmt::format("relief bake: {}'s relief:height_scale/relief:extent metadata is incomplete or invalid; "
                             "--scale 1 (a stored 1.0 is one texel high)", path));
    return 1.0;
}

bool wants(const BakeJob& j, BakeMap m) { return std::find(j.maps.begin(), j.maps.end(), m) != j.maps.end(); }

std::shared_ptr<const CachedMesh> load(const JobContext& ctx, const std::string& path, const MeshLoadOptions& o) {
    if (ctx.cache) return ctx.cache->mesh(path, o);
    auto m = std::make_shared<CachedMesh>();
    m->mesh = load_mesh(path, o, &m->report);
    return m;
}

// Progress of the ray or frame pass, forwarded; the stop flag is honoured per tile.
std::function<void(double)> progress_forwarder(const JobContext& ctx, const JobLog& log) {
    return [&ctx, &log](double f) {
        check_stop(ctx);
        log.progress(f);
    };
}

struct Phases {
    double load = 0, bvh = 0, rays = 0, pad = 0, write = 0;
};

// Height map -> normal map (optionally through the low poly's frames).
void run_height(const BakeJob& o, const JobContext& ctx, const JobLog& log, BakeSettings& s, MapWriteOptions& w,
                BakeFields& fields, std::string& summary, Phases& t) {
    if (!o.cage.empty()) throw Error("--cage needs --high", ErrorKind::Usage);
    // The height map's normals are in the texture's (u, v) frame: exactly what MikkTSpace
    // maps hold. Object-space and normal-only maps need the low poly's frames there.
    const bool need_object = wants(o, BakeMap::Object) || (wants(o, BakeMap::Normal) && o.space == NormalSpace::Object);
    const bool tangent_maps = (wants(o, BakeMap::Normal) && o.space == NormalSpace::Tangent) ||
                              wants(o, BakeMap::Polar) || wants(o, BakeMap::Octahedral) || wants(o, BakeMap::Cosine);
    const bool normal_only = s.frame == TangentFrame::NormalOnly;
    if (o.low.empty()) {
        if (normal_only)
            throw Error("--frame normal-only with --height needs the low poly (LOW) or --high: a height map alone "
                        "gives normals in the texture's (u, v) frame", ErrorKind::Usage);
        if (need_object)
            throw Error(fmt::format("map '{}' needs the low poly (LOW) or --high: a height map alone gives normals "
                                    "in the texture's (u, v) frame, not object space",
                                    wants(o, BakeMap::Object) ? "object" : "normal --space object"),
                        ErrorKind::Usage);
    }
    const bool use_low =
        !o.low.empty() && (need_object || (normal_only && tangent_maps) || wants(o, BakeMap::Mask) || o.alpha);
    HeightToNormalOptions h;
    h.filter = o.filter;
    h.wrap = o.wrap;
    h.channel = o.channel;
    h.nthreads = ctx.threads;
    h.source = o.height;
    if (!o.low.empty() && !use_low)
        log.info("relief bake: the low poly is not used: MikkTSpace tangent-space maps of a height map are "
                 "in the texture's (u, v) frame as they are");
    auto t0 = Clock::now();
    std::shared_ptr<const CachedMesh> low;
    if (use_low) {
        MeshLoadOptions lo;
        lo.require_uvs = true;
        low = load(ctx, o.low, lo);
    }
    {  // The whole bake's peak, from the height map's header, before anything big is allocated.
        const ImageHeader hh = read_image_header(o.height);
        BakeMemoryInputs m;
        m.width = o.size ? o.size->first : hh.width;
        m.height = o.size ? o.size->second : hh.height;
        m.samples = s.samples;
        m.tangent = true;
        m.object = need_object;
        m.coverage = o.alpha;
        m.maps_written = int(o.maps.size());
        m.write_threads = thread_count(ctx.threads);
        if (low) {
            m.low_vertices = int64_t(low->mesh.positions.size());
            m.low_triangles = int64_t(low->mesh.triangles.size());
        }
        m.height_width = hh.width;
        m.height_height = hh.height;
        m.height_channels = hh.channels;
        check_memory_budget(estimate_bake_memory(m), fmt::format("baking {}x{} from {}", m.width, m.height, o.height));
    }
    const Image height = read_image(o.height);
    t.load = seconds_since(t0);
    if (low)
        for (const auto& wmsg : low->report.warnings) log.warning(wmsg);
    check_stop(ctx);
    const double scale = o.scale ? *o.scale : scale_from_metadata(log, height, o.height);
    h.scale_texels = scale;
    // --size resamples (height_to_normals: heights enlarged and differentiated, slopes
    // shrunk); --scale stays the height of a 1.0 in texels of the height map itself.
    const int src_w = height.width, src_h = height.height;
    if (!o.size) {
        s.width = src_w;
        s.height = src_h;
    }
    h.width = s.width;
    h.height = s.height;
    const bool resampled = s.width != src_w || s.height != src_h;
    t0 = Clock::now();
    fields.width = s.width;
    fields.height = s.height;
    Image uv_normals = height_to_normals(height, h);  // (u, v) frame, OpenGL green
    t.rays = seconds_since(t0);
    check_stop(ctx);
    if (use_low) {
        // Per texel, the low poly's frame there (its UV layout sampled as the ray bake
        // samples it) carries the (u, v)-frame normal into object space, and from there
        // into the normal-only frame; uncovered texels are padded.
        BakeSettings ls = s;
        ls.want_tangent = normal_only && tangent_maps;
        ls.want_object = need_object;
        ls.want_coverage = o.alpha;
        ls.want_distance = false;
        ls.progress = progress_forwarder(ctx, log);
        t0 = Clock::now();
        BakeResult r = bake_from_uv_normals(low->mesh, uv_normals, ls);
        t.bvh = seconds_since(t0);  // the low poly's frames
        const BakeStats st = r.stats;
        if (!normal_only) r.tangent = std::move(uv_normals);
        fields = fields_from(r, ls);
        if (!normal_only) fields.tangent_info.frame = TangentFrame::MikkTSpace;
        if (st.overlap_samples > 0)
            log.warning(fmt::format("{} samples lie in overlapping UV triangles; the lowest-numbered triangle was "
                                    "used there", group_digits(st.overlap_samples)));
        t0 = Clock::now();
        if (normal_only) {
            pad_fields(fields, w.padding);  // tangent and object: both in the low poly's frames
        } else if (!fields.object.empty()) {
            // The MikkTSpace map is the height map's own, defined at every texel: only
            // the object-space field depends on the low poly's coverage.
            pad_images({{&fields.object, 3}}, fields.known, w.padding);
        }
        t.pad = seconds_since(t0);
        summary = fmt::format("relief bake: {}x{} texels from height map {} on {}: {} covered, {} not covered by "
                              "its UVs ({}), ",
                              s.width, s.height, o.height, o.low, group_digits(st.texels_covered),
                              group_digits(st.texels - st.texels_covered),
                              w.padding.radius_px == 0 ? std::string("not padded") : std::string("padded"));
    } else {
        fields.tangent = std::move(uv_normals);
        fields.tangent_info.frame = TangentFrame::MikkTSpace;
    }
    if (s.green == GreenConvention::DirectX && fields.tangent_info.frame == TangentFrame::MikkTSpace)
        for (std::size_t i = 0; i < fields.tangent.pixels.size(); i += 3)
            fields.tangent.pixels[i + 1] = -fields.tangent.pixels[i + 1];
    fields.tangent_info.green = s.green;
    check_maps_available(o.maps, fields, w);
    w.options_text = fmt::format("source=height height={} source-size={}x{} size={}x{} resample={} scale={} "
                                 "filter={} wrap={} channel={} green={}",
                                 o.height, src_w, src_h, s.width, s.height,
                                 resampled ? fmt::format("{}:heights-up,slopes-down", kResampleFilter)
                                           : std::string("none"),
                                 scale, to_string(o.filter), to_string(o.wrap), o.channel, to_string(o.convention));
    if (use_low)
        w.options_text += fmt::format(" low={} samples={} frame={} low-normals={}", o.low, s.samples,
                                      to_string(fields.tangent_info.frame), to_string(s.low_normals));
    if (resampled)
        log.info(fmt::format("relief bake: height map {}x{} resampled to {}x{} (--scale {} in the height map's "
                             "texels)", src_w, src_h, s.width, s.height, scale));
}

// High poly -> low poly by ray casting. With <UDIM> in -o, one bake per UDIM tile, each
// padded and written here (into `written`); otherwise the fields for run() to write.
void run_rays(const BakeJob& o, const JobContext& ctx, const JobLog& log, BakeSettings& s, MapWriteOptions& w,
              BakeFields& fields, std::string& summary, Phases& t, JobResult& result, std::vector<std::string>& written) {
    MeshLoadOptions lo;
    lo.require_uvs = true;
    lo.gltf_node = o.node;
    lo.uv_set = o.uv_set;
    auto t0 = Clock::now();
    std::shared_ptr<const CachedMesh> low_loaded = load(ctx, o.low, lo);
    const Mesh* low = &low_loaded->mesh;
    Mesh refined;
    if (o.subdivide_deg > 0) {
        if (!o.cage.empty())
            throw Error("--subdivide cannot be combined with --cage (the cage must keep the low poly's topology)",
                        ErrorKind::Usage);
        low = &subdivide_step(*low, o.low, o.subdivide_deg, ctx, log, refined);
    }
    std::shared_ptr<const CachedMesh> cage;
    if (!o.cage.empty()) {
        MeshLoadOptions co;
        co.compute_missing_normals = false;
        cage = load(ctx, o.cage, co);
    }
    check_bake_inputs(*low, cage ? &cage->mesh : nullptr, s);  // before loading the (big) high poly
    // UDIM: the tiles the low poly occupies (a triangle spanning tiles is an error naming it),
    // and every tile's output checked before the high poly is loaded.
    const bool udim = has_udim_token(o.output);
    UdimLayout layout;
    if (udim) {
        layout = udim_layout(*low);
        for (int tile : layout.tiles)
            for (BakeMap m : o.maps) check_writable_path(bake_map_path(expand_udim_pattern(o.output, tile), m));
        log.info(fmt::format("relief bake: {} UDIM tiles ({})", layout.tiles.size(), [&] {
            std::string list;
            for (int tile : layout.tiles) list += (list.empty() ? "" : ", ") + std::to_string(tile);
            return list;
        }()));
    } else if (low->has_uvs()) {
        try {
            const UdimLayout l = udim_layout(*low);
            if (!l.single_unit_tile())
                log.warning(fmt::format("{}: its UVs occupy {} UDIM tiles; only [0,1] (tile 1001) is baked. Put <UDIM> "
                                        "in -o to bake one map per tile.", o.low, l.tiles.size()));
        } catch (const Error&) {
            // UVs outside [0,1] that are no UDIM layout: baked as before (the part in [0,1]).
        }
    }
    check_stop(ctx);
    MeshLoadOptions ho;
    ho.gltf_node = o.high_node;
    std::shared_ptr<const CachedMesh> high_loaded;
    if (ctx.cache) {
        high_loaded = ctx.cache->mesh(o.high, ho);
    } else {
        auto m = std::make_shared<CachedMesh>();
        m->mesh = load_meshes(o.high, ho, &m->report);
        high_loaded = m;
    }
    const Mesh& high = high_loaded->mesh;
    const std::string high_name = o.high.size() == 1 ? o.high[0] : high.name;
    t.load = seconds_since(t0);
    for (const auto& wmsg : low_loaded->report.warnings) log.warning(wmsg);
    for (const auto& wmsg : high_loaded->report.warnings) log.warning(wmsg);
    if (o.high.size() > 1 || high.objects.names.size() > 1)
        log.info(fmt::format("relief bake: high poly {}: {} triangles in {} object(s)", high_name,
                             group_digits(int64_t(high.triangle_count())), high.objects.names.size()));
    check_stop(ctx);

    {  // The whole bake's peak, now that the meshes' sizes are known, before the BVH and fields.
        BakeMemoryInputs m;
        m.width = s.width;
        m.height = s.height;
        m.samples = s.samples;
        m.tangent = true;
        m.object = true;
        m.coverage = o.alpha;
        m.distance = wants(o, BakeMap::Height);
        m.hit_map_floats = (wants(o, BakeMap::Ao) ? 1 : 0) + (wants(o, BakeMap::BentNormal) ? 3 : 0) +
                           (wants(o, BakeMap::Thickness) ? 1 : 0) + (wants(o, BakeMap::Curvature) ? 1 : 0) +
                           (wants(o, BakeMap::Position) || wants(o, BakeMap::WorldPosition) ? 3 : 0) +
                           (wants(o, BakeMap::Ids) ? 1 : 0);
        m.vertex_curvature = wants(o, BakeMap::Curvature);
        m.maps_written = int(o.maps.size());
        m.write_threads = thread_count(ctx.threads);
        m.low_vertices = int64_t(low->positions.size());
        m.low_triangles = int64_t(low->triangles.size());
        m.high_vertices = int64_t(high.positions.size());
        m.high_triangles = int64_t(high.triangles.size());
        check_memory_budget(estimate_bake_memory(m), fmt::format("baking {}x{} from {} ({} triangles)", s.width,
                                                                  s.height, high_name, high.triangles.size()));
    }
    if (!o.bvh) {
        // Embree's Morton builder (low) builds ~5x faster than the binned SAH one (medium)
        // but traces ~10 % slower; measured break-even (bench BM_BvhBuild, BM_Trace) near 16
        // rays per triangle. Occlusion and thickness rays count too.
        const double per_sample = 1.0 + (wants(o, BakeMap::Ao) || wants(o, BakeMap::BentNormal) ? o.ao_rays : 0) +
                                  (wants(o, BakeMap::Thickness) ? o.thickness_rays : 0);
        const double rays = double(s.width) * s.height * s.samples * s.samples * per_sample *
                            (udim ? double(layout.tiles.size()) : 1.0);
        s.bvh_quality = rays < 16.0 * double(high.triangle_count()) ? BvhQuality::Low : BvhQuality::Medium;
    }
    t0 = Clock::now();
    SceneOptions so;
    so.quality = s.bvh_quality;
    so.nthreads = s.nthreads;
    std::shared_ptr<const EmbreeScene> scene =
        ctx.cache ? ctx.cache->scene(o.high, ho, high_loaded, so) : std::make_shared<const EmbreeScene>(high, so);
    t.bvh = seconds_since(t0);
    check_stop(ctx);

    const RayDistances auto_d = default_ray_distances(*low, high);
    const bool normal_tangent = wants(o, BakeMap::Normal) && o.space == NormalSpace::Tangent;
    s.want_tangent = normal_tangent || wants(o, BakeMap::Polar) || wants(o, BakeMap::Octahedral) ||
                     wants(o, BakeMap::Cosine);
    s.want_object = wants(o, BakeMap::Object) || (wants(o, BakeMap::Normal) && o.space == NormalSpace::Object) ||
                    wants(o, BakeMap::WorldNormal);
    s.want_coverage = o.alpha;
    s.want_distance = wants(o, BakeMap::Height);
    const double diag = high.bounds().diagonal();
    s.want_ao = wants(o, BakeMap::Ao);
    s.want_bent = wants(o, BakeMap::BentNormal);
    s.want_thickness = wants(o, BakeMap::Thickness);
    s.want_curvature = wants(o, BakeMap::Curvature);
    s.want_position = wants(o, BakeMap::Position) || wants(o, BakeMap::WorldPosition);
    s.want_ids = wants(o, BakeMap::Ids);
    s.ao.rays = o.ao_rays;
    // Distances resolved here (bake_from_high would resolve the same defaults) so that the
    // maps' metadata is known before a UDIM bake writes its first tile.
    if (s.want_ao || s.want_bent)
        s.ao.distance = o.ao_distance ? o.ao_distance->resolve(diag) : kDefaultAoDistanceFraction * diag;
    s.ao.ignore_backfaces = o.ao_ignore_backfaces;
    s.ao.ground = o.ao_ground_plane;
    s.thickness.rays = o.thickness_rays;
    if (s.want_thickness)
        s.thickness.distance =
            o.thickness_distance ? o.thickness_distance->resolve(diag) : kDefaultThicknessDistanceFraction * diag;
    s.curvature_method = o.curvature_method;
    w.curvature_scale = o.curvature_scale ? o.curvature_scale->resolve(diag) : kDefaultCurvatureScalePercent / 100.0 * diag;
    std::vector<uint32_t> triangle_ids;
    std::vector<std::string> id_names;
    if (s.want_ids) {
        HighPolyIds ids = high_poly_ids(high, high_name, o.ids);
        for (const std::string& wmsg : ids.warnings) log.warning(wmsg);
        triangle_ids = std::move(ids.of_triangle);
        id_names = ids.names;
        s.high_triangle_ids = triangle_ids;
    }
    if (s.want_ao || s.want_bent) {
        log.info(fmt::format("relief bake: ambient occlusion: {} rays per sample, distance {:.6g} world units{}{}{}",
                             s.ao.rays, s.ao.distance,
                             o.ao_distance ? std::string()
                                           : fmt::format(" (auto: {}% of the high poly's box diagonal {:.6g})",
                                                         100 * kDefaultAoDistanceFraction, diag),
                             s.ao.ignore_backfaces ? ", back faces ignored" : "",
                             s.ao.ground != GroundPlane::None
                                 ? fmt::format(", ground plane facing +{}", to_string(s.ao.ground))
                                 : std::string()));
        const std::map<std::string, std::string> meta{
            {"relief:ao-rays", std::to_string(s.ao.rays)},
            {"relief:ao-distance", fmt::format("{:.9g}", s.ao.distance)},
            {"relief:ao-ignore-backfaces", s.ao.ignore_backfaces ? "true" : "false"},
            {"relief:ao-ground-plane", std::string(to_string(s.ao.ground))}};
        w.map_attributes[BakeMap::Ao] = meta;
        w.map_attributes[BakeMap::BentNormal] = meta;
    }
    if (s.want_thickness) {
        log.info(fmt::format("relief bake: thickness: {} rays per sample, white at depth {:.6g} world units{}",
                             s.thickness.rays, s.thickness.distance,
                             o.thickness_distance
                                 ? std::string()
                                 : fmt::format(" (auto: {}% of the high poly's box diagonal)",
                                               100 * kDefaultThicknessDistanceFraction)));
        w.map_attributes[BakeMap::Thickness] = {{"relief:thickness-rays", std::to_string(s.thickness.rays)},
                                                {"relief:thickness-distance", fmt::format("{:.9g}", s.thickness.distance)}};
    }
    if (s.want_curvature)
        w.map_attributes[BakeMap::Curvature] = {{"relief:curvature-method", std::string(to_string(s.curvature_method))}};
    if (s.want_ids) w.map_attributes[BakeMap::Ids] = {{"relief:ids-by", std::string(to_string(o.ids))}};
    s.match_by_name = o.match_by_name;
    s.progress = progress_forwarder(ctx, log);
    w.options_text = fmt::format(
        "source=high high={} samples={} frame={} green={} low-normals={} high-patch={}{}{}", join_words(o.high, ","),
        s.samples, to_string(s.frame), to_string(s.green), to_string(s.low_normals), to_string(s.refinement),
        cage ? " cage=" + o.cage : std::string(), o.match_by_name ? " match-by-name" : "");

    BakeStats st;              // summed over the tiles
    RayDistances distances;
    std::vector<std::string> unmatched;
    auto account = [&](const BakeResult& r) {
        const BakeStats& b = r.stats;
        st.texels += b.texels; st.texels_covered += b.texels_covered; st.texels_missed += b.texels_missed;
        st.samples += b.samples; st.rays += b.rays; st.sample_misses += b.sample_misses;
        st.backface_hits += b.backface_hits; st.overlap_samples += b.overlap_samples;
        st.refine_fallbacks += b.refine_fallbacks; st.wrong_part_hits += b.wrong_part_hits;
        st.unmatched_samples += b.unmatched_samples;
        st.ao_rays += b.ao_rays; st.thickness_rays += b.thickness_rays;
        st.seconds_curvature += b.seconds_curvature;
        distances = r.distances;
        for (const std::string& n : r.unmatched_low_parts)
            if (std::find(unmatched.begin(), unmatched.end(), n) == unmatched.end()) unmatched.push_back(n);
    };
    const Bounds3 high_bounds = high.bounds();
    auto complete = [&](BakeFields& f) {  // what the hit maps need beside the result's fields
        f.id_names = id_names;
        f.high_bounds = high_bounds;
    };
    t0 = Clock::now();
    if (udim) {
        double rays_s = 0;
        bake_udim_tiles(*low, cage ? &cage->mesh : nullptr, high, *scene, layout, s, [&](int tile, BakeResult& r) {
            rays_s += seconds_since(t0);
            account(r);
            BakeFields f = fields_from(r, s);
            complete(f);
            check_maps_available(o.maps, f, w);
            auto tp = Clock::now();
            pad_fields(f, w.padding);
            t.pad += seconds_since(tp);
            tp = Clock::now();
            MapWriteOptions tw = w;
            tw.options_text += fmt::format(" udim={} front={:.9g} back={:.9g}", tile, r.distances.front, r.distances.back);
            const std::vector<std::string> out = write_bake_maps(o.maps, f, expand_udim_pattern(o.output, tile), tw);
            written.insert(written.end(), out.begin(), out.end());
            t.write += seconds_since(tp);
            check_stop(ctx);
            t0 = Clock::now();
        });
        t.rays = rays_s;
    } else {
        BakeResult r = bake_from_high(*low, cage ? &cage->mesh : nullptr, high, *scene, s);
        t.rays = seconds_since(t0);
        account(r);
        w.options_text += fmt::format(" front={:.9g} back={:.9g}", r.distances.front, r.distances.back);
        fields = fields_from(r, s);
        complete(fields);
        check_maps_available(o.maps, fields, w);
        t0 = Clock::now();
        pad_fields(fields, w.padding);
        t.pad = seconds_since(t0);
    }
    if (s.want_curvature)
        log.info(fmt::format("relief bake: curvature ({}, {:.2f} s for the high poly's vertices): mean curvature "
                             "+-{:.6g} per world unit (radius {:.6g}) is white / black{}",
                             to_string(s.curvature_method), st.seconds_curvature, 1.0 / w.curvature_scale,
                             w.curvature_scale,
                             o.curvature_scale ? std::string()
                                               : fmt::format(" (auto: {}% of the high poly's box diagonal)",
                                                             kDefaultCurvatureScalePercent)));
    log.info(fmt::format("relief bake: {} ({} triangles) -> {}{}x{}, {}x{} samples per texel; rays {} {:.6g} "
                         "front, {:.6g} back (world units{})",
                         high_name, group_digits(int64_t(high.triangle_count())),
                         udim ? fmt::format("{} tiles of ", layout.tiles.size()) : std::string(), s.width, s.height,
                         s.samples, s.samples, cage ? "from the cage" : "from an offset cage", cage ? 0.0 : distances.front,
                         distances.back,
                         (s.front_world < 0 || s.back_world < 0)
                             ? fmt::format("; auto: {:.6g} = max(2% of the low poly's box diagonal, 1.25 x "
                                           "the high poly's overhang up to 25%)", auto_d.front)
                             : std::string()));
    if (st.texels_missed > 0)
        log.warning(fmt::format("{} of {} covered texels ({:.3f}%) found no high-poly surface within the ray "
                                "segment; padding filled them (write --maps mask to see where). Raise "
                                "--max-distance or --extrusion, or pass --cage.",
                                group_digits(st.texels_missed), group_digits(st.texels_covered),
                                100.0 * st.texels_missed / std::max<int64_t>(1, st.texels_covered)));
    if (st.overlap_samples > 0)
        log.warning(fmt::format("{} samples lie in overlapping UV triangles; the lowest-numbered triangle was "
                                "baked there", group_digits(st.overlap_samples)));
    if (st.backface_hits > 0)
        log.info(fmt::format("relief bake: {} samples hit only back faces of the high poly (inside-out or "
                             "mixed winding?); used the first back face", group_digits(st.backface_hits)));
    if (st.wrong_part_hits > 0)
        log.warning(fmt::format("{} samples hit a high-poly part of another name (e.g. one part's rays reaching its "
                                "neighbour); --match-by-name keeps each part to its namesakes",
                                group_digits(st.wrong_part_hits)));
    if (!unmatched.empty())
        log.warning(fmt::format("--match-by-name: no high-poly part matches {} ({} samples left unbaked, padded)",
                                join_words(unmatched), group_digits(st.unmatched_samples)));
    std::string secondary;
    if (st.ao_rays > 0) secondary += fmt::format(" + {} occlusion", group_digits(st.ao_rays));
    if (st.thickness_rays > 0) secondary += fmt::format(" + {} thickness", group_digits(st.thickness_rays));
    summary = fmt::format("relief bake: {}{} texels ({} covered), {} rays{}, {} misses ({} texels), ",
                          udim ? fmt::format("{} UDIM tiles, ", layout.tiles.size()) : std::string(),
                          group_digits(st.texels), group_digits(st.texels_covered), group_digits(st.rays), secondary,
                          group_digits(st.sample_misses), group_digits(st.texels_missed));
    result.statistics = {{"texels", double(st.texels)},
                         {"texels_covered", double(st.texels_covered)},
                         {"rays", double(st.rays)},
                         {"sample_misses", double(st.sample_misses)},
                         {"texels_missed", double(st.texels_missed)},
                         {"backface_hits", double(st.backface_hits)},
                         {"overlap_samples", double(st.overlap_samples)},
                         {"wrong_part_hits", double(st.wrong_part_hits)},
                         {"high_triangles", double(high.triangle_count())}};
    if (st.ao_rays > 0) result.statistics.emplace_back("ao_rays", double(st.ao_rays));
    if (st.thickness_rays > 0) result.statistics.emplace_back("thickness_rays", double(st.thickness_rays));
    if (udim) result.statistics.push_back({"udim_tiles", double(layout.tiles.size())});
}

}  // namespace

const OptionTable<BakeJob>& bake_job_options() {
    static const OptionTable<BakeJob> table = make_bake_options();
    return table;
}

void validate(const BakeJob& o) {
    const bool from_height = !o.height.empty();
    if (from_height == !o.high.empty())
        throw Error("give exactly one of --high MESH (ray-cast bake) and --height IMAGE (height-map conversion)",
                    ErrorKind::Usage);
    if (!from_height && o.low.empty()) throw Error("a bake from --high needs the low-poly mesh (LOW)", ErrorKind::Usage);
    if (o.output.empty()) throw Error("-o OUT is required", ErrorKind::Usage);
    if (from_height && o.subdivide_deg > 0)
        throw Error("--subdivide refines the low poly of a ray-cast bake; a --height conversion has none",
                    ErrorKind::Usage);
    if (o.maps.empty()) throw Error("--maps: no map to write", ErrorKind::Usage);
    if (from_height && has_udim_token(o.output))
        throw Error("<UDIM> / <UVTILE> in -o needs a ray-cast bake (--high): a height map is one texture",
                    ErrorKind::Usage);
    if (from_height && o.match_by_name)
        throw Error("--match-by-name matches the parts of --high meshes; a --height conversion has none", ErrorKind::Usage);
    if (from_height && !o.high_node.empty()) throw Error("--high-node needs --high", ErrorKind::Usage);
}

// With <UDIM> in -o the paths are patterns: the tiles are known once the low poly is read.
std::vector<std::string> output_paths(const BakeJob& job) {
    std::vector<std::string> out;
    for (BakeMap m : job.maps) out.push_back(bake_map_path(job.output, m));
    return out;
}

// Every file: each --high separately, a folder as the mesh files in it (so an up-to-date
// key changes with any of them).
std::vector<std::string> input_paths(const BakeJob& job) {
    std::vector<std::string> out;
    if (!job.low.empty()) out.push_back(job.low);
    try {
        const std::vector<std::string> highs = expand_mesh_paths(job.high);
        out.insert(out.end(), highs.begin(), highs.end());
    } catch (const Error&) {
        out.insert(out.end(), job.high.begin(), job.high.end());  // an unreadable folder: the run reports it
    }
    if (!job.height.empty()) out.push_back(job.height);
    if (!job.cage.empty()) out.push_back(job.cage);
    return out;
}

JobResult run(const BakeJob& o, const JobContext& ctx) {
    const auto t_all = Clock::now();
    JobResult result;
    const JobLog log(ctx, result);
    // ---- validate everything that needs no file I/O -----------------------------------
    validate(o);
    const bool from_height = !o.height.empty();

    BakeSettings s;
    if (o.size) std::tie(s.width, s.height) = *o.size;
    s.samples = o.samples;
    s.frame = o.frame;
    s.green = o.convention;
    s.low_normals = o.low_normals;
    s.refinement = o.high_patch;
    if (o.bvh) s.bvh_quality = *o.bvh;
    s.ray_mode = o.rays;
    s.nthreads = ctx.threads;
    if (o.max_distance) s.front_world = s.back_world = *o.max_distance;
    if (o.extrusion) s.front_world = *o.extrusion;

    MapWriteOptions w;
    w.space = o.space;
    w.padding.radius_px = o.padding;
    w.padding.method = o.padding_method;
    w.alpha = o.alpha;
    w.dither = o.dither;
    w.pixel_type = o.depth;
    w.nthreads = ctx.threads;
    w.job_key = ctx.job_key;
    w.png_compression = o.png_compression;
    w.png_filter = png_filter_flags(o.png_filter);

    // Outputs: every path checked before any expensive work, so a bad one writes nothing, and
    // none may be one of the inputs (same device and inode: another spelling or a link too).
    const std::vector<std::string> out_paths = output_paths(o);
    const std::vector<std::string> in_paths = input_paths(o);
    for (const std::string& p : out_paths) {
        check_output_not_input(p, in_paths, p == o.output ? "-o" : "output");
        check_writable_path(p);
        if (!can_write_image_format(p))
            throw Error(p + ": no image format writes this extension (use .png, .exr, .tif, ...)", ErrorKind::Usage);
    }
    // --depth the format cannot hold (float in a PNG) is refused, not substituted (the height
    // map is always float EXR and the mask 8-bit PNG).
    if (o.depth)
        for (BakeMap m : o.maps)
            if (m != BakeMap::Height && m != BakeMap::Mask) check_pixel_type(bake_map_path(o.output, m), *o.depth);

    Phases t;
    BakeFields fields;
    std::string summary;
    if (from_height) run_height(o, ctx, log, s, w, fields, summary, t);
    else run_rays(o, ctx, log, s, w, fields, summary, t, result, result.outputs);
    check_stop(ctx);

    if (!has_udim_token(o.output) || from_height) {
        auto t0 = Clock::now();
        result.outputs = write_bake_maps(o.maps, fields, o.output, w);
        t.write = seconds_since(t0);
    }
    const double total = seconds_since(t_all);
    if (from_height && summary.empty())
        summary = fmt::format("relief bake: {}x{} texels from height map {}, {:.2f} s (load {:.2f}, filter {:.2f}, "
                              "write {:.2f})", s.width, s.height, o.height, total, t.load, t.rays, t.write);
    else if (from_height)
        summary += fmt::format("{:.2f} s (load {:.2f}, filter {:.2f}, frames {:.2f}, padding {:.2f}, write {:.2f})",
                               total, t.load, t.rays, t.bvh, t.pad, t.write);
    else
        summary += fmt::format("{:.2f} s (load {:.2f}, BVH {:.2f}, rays {:.2f}, padding {:.2f}, write {:.2f})", total,
                               t.load, t.bvh, t.rays, t.pad, t.write);
    result.summary = summary;
    if (from_height) result.statistics.insert(result.statistics.begin(), {"texels", double(s.width) * s.height});
    if (from_height)
        result.timings = {{"load", t.load}, {"filter", t.rays}, {"frames", t.bvh},
                          {"padding", t.pad}, {"write", t.write}, {"total", total}};
    else
        result.timings = {{"load", t.load}, {"bvh", t.bvh}, {"rays", t.rays},
                          {"padding", t.pad}, {"write", t.write}, {"total", total}};
    return result;
}

}  // namespace relief::jobs
