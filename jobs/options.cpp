#include "jobs/options.h"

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

long long parse_integer_value(const std::string& option, const std::string& text, long long lo, long long hi) {
    long long v = 0;
    const char* b = text.data();
    const char* e = b + text.size();
    if (b != e && *b == '+') ++b;  // from_chars takes '-' but not '+'
    const auto [end, ec] = std::from_chars(b, e, v);
    if (text.empty() || ec != std::errc() || end != e)
        throw Error(option_error_prefix(option, text) + fmt::format("expected a whole number in [{}, {}]", lo, hi),
                    ErrorKind::Usage);
    if (v < lo || v > hi)
        throw Error(option_error_prefix(option, text) + fmt::format("out of range [{}, {}]", lo, hi), ErrorKind::Usage);
    return v;
}

double parse_number_value(const std::string& option, const std::string& text, double lo, double hi) {
    double v = 0;
    const char* b = text.data();
    const char* e = b + text.size();
    if (b != e && *b == '+') ++b;
    const auto [end, ec] = std::from_chars(b, e, v);
    if (text.empty() || ec != std::errc() || end != e || !std::isfinite(v))
        throw Error(option_error_prefix(option, text) + "expected a finite number", ErrorKind::Usage);
    if (v < lo || v > hi)
        throw Error(option_error_prefix(option, text) + fmt::format("out of range [{}, {}]", lo, hi), ErrorKind::Usage);
    return v;
}

bool parse_flag_value(const std::string& option, const std::string& text) {
    if (text == "true" || text == "1" || text == "on" || text == "yes") return true;
    if (text == "false" || text == "0" || text == "off" || text == "no") return false;
    throw Error(option_error_prefix(option, text) + "expected true or false", ErrorKind::Usage);
}

std::pair<int, int> parse_size_value(const std::string& option, const std::string& text, int max_side) {
    const std::size_t x = text.find_first_of("xX");
    auto side = [&](const std::string& part) {
        long long v = 0;
        const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), v);
        if (part.empty() || ec != std::errc() || end != part.data() + part.size() || v < 1 || v > max_side)
            throw Error(option_error_prefix(option, text) +
                            fmt::format("expected W or WxH, whole numbers with 1 <= W, H <= {}", max_side),
                        ErrorKind::Usage);
        return static_cast<int>(v);
    };
    if (x == std::string::npos) {
        const int n = side(text);
        return {n, n};
    }
    return {side(text.substr(0, x)), side(text.substr(x + 1))};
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
