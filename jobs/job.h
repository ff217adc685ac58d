#pragma once
// What every job kind shares: how a running job reports (JobObserver), what it may reuse
// between jobs of one batch (JobContext::cache), and what it returns (JobResult). A job
// never prints and never exits; the command line and the batch runner decide what to show.
#include <atomic>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace relief::jobs {

class JobCache;

/// Receives what a job says while it runs. Calls for one job are serialized (never two at
/// once) but may come from any worker thread. Default: ignore everything.
class JobObserver {
public:
    virtual ~JobObserver() = default;
    /// Fraction of this job done, in [0, 1], non-decreasing.
    virtual void progress(double /*fraction*/) {}
    /// A line of information ("relief bake: 4,194,304 texels ..."): the CLI prints it on
    /// stderr unless --quiet.
    virtual void info(const std::string& /*line*/) {}
    /// Something the user should see even with --quiet; also kept in JobResult::warnings.
    virtual void warning(const std::string& /*line*/) {}
};

/// How a job runs: where it reports, what it may share with other jobs, how many threads
/// it may use, and a flag that asks it to stop (checked between phases and per tile; the
/// job then throws relief::Error, removing its temporaries as it unwinds).
struct JobContext {
    JobObserver* observer = nullptr;   ///< nullptr: nobody listens
    JobCache* cache = nullptr;         ///< nullptr: load everything afresh
    int threads = 0;                   ///< 0 = all cores
    const std::atomic<bool>* stop = nullptr;
    /// Recorded in every output's metadata (relief:job-key) so a batch can tell an output
    /// that is up to date; empty writes none.
    std::string job_key;
};

/// What a job did.
struct JobResult {
    std::vector<std::string> outputs;   ///< files written, in order
    std::vector<std::string> warnings;  ///< as sent to JobObserver::warning
    std::string summary;                ///< one line, as the CLI prints it
    /// Named figures for reports (texels, rays, misses, ...), in a stable order.
    std::vector<std::pair<std::string, double>> statistics;
    /// Named phase times in seconds (load, bvh, rays, padding, write, total, ...).
    std::vector<std::pair<std::string, double>> timings;
};

/// Forwards to an observer (or nobody) and keeps the warnings for the result.
class JobLog {
public:
    JobLog(const JobContext& ctx, JobResult& result) : m_observer(ctx.observer), m_result(result) {}
    void info(const std::string& line) const {
        if (m_observer) m_observer->info(line);
    }
    void warning(const std::string& line) const {
        m_result.warnings.push_back(line);
        if (m_observer) m_observer->warning(line);
    }
    void progress(double f) const {
        if (m_observer) m_observer->progress(f);
    }

private:
    JobObserver* m_observer;
    JobResult& m_result;
};

/// Throws relief::Error (kind Internal, "interrupted") when ctx.stop is set.
void check_stop(const JobContext& ctx);

}  // namespace relief::jobs
