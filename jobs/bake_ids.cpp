#include <fmt/format.h>

#include "jobs/bake_ids.h"

#include <filesystem>

namespace relief::jobs {

HighPolyIds high_poly_ids(const Mesh& high, const std::string& path, IdSource source) {
    HighPolyIds ids;
    const std::string stem = std::filesystem::path(path).stem().string();
    // By mesh file: the merged high poly's file table (several --high files or a folder).
    if (source == IdSource::Mesh && high.files.names.size() > 1) {
        ids.names = high.files.names;
        ids.of_triangle = high.files.of_triangle;
        return ids;
    }
    const TriangleNames* table = source == IdSource::Material ? &high.materials
                                 : source == IdSource::Object ? &high.objects
                                 : source == IdSource::Group  ? &high.groups
                                                              : nullptr;
    if (table && !table->empty() && !(table->names.size() == 1 && table->names[0].empty())) {
        ids.names = table->names;
        ids.of_triangle = table->of_triangle;
        return ids;
    }
    if (table)
        ids.warnings.push_back(fmt::format("{}: --ids {}: the mesh has no {} names; the ids map has one colour for "
                                           "the whole file ('{}')",
                                           path, to_string(source), to_string(source), stem));
    ids.names.push_back(stem);
    return ids;
}

}  // namespace relief::jobs
