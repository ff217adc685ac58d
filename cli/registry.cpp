#include "cli/commands.h"

#include "core/parse.h"

#include <cstdio>

namespace relief::cli {

std::vector<CommandSpec>& command_table() {
    static std::vector<CommandSpec> table;
    return table;
}

bool register_command(CommandSpec spec) {
    command_table().push_back(std::move(spec));
    return true;
}

const std::vector<CommandSpec>& registered_commands() { return command_table(); }

namespace {
std::string display_name(const std::string& name) {
    const std::size_t comma = name.rfind(',');
    return comma == std::string::npos ? name : name.substr(comma + 1);
}
}  // namespace

CLI::Option* add_real_option(CLI::App* cmd, const std::string& name, double& target, const std::string& description,
                             double lo, double hi, bool lower_open, bool allow_infinite) {
    const std::string shown = display_name(name);
    return cmd->add_option_function<std::string>(
        name,
        [&target, shown, lo, hi, lower_open, allow_infinite](const std::string& text) {
            target = parse_real(text, shown, lo, hi, lower_open ? LowerBound::Open : LowerBound::Closed,
                                allow_infinite ? Infinity::Allow : Infinity::Reject);
        },
        description);
}

CLI::Option* add_count_option(CLI::App* cmd, const std::string& name, int& target, const std::string& description,
                              int lo, int hi) {
    const std::string shown = display_name(name);
    return cmd->add_option_function<std::string>(
        name, [&target, shown, lo, hi](const std::string& text) { target = int(parse_count(text, shown, lo, hi)); },
        description);
}

CLI::Option* add_count_option(CLI::App* cmd, const std::string& name, std::size_t& target,
                              const std::string& description, int64_t lo, int64_t hi) {
    const std::string shown = display_name(name);
    return cmd->add_option_function<std::string>(
        name,
        [&target, shown, lo, hi](const std::string& text) { target = std::size_t(parse_count(text, shown, lo, hi)); },
        description);
}

void log_info(const GlobalOptions& g, const std::string& message) {
    if (!g.quiet) std::fprintf(stderr, "%s\n", message.c_str());
}
void log_warning(const std::string& message) { std::fprintf(stderr, "relief: warning: %s\n", message.c_str()); }
void log_error(const std::string& message) { std::fprintf(stderr, "relief: error: %s\n", message.c_str()); }

}  // namespace relief::cli
