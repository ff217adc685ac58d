// The shade job: option table, validation and the run (docs/shade.md).
#include <fmt/format.h>

#include "jobs/shade_job.h"

#include "core/atomic_file.h"
#include "core/image_io.h"
#include "core/memory_budget.h"
#include "core/parallel.h"
#include "shade/shade_memory.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "jobs/cache.h"
#include "jobs/subdivide_step.h"
#include "mesh/load.h"
#include "mesh/subdivide.h"
#include "mesh/udim.h"
#include "shade/maps.h"
#include "shade/output.h"
#include "shade/preview.h"
#include "shade/renderer.h"
#include "shade/spec_parse.h"
#include "shade/udim_atlas.h"

#include <chrono>
#include <memory>
#include <optional>

namespace relief::jobs {

namespace {

using J = ShadeJob;

// A text option whose value must be one of `allowed` (kept as text in the job).
Option<J> text_choice(std::string name, std::string J::*field, std::vector<std::string> allowed, std::string help,
                      bool may_be_empty = false) {
    Option<J> o;
    o.name = name;
    o.type = OptionType::Choice;
    o.allowed = allowed;
    o.help = std::move(help);
    o.set = [name, field, allowed, may_be_empty](J& j, const std::string& v) {
        if (may_be_empty && v.empty()) {
            j.*field = v;
            return;
        }
        if (std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
            throw Error(option_error_prefix(name, v) + "unknown value (valid: " + join_words(allowed) + ")",
                        ErrorKind::Usage);
        }
        j.*field = v;
    };
    o.get = [field](const J& j) { return j.*field; };
    return o;
}

// A text option checked by `check` (which throws relief::Error naming what is wrong).
template <class Check>
Option<J> checked_text(std::string name, std::string J::*field, Check check, std::string help) {
    Option<J> o;
    o.name = name;
    o.type = OptionType::String;
    o.help = std::move(help);
    o.set = [name, field, check](J& j, const std::string& v) {
        try {
            check(v);
        } catch (const Error& e) {
            throw Error(option_error_prefix(name, v) + e.what(), ErrorKind::Usage);
        }
        j.*field = v;
    };
    o.get = [field](const J& j) { return j.*field; };
    return o;
}

OptionTable<J> make_shade_options() {
    OptionTable<J> t;
    auto add = [&t](Option<J> o) -> Option<J>& {
        t.push_back(std::move(o));
        return t.back();
    };
    add(string_option<J>("mesh", &J::mesh, "Mesh (.obj, .ply, .off, .stl); omit for the texture-space preview",
                         PathRole::Input))
        .positional = true;
    add(string_option<J>("normal-map", &J::normal_map, "Normal map (any baker's; relief metadata read when present)",
                         PathRole::Input));
    add(string_option<J>("cosine-map", &J::cosine_map,
                         "Cosine map for relief=brdf-* (derived from --normal-map if absent)", PathRole::Input));
    add(string_option<J>("height", &J::height_map, "Height map for relief=parallax, steep, pom (1 = top)",
                         PathRole::Input));
    add(string_option<J>("color", &J::color_map, "Colour texture (converted from --color-space to scene-linear)",
                         PathRole::Input));
    add(string_option<J>("output", &J::output, "Output image: .exr scene-linear, .png etc. display-referred",
                         PathRole::Output))
        .alias = "-o";
    add(string_option<J>("exr", &J::linear_output, "Also write the scene-linear image here (.exr)", PathRole::Output));
    add(size_option<J>("size", &J::size, 16384,
                       "Output size in pixels: N or WxH, 1..16384 (default 1024; texture preview: the map's size)"));
    add(optional_integer_option<J>("ss", &J::supersampling, 1, 16,
                                   "Supersampling: samples per pixel along each axis, 1..16 (default 4; 1 for "
                                   "the texture preview)"));
    add(checked_text("camera", &J::camera, [](const std::string& v) { (void)parse_camera_spec(v); },
                     "eye=x,y,z:target=x,y,z:up=x,y,z:fov=deg:azimuth=deg:elevation=deg:margin=f (default: frame "
                     "the mesh bounds)"));
    {
        Option<J> o;
        o.name = "light";
        o.type = OptionType::String;
        o.repeatable = true;
        o.help = "dir=x,y,z | view=x,y,z | point=x,y,z, then :intensity=I:color=r,g,b (repeatable; default: a key "
                 "light from the upper left)";
        o.set = [](J& j, const std::string& v) {
            try {
                (void)parse_light(v);
            } catch (const Error& e) {
                throw Error(option_error_prefix("light", v) + e.what(), ErrorKind::Usage);
            }
            j.lights.push_back(v);
        };
        o.get = [](const J& j) { return join_words(j.lights, "\n"); };
        o.clear = [](J& j) { j.lights.clear(); };
        add(std::move(o));
    }
    add(checked_text("method", &J::methods, [](const std::string& v) { (void)parse_method_set(v); },
                     "family=method,... (unit, texcoord, brdf, tangent, relief), or 'reference' / 'default' first"));
    add(text_choice("normal-space", &J::space, {"tangent", "object"}, "Override the map's space", true));
    add(text_choice("frame", &J::frame, {"mikktspace", "normal-only"}, "Override the map's tangent frame", true));
    add(text_choice("green", &J::green, {"gl", "dx"}, "Override the map's green convention", true));
    add(text_choice("encoding", &J::encoding, {"rgb", "polar", "octahedral"}, "Override the map's encoding", true));
    add(text_choice("wrap", &J::wrap, {"repeat", "clamp"}, "Texture addressing"));
    add(text_choice("lobe", &J::lobe, {"blinn", "phong"}, "Specular lobe: blinn (N.H), phong (R.V)"));
    add(number_option<J>("exponent", &J::exponent, 0.01, 10000.0, "Specular exponent n"));
    add(number_option<J>("specular", &J::specular, 0.0, 100.0, "Specular weight"));
    add(number_option<J>("ambient", &J::ambient, 0.0, 100.0, "Ambient fraction of the albedo"));
    add(checked_text("albedo", &J::albedo, [](const std::string& v) { (void)parse_vec3(v, "albedo"); },
                     "Surface colour r,g,b (scene-linear) without --color"));
    add(checked_text("background", &J::background, [](const std::string& v) { (void)parse_vec3(v, "background"); },
                     "Background colour r,g,b (scene-linear)"));
    add(number_option<J>("depth-scale", &J::depth_scale_uv, 0.0, 1.0, "Parallax: depth of height 0 in UV units"));
    add(number_option<J>("subdivide", &J::subdivide_deg, 0.0, 179.0,
                         "Refine the mesh first until its normal field is within DEG degrees of the flat mesh (0 = "
                         "off)"));
    add(integer_option<J>("turntable", &J::turntable, 0, 64, "Contact sheet of N views (or light angles); 0 = off"));
    add(text_choice("turntable-mode", &J::turntable_mode, {"view", "light"},
                    "view (camera orbits) or light (light orbits)"));
    add(flag_option<J>("two-sided", &J::two_sided, "Draw back faces too"));
    add(flag_option<J>("stats", &J::stats, "Print per-family counters (fallbacks) and timings to stdout"));
    add(flag_option<J>("alpha", &J::alpha, "Display-referred output keeps the coverage channel"));
    {
        Option<J> o;
        o.name = "bits";
        o.type = OptionType::Choice;
        o.allowed = {"8", "16"};
        o.help = "Display-referred bit depth";
        o.set = [](J& j, const std::string& v) {
            if (v != "8" && v != "16")
                throw Error(option_error_prefix("bits", v) + "expected 8 or 16", ErrorKind::Usage);
            j.bits = v == "8" ? 8 : 16;
        };
        o.get = [](const J& j) { return std::to_string(j.bits); };
        add(std::move(o));
    }
    add(string_option<J>("colorconfig", &J::colorconfig, "OpenColorIO config (default: $OCIO, else built-in sRGB)",
                         PathRole::Input));
    add(string_option<J>("display", &J::display, "OCIO display (default: the config's)"));
    add(string_option<J>("view", &J::view, "OCIO view (default: the display's)"));
    add(string_option<J>("color-space", &J::color_space, "Colour space of --color"));
    return t;
}

template <class E, class Parse>
E parse_enum(const std::string& value, Parse parse, const char* option, const char* known) {
    auto v = parse(value);
    if (!v) throw Error(fmt::format("{}: unknown value '{}' (known: {})", option, value, known), ErrorKind::Usage);
    return *v;
}

ShadeSettings settings_from(const ShadeJob& o, const JobContext& ctx) {
    ShadeSettings s;
    if (o.size) std::tie(s.width_px, s.height_px) = *o.size;
    s.supersampling = o.supersampling.value_or(-1);
    if (!o.camera.empty()) s.camera = parse_camera_spec(o.camera);
    for (const auto& l : o.lights) s.lights.push_back(parse_light(l));
    if (!o.methods.empty()) s.methods = parse_method_set(o.methods);
    s.material.lobe = parse_enum<SpecularLobe>(o.lobe, parse_specular_lobe, "--lobe", "blinn, phong");
    s.material.exponent = static_cast<float>(o.exponent);
    s.material.specular = static_cast<float>(o.specular);
    s.material.ambient = static_cast<float>(o.ambient);
    if (!o.albedo.empty()) s.material.albedo = parse_vec3(o.albedo, "--albedo");
    if (!o.background.empty()) s.background = parse_vec3(o.background, "--background");
    s.wrap = parse_enum<TextureWrap>(o.wrap, parse_texture_wrap, "--wrap", "repeat, clamp");
    s.parallax.depth_scale_uv = static_cast<float>(o.depth_scale_uv);
    s.cull_backfaces = !o.two_sided;
    s.nthreads = ctx.threads;
    return s;
}

NormalMapOverrides overrides_from(const ShadeJob& o) {
    NormalMapOverrides ov;
    if (!o.space.empty())
        ov.space = parse_enum<NormalSpace>(o.space, parse_normal_space, "--normal-space", "tangent, object");
    if (!o.frame.empty())
        ov.frame = parse_enum<TangentFrame>(o.frame, parse_tangent_frame, "--frame", "mikktspace, normal-only");
    if (!o.green.empty()) ov.green = parse_enum<GreenConvention>(o.green, parse_green_convention, "--green", "gl, dx");
    if (!o.encoding.empty())
        ov.encoding =
            parse_enum<NormalEncoding>(o.encoding, parse_normal_encoding, "--encoding", "rgb, polar, octahedral");
    return ov;
}

}  // namespace

const OptionTable<ShadeJob>& shade_job_options() {
    static const OptionTable<ShadeJob> table = make_shade_options();
    return table;
}

void validate(const ShadeJob& o) {
    if (o.output.empty()) throw Error("-o OUT is required", ErrorKind::Usage);
    if (o.mesh.empty() && o.normal_map.empty())
        throw Error("shade: give a MESH, or --normal-map for the texture-space preview", ErrorKind::Usage);
}

std::vector<std::string> output_paths(const ShadeJob& job) {
    std::vector<std::string> out;
    if (!job.linear_output.empty()) out.push_back(job.linear_output);
    out.push_back(job.output);
    return out;
}

// A UDIM tile set (<UDIM> in --normal-map) stands for every existing tile file it names.
std::vector<std::string> input_paths(const ShadeJob& job) {
    std::vector<std::string> out;
    for (const std::string& p : option_paths(shade_job_options(), job, PathRole::Input)) {
        if (!has_udim_token(p)) {
            out.push_back(p);
            continue;
        }
        const std::vector<std::string> tiles = udim_files_matching(p);
        out.insert(out.end(), tiles.begin(), tiles.end());
    }
    return out;
}

JobResult run(const ShadeJob& o, const JobContext& ctx, std::string* details) {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    JobResult result;
    const JobLog log(ctx, result);
    validate(o);
    ShadeSettings st = settings_from(o, ctx);
    check_writable_path(o.output);
    if (!o.linear_output.empty()) check_writable_path(o.linear_output);
    PreviewWriteOptions wo;
    wo.colour.config_path = o.colorconfig;
    wo.colour.display = o.display;
    wo.colour.view = o.view;
    wo.alpha = o.alpha;
    wo.bits = o.bits;
    wo.job_key = ctx.job_key;
    if (ctx.cache) wo.colour.loaded = ctx.cache->colour_config(wo.colour);
    MapReport report;
    const TextureWrap wrap = st.wrap;
    const NormalMapOverrides ov = overrides_from(o);

    // A UDIM tile set is read once the mesh says which tiles it needs.
    const bool udim_normals = has_udim_token(o.normal_map);
    if (udim_normals && o.mesh.empty())
        throw Error(o.normal_map + ": a UDIM tile set needs the MESH (its UVs say which tiles to read)", ErrorKind::Usage);
    for (const std::string* other : {&o.cosine_map, &o.height_map, &o.color_map})
        if (has_udim_token(*other))
            throw Error(*other + ": only --normal-map reads UDIM tile sets", ErrorKind::Usage);
    // None of the outputs may be one of the inputs (same device and inode).
    check_output_not_input(o.output, input_paths(o), "-o");
    if (!o.linear_output.empty()) check_output_not_input(o.linear_output, input_paths(o), "--linear-output");
    {  // The render's peak, from the maps' headers and the frame size, before anything big is allocated.
        ShadeMemoryInputs m;
        m.width = st.width_px;
        m.height = st.height_px;
        m.threads = thread_count(ctx.threads);
        m.turntable_views = o.turntable;
        m.linear_output = !o.linear_output.empty();
        auto add_map = [&](const std::string& path, int64_t decoded) {
            if (path.empty()) return;
            const ImageHeader h = read_image_header(path);
            m.maps.push_back({h.width, h.height, h.channels, decoded});
            if (o.mesh.empty() && !o.size && path == o.normal_map) {  // the texture preview's frame is the map's size
                m.width = h.width;
                m.height = h.height;
            }
        };
        // The normals, and the cosine map some methods derive from them; a UDIM tile set:
        // every tile file there is (the mesh, not loaded yet, may need fewer).
        if (udim_normals)
            for (const std::string& tile : udim_files_matching(o.normal_map)) add_map(tile, 3 + 5);
        else
            add_map(o.normal_map, 3 + 5);
        add_map(o.cosine_map, 5);
        add_map(o.height_map, 1);
        add_map(o.color_map, 3);
        check_memory_budget(estimate_shade_memory(m),
                            fmt::format("rendering {}x{}{}", m.width, m.height,
                                        o.turntable > 0 ? fmt::format(" x {} turntable views", o.turntable) : std::string()));
    }

    std::optional<LoadedNormalMap> normals;
    if (!o.normal_map.empty() && !udim_normals) normals = load_normal_map(o.normal_map, ov, wrap, report);

    auto write_all = [&](Image& img) {
        if (!o.linear_output.empty()) write_preview(o.linear_output, img, wo);
        write_preview(o.output, std::move(img), wo);  // last: converted in place
        result.outputs = output_paths(o);
    };
    auto flush_warnings = [&] {
        for (const auto& w : report.warnings) log.warning(w);
        report.warnings.clear();
    };
    auto secs = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };

    if (o.mesh.empty()) {
        // Texture-space preview: the map lit as a flat image.
        flush_warnings();
        if (!o.size) {
            st.width_px = normals->texture.width();
            st.height_px = normals->texture.height();
        }
        if (st.supersampling < 0) st.supersampling = 1;
        check_stop(ctx);
        Image img = texture_space_preview(normals->texture, st);
        const int w = img.width, h = img.height;
        check_stop(ctx);
        write_all(img);
        result.summary = fmt::format(
            "relief shade: texture-space preview of {} ({}x{}, {}) -> {} in {:.3f} s", o.normal_map, w, h,
            normals->info.from_metadata ? "relief metadata" : "no metadata: tangent, mikktspace, gl", o.output,
            secs(t0, Clock::now()));
        result.timings = {{"total", secs(t0, Clock::now())}};
        return result;
    }

    if (st.supersampling < 0) st.supersampling = 4;
    if (!normals && !udim_normals && o.cosine_map.empty() && o.methods.find("relief=") == std::string::npos) {
        st.methods.relief = ReliefMethod::None;  // a mesh alone: its own normals
        log.info("relief shade: no --normal-map: shading the mesh's own normals (relief=none)");
    }
    std::shared_ptr<const CachedMesh> loaded;
    if (ctx.cache) {
        loaded = ctx.cache->mesh(o.mesh, MeshLoadOptions{});
    } else {
        auto m = std::make_shared<CachedMesh>();
        m->mesh = load_mesh(o.mesh, MeshLoadOptions{}, &m->report);
        loaded = std::move(m);
    }
    const Mesh* mesh = &loaded->mesh;
    Mesh refined;
    if (o.subdivide_deg > 0) {
        // A map baked with `relief bake --subdivide` at the same tolerance matches this mesh
        // exactly (the refinement is deterministic); one baked on the coarse mesh is read
        // through the refined mesh's own interpolated UVs and tangents.
        mesh = &subdivide_step(*mesh, o.mesh, o.subdivide_deg, ctx, log, refined);
    }
    check_stop(ctx);
    Mesh in_atlas;
    if (udim_normals) {
        // The tiles side by side in one texture, the mesh's UVs pointed into it.
        const UdimLayout layout = udim_layout(*mesh);
        UdimAtlas atlas = read_udim_atlas(o.normal_map, layout);
        log.info(fmt::format("relief shade: UDIM tile set {}: {} tiles of {}x{}", o.normal_map, atlas.tiles.size(),
                             atlas.tile_width, atlas.tile_height));
        in_atlas = mesh_in_atlas(*mesh, layout, atlas);
        mesh = &in_atlas;
        normals = decode_normal_map(std::move(atlas.image), o.normal_map, ov, wrap, report);
    }

    std::optional<Texture> cosine, height, colour;
    if (!o.cosine_map.empty()) cosine = load_cosine_map(o.cosine_map, wrap, report);
    else if (normals && uses_cosine_map(st.methods.relief)) cosine = cosine_map_from_normals(normals->texture, wrap);
    if (!o.height_map.empty()) height = load_height_map(o.height_map, wrap, report);
    if (!o.color_map.empty()) {
        ColourOptions co = wo.colour;
        colour = load_color_map(o.color_map, o.color_space, co, wrap, report);
    }
    if (normals) check_map_against_mesh(*mesh, normals->texture, o.normal_map, report);
    if (cosine) {
        check_map_against_mesh(*mesh, *cosine, o.cosine_map.empty() ? "the derived cosine map" : o.cosine_map, report);
        if (normals && !o.cosine_map.empty()) check_same_size(normals->texture, o.normal_map, *cosine, o.cosine_map);
    }
    if (height) check_map_against_mesh(*mesh, *height, o.height_map, report);
    if (colour) check_map_against_mesh(*mesh, *colour, o.color_map, report);
    flush_warnings();

    NormalMapInfo info = normals ? normals->info : NormalMapInfo{};
    if (!normals) {
        // A cosine map alone: frame from the overrides (default mikktspace).
        if (ov.frame) info.frame = *ov.frame;
    }
    ShadeScene scene = make_shade_scene(*mesh, normals ? &normals->texture : nullptr, info, cosine ? &*cosine : nullptr,
                                        height ? &*height : nullptr, colour ? &*colour : nullptr);
    scene.normal_map_name = !o.normal_map.empty() ? o.normal_map : o.cosine_map;
    const auto t_ready = Clock::now();
    check_stop(ctx);

    Image img;
    ShadeCounters counters;
    ShadeTimings timings;
    if (o.turntable > 0) {
        const TurntableMode mode =
            parse_enum<TurntableMode>(o.turntable_mode, parse_turntable_mode, "--turntable-mode", "view, light");
        img = turntable_sheet(scene, st, o.turntable, mode, &counters);
    } else {
        ShadeResult r = render(scene, st);
        img = std::move(r.image);
        counters = r.counters;
        timings = r.timings;
    }
    const auto t_rendered = Clock::now();
    check_stop(ctx);
    const int out_w = img.width, out_h = img.height;
    write_all(img);
    const auto t_written = Clock::now();
    const double render_s = secs(t_ready, t_rendered);
    result.summary = fmt::format(
        "relief shade: {} -> {} ({}x{}, {}x{} samples per pixel, {}) in {:.3f} s: load {:.3f}, render {:.3f} "
        "({:.1f} M shaded samples/s), write {:.3f}",
        o.mesh, o.output, out_w, out_h, st.supersampling, st.supersampling, to_string(st.methods), secs(t0, t_written),
        secs(t0, t_ready), render_s, render_s > 0 ? counters.samples_shaded / render_s * 1e-6 : 0.0,
        secs(t_rendered, t_written));
    result.statistics = {{"pixels", double(out_w) * out_h}, {"samples_shaded", double(counters.samples_shaded)}};
    result.timings = {{"load", secs(t0, t_ready)},
                      {"render", render_s},
                      {"write", secs(t_rendered, t_written)},
                      {"total", secs(t0, t_written)}};
    if (o.stats && details) {
        std::string s = describe_counters(counters);
        if (o.turntable == 0)
            s += fmt::format("time      setup {:.4f} s, tiles {:.4f} s (thread sums: raster {:.4f}, shade {:.4f}, "
                             "resolve {:.4f})\n",
                             timings.setup_s, timings.tiles_s, timings.raster_s, timings.shade_s, timings.resolve_s);
        *details = std::move(s);
    }
    return result;
}

}  // namespace relief::jobs
