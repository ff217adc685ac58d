#pragma once
// The `--subdivide DEG` step that bake and shade jobs share: the mesh refined adaptively by the
// quadratic normal evaluation (mesh/subdivide.h), its warnings and a one-line summary logged.
#include "jobs/job.h"

#include <string>

namespace relief {
class Mesh;
}

namespace relief::jobs {

/// Refines `mesh` (read from `name`) until every triangle's normals are within `tolerance_deg`
/// of the quadratic evaluation; writes the result into `refined` and returns it.
const Mesh& subdivide_step(const Mesh& mesh, const std::string& name, double tolerance_deg, const JobContext& ctx,
                           const JobLog& log, Mesh& refined);

}  // namespace relief::jobs
