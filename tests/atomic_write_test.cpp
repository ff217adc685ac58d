// Atomic writes (core/atomic_file.h, core/image_io.h write_image): every failure reported,
// the previous output intact, no temporary left, temporaries of dead processes swept, long
// names shortened, the live-temporary registry, output-over-input refused.
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/live_temporaries.h"
#include "tests/support/scratch_dir.h"

#include <gtest/gtest.h>

#include <csignal>
#include <fstream>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

using namespace relief;
using relief::tests::ScratchDir;

namespace {

Image noise_image(int w, int h, int c) {
    Image img(w, h, c);
    uint32_t s = 12345;
    for (float& v : img.pixels) {
        s = s * 1664525u + 1013904223u;
        v = static_cast<float>(s >> 8) / 16777216.0f;
    }
    return img;
}

std::string read_bytes(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
}

// RLIMIT_FSIZE for the scope, with SIGXFSZ ignored so writes past it fail with EFBIG (what
// main does for the whole process).
class FileSizeLimit {
public:
    explicit FileSizeLimit(rlim_t bytes) {
        getrlimit(RLIMIT_FSIZE, &m_saved);
        m_old_handler = std::signal(SIGXFSZ, SIG_IGN);
        rlimit r = m_saved;
        r.rlim_cur = bytes;
        setrlimit(RLIMIT_FSIZE, &r);
    }
    ~FileSizeLimit() {
        setrlimit(RLIMIT_FSIZE, &m_saved);
        std::signal(SIGXFSZ, m_old_handler);
    }

private:
    rlimit m_saved{};
    void (*m_old_handler)(int) = nullptr;
};

// A process id that is certainly not alive: a child that has exited and been reaped.
long dead_pid() {
    const pid_t p = fork();
    if (p == 0) _exit(0);
    int st = 0;
    waitpid(p, &st, 0);
    return p;
}

}  // namespace

// The full-disk class: before, a PNG whose last bytes did not reach the disk was reported as
// written (OIIO 2.4's PNG writer records the failed write only in its error string, and its
// stdio file proxy never checks fclose), replacing the good file with a truncated one.
TEST(AtomicWrite, FileSizeLimitFailsEveryFormatAndKeepsThePreviousFile) {
    ScratchDir dir("relief-atomic");
    const Image big = noise_image(512, 512, 3);   // ~1.5 MB in 16 bits, incompressible
    const Image small = noise_image(16, 16, 3);
    for (const char* ext : {"png", "exr", "tif", "jpg", "bmp", "tga", "hdr"}) {
        SCOPED_TRACE(ext);
        const std::string out = dir.file(std::string("map.") + ext);
        write_image(out, small);
        const std::string before = read_bytes(out);
        ASSERT_FALSE(before.empty());
        std::string message;
        ErrorKind kind = ErrorKind::Internal;
        {
            FileSizeLimit limit(64 * 1024);
            try {
                write_image(out, big);
            } catch (const Error& e) {
                message = e.what();
                kind = e.kind();
            }
        }
        EXPECT_EQ(kind, ErrorKind::Output) << message;
        EXPECT_NE(message.find(out), std::string::npos) << message;
        EXPECT_NE(message.find("File too large"), std::string::npos) << message;
        EXPECT_EQ(read_bytes(out), before) << "the previous output must be intact";
    }
    // Only the targets, no temporary.
    for (const std::string& name : dir.entries()) EXPECT_EQ(name.rfind("map.", 0), 0u) << name;
    EXPECT_EQ(live_temporary_count(), 0);
}

TEST(AtomicWrite, WritesRoundTripThroughTheCheckedProxy) {
    ScratchDir dir("relief-atomic");
    const Image img = noise_image(37, 23, 4);
    for (const char* ext : {"png", "exr", "tif"}) {
        const std::string out = dir.file(std::string("rt.") + ext);
        write_image(out, img);
        const Image back = read_image(out);
        ASSERT_EQ(back.width, 37);
        ASSERT_EQ(back.channels, 4);
        double worst = 0;
        for (std::size_t i = 0; i < img.pixels.size(); ++i)
            worst = std::max(worst, double(std::abs(back.pixels[i] - img.pixels[i])));
        EXPECT_LT(worst, 1e-3) << ext;
    }
    EXPECT_EQ(dir.entries(), (std::vector<std::string>{"rt.exr", "rt.png", "rt.tif"}));
}

TEST(AtomicWrite, FormatsWithoutAProxyWriterAreRefused) {
    ScratchDir dir("relief-atomic");
    EXPECT_TRUE(can_write_image_format("a.png"));
    EXPECT_TRUE(can_write_image_format("a.exr"));
    EXPECT_TRUE(can_write_image_format("a.tif"));
    EXPECT_FALSE(can_write_image_format("a.sgi"));  // OIIO 2.4's SGI writer uses stdio directly
    EXPECT_FALSE(can_write_image_format("a.null"));
    EXPECT_THROW(write_image(dir.file("a.sgi"), noise_image(4, 4, 3)), Error);
    EXPECT_TRUE(dir.entries().empty());
}

TEST(AtomicWrite, LongNamesGetShortenedTemporaries) {
    ScratchDir dir("relief-atomic");
    const long name_max = pathconf(dir.path.c_str(), _PC_NAME_MAX);
    ASSERT_GT(name_max, 20);
    // The longest name the file system takes: before, its ".NAME.tmp-PID-N.png" temporary was
    // longer than NAME_MAX and the write failed.
    const std::string name = std::string(static_cast<std::size_t>(name_max) - 4, 'n') + ".png";
    const std::string out = dir.file(name);
    {
        AtomicOutput a(out);
        const std::string tmp = std::filesystem::path(a.temp_path()).filename().string();
        EXPECT_LE(static_cast<long>(tmp.size()), name_max);
        EXPECT_NE(tmp.find('~'), std::string::npos) << tmp;  // shortened stem + hash
        long pid = 0;
        EXPECT_TRUE(parse_temporary_name(out, tmp, pid));
        EXPECT_EQ(pid, static_cast<long>(getpid()));
    }
    write_image(out, noise_image(8, 8, 3));
    EXPECT_EQ(dir.entries(), std::vector<std::string>{name});
    // Two long names that share their first 200 bytes get different temporaries.
    const std::string other = dir.file(std::string(static_cast<std::size_t>(name_max) - 4, 'n').replace(0, 1, "m") + ".png");
    EXPECT_NE(temporary_prefix(out), temporary_prefix(other));
    // A name longer than NAME_MAX is an output error naming the file, before any work.
    const std::string too_long = dir.file(std::string(static_cast<std::size_t>(name_max) + 1, 'x') + ".png");
    try {
        check_writable_path(too_long);
        FAIL() << "accepted a name longer than NAME_MAX";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Output);
        EXPECT_NE(std::string(e.what()).find("more than the file system allows"), std::string::npos) << e.what();
    }
}

TEST(AtomicWrite, StaleTemporariesOfDeadWritersAreRemoved) {
    ScratchDir dir("relief-atomic");
    const std::string out = dir.file("map.png");
    const std::string prefix = temporary_prefix(out);
    const long dead = dead_pid();
    const std::string stale = dir.file(prefix + std::to_string(dead) + "-0.png");
    const std::string alive = dir.file(prefix + "1-0.png");  // pid 1 is always alive
    const std::string other_ext = dir.file(prefix + std::to_string(dead) + "-0.exr");  // map.exr's
    const std::string other_name = dir.file(".map2.tmp-" + std::to_string(dead) + "-0.png");
    const std::string lookalike = dir.file(prefix + std::to_string(dead) + "-0x.png");
    for (const auto& p : {stale, alive, other_ext, other_name, lookalike}) std::ofstream(p) << "x";
    write_image(out, noise_image(8, 8, 3));
    EXPECT_FALSE(std::filesystem::exists(stale));
    EXPECT_TRUE(std::filesystem::exists(alive));
    EXPECT_TRUE(std::filesystem::exists(other_ext));
    EXPECT_TRUE(std::filesystem::exists(other_name));
    EXPECT_TRUE(std::filesystem::exists(lookalike));
    EXPECT_TRUE(std::filesystem::exists(out));
}

TEST(AtomicWrite, LiveTemporariesAreRegisteredUntilCommitted) {
    ScratchDir dir("relief-atomic");
    const int before = live_temporary_count();
    {
        AtomicOutput a(dir.file("x.bin"));
        EXPECT_EQ(live_temporary_count(), before + 1);
        a.write("hello", 5);
        ASSERT_TRUE(std::filesystem::exists(a.temp_path()));
        // What main's SIGINT/SIGTERM handler calls: the temporary goes, nothing else.
        EXPECT_EQ(remove_live_temporaries(), 1);
        EXPECT_FALSE(std::filesystem::exists(a.temp_path()));
        EXPECT_THROW(a.commit(), Error);  // its file is gone: commit reports it
    }
    EXPECT_EQ(live_temporary_count(), before);
    {
        AtomicOutput a(dir.file("y.bin"));
        a.write(std::string_view("data"));
        a.commit();
        EXPECT_EQ(live_temporary_count(), before);
    }
    EXPECT_EQ(read_bytes(dir.file("y.bin")), "data");
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"y.bin"});
    // The registry is fixed storage: registering more than it holds fails softly.
    std::vector<int> slots;
    for (int i = 0; i < kMaxLiveTemporaries + 3; ++i) slots.push_back(register_temporary(dir.file("none")));
    EXPECT_EQ(std::count(slots.begin(), slots.end(), -1), 3 + before);
    for (int s : slots) unregister_temporary(s);
    EXPECT_EQ(live_temporary_count(), before);
}

TEST(AtomicWrite, OutputOverInputIsRefusedByIdentityNotSpelling) {
    ScratchDir dir("relief-atomic");
    const std::string in = dir.file("in.png");
    write_image(in, noise_image(4, 4, 3));
    std::filesystem::create_directories(dir.path / "sub");
    std::filesystem::create_hard_link(in, dir.path / "hard.png");
    std::filesystem::create_symlink(in, dir.path / "soft.png");
    for (const std::string& out : {in, dir.file("sub/../in.png"), dir.file("./in.png"), dir.file("hard.png"),
                                   dir.file("soft.png")}) {
        try {
            check_output_not_input(out, {dir.file("other.png"), in}, "-o");
            ADD_FAILURE() << out << " was accepted";
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::Usage);
            EXPECT_NE(std::string(e.what()).find("-o " + out), std::string::npos) << e.what();
        }
    }
    EXPECT_NO_THROW(check_output_not_input(dir.file("new.png"), {in}));
    EXPECT_NO_THROW(check_output_not_input(dir.file("sub"), {in}));
}
