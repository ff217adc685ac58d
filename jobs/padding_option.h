#pragma once
// `--padding N|inf`, the texels filled around UV islands: one spelling for every job kind that
// rasterizes a UV layout (bake, convert with --mesh).
#include "bake/padding.h"
#include "jobs/options.h"

#include <string>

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

}  // namespace relief::jobs
