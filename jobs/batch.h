#pragma once
// Running a manifest's jobs in one process (docs/batch.md): in parallel, each isolated (a
// bad asset fails alone), in dependency order (a job that reads another's output waits for
// it), skipping jobs whose outputs are up to date (jobs/job_key.h), optionally one shard of
// N. The runner never prints; it tells a BatchObserver and returns a BatchReport.
#include "jobs/cache.h"
#include "jobs/manifest.h"

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

namespace relief::jobs {

enum class JobStatus {
    Done,         ///< ran and wrote its outputs
    Skipped,      ///< outputs up to date
    Failed,       ///< threw; nothing of it written
    NotRun,       ///< an input it needs comes from a job that failed or did not run
    Interrupted,  ///< the batch was asked to stop before or while it ran
};
std::string_view to_string(JobStatus s);

struct JobOutcome {
    std::string id, entry, kind;
    JobStatus status = JobStatus::NotRun;
    std::string reason;  ///< why it failed, was skipped or would run (--dry-run)
    ErrorKind error_kind = ErrorKind::Internal;  ///< of a failure
    std::string key;     ///< its up-to-date key
    std::vector<std::string> outputs;
    double seconds = 0.0;
    JobResult result;    ///< when it ran
};

struct BatchReport {
    std::string manifest;
    int shard_index = 0, shard_count = 1;
    int jobs_in_manifest = 0;       ///< before sharding
    std::vector<JobOutcome> jobs;   ///< this shard's, in manifest order
    std::vector<std::string> notes; ///< the manifest's (patterns that matched nothing)
    double seconds = 0.0;
    bool dry_run = false;
    CacheStats cache;
    int count(JobStatus s) const;
};

/// What a batch says while it runs; calls are serialized.
class BatchObserver {
public:
    virtual ~BatchObserver() = default;
    virtual void started(const JobOutcome& /*job*/, int /*running*/) {}
    virtual void finished(const JobOutcome& /*job*/, int /*done*/, int /*total*/) {}
    /// A job's own progress (fraction of that job).
    virtual void job_progress(const std::string& /*id*/, double /*fraction*/) {}
    virtual void job_warning(const std::string& /*id*/, const std::string& /*line*/) {}
};

struct BatchOptions {
    int threads = 0;            ///< 0 = all cores; bounds concurrent jobs and their inner loops
    bool force = false;         ///< redo up-to-date jobs too
    bool dry_run = false;       ///< decide what would run, run nothing
    int shard_index = 0;        ///< run the jobs of shard shard_index of shard_count
    int shard_count = 1;
    const std::atomic<bool>* stop = nullptr;  ///< set: start no more jobs, stop running ones
    BatchObserver* observer = nullptr;
    int64_t cache_bytes = int64_t(2) << 30;   ///< meshes and BVHs kept for later jobs
};

/// The shard (0..count-1) of a job: a stable hash of the identity of the group it belongs
/// to (jobs connected by a file one writes and another reads go together, under the
/// identity that sorts first), so adding a job moves no unrelated job to another shard.
std::vector<int> shard_of_jobs(const Manifest& m, int shard_count);

/// "I/N" -> {I, N}; throws relief::Error (Usage) unless 0 <= I < N <= 1e6.
std::pair<int, int> parse_shard(const std::string& text);

BatchReport run_batch(const Manifest& m, const BatchOptions& o);

/// The report as JSON text (docs/batch.md gives the schema).
std::string report_json(const BatchReport& r);
/// Joins shard reports (JSON files) into one; throws relief::Error naming a file that is
/// not a report, or shards that do not fit together (different manifests or counts,
/// a shard missing or given twice).
BatchReport merge_reports(const std::vector<std::string>& paths);
/// The summary lines a terminal shows at the end.
std::string report_summary(const BatchReport& r);

}  // namespace relief::jobs
