#include "jobs/job.h"

#include "core/error.h"
#include "jobs/report_format.h"

namespace relief::jobs {

void check_stop(const JobContext& ctx) {
    if (ctx.stop && ctx.stop->load(std::memory_order_relaxed))
        throw Error("interrupted", ErrorKind::Cancelled);
}

std::string group_digits(int64_t v) {
    std::string s = std::to_string(v < 0 ? -v : v), out;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (i && (s.size() - i) % 3 == 0) out += ',';
        out += s[i];
    }
    return (v < 0 ? "-" : "") + out;
}

}  // namespace relief::jobs
