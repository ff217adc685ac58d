// The bakes `relief demo` runs on the embedded assets, and the contact sheet of them.
#include <fmt/format.h>

#include "bake/bake_maps.h"
#include "bake/ray_bake.h"
#include "jobs/bake_job.h"
#include "jobs/demo.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/text.h"
#include "mesh/mesh.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <map>

namespace relief::jobs {

std::vector<BakeMap> demo_bake_maps() {
    return {BakeMap::Normal,    BakeMap::Object,    BakeMap::Polar,         BakeMap::Cosine,
            BakeMap::Ao,        BakeMap::BentNormal, BakeMap::Thickness,    BakeMap::Curvature,
            BakeMap::Position,  BakeMap::WorldPosition, BakeMap::WorldNormal, BakeMap::Ids,
            BakeMap::Mask};
}

DemoBake bake_demo_maps(const Mesh& low, const Mesh& high, int size, const std::string& path_prefix, int threads) {
    const auto t0 = std::chrono::steady_clock::now();
    BakeSettings s;
    s.width = s.height = size;
    s.nthreads = threads;
    s.want_coverage = s.want_distance = false;
    s.want_ao = s.want_bent = s.want_thickness = s.want_curvature = s.want_position = s.want_ids = true;
    s.ao.rays = kDemoAoRays;
    s.thickness.rays = kDemoThicknessRays;
    BakeResult r = bake_from_high(low, nullptr, high, s);
    const BakeStats st = r.stats;

    BakeFields f = fields_from(r, s);
    f.high_bounds = high.bounds();
    f.id_names = {high.name.empty() ? std::string("high poly") : high.name};
    pad_fields(f, PaddingOptions{});

    MapWriteOptions w;
    w.nthreads = threads;
    w.curvature_scale = kDefaultCurvatureScalePercent / 100.0 * high.bounds().diagonal();
    w.options_text = fmt::format("source=demo samples=1 frame={} green={} high-patch={} front={:.9g} back={:.9g}",
                                 to_string(s.frame), to_string(s.green), to_string(s.refinement), r.distances.front,
                                 r.distances.back);
    const std::map<std::string, std::string> ao_meta{{"relief:ao-rays", std::to_string(s.ao.rays)},
                                                     {"relief:ao-distance", fmt::format("{:.9g}", r.ao_distance)}};
    w.map_attributes[BakeMap::Ao] = ao_meta;
    w.map_attributes[BakeMap::BentNormal] = ao_meta;
    w.map_attributes[BakeMap::Thickness] = {{"relief:thickness-rays", std::to_string(s.thickness.rays)},
                                            {"relief:thickness-distance", fmt::format("{:.9g}", r.thickness_distance)}};
    const std::vector<BakeMap> maps = demo_bake_maps();
    const std::string main_path = path_prefix + "-normal.png";
    DemoBake out;
    out.paths = write_bake_maps(maps, f, main_path, w);
    for (BakeMap m : maps) {
        out.images.push_back(build_map_image(m, f, w, main_path));
        if (m == BakeMap::WorldPosition)  // world units: shown as 0.5 + 0.5 p (the assets lie within |p| < 1.4)
            for (float& v : out.images.back().pixels) v = 0.5f + 0.5f * v;
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.summary = fmt::format("{}x{}: {} rays + {} occlusion ({} per hit) + {} thickness ({} per hit), {} misses, "
                              "{:.2f} s",
                              size, size, st.rays, st.ao_rays, s.ao.rays, st.thickness_rays, s.thickness.rays,
                              st.sample_misses, secs);
    return out;
}

bool write_contact_sheet(const std::string& path, const std::vector<std::vector<const Image*>>& rows, int cell,
                         const std::vector<std::string>& row_labels, const std::vector<std::string>& column_labels) {
    if (rows.empty() || cell < 1) throw Error("contact sheet: nothing to show", ErrorKind::Internal);
    std::size_t cols = 0;
    for (const auto& r : rows) cols = std::max(cols, r.size());
    const int gap = 4;
    const int left = row_labels.empty() ? 0 : 130, top = column_labels.empty() ? 0 : 30;
    const int W = left + static_cast<int>(cols) * (cell + gap) + gap;
    const int H = top + static_cast<int>(rows.size()) * (cell + gap) + gap;
    Image sheet(W, H, 3, 0.12f);  // dark grey background
    for (std::size_t ry = 0; ry < rows.size(); ++ry)
        for (std::size_t cx = 0; cx < rows[ry].size(); ++cx) {
            const Image& src = *rows[ry][cx];
            const int ox = left + gap + static_cast<int>(cx) * (cell + gap);
            const int oy = top + gap + static_cast<int>(ry) * (cell + gap);
            // Box filter: each sheet pixel averages the source texels whose centres fall in it.
            for (int y = 0; y < cell; ++y)
                for (int x = 0; x < cell; ++x) {
                    const int x0 = x * src.width / cell, x1 = std::max(x0 + 1, (x + 1) * src.width / cell);
                    const int y0 = y * src.height / cell, y1 = std::max(y0 + 1, (y + 1) * src.height / cell);
                    float acc[3] = {0, 0, 0};
                    for (int sy = y0; sy < y1; ++sy)
                        for (int sx = x0; sx < x1; ++sx)
                            for (int c = 0; c < 3; ++c) acc[c] += src.at(sx, sy, std::min(c, src.channels - 1));
                    const float n = float((x1 - x0) * (y1 - y0));
                    for (int c = 0; c < 3; ++c) sheet.at(ox + x, oy + y, c) = acc[c] / n;
                }
        }
    bool labelled = true;
    const std::array<float, 4> ink{0.9f, 0.9f, 0.9f, 1.0f};
    for (std::size_t ry = 0; ry < row_labels.size() && ry < rows.size(); ++ry)
        labelled &= draw_text(sheet, 8, top + gap + static_cast<int>(ry) * (cell + gap) + cell / 2 + 6, row_labels[ry],
                              16, ink);
    for (std::size_t cx = 0; cx < column_labels.size() && cx < cols; ++cx)
        labelled &= draw_text(sheet, left + gap + static_cast<int>(cx) * (cell + gap) + cell / 2, top - 9,
                              column_labels[cx], 16, ink, TextAlign::Center);
    sheet.attributes["relief:kind"] = "contact-sheet";
    ImageWriteOptions w;
    w.pixel_type = PixelType::UInt8;
    w.color_space = "Linear";  // the maps' stored values, shown as they are in the files
    write_image(path, sheet, w);
    return labelled;
}

}  // namespace relief::jobs
