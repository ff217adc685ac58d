#include <fmt/format.h>

#include "bake/ray_bake.h"

#include "bake/padding.h"
#include "bake/pn_patch.h"
#include "bake/smooth_triangles.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/raster.h"
#include "mesh/mean_curvature.h"
#include "mesh/match_names.h"
#include "mesh/tangent_frames.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>

namespace relief {

std::string_view to_string(HitRefinement r) {
    switch (r) {
        case HitRefinement::Flat: return "flat";
        case HitRefinement::PN: return "pn";
        case HitRefinement::PNQuadratic: return "pn-quadratic";
        case HitRefinement::Auto: return "auto";
    }
    return "?";
}
std::optional<HitRefinement> parse_hit_refinement(std::string_view s) {
    for (HitRefinement r : all_hit_refinements())
        if (to_string(r) == s) return r;
    return std::nullopt;
}
std::vector<HitRefinement> all_hit_refinements() {
    return {HitRefinement::Flat, HitRefinement::PN, HitRefinement::PNQuadratic, HitRefinement::Auto};
}

RayDistances default_ray_distances(const Mesh& low, const Mesh& high) {
    const Bounds3 lb = low.bounds(), hb = high.bounds();
    double excess = 0.0;
    if (!lb.empty() && !hb.empty())
        for (int a = 0; a < 3; ++a)
            excess = std::max({excess, double(hb.hi[a]) - lb.hi[a], double(lb.lo[a]) - hb.lo[a]});
    // The overhang term is capped at a quarter of the diagonal: a high poly far away from the
    // low poly is a mistake to report (bake_from_high does), not a reason for rays that long.
    const double diag = lb.diagonal();
    const double d = std::max(0.02 * diag, std::min(1.25 * excess, 0.25 * diag));
    return {d, d};
}

namespace {

constexpr int kTile = 16;  // texels per tile side: the unit of parallel work

inline double cross2(const DVec2& a, const DVec2& b) { return a.x * b.y - a.y * b.x; }

// Everything a sample needs from its low-poly triangle, prepared once.
struct LowTri {
    std::array<DVec3, 3> p;  // positions
    std::array<DVec3, 3> c;  // cage positions (cage mesh only)
    std::array<DVec3, 3> n;  // unit vertex normals (the MikkTSpace frame interpolates these linearly)
    std::array<DVec3, 3> t;  // MikkTSpace corner tangents (xyz)
    double sign = 1.0;       // MikkTSpace bitangent sign
    NormalPatch patch;       // the selected interpolation, for ray directions and the normal-only frame
    std::array<DVec2, 3> uv; // corners in sample-pixel space (x right, y down)
    double inv_area = 0.0;   // 1 / cross2(uv1 - uv0, uv2 - uv0); 0 for a degenerate UV triangle
    DVec3 face_n{0, 0, 1};   // unit face normal (fallback where the interpolated normal vanishes)
};

// Barycentric weights of q in the (unsnapped) UV triangle, in double.
inline DVec3 barycentric(const LowTri& lt, const DVec2& q) {
    const DVec2 e1 = lt.uv[1] - lt.uv[0], e2 = lt.uv[2] - lt.uv[0], d = q - lt.uv[0];
    const double c1 = cross2(d, e2) * lt.inv_area;
    const double c2 = cross2(e1, d) * lt.inv_area;
    return DVec3(1.0 - c1 - c2, c1, c2);
}

inline DVec3 mix3(const std::array<DVec3, 3>& v, const DVec3& c) { return c.x * v[0] + c.y * v[1] + c.z * v[2]; }

// Tangent-space coordinates of object-space direction `n` in the MikkTSpace frame at
// barycentrics c: solves [T B N] v = n with the shader's unnormalized T, N and
// B = sign cross(N, T), so that normalize(T v.x + B v.y + N v.z) == n exactly.
// True when [T B N] is invertible enough to be used as is.
inline bool mikk_frame_regular(const DVec3& T, const DVec3& B, const DVec3& N) {
    const double det = glm::dot(T, glm::cross(B, N));
    return std::abs(det) > 1e-12 * glm::length(T) * glm::length(B) * glm::length(N) && std::abs(det) > 1e-300;
}

// Gram-Schmidt frame around N for a degenerate MikkTSpace frame (zero tangent): t, b, n.
std::array<DVec3, 3> fallback_frame(const LowTri& lt, const DVec3& N, const DVec3& T) {
    const DVec3 nn = glm::length(N) > 0 ? glm::normalize(N) : DVec3(0, 0, 1);
    DVec3 tt = T - glm::dot(T, nn) * nn;
    if (!(glm::length(tt) > 1e-12)) tt = std::abs(nn.x) < 0.9 ? DVec3(1, 0, 0) : DVec3(0, 1, 0);
    tt = glm::normalize(tt - glm::dot(tt, nn) * nn);
    return {tt, lt.sign * glm::cross(nn, tt), nn};
}

DVec3 mikk_local(const LowTri& lt, const DVec3& c, const DVec3& n) {
    const DVec3 N = mix3(lt.n, c), T = mix3(lt.t, c);
    const DVec3 B = lt.sign * glm::cross(N, T);
    const double det = glm::dot(T, glm::cross(B, N));
    if (mikk_frame_regular(T, B, N)) {
        // Rows of the inverse are the cross products of the other two columns.
        // (v / det, normalized: only det's sign matters.)
        const DVec3 v(glm::dot(n, glm::cross(B, N)), glm::dot(n, glm::cross(N, T)), glm::dot(n, glm::cross(T, B)));
        return glm::normalize(det > 0.0 ? v : -v);
    }
    // Degenerate frame (zero tangent): fall back to a Gram-Schmidt frame around N.
    const std::array<DVec3, 3> f = fallback_frame(lt, N, T);
    return DVec3(glm::dot(n, f[0]), glm::dot(n, f[1]), glm::dot(n, f[2]));
}

// The other direction, what a MikkTSpace shader computes: normalize(v.x T + v.y B + v.z N)
// at barycentrics c, with the same frame (and the same degenerate-frame fallback) as
// mikk_local, so mikk_local(lt, c, mikk_world(lt, c, v)) == normalize(v).
DVec3 mikk_world(const LowTri& lt, const DVec3& c, const DVec3& v) {
    const DVec3 N = mix3(lt.n, c), T = mix3(lt.t, c);
    const DVec3 B = lt.sign * glm::cross(N, T);
    DVec3 w;
    if (mikk_frame_regular(T, B, N)) {
        w = v.x * T + v.y * B + v.z * N;
    } else {
        const std::array<DVec3, 3> f = fallback_frame(lt, N, T);
        w = v.x * f[0] + v.y * f[1] + v.z * f[2];
    }
    const double l = glm::length(w);
    return l > 0.0 && std::isfinite(l) ? w / l : DVec3(0, 0, 1);
}

// Ray / triangle distance and barycentrics in double (Moller-Trumbore without culling),
// so a hit is evaluated from the project's own arrays, not Embree's float u, v.
bool intersect_triangle(const DVec3& o, const DVec3& d, const DVec3& p0, const DVec3& p1, const DVec3& p2,
                        DVec3& out /* (t, c1, c2) */) {
    const DVec3 e1 = p1 - p0, e2 = p2 - p0;
    const DVec3 pv = glm::cross(d, e2);
    const double det = glm::dot(e1, pv);
    if (!(std::abs(det) > 1e-300)) return false;
    const double inv = 1.0 / det;
    const DVec3 tv = o - p0;
    const double u = glm::dot(tv, pv) * inv;
    const DVec3 qv = glm::cross(tv, e1);
    const double v = glm::dot(d, qv) * inv;
    out = DVec3(glm::dot(e2, qv) * inv, u, v);
    return std::isfinite(out.x);
}

struct SampleRef {
    int32_t tri;
    int32_t texel;  // tile-local texel index
    DVec3 bary;
    DVec3 n;        // normalized interpolated low normal (ray direction is -n for the auto-cage)
    double l0;      // distance from ray origin to the low-poly surface point along the ray
    int32_t sub;    // sample index within the texel, j * N + i (seeds its secondary rays)
};

struct TileCounters {
    int64_t covered = 0, missed = 0, samples = 0, rays = 0, misses = 0, backface = 0, overlap = 0, fallbacks = 0;
    int64_t ao_rays = 0, thickness_rays = 0;
    int64_t wrong_part = 0, unmatched = 0;
    void add(const TileCounters& o) {
        covered += o.covered; missed += o.missed; samples += o.samples; rays += o.rays;
        misses += o.misses; backface += o.backface; overlap += o.overlap; fallbacks += o.fallbacks;
        ao_rays += o.ao_rays; thickness_rays += o.thickness_rays;
        wrong_part += o.wrong_part; unmatched += o.unmatched;
    }
};


// The low poly's UV layout on a bake's sample grid (W N x H N samples): its triangles
// prepared once and binned into kTile x kTile-texel tiles by their UV boxes. Both bakes
// (bake_from_high, bake_from_uv_normals) cover exactly the same samples through it.
struct UvLayout {
    int W = 0, H = 0, N = 1;  // map size, samples per texel side
    int tiles_x = 0, tiles_y = 0;
    int64_t ntiles = 0;
    std::vector<LowTri> tris;
    std::vector<uint32_t> bin_start;  // ntiles + 1 offsets into bins
    std::vector<uint32_t> bins;       // per tile, the triangles touching it, in index order
    // Linear and PN patches return unit normals (normal_interpolation.h); the others do not.
    bool unit_patch = true;
};

// `mikktspace`: also fill LowTri::t and ::sign from compute_mikktspace_tangents.
UvLayout prepare_uv_layout(const Mesh& low, const Mesh* cage, const BakeSettings& s, bool mikktspace) {
    UvLayout L;
    L.W = s.width;
    L.H = s.height;
    L.N = s.samples;
    const int W = L.W, H = L.H, N = L.N;
    const int SW = W * N, SH = H * N;  // sample-grid size
    L.unit_patch = s.low_normals == NormalInterpolation::Linear || s.low_normals == NormalInterpolation::PNTriangle;

    // ---- per-triangle preparation --------------------------------------------------
    std::vector<Tangent> tangents;
    if (mikktspace) tangents = mesh_tangents(low);
    const std::size_t nt = low.triangles.size();
    L.tris.resize(nt);
    std::vector<LowTri>& tris = L.tris;
    parallel_for(0, static_cast<int64_t>(nt), 256, [&](int64_t b, int64_t e) {
        for (int64_t t = b; t < e; ++t) {
            LowTri& lt = tris[t];
            std::array<Vec3, 3> fp, fn;
            for (int k = 0; k < 3; ++k) {
                fp[k] = low.position(t, k);
                fn[k] = low.normal(t, k);
                lt.p[k] = DVec3(fp[k]);
                lt.n[k] = DVec3(fn[k]);
                if (cage) lt.c[k] = DVec3(cage->position(t, k));
                if (!tangents.empty()) lt.t[k] = DVec3(Vec3(tangents[3 * t + k]));
                lt.uv[k] = uv_to_pixel(low.uv(t, k), SW, SH);
            }
            if (!tangents.empty()) lt.sign = tangents[3 * t].w < 0.0f ? -1.0 : 1.0;
            lt.patch = make_normal_patch(s.low_normals, fn, fp);
            const DVec3 fa = glm::cross(lt.p[1] - lt.p[0], lt.p[2] - lt.p[0]);
            if (glm::length(fa) > 0.0) lt.face_n = glm::normalize(fa);
            const double a = cross2(lt.uv[1] - lt.uv[0], lt.uv[2] - lt.uv[0]);
            lt.inv_area = a != 0.0 ? 1.0 / a : 0.0;
        }
    }, s.nthreads);

    // ---- bin triangles into tiles by their UV bounding boxes --------------------------
    const int tiles_x = (W + kTile - 1) / kTile, tiles_y = (H + kTile - 1) / kTile;
    const int64_t ntiles = int64_t(tiles_x) * tiles_y;
    L.tiles_x = tiles_x;
    L.tiles_y = tiles_y;
    L.ntiles = ntiles;
    std::vector<uint32_t>& bin_start = L.bin_start;
    std::vector<uint32_t>& bins = L.bins;
    bin_start.assign(ntiles + 1, 0);
    auto tile_range = [&](const LowTri& lt, int& x0, int& x1, int& y0, int& y1) {
        double lx = lt.uv[0].x, hx = lx, ly = lt.uv[0].y, hy = ly;
        for (int k = 1; k < 3; ++k) {
            lx = std::min(lx, lt.uv[k].x); hx = std::max(hx, lt.uv[k].x);
            ly = std::min(ly, lt.uv[k].y); hy = std::max(hy, lt.uv[k].y);
        }
        const double ts = double(kTile) * N;  // tile side in samples
        if (!(std::isfinite(lx) && std::isfinite(hx) && std::isfinite(ly) && std::isfinite(hy)) || lt.inv_area == 0.0 ||
            hx < 0 || hy < 0 || lx > SW || ly > SH) {
            x0 = 1; x1 = 0; y0 = 1; y1 = 0;
            return;
        }
        x0 = std::max(0, int(std::floor((lx - 1) / ts)));
        x1 = std::min(tiles_x - 1, int(std::floor((hx + 1) / ts)));
        y0 = std::max(0, int(std::floor((ly - 1) / ts)));
        y1 = std::min(tiles_y - 1, int(std::floor((hy + 1) / ts)));
    };
    std::vector<uint32_t> count(ntiles, 0);
    for (std::size_t t = 0; t < nt; ++t) {
        int x0, x1, y0, y1;
        tile_range(tris[t], x0, x1, y0, y1);
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) ++count[int64_t(y) * tiles_x + x];
    }
    for (int64_t i = 0; i < ntiles; ++i) bin_start[i + 1] = bin_start[i] + count[i];
    bins.resize(bin_start[ntiles]);
    std::vector<uint32_t> fill(bin_start.begin(), bin_start.end() - 1);
    for (std::size_t t = 0; t < nt; ++t) {  // ascending t: each bin lists triangles in index order
        int x0, x1, y0, y1;
        tile_range(tris[t], x0, x1, y0, y1);
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) bins[fill[int64_t(y) * tiles_x + x]++] = static_cast<uint32_t>(t);
    }
    return L;
}

// One tile of the layout: position, size in texels, origin in samples.
struct TileExtent {
    int tx = 0, ty = 0, tw = 0, th = 0;
    DVec2 origin{0, 0};
};

// Rasterizes the triangles of `tile` (top-left rule) into `owner` (row stride kTile * N
// samples, resized as needed): the lowest-numbered triangle covering each sample, or -1.
// Samples claimed by a further triangle are added to `overlap`.
TileExtent rasterize_tile(const UvLayout& L, int64_t tile, std::vector<int32_t>& owner, int64_t& overlap) {
    const int N = L.N, TS = kTile * N;  // tile side in samples
    TileExtent e;
    e.tx = int(tile % L.tiles_x);
    e.ty = int(tile / L.tiles_x);
    e.tw = std::min(kTile, L.W - e.tx * kTile);
    e.th = std::min(kTile, L.H - e.ty * kTile);
    e.origin = DVec2(double(e.tx) * TS, double(e.ty) * TS);
    const int sw = e.tw * N, sh = e.th * N;
    owner.resize(std::size_t(TS) * TS);
    std::fill(owner.begin(), owner.end(), -1);
    for (uint32_t bi = L.bin_start[tile]; bi < L.bin_start[tile + 1]; ++bi) {
        const uint32_t t = L.bins[bi];
        const LowTri& lt = L.tris[t];
        // Shifting by a whole number of samples keeps the rasterizer's snapping exact,
        // so coverage is the same as rasterizing the whole map at once.
        rasterize_triangle(lt.uv[0] - e.origin, lt.uv[1] - e.origin, lt.uv[2] - e.origin, sw, sh,
                           [&](int x, int y, double, double, double) {
                               int32_t& o = owner[std::size_t(y) * TS + x];
                               if (o < 0) o = static_cast<int32_t>(t);
                               else ++overlap;
                           });
    }
    return e;
}

// The low poly's unit interpolated normal (BakeSettings::low_normals) at barycentrics c:
// the ray direction and the normal-only frame's normal.
DVec3 low_normal_at(const UvLayout& L, const LowTri& lt, const DVec3& c) {
    const Vec3 ni = lt.patch.eval(float(c.x), float(c.y), float(c.z));
    DVec3 n = DVec3(ni);
    if (!L.unit_patch) {  // the barycentric variants are not normalized
        const double nl = glm::length(n);
        n = nl > 0.0 && std::isfinite(nl) ? n / nl : lt.face_n;
    }
    return n;
}

// The summed tile counters as a bake's statistics (the ray counters stay 0 for a bake that
// casts none); a map no texel of which the low poly's UVs cover is an error naming the mesh.
BakeStats bake_stats(const TileCounters& total, int W, int H, std::chrono::steady_clock::time_point t_start,
                     const std::string& low_name) {
    BakeStats st;
    st.texels = int64_t(W) * H;
    st.texels_covered = total.covered;
    st.texels_missed = total.missed;
    st.samples = total.samples;
    st.rays = total.rays;
    st.sample_misses = total.misses;
    st.backface_hits = total.backface;
    st.overlap_samples = total.overlap;
    st.refine_fallbacks = total.fallbacks;
    st.ao_rays = total.ao_rays;
    st.thickness_rays = total.thickness_rays;
    st.wrong_part_hits = total.wrong_part;
    st.unmatched_samples = total.unmatched;
    st.seconds_rays = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    if (st.texels_covered == 0)
        throw Error(fmt::format("{}: no texel of the {}x{} map is covered by the low poly's UVs (are they outside "
                                "[0,1]?)", low_name, W, H));
    return st;
}

// Progress over tiles finished by any thread, reported in steps of 0.1 % and never backwards.
class TileProgress {
  public:
    TileProgress(const std::function<void(double)>& report, int64_t ntiles) : report_(report), ntiles_(ntiles) {}
    void tile_done() {
        if (!report_) return;
        const int64_t done = ++done_;
        const int permille = static_cast<int>(done * 1000 / ntiles_);
        std::lock_guard<std::mutex> lock(mutex_);
        if (permille > last_permille_) {
            last_permille_ = permille;
            report_(permille / 1000.0);
        }
    }

  private:
    const std::function<void(double)>& report_;
    int64_t ntiles_;
    std::atomic<int64_t> done_{0};
    std::mutex mutex_;
    int last_permille_ = -1;
};
}  // namespace

void check_bake_inputs(const Mesh& low, const Mesh* cage, const BakeSettings& s) {
    if (s.width < 1 || s.height < 1 || s.width > kMaxBakeSide || s.height > kMaxBakeSide)
        throw Error(fmt::format("map size {}x{} is outside 1..{} per side", s.width, s.height, kMaxBakeSide),
                    ErrorKind::Usage);
    if (s.samples < 1 || s.samples > kMaxBakeSamples)
        throw Error(fmt::format("samples {} is outside 1..{} (N x N per texel)", s.samples, kMaxBakeSamples),
                    ErrorKind::Usage);
    if (!std::isfinite(s.front_world) || !std::isfinite(s.back_world))
        throw Error("ray distances must be finite", ErrorKind::Usage);
    if ((s.want_ao || s.want_bent) && (s.ao.rays < 1 || s.ao.rays > kMaxSecondaryRays))
        throw Error(fmt::format("ambient-occlusion rays {} is outside 1..{}", s.ao.rays, kMaxSecondaryRays),
                    ErrorKind::Usage);
    if (s.want_thickness && (s.thickness.rays < 1 || s.thickness.rays > kMaxSecondaryRays))
        throw Error(fmt::format("thickness rays {} is outside 1..{}", s.thickness.rays, kMaxSecondaryRays),
                    ErrorKind::Usage);
    if (!std::isfinite(s.ao.distance) || !std::isfinite(s.thickness.distance) || s.ao.distance == 0.0 ||
        s.thickness.distance == 0.0)
        throw Error("ambient-occlusion and thickness distances must be finite and non-zero (negative: automatic)",
                    ErrorKind::Usage);
    if (!low.has_uvs()) throw Error(low.name + ": the low poly has no texture coordinates; baking needs UVs");
    if (!low.has_normals()) throw Error(low.name + ": the low poly has no normals");
    if (cage) {
        if (cage->positions.size() != low.positions.size() || cage->triangles.size() != low.triangles.size())
            throw Error(fmt::format("{}: the cage must have the low poly's topology, but it has {} vertices and {} "
                                    "triangles where {} has {} and {}",
                                    cage->name, cage->positions.size(), cage->triangles.size(), low.name,
                                    low.positions.size(), low.triangles.size()));
        for (std::size_t t = 0; t < low.triangles.size(); ++t)
            if (cage->triangles[t] != low.triangles[t])
                throw Error(fmt::format("{}: the cage must have the low poly's topology, but its triangle {} has "
                                        "vertices {} {} {} where {} has {} {} {}",
                                        cage->name, t + 1, cage->triangles[t][0] + 1, cage->triangles[t][1] + 1,
                                        cage->triangles[t][2] + 1, low.name, low.triangles[t][0] + 1,
                                        low.triangles[t][1] + 1, low.triangles[t][2] + 1));
    }
}

void check_ray_extents(const Mesh& low, const Mesh* cage, const Mesh& high, double front, double back) {
    Bounds3 scene = low.bounds();
    const Bounds3 hb = high.bounds();
    if (!hb.empty()) scene.add(hb.lo), scene.add(hb.hi);
    if (cage && !cage->bounds().empty()) scene.add(cage->bounds().lo), scene.add(cage->bounds().hi);
    const double diag = glm::length(DVec3(scene.hi) - DVec3(scene.lo));
    double extent = 0;
    for (int a = 0; a < 3; ++a) extent = std::max({extent, std::abs(double(scene.lo[a])), std::abs(double(scene.hi[a]))});
    if (!std::isfinite(diag) || !(extent + kMaxRayReachDiagonals * diag < kMaxSceneCoordinate))
        throw Error(fmt::format("{} / {}: the meshes' coordinates reach {:.6g}; ray casting needs them within +-{:.0e} "
                                "(rescale the meshes)",
                                low.name, high.name, extent, kMaxSceneCoordinate));
    if (!(diag > 1e-30))
        throw Error(fmt::format("{} / {}: the meshes' bounding box is degenerate (diagonal {:.3g}): nothing to bake",
                                low.name, high.name, diag));
    const double limit = kMaxRayReachDiagonals * diag;
    if (front > limit || back > limit)
        throw Error(fmt::format("ray distances front {:.6g} / back {:.6g} (--extrusion, --max-distance) exceed {:g} x the "
                                "scene's bounding-box diagonal ({:.6g} world units): the limit is {:.6g}. Rays that long "
                                "start outside the scene anyway and only lose float precision; give distances in the "
                                "meshes' units",
                                front, back, kMaxRayReachDiagonals, diag, limit),
                    ErrorKind::Usage);
}

BakeResult bake_from_high(const Mesh& low, const Mesh* cage, const Mesh& high, const BakeSettings& settings) {
    check_bake_inputs(low, cage, settings);
    SceneOptions so;
    so.quality = settings.bvh_quality;
    so.nthreads = settings.nthreads;
    const auto t0 = std::chrono::steady_clock::now();
    const EmbreeScene scene(high, so);
    const double bvh = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    BakeResult r = bake_from_high(low, cage, high, scene, settings);
    r.stats.seconds_bvh = bvh;
    return r;
}

BakeResult bake_from_high(const Mesh& low, const Mesh* cage, const Mesh& high, const EmbreeScene& scene,
                          const BakeSettings& s) {
    check_bake_inputs(low, cage, s);
    if (!high.has_normals()) throw Error(high.name + ": the high poly has no normals");
    if (scene.triangle_count() != high.triangles.size())
        throw Error("bake_from_high: the scene was not built from this high poly", ErrorKind::Internal);
    const auto t_start = std::chrono::steady_clock::now();

    BakeResult res;
    res.distances = default_ray_distances(low, high);
    if (s.front_world >= 0.0) res.distances.front = s.front_world;
    if (s.back_world >= 0.0) res.distances.back = s.back_world;
    const double front = res.distances.front, back = res.distances.back;
    check_ray_extents(low, cage, high, front, back);
    if (!(front + back > 0.0))
        throw Error("the ray segment is empty: front and back distances are both 0", ErrorKind::Usage);

    {  // A high poly whose box is out of reach of every ray cannot be baked from.
        const Bounds3 lb = low.bounds(), hb = high.bounds();
        const double reach = std::max(front, back) + (cage ? double(cage->bounds().diagonal()) : 0.0);
        bool apart = false;
        for (int a = 0; a < 3; ++a)
            apart |= hb.lo[a] > lb.hi[a] + reach || hb.hi[a] < lb.lo[a] - reach;
        if (apart)
            throw Error(fmt::format("{}: the high poly misses the low poly entirely: its bounding box is more than the "
                                    "ray reach ({:.6g} world units) away from {}'s. Check that both meshes are in the "
                                    "same place and scale.",
                                    high.name, std::max(front, back), low.name));
    }
    const int W = s.width, H = s.height, N = s.samples;

    // ---- secondary rays and per-hit fields (docs/maps.md) ------------------------------
    const Bounds3 high_box = high.bounds();
    const double high_diag = high_box.diagonal();
    const bool want_occlusion = s.want_ao || s.want_bent;
    const bool want_secondary = want_occlusion || s.want_thickness;
    OcclusionParams occ_params;
    ThicknessParams thick_params;
    if (want_occlusion) {
        res.ao_distance = s.ao.distance > 0.0 ? s.ao.distance : kDefaultAoDistanceFraction * high_diag;
        if (!(res.ao_distance > 0.0) || !std::isfinite(res.ao_distance))
            throw Error(fmt::format("{}: the ambient-occlusion distance is {} (the high poly's box has no size); give "
                                    "--ao-distance", high.name, res.ao_distance), ErrorKind::Usage);
        occ_params.rays = s.ao.rays;
        occ_params.distance = static_cast<float>(res.ao_distance);
        occ_params.ignore_backfaces = s.ao.ignore_backfaces;
        occ_params.ground = s.ao.ground;
        const int up = s.ao.ground == GroundPlane::X ? 0 : s.ao.ground == GroundPlane::Y ? 1 : 2;
        occ_params.ground_height = high_box.lo[up];
        occ_params.mode = s.ray_mode;
    }
    if (s.want_thickness) {
        res.thickness_distance =
            s.thickness.distance > 0.0 ? s.thickness.distance : kDefaultThicknessDistanceFraction * high_diag;
        if (!(res.thickness_distance > 0.0) || !std::isfinite(res.thickness_distance))
            throw Error(fmt::format("{}: the thickness distance is {} (the high poly's box has no size); give "
                                    "--thickness-distance", high.name, res.thickness_distance), ErrorKind::Usage);
        thick_params.rays = s.thickness.rays;
        thick_params.distance = res.thickness_distance;
        thick_params.mode = s.ray_mode;
    }
    if (s.want_ids && !s.high_triangle_ids.empty() && s.high_triangle_ids.size() != high.triangles.size())
        throw Error(fmt::format("bake_from_high: {} triangle IDs for {} high-poly triangles",
                                s.high_triangle_ids.size(), high.triangles.size()), ErrorKind::Internal);
    std::vector<float> vertex_h;  // the high poly's mean curvature per position
    if (s.want_curvature) {
        const auto t0 = std::chrono::steady_clock::now();
        vertex_h = vertex_mean_curvature(high, s.curvature_method, s.nthreads);
        res.stats.seconds_curvature = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }

    // ---- the low poly's UV layout: prepared triangles binned into tiles ---------------
    const UvLayout layout = prepare_uv_layout(low, cage, s, s.frame == TangentFrame::MikkTSpace);
    const std::vector<LowTri>& tris = layout.tris;
    const int64_t ntiles = layout.ntiles;

    // ---- outputs -------------------------------------------------------------------
    if (s.want_tangent) res.tangent = Image(W, H, 3);
    if (s.want_object) res.object = Image(W, H, 3);
    if (s.want_coverage) res.coverage = Image(W, H, 1);
    if (s.want_distance) res.distance = Image(W, H, 1);
    if (s.want_ao) res.ao = Image(W, H, 1);
    if (s.want_bent) res.bent = Image(W, H, 3);
    if (s.want_thickness) res.thickness = Image(W, H, 1);
    if (s.want_curvature) res.curvature = Image(W, H, 1);
    if (s.want_position) res.position = Image(W, H, 3);
    if (s.want_ids) res.ids = Image(W, H, 1);
    res.texel_state.assign(std::size_t(W) * H, TexelState::Outside);
    if (s.record_texels) {
        res.texel_tri.assign(std::size_t(W) * H, -1);
        res.texel_bary.assign(std::size_t(W) * H, DVec3(0));
        res.texel_ray.assign(std::size_t(W) * H, SceneRay{});
    }

    // ---- parts by name (mesh/match_names.h): labels for matching, or for counting hits on
    // parts of another name. Only built when the high poly has several parts or matching is on.
    const bool part_labels = s.match_by_name || part_names(high).names.size() > 1;
    PartMatch parts;
    if (part_labels) {
        parts = match_parts(low, high);
        if (s.match_by_name) {
            res.unmatched_low_parts = parts.unmatched_low;
            bool any = false;
            for (uint32_t k : parts.low_key) any |= parts.key_in_high[k] != 0;
            if (!any)
                throw Error(fmt::format("{}: matching by name: no low-poly part matches a high-poly part of {} (names "
                                        "are matched up to '_low' and '_high', case-sensitive; docs/bake.md)",
                                        low.name, high.name));
        }
    }

    // auto: which high-poly triangles get the PN patch.
    std::vector<uint8_t> smooth;
    if (s.refinement == HitRefinement::Auto) smooth = smooth_triangles(high, s.auto_rule, s.nthreads);

    // High-poly access for shading.
    const auto high_p = [&](uint32_t prim, int k) { return DVec3(high.position(prim, k)); };
    const auto high_n = [&](uint32_t prim, int k) { return DVec3(high.normal(prim, k)); };

    // An object-space direction in the map's tangent frame at a sample (normals, bent normals).
    const auto to_tangent = [&](const LowTri& lt, const SampleRef& sr, const DVec3& v) {
        DVec3 local;
        if (s.frame == TangentFrame::MikkTSpace) {
            local = mikk_local(lt, sr.bary, v);
        } else {
            const Frame f = normal_only_frame(Vec3(sr.n));
            local = glm::normalize(DVec3(glm::dot(v, DVec3(f.t)), glm::dot(v, DVec3(f.b)), glm::dot(v, DVec3(f.n))));
        }
        if (s.green == GreenConvention::DirectX) local.y = -local.y;
        return local;
    };

    std::mutex stats_mutex;
    TileCounters total;
    TileProgress progress(s.progress, ntiles);

    parallel_for(0, ntiles, 1, [&](int64_t tb, int64_t te) {
        TileCounters cnt;
        const int TS = kTile * N;  // tile side in samples
        std::vector<int32_t> owner(std::size_t(TS) * TS);
        std::vector<SampleRef> samples;
        std::vector<SceneRay> rays;
        std::vector<SceneHit> hits;
        std::vector<uint32_t> recast_idx;
        std::vector<SceneRay> recast_rays;
        std::vector<SceneHit> recast_hits;
        std::vector<uint32_t> ray_labels, recast_labels;  // matching by name: each ray's part key
        struct Acc {
            DVec3 tan{0}, obj{0}; double dist = 0; int hits = 0, owned = 0;
            double ao_open = 0, ao_rays = 0, thick = 0, curv = 0; DVec3 bent{0}, pos{0};
        };
        // Hits that cast secondary rays, the sample each came from, their results, and the
        // (texel, ID) of every hit for the ids map.
        std::vector<SurfaceSample> surf;
        std::vector<uint32_t> surf_sample;
        std::vector<OcclusionResult> occ;
        std::vector<double> thick;
        SecondaryScratch scratch;
        std::vector<std::pair<int32_t, uint32_t>> sample_ids;
        struct HighTri {
            uint32_t prim = kNoHit;
            std::array<DVec3, 3> p{}, n{};
            PNPatch patch{};
            HitRefinement refinement = HitRefinement::Flat;  // the evaluation this triangle gets
        };
        constexpr int kHighCache = 8;
        std::array<HighTri, kHighCache> cache{};
        int cache_next = 0;
        std::vector<Acc> acc(std::size_t(kTile) * kTile);

        for (int64_t tile = tb; tile < te; ++tile) {
            const TileExtent ext = rasterize_tile(layout, tile, owner, cnt.overlap);
            const int tx = ext.tx, ty = ext.ty, tw = ext.tw, th = ext.th;
            const DVec2 origin = ext.origin;
            // Gather covered samples, texel by texel (consecutive rays share a texel: coherent packets).
            samples.clear();
            rays.clear();
            surf.clear();
            surf_sample.clear();
            sample_ids.clear();
            ray_labels.clear();
            for (auto& a : acc) a = Acc{};
            for (int yl = 0; yl < th; ++yl)
                for (int xl = 0; xl < tw; ++xl)
                    for (int j = 0; j < N; ++j)
                        for (int i = 0; i < N; ++i) {
                            const int sx = xl * N + i, sy = yl * N + j;
                            const int32_t t = owner[std::size_t(sy) * TS + sx];
                            if (t < 0) continue;
                            const LowTri& lt = tris[t];
                            SampleRef sr;
                            sr.tri = t;
                            sr.texel = yl * kTile + xl;
                            sr.sub = j * N + i;
                            sr.bary = barycentric(lt, DVec2(sx + 0.5, sy + 0.5) + origin);
                            const DVec3 P = mix3(lt.p, sr.bary);
                            const DVec3 n = low_normal_at(layout, lt, sr.bary);
                            sr.n = n;
                            DVec3 o, d;
                            if (cage) {
                                const DVec3 C = mix3(lt.c, sr.bary);
                                const DVec3 pc = P - C;
                                const double L = glm::length(pc);
                                if (L > 1e-9 * (1.0 + glm::length(P))) {
                                    o = C; d = pc / L; sr.l0 = L;
                                } else {
                                    o = P; d = -n; sr.l0 = 0.0;
                                }
                            } else {
                                o = P + front * n; d = -n; sr.l0 = front;
                            }
                            SceneRay ray;
                            ray.org = Vec3(o);
                            ray.dir = Vec3(d);
                            ray.tnear = 0.0f;
                            ray.tfar = static_cast<float>(sr.l0 + back);
                            samples.push_back(sr);
                            rays.push_back(ray);
                            if (s.match_by_name) ray_labels.push_back(parts.low_key[t]);
                            ++acc[sr.texel].owned;
                        }
            hits.resize(rays.size());
            const RayLabels labels{parts.high_key.data(), ray_labels};
            scene.intersect(rays, hits, s.ray_mode, false, s.match_by_name ? &labels : nullptr);
            cnt.samples += static_cast<int64_t>(rays.size());
            cnt.rays += static_cast<int64_t>(rays.size());

            // Back faces first along the segment: look again for a front face.
            recast_idx.clear();
            recast_rays.clear();
            recast_labels.clear();
            for (std::size_t k = 0; k < hits.size(); ++k) {
                if (!hits[k].hit()) continue;
                if (glm::dot(hits[k].ng, rays[k].dir) > 0.0f) {
                    recast_idx.push_back(static_cast<uint32_t>(k));
                    recast_rays.push_back(rays[k]);
                    if (s.match_by_name) recast_labels.push_back(ray_labels[k]);
                }
            }
            if (!recast_rays.empty()) {
                recast_hits.resize(recast_rays.size());
                const RayLabels rl{parts.high_key.data(), recast_labels};
                scene.intersect(recast_rays, recast_hits, RayMode::Single, true, s.match_by_name ? &rl : nullptr);
                cnt.rays += static_cast<int64_t>(recast_rays.size());
                for (std::size_t k = 0; k < recast_idx.size(); ++k) {
                    if (recast_hits[k].hit()) hits[recast_idx[k]] = recast_hits[k];
                    else ++cnt.backface;
                }
            }

            // Shade every hit sample. Neighbouring samples mostly hit the same few high
            // triangles: their corners and PN patches are kept in a small cache (results do not
            // depend on it; it only saves rebuilding them).
            for (std::size_t k = 0; k < samples.size(); ++k) {
                const SampleRef& sr = samples[k];
                const SceneHit& h = hits[k];
                if (part_labels) {
                    const uint32_t key = parts.low_key[sr.tri];
                    if (!parts.key_in_high[key]) cnt.unmatched += s.match_by_name;
                    else if (h.hit() && parts.high_key[h.prim] != key) ++cnt.wrong_part;
                }
                if (!h.hit()) { ++cnt.misses; continue; }
                const uint32_t prim = h.prim;
                int slot = 0;
                while (slot < kHighCache && cache[slot].prim != prim) ++slot;
                if (slot == kHighCache) {
                    slot = cache_next;
                    cache_next = (cache_next + 1) % kHighCache;
                    HighTri& c = cache[slot];
                    c.prim = prim;
                    c.p = {high_p(prim, 0), high_p(prim, 1), high_p(prim, 2)};
                    c.n = {high_n(prim, 0), high_n(prim, 1), high_n(prim, 2)};
                    c.refinement = s.refinement != HitRefinement::Auto ? s.refinement
                                   : smooth[prim]                      ? HitRefinement::PN
                                                                       : HitRefinement::Flat;
                    if (c.refinement != HitRefinement::Flat) c.patch = PNPatch::make(c.p, c.n);
                }
                const HitRefinement refinement = cache[slot].refinement;
                const std::array<DVec3, 3>& hp = cache[slot].p;
                const std::array<DVec3, 3>& hn = cache[slot].n;
                const PNPatch& patch = cache[slot].patch;
                const DVec3 o(rays[k].org), d(rays[k].dir);
                DVec3 tc;  // (t, c1, c2) on the flat triangle
                if (!intersect_triangle(o, d, hp[0], hp[1], hp[2], tc)) tc = DVec3(h.t, h.u, h.v);
                DVec3 nh;
                double t_hit = tc.x;
                bool refined = false;
                DVec3 hit_bary(1.0 - tc.y - tc.z, tc.y, tc.z);  // on the high triangle, as evaluated
                if (refinement != HitRefinement::Flat) {
                    if (auto x = patch.intersect(o, d, DVec3(1.0 - tc.y - tc.z, tc.y, tc.z))) {
                        const double c0 = x->c1, c1 = x->c2, c2 = 1.0 - x->c1 - x->c2;
                        hit_bary = DVec3(c0, c1, c2);
                        const DVec3 interp = c0 * hn[0] + c1 * hn[1] + c2 * hn[2];
                        if (refinement == HitRefinement::PN) {
                            // The patch's own surface normal, on the side of the vertex normals.
                            nh = glm::cross(x->d1, x->d2);
                            if (glm::dot(nh, interp) < 0.0) nh = -nh;
                        } else {
                            const NormalPatch np = make_normal_patch(
                                NormalInterpolation::PNTriangle, {Vec3(hn[0]), Vec3(hn[1]), Vec3(hn[2])},
                                {Vec3(hp[0]), Vec3(hp[1]), Vec3(hp[2])});
                            nh = DVec3(np.eval(float(c0), float(c1), float(c2)));
                        }
                        t_hit = x->t;
                        refined = true;
                    } else {
                        ++cnt.fallbacks;
                    }
                }
                if (!refined) {
                    const double c1 = tc.y, c2 = tc.z, c0 = 1.0 - c1 - c2;
                    nh = c0 * hn[0] + c1 * hn[1] + c2 * hn[2];
                }
                const double nhl = glm::length(nh);
                if (!(nhl > 0.0) || !std::isfinite(nhl)) {
                    nh = glm::normalize(glm::cross(hp[1] - hp[0], hp[2] - hp[0]));
                } else {
                    nh /= nhl;
                }
                const LowTri& lt = tris[sr.tri];
                Acc& a = acc[sr.texel];
                if (s.want_tangent) a.tan += to_tangent(lt, sr, nh);
                a.obj += nh;
                a.dist += sr.l0 - t_hit;
                ++a.hits;
                if (want_secondary) {
                    DVec3 g = glm::cross(hp[1] - hp[0], hp[2] - hp[0]);
                    const double gl = glm::length(g);
                    g = gl > 0.0 && std::isfinite(gl) ? g / gl : nh;
                    if (glm::dot(g, nh) < 0.0) g = -g;
                    SurfaceSample ss;
                    ss.point = Vec3(o + tc.x * d);  // on the flat triangle Embree intersects
                    ss.geometric_normal = Vec3(g);
                    ss.shading_normal = nh;
                    ss.texel_x = tx * kTile + sr.texel % kTile;
                    ss.texel_y = ty * kTile + sr.texel / kTile;
                    ss.sub_sample = sr.sub;
                    surf.push_back(ss);
                    surf_sample.push_back(static_cast<uint32_t>(k));
                }
                if (s.want_curvature) {
                    const Tri& ht = high.triangles[prim];
                    a.curv += hit_bary.x * vertex_h[ht[0]] + hit_bary.y * vertex_h[ht[1]] +
                              hit_bary.z * vertex_h[ht[2]];
                }
                if (s.want_position) a.pos += o + t_hit * d;
                if (s.want_ids)
                    sample_ids.emplace_back(sr.texel, s.high_triangle_ids.empty() ? 0u : s.high_triangle_ids[prim]);
            }

            // Secondary rays from the hits, then their results into the texels' sums (in
            // sample order, like the normals).
            if (want_occlusion && !surf.empty()) {
                occ.resize(surf.size());
                cnt.ao_rays += cast_occlusion_rays(scene, surf, occ_params, occ, scratch);
                for (std::size_t i = 0; i < surf.size(); ++i) {
                    const SampleRef& sr = samples[surf_sample[i]];
                    Acc& a = acc[sr.texel];
                    a.ao_open += occ[i].open;
                    a.ao_rays += occ_params.rays;
                    if (s.want_bent) {
                        const double l = glm::length(occ[i].open_sum);
                        const DVec3 b = occ[i].open > 0 && l > 0.0 ? occ[i].open_sum / l : surf[i].shading_normal;
                        a.bent += to_tangent(tris[sr.tri], sr, b);
                    }
                }
            }
            if (s.want_thickness && !surf.empty()) {
                thick.resize(surf.size());
                cnt.thickness_rays += cast_thickness_rays(scene, surf, thick_params, thick, scratch);
                for (std::size_t i = 0; i < surf.size(); ++i)
                    acc[samples[surf_sample[i]].texel].thick += thick[i] / thick_params.rays;
            }

            // Texel values: fixed sample order above, so the sums do not depend on threads.
            for (int yl = 0; yl < th; ++yl)
                for (int xl = 0; xl < tw; ++xl) {
                    const Acc& a = acc[yl * kTile + xl];
                    const int x = tx * kTile + xl, y = ty * kTile + yl;
                    const std::size_t ti = std::size_t(y) * W + x;
                    if (a.owned == 0) continue;
                    ++cnt.covered;
                    if (a.hits == 0) {
                        ++cnt.missed;
                        res.texel_state[ti] = TexelState::Missed;
                        continue;
                    }
                    res.texel_state[ti] = TexelState::Baked;
                    if (s.want_tangent) {
                        const DVec3 tn = glm::length(a.tan) > 0 ? glm::normalize(a.tan) : DVec3(0, 0, 1);
                        float* tp = res.tangent.texel(x, y);
                        for (int c = 0; c < 3; ++c) tp[c] = static_cast<float>(tn[c]);
                    }
                    if (s.want_object) {
                        const DVec3 on = glm::length(a.obj) > 0 ? glm::normalize(a.obj) : DVec3(0, 0, 1);
                        float* op = res.object.texel(x, y);
                        for (int c = 0; c < 3; ++c) op[c] = static_cast<float>(on[c]);
                    }
                    if (s.want_coverage) res.coverage.at(x, y) = static_cast<float>(double(a.hits) / (N * N));
                    if (s.want_distance) res.distance.at(x, y) = static_cast<float>(a.dist / a.hits);
                    if (s.want_ao) res.ao.at(x, y) = static_cast<float>(a.ao_open / a.ao_rays);
                    if (s.want_bent) {
                        const double l = glm::length(a.bent);
                        const DVec3 bn = l > 0.0 && std::isfinite(l) ? a.bent / l : DVec3(0, 0, 1);
                        float* bp = res.bent.texel(x, y);
                        for (int c = 0; c < 3; ++c) bp[c] = static_cast<float>(bn[c]);
                    }
                    if (s.want_thickness) res.thickness.at(x, y) = static_cast<float>(a.thick / a.hits);
                    if (s.want_curvature) res.curvature.at(x, y) = static_cast<float>(a.curv / a.hits);
                    if (s.want_position) {
                        const DVec3 pm = a.pos / double(a.hits);
                        float* pp = res.position.texel(x, y);
                        for (int c = 0; c < 3; ++c) pp[c] = static_cast<float>(pm[c]);
                    }
                }
            if (s.want_ids && !sample_ids.empty()) {
                // The ID most of a texel's hit samples see; ties go to the smaller ID.
                std::sort(sample_ids.begin(), sample_ids.end());
                for (std::size_t b = 0; b < sample_ids.size();) {
                    const int32_t texel = sample_ids[b].first;
                    uint32_t best = sample_ids[b].second;
                    std::size_t best_n = 0, e = b;
                    while (e < sample_ids.size() && sample_ids[e].first == texel) {
                        std::size_t r = e;
                        while (r < sample_ids.size() && sample_ids[r] == sample_ids[e]) ++r;
                        if (r - e > best_n) { best_n = r - e; best = sample_ids[e].second; }
                        e = r;
                    }
                    res.ids.at(tx * kTile + texel % kTile, ty * kTile + texel / kTile) = static_cast<float>(best);
                    b = e;
                }
            }
            if (s.record_texels) {
                std::vector<char> seen(std::size_t(kTile) * kTile, 0);
                for (std::size_t k = 0; k < samples.size(); ++k) {
                    const SampleRef& sr = samples[k];
                    if (seen[sr.texel]) continue;
                    seen[sr.texel] = 1;
                    const int x = tx * kTile + sr.texel % kTile, y = ty * kTile + sr.texel / kTile;
                    const std::size_t ti = std::size_t(y) * W + x;
                    res.texel_tri[ti] = sr.tri;
                    res.texel_bary[ti] = sr.bary;
                    res.texel_ray[ti] = rays[k];
                }
            }
            progress.tile_done();
        }
        std::lock_guard<std::mutex> lock(stats_mutex);
        total.add(cnt);
    }, s.nthreads);
    scene.check_errors("ray casting");

    const double seconds_curvature = res.stats.seconds_curvature;
    res.stats = bake_stats(total, W, H, t_start, low.name);
    res.stats.seconds_curvature = seconds_curvature;
    const BakeStats& st = res.stats;
    if (st.sample_misses == st.samples)
        throw Error(fmt::format("{}: the high poly misses the low poly entirely: none of the {} rays (front {:.6g}, "
                                "back {:.6g} world units) hit it. Check that both meshes are in the same place and "
                                "scale, or raise --extrusion / --max-distance.",
                                high.name, st.samples, front, back));
    return res;
}

BakeResult bake_from_uv_normals(const Mesh& low, const Image& uv_normals, const BakeSettings& s) {
    return bake_from_uv_normals(low, uv_normals, UvNormalsFrame::MikkTSpace, s);
}

BakeResult bake_from_uv_normals(const Mesh& low, const Image& uv_normals, UvNormalsFrame from, const BakeSettings& s) {
    check_bake_inputs(low, nullptr, s);
    if (uv_normals.width != s.width || uv_normals.height != s.height || uv_normals.channels != 3)
        throw Error(fmt::format("bake_from_uv_normals: the normals are {}x{} with {} channels, expected {}x{} with 3",
                                uv_normals.width, uv_normals.height, uv_normals.channels, s.width, s.height),
                    ErrorKind::Internal);
    const auto t_start = std::chrono::steady_clock::now();
    const int W = s.width, H = s.height, N = s.samples;
    const bool normal_only = s.frame == TangentFrame::NormalOnly;
    const bool want_tangent = s.want_tangent && (normal_only || from != UvNormalsFrame::MikkTSpace);
    const UvLayout layout = prepare_uv_layout(low, nullptr, s, true);

    BakeResult res;
    if (want_tangent) res.tangent = Image(W, H, 3);
    if (s.want_object) res.object = Image(W, H, 3);
    if (s.want_coverage) res.coverage = Image(W, H, 1);
    res.texel_state.assign(std::size_t(W) * H, TexelState::Outside);

    std::mutex stats_mutex;
    TileCounters total;
    TileProgress progress(s.progress, layout.ntiles);
    parallel_for(0, layout.ntiles, 1, [&](int64_t tb, int64_t te) {
        TileCounters cnt;
        const int TS = kTile * N;
        std::vector<int32_t> owner;
        for (int64_t tile = tb; tile < te; ++tile) {
            const TileExtent ext = rasterize_tile(layout, tile, owner, cnt.overlap);
            for (int yl = 0; yl < ext.th; ++yl)
                for (int xl = 0; xl < ext.tw; ++xl) {
                    const int x = ext.tx * kTile + xl, y = ext.ty * kTile + yl;
                    const float* uvn = uv_normals.texel(x, y);
                    const DVec3 v(uvn[0], uvn[1], uvn[2]);
                    DVec3 obj(0), tan(0);
                    int owned = 0;
                    for (int j = 0; j < N; ++j)
                        for (int i = 0; i < N; ++i) {
                            const int sx = xl * N + i, sy = yl * N + j;
                            const int32_t t = owner[std::size_t(sy) * TS + sx];
                            if (t < 0) continue;
                            const LowTri& lt = layout.tris[t];
                            const DVec3 c = barycentric(lt, DVec2(sx + 0.5, sy + 0.5) + ext.origin);
                            DVec3 o;
                            if (from == UvNormalsFrame::MikkTSpace) {
                                o = mikk_world(lt, c, v);
                            } else {
                                if (from == UvNormalsFrame::NormalOnly) {
                                    const Frame f = normal_only_frame(Vec3(low_normal_at(layout, lt, c)));
                                    o = v.x * DVec3(f.t) + v.y * DVec3(f.b) + v.z * DVec3(f.n);
                                } else {
                                    o = v;
                                }
                                const double ol = glm::length(o);
                                o = ol > 0.0 && std::isfinite(ol) ? o / ol : DVec3(0, 0, 1);
                            }
                            obj += o;
                            if (want_tangent) {
                                DVec3 local;
                                if (normal_only) {
                                    const Frame f = normal_only_frame(Vec3(low_normal_at(layout, lt, c)));
                                    local = DVec3(glm::dot(o, DVec3(f.t)), glm::dot(o, DVec3(f.b)),
                                                  glm::dot(o, DVec3(f.n)));
                                    const double l = glm::length(local);
                                    local = l > 0.0 && std::isfinite(l) ? local / l : DVec3(0, 0, 1);
                                } else {
                                    local = mikk_local(lt, c, o);
                                }
                                if (s.green == GreenConvention::DirectX) local.y = -local.y;
                                tan += local;
                            }
                            ++owned;
                        }
                    if (owned == 0) continue;
                    cnt.samples += owned;
                    ++cnt.covered;
                    res.texel_state[std::size_t(y) * W + x] = TexelState::Baked;
                    if (want_tangent) {
                        const DVec3 tn = glm::length(tan) > 0 ? glm::normalize(tan) : DVec3(0, 0, 1);
                        float* tp = res.tangent.texel(x, y);
                        for (int k = 0; k < 3; ++k) tp[k] = static_cast<float>(tn[k]);
                    }
                    if (s.want_object) {
                        const DVec3 on = glm::length(obj) > 0 ? glm::normalize(obj) : DVec3(0, 0, 1);
                        float* op = res.object.texel(x, y);
                        for (int k = 0; k < 3; ++k) op[k] = static_cast<float>(on[k]);
                    }
                    if (s.want_coverage) res.coverage.at(x, y) = static_cast<float>(double(owned) / (N * N));
                }
            progress.tile_done();
        }
        std::lock_guard<std::mutex> lock(stats_mutex);
        total.add(cnt);
    }, s.nthreads);

    res.stats = bake_stats(total, W, H, t_start, low.name);
    return res;
}

Image& pad_tangent_fully(BakeResult& r) {
    std::vector<uint8_t> known(r.texel_state.size());
    for (std::size_t i = 0; i < known.size(); ++i) known[i] = r.texel_state[i] == TexelState::Baked ? 1 : 0;
    PaddingOptions po;
    po.radius_px = kInfinitePadding;
    po.unit_channels = 3;
    pad_image(r.tangent, known, po);
    return r.tangent;
}

}  // namespace relief
