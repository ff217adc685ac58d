#include <fmt/format.h>

#include "jobs/batch.h"

#include "core/error.h"
#include "core/parallel.h"
#include "jobs/job_key.h"
#include "jobs/report_format.h"

#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <filesystem>
#include <map>
#include <mutex>
#include <numeric>

namespace relief::jobs {

namespace fs = std::filesystem;

std::string_view to_string(JobStatus s) {
    switch (s) {
        case JobStatus::Done: return "done";
        case JobStatus::Skipped: return "skipped";
        case JobStatus::Failed: return "failed";
        case JobStatus::NotRun: return "not-run";
        case JobStatus::Interrupted: return "interrupted";
    }
    return "?";
}

int BatchReport::count(JobStatus s) const {
    return static_cast<int>(std::count_if(jobs.begin(), jobs.end(), [s](const JobOutcome& j) { return j.status == s; }));
}

namespace {

// FNV-1a, 64 bits: a hash fixed by its definition, so shards stay where they are across
// relief versions and machines (std::hash promises neither).
uint64_t stable_hash(const std::string& s) {
    uint64_t h = 0xcbf29ce484222325ull;
    for (unsigned char c : s) {
        h ^= c;
        h *= 0x100000001b3ull;
    }
    return h;
}

std::string canonical(const std::string& p) {
    std::error_code ec;
    const fs::path c = fs::weakly_canonical(p, ec);
    return ec ? fs::path(p).lexically_normal().string() : c.string();
}

// For each job, the jobs (indices into m.jobs) that write a file it reads.
std::vector<std::vector<int>> producers_of(const Manifest& m) {
    std::map<std::string, int> writer;
    for (std::size_t i = 0; i < m.jobs.size(); ++i)
        for (const std::string& out : output_paths(m.jobs[i].job)) writer[canonical(out)] = int(i);
    std::vector<std::vector<int>> prods(m.jobs.size());
    for (std::size_t i = 0; i < m.jobs.size(); ++i)
        for (const std::string& in : input_paths(m.jobs[i].job)) {
            const auto it = writer.find(canonical(in));
            if (it != writer.end() && it->second != int(i) &&
                std::find(prods[i].begin(), prods[i].end(), it->second) == prods[i].end())
                prods[i].push_back(it->second);
        }
    return prods;
}

int find_root(std::vector<int>& parent, int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
}

}  // namespace

std::vector<int> shard_of_jobs(const Manifest& m, int shard_count) {
    const int n = int(m.jobs.size());
    std::vector<int> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    const auto prods = producers_of(m);
    for (int i = 0; i < n; ++i)
        for (int p : prods[i]) parent[find_root(parent, i)] = find_root(parent, p);
    std::vector<std::string> group_id(n);
    for (int i = 0; i < n; ++i) {
        std::string& g = group_id[find_root(parent, i)];
        if (g.empty() || m.jobs[i].id < g) g = m.jobs[i].id;
    }
    std::vector<int> shard(n);
    for (int i = 0; i < n; ++i)
        shard[i] = int(stable_hash(group_id[find_root(parent, i)]) % uint64_t(std::max(1, shard_count)));
    return shard;
}

std::pair<int, int> parse_shard(const std::string& text) {
    const std::size_t slash = text.find('/');
    auto number = [&](std::string_view s, int& out) {
        const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
        return !s.empty() && ec == std::errc() && end == s.data() + s.size();
    };
    int i = -1, n = 0;
    if (slash == std::string::npos || !number(std::string_view(text).substr(0, slash), i) ||
        !number(std::string_view(text).substr(slash + 1), n) || n < 1 || n > 1000000 || i < 0 || i >= n)
        throw Error(fmt::format("--shard '{}': expected I/N with 0 <= I < N (e.g. 0/4 .. 3/4)", text),
                    ErrorKind::Usage);
    return {i, n};
}

namespace {

// Forwards one job's progress and warnings to the batch observer under the batch's lock.
class JobForwarder : public JobObserver {
public:
    JobForwarder(BatchObserver* o, std::mutex& mutex, std::string id) : m_o(o), m_mutex(mutex), m_id(std::move(id)) {}
    void progress(double f) override {
        if (!m_o) return;
        std::lock_guard lock(m_mutex);
        m_o->job_progress(m_id, f);
    }
    void warning(const std::string& line) override {
        if (!m_o) return;
        std::lock_guard lock(m_mutex);
        m_o->job_warning(m_id, line);
    }

private:
    BatchObserver* m_o;
    std::mutex& m_mutex;
    std::string m_id;
};

// Why a job must run, or "" when every output carries the key it would write.
std::string why_run(const std::vector<std::string>& outputs, const std::string& key) {
    for (const std::string& out : outputs) {
        std::error_code ec;
        if (!fs::exists(out, ec)) return "output " + out + " is missing";
        const std::string recorded = recorded_job_key(out);
        if (recorded.empty()) return "output " + out + " records no job key";
        if (recorded != key) return "output " + out + " was made from other inputs or options";
    }
    return "";
}

}  // namespace

BatchReport run_batch(const Manifest& m, const BatchOptions& o) {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    BatchReport report;
    report.manifest = m.path;
    report.shard_index = o.shard_index;
    report.shard_count = o.shard_count;
    report.jobs_in_manifest = int(m.jobs.size());
    report.notes = m.notes;
    report.dry_run = o.dry_run;

    // ---- this shard's jobs and their dependencies ------------------------------------------
    const std::vector<int> shard = shard_of_jobs(m, o.shard_count);
    std::vector<int> selected;  // indices into m.jobs
    std::vector<int> slot(m.jobs.size(), -1);
    for (std::size_t i = 0; i < m.jobs.size(); ++i)
        if (shard[i] == o.shard_index) {
            slot[i] = int(selected.size());
            selected.push_back(int(i));
        }
    const auto all_prods = producers_of(m);
    const int n = int(selected.size());
    std::vector<std::vector<int>> prods(n), dependents(n);
    for (int s = 0; s < n; ++s)
        for (int p : all_prods[selected[s]]) {
            prods[s].push_back(slot[p]);  // same group, so same shard
            dependents[slot[p]].push_back(s);
        }
    report.jobs.resize(n);
    for (int s = 0; s < n; ++s) {
        const BatchJob& bj = m.jobs[selected[s]];
        JobOutcome& out = report.jobs[s];
        out.id = bj.id;
        out.entry = bj.entry;
        out.kind = std::string(kind_name(bj.job));
        out.outputs = output_paths(bj.job);
    }

    // ---- run in dependency order, in parallel ------------------------------------------------
    JobCache cache(o.cache_bytes);
    std::mutex mutex;  // guards waiting, finished_count and the observer
    std::vector<int> waiting(n);
    for (int s = 0; s < n; ++s) waiting[s] = int(prods[s].size());
    std::vector<bool> will_change(n, false);  // dry run: this job's outputs would be rewritten
    int finished_count = 0, running = 0;
    const int threads = thread_count(o.threads);
    tbb::task_arena arena(threads);
    tbb::task_group group;

    std::function<void(int)> run_one = [&](int s) {
        const BatchJob& bj = m.jobs[selected[s]];
        JobOutcome& out = report.jobs[s];
        const auto tj = Clock::now();
        // A producer that failed, did not run or was interrupted leaves this job's input stale.
        std::string blocked;
        bool input_changes = false;
        for (int p : prods[s]) {
            const JobOutcome& po = report.jobs[p];
            if (po.status == JobStatus::Failed || po.status == JobStatus::NotRun ||
                po.status == JobStatus::Interrupted) {
                blocked = fmt::format("needs {} from {}, which {}", po.outputs.empty() ? std::string("output") : po.outputs[0],
                                      po.id, po.status == JobStatus::Failed ? "failed" : "did not run");
                break;
            }
            if (will_change[p]) input_changes = true;
        }
        if (o.stop && o.stop->load()) {
            out.status = JobStatus::Interrupted;
            out.reason = "the batch was stopped before this job started";
        } else if (!blocked.empty()) {
            out.status = JobStatus::NotRun;
            out.reason = blocked;
        } else {
            out.key = job_key(bj.job);
            const std::string why = o.force ? std::string("--force")
                                    : input_changes ? std::string("an input is rebuilt by an earlier job")
                                                    : why_run(out.outputs, out.key);
            if (why.empty()) {
                out.status = JobStatus::Skipped;
                out.reason = "up to date";
            } else if (o.dry_run) {
                out.status = JobStatus::NotRun;
                out.reason = "would run: " + why;
                std::lock_guard lock(mutex);
                will_change[s] = true;
            } else {
                {
                    std::lock_guard lock(mutex);
                    ++running;
                    if (o.observer) o.observer->started(out, running);
                }
                // A batch makes the folders its outputs go to (a single command does not:
                // there a missing folder is more often a typo).
                for (const std::string& p : out.outputs) {
                    const fs::path dir = fs::path(p).parent_path();
                    std::error_code ec;
                    if (!dir.empty()) fs::create_directories(dir, ec);
                }
                JobForwarder forward(o.observer, mutex, out.id);
                JobContext ctx;
                ctx.observer = &forward;
                ctx.cache = &cache;
                ctx.threads = threads;
                ctx.stop = o.stop;
                ctx.job_key = out.key;
                try {
                    // Isolated: while this job waits inside one of its own parallel loops, its
                    // thread must not pick up another job of the batch, which might wait for
                    // a cache entry this very job is still making (a deadlock).
                    tbb::this_task_arena::isolate([&] { out.result = run(bj.job, ctx); });
                    out.status = JobStatus::Done;
                    out.reason = why;
                } catch (const Error& e) {
                    const bool stopped = o.stop && o.stop->load();
                    out.status = stopped ? JobStatus::Interrupted : JobStatus::Failed;
                    out.error_kind = e.kind();
                    out.reason = stopped ? "interrupted while running; nothing of it was written" : e.what();
                } catch (const std::bad_alloc&) {
                    out.status = JobStatus::Failed;
                    out.error_kind = ErrorKind::Internal;
                    out.reason = "out of memory";
                } catch (const std::exception& e) {
                    out.status = JobStatus::Failed;
                    out.error_kind = ErrorKind::Internal;
                    out.reason = std::string("unexpected failure: ") + e.what();
                }
                std::lock_guard lock(mutex);
                --running;
            }
        }
        out.seconds = std::chrono::duration<double>(Clock::now() - tj).count();
        std::vector<int> ready;
        {
            std::lock_guard lock(mutex);
            ++finished_count;
            if (o.observer) o.observer->finished(out, finished_count, n);
            for (int d : dependents[s])
                if (--waiting[d] == 0) ready.push_back(d);
        }
        for (int d : ready) group.run([&run_one, d] { run_one(d); });
    };

    arena.execute([&] {
        for (int s = 0; s < n; ++s)
            if (waiting[s] == 0) group.run([&run_one, s] { run_one(s); });
        group.wait();
    });
    // Jobs still waiting read each other's outputs in a circle: none can go first.
    for (int s = 0; s < n; ++s)
        if (waiting[s] > 0) {
            report.jobs[s].status = JobStatus::NotRun;
            report.jobs[s].reason = "its inputs and outputs form a cycle with other jobs of the manifest";
        }
    report.cache = cache.stats();
    report.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return report;
}

std::string report_summary(const BatchReport& r) {
    std::string s = fmt::format("relief batch: {} jobs{} in {:.2f} s: {} done, {} skipped (up to date), {} failed",
                                r.jobs.size(),
                                r.shard_count > 1 ? fmt::format(" (shard {}/{} of {})", r.shard_index, r.shard_count,
                                                                r.jobs_in_manifest)
                                                  : std::string(),
                                r.seconds, r.count(JobStatus::Done), r.count(JobStatus::Skipped),
                                r.count(JobStatus::Failed));
    const int not_run = r.count(JobStatus::NotRun), interrupted = r.count(JobStatus::Interrupted);
    if (r.dry_run) s += fmt::format(", {} would run", not_run);
    else if (not_run) s += fmt::format(", {} not run (an input failed)", not_run);
    if (interrupted) s += fmt::format(", {} interrupted", interrupted);
    s += '\n';
    for (const auto& j : r.jobs) {
        if (j.status == JobStatus::Failed) s += fmt::format("  failed   {}: {}\n", j.id, j.reason);
        else if (j.status == JobStatus::NotRun) s += fmt::format("  {}  {}: {}\n", r.dry_run ? "run    " : "not run", j.id, j.reason);
        else if (j.status == JobStatus::Interrupted) s += fmt::format("  stopped  {}: {}\n", j.id, j.reason);
        else if (r.dry_run && j.status == JobStatus::Skipped) s += fmt::format("  skip     {}: {}\n", j.id, j.reason);
    }
    for (const auto& note : r.notes) s += "  note     " + note + "\n";
    return s;
}

}  // namespace relief::jobs
