// The bad-input corpus (tests/data/hostile, written by scripts/make_hostile_corpus.py) through
// every command that reads such a file, each run in a forked child (tests/support/fork_relief.h):
// the exit code in the documented class (README: 3 input, compare 4 file error; "ok" files
// succeed), a message naming the file or an option, no signal, no hang, a peak memory below
// kMaxRssBytes, and no file left in the output directory (no temporary; nothing at all after
// a failure). Before issue 11 a 162-byte TIFF claiming 16384^2 baked a map of zeros with exit
// 0 after allocating 7.9 GB, a TIFF cut in half was read as garbage with exit 0, a 68-byte PNG
// claiming 16384^2 RGBA16 cost 4 GB before it was refused, and 1e20 coordinates or extents
// ended in an Embree assertion (SIGABRT).
#include "tests/support/fork_relief.h"
#include "tests/support/scratch_dir.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

using relief::tests::ChildResult;
using relief::tests::fork_relief;
using relief::tests::ScratchDir;

namespace {

// AddressSanitizer's shadow memory and quarantine add to every run's resident set.
#if defined(__SANITIZE_ADDRESS__)
constexpr long kMaxRssBytes = 3L << 30;
#else
constexpr long kMaxRssBytes = 1L << 30;
#endif
const std::string kCorpus = std::string(RELIEF_TEST_DATA) + "/hostile";

struct Entry {
    std::string file;     ///< relative to kCorpus: images/..., meshes/..., manifests/...
    std::string verdict;  ///< fail, ok, any
};

std::vector<Entry> corpus() {
    std::vector<Entry> out;
    std::ifstream f(kCorpus + "/EXPECT");
    std::string line;
    while (std::getline(f, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream is(line);
        Entry e;
        is >> e.file >> e.verdict;
        out.push_back(e);
    }
    return out;
}

struct Command {
    std::string name;
    std::vector<std::string> args;
    std::set<int> allowed;
};

std::string join(const std::set<int>& s) {
    std::string r;
    for (int v : s) {
        if (!r.empty()) r.push_back('|');
        r.append(std::to_string(v));
    }
    return r;
}

// The commands that read a file of this kind, and the exit codes the verdict allows.
std::vector<Command> commands_for(const Entry& e, const std::string& path, const std::string& out) {
    const std::string kind = e.file.substr(0, e.file.find('/'));
    const bool fail = e.verdict == "fail", ok = e.verdict == "ok";
    const std::set<int> input = fail ? std::set<int>{3} : ok ? std::set<int>{0} : std::set<int>{0, 3};
    std::vector<Command> c;
    if (kind == "images") {
        c.push_back({"bake --height", {"bake", "--height", path, "-o", out + "/n.png", "-q"}, input});
        c.push_back({"shade --normal-map", {"shade", "--normal-map", path, "-o", out + "/p.png", "--size", "16", "-q"},
                     input});
        // compare's file errors are 4; a file with non-finite texels compared with itself passes.
        c.push_back({"compare", {"compare", path, path, "-q"},
                     fail ? std::set<int>{4} : ok ? std::set<int>{0} : std::set<int>{0, 4}});
    } else if (kind == "meshes") {
        c.push_back({"info", {"info", path}, input});
        c.push_back({"bake --high", {"bake", path, "--high", path, "-o", out + "/n.png", "--size", "16", "-q"},
                     fail ? std::set<int>{3} : std::set<int>{0, 3}});
        c.push_back({"mesh subdivide",
                     {"mesh", "subdivide", path, out + "/s.obj", "--tolerance", "20", "-q"},
                     fail ? std::set<int>{3} : std::set<int>{0, 3}});
    } else if (kind == "manifests") {
        // A manifest the batch cannot use is a usage (2) or input (3) error.
        c.push_back({"batch", {"batch", path, "-q"}, std::set<int>{2, 3}});
    }
    return c;
}

}  // namespace

TEST(HostileCorpus, EveryCommandRefusesOrHandlesEveryFile) {
    const std::vector<Entry> files = corpus();
    ASSERT_GE(files.size(), 100u) << "the corpus must hold at least 100 files";
    ScratchDir out("relief-hostile");
    std::map<std::string, int> per_kind;
    std::vector<std::string> problems;
    int runs = 0;
    long worst_rss_kb = 0;
    std::string worst_rss_run;
    for (const Entry& e : files) {
        const std::string path = kCorpus + "/" + e.file;
        ++per_kind[e.file.substr(0, e.file.find('/'))];
        const std::string base = std::filesystem::path(e.file).filename().string();
        for (const Command& c : commands_for(e, path, out.path.string())) {
            relief::tests::ForkOptions fo;
            fo.timeout_s = 60;
            const ChildResult r = fork_relief(c.args, fo);
            ++runs;
            const std::string what = e.file + " (" + e.verdict + ") " + c.name + ": ";
            if (r.maxrss_kb > worst_rss_kb) {
                worst_rss_kb = r.maxrss_kb;
                worst_rss_run = e.file + " " + c.name;
            }
            if (r.timed_out) problems.push_back(what + "timed out");
            else if (r.signal) problems.push_back(what + "killed by signal " + std::to_string(r.signal) + "\n" + r.err);
            else if (!c.allowed.count(r.exit_code))
                problems.push_back(what + "exit " + std::to_string(r.exit_code) + ", expected " + join(c.allowed) +
                                   "\n" + r.err + r.out);
            else if (r.exit_code != 0 && r.err.find(base) == std::string::npos && r.err.find("--") == std::string::npos &&
                     r.err.find("-o ") == std::string::npos)
                problems.push_back(what + "the message names neither the file nor an option:\n" + r.err);
            // Under scripts/sanitize.sh a child's sanitizer report goes to its own stderr.
            if (r.err.find("runtime error:") != std::string::npos ||
                r.err.find("ERROR: AddressSanitizer") != std::string::npos ||
                r.err.find("ERROR: LeakSanitizer") != std::string::npos)
                problems.push_back(what + "sanitizer report:\n" + r.err);
            if (r.maxrss_kb * 1024 > kMaxRssBytes)
                problems.push_back(what + "peak memory " + std::to_string(r.maxrss_kb / 1024) + " MiB");
            for (const std::string& left : out.entries()) {
                if (r.exit_code != 0 || left[0] == '.')
                    problems.push_back(what + "left " + left + " in the output directory");
                std::filesystem::remove_all(out.path / left);
            }
        }
    }
    EXPECT_GE(per_kind["images"], 60);
    EXPECT_GE(per_kind["meshes"], 25);
    EXPECT_GE(per_kind["manifests"], 10);
    std::string all;
    for (const auto& p : problems) all += "  " + p + "\n";
    EXPECT_TRUE(problems.empty()) << problems.size() << " of " << runs << " runs misbehaved:\n" << all;
    std::printf("hostile corpus: %zu files, %d runs, worst peak %ld MiB (%s)\n", files.size(), runs,
                worst_rss_kb / 1024, worst_rss_run.c_str());
}
