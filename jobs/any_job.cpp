#include "jobs/any_job.h"

#include "core/error.h"
#include "jobs/job_key.h"

namespace relief::jobs {

namespace {

template <class Job>
const OptionTable<Job>& table_of();
template <>
const OptionTable<BakeJob>& table_of<BakeJob>() {
    return bake_job_options();
}
template <>
const OptionTable<ShadeJob>& table_of<ShadeJob>() {
    return shade_job_options();
}

template <class Job>
const Option<Job>& option_or_throw(const std::string& kind, const std::string& name) {
    const auto& table = table_of<Job>();
    if (const Option<Job>* o = find_option(table, name)) return *o;
    std::vector<std::string> names;
    for (const auto& o : table) names.push_back(o.name);
    throw Error(fmt::format("unknown {} option '{}' (valid: {})", kind, name, join_words(names)), ErrorKind::Usage);
}

}  // namespace

std::string_view kind_name(const AnyJob& job) {
    return std::visit(
        [](const auto& j) -> std::string_view {
            using T = std::decay_t<decltype(j)>;
            if constexpr (std::is_same_v<T, BakeJob>) return "bake";
            else return "shade";
        },
        job);
}

std::vector<std::string> kind_names() { return {"bake", "shade"}; }

AnyJob make_job(std::string_view kind) {
    if (kind == "bake") return BakeJob{};
    if (kind == "shade") return ShadeJob{};
    throw Error(fmt::format("unknown job kind '{}' (valid: bake, shade)", kind), ErrorKind::Usage);
}

void set_option(AnyJob& job, const std::string& name, const std::string& value) {
    const std::string kind(kind_name(job));
    std::visit(
        [&](auto& j) {
            using T = std::decay_t<decltype(j)>;
            option_or_throw<T>(kind, name).set(j, value);
        },
        job);
}

void clear_option(AnyJob& job, const std::string& name) {
    const std::string kind(kind_name(job));
    std::visit(
        [&](auto& j) {
            using T = std::decay_t<decltype(j)>;
            const auto& o = option_or_throw<T>(kind, name);
            if (o.clear) o.clear(j);
        },
        job);
}

std::optional<OptionType> option_type(const AnyJob& job, const std::string& name) {
    return std::visit(
        [&](const auto& j) -> std::optional<OptionType> {
            using T = std::decay_t<decltype(j)>;
            if (const auto* o = find_option(table_of<T>(), name)) return o->type;
            return std::nullopt;
        },
        job);
}

bool option_repeatable(const AnyJob& job, const std::string& name) {
    return std::visit(
        [&](const auto& j) {
            using T = std::decay_t<decltype(j)>;
            const auto* o = find_option(table_of<T>(), name);
            return o && o->repeatable;
        },
        job);
}

bool option_is_path(const AnyJob& job, const std::string& name) {
    return std::visit(
        [&](const auto& j) {
            using T = std::decay_t<decltype(j)>;
            const auto* o = find_option(table_of<T>(), name);
            return o && o->role != PathRole::None;
        },
        job);
}

void validate(const AnyJob& job) {
    std::visit([](const auto& j) { validate(j); }, job);
}
std::vector<std::string> output_paths(const AnyJob& job) {
    return std::visit([](const auto& j) { return output_paths(j); }, job);
}
std::vector<std::string> input_paths(const AnyJob& job) {
    return std::visit([](const auto& j) { return input_paths(j); }, job);
}
std::string canonical_options(const AnyJob& job) {
    return std::visit(
        [](const auto& j) {
            using T = std::decay_t<decltype(j)>;
            return canonical_options(table_of<T>(), j);
        },
        job);
}
std::string job_key(const AnyJob& job) {
    return std::visit([](const auto& j) { return job_key(j); }, job);
}
JobResult run(const AnyJob& job, const JobContext& ctx) {
    return std::visit(
        [&](const auto& j) {
            using T = std::decay_t<decltype(j)>;
            if constexpr (std::is_same_v<T, ShadeJob>) return run(j, ctx, nullptr);
            else return run(j, ctx);
        },
        job);
}

}  // namespace relief::jobs
