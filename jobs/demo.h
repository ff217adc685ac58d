#pragma once
// `relief demo`: the embedded assets written out, baked, shown on a contact sheet and
// rendered with the reference and the default methods side by side.
#include "bake/bake_maps.h"
#include "core/image.h"
#include "jobs/job.h"

#include <string>
#include <vector>

namespace relief {
struct Mesh;
}

namespace relief::jobs {

struct DemoJob {
    std::string out_dir = "relief-demo";
    int bake_size = 512;       ///< texels of each demo bake
    int preview_size = 384;    ///< pixels of each half of a preview
    int supersampling = 4;
};

/// Writes <out_dir>/<asset>-low.obj, -high.ply (and the plane's -height.png), bakes every
/// map of demo_bake_maps(), writes contact-sheet.png and <asset>-preview.png.
/// result.outputs lists every file; the meshes first.
JobResult run(const DemoJob& job, const JobContext& ctx = {});

/// The meshes a demo run wrote (for `relief info`).
std::vector<std::string> demo_mesh_paths(const JobResult& r);

/// Rays per hit of the demo's ambient-occlusion and thickness maps, far fewer than a bake's
/// defaults (64, 32) to keep `relief demo` quick: the contact sheet shrinks each 512^2 map to
/// 192^2, averaging ~7 texels' rays, and a thickness ray, which crosses the object's inside,
/// costs about four occlusion rays. The files are noisier than a default bake's.
constexpr int kDemoAoRays = 16;
constexpr int kDemoThicknessRays = 4;

/// The maps every demo bake writes, in contact-sheet order.
std::vector<BakeMap> demo_bake_maps();

/// What one demo bake wrote: the maps of demo_bake_maps() (in that order), their paths, and
/// a one-line summary.
struct DemoBake {
    std::vector<std::string> paths;
    std::vector<Image> images;  ///< encoded values in [0,1], as written (world-position: 0.5 + 0.5 p)
    std::string summary;
};

/// Bakes `low` against `high` at size x size (defaults otherwise, ambient occlusion and
/// thickness with the rays above) and writes <path_prefix>-normal.png plus a sibling per
/// map of demo_bake_maps().
DemoBake bake_demo_maps(const Mesh& low, const Mesh& high, int size, const std::string& path_prefix, int threads);

/// Writes an 8-bit RGB contact sheet: one row per entry of `rows`, each image's first three
/// channels (one channel: grey) box-filtered to `cell` x `cell` pixels, 4-pixel gaps, the
/// row labels in a band on the left and the column labels above (when given). Returns false
/// when the labels could not be drawn (no font; core/text.h): the sheet is written without.
bool write_contact_sheet(const std::string& path, const std::vector<std::vector<const Image*>>& rows, int cell,
                         const std::vector<std::string>& row_labels = {},
                         const std::vector<std::string>& column_labels = {});

/// Writes <out_dir>/<asset>-preview.png (reference left, defaults right; the plane adds a
/// row: pom left, the seed's parallax right), reading <asset>-low.obj, <asset>-normal.png
/// and plane-height.png from out_dir when they exist and baking in memory otherwise.
/// Returns the paths written.
std::vector<std::string> render_demo_previews(const DemoJob& job, const JobContext& ctx, const JobLog& log);

}  // namespace relief::jobs
