// libFuzzer entry point for `relief bake --height` end to end, through the library's bake job
// (jobs/bake_job.h, what the command runs): read, validate, filter, pad, write the maps
// atomically. Any input must bake or give a relief::Error, never a crash, a hang, a leftover
// temporary or an allocation beyond the memory budget. Build and run: scripts/fuzz.sh
#include <fmt/format.h>

#include "core/error.h"
#include "core/memory_budget.h"
#include "fuzz/fuzz_input_file.h"
#include "jobs/bake_job.h"

#include <cstdio>
#include <filesystem>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
    relief::set_memory_budget(512ull << 20);
    const std::string path = relief::fuzz::input_file(data, size, "bake");
    const std::string out_dir = "/tmp/relief-fuzz-bake-out-" + std::to_string(::getpid());
    std::filesystem::create_directories(out_dir);
    relief::jobs::BakeJob job;
    job.height = path;
    job.output = out_dir + "/n.png";
    job.maps = {relief::BakeMap::Normal, relief::BakeMap::Polar, relief::BakeMap::Cosine};
    job.size = std::pair<int, int>{16, 16};  // tiny: resampled from whatever the file holds
    relief::jobs::JobContext ctx;
    ctx.threads = 1;
    try {
        (void)relief::jobs::run(job, ctx);
    } catch (const relief::Error&) {
    }
    // Nothing but finished maps may be left: a temporary would be a bug.
    for (const auto& e : std::filesystem::directory_iterator(out_dir))
        if (e.path().filename().string().find(".tmp-") != std::string::npos) __builtin_trap();
    std::filesystem::remove_all(out_dir);
    std::remove(path.c_str());
    return 0;
}
