// relief batch MANIFEST: many jobs in one process (docs/batch.md). Parse -> jobs::run_batch
// -> progress on the terminal (or plain lines, or JSON lines) -> summary, report, exit code.
#include <fmt/format.h>

#include "cli/commands.h"
#include "core/atomic_file.h"
#include "core/cancel.h"
#include "core/error.h"
#include "jobs/batch.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <unistd.h>

namespace relief::cli {

namespace {

struct BatchCommandOptions {
    std::string manifest;
    std::string report;
    bool force = false, dry_run = false, json = false, example = false;
    std::string shard;
    std::vector<std::string> merge;
};

std::string clock_text(double s) {
    const int t = static_cast<int>(s + 0.5);
    return t >= 3600 ? fmt::format("{}:{:02}:{:02}", t / 3600, t / 60 % 60, t % 60) : fmt::format("{}:{:02}", t / 60, t % 60);
}

// Shows a running batch: on a terminal one status line (a bar of jobs finished, elapsed
// time, an estimate, the jobs running and how far each is), elsewhere one plain line per
// finished job, with --json one JSON object per event.
class BatchProgress : public jobs::BatchObserver {
public:
    BatchProgress(const GlobalOptions& g, bool json, bool dry_run)
        : m_g(g), m_json(json), m_dry_run(dry_run), m_tty(!g.quiet && !json && ::isatty(::fileno(stderr))),
          m_t0(std::chrono::steady_clock::now()) {}
    ~BatchProgress() override { clear(); }

    void started(const jobs::JobOutcome& job, int) override {
        m_running[job.id] = 0.0;
        if (m_json) emit({{"event", "started"}, {"id", job.id}, {"kind", job.kind}});
        draw();
    }
    void job_progress(const std::string& id, double f) override {
        auto it = m_running.find(id);
        if (it == m_running.end()) return;
        const int before = static_cast<int>(it->second * 100), after = static_cast<int>(f * 100);
        it->second = f;
        if (after != before) draw();
    }
    void job_warning(const std::string& id, const std::string& line) override {
        if (m_json) {
            emit({{"event", "warning"}, {"id", id}, {"message", line}});
            return;
        }
        clear();
        log_warning(id + ": " + line);
        draw();
    }
    void finished(const jobs::JobOutcome& job, int done, int total) override {
        m_running.erase(job.id);
        m_done = done;
        m_total = total;
        if (job.status == jobs::JobStatus::Done || job.status == jobs::JobStatus::Skipped) {
            if (job.status == jobs::JobStatus::Done) {
                m_done_seconds += job.seconds;
                ++m_ran;
            }
        }
        if (m_json) {
            emit({{"event", "finished"},
                  {"id", job.id},
                  {"status", std::string(jobs::to_string(job.status))},
                  {"reason", job.reason},
                  {"seconds", job.seconds},
                  {"done", done},
                  {"total", total}});
            return;
        }
        clear();
        if (job.status == jobs::JobStatus::Failed) {
            log_error(fmt::format("{} failed: {}", job.id, job.reason));
        } else if (!m_tty && !m_g.quiet && !m_dry_run) {  // a dry run's summary lists every job
            std::fprintf(stderr, "relief batch: [%d/%d] %s %s (%.2f s)\n", done, total,
                         std::string(jobs::to_string(job.status)).c_str(), job.id.c_str(), job.seconds);
        }
        draw();
    }
    void clear() {
        if (m_shown) std::fprintf(stderr, "\r\033[K");
        m_shown = false;
    }

private:
    void emit(const nlohmann::json& j) {
        std::fputs((j.dump() + "\n").c_str(), stdout);
        std::fflush(stdout);
    }
    void draw() {
        if (!m_tty) return;
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - m_t0).count();
        const int width = 24, filled = m_total ? m_done * width / m_total : 0;
        std::string line = fmt::format("[{}{}] {}/{} jobs {}", std::string(filled, '#'), std::string(width - filled, '.'),
                                       m_done, m_total ? m_total : m_done, clock_text(elapsed));
        if (m_done > 0 && m_total > m_done)
            line += fmt::format(" ~{} left", clock_text(elapsed / m_done * (m_total - m_done)));
        for (const auto& [id, f] : m_running) line += fmt::format(" | {} {:.0f}%", id, f * 100);
        if (line.size() > 160) line = line.substr(0, 157) + "...";
        std::fprintf(stderr, "\r\033[K%s", line.c_str());
        std::fflush(stderr);
        m_shown = true;
    }

    const GlobalOptions& m_g;
    bool m_json, m_dry_run, m_tty;
    bool m_shown = false;
    std::chrono::steady_clock::time_point m_t0;
    std::map<std::string, double> m_running;
    int m_done = 0, m_total = 0, m_ran = 0;
    double m_done_seconds = 0.0;
};

void write_text_atomically(const std::string& path, const std::string& text) {
    AtomicOutput out(path);
    {
        std::ofstream f(out.temp_path(), std::ios::binary | std::ios::trunc);
        if (!f) throw Error(path + ": cannot open for writing", ErrorKind::Output);
        f << text;
        f.flush();
        if (!f) throw Error(path + ": write failed (disk full?)", ErrorKind::Output);
    }
    out.commit();
}

// 128 + the signal that stopped the batch (130 SIGINT, 143 SIGTERM), as a shell reports it.
int interrupted_exit_code() { return cancel_signal() ? 128 + cancel_signal() : kExitInterrupted; }

int exit_code_of(ErrorKind k) {
    switch (k) {
        case ErrorKind::Input: return kExitInput;
        case ErrorKind::Usage: return kExitUsage;
        case ErrorKind::Output: return kExitOutput;
        case ErrorKind::Internal: return kExitInternal;
        case ErrorKind::Cancelled: return interrupted_exit_code();
    }
    return kExitInternal;
}

int run_batch_command(const GlobalOptions& g, const BatchCommandOptions& o) {
    if (o.example) {
        std::fputs(jobs::example_manifest().c_str(), stdout);
        return kExitOk;
    }
    jobs::BatchReport report;
    if (!o.merge.empty()) {
        if (!o.manifest.empty()) throw Error("--merge-reports takes report files, not a manifest", ErrorKind::Usage);
        report = jobs::merge_reports(o.merge);
    } else {
        if (o.manifest.empty()) throw Error("batch: give a MANIFEST (relief batch --example prints one)", ErrorKind::Usage);
        if (!o.report.empty()) check_writable_path(o.report);
        const jobs::Manifest m = jobs::load_manifest(o.manifest);
        jobs::BatchOptions bo;
        bo.threads = g.threads;
        bo.force = o.force;
        bo.dry_run = o.dry_run;
        if (!o.shard.empty()) std::tie(bo.shard_index, bo.shard_count) = jobs::parse_shard(o.shard);
        bo.stop = g.stop;
        // The first SIGINT/SIGTERM stops the batch between tiles/jobs and still reports (main).
        enable_cooperative_cancel();
        BatchProgress progress(g, o.json, o.dry_run);
        bo.observer = &progress;
        report = jobs::run_batch(m, bo);
        progress.clear();
    }
    if (!o.report.empty()) write_text_atomically(o.report, jobs::report_json(report));
    else if (!o.merge.empty()) std::fputs(jobs::report_json(report).c_str(), stdout);
    const std::string summary = jobs::report_summary(report);
    if (o.json)
        std::fputs((nlohmann::json{{"event", "summary"},
                                   {"done", report.count(jobs::JobStatus::Done)},
                                   {"skipped", report.count(jobs::JobStatus::Skipped)},
                                   {"failed", report.count(jobs::JobStatus::Failed)},
                                   {"not_run", report.count(jobs::JobStatus::NotRun)},
                                   {"interrupted", report.count(jobs::JobStatus::Interrupted)},
                                   {"seconds", report.seconds}}
                        .dump() +
                    "\n")
                       .c_str(),
                   stdout);
    else if (!g.quiet || report.count(jobs::JobStatus::Failed) > 0)
        std::fputs(summary.c_str(), stderr);
    if (!o.report.empty()) log_info(g, "  report " + o.report);
    // Exit: the first failure's class (in manifest order), so scripts can tell bad inputs
    // (3) from unwritable outputs (4); jobs not run because an input failed count with it.
    for (const auto& j : report.jobs)
        if (j.status == jobs::JobStatus::Failed) return exit_code_of(j.error_kind);
    if (report.count(jobs::JobStatus::Interrupted) > 0) return interrupted_exit_code();
    if (report.count(jobs::JobStatus::NotRun) > 0 && !report.dry_run) return kExitInput;
    return kExitOk;
}

Action setup_batch(CLI::App& app, const GlobalOptions& g) {
    auto o = std::make_shared<BatchCommandOptions>();
    auto* cmd = app.add_subcommand("batch", "Run a manifest of bake and shade jobs in one process: in parallel, "
                                            "skipping what is up to date, optionally one shard of N");
    cmd->add_option("manifest", o->manifest, "Batch manifest (JSON, docs/batch.md)");
    cmd->add_option("--report", o->report, "Write the report (JSON) here");
    cmd->add_flag("--force", o->force, "Redo jobs whose outputs are up to date");
    cmd->add_flag("--dry-run", o->dry_run, "List what would run and why; run nothing");
    cmd->add_option("--shard", o->shard, "I/N: run only shard I (0-based) of N (stable across manifest edits)");
    cmd->add_flag("--json", o->json, "Progress and summary as JSON lines on stdout");
    cmd->add_flag("--example", o->example, "Print a complete manifest that runs on relief demo's files");
    cmd->add_option("--merge-reports", o->merge, "Join shard reports (JSON) into one (--report FILE, or stdout)");
    return [cmd, o, &g]() -> int { return *cmd ? run_batch_command(g, *o) : -1; };
}

}  // namespace

RELIEF_REGISTER_COMMAND(batch, 40, setup_batch);

}  // namespace relief::cli
