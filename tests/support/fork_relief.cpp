#include "tests/support/fork_relief.h"

#include "cli/commands.h"

#include <chrono>
#include <exception>
#include <filesystem>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fcntl.h>
#include <fstream>
#include <sys/resource.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace relief::tests {
namespace {

std::string slurp_and_remove(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::string s((std::istreambuf_iterator<char>(f)), {});
    std::remove(path.c_str());
    return s;
}

// Threads of this process: a forked child has only the calling one, so library state that
// other threads own (oneTBB's workers, OpenEXR's pool) would hang the child.
int thread_count() {
    int n = 0;
    std::error_code ec;
    for (auto it = std::filesystem::directory_iterator("/proc/self/task", ec);
         !ec && it != std::filesystem::directory_iterator(); it.increment(ec))
        ++n;
    return n;
}

// Threads that exist before main(): shared libraries' own (liblog4cplus, pulled in through
// OpenImageIO, starts a 4-thread pool at load), which relief never uses. Only threads started
// after them (oneTBB's workers, OpenEXR's pool) make a forked child unsafe.
const int g_threads_at_start = thread_count();

int temp_file(std::string& path) {
    char name[] = "/tmp/relief-fork-XXXXXX";
    const int fd = ::mkstemp(name);
    path = name;
    return fd;
}

}  // namespace

ChildResult fork_relief(const std::vector<std::string>& args, const ForkOptions& o) {
    ChildResult r;
    std::string out_path, err_path;
    const int out_fd = temp_file(out_path), err_fd = temp_file(err_path);
    std::fflush(stdout);
    std::fflush(stderr);
    // With other threads running, the child execs the relief executable instead (safe after
    // fork, ~0.4 s slower per run).
    const bool exec_binary = thread_count() > g_threads_at_start;
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::dup2(out_fd, STDOUT_FILENO);
        ::dup2(err_fd, STDERR_FILENO);
#if !defined(__SANITIZE_ADDRESS__)
        if (o.address_space_limit) {
            rlimit lim{o.address_space_limit, o.address_space_limit};
            ::setrlimit(RLIMIT_AS, &lim);
        }
#endif
        std::vector<std::string> storage;
        storage.push_back("relief");
        storage.insert(storage.end(), args.begin(), args.end());
        std::vector<char*> argv;
        for (auto& s : storage) argv.push_back(s.data());
        argv.push_back(nullptr);
        if (exec_binary) {
            ::execv(RELIEF_BINARY, argv.data());
            ::_exit(127);
        }
        const int rc = cli::relief_main(static_cast<int>(storage.size()), argv.data());
        std::fflush(stdout);
        std::fflush(stderr);
        ::_exit(rc);
    }
    ::close(out_fd);
    ::close(err_fd);
    int status = 0;
    rusage usage{};
    for (;;) {
        const pid_t w = ::wait4(pid, &status, WNOHANG, &usage);
        if (w == pid) break;
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (elapsed > o.timeout_s && !r.timed_out) {
            r.timed_out = true;
            ::kill(pid, SIGKILL);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.maxrss_kb = usage.ru_maxrss;
    if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
    r.out = slurp_and_remove(out_path);
    r.err = slurp_and_remove(err_path);
    return r;
}

bool in_child(const std::function<void()>& fn) {
    std::fflush(stdout);
    std::fflush(stderr);
    const pid_t pid = ::fork();
    if (pid == 0) {
        int rc = 0;
        try {
            fn();
        } catch (const std::exception& e) {
            std::fprintf(stderr, "in_child: %s\n", e.what());
            rc = 1;
        } catch (...) {
            rc = 1;
        }
        std::fflush(stderr);
        ::_exit(rc);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

}  // namespace relief::tests
