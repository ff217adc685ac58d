#pragma once
// Runs relief's command line (cli::relief_main, linked into the tests) in a forked child:
// the exit code or the signal, the peak memory (wait4's ru_maxrss), what it printed, with a
// timeout. Fast where starting the relief executable is not (~0.4 s of dynamic loading per
// process, debian-deps.md trap G): the bad-input corpus runs hundreds of commands. A child
// only has the forking thread, so thread pools the parent started (oneTBB, OpenEXR) would
// hang it: when the parent has other threads, the child execs the relief executable instead
// (RELIEF_BINARY, the same command line, slower). Each suite is its own ctest process, so a
// suite that only forks stays on the fast path.
#include <functional>
#include <string>
#include <vector>

namespace relief::tests {

struct ChildResult {
    int exit_code = -1;    ///< -1 when killed by a signal
    int signal = 0;        ///< the signal that ended the child, or 0
    bool timed_out = false;
    long maxrss_kb = 0;    ///< peak resident set size of the child
    double seconds = 0;
    std::string err;       ///< stderr
    std::string out;       ///< stdout
};

struct ForkOptions {
    double timeout_s = 60;
    /// RLIMIT_AS for the child, bytes; 0 = none. Ignored under AddressSanitizer (its shadow
    /// memory needs terabytes of address space).
    unsigned long long address_space_limit = 0;
};

/// relief_main({"relief", args...}) in a child process.
ChildResult fork_relief(const std::vector<std::string>& args, const ForkOptions& options = {});

/// Runs `fn` in a forked child (for preparing files with library calls that start thread
/// pools, such as OpenEXR's, which the parent must not own when it forks); returns true if
/// it returned without throwing.
bool in_child(const std::function<void()>& fn);

}  // namespace relief::tests
