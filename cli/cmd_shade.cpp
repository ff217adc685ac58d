// relief shade: parse the command line into a jobs::ShadeJob, run it, report (docs/shade.md).
#include <fmt/format.h>

#include "cli/commands.h"
#include "cli/job_options.h"
#include "jobs/shade_job.h"

#include <cstdio>

namespace relief::cli {

namespace {

Action setup_shade(CLI::App& app, const GlobalOptions& g) {
    auto* cmd = app.add_subcommand("shade", "Render a relief preview of a mesh with its maps (CPU), or light a "
                                            "normal map as a flat image");
    auto options = bind_job_options(cmd, jobs::shade_job_options());
    return [cmd, options, &g]() -> int {
        if (!*cmd) return -1;
        std::string details;  // --stats: counters and timings, a result: stdout
        (void)run_job_from_command_line(g, *options, "shading",
                                        [&details](const jobs::ShadeJob& job, const jobs::JobContext& ctx) {
                                            return jobs::run(job, ctx, &details);
                                        });
        if (!details.empty()) std::fputs(details.c_str(), stdout);
        return kExitOk;
    };
}

}  // namespace

RELIEF_REGISTER_COMMAND(shade, 30, setup_shade);

}  // namespace relief::cli
