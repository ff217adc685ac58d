// core/parse.h: the one parser of option values, and the CLI options that go through it.
#include "core/error.h"
#include "core/memory_budget.h"
#include "core/parse.h"
#include "tests/support/error_of.h"
#include "tests/support/fork_relief.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace relief;
using relief::tests::error_of;
using relief::tests::fork_relief;

namespace {
// The command line split at spaces (no argument here contains one), run in a forked child.
std::pair<int, std::string> run_relief(const std::string& args) {
    std::vector<std::string> v;
    std::size_t b = 0;
    while (b < args.size()) {
        std::size_t e = args.find(' ', b);
        if (e == std::string::npos) e = args.size();
        std::string word = args.substr(b, e - b);
        if (word.size() >= 2 && word.front() == '\'' && word.back() == '\'') word = word.substr(1, word.size() - 2);
        v.push_back(word);
        b = e + 1;
    }
    const auto r = fork_relief(v);
    return {r.exit_code, r.err};
}
}  // namespace

TEST(OptionParse, SizesAreWholeNumbersWithinBounds) {
    EXPECT_EQ(parse_size("64", "--size", 1, 16384).width, 64);
    EXPECT_EQ(parse_size("64", "--size", 1, 16384).height, 64);
    EXPECT_EQ(parse_size("640x480", "--size", 1, 16384).height, 480);
    EXPECT_EQ(parse_size("640X480", "--size", 1, 16384).width, 640);
    for (const char* bad : {"", "64.7", "1e3", "0", "-5", "16385", "64x", "x64", "64x0", " 64", "64 ", "0x40",
                            "64x64x64", "nan", "inf", "99999999999999999999"}) {
        const std::string msg = error_of([&] { parse_size(bad, "--size", 1, 16384); });
        EXPECT_NE(msg.find("--size '" + std::string(bad) + "'"), std::string::npos) << bad << ": " << msg;
    }
}

TEST(OptionParse, CountsRejectFractionsAndExponents) {
    EXPECT_EQ(parse_count("8", "--levels", 0, 8), 8);
    EXPECT_EQ(parse_count("0", "--levels", 0, 8), 0);
    for (const char* bad : {"", "9", "-1", "1e3", "2.0", "0x2", "two", "nan", "+-1", "+"})
        EXPECT_NE(error_of([&] { parse_count(bad, "--levels", 0, 8); }).find("--levels"), std::string::npos) << bad;
}

TEST(OptionParse, RealsAreFiniteUnlessInfinityIsAllowed) {
    EXPECT_EQ(parse_real("1e-4", "--fail", -1e300, 1e300), 1e-4);
    EXPECT_EQ(parse_real("-3", "--fail", -1e300, 1e300), -3);
    EXPECT_EQ(parse_real("2.5", "--tolerance", 0, 180, LowerBound::Open), 2.5);
    EXPECT_TRUE(std::isinf(parse_real("inf", "--x", 0, INFINITY, LowerBound::Closed, Infinity::Allow)));
    EXPECT_NE(error_of([] { parse_real("0", "--tolerance", 0, 180, LowerBound::Open); }).find("outside (0, 180]"),
              std::string::npos);
    // NaN is never a value (it used to mean "not given" for --scale), empty is never absent.
    for (const char* bad : {"nan", "NaN", "-nan", "", "inf", "-inf", "infinity", "1e400", "1,5", "0x1p3", "1.5e",
                            " 1", "1 "}) {
        const std::string msg = error_of([&] { parse_real(bad, "--warn", -1e300, 1e300); });
        EXPECT_NE(msg.find("--warn '" + std::string(bad) + "'"), std::string::npos) << bad << ": " << msg;
    }
}

TEST(OptionParse, MemorySizesTakeBinarySuffixes) {
    EXPECT_EQ(parse_memory_size("512M", "--max-memory"), 512ull << 20);
    EXPECT_EQ(parse_memory_size("2G", "--max-memory"), 2ull << 30);
    EXPECT_EQ(parse_memory_size("2gib", "--max-memory"), 2ull << 30);
    EXPECT_EQ(parse_memory_size("1.5G", "--max-memory"), 3ull << 29);
    EXPECT_EQ(parse_memory_size("1048576", "--max-memory"), 1ull << 20);
    EXPECT_EQ(parse_memory_size("1T", "--max-memory"), 1ull << 40);
    for (const char* bad : {"", "0", "-1G", "1K", "2Q", "G", "nanG", "infG", "1GG", "1e30G"})
        EXPECT_NE(error_of([&] { parse_memory_size(bad, "--max-memory"); }).find("--max-memory '"), std::string::npos)
            << bad;
    EXPECT_EQ(format_bytes(3ull << 29), "1.50 GiB");
    EXPECT_EQ(format_bytes(512ull << 20), "512 MiB");
}

TEST(OptionParse, MemoryBudgetNamesTheOptionAndTheNeed) {
    EXPECT_NO_THROW(check_memory_budget(1 << 20, "x", 2 << 20));
    try {
        check_memory_budget(5ull << 30, "baking 16384x16384", 2ull << 30);
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage);
        const std::string m = e.what();
        EXPECT_NE(m.find("baking 16384x16384 needs about 5.00 GiB"), std::string::npos) << m;
        EXPECT_NE(m.find("budget of 2.00 GiB"), std::string::npos) << m;
        EXPECT_NE(m.find("--max-memory"), std::string::npos) << m;
    }
    EXPECT_GT(physical_memory_bytes(), 64ull << 20);
    EXPECT_EQ(default_memory_budget(), physical_memory_bytes() / 4 * 3);
    EXPECT_EQ(mul_sat(1ull << 40, 1ull << 40), UINT64_MAX);
}

// The CLI options that CLI11 used to convert itself (nan accepted, 64.7 truncated, '' absent).
TEST(OptionParse, CommandLineOptionsGoThroughTheParser) {
    const std::string mesh = std::string(RELIEF_TEST_DATA) + "/quad_seam.obj";
    struct Case {
        std::string args, named;
        int rc;
    };
    const Case cases[] = {
        {"compare a.png b.png --warn nan --fail nan", "--fail 'nan'", 64},
        {"compare a.png b.png --warn ''", "--warn ''", 64},
        {"compare a.png b.png --threshold -1", "--threshold '-1'", 64},
        {"compare a.png b.png --diff-scale inf", "--diff-scale 'inf'", 64},
        {"compare a.png b.png --metric foo", "--metric 'foo'", 64},
        {"info '" + mesh + "' --uv-resolution 64.7", "--uv-resolution '64.7'", 2},
        {"info '" + mesh + "' --uv-resolution 1e3", "--uv-resolution '1e3'", 2},
        {"-j '' info '" + mesh + "'", "--threads ''", 2},
        {"-j 1.5 info '" + mesh + "'", "--threads '1.5'", 2},
        {"--max-memory 12Q info '" + mesh + "'", "--max-memory '12Q'", 2},
        {"mesh subdivide '" + mesh + "' out.obj --tolerance nan", "--tolerance 'nan'", 2},
        {"mesh subdivide '" + mesh + "' out.obj --tolerance 4 --edge-texels 2 --size ''", "--size ''", 2},
        {"mesh subdivide '" + mesh + "' out.obj --tolerance 4 --edge-texels 2 --size 64.7", "--size '64.7'", 2},
        {"mesh subdivide '" + mesh + "' out.obj --uniform loop --levels 1e3", "--levels '1e3'", 2},
        {"mesh subdivide '" + mesh + "' out.obj --tolerance 4 --max-triangles 0", "--max-triangles '0'", 2},
    };
    for (const Case& c : cases) {
        const auto [rc, err] = run_relief(c.args);
        EXPECT_EQ(rc, c.rc) << c.args << "\n" << err;
        EXPECT_NE(err.find(c.named), std::string::npos) << c.args << "\n" << err;
    }
    EXPECT_EQ(run_relief("--max-memory 2G -j 1 info '" + mesh + "'").first, 0);
}

TEST(OptionParse, UnknownCommandsAreNamed) {
    const auto [rc, err] = run_relief("frobnicate x");
    EXPECT_EQ(rc, 2);
    EXPECT_NE(err.find("unknown command 'frobnicate'"), std::string::npos) << err;
    EXPECT_NE(err.find("bake"), std::string::npos) << err;  // lists the commands
    const auto [rc2, err2] = run_relief("-q");
    EXPECT_EQ(rc2, 2);
    EXPECT_NE(err2.find("a command is required (commands: info, bake"), std::string::npos) << err2;
    EXPECT_EQ(run_relief("--version").first, 0);
    EXPECT_EQ(run_relief("--help").first, 0);
}
