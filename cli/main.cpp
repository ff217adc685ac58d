// relief: bake relief textures and composite relief images on the CPU.
// main() is the only place that prints errors and picks exit codes, and the only owner of
// process-wide state: signal handlers, the memory budget, the cancellation policy.
#include <fmt/format.h>

#include "cli/commands.h"
#include "core/cancel.h"
#include "core/error.h"
#include "core/live_temporaries.h"
#include "core/memory_budget.h"
#include "core/parse.h"
#include "core/version.h"

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <malloc.h>
#include <optional>
#include <string_view>
#include <unistd.h>

#include <tbb/global_control.h>

using namespace relief;
using namespace relief::cli;

namespace {

// Set by a command that stops cleanly between units of work (the batch runner): the first
// SIGINT/SIGTERM then only raises relief::cancel_requested(); a second one exits at once.
std::atomic<bool> g_cooperative_cancel{false};
// What GlobalOptions::stop points at: raised with relief::cancel_requested() (core/cancel.h).
std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "signal handlers need lock-free atomics");

template <std::size_t N>
void write_stderr(const char (&msg)[N]) noexcept {
    ssize_t r = ::write(STDERR_FILENO, msg, N - 1);
    (void)r;
}

// Async-signal-safe: atomics, unlink (remove_live_temporaries), write, _exit.
extern "C" void on_stop_signal(int signo) {
    if (g_cooperative_cancel.load() && !cancel_requested()) {
        request_cancel(signo);
        g_stop.store(true);
        write_stderr("relief: interrupted: stopping after the current job (send it again to stop now)\n");
        return;
    }
    request_cancel(signo);
    remove_live_temporaries();
    if (signo == SIGINT) write_stderr("relief: interrupted (SIGINT); partial outputs removed\n");
    else write_stderr("relief: terminated (SIGTERM); partial outputs removed\n");
    ::_exit(128 + signo);
}

void install_signal_handlers() {
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    // A file-size limit (ulimit -f) must be an EFBIG write error (exit 4, the previous output
    // kept), not a kill that leaves the temporary behind.
    std::signal(SIGXFSZ, SIG_IGN);
}

int exit_code_for(const Error& e, bool compare) {
    switch (e.kind()) {
        case ErrorKind::Input: return kExitInput;
        case ErrorKind::Usage: return compare ? kExitCompareUsage : kExitUsage;
        case ErrorKind::Output: return kExitOutput;
        case ErrorKind::Internal: return kExitInternal;
        case ErrorKind::Cancelled: return 128 + (cancel_signal() ? cancel_signal() : SIGINT);
    }
    return kExitInternal;
}

// The subcommand named on the command line: the first argument that is neither an option
// nor the value of a global option that takes one. Empty if there is none.
std::string named_command(int argc, char** argv) {
    for (int i = 1; i < argc; ++i) {
        const std::string_view a = argv[i];
        if (a == "-j" || a == "--threads" || a == "--max-memory") {
            ++i;
            continue;
        }
        if (a == "--") return i + 1 < argc ? argv[i + 1] : "";
        if (!a.empty() && a[0] == '-') continue;
        return std::string(a);
    }
    return "";
}

bool asks_for_help_or_version(int argc, char** argv) {
    for (int i = 1; i < argc; ++i) {
        const std::string_view a = argv[i];
        if (a == "-h" || a == "--help" || a == "--version") return true;
    }
    return false;
}

}  // namespace

namespace relief::cli {
void enable_cooperative_cancel() { g_cooperative_cancel.store(true); }
}  // namespace relief::cli

int relief::cli::relief_main(int argc, char** argv) {
    install_signal_handlers();
    // Bakes and previews allocate and free several map-sized buffers (50 MB each at 2048^2);
    // glibc would give each its own mmap and the kernel would fault every page in again.
    // Keep freed memory in the heap for reuse instead (allocator tuning is main's alone).
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    CLI::App app{"relief: bake relief textures (normal maps and their relatives) from meshes and "
                 "height maps, and composite relief images from them on the CPU.",
                 "relief"};
    app.require_subcommand(1);
    // Global options (--quiet, --threads, --max-memory) work after the subcommand too:
    // subcommands created from here on hand options they do not know to the parent.
    app.fallthrough();
    app.set_version_flag("--version", std::string("relief ") + relief::version());
    GlobalOptions global;
    global.stop = &g_stop;
    app.add_flag("-q,--quiet", global.quiet, "Print nothing but warnings and errors");
    app.add_option_function<std::string>(
        "-j,--threads", [&](const std::string& s) { global.threads = int(parse_count(s, "--threads", 0, 4096)); },
        "Worker threads (0 = all cores)");
    app.add_option_function<std::string>(
        "--max-memory", [&](const std::string& s) { global.max_memory = parse_memory_size(s, "--max-memory"); },
        fmt::format("Memory budget: refuse jobs estimated to need more, e.g. 512M, 2G (default 75 % of physical "
                    "memory: {})",
                    format_bytes(default_memory_budget())));

    std::vector<CommandSpec> specs = registered_commands();
    std::stable_sort(specs.begin(), specs.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
    std::vector<Action> actions;
    for (const auto& s : specs) actions.push_back(s.setup(app, global));

    const std::string command = named_command(argc, argv);
    const bool compare = command == "compare";
    if (!asks_for_help_or_version(argc, argv)) {
        std::string names;
        bool known = false;
        for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
            names += (names.empty() ? "" : ", ") + sub->get_name();
            known = known || sub->get_name() == command;
        }
        if (command.empty()) {
            log_error("a command is required (commands: " + names + "; relief --help)");
            return kExitUsage;
        }
        if (!known) {
            log_error("unknown command '" + command + "' (commands: " + names + "; relief --help)");
            return kExitUsage;
        }
    }

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int rc = app.exit(e);
        return rc == 0 ? 0 : compare ? kExitCompareUsage : kExitUsage;
    } catch (const Error& e) {  // an option value core/parse.h refused
        log_error(e.what());
        return exit_code_for(e, compare);
    }
    set_memory_budget(global.max_memory);

    // -j bounds every thread relief starts, through oneTBB's process-wide limit (Embree builds
    // its BVHs on oneTBB too): a batch's concurrent jobs and their inner loops share N.
    std::optional<tbb::global_control> thread_limit;
    if (global.threads > 0)
        thread_limit.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(global.threads));

    try {
        for (const auto& run : actions) {
            const int rc = run();
            if (rc >= 0) return rc;
        }
    } catch (const Error& e) {
        log_error(e.what());
        return exit_code_for(e, compare);
    } catch (const std::bad_alloc&) {
        log_error("out of memory (the job's estimate was below --max-memory, but the allocation failed; lower "
                  "--max-memory or the job's size)");
        return kExitInternal;
    } catch (const std::exception& e) {
        log_error(std::string("unexpected failure: ") + e.what());
        return kExitInternal;
    }
    return kExitUsage;
}
