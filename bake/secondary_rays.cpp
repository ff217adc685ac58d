#include "bake/secondary_rays.h"

#include "bake/ray_offset.h"

#include <algorithm>

namespace relief {

std::string_view to_string(GroundPlane g) {
    switch (g) {
        case GroundPlane::None: return "off";
        case GroundPlane::X: return "x";
        case GroundPlane::Y: return "y";
        case GroundPlane::Z: return "z";
    }
    return "?";
}
std::optional<GroundPlane> parse_ground_plane(std::string_view s) {
    for (GroundPlane g : all_ground_planes())
        if (to_string(g) == s) return g;
    return std::nullopt;
}
std::vector<GroundPlane> all_ground_planes() { return {GroundPlane::None, GroundPlane::X, GroundPlane::Y, GroundPlane::Z}; }

namespace {

// Rays handed to Embree at once: enough for full packets, small enough to stay in cache.
constexpr std::size_t kBatchRays = 4096;

// Direction i of a sample's hemisphere around unit n, mirrored above the plane of the unit
// geometric normal g where it falls below it.
inline DVec3 direction(uint32_t i, const Scramble& sc, const DVec2& turn, const DVec3& n,
                       const std::array<DVec3, 2>& b, const DVec3& g) {
    const DVec3 l = cosine_hemisphere(sobol_point(i, sc), turn);
    DVec3 d = l.x * b[0] + l.y * b[1] + l.z * n;
    const double dg = glm::dot(d, g);
    if (dg < 0.0) d -= 2.0 * dg * g;
    return d;
}

// Samples [first, last) such that their rays fill at most one batch (at least one sample).
std::size_t batch_end(std::size_t first, std::size_t count, int rays_per_sample) {
    const std::size_t per = std::max<std::size_t>(1, kBatchRays / std::size_t(std::max(1, rays_per_sample)));
    return std::min(count, first + per);
}

}  // namespace

int64_t cast_occlusion_rays(const EmbreeScene& scene, std::span<const SurfaceSample> samples, const OcclusionParams& p,
                            std::span<OcclusionResult> out, SecondaryScratch& sc) {
    int64_t cast = 0;
    const int axis = p.ground == GroundPlane::X ? 0 : p.ground == GroundPlane::Y ? 1 : 2;
    for (std::size_t b = 0; b < samples.size();) {
        const std::size_t e = batch_end(b, samples.size(), p.rays);
        sc.rays.clear();
        sc.owner.clear();
        for (std::size_t k = b; k < e; ++k) {
            const SurfaceSample& s = samples[k];
            out[k] = OcclusionResult{};
            const Scramble scr = texel_scramble(s.texel_x, s.texel_y, s.sub_sample, RayFamily::AmbientOcclusion);
            const DVec2 turn = disk_turn(scr);
            const std::array<DVec3, 2> basis = orthonormal_basis(s.shading_normal);
            const DVec3 g(s.geometric_normal);
            const Vec3 origin = offset_ray_origin(s.point, s.geometric_normal);
            for (int r = 0; r < p.rays; ++r) {
                const Vec3 d(direction(uint32_t(r), scr, turn, s.shading_normal, basis, g));
                if (p.ground != GroundPlane::None && d[axis] < 0.0f &&
                    (p.ground_height - origin[axis]) / d[axis] <= p.distance)
                    continue;  // the ground plane is met first: blocked, no ray needed
                SceneRay ray;
                ray.org = origin;
                ray.dir = d;
                ray.tnear = 0.0f;
                ray.tfar = p.distance;
                sc.rays.push_back(ray);
                sc.owner.push_back(static_cast<uint32_t>(k));
            }
        }
        sc.blocked.resize(sc.rays.size());
        scene.occluded(sc.rays, sc.blocked, p.mode, p.ignore_backfaces);
        cast += static_cast<int64_t>(sc.rays.size());
        for (std::size_t i = 0; i < sc.rays.size(); ++i) {
            if (sc.blocked[i]) continue;
            OcclusionResult& o = out[sc.owner[i]];
            ++o.open;
            o.open_sum += DVec3(sc.rays[i].dir);
        }
        b = e;
    }
    return cast;
}

int64_t cast_thickness_rays(const EmbreeScene& scene, std::span<const SurfaceSample> samples, const ThicknessParams& p,
                            std::span<double> out, SecondaryScratch& sc) {
    int64_t cast = 0;
    const double maxd = p.distance;
    for (std::size_t b = 0; b < samples.size();) {
        const std::size_t e = batch_end(b, samples.size(), p.rays);
        sc.rays.clear();
        sc.owner.clear();
        sc.cosines.clear();
        for (std::size_t k = b; k < e; ++k) {
            const SurfaceSample& s = samples[k];
            out[k] = 0.0;
            const Scramble scr = texel_scramble(s.texel_x, s.texel_y, s.sub_sample, RayFamily::Thickness);
            const DVec2 turn = disk_turn(scr);
            const DVec3 n = -s.shading_normal, g = -DVec3(s.geometric_normal);
            const std::array<DVec3, 2> basis = orthonormal_basis(n);
            const Vec3 origin = offset_ray_origin(s.point, -s.geometric_normal);
            for (int r = 0; r < p.rays; ++r) {
                const DVec3 d = direction(uint32_t(r), scr, turn, n, basis, g);
                // Depth along the inverted normal is t cos(theta): look as far along the ray
                // as `distance` deep, however grazing (cos(theta) >= 2e-5 from the sampler).
                const double c = std::max(glm::dot(d, n), 1e-12);
                SceneRay ray;
                ray.org = origin;
                ray.dir = Vec3(d);
                ray.tnear = 0.0f;
                ray.tfar = static_cast<float>(std::min(maxd / c, 1e30));
                sc.rays.push_back(ray);
                sc.owner.push_back(static_cast<uint32_t>(k));
                sc.cosines.push_back(static_cast<float>(c));
            }
        }
        sc.hits.resize(sc.rays.size());
        scene.intersect(sc.rays, sc.hits, p.mode, false);
        cast += static_cast<int64_t>(sc.rays.size());
        for (std::size_t i = 0; i < sc.rays.size(); ++i) {
            const double depth = sc.hits[i].hit() ? std::min(double(sc.hits[i].t) * sc.cosines[i], maxd) : maxd;
            out[sc.owner[i]] += depth / maxd;
        }
        b = e;
    }
    return cast;
}

}  // namespace relief
