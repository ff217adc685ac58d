#pragma once
// A shade job: a relief preview of a mesh with its maps (CPU), or a normal map lit as a
// flat image when no mesh is given (docs/shade.md). shade_job_options() is the one table of
// its options.
#include "jobs/job.h"
#include "jobs/options.h"

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace relief::jobs {

struct ShadeJob {
    std::string mesh;  ///< empty: the texture-space preview of normal_map
    std::string normal_map, cosine_map, height_map, color_map;
    std::string output;         ///< .exr scene-linear, others display-referred
    std::string linear_output;  ///< --exr: also the scene-linear image
    std::optional<std::pair<int, int>> size;  ///< none: 1024 (3D), the map's size (texture preview)
    std::optional<int> supersampling;         ///< none: 4 (3D), 1 (texture preview)
    std::string camera;                       ///< shade/camera.h spec text
    std::vector<std::string> lights;          ///< shade/settings.h parse_light texts
    std::string methods;                      ///< "family=method,..." (shade/settings.h)
    std::string space, frame, green, encoding;  ///< overrides of the map's metadata ("" = none)
    std::string wrap = "repeat";
    std::string lobe = "blinn";
    double exponent = 32.0, specular = 0.30, ambient = 0.06;
    std::string albedo, background;  ///< "r,g,b" ("" = default)
    double depth_scale_uv = 0.04;
    int turntable = 0;
    std::string turntable_mode = "view";
    bool two_sided = false;
    bool stats = false;  ///< put per-family counters and timings in JobResult::details
    bool alpha = false;
    int bits = 8;
    std::string colorconfig, display, view;
    std::string color_space = "sRGB";
    double subdivide_deg = 0.0;
};

const OptionTable<ShadeJob>& shade_job_options();

/// Checks what needs no file; throws relief::Error (Usage).
void validate(const ShadeJob& job);
std::vector<std::string> output_paths(const ShadeJob& job);
std::vector<std::string> input_paths(const ShadeJob& job);

/// Renders and writes the preview. With job.stats, `details` receives the counters text.
JobResult run(const ShadeJob& job, const JobContext& ctx = {}, std::string* details = nullptr);

}  // namespace relief::jobs
