#pragma once
// The one parser of option values (CLI options, the batch manifest's job options through
// jobs/options.h). Every function takes the whole text (no leading or trailing spaces; numbers
// may have one leading '+', sizes not), rejects
// what it cannot represent exactly, and throws relief::Error (kind Usage) whose message names
// the option and the value: "--size '64.7': expected W or WxH, whole numbers with 1 <= W, H <= 16384".
// An empty text is an error, never "not given": callers that have a default simply do not
// parse when the option is absent.
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

namespace relief {

struct Size2 {
    int width = 0;
    int height = 0;
};

/// "N" (a square) or "WxH" (also "WXH"): whole decimal numbers, each in [lo, hi].
Size2 parse_size(std::string_view text, std::string_view option, int lo, int hi);

/// A whole decimal number in [lo, hi] ("1e3", "64.7", "0x10" are errors).
int64_t parse_count(std::string_view text, std::string_view option, int64_t lo, int64_t hi);

enum class Infinity { Reject, Allow };
enum class LowerBound { Closed, Open };

/// A decimal floating-point number ("0.5", "1e-4", "-3") in [lo, hi] (or (lo, hi] with
/// LowerBound::Open). NaN is always an error; "inf"/"infinity" only with Infinity::Allow
/// (and only if the bounds contain it).
double parse_real(std::string_view text, std::string_view option, double lo, double hi,
                  LowerBound lower = LowerBound::Closed, Infinity inf = Infinity::Reject);

/// A memory size: a positive number with an optional binary suffix K, M, G or T (KiB...TiB;
/// either case, optionally followed by "B" or "iB"): "512M", "2G", "1.5g", "1048576".
/// Returns bytes; at least 1 MiB, at most 2^60.
uint64_t parse_memory_size(std::string_view text, std::string_view option);

/// "1.50 GiB", "512 MiB", "900 KiB", "12 bytes": for messages.
std::string format_bytes(uint64_t bytes);

}  // namespace relief
