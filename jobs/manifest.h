#pragma once
// A batch manifest (docs/batch.md): defaults per job kind, and a list of job entries, each
// one job or, with "foreach", one job per file a glob pattern matches. Parsing expands the
// entries into jobs with every option set and every path resolved against the manifest's
// folder.
#include "jobs/any_job.h"

#include <string>
#include <vector>

namespace relief::jobs {

/// One job of a batch.
struct BatchJob {
    std::string id;     ///< "<kind>:<first output as written in the manifest>": stable across runs
    std::string entry;  ///< where it came from, for messages: "jobs[3]" or "jobs[3] (heights/a.png)"
    AnyJob job;
};

struct Manifest {
    std::string path;               ///< the manifest file ("" when parsed from text)
    std::vector<BatchJob> jobs;     ///< in manifest order
    std::vector<std::string> notes; ///< e.g. a foreach pattern that matched nothing
};

/// Reads and expands a manifest file. Throws relief::Error naming the file and the entry:
/// Input for unreadable or malformed JSON, Usage for unknown kinds or options, bad values,
/// or two jobs writing the same file.
Manifest load_manifest(const std::string& path);
/// The same from JSON text; relative paths resolve against `base_dir` ("" = as written).
Manifest parse_manifest(const std::string& text, const std::string& name, const std::string& base_dir);

/// A complete manifest that runs on the files `relief demo` writes (to `demo_dir`), for
/// `relief batch --example`.
std::string example_manifest(const std::string& demo_dir = "relief-demo");

}  // namespace relief::jobs
