// relief: bake relief textures and composite relief images on the CPU.
// main() is the only place that prints errors and picks exit codes.
#include <fmt/format.h>

#include "cli/commands.h"
#include "core/error.h"
#include "core/version.h"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <malloc.h>
#include <optional>

#include <tbb/global_control.h>

using namespace relief;
using namespace relief::cli;

namespace {

int exit_code_for(const Error& e) {
    switch (e.kind()) {
        case ErrorKind::Input: return kExitInput;
        case ErrorKind::Usage: return kExitUsage;
        case ErrorKind::Output: return kExitOutput;
        case ErrorKind::Internal: return kExitInternal;
    }
    return kExitInternal;
}

}  // namespace

int main(int argc, char** argv) {
    // Bakes and previews allocate and free several map-sized buffers (50 MB each at 2048^2);
    // glibc would give each its own mmap and the kernel would fault every page in again.
    // Keep freed memory in the heap for reuse instead (allocator tuning is main's alone).
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    CLI::App app{"relief: bake relief textures (normal maps and their relatives) from meshes and "
                 "height maps, and composite relief images from them on the CPU.",
                 "relief"};
    app.require_subcommand(1);
    // Global options (--quiet, --threads) work after the subcommand too: subcommands
    // created from here on hand options they do not know to the parent.
    app.fallthrough();
    app.set_version_flag("--version", std::string("relief ") + relief::version());
    GlobalOptions global;
    app.add_flag("-q,--quiet", global.quiet, "Print nothing but warnings and errors");
    app.add_option("-j,--threads", global.threads, "Worker threads (0 = all cores)")->check(CLI::NonNegativeNumber);

    std::vector<CommandSpec> specs = registered_commands();
    std::stable_sort(specs.begin(), specs.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
    std::vector<Action> actions;
    for (const auto& s : specs) actions.push_back(s.setup(app, global));

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int rc = app.exit(e);
        return rc == 0 ? 0 : kExitUsage;
    }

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
        return exit_code_for(e);
    } catch (const std::bad_alloc&) {
        log_error("out of memory");
        return kExitInternal;
    } catch (const std::exception& e) {
        log_error(std::string("unexpected failure: ") + e.what());
        return kExitInternal;
    }
    return kExitUsage;
}
