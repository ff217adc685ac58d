#pragma once
// Enumerations spelled by a fixed table of (value, name) pairs: one lookup each way, shared by
// the metadata readers and the option tables so a spelling exists in one place.
#include <array>
#include <cstddef>
#include <optional>
#include <string_view>
#include <utility>

namespace relief {

/// The value `s` names in `table`, or nullopt.
template <class E, std::size_t N>
std::optional<E> parse_in(const std::array<std::pair<E, std::string_view>, N>& table, std::string_view s) {
    for (const auto& [v, name] : table)
        if (name == s) return v;
    return std::nullopt;
}

/// The name of `v` in `table`, or "?".
template <class E, std::size_t N>
std::string_view name_in(const std::array<std::pair<E, std::string_view>, N>& table, E v) {
    for (const auto& [e, name] : table)
        if (e == v) return name;
    return "?";
}

}  // namespace relief
