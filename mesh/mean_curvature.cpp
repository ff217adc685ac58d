#include <fmt/format.h>

#include "mesh/mean_curvature.h"

#include "core/error.h"
#include "core/parallel.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace relief {

std::string_view to_string(CurvatureMethod m) {
    switch (m) {
        case CurvatureMethod::Divergence: return "divergence";
        case CurvatureMethod::Cotangent: return "cotangent";
    }
    return "?";
}
std::optional<CurvatureMethod> parse_curvature_method(std::string_view s) {
    for (CurvatureMethod m : all_curvature_methods())
        if (to_string(m) == s) return m;
    return std::nullopt;
}
std::vector<CurvatureMethod> all_curvature_methods() { return {CurvatureMethod::Divergence, CurvatureMethod::Cotangent}; }

namespace {

// What one triangle contributes to its three corners.
struct FaceTerms {
    std::array<float, 3> area{};    // mixed Voronoi area of each corner
    std::array<Vec3, 3> k{};        // cotangent: sum over the corner's two edges of cot * (x_i - x_j)
    float h = 0.0f;                 // divergence: the triangle's mean curvature
};

FaceTerms face_terms(const std::array<DVec3, 3>& x, const std::array<DVec3, 3>& n, CurvatureMethod method) {
    FaceTerms f;
    const DVec3 g = glm::cross(x[1] - x[0], x[2] - x[0]);
    const double twice_area = glm::length(g);
    if (!(twice_area > 0.0) || !std::isfinite(twice_area)) return f;  // degenerate: contributes nothing
    const double area = 0.5 * twice_area;
    std::array<double, 3> cot{};
    int obtuse = -1;
    for (int i = 0; i < 3; ++i) {
        const DVec3 a = x[(i + 1) % 3] - x[i], b = x[(i + 2) % 3] - x[i];
        const double d = glm::dot(a, b);
        cot[i] = d / twice_area;  // |a x b| = 2 A for every corner
        if (d < 0.0) obtuse = i;
    }
    for (int i = 0; i < 3; ++i) {
        const int j = (i + 1) % 3, k = (i + 2) % 3;
        double a;
        if (obtuse < 0) {
            // Voronoi region of corner i: edge (i, j) is opposite corner k, edge (i, k) opposite j.
            const double lij = glm::dot(x[i] - x[j], x[i] - x[j]), lik = glm::dot(x[i] - x[k], x[i] - x[k]);
            a = (lij * cot[k] + lik * cot[j]) / 8.0;
        } else {
            a = obtuse == i ? area / 2.0 : area / 4.0;
        }
        f.area[i] = static_cast<float>(a);
        if (method == CurvatureMethod::Cotangent) f.k[i] = Vec3(cot[k] * (x[i] - x[j]) + cot[j] * (x[i] - x[k]));
    }
    if (method == CurvatureMethod::Divergence) {
        const DVec3 gu = g / twice_area;
        double div = 0.0;
        for (int i = 0; i < 3; ++i) {
            const DVec3 e = x[(i + 2) % 3] - x[(i + 1) % 3];  // edge opposite corner i, counter-clockwise
            div += glm::dot(glm::cross(gu, e) / twice_area, n[i]);
        }
        f.h = static_cast<float>(0.5 * div);
    }
    return f;
}

}  // namespace

std::vector<float> vertex_mean_curvature(const Mesh& mesh, CurvatureMethod method, int nthreads) {
    if (!mesh.has_normals()) throw Error(mesh.name + ": mean curvature needs vertex normals");
    const std::size_t nv = mesh.positions.size(), nt = mesh.triangles.size();

    // Per-position normals: the mean of the corner normals there.
    std::vector<DVec3> vn(nv, DVec3(0));
    for (std::size_t t = 0; t < nt; ++t)
        for (int k = 0; k < 3; ++k) vn[mesh.triangles[t][k]] += DVec3(mesh.normal(t, k));
    for (DVec3& n : vn) {
        const double l = glm::length(n);
        n = l > 0.0 && std::isfinite(l) ? n / l : DVec3(0);
    }

    // Blocks of triangles: the terms of one block are computed in parallel, then gathered
    // in triangle order by one thread, so the sums do not depend on the thread count and
    // the temporary stays small (3.4 MB) whatever the mesh size.
    std::vector<double> area(nv, 0.0), acc(nv, 0.0);
    std::vector<DVec3> k(method == CurvatureMethod::Cotangent ? nv : 0, DVec3(0));
    constexpr std::size_t kBlock = std::size_t(1) << 16;
    std::vector<FaceTerms> terms(std::min(nt, kBlock));
    for (std::size_t b0 = 0; b0 < nt; b0 += kBlock) {
        const std::size_t b1 = std::min(nt, b0 + kBlock);
        parallel_for(int64_t(b0), int64_t(b1), 1024, [&](int64_t b, int64_t e) {
            for (int64_t t = b; t < e; ++t) {
                std::array<DVec3, 3> x, n;
                for (int c = 0; c < 3; ++c) {
                    x[c] = DVec3(mesh.position(t, c));
                    n[c] = vn[mesh.triangles[t][c]];
                }
                terms[t - b0] = face_terms(x, n, method);
            }
        }, nthreads);
        for (std::size_t t = b0; t < b1; ++t) {
            const FaceTerms& f = terms[t - b0];
            for (int c = 0; c < 3; ++c) {
                const uint32_t v = mesh.triangles[t][c];
                area[v] += f.area[c];
                if (method == CurvatureMethod::Cotangent) k[v] += DVec3(f.k[c]);
                else acc[v] += double(f.area[c]) * f.h;
            }
        }
    }

    std::vector<float> h(nv, 0.0f);
    for (std::size_t v = 0; v < nv; ++v) {
        if (!(area[v] > 0.0)) continue;
        const double hv = method == CurvatureMethod::Cotangent ? 0.5 * glm::dot(k[v] / (2.0 * area[v]), vn[v])
                                                               : acc[v] / area[v];
        h[v] = std::isfinite(hv) ? static_cast<float>(hv) : 0.0f;
    }
    return h;
}

}  // namespace relief
