#pragma once
// Which ID each high-poly triangle gets in the ids map, and the names behind the IDs
// (docs/maps.md, "ids"): by material, object or group name of the high poly, or one ID
// for the whole mesh file (named after the file).
#include "jobs/bake_job.h"
#include "mesh/mesh.h"

#include <cstdint>
#include <string>
#include <vector>

namespace relief::jobs {

struct HighPolyIds {
    std::vector<std::string> names;     ///< one per ID
    std::vector<uint32_t> of_triangle;  ///< one ID per high-poly triangle (empty: all 0)
    std::vector<std::string> warnings;  ///< e.g. a mesh without the names asked for
};

/// The IDs of `high` (loaded from `path`) by `source`.
HighPolyIds high_poly_ids(const Mesh& high, const std::string& path, IdSource source);

}  // namespace relief::jobs
