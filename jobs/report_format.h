#pragma once
// Small text helpers for the lines jobs report.
#include <cstdint>
#include <string>

namespace relief::jobs {

/// 4194304 -> "4,194,304".
std::string group_digits(int64_t v);

}  // namespace relief::jobs
