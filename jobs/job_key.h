#pragma once
// The up-to-date key of a job: a hash of relief's version, the job's kind, every option as
// canonical text (jobs/options.h) and the bytes of every input file. Outputs record it in
// their metadata (relief:job-key), so a batch skips a job whose outputs all carry the key it
// would write: the same inputs (by content, not by date) and the same options.
#include "jobs/bake_job.h"
#include "jobs/shade_job.h"

#include <string>
#include <vector>

namespace relief::jobs {

/// 32 hex digits. Throws nothing: an input that cannot be read hashes as "unreadable" (the
/// job itself then reports why).
std::string job_key(const BakeJob& job);
std::string job_key(const ShadeJob& job);

/// The 128-bit hash of a file's bytes as 32 hex digits, or "" if it cannot be read.
std::string file_content_hash(const std::string& path);

/// The key an existing output records (relief:job-key in its metadata, else in the sidecar
/// `<output>.relief-key`), or "" when it has none or cannot be read.
std::string recorded_job_key(const std::string& output);

/// The key from the kind, canonical options and input paths (hashed by content).
std::string job_key_of(const std::string& kind, const std::string& canonical_options,
                       const std::vector<std::string>& inputs);

}  // namespace relief::jobs
