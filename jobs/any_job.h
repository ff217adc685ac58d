#pragma once
// Every job kind behind one type, for the batch runner and `relief describe`: the kinds'
// names and option tables, and the calls the runner makes on any job.
#include "jobs/bake_job.h"
#include "jobs/shade_job.h"

#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace relief::jobs {

using AnyJob = std::variant<BakeJob, ShadeJob>;

/// "bake", "shade".
std::string_view kind_name(const AnyJob& job);
/// The kind names a manifest may use, in a stable order.
std::vector<std::string> kind_names();
/// A job of that kind with every option at its default; throws relief::Error (Usage)
/// listing the kinds when the name is unknown.
AnyJob make_job(std::string_view kind);

/// Sets option `name` from text through the kind's table; throws relief::Error (Usage)
/// naming the option (and listing the kind's options when the name is unknown).
void set_option(AnyJob& job, const std::string& name, const std::string& value);
/// Clears a repeatable option (a manifest list replaces the defaults).
void clear_option(AnyJob& job, const std::string& name);
/// The type of option `name` of the job's kind, or nullopt when it has none of that name.
std::optional<OptionType> option_type(const AnyJob& job, const std::string& name);
bool option_repeatable(const AnyJob& job, const std::string& name);
/// Whether option `name` names a file (resolved against the manifest's folder).
bool option_is_path(const AnyJob& job, const std::string& name);

void validate(const AnyJob& job);
std::vector<std::string> output_paths(const AnyJob& job);
std::vector<std::string> input_paths(const AnyJob& job);
std::string canonical_options(const AnyJob& job);
std::string job_key(const AnyJob& job);
JobResult run(const AnyJob& job, const JobContext& ctx);

}  // namespace relief::jobs
