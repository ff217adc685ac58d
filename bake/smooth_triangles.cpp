#include <fmt/format.h>

#include "bake/smooth_triangles.h"

#include "core/error.h"
#include "core/parallel.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace relief {

std::vector<uint8_t> smooth_triangles(const Mesh& mesh, const SmoothTriangleRule& rule, int nthreads) {
    if (!mesh.has_normals()) throw Error(mesh.name + ": smooth_triangles needs vertex normals", ErrorKind::Internal);
    const std::size_t nt = mesh.triangle_count(), nn = mesh.normals.size();
    // Per triangle, the cosine between its facet normal and each corner's normal.
    std::vector<std::array<float, 3>> cos_dev(nt);
    parallel_for(0, static_cast<int64_t>(nt), 1 << 14, [&](int64_t b, int64_t e) {
        for (int64_t t = b; t < e; ++t) {
            const Vec3 f = safe_normalize(mesh.face_normal_area(static_cast<std::size_t>(t)), Vec3(0.0f));
            for (int k = 0; k < 3; ++k)
                cos_dev[t][k] = f == Vec3(0.0f) ? 1.0f : std::clamp(glm::dot(f, mesh.normal(t, k)), -1.0f, 1.0f);
        }
    }, nthreads);
    // Per vertex (normal index: corners sharing it share the normal), the fan's largest
    // deviation, as the smallest cosine.
    std::vector<float> cos_min(nn, 1.0f);
    for (std::size_t t = 0; t < nt; ++t)
        for (int k = 0; k < 3; ++k) {
            const uint32_t v = mesh.normal_tris[t][k];
            cos_min[v] = std::min(cos_min[v], cos_dev[t][k]);
        }
    const float limit = static_cast<float>(std::cos(rule.max_deviation_deg * kPi / 180.0));
    std::vector<uint8_t> smooth_vertex(nn);
    for (std::size_t v = 0; v < nn; ++v) smooth_vertex[v] = cos_min[v] >= limit;
    std::vector<uint8_t> out(nt);
    for (std::size_t t = 0; t < nt; ++t) {
        const Tri& n = mesh.normal_tris[t];
        out[t] = smooth_vertex[n[0]] && smooth_vertex[n[1]] && smooth_vertex[n[2]];
    }
    return out;
}

}  // namespace relief
