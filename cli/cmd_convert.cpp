// relief convert IN -o OUT, and IN... -o PATTERN: parse the command line into jobs::ConvertJob
// values (one per input), run them, report (docs/convert.md). One input runs as relief bake
// runs; several run as one batch (in parallel, each isolated: a bad file fails alone).
#include <fmt/format.h>

// jobs/convert_job.h first: cli/job_options.h's templates call jobs::validate and
// jobs::job_key by qualified name, which finds only the overloads declared before them.
#include "jobs/convert_job.h"

#include "cli/commands.h"
#include "cli/job_options.h"
#include "jobs/batch.h"
#include "jobs/manifest.h"

#include <cstdio>

namespace relief::cli {

namespace {

// Several inputs: failures and warnings as they come, one line per file unless --quiet.
class ConvertProgress : public jobs::BatchObserver {
public:
    explicit ConvertProgress(const GlobalOptions& g) : m_g(g) {}
    void job_warning(const std::string& id, const std::string& line) override { log_warning(id + ": " + line); }
    void finished(const jobs::JobOutcome& job, int done, int total) override {
        if (job.status == jobs::JobStatus::Failed) log_error(job.reason);
        else if (job.status == jobs::JobStatus::Done)
            log_info(m_g, fmt::format("[{}/{}] {}", done, total, job.result.summary));
    }

private:
    const GlobalOptions& m_g;
};

Action setup_convert(CLI::App& app, const GlobalOptions& g) {
    auto* cmd = app.add_subcommand("convert", "Convert normal maps and relief textures: format, depth, green "
                                              "convention, encoding, space and frame, height to normal, size, "
                                              "tiled MIP-mapped output");
    auto options = bind_job_options(cmd, jobs::convert_job_options());
    // IN...: the table's one input per job, many on the command line.
    CLI::Option* inputs = cmd->get_option("input");
    inputs->expected(1, CLI::detail::expected_max_vector_size)->allow_extra_args();
    inputs->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    return [cmd, options, inputs, &g]() -> int {
        if (!*cmd) return -1;
        jobs::ConvertJob proto;
        options->apply(proto);
        const std::vector<std::string> files = inputs->results();
        const jobs::Manifest m = jobs::convert_manifest(proto, files);
        if (m.jobs.size() == 1) {
            // One input: as relief bake runs, with -o's placeholders substituted (the output is
            // not part of the job's key).
            const jobs::ConvertJob& one = std::get<jobs::ConvertJob>(m.jobs.front().job);
            run_job_from_command_line(g, *options, "converting",
                                      [&one](const jobs::ConvertJob&, const jobs::JobContext& ctx) {
                                          return jobs::run(one, ctx);
                                      });
            return kExitOk;
        }
        jobs::BatchOptions bo;
        bo.threads = g.threads;
        bo.force = true;  // a command does what it is told; relief batch skips what is up to date
        bo.stop = g.stop;
        // As relief batch: the first SIGINT/SIGTERM stops between files and still reports.
        enable_cooperative_cancel();
        ConvertProgress progress(g);
        bo.observer = &progress;
        const jobs::BatchReport report = jobs::run_batch(m, bo);
        const int failed = report.count(jobs::JobStatus::Failed);
        if (!g.quiet || failed > 0) std::fputs(jobs::report_summary(report).c_str(), stderr);
        for (const auto& j : report.jobs)
            if (j.status == jobs::JobStatus::Failed) return exit_code_of(j.error_kind);
        if (report.count(jobs::JobStatus::Interrupted) > 0) return exit_code_of(ErrorKind::Cancelled);
        return kExitOk;
    };
}

}  // namespace

RELIEF_REGISTER_COMMAND(convert, 25, setup_convert);

}  // namespace relief::cli
