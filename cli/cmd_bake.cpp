// relief bake: parse the command line into a jobs::BakeJob, run it, report (docs/bake.md).
#include <fmt/format.h>

#include "cli/commands.h"
#include "cli/job_options.h"
#include "jobs/bake_job.h"

namespace relief::cli {

namespace {

Action setup_bake(CLI::App& app, const GlobalOptions& g) {
    auto* cmd = app.add_subcommand("bake", "Bake normal maps (and polar, cosine, object-space, ambient-occlusion, "
                                           "bent-normal, thickness, curvature, position and ID maps) from a high "
                                           "poly by ray casting, or from a height map");
    auto options = bind_job_options(cmd, jobs::bake_job_options());
    return [cmd, options, &g]() -> int {
        if (!*cmd) return -1;
        const jobs::JobResult r = run_job_from_command_line(
            g, *options, "baking", [](const jobs::BakeJob& job, const jobs::JobContext& ctx) { return jobs::run(job, ctx); });
        for (const auto& p : r.outputs) log_info(g, "  wrote " + p);
        return kExitOk;
    };
}

}  // namespace

RELIEF_REGISTER_COMMAND(bake, 20, setup_bake);

}  // namespace relief::cli
