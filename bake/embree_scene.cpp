#include <fmt/format.h>

#include "bake/embree_scene.h"

#include "core/error.h"
#include "core/parallel.h"

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <array>
#include <atomic>
#include <cstring>
#include <mutex>
#include <string>

namespace relief {

std::string_view to_string(BvhQuality q) {
    switch (q) {
        case BvhQuality::Low: return "low";
        case BvhQuality::Medium: return "medium";
        case BvhQuality::High: return "high";
    }
    return "?";
}
std::optional<BvhQuality> parse_bvh_quality(std::string_view s) {
    for (BvhQuality q : {BvhQuality::Low, BvhQuality::Medium, BvhQuality::High})
        if (to_string(q) == s) return q;
    return std::nullopt;
}

std::string_view to_string(RayMode m) {
    switch (m) {
        case RayMode::Single: return "single";
        case RayMode::Packet16: return "packet16";
        case RayMode::Stream: return "stream";
    }
    return "?";
}
std::optional<RayMode> parse_ray_mode(std::string_view s) {
    for (RayMode m : all_ray_modes())
        if (to_string(m) == s) return m;
    return std::nullopt;
}
std::vector<RayMode> all_ray_modes() { return {RayMode::Single, RayMode::Packet16, RayMode::Stream}; }

namespace {

// Records the first error Embree reports; the error callback may run on any thread.
struct ErrorSink {
    std::mutex mutex;
    std::atomic<bool> has_error{false};
    std::string message;
};

void on_embree_error(void* user, RTCError code, const char* str) {
    auto* sink = static_cast<ErrorSink*>(user);
    std::lock_guard<std::mutex> lock(sink->mutex);
    if (sink->has_error.load()) return;
    sink->message = fmt::format("Embree error {}: {}", static_cast<int>(code), str ? str : "(no message)");
    sink->has_error.store(true);
}

// Context filter (RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION) that rejects back faces. Embree's
// Ng for a triangle (v0, v1, v2) is cross(v1 - v0, v2 - v0), the counter-clockwise normal
// (checked by the EmbreeScene test), so a back face has dot(Ng, dir) > 0.
void reject_backfaces(const RTCFilterFunctionNArguments* args) {
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        const float d = RTCHitN_Ng_x(args->hit, args->N, i) * RTCRayN_dir_x(args->ray, args->N, i) +
                        RTCHitN_Ng_y(args->hit, args->N, i) * RTCRayN_dir_y(args->ray, args->N, i) +
                        RTCHitN_Ng_z(args->hit, args->N, i) * RTCRayN_dir_z(args->ray, args->N, i);
        if (d > 0.0f) args->valid[i] = 0;
    }
}

// The intersect context with the labels of matching by name: Embree hands the filter the
// context pointer it was given, so the labels travel in a struct that begins with it. Ray
// ids are the rays' indices in the intersect() call.
struct LabelledContext {
    RTCIntersectContext ctx;
    const RayLabels* labels;
    bool cull_backfaces;
};

void filter_labelled(const RTCFilterFunctionNArguments* args) {
    const auto* lc = reinterpret_cast<const LabelledContext*>(args->context);
    if (lc->cull_backfaces) reject_backfaces(args);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        const unsigned ray = RTCRayN_id(args->ray, args->N, i);
        const unsigned prim = RTCHitN_primID(args->hit, args->N, i);
        if (lc->labels->triangle_label[prim] != lc->labels->ray_label[ray]) args->valid[i] = 0;
    }
}

// Embree asks for flush-to-zero / denormals-are-zero on every tracing thread; set it for
// the duration of one intersect() call and restore the caller's mode afterwards.
class ScopedFtz {
public:
    ScopedFtz() : m_saved(_mm_getcsr()) {
        _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
        _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    }
    ~ScopedFtz() { _mm_setcsr(m_saved); }
    ScopedFtz(const ScopedFtz&) = delete;
    ScopedFtz& operator=(const ScopedFtz&) = delete;

private:
    unsigned m_saved;
};

inline void to_rtc(const SceneRay& r, RTCRayHit& rh, unsigned id = 0) {
    rh.ray.org_x = r.org.x;
    rh.ray.org_y = r.org.y;
    rh.ray.org_z = r.org.z;
    rh.ray.tnear = r.tnear;
    rh.ray.dir_x = r.dir.x;
    rh.ray.dir_y = r.dir.y;
    rh.ray.dir_z = r.dir.z;
    rh.ray.time = 0.0f;
    rh.ray.tfar = r.tfar;
    rh.ray.mask = 0xffffffffu;
    rh.ray.id = id;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
}

inline SceneHit from_rtc(const RTCRayHit& rh) {
    SceneHit h;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
    h.prim = rh.hit.primID;
    h.t = rh.ray.tfar;
    h.u = rh.hit.u;
    h.v = rh.hit.v;
    h.ng = Vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
    return h;
}

}  // namespace

struct EmbreeScene::Impl {
    ErrorSink errors;
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::size_t triangles = 0;
    bool packet16 = false;
    std::string name;

    ~Impl() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }
    void check(const char* what) const {
        if (!errors.has_error.load()) return;
        throw Error(fmt::format("{}: {} failed: {}", name, what, errors.message), ErrorKind::Internal);
    }
};

EmbreeScene::EmbreeScene(const Mesh& mesh, const SceneOptions& options) : m_impl(std::make_unique<Impl>()) {
    Impl& s = *m_impl;
    s.name = mesh.name.empty() ? std::string("high poly") : mesh.name;
    if (mesh.triangles.empty()) throw Error(s.name + ": no triangles to build a ray-tracing scene from");
    if (mesh.positions.size() >= (1ull << 32) || mesh.triangles.size() >= (1ull << 32) - 1)
        throw Error(s.name + ": too many vertices or triangles for a ray-tracing scene");

    // threads=N is Embree's process-wide TBB limit; leave it unset for "all cores".
    std::string config;
    if (options.nthreads > 0 && options.nthreads < thread_count(0))
        config = fmt::format("threads={}", options.nthreads);
    s.device = rtcNewDevice(config.empty() ? nullptr : config.c_str());
    if (!s.device)
        throw Error(fmt::format("{}: cannot create an Embree device (error {})", s.name,
                                static_cast<int>(rtcGetDeviceError(nullptr))),
                    ErrorKind::Internal);
    rtcSetDeviceErrorFunction(s.device, on_embree_error, &s.errors);
    s.packet16 = rtcGetDeviceProperty(s.device, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED) != 0;

    s.scene = rtcNewScene(s.device);
    s.check("rtcNewScene");
    int flags = RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION;
    if (options.robust) flags |= RTC_SCENE_FLAG_ROBUST;
    rtcSetSceneFlags(s.scene, static_cast<RTCSceneFlags>(flags));
    const RTCBuildQuality quality = options.quality == BvhQuality::Low    ? RTC_BUILD_QUALITY_LOW
                                    : options.quality == BvhQuality::High ? RTC_BUILD_QUALITY_HIGH
                                                                          : RTC_BUILD_QUALITY_MEDIUM;
    rtcSetSceneBuildQuality(s.scene, quality);

    RTCGeometry geom = rtcNewGeometry(s.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    s.check("rtcNewGeometry");
    rtcSetGeometryBuildQuality(geom, quality);
    // Embree-owned buffers: they come padded for its 16-byte vector loads.
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), mesh.positions.size()));
    auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                               3 * sizeof(uint32_t), mesh.triangles.size()));
    if (!v || !idx) {
        rtcReleaseGeometry(geom);
        s.check("rtcSetNewGeometryBuffer");
        throw Error(s.name + ": Embree could not allocate the geometry buffers", ErrorKind::Internal);
    }
    static_assert(sizeof(Vec3) == 3 * sizeof(float) && sizeof(Tri) == 3 * sizeof(uint32_t));
    std::memcpy(v, mesh.positions.data(), mesh.positions.size() * sizeof(Vec3));
    std::memcpy(idx, mesh.triangles.data(), mesh.triangles.size() * sizeof(Tri));
    rtcCommitGeometry(geom);
    rtcAttachGeometry(s.scene, geom);
    rtcReleaseGeometry(geom);
    s.check("building the geometry");
    rtcCommitScene(s.scene);
    s.check("rtcCommitScene (BVH build)");
    s.triangles = mesh.triangles.size();
}

EmbreeScene::~EmbreeScene() = default;
EmbreeScene::EmbreeScene(EmbreeScene&&) noexcept = default;
EmbreeScene& EmbreeScene::operator=(EmbreeScene&&) noexcept = default;

std::size_t EmbreeScene::triangle_count() const { return m_impl->triangles; }
bool EmbreeScene::native_packet16() const { return m_impl->packet16; }
void EmbreeScene::check_errors(const char* what) const { m_impl->check(what); }

void EmbreeScene::intersect(std::span<const SceneRay> rays, std::span<SceneHit> hits, RayMode mode,
                            bool cull_backfaces, const RayLabels* labels) const {
    if (rays.size() != hits.size())
        throw Error("EmbreeScene::intersect: rays and hits differ in size", ErrorKind::Internal);
    if (labels && (labels->ray_label.size() != rays.size() || !labels->triangle_label))
        throw Error("EmbreeScene::intersect: one label per ray and per triangle needed", ErrorKind::Internal);
    const Impl& s = *m_impl;
    ScopedFtz ftz;
    LabelledContext lctx;
    RTCIntersectContext& ctx = lctx.ctx;
    rtcInitIntersectContext(&ctx);
    lctx.labels = labels;
    lctx.cull_backfaces = cull_backfaces;
    if (labels) ctx.filter = filter_labelled;
    else if (cull_backfaces) ctx.filter = reject_backfaces;
    const std::size_t n = rays.size();

    if (mode == RayMode::Single) {
        RTCRayHit rh;
        for (std::size_t i = 0; i < n; ++i) {
            to_rtc(rays[i], rh, static_cast<unsigned>(i));
            rtcIntersect1(s.scene, &ctx, &rh);
            hits[i] = from_rtc(rh);
        }
        return;
    }
    if (mode == RayMode::Stream) {  // (no COHERENT flag: see the packet case below)
        constexpr std::size_t kChunk = 256;
        std::array<RTCRayHit, kChunk> buf;
        for (std::size_t b = 0; b < n; b += kChunk) {
            const std::size_t m = std::min(kChunk, n - b);
            for (std::size_t i = 0; i < m; ++i) to_rtc(rays[b + i], buf[i], static_cast<unsigned>(b + i));
            rtcIntersect1M(s.scene, &ctx, buf.data(), static_cast<unsigned>(m), sizeof(RTCRayHit));
            for (std::size_t i = 0; i < m; ++i) hits[b + i] = from_rtc(buf[i]);
        }
        return;
    }
    // Packets: 16 wide with AVX-512, otherwise 8 wide. The context keeps Embree's default
    // INCOHERENT flag: with RTC_INTERSECT_CONTEXT_FLAG_COHERENT, Embree 3.13.5 (Debian 12)
    // misses hits in robust scenes (419 of 65,117 texel rays through the torus asset at
    // 256^2; the RayBake tests catch it), and bake rays are coherent anyway.
    auto run_packets = [&](auto& pk, auto intersect_fn, std::size_t width) {
        alignas(64) int valid[16];
        for (std::size_t b = 0; b < n; b += width) {
            const std::size_t m = std::min(width, n - b);
            for (std::size_t i = 0; i < width; ++i) {
                valid[i] = i < m ? -1 : 0;
                const SceneRay& r = rays[b + (i < m ? i : 0)];
                pk.ray.org_x[i] = r.org.x;
                pk.ray.org_y[i] = r.org.y;
                pk.ray.org_z[i] = r.org.z;
                pk.ray.tnear[i] = r.tnear;
                pk.ray.dir_x[i] = r.dir.x;
                pk.ray.dir_y[i] = r.dir.y;
                pk.ray.dir_z[i] = r.dir.z;
                pk.ray.time[i] = 0.0f;
                pk.ray.tfar[i] = r.tfar;
                pk.ray.mask[i] = 0xffffffffu;
                pk.ray.id[i] = static_cast<unsigned>(b + (i < m ? i : 0));
                pk.ray.flags[i] = 0;
                pk.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
            }
            intersect_fn(valid, s.scene, &ctx, &pk);
            for (std::size_t i = 0; i < m; ++i) {
                SceneHit h;
                if (pk.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID) {
                    h.prim = pk.hit.primID[i];
                    h.t = pk.ray.tfar[i];
                    h.u = pk.hit.u[i];
                    h.v = pk.hit.v[i];
                    h.ng = Vec3(pk.hit.Ng_x[i], pk.hit.Ng_y[i], pk.hit.Ng_z[i]);
                }
                hits[b + i] = h;
            }
        }
    };
    if (s.packet16) {
        alignas(64) RTCRayHit16 pk;
        run_packets(pk, rtcIntersect16, 16);
    } else {
        alignas(32) RTCRayHit8 pk;
        run_packets(pk, rtcIntersect8, 8);
    }
}


void EmbreeScene::occluded(std::span<const SceneRay> rays, std::span<uint8_t> blocked, RayMode mode,
                           bool cull_backfaces) const {
    if (rays.size() != blocked.size())
        throw Error("EmbreeScene::occluded: rays and results differ in size", ErrorKind::Internal);
    const Impl& s = *m_impl;
    ScopedFtz ftz;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    if (cull_backfaces) ctx.filter = reject_backfaces;
    const std::size_t n = rays.size();
    // Embree marks an occluded ray by setting its tfar to -infinity.
    if (mode == RayMode::Single) {
        RTCRayHit rh;
        for (std::size_t i = 0; i < n; ++i) {
            to_rtc(rays[i], rh);
            rtcOccluded1(s.scene, &ctx, &rh.ray);
            blocked[i] = rh.ray.tfar < 0.0f ? 1 : 0;
        }
        return;
    }
    if (mode == RayMode::Stream) {
        constexpr std::size_t kChunk = 256;
        std::array<RTCRay, kChunk> buf;
        RTCRayHit rh;
        for (std::size_t b = 0; b < n; b += kChunk) {
            const std::size_t m = std::min(kChunk, n - b);
            for (std::size_t i = 0; i < m; ++i) {
                to_rtc(rays[b + i], rh);
                buf[i] = rh.ray;
            }
            rtcOccluded1M(s.scene, &ctx, buf.data(), static_cast<unsigned>(m), sizeof(RTCRay));
            for (std::size_t i = 0; i < m; ++i) blocked[b + i] = buf[i].tfar < 0.0f ? 1 : 0;
        }
        return;
    }
    // Packets, 16 or 8 wide as in intersect() (and for the same reason without the
    // COHERENT flag).
    auto run_packets = [&](auto& pk, auto occluded_fn, std::size_t width) {
        alignas(64) int valid[16];
        for (std::size_t b = 0; b < n; b += width) {
            const std::size_t m = std::min(width, n - b);
            for (std::size_t i = 0; i < width; ++i) {
                valid[i] = i < m ? -1 : 0;
                const SceneRay& r = rays[b + (i < m ? i : 0)];
                pk.org_x[i] = r.org.x;
                pk.org_y[i] = r.org.y;
                pk.org_z[i] = r.org.z;
                pk.tnear[i] = r.tnear;
                pk.dir_x[i] = r.dir.x;
                pk.dir_y[i] = r.dir.y;
                pk.dir_z[i] = r.dir.z;
                pk.time[i] = 0.0f;
                pk.tfar[i] = r.tfar;
                pk.mask[i] = 0xffffffffu;
                pk.id[i] = static_cast<unsigned>(i);
                pk.flags[i] = 0;
            }
            occluded_fn(valid, s.scene, &ctx, &pk);
            for (std::size_t i = 0; i < m; ++i) blocked[b + i] = pk.tfar[i] < 0.0f ? 1 : 0;
        }
    };
    if (s.packet16) {
        alignas(64) RTCRay16 pk;
        run_packets(pk, rtcOccluded16, 16);
    } else {
        alignas(32) RTCRay8 pk;
        run_packets(pk, rtcOccluded8, 8);
    }
}

}  // namespace relief
