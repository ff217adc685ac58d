#include "jobs/options.h"

#include "core/parse.h"

#include <charconv>
#include <cmath>
#include <limits>

namespace relief::jobs {

std::string_view to_string(OptionType t) {
    switch (t) {
        case OptionType::String: return "string";
        case OptionType::Path: return "path";
        case OptionType::Integer: return "integer";
        case OptionType::Number: return "number";
        case OptionType::Flag: return "flag";
        case OptionType::Choice: return "choice";
        case OptionType::List: return "list";
    }
    return "?";
}

// The table's parsers are core/parse.h's (one parser of option values for the command line,
// the manifest and every command outside the job tables).
long long parse_integer_value(const std::string& option, const std::string& text, long long lo, long long hi) {
    return parse_count(text, "--" + option, lo, hi);
}

double parse_number_value(const std::string& option, const std::string& text, double lo, double hi) {
    return parse_real(text, "--" + option, lo, hi);
}

bool parse_flag_value(const std::string& option, const std::string& text) {
    if (text == "true" || text == "1" || text == "on" || text == "yes") return true;
    if (text == "false" || text == "0" || text == "off" || text == "no") return false;
    throw Error(option_error_prefix(option, text) + "expected true or false", ErrorKind::Usage);
}

std::pair<int, int> parse_size_value(const std::string& option, const std::string& text, int max_side) {
    const Size2 s = parse_size(text, "--" + option, 1, max_side);
    return {s.width, s.height};
}

std::string join_words(const std::vector<std::string>& items, std::string_view separator) {
    std::string s;
    for (const auto& item : items) {
        if (!s.empty()) s.append(separator);
        s.append(item);
    }
    return s;
}

std::string number_text(double v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

}  // namespace relief::jobs
