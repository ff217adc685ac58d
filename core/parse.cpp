#include <fmt/format.h>

#include "core/parse.h"

#include "core/error.h"

#include <charconv>
#include <cmath>

namespace relief {
namespace {

[[noreturn]] void bad(std::string_view option, std::string_view text, const std::string& expected) {
    throw Error(fmt::format("{} '{}': {}", option, text, expected), ErrorKind::Usage);
}

bool whole_number(std::string_view s, int64_t& out) {
    if (s.empty() || (s.front() == '-' && s.size() == 1)) return false;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
    return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool real_number(std::string_view s, double& out) {
    if (s.empty()) return false;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), out, std::chars_format::general);
    return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

}  // namespace

Size2 parse_size(std::string_view text, std::string_view option, int lo, int hi) {
    const std::string expected = fmt::format("expected W or WxH, whole numbers with {} <= W, H <= {}", lo, hi);
    if (text.empty()) bad(option, text, "empty; " + expected);
    const std::size_t x = text.find_first_of("xX");
    int64_t w = 0, h = 0;
    const bool ok = x == std::string_view::npos
                        ? whole_number(text, w) && (h = w, true)
                        : whole_number(text.substr(0, x), w) && whole_number(text.substr(x + 1), h);
    if (!ok || w < lo || h < lo || w > hi || h > hi) bad(option, text, expected);
    return {static_cast<int>(w), static_cast<int>(h)};
}

int64_t parse_count(std::string_view text, std::string_view option, int64_t lo, int64_t hi) {
    const std::string expected = fmt::format("expected a whole number in [{}, {}]", lo, hi);
    if (text.empty()) bad(option, text, "empty; " + expected);
    int64_t v = 0;
    const std::string_view digits = text.front() == '+' ? text.substr(1) : text;  // from_chars takes no '+'
    if ((text.front() == '+' && (digits.empty() || digits.front() == '-')) || !whole_number(digits, v) || v < lo ||
        v > hi)
        bad(option, text, expected);
    return v;
}

double parse_real(std::string_view text, std::string_view option, double lo, double hi, LowerBound lower,
                  Infinity inf) {
    const std::string range =
        fmt::format("{}{:g}, {:g}]", lower == LowerBound::Open ? "(" : "[", lo, hi);
    const std::string expected = (inf == Infinity::Reject ? "expected a finite number in " : "expected a number in ") + range;
    if (text.empty()) bad(option, text, "empty; " + expected);
    double v = 0;
    const std::string_view digits = text.front() == '+' ? text.substr(1) : text;  // from_chars takes no '+'
    if (digits.empty() || (digits.front() == '-' && text.front() == '+') || !real_number(digits, v))
        bad(option, text, "not a number; " + expected);
    if (std::isnan(v)) bad(option, text, expected + " (NaN is never a value)");
    if (std::isinf(v) && inf == Infinity::Reject) bad(option, text, expected);
    const bool below = lower == LowerBound::Open ? !(v > lo) : !(v >= lo);
    if (below || !(v <= hi)) bad(option, text, "outside " + range);
    return v;
}

uint64_t parse_memory_size(std::string_view text, std::string_view option) {
    const std::string expected = "expected a memory size such as 512M, 2G or 1.5G (K, M, G, T: binary units), from 1M";
    if (text.empty()) bad(option, text, "empty; " + expected);
    std::string_view num = text, unit;
    const std::size_t u = text.find_first_not_of("0123456789.eE-");
    if (u != std::string_view::npos) {
        num = text.substr(0, u);
        unit = text.substr(u);
    }
    double v = 0;
    if (!real_number(num, v) || !std::isfinite(v) || !(v > 0)) bad(option, text, expected);
    double mult = 1;
    if (!unit.empty()) {
        const char c = static_cast<char>(unit.front() | 0x20);  // lower case
        if (c == 'k') mult = 0x1p10;
        else if (c == 'm') mult = 0x1p20;
        else if (c == 'g') mult = 0x1p30;
        else if (c == 't') mult = 0x1p40;
        else bad(option, text, expected);
        const std::string_view rest = unit.substr(1);
        if (!(rest.empty() || rest == "B" || rest == "b" || rest == "iB" || rest == "ib")) bad(option, text, expected);
    }
    const double bytes = std::floor(v * mult);
    if (!(bytes >= 0x1p20) || !(bytes <= 0x1p60)) bad(option, text, expected + " to 1024T");
    return static_cast<uint64_t>(bytes);
}

std::string format_bytes(uint64_t b) {
    const double d = static_cast<double>(b);
    if (b >= (1ull << 40)) return fmt::format("{:.2f} TiB", d / 0x1p40);
    if (b >= (1ull << 30)) return fmt::format("{:.2f} GiB", d / 0x1p30);
    if (b >= (1ull << 20)) return fmt::format("{:.0f} MiB", d / 0x1p20);
    if (b >= (1ull << 10)) return fmt::format("{:.0f} KiB", d / 0x1p10);
    return fmt::format("{} bytes", b);
}

}  // namespace relief
