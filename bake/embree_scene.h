#pragma once
// A move-only owner of an Embree 3 device and a triangle scene built from flat arrays, for
// casting bake rays at a high poly. Embree's headers stay in embree_scene.cpp; this header
// speaks in the project's types. Every Embree error is recorded by the device's error
// callback and turned into relief::Error (kind Internal) naming the call that failed.
#include "core/math.h"
#include "mesh/mesh.h"

#include <cstdint>
#include <memory>
#include <span>
#include <optional>
#include <string_view>
#include <vector>

namespace relief {

/// BVH build quality (Embree's RTC_BUILD_QUALITY_*). Medium is Embree's default binned SAH
/// builder; High adds spatial splits (slower build, faster traversal for long thin
/// triangles); Low is a Morton builder for quick previews.
enum class BvhQuality { Low, Medium, High };
std::string_view to_string(BvhQuality q);
std::optional<BvhQuality> parse_bvh_quality(std::string_view s);

/// How a batch of rays is handed to Embree. One family so the benchmark compares them.
///   single    rtcIntersect1 per ray (reference)
///   packet16  rtcIntersect16 on consecutive groups of 16 rays (8 where AVX-512 is missing)
///   stream    rtcIntersect1M over the batch in chunks of 256 rays
enum class RayMode { Single, Packet16, Stream };
std::string_view to_string(RayMode m);
std::optional<RayMode> parse_ray_mode(std::string_view s);
std::vector<RayMode> all_ray_modes();

/// One ray segment: points org + t dir for t in [tnear, tfar]. dir need not be unit; t is
/// in units of |dir|.
struct SceneRay {
    Vec3 org;
    float tnear = 0.0f;
    Vec3 dir;
    float tfar = 0.0f;
};

constexpr uint32_t kNoHit = 0xffffffffu;

/// Closest hit along a segment: triangle index (kNoHit on a miss), distance, Embree's
/// barycentrics (u weights corner 1, v corner 2) and its geometric normal, unnormalized
/// cross(v1 - v0, v2 - v0) (the counter-clockwise side).
struct SceneHit {
    uint32_t prim = kNoHit;
    float t = 0.0f;
    float u = 0.0f, v = 0.0f;
    Vec3 ng{0.0f};
    bool hit() const { return prim != kNoHit; }
};

/// Restricts which triangles each ray may hit: ray i hits only triangles t with
/// triangle_label[t] == ray_label[i] (the parts of matching by name, mesh/match_names.h).
/// Both arrays outlive the intersect() call; ray_label has one entry per ray of the call.
struct RayLabels {
    const uint32_t* triangle_label = nullptr;  ///< one per scene triangle
    std::span<const uint32_t> ray_label;
};

struct SceneOptions {
    BvhQuality quality = BvhQuality::Medium;
    /// RTC_SCENE_FLAG_ROBUST: watertight traversal and intersection (no ray slips through a
    /// shared edge or vertex). Costs a few percent; baking needs it.
    bool robust = true;
    /// Threads Embree's builder may use: 0 = no limit. A positive value installs Embree's
    /// process-wide TBB limit ("threads=N") for the device's lifetime.
    int nthreads = 0;
};

class EmbreeScene {
public:
    /// Builds the BVH over mesh.positions / mesh.triangles (copied into Embree's buffers,
    /// so the mesh may be destroyed afterwards). Throws relief::Error naming `mesh.name` if Embree fails.
    EmbreeScene(const Mesh& mesh, const SceneOptions& options = {});
    ~EmbreeScene();
    EmbreeScene(EmbreeScene&&) noexcept;
    EmbreeScene& operator=(EmbreeScene&&) noexcept;
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    /// Closest hit of each ray (hits.size() must equal rays.size()). Thread-safe: any
    /// number of threads may call it at once. `cull_backfaces` ignores triangles whose
    /// counter-clockwise face normal points along the ray (dot(n, dir) > 0).
    /// `labels`, when given, restricts each ray to the triangles of its label.
    void intersect(std::span<const SceneRay> rays, std::span<SceneHit> hits, RayMode mode = RayMode::Packet16,
                   bool cull_backfaces = false, const RayLabels* labels = nullptr) const;

    /// Whether each ray's segment meets any triangle (blocked[i] = 1) or none (0): Embree's
    /// occlusion queries (rtcOccluded1 / 8 / 16 / 1M by `mode`), which stop at the first
    /// triangle found instead of searching for the closest, for ambient occlusion and
    /// thickness rays. blocked.size() must equal rays.size(). Thread-safe like intersect();
    /// `cull_backfaces` ignores back faces as there.
    void occluded(std::span<const SceneRay> rays, std::span<uint8_t> blocked, RayMode mode = RayMode::Packet16,
                  bool cull_backfaces = false) const;

    /// Throws relief::Error if Embree reported an error since the last call (errors inside
    /// intersect() and occluded() cannot throw through Embree; they are recorded and
    /// surfaced here).
    void check_errors(const char* what) const;

    std::size_t triangle_count() const;
    /// Whether this Embree build has native 16-wide packets (AVX-512).
    bool native_packet16() const;

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace relief
