#include <fmt/format.h>

#include "core/memory_budget.h"

#include "core/error.h"
#include "core/parse.h"

#include <algorithm>
#include <atomic>
#include <fstream>
#include <limits>
#include <string>
#include <unistd.h>

namespace relief {
namespace {

std::atomic<uint64_t> g_budget{0};

// A cgroup limit file: a number of bytes, or "max" (v2) / a huge number (v1) for none.
uint64_t read_limit(const char* path) {
    std::ifstream f(path);
    std::string s;
    if (!(f >> s) || s == "max") return std::numeric_limits<uint64_t>::max();
    try {
        std::size_t used = 0;
        const unsigned long long v = std::stoull(s, &used);
        return used == s.size() && v > 0 ? v : std::numeric_limits<uint64_t>::max();
    } catch (...) {
        return std::numeric_limits<uint64_t>::max();
    }
}

}  // namespace

uint64_t mul_sat(uint64_t a, uint64_t b) {
    if (a == 0 || b == 0) return 0;
    return a > std::numeric_limits<uint64_t>::max() / b ? std::numeric_limits<uint64_t>::max() : a * b;
}
uint64_t add_sat(uint64_t a, uint64_t b) {
    return a > std::numeric_limits<uint64_t>::max() - b ? std::numeric_limits<uint64_t>::max() : a + b;
}

uint64_t physical_memory_bytes() {
    const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
    uint64_t phys = pages > 0 && page > 0 ? mul_sat(uint64_t(pages), uint64_t(page)) : (4ull << 30);
    phys = std::min(phys, read_limit("/sys/fs/cgroup/memory.max"));
    phys = std::min(phys, read_limit("/sys/fs/cgroup/memory/memory.limit_in_bytes"));
    return phys;
}

uint64_t default_memory_budget() { return physical_memory_bytes() / 4 * 3; }

void set_memory_budget(uint64_t bytes) { g_budget.store(bytes); }
uint64_t memory_budget() {
    const uint64_t b = g_budget.load();
    return b ? b : default_memory_budget();
}

void check_memory_budget(uint64_t need, const std::string& what, uint64_t budget) {
    if (need <= budget) return;
    throw Error(fmt::format("{} needs about {} of memory, more than the budget of {} (--max-memory SIZE, e.g. "
                            "--max-memory {}G; the default is 75 % of physical memory, {})",
                            what, format_bytes(need), format_bytes(budget),
                            std::max<uint64_t>(1, (need + (1ull << 30) - 1) >> 30), format_bytes(default_memory_budget())),
                ErrorKind::Usage);
}

void check_memory_budget(uint64_t need, const std::string& what) { check_memory_budget(need, what, memory_budget()); }

uint64_t estimate_image_read_bytes(int64_t width, int64_t height, int64_t channels, int64_t bytes_per_sample) {
    const uint64_t values = mul_sat(mul_sat(uint64_t(std::max<int64_t>(width, 0)), uint64_t(std::max<int64_t>(height, 0))),
                                    uint64_t(std::max<int64_t>(channels, 0)));
    const uint64_t floats = mul_sat(values, 4);
    const uint64_t native = mul_sat(values, uint64_t(std::clamp<int64_t>(bytes_per_sample, 1, 8)));
    return add_sat(floats, native);
}

}  // namespace relief
