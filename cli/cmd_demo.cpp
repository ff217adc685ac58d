// relief demo: run the demo job on the embedded assets, then describe the meshes it wrote.
#include <fmt/format.h>

#include "cli/commands.h"
#include "cli/terminal_observer.h"
#include "jobs/demo.h"

namespace relief::cli {

namespace {

Action setup_demo(CLI::App& app, const GlobalOptions& g) {
    auto job = std::make_shared<jobs::DemoJob>();
    auto* cmd = app.add_subcommand("demo", "Write the embedded default assets, bake their maps and describe them");
    cmd->add_option("-o,--output-dir", job->out_dir, "Directory to write into (created if missing)");
    return [cmd, job, &g]() -> int {
        if (!*cmd) return -1;
        TerminalObserver observer(g, "demo");
        jobs::JobContext ctx;
        ctx.observer = &observer;
        ctx.threads = g.threads;
        ctx.stop = g.stop;
        const jobs::JobResult r = jobs::run(*job, ctx);
        InfoOptions info;
        info.meshes = jobs::demo_mesh_paths(r);
        const int status = run_info(g, info);
        log_info(g, r.summary);
        return status;
    };
}

}  // namespace

RELIEF_REGISTER_COMMAND(demo, 90, setup_demo);

}  // namespace relief::cli
