#pragma once
// The subcommands of `relief`. Each lives in its own cmd_*.cpp and registers itself with
// RELIEF_REGISTER_COMMAND: a setup function adds the CLI11 subcommand and its options and
// returns the action to run when it was chosen. The action is parse -> library calls ->
// report, and returns an exit code; library errors (relief::Error) propagate to main.
#include <CLI/CLI.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace relief::cli {

/// Process exit codes shared by all subcommands except `compare`, which uses idiff's for its
/// verdicts. Interrupted runs exit 128 + the signal (130 SIGINT, 143 SIGTERM).
enum ExitCode : int {
    kExitOk = 0,
    kExitUsage = 2,     ///< bad option value or combination, or a job over --max-memory
    kExitInput = 3,     ///< unreadable or malformed input file
    kExitOutput = 4,    ///< output could not be written
    kExitInternal = 5,  ///< unexpected failure of a library
    /// `compare`'s usage errors: its verdicts use 0-4, so a usage error gets a code none of
    /// them uses (EX_USAGE of sysexits.h).
    kExitCompareUsage = 64,
    kExitInterrupted = 130,  ///< stopped by SIGINT (128 + 2; SIGTERM gives 143)
};

struct GlobalOptions {
    bool quiet = false;
    int threads = 0;          ///< 0 = all cores
    uint64_t max_memory = 0;  ///< --max-memory in bytes; 0 = the default budget (core/memory_budget.h)
    /// Set by main's signal handler when a cooperative command (enable_cooperative_cancel) is
    /// asked to stop; jobs poll it (as relief::cancel_requested(), core/cancel.h).
    const std::atomic<bool>* stop = nullptr;
};

/// The whole command line: parses argv, runs the command, prints errors, returns the exit
/// code. main() (cli/entry.cpp) is only this; the tests call it in forked children.
int relief_main(int argc, char** argv);

/// Makes the first SIGINT/SIGTERM only set relief::cancel_requested() (core/cancel.h), for a
/// command that stops cleanly between units of work and reports (the batch runner); a second
/// signal still exits at once. Without it a signal removes the live temporaries and exits at
/// once with 128 + the signal. Defined in main.cpp, which owns process-wide state.
void enable_cooperative_cancel();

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

/// Options whose values go through core/parse.h (never CLI11's own number conversion, which
/// takes "nan", truncates "64.7" and reads "" as absent). `name` is CLI11's ("-j,--threads");
/// messages use its last spelling. The target keeps its default unless the option is given.
CLI::Option* add_real_option(CLI::App* cmd, const std::string& name, double& target, const std::string& description,
                             double lo, double hi, bool lower_open = false, bool allow_infinite = false);
CLI::Option* add_count_option(CLI::App* cmd, const std::string& name, int& target, const std::string& description,
                              int lo, int hi);
CLI::Option* add_count_option(CLI::App* cmd, const std::string& name, std::size_t& target,
                              const std::string& description, int64_t lo, int64_t hi);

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
