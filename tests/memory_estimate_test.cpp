// The memory estimates (bake/bake_memory.h, shade/shade_memory.h) against the peak resident
// memory of the real commands (forked children, wait4's ru_maxrss), and --max-memory refusing
// a job before it allocates.
#include "bake/bake_memory.h"
#include "core/image_io.h"
#include "shade/shade_memory.h"
#include "tests/support/fork_relief.h"
#include "tests/support/scratch_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace relief;
using relief::tests::fork_relief;
using relief::tests::ScratchDir;

namespace {
// AddressSanitizer's shadow memory and quarantine add to every run's resident set (measured:
// +150 MiB at 1024^2, scripts/sanitize.sh), so peaks are compared in normal builds only.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
constexpr long kRefusalRssKb = 1L << 20;  // still far below the 16384^2 job's gigabytes
#else
constexpr bool kSanitized = false;
constexpr long kRefusalRssKb = 256L * 1024;
#endif
}  // namespace

TEST(MemoryEstimate, BakeAndShadeEstimatesBoundTheMeasuredPeak) {
    if (kSanitized) GTEST_SKIP() << "AddressSanitizer inflates the peaks this test bounds";
    ScratchDir dir("relief-memest");
    const std::string h = dir.file("h.png"), n = dir.file("n.png"), p = dir.file("p.png");
    ASSERT_TRUE(relief::tests::in_child([&] {
        Image img(256, 256, 1);
        for (int y = 0; y < 256; ++y)
            for (int x = 0; x < 256; ++x) img.at(x, y) = 0.5f + 0.25f * std::sin(0.1f * x) * std::cos(0.07f * y);
        write_image(h, img);
    }));
    for (int size : {1024, 2048}) {
        SCOPED_TRACE(size);
        const auto r = fork_relief({"bake", "--height", h, "--size", std::to_string(size), "-o", n, "--maps",
                                    "normal,polar", "-q", "-j", "2"});
        ASSERT_EQ(r.exit_code, 0) << r.err;
        BakeMemoryInputs m;
        m.width = m.height = size;
        m.object = false;
        m.maps_written = 2;
        m.write_threads = 2;
        m.height_width = m.height_height = 256;
        m.height_channels = 1;
        const double estimate = double(estimate_bake_memory(m)), measured = double(r.maxrss_kb) * 1024;
        std::printf("bake --height --size %d: estimate %.0f MiB, measured peak %.0f MiB\n", size, estimate / 1048576,
                    measured / 1048576);
        EXPECT_GE(estimate, measured);
        EXPECT_LE(estimate, 3.0 * measured);

        const auto s = fork_relief({"shade", "--normal-map", n, "-o", p, "-q", "-j", "2"});
        ASSERT_EQ(s.exit_code, 0) << s.err;
        ShadeMemoryInputs sm;
        sm.width = sm.height = size;
        sm.threads = 2;
        sm.maps.push_back({size, size, 3, 8});
        const double sest = double(estimate_shade_memory(sm)), smeas = double(s.maxrss_kb) * 1024;
        std::printf("shade texture preview %d^2: estimate %.0f MiB, measured peak %.0f MiB\n", size, sest / 1048576,
                    smeas / 1048576);
        EXPECT_GE(sest, smeas);
        EXPECT_LE(sest, 3.0 * smeas);
    }
}

TEST(MemoryEstimate, MaxMemoryRefusesBeforeAllocating) {
    ScratchDir dir("relief-memest");
    const std::string h = dir.file("h.png");
    ASSERT_TRUE(relief::tests::in_child([&] { write_image(h, Image(64, 64, 1, 0.5f)); }));
    auto r = fork_relief({"--max-memory", "128M", "bake", "--height", h, "--size", "16384", "-o", dir.file("n.png")});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("needs about"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--max-memory"), std::string::npos) << r.err;
    EXPECT_LT(r.maxrss_kb, kRefusalRssKb) << "allocated before refusing";
    r = fork_relief({"shade", "--normal-map", h, "-o", dir.file("p.png"), "--size", "16384", "--max-memory", "256M"});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("rendering 16384x16384 needs about"), std::string::npos) << r.err;
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"h.png"});
}
