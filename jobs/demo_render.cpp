#include <fmt/format.h>

#include "jobs/demo.h"

#include "core/error.h"
#include "core/text.h"
#include "mesh/assets.h"
#include "mesh/load.h"
#include "shade/compare.h"
#include "shade/demo_scenes.h"
#include "shade/maps.h"
#include "shade/output.h"
#include "shade/renderer.h"

#include <array>
#include <chrono>
#include <filesystem>
#include <optional>

namespace relief::jobs {

namespace {

namespace fs = std::filesystem;

// Copies `src` (RGBA) into `dst` at (ox, oy).
void place(Image& dst, const Image& src, int ox, int oy) {
    for (int y = 0; y < src.height; ++y)
        for (int x = 0; x < src.width; ++x)
            for (int c = 0; c < 4; ++c) dst.at(ox + x, oy + y, c) = src.at(x, y, c);
}

std::string fallbacks(const ShadeCounters& c) {
    return fmt::format("fallbacks: unit {} spans + {} samples, texcoord {} pieces, tangent {}, relief {}, brdf {}",
                       c.unit.fallback_spans, c.unit.fallback_samples, c.texcoord.fallback_spans,
                       c.tangent.fallback_samples, c.relief.fallback_samples, c.brdf_fallback_samples);
}

}  // namespace

std::vector<std::string> render_demo_previews(const DemoJob& o, const JobContext& ctx, const JobLog& log) {
    std::vector<std::string> written;
    using Clock = std::chrono::steady_clock;
    log.info(fmt::format("relief demo: previews at {}^2, {}x{} samples: reference methods (left) and the "
                            "defaults (right, {}); NMSE = sum (A - B)^2 / sum B^2 over the scene-linear RGB",
                            o.preview_size, o.supersampling, o.supersampling, to_string(MethodSet{})));
    for (const std::string& name : demo_asset_names()) {
        const fs::path dir(o.out_dir);
        const std::string low = (dir / (name + "-low.obj")).string();
        const std::string normal = (dir / (name + "-normal.png")).string();
        const std::string height = (dir / (name + "-height.png")).string();
        MapReport rep;
        const Mesh mesh = fs::exists(low) ? load_mesh(low) : make_demo_asset(name, false).low;
        Texture normals;
        NormalMapInfo info;
        std::string source;
        if (fs::exists(normal)) {
            LoadedNormalMap m = load_normal_map(normal, {}, TextureWrap::Repeat, rep);
            normals = std::move(m.texture);
            info = m.info;
            source = normal;
        } else {
            const DemoShadeAsset a = make_demo_shade_asset(name, 512, TangentFrame::MikkTSpace, ctx.threads);
            normals = Texture(a.normals, 3);
            info = a.info;
            source = "baked in memory (512^2)";
        }
        std::optional<Texture> heights;
        if (make_demo_asset(name, false).height_field)
            heights = fs::exists(height) ? load_height_map(height, TextureWrap::Clamp, rep)
                                         : Texture(height_field_image(ReliefHeightField{}, 1024), 1, TextureWrap::Clamp);
        for (const auto& w : rep.warnings) log.warning(w);
        const ShadeScene scene = make_shade_scene(mesh, &normals, info, nullptr, heights ? &*heights : nullptr);

        ShadeSettings st;
        st.width_px = st.height_px = o.preview_size;
        st.supersampling = o.supersampling;
        st.nthreads = ctx.threads;
        st.parallax.depth_scale_uv = demo_plane_depth_scale_uv();
        if (heights) st.camera.elevation_deg = 50;  // the flat plane shows more of itself from higher up
        ShadeSettings ref = st;
        ref.methods = reference_methods();
        auto t0 = Clock::now();
        const ShadeResult r = render(scene, ref);
        auto t1 = Clock::now();
        const ShadeResult f = render(scene, st);
        auto t2 = Clock::now();
        const int rows = heights ? 2 : 1;
        Image sheet(2 * o.preview_size, rows * o.preview_size, 4);
        place(sheet, r.image, 0, 0);
        place(sheet, f.image, o.preview_size, 0);
        std::string extra;
        if (heights) {
            ShadeSettings pom = ref, par = st;
            pom.methods.relief = ReliefMethod::Pom;
            par.methods.relief = ReliefMethod::Parallax;
            const ShadeResult a = render(scene, pom), b = render(scene, par);
            place(sheet, a.image, 0, o.preview_size);
            place(sheet, b.image, o.preview_size, o.preview_size);
            extra = fmt::format("; second row pom | parallax (defaults otherwise): NMSE {:.3g}, {} of {} samples "
                                "grazing (pom used)",
                                nmse_rgb(b.image, a.image), b.counters.relief.fallback_samples, b.counters.relief.samples);
        }
        // Which panel is which, in the image itself (no font: the log line below still says it).
        const std::array<float, 4> ink{0.8f, 0.8f, 0.8f, 1.0f};
        const int base = o.preview_size - 10;
        draw_text(sheet, 10, base, "reference methods", 15, ink);
        draw_text(sheet, o.preview_size + 10, base, "defaults", 15, ink);
        if (heights) {
            draw_text(sheet, 10, o.preview_size + base, "pom (reference)", 15, ink);
            draw_text(sheet, o.preview_size + 10, o.preview_size + base, "parallax (the seed's)", 15, ink);
        }
        const std::string out = (dir / (name + "-preview.png")).string();
        check_stop(ctx);
        write_preview(out, sheet);
        written.push_back(out);
        auto secs = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
        log.info(fmt::format("  {}: {} from {}: NMSE {:.3g} (defaults vs reference), render {:.3f} s vs {:.3f} s; "
                                "{}{}",
                                name, out, source, nmse_rgb(f.image, r.image), secs(t1, t2), secs(t0, t1),
                                fallbacks(f.counters), extra));
    }
    return written;
}

}  // namespace relief::jobs
