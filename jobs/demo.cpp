// The demo job: embedded assets -> files, bakes, contact sheet, previews.
#include <fmt/format.h>

#include "jobs/demo.h"

#include "core/error.h"
#include "core/image_io.h"
#include "mesh/assets.h"
#include "mesh/load.h"

#include <chrono>
#include <filesystem>

namespace relief::jobs {

JobResult run(const DemoJob& o, const JobContext& ctx) {
    namespace fs = std::filesystem;
    const auto t0 = std::chrono::steady_clock::now();
    JobResult result;
    const JobLog log(ctx, result);
    std::error_code ec;
    fs::create_directories(o.out_dir, ec);
    if (ec) throw Error(o.out_dir + ": cannot create directory: " + ec.message(), ErrorKind::Output);
    log.info(fmt::format("relief demo: writing the embedded assets to {}/", o.out_dir));

    std::vector<std::string> meshes, others;
    std::vector<DemoBake> bakes;  // tangent, object, polar and cosine maps of each asset
    for (const std::string& name : demo_asset_names()) {
        check_stop(ctx);
        const DemoAsset a = make_demo_asset(name);
        const std::string low = (fs::path(o.out_dir) / (name + "-low.obj")).string();
        const std::string high = (fs::path(o.out_dir) / (name + "-high.ply")).string();
        write_obj(low, a.low);
        write_ply(high, a.high);
        log.info(fmt::format("  {}: {}", name, a.description));
        meshes.push_back(low);
        meshes.push_back(high);
        if (a.height_field) {
            const std::string hp = (fs::path(o.out_dir) / (name + "-height.png")).string();
            ImageWriteOptions w;
            w.pixel_type = PixelType::UInt16;
            w.color_space = "Linear";
            write_image(hp, height_field_image(*a.height_field, 1024), w);
            others.push_back(hp);
            log.info(fmt::format("  {}: height map {} (1024x1024, 16-bit)", name, hp));
        }
        bakes.push_back(bake_demo_maps(a.low, a.high, o.bake_size, (fs::path(o.out_dir) / name).string(), ctx.threads));
        for (const auto& p : bakes.back().paths) others.push_back(p);
        log.info(fmt::format("  {}: baked {} and {} more maps, {}", name, bakes.back().paths[0],
                             bakes.back().paths.size() - 1, bakes.back().summary));
    }
    std::vector<std::vector<const Image*>> sheet_rows;
    for (const DemoBake& b : bakes) {
        sheet_rows.emplace_back();
        for (const Image& img : b.images) sheet_rows.back().push_back(&img);
    }
    const std::string sheet = (fs::path(o.out_dir) / "contact-sheet.png").string();
    std::vector<std::string> columns;
    for (BakeMap m : demo_bake_maps()) columns.emplace_back(m == BakeMap::Normal ? "tangent" : to_string(m));
    if (!write_contact_sheet(sheet, sheet_rows, 192, demo_asset_names(), columns))
        log.warning("contact sheet written without labels: the DejaVu Sans font (Debian package fonts-dejavu-core) "
                    "was not found");
    others.push_back(sheet);
    log.info(fmt::format("  contact sheet {}: rows {}; columns {}", sheet, fmt::join(demo_asset_names(), ", "),
                         fmt::join(columns, ", ")));
    for (const auto& p : render_demo_previews(o, ctx, log)) others.push_back(p);  // NMSE logged
    result.outputs = meshes;
    result.outputs.insert(result.outputs.end(), others.begin(), others.end());
    result.statistics = {{"meshes", double(meshes.size())}, {"files", double(result.outputs.size())}};
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    result.timings = {{"total", secs}};
    result.summary = fmt::format("relief demo: done in {:.2f} s", secs);
    return result;
}

std::vector<std::string> demo_mesh_paths(const JobResult& r) {
    std::vector<std::string> out;
    for (const auto& p : r.outputs) {
        const std::string ext = std::filesystem::path(p).extension().string();
        if (ext == ".obj" || ext == ".ply") out.push_back(p);
    }
    return out;
}

}  // namespace relief::jobs
