// Ambient-occlusion rays on the bumpy sphere (388,800 triangles): the rays a bake casts
// from its hits (64 cosine-weighted, stratified directions per point, reach 50 % of the
// diagonal, from bake/hemisphere_samples.h) through Embree's occlusion queries per ray API
// (single rtcOccluded1, packets rtcOccluded16/8, stream rtcOccluded1M) against closest-hit
// queries (rtcIntersect*) of the same rays, one thread, in one run: the ratios are what
// counts (the machine is shared). And the whole AO pass of a bake (cast_occlusion_rays
// with its ray generation) per ray API.
//   relief_bench --benchmark_filter=AoRays
#include "bake/embree_scene.h"
#include "bake/hemisphere_samples.h"
#include "bake/ray_offset.h"
#include "bake/secondary_rays.h"
#include "mesh/assets.h"

#include <benchmark/benchmark.h>

#include <vector>

using namespace relief;

namespace {

const DemoAsset& bumpy() {
    static const DemoAsset a = make_demo_asset("bumpy-sphere");
    return a;
}
const EmbreeScene& scene() {
    static const EmbreeScene s(bumpy().high);
    return s;
}

// Surface samples at every 97th vertex of the high poly (about 2,000 points spread over the
// sphere), with its normal, as a bake's hits would be.
const std::vector<SurfaceSample>& samples() {
    static const std::vector<SurfaceSample> v = [] {
        std::vector<SurfaceSample> out;
        const Mesh& m = bumpy().high;
        for (std::size_t t = 0; t < m.triangles.size(); t += 97) {
            SurfaceSample s;
            const DVec3 c = (DVec3(m.position(t, 0)) + DVec3(m.position(t, 1)) + DVec3(m.position(t, 2))) / 3.0;
            const DVec3 g = glm::normalize(DVec3(m.face_normal_area(t)));
            s.point = Vec3(c);
            s.geometric_normal = Vec3(g);
            s.shading_normal = g;
            s.texel_x = int(t % 4096);
            s.texel_y = int(t / 4096);
            out.push_back(s);
        }
        return out;
    }();
    return v;
}

constexpr int kRays = 64;
constexpr float kReach = 0.5f * 3.4686f;  // 50 % of the bumpy sphere's box diagonal

const std::vector<SceneRay>& ao_rays() {
    static const std::vector<SceneRay> v = [] {
        std::vector<SceneRay> rays;
        for (const SurfaceSample& s : samples()) {
            const Scramble sc = texel_scramble(s.texel_x, s.texel_y, 0, RayFamily::AmbientOcclusion);
            const DVec2 turn = disk_turn(sc);
            const auto b = orthonormal_basis(s.shading_normal);
            const Vec3 o = offset_ray_origin(s.point, s.geometric_normal);
            for (int r = 0; r < kRays; ++r) {
                const DVec3 l = cosine_hemisphere(sobol_point(uint32_t(r), sc), turn);
                SceneRay ray;
                ray.org = o;
                ray.dir = Vec3(l.x * b[0] + l.y * b[1] + l.z * s.shading_normal);
                ray.tfar = kReach;
                rays.push_back(ray);
            }
        }
        return rays;
    }();
    return v;
}

// args: ray API (0 single, 1 packet16, 2 stream), query (0 occluded, 1 closest hit).
void BM_AoRays(benchmark::State& state) {
    const RayMode mode = all_ray_modes()[state.range(0)];
    const bool closest = state.range(1) != 0;
    const std::vector<SceneRay>& rays = ao_rays();
    std::vector<uint8_t> blocked(rays.size());
    std::vector<SceneHit> hits(rays.size());
    for (auto _ : state) {
        if (closest) scene().intersect(rays, hits, mode);
        else scene().occluded(rays, blocked, mode);
        benchmark::ClobberMemory();
    }
    int64_t open = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) open += closest ? !hits[i].hit() : !blocked[i];
    state.counters["rays/s"] = benchmark::Counter(double(rays.size()) * state.iterations(), benchmark::Counter::kIsRate);
    state.counters["open"] = double(open) / double(rays.size());
    state.SetLabel(std::string(to_string(mode)) + (closest ? " rtcIntersect (closest hit)" : " rtcOccluded"));
}
BENCHMARK(BM_AoRays)->ArgsProduct({{0, 1, 2}, {0, 1}})->Unit(benchmark::kMillisecond)->UseRealTime();

// The bake's whole occlusion step: ray generation, queries, accumulation.
void BM_AoRaysBakePass(benchmark::State& state) {
    OcclusionParams p;
    p.rays = kRays;
    p.distance = kReach;
    p.mode = all_ray_modes()[state.range(0)];
    std::vector<OcclusionResult> out(samples().size());
    SecondaryScratch scratch;
    int64_t cast = 0;
    for (auto _ : state) cast += cast_occlusion_rays(scene(), samples(), p, out, scratch);
    state.counters["rays/s"] = benchmark::Counter(double(cast), benchmark::Counter::kIsRate);
    state.SetLabel(std::string(to_string(p.mode)));
}
BENCHMARK(BM_AoRaysBakePass)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
