#pragma once
// One table of options per job kind. Each entry knows its name, type, default, allowed
// values and help line, and how to set it on a job from text (validating it) and read it
// back as canonical text. The same table drives the command line (cli/job_options.cpp), the
// batch manifest (jobs/manifest.cpp), `relief describe` and the job's up-to-date key, so an
// option exists in one place.
#include "core/error.h"

#include <fmt/format.h>

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace relief::jobs {

enum class OptionType {
    String,   ///< free text
    Path,     ///< a file path
    Integer,  ///< a whole number
    Number,   ///< a finite real number
    Flag,     ///< on/off ("true"/"false"; on the command line present/absent)
    Choice,   ///< one of `allowed`
    List,     ///< comma-separated subset of `allowed`
};
std::string_view to_string(OptionType t);

/// What a path option names, for up-to-date keys and --dry-run.
enum class PathRole { None, Input, Output };

template <class Job>
struct Option {
    std::string name;   ///< "size": --size on the command line, "size" in a manifest
    OptionType type = OptionType::String;
    std::string help;
    std::vector<std::string> allowed;  ///< Choice and List values
    std::string alias;                 ///< a short command-line name ("-o"), or empty
    bool positional = false;           ///< the command line takes it without a name
    bool repeatable = false;           ///< may be given several times; each set() appends
    PathRole role = PathRole::None;
    /// Parses, validates and stores `value`; throws relief::Error (Usage) naming the option
    /// ("--size '64.7': ...") on a value it cannot represent exactly.
    std::function<void(Job&, const std::string& value)> set;
    /// The value as canonical text (what set() would accept back); "" when unset (an
    /// optional with no default). Repeatable options join their values with '\n'.
    std::function<std::string(const Job&)> get;
    /// Repeatable options: drops every value (a manifest's list replaces the defaults).
    std::function<void(Job&)> clear;
};

template <class Job>
using OptionTable = std::vector<Option<Job>>;

/// The entry named `name` (without dashes), or nullptr.
template <class Job>
const Option<Job>* find_option(const OptionTable<Job>& table, std::string_view name) {
    for (const auto& o : table)
        if (o.name == name) return &o;
    return nullptr;
}

/// Every option as "name=value" lines in table order: the canonical description of a job.
/// Unset options are left out; with `with_outputs` false, so are the output paths (the
/// up-to-date key: where a file is written does not change its bytes).
template <class Job>
std::string canonical_options(const OptionTable<Job>& table, const Job& job, bool with_outputs = true) {
    std::string s;
    for (const auto& o : table) {
        if (!with_outputs && o.role == PathRole::Output) continue;
        const std::string v = o.get(job);
        if (v.empty()) continue;
        s += o.name;
        s += '=';
        s += v;
        s += '\n';
    }
    return s;
}

/// Paths of the job's options with the given role, in table order (repeatable: each).
template <class Job>
std::vector<std::string> option_paths(const OptionTable<Job>& table, const Job& job, PathRole role) {
    std::vector<std::string> out;
    for (const auto& o : table) {
        if (o.role != role) continue;
        const std::string v = o.get(job);
        if (!v.empty()) out.push_back(v);
    }
    return out;
}

// ---- value parsers shared by the tables (throw Error(Usage) naming --option) -------------

/// A whole number in [lo, hi], written as digits with an optional sign: "64.7", "1e3", ""
/// and "nan" are refused.
long long parse_integer_value(const std::string& option, const std::string& text, long long lo, long long hi);
/// A finite number in [lo, hi]: "nan", "inf" and "" are refused.
double parse_number_value(const std::string& option, const std::string& text, double lo, double hi);
/// "true"/"false" (also "1"/"0", "on"/"off", "yes"/"no").
bool parse_flag_value(const std::string& option, const std::string& text);
/// "N" or "WxH", whole numbers in [1, max_side].
std::pair<int, int> parse_size_value(const std::string& option, const std::string& text, int max_side);
/// Shortest text that reads back as the same double ("0.1", "1e-06", "16").
std::string number_text(double v);
/// {"a", "b", "c"} -> "a, b, c".
std::string join_words(const std::vector<std::string>& items, std::string_view separator = ", ");

/// "--name 'value': " — the start of every option error message.
inline std::string option_error_prefix(const std::string& option, const std::string& text) {
    return fmt::format("--{} '{}': ", option, text);
}

// ---- builders for the common shapes of entries ----------------------------------------

/// An option held in an enum field E, with parse(string_view) -> optional<E>,
/// to_string(E) and the list of all values.
template <class Job, class E, class Parse, class Name>
Option<Job> choice_option(std::string name, E Job::*field, std::vector<E> values, Parse parse, Name name_of,
                          std::string help) {
    Option<Job> o;
    o.name = name;
    o.type = OptionType::Choice;
    o.help = std::move(help);
    for (E e : values) o.allowed.emplace_back(name_of(e));
    const std::vector<std::string> allowed = o.allowed;
    o.set = [name, field, parse, allowed](Job& job, const std::string& text) {
        const std::optional<E> v = parse(text);
        if (!v) {
            throw Error(option_error_prefix(name, text) + "unknown value (valid: " + join_words(allowed) + ")",
                        ErrorKind::Usage);
        }
        job.*field = *v;
    };
    o.get = [field, name_of](const Job& job) { return std::string(name_of(job.*field)); };
    return o;
}

/// choice_option for a std::optional<E> field: unset (the job derives it) until given.
template <class Job, class E, class Parse, class Name>
Option<Job> optional_choice_option(std::string name, std::optional<E> Job::*field, std::vector<E> values, Parse parse,
                                   Name name_of, std::string help) {
    auto parse_some = [parse](std::string_view text) -> std::optional<std::optional<E>> {
        if (const std::optional<E> v = parse(text)) return std::optional<E>(*v);
        return std::nullopt;
    };
    auto name_some = [name_of](const std::optional<E>& v) { return v ? std::string(name_of(*v)) : std::string(); };
    std::vector<std::optional<E>> some(values.begin(), values.end());
    return choice_option<Job>(std::move(name), field, std::move(some), parse_some, name_some, std::move(help));
}

template <class Job>
Option<Job> string_option(std::string name, std::string Job::*field, std::string help,
                          PathRole role = PathRole::None) {
    Option<Job> o;
    o.name = name;
    o.type = role == PathRole::None ? OptionType::String : OptionType::Path;
    o.role = role;
    o.help = std::move(help);
    o.set = [name, field, role](Job& job, const std::string& text) {
        if (role != PathRole::None && text.empty())
            throw Error(option_error_prefix(name, text) + "empty path", ErrorKind::Usage);
        job.*field = text;
    };
    o.get = [field](const Job& job) { return job.*field; };
    return o;
}

template <class Job>
Option<Job> flag_option(std::string name, bool Job::*field, std::string help) {
    Option<Job> o;
    o.name = name;
    o.type = OptionType::Flag;
    o.help = std::move(help);
    o.set = [name, field](Job& job, const std::string& text) { job.*field = parse_flag_value(name, text); };
    o.get = [field](const Job& job) { return std::string(job.*field ? "true" : "false"); };
    return o;
}

template <class Job, class Int>
Option<Job> integer_option(std::string name, Int Job::*field, long long lo, long long hi, std::string help) {
    Option<Job> o;
    o.name = name;
    o.type = OptionType::Integer;
    o.help = std::move(help);
    o.set = [name, field, lo, hi](Job& job, const std::string& text) {
        job.*field = static_cast<Int>(parse_integer_value(name, text, lo, hi));
    };
    o.get = [field](const Job& job) { return std::to_string(job.*field); };
    return o;
}

template <class Job, class Real>
Option<Job> number_option(std::string name, Real Job::*field, double lo, double hi, std::string help) {
    Option<Job> o;
    o.name = name;
    o.type = OptionType::Number;
    o.help = std::move(help);
    o.set = [name, field, lo, hi](Job& job, const std::string& text) {
        job.*field = static_cast<Real>(parse_number_value(name, text, lo, hi));
    };
    o.get = [field](const Job& job) { return number_text(static_cast<double>(job.*field)); };
    return o;
}

/// A size "N" or "WxH" that may be absent (std::nullopt: the job derives it).
template <class Job>
Option<Job> size_option(std::string name, std::optional<std::pair<int, int>> Job::*field, int max_side,
                        std::string help) {
    Option<Job> o;
    o.name = name;
    o.type = OptionType::String;
    o.help = std::move(help);
    o.set = [name, field, max_side](Job& job, const std::string& text) {
        job.*field = parse_size_value(name, text, max_side);
    };
    o.get = [field](const Job& job) {
        const auto& s = job.*field;
        return s ? fmt::format("{}x{}", s->first, s->second) : std::string();
    };
    return o;
}

/// An integer that may be absent.
template <class Job>
Option<Job> optional_integer_option(std::string name, std::optional<int> Job::*field, long long lo, long long hi,
                                    std::string help) {
    Option<Job> o;
    o.name = name;
    o.type = OptionType::Integer;
    o.help = std::move(help);
    o.set = [name, field, lo, hi](Job& job, const std::string& text) {
        job.*field = static_cast<int>(parse_integer_value(name, text, lo, hi));
    };
    o.get = [field](const Job& job) { return job.*field ? std::to_string(*(job.*field)) : std::string(); };
    return o;
}

/// A number that may be absent (std::nullopt: the job derives it).
template <class Job>
Option<Job> optional_number_option(std::string name, std::optional<double> Job::*field, double lo, double hi,
                                   std::string help) {
    Option<Job> o;
    o.name = name;
    o.type = OptionType::Number;
    o.help = std::move(help);
    o.set = [name, field, lo, hi](Job& job, const std::string& text) {
        job.*field = parse_number_value(name, text, lo, hi);
    };
    o.get = [field](const Job& job) { return job.*field ? number_text(*(job.*field)) : std::string(); };
    return o;
}

}  // namespace relief::jobs
