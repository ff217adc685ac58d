#pragma once
// Running commands from the tests: the relief executable under test (RELIEF_BINARY) or any
// shell command, with its exit status and what it printed.
#include <string>
#include <utility>

namespace relief::tests {

/// Which of a command's streams are captured.
enum class Capture {
    Stderr,  ///< stderr only; stdout goes to /dev/null
    Both,    ///< stdout and stderr, interleaved
};

/// Runs `command` through /bin/sh (popen); returns {exit status, or -1 if the command did
/// not exit normally; the captured output}.
std::pair<int, std::string> run_command(const std::string& command, Capture capture = Capture::Stderr);

/// The relief executable under test, single-quoted for the shell.
std::string relief_exe();

/// run_command(relief_exe() + " " + args, capture).
std::pair<int, std::string> run_relief(const std::string& args, Capture capture = Capture::Stderr);

/// What a command printed, stream by stream.
struct CommandResult {
    int status = -1;  ///< exit status, or -1 if the command did not exit normally
    std::string out;  ///< stdout
    std::string err;  ///< stderr
};

/// Runs `relief args` with stdout and stderr captured separately (through files in a
/// temporary directory of its own).
CommandResult run_relief_streams(const std::string& args);

}  // namespace relief::tests
