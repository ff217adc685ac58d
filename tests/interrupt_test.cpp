// The relief executable on a full disk (a file-size limit: ulimit -f, which main turns from a
// SIGXFSZ kill into EFBIG write errors) and under SIGINT, SIGTERM and SIGKILL during a 4096^2
// bake, before and during its write: exit 4 / 130 / 143, the previous output intact, no
// temporary left (after SIGKILL: none after the next run that writes the same output).
#include "core/image_io.h"
#include "tests/support/run_command.h"
#include "tests/support/scratch_dir.h"

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

using namespace relief;
using relief::tests::run_command;
using relief::tests::ScratchDir;

namespace {

std::string read_bytes(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
}

bool has_temporary(const ScratchDir& dir) {
    for (const std::string& n : dir.entries())
        if (n.find(".tmp-") != std::string::npos) return true;
    return false;
}

Image noise(int n) {
    Image img(n, n, 1);
    uint32_t s = 99;
    for (float& v : img.pixels) {
        s = s * 1664525u + 1013904223u;
        v = static_cast<float>(s >> 8) / 16777216.0f;
    }
    return img;
}

// A smooth 4096^2 height map: quick to read and filter, ~2 s for the whole bake of which the
// PNG write is about half.
const std::string& big_height_map() {
    static ScratchDir dir("relief-interrupt-src");
    static const std::string path = [] {
        const int n = 4096;
        Image h(n, n, 1);
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) h.at(x, y) = 0.25f + 0.5f * float(x + y) / float(2 * n);
        const std::string p = dir.file("ramp4096.png");
        write_image(p, h);
        return p;
    }();
    return path;
}

// Whether process `pid` has `path` open (its /proc/PID/fd links).
bool has_open(pid_t pid, const std::string& path) {
    std::error_code ec;
    const auto want = std::filesystem::canonical(path, ec);
    for (auto it = std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec);
         !ec && it != std::filesystem::directory_iterator(); it.increment(ec)) {
        std::error_code e2;
        if (std::filesystem::read_symlink(it->path(), e2) == want) return true;
    }
    return false;
}

// Starts the relief executable with stderr to `err`; returns its pid.
pid_t spawn_relief(const std::vector<std::string>& args, const std::string& err) {
    const pid_t pid = fork();
    if (pid == 0) {
        const int fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(fd, STDERR_FILENO);
        std::vector<std::string> all{RELIEF_BINARY};
        all.insert(all.end(), args.begin(), args.end());
        std::vector<char*> argv;
        for (auto& s : all) argv.push_back(s.data());
        argv.push_back(nullptr);
        ::execv(RELIEF_BINARY, argv.data());
        ::_exit(127);
    }
    return pid;
}

}  // namespace

TEST(FullDisk, EveryFormatFailsWithExit4AndKeepsThePreviousOutput) {
    ScratchDir dir("relief-fulldisk");
    const std::string small = dir.file("small.png"), big = dir.file("big.png");
    write_image(small, noise(16));
    write_image(big, noise(256));  // its normal map is far larger than the limit below
    for (const char* ext : {"png", "exr", "tif"}) {
        SCOPED_TRACE(ext);
        const std::string out = dir.file(std::string("out.") + ext);
        const auto [rc0, err0] = run_command(relief::tests::relief_exe() + " bake --height '" + small + "' -o '" + out + "' -q");
        ASSERT_EQ(rc0, 0) << err0;
        const std::string before = read_bytes(out);
        // /bin/sh's ulimit -f counts 512-byte blocks: 64 KiB here.
        const auto [rc, err] = run_command("ulimit -f 128; " + relief::tests::relief_exe() + " bake --height '" + big + "' -o '" +
                                           out + "' -q");
        EXPECT_EQ(rc, 4) << err;  // before: PNG exit 0 (a truncated file), or killed by SIGXFSZ
        EXPECT_NE(err.find(out), std::string::npos) << err;
        EXPECT_NE(err.find("File too large"), std::string::npos) << err;
        EXPECT_EQ(read_bytes(out), before);
        EXPECT_FALSE(has_temporary(dir)) << "temporary left behind";
    }
}

TEST(Interrupt, SignalsBeforeAndDuringTheWriteKeepThePreviousOutput) {
    const std::string& height = big_height_map();
    struct Case {
        int sig;
        bool during_write;
    };
    for (const Case c : {Case{SIGINT, false}, Case{SIGINT, true}, Case{SIGTERM, false}, Case{SIGTERM, true},
                         Case{SIGKILL, false}, Case{SIGKILL, true}}) {
        SCOPED_TRACE(std::string(strsignal(c.sig)) + (c.during_write ? " during the write" : " before the write"));
        ScratchDir dir("relief-interrupt");
        const std::string out = dir.file("map.png"), err = dir.file("err.txt");
        write_image(out, noise(8));
        const std::string before = read_bytes(out);
        const pid_t pid = spawn_relief({"bake", "--height", height, "-o", out, "-q"}, err);
        const auto t0 = std::chrono::steady_clock::now();
        bool temp_seen = false;
        if (c.during_write) {
            while (!(temp_seen = has_temporary(dir)) &&
                   std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
                std::this_thread::sleep_for(std::chrono::milliseconds(1));
            ASSERT_TRUE(temp_seen) << "the bake never reached its write";
        } else {
            // Once it has the height map open, main has installed its handlers and the bake
            // has not reached its write.
            bool reading = false;
            while (!(reading = has_open(pid, height)) && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
                std::this_thread::sleep_for(std::chrono::milliseconds(1));
            ASSERT_TRUE(reading) << "the bake never opened its input";
            ASSERT_FALSE(has_temporary(dir)) << "already writing: not 'before the write'";
        }
        ::kill(pid, c.sig);
        int status = 0;
        ::waitpid(pid, &status, 0);
        std::ifstream ef(err);
        const std::string message((std::istreambuf_iterator<char>(ef)), {});
        if (c.sig == SIGKILL) {
            EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
        } else {
            ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
            EXPECT_EQ(WEXITSTATUS(status), 128 + c.sig) << message;
            EXPECT_NE(message.find(c.sig == SIGINT ? "interrupted (SIGINT)" : "terminated (SIGTERM)"), std::string::npos)
                << message;
            EXPECT_FALSE(has_temporary(dir)) << "the handler left a temporary";
        }
        EXPECT_EQ(read_bytes(out), before) << "the previous output changed";
        // The next run writing the same output sweeps what a SIGKILL left, and succeeds.
        const std::string small = dir.file("small.png");
        write_image(small, noise(16));
        const auto [rc, next_err] = run_command(relief::tests::relief_exe() + " bake --height '" + small + "' -o '" + out + "' -q");
        EXPECT_EQ(rc, 0) << next_err;
        EXPECT_FALSE(has_temporary(dir)) << "a stale temporary survived the next run";
        EXPECT_NE(read_bytes(out), before);
    }
}
