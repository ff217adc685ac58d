// relief shade: parse the command line into a jobs::ShadeJob, run it, report (docs/shade.md).
#include <fmt/format.h>

#include "cli/commands.h"
#include "cli/job_options.h"
#include "cli/terminal_observer.h"
#include "jobs/job_key.h"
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
        jobs::ShadeJob job;
        options->apply(job);
        TerminalObserver observer(g, "shading");
        jobs::JobContext ctx;
        ctx.observer = &observer;
        ctx.threads = g.threads;
        ctx.stop = g.stop;
        jobs::validate(job);
        ctx.job_key = jobs::job_key(job);
        std::string details;
        const jobs::JobResult r = jobs::run(job, ctx, &details);
        observer.finish();
        log_info(g, r.summary);
        if (!details.empty()) std::fputs(details.c_str(), stdout);
        return kExitOk;
    };
}

}  // namespace

RELIEF_REGISTER_COMMAND(shade, 30, setup_shade);

}  // namespace relief::cli
