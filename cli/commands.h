#pragma once
// The subcommands of `relief`. Each lives in its own cmd_*.cpp and registers itself with
// RELIEF_REGISTER_COMMAND: a setup function adds the CLI11 subcommand and its options and
// returns the action to run when it was chosen. The action is parse -> library calls ->
// report, and returns an exit code; library errors (relief::Error) propagate to main.
#include <CLI/CLI.hpp>

#include <atomic>
#include <functional>
#include <string>
#include <vector>

namespace relief::cli {

/// Process exit codes shared by all subcommands except `compare`, which uses idiff's.
enum ExitCode : int {
    kExitOk = 0,
    kExitUsage = 2,     ///< bad option value or combination
    kExitInput = 3,     ///< unreadable or malformed input file
    kExitOutput = 4,    ///< output could not be written
    kExitInternal = 5,  ///< unexpected failure of a library
    kExitInterrupted = 130,  ///< stopped by SIGINT (128 + 2; SIGTERM gives 143)
};

struct GlobalOptions {
    bool quiet = false;
    int threads = 0;  ///< 0 = all cores
    /// Set by main's signal handling when the process is asked to stop (jobs poll it).
    const std::atomic<bool>* stop = nullptr;
};

using Action = std::function<int()>;
/// Adds one subcommand to `app`; returns its action. `g` outlives the action.
using CommandSetup = std::function<Action(CLI::App& app, const GlobalOptions& g)>;

struct CommandSpec {
    int order;  ///< position in --help
    CommandSetup setup;
};
/// Used by RELIEF_REGISTER_COMMAND; returns true.
bool register_command(CommandSpec spec);
const std::vector<CommandSpec>& registered_commands();

#define RELIEF_REGISTER_COMMAND(ident, order, setup_fn) \
    static const bool relief_command_registered_##ident = ::relief::cli::register_command({order, setup_fn})

/// Messages go to stderr, results to stdout; `quiet` silences all but warnings and errors.
void log_info(const GlobalOptions& g, const std::string& message);
void log_warning(const std::string& message);
void log_error(const std::string& message);

// Shared by commands that call each other (demo prints info of what it wrote).
struct InfoOptions {
    std::vector<std::string> meshes;
    bool json = false;
    int uv_resolution = 512;
};
int run_info(const GlobalOptions& g, const InfoOptions& o);

}  // namespace relief::cli
