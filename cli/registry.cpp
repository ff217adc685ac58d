#include "cli/commands.h"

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

int exit_code_of(ErrorKind kind) {
    switch (kind) {
        case ErrorKind::Input: return kExitInput;
        case ErrorKind::Usage: return kExitUsage;
        case ErrorKind::Output: return kExitOutput;
        case ErrorKind::Internal: return kExitInternal;
    }
    return kExitInternal;
}

void log_info(const GlobalOptions& g, const std::string& message) {
    if (!g.quiet) std::fprintf(stderr, "%s\n", message.c_str());
}
void log_warning(const std::string& message) { std::fprintf(stderr, "relief: warning: %s\n", message.c_str()); }
void log_error(const std::string& message) { std::fprintf(stderr, "relief: error: %s\n", message.c_str()); }

}  // namespace relief::cli
