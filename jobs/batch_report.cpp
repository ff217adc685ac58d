// Batch reports as JSON, and the joining of shard reports (docs/batch.md, "Reports").
#include <fmt/format.h>

#include "core/error.h"
#include "core/version.h"
#include "jobs/batch.h"

#include <nlohmann/json.hpp>

#include <fstream>
#include <set>
#include <sstream>

namespace relief::jobs {

namespace {

using json = nlohmann::json;
constexpr int kReportVersion = 1;

std::string_view kind_text(ErrorKind k) {
    switch (k) {
        case ErrorKind::Input: return "input";
        case ErrorKind::Usage: return "usage";
        case ErrorKind::Output: return "output";
        case ErrorKind::Internal: return "internal";
        case ErrorKind::Cancelled: return "cancelled";
    }
    return "internal";
}

ErrorKind kind_from(const std::string& s) {
    if (s == "input") return ErrorKind::Input;
    if (s == "usage") return ErrorKind::Usage;
    if (s == "output") return ErrorKind::Output;
    if (s == "cancelled") return ErrorKind::Cancelled;
    return ErrorKind::Internal;
}

JobStatus status_from(const std::string& s, const std::string& file) {
    for (JobStatus st : {JobStatus::Done, JobStatus::Skipped, JobStatus::Failed, JobStatus::NotRun,
                         JobStatus::Interrupted})
        if (to_string(st) == s) return st;
    throw Error(fmt::format("{}: unknown job status '{}'", file, s));
}

// Finite numbers as numbers; a non-finite one (a timing cannot be, but be safe) as null.
json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

}  // namespace

std::string report_json(const BatchReport& r) {
    json j;
    j["relief-batch-report"] = kReportVersion;
    j["relief"] = version();
    j["manifest"] = r.manifest;
    j["shard"] = {{"index", r.shard_index}, {"count", r.shard_count}};
    j["jobs_in_manifest"] = r.jobs_in_manifest;
    j["dry_run"] = r.dry_run;
    j["seconds"] = number(r.seconds);
    j["counts"] = {{"done", r.count(JobStatus::Done)},
                   {"skipped", r.count(JobStatus::Skipped)},
                   {"failed", r.count(JobStatus::Failed)},
                   {"not_run", r.count(JobStatus::NotRun)},
                   {"interrupted", r.count(JobStatus::Interrupted)}};
    j["cache"] = {{"mesh_loads", r.cache.mesh_loads},
                  {"mesh_hits", r.cache.mesh_hits},
                  {"scene_builds", r.cache.scene_builds},
                  {"scene_hits", r.cache.scene_hits},
                  {"colour_loads", r.cache.colour_loads},
                  {"colour_hits", r.cache.colour_hits},
                  {"evictions", r.cache.evictions}};
    j["notes"] = r.notes;
    json jobs = json::array();
    for (const JobOutcome& o : r.jobs) {
        json e;
        e["id"] = o.id;
        e["entry"] = o.entry;
        e["kind"] = o.kind;
        e["status"] = std::string(to_string(o.status));
        e["reason"] = o.reason;
        if (o.status == JobStatus::Failed) e["error"] = std::string(kind_text(o.error_kind));
        e["key"] = o.key;
        e["outputs"] = o.outputs;
        e["seconds"] = number(o.seconds);
        e["summary"] = o.result.summary;
        e["warnings"] = o.result.warnings;
        json stats = json::object(), times = json::object();
        for (const auto& [k, v] : o.result.statistics) stats[k] = number(v);
        for (const auto& [k, v] : o.result.timings) times[k] = number(v);
        e["statistics"] = stats;
        e["timings"] = times;
        jobs.push_back(std::move(e));
    }
    j["jobs"] = std::move(jobs);
    return j.dump(2) + "\n";
}

BatchReport merge_reports(const std::vector<std::string>& paths) {
    if (paths.empty()) throw Error("--merge-reports: no report given", ErrorKind::Usage);
    BatchReport merged;
    std::set<int> shards_seen;
    std::set<std::string> ids;
    for (const std::string& path : paths) {
        std::ifstream in(path);
        if (!in) throw Error(path + ": cannot open report");
        std::ostringstream text;
        text << in.rdbuf();
        json j;
        try {
            j = json::parse(text.str());
        } catch (const json::parse_error& e) {
            throw Error(fmt::format("{}: malformed JSON: {}", path, e.what()));
        }
        try {
            if (!j.is_object() || j.value("relief-batch-report", 0) != kReportVersion)
                throw Error(path + ": not a relief batch report (version " + std::to_string(kReportVersion) + ")");
            const int index = j.at("shard").at("index").get<int>(), count = j.at("shard").at("count").get<int>();
            const std::string manifest = j.at("manifest").get<std::string>();
            if (shards_seen.empty()) {
                merged.manifest = manifest;
                merged.shard_count = count;
                merged.jobs_in_manifest = j.at("jobs_in_manifest").get<int>();
                merged.dry_run = j.at("dry_run").get<bool>();
            } else if (count != merged.shard_count) {
                throw Error(fmt::format("{}: shard {}/{} does not fit shards of {}", path, index, count,
                                        merged.shard_count));
            } else if (j.at("jobs_in_manifest").get<int>() != merged.jobs_in_manifest) {
                throw Error(fmt::format("{}: comes from a manifest of {} jobs, the others from one of {}", path,
                                        j.at("jobs_in_manifest").get<int>(), merged.jobs_in_manifest));
            }
            if (!shards_seen.insert(index).second) throw Error(fmt::format("{}: shard {} given twice", path, index));
            merged.seconds = std::max(merged.seconds, j.value("seconds", 0.0));
            for (const auto& note : j.at("notes"))
                if (std::find(merged.notes.begin(), merged.notes.end(), note.get<std::string>()) == merged.notes.end())
                    merged.notes.push_back(note.get<std::string>());
            const json& c = j.at("cache");
            merged.cache.mesh_loads += c.at("mesh_loads").get<int64_t>();
            merged.cache.mesh_hits += c.at("mesh_hits").get<int64_t>();
            merged.cache.scene_builds += c.at("scene_builds").get<int64_t>();
            merged.cache.scene_hits += c.at("scene_hits").get<int64_t>();
            merged.cache.evictions += c.at("evictions").get<int64_t>();
            merged.cache.colour_loads += c.value("colour_loads", int64_t(0));
            merged.cache.colour_hits += c.value("colour_hits", int64_t(0));
            for (const json& e : j.at("jobs")) {
                JobOutcome o;
                o.id = e.at("id").get<std::string>();
                o.entry = e.at("entry").get<std::string>();
                o.kind = e.at("kind").get<std::string>();
                o.status = status_from(e.at("status").get<std::string>(), path);
                o.reason = e.at("reason").get<std::string>();
                if (e.contains("error")) o.error_kind = kind_from(e["error"].get<std::string>());
                o.key = e.at("key").get<std::string>();
                o.outputs = e.at("outputs").get<std::vector<std::string>>();
                o.seconds = e.at("seconds").is_number() ? e["seconds"].get<double>() : 0.0;
                o.result.summary = e.at("summary").get<std::string>();
                o.result.warnings = e.at("warnings").get<std::vector<std::string>>();
                for (const auto& [k, v] : e.at("statistics").items())
                    o.result.statistics.emplace_back(k, v.is_number() ? v.get<double>() : std::nan(""));
                for (const auto& [k, v] : e.at("timings").items())
                    o.result.timings.emplace_back(k, v.is_number() ? v.get<double>() : std::nan(""));
                if (!ids.insert(o.id).second)
                    throw Error(fmt::format("{}: job {} is in another report too", path, o.id));
                merged.jobs.push_back(std::move(o));
            }
        } catch (const json::exception& e) {
            throw Error(fmt::format("{}: not a relief batch report: {}", path, e.what()));
        }
    }
    if (int(shards_seen.size()) != merged.shard_count) {
        std::vector<std::string> list;
        for (int i = 0; i < merged.shard_count; ++i)
            if (!shards_seen.count(i)) list.push_back(std::to_string(i));
        const std::string missing = join_words(list);
        throw Error(fmt::format("--merge-reports: shards {} of {} are missing", missing, merged.shard_count),
                    ErrorKind::Usage);
    }
    merged.shard_index = 0;
    merged.shard_count = 1;  // the union is the whole manifest's run
    // Manifest order is lost across shards; order by id for a stable merged report.
    std::sort(merged.jobs.begin(), merged.jobs.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
    return merged;
}

}  // namespace relief::jobs
