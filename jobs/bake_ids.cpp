#include <fmt/format.h>

#include "jobs/bake_ids.h"

#include <filesystem>

namespace relief::jobs {

HighPolyIds high_poly_ids(const Mesh& high, const std::string& path, IdSource source) {
    HighPolyIds ids;
    const std::string stem = std::filesystem::path(path).stem().string();
    if (source != IdSource::Mesh)
        ids.warnings.push_back(fmt::format("{}: --ids {}: this build reads no {} names from mesh files; the ids map "
                                           "has one colour for the whole file ('{}')",
                                           path, to_string(source), to_string(source), stem));
    ids.names.push_back(stem);
    (void)high;
    return ids;
}

}  // namespace relief::jobs
