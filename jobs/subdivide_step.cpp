#include <fmt/format.h>

#include "jobs/subdivide_step.h"

#include "mesh/subdivide.h"

namespace relief::jobs {

const Mesh& subdivide_step(const Mesh& mesh, const std::string& name, double tolerance_deg, const JobContext& ctx,
                           const JobLog& log, Mesh& refined) {
    SubdivisionOptions so;
    so.tolerance_deg = tolerance_deg;
    so.threads = ctx.threads;
    SubdivisionReport sr;
    refined = subdivide_adaptive(mesh, so, &sr);
    for (const auto& w : sr.warnings) log.warning(name + ": " + w);
    log.info(fmt::format("subdivided {}: {} -> {} triangles, max deviation {:.2f} deg", name, sr.triangles_in,
                         sr.triangles_out, sr.max_deviation_deg));
    return refined;
}

}  // namespace relief::jobs
