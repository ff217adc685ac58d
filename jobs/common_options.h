#pragma once
// Options several job kinds share, spelled once: `--padding N|inf` (texels filled around UV
// islands: bake, convert with --mesh) and `--depth 8|16|half|float` (the sample type: bake,
// convert; each kind says what its default is).
#include "bake/padding.h"
#include "core/error.h"
#include "core/image.h"
#include "jobs/options.h"

#include <optional>
#include <string>
#include <string_view>

namespace relief::jobs {

template <class Job>
Option<Job> padding_option(int Job::*field, std::string help) {
    Option<Job> o;
    o.name = "padding";
    o.type = OptionType::String;
    o.help = std::move(help);
    o.set = [field](Job& j, const std::string& v) {
        j.*field = (v == "inf" || v == "infinite") ? kInfinitePadding
                                                   : static_cast<int>(parse_integer_value("padding", v, 0, 1 << 20));
    };
    o.get = [field](const Job& j) {
        return j.*field == kInfinitePadding ? std::string("inf") : std::to_string(j.*field);
    };
    return o;
}

/// `--depth`'s spelling of a sample type.
inline std::string_view depth_name(PixelType t) {
    switch (t) {
        case PixelType::UInt8: return "8";
        case PixelType::UInt16: return "16";
        case PixelType::Half: return "half";
        case PixelType::Float: return "float";
    }
    return "?";
}

template <class Job>
Option<Job> depth_option(std::optional<PixelType> Job::*field, std::string help) {
    Option<Job> o;
    o.name = "depth";
    o.type = OptionType::Choice;
    o.allowed = {"8", "16", "half", "float"};
    o.help = std::move(help);
    o.set = [field](Job& j, const std::string& v) {
        if (v == "8") j.*field = PixelType::UInt8;
        else if (v == "16") j.*field = PixelType::UInt16;
        else if (v == "half") j.*field = PixelType::Half;
        else if (v == "float") j.*field = PixelType::Float;
        else throw Error(option_error_prefix("depth", v) + "expected 8, 16, half or float", ErrorKind::Usage);
    };
    o.get = [field](const Job& j) { return j.*field ? std::string(depth_name(*(j.*field))) : std::string(); };
    return o;
}

}  // namespace relief::jobs
