// relief describe: every job kind's options (from the jobs' own option tables) and every
// command's options (from the command line as built), as JSON, so front ends and manifest
// editors can be generated from them (docs/batch.md, "relief describe").
#include <fmt/format.h>

#include "cli/commands.h"
#include "jobs/bake_job.h"
#include "jobs/shade_job.h"

#include <nlohmann/json.hpp>

#include <cstdio>

namespace relief::cli {

namespace {

using json = nlohmann::json;

template <class Job>
json describe_table(const jobs::OptionTable<Job>& table) {
    const Job defaults{};
    json opts = json::array();
    for (const auto& o : table) {
        json e;
        e["name"] = o.name;
        e["type"] = std::string(jobs::to_string(o.type));
        const std::string def = o.get(defaults);
        if (o.type == jobs::OptionType::Flag) e["default"] = def == "true";
        else if (o.repeatable) e["default"] = json::array();
        else e["default"] = def.empty() ? json(nullptr) : json(def);
        if (!o.allowed.empty()) e["allowed"] = o.allowed;
        e["help"] = o.help;
        std::string spelling = o.positional ? o.name : "--" + o.name;
        if (!o.alias.empty()) spelling.insert(0, o.alias + ", ");
        e["command_line"] = spelling;
        e["positional"] = o.positional;
        e["repeatable"] = o.repeatable;
        e["path"] = o.role == jobs::PathRole::Input ? "input" : o.role == jobs::PathRole::Output ? "output" : "none";
        opts.push_back(std::move(e));
    }
    return opts;
}

json describe_command(const CLI::App* cmd) {
    json opts = json::array();
    for (const CLI::Option* o : cmd->get_options()) {
        if (o->get_name() == "--help" || o->get_name() == "-h,--help") continue;
        json e;
        e["name"] = o->get_name(false, true);
        e["help"] = o->get_description();
        e["flag"] = o->get_type_size() == 0;
        e["positional"] = o->get_positional();
        e["required"] = o->get_required();
        if (!o->get_default_str().empty()) e["default"] = o->get_default_str();
        opts.push_back(std::move(e));
    }
    json sub = json::object();
    for (const CLI::App* s : cmd->get_subcommands({})) sub[s->get_name()] = describe_command(s);
    json c;
    c["help"] = cmd->get_description();
    c["options"] = std::move(opts);
    if (!sub.empty()) c["subcommands"] = std::move(sub);
    return c;
}

Action setup_describe(CLI::App& app, const GlobalOptions&) {
    auto* cmd = app.add_subcommand("describe", "Print every command's and every job kind's options as JSON "
                                               "(name, type, default, allowed values, help)");
    CLI::App* root = &app;
    return [cmd, root]() -> int {
        if (!*cmd) return -1;
        json j;
        j["relief-describe"] = 1;
        j["job_kinds"] = {{"bake", describe_table(jobs::bake_job_options())},
                          {"shade", describe_table(jobs::shade_job_options())}};
        json commands = json::object();
        for (const CLI::App* s : root->get_subcommands({})) commands[s->get_name()] = describe_command(s);
        j["commands"] = std::move(commands);
        j["global_options"] = describe_command(root)["options"];
        std::fputs((j.dump(2) + "\n").c_str(), stdout);
        return kExitOk;
    };
}

}  // namespace

RELIEF_REGISTER_COMMAND(describe, 95, setup_describe);

}  // namespace relief::cli
