// The renderer driver: vertex transform, clipping, triangle setup and binning, then tiles
// (visibility by scanline rasterization with a depth test, span shading, box resolve),
// in parallel over tiles through core/parallel.h.
#include <fmt/format.h>

#include "shade/renderer.h"
#include "shade/simd.h"

#include "core/error.h"
#include "core/parallel.h"
#include "shade/render_internal.h"
#include "shade/scanline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>

namespace relief {

using namespace detail;

ShadeCounters& ShadeCounters::operator+=(const ShadeCounters& o) {
    samples_total += o.samples_total;
    samples_shaded += o.samples_shaded;
    spans += o.spans;
    triangles_drawn += o.triangles_drawn;
    triangles_clipped += o.triangles_clipped;
    unit += o.unit;
    texcoord += o.texcoord;
    tangent += o.tangent;
    relief += o.relief;
    brdf_samples += o.brdf_samples;
    brdf_fallback_samples += o.brdf_fallback_samples;
    return *this;
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// A vertex of a clipped polygon: camera-space position and the barycentric coordinates
// of the original triangle.
struct ClipVertex {
    Vec3 view;
    Vec3 bary;
};

// Sutherland-Hodgman against the planes dot(plane, (x, y, z)) <= 0 (plane through the eye)
// and the near plane z >= near. Returns the clipped polygon (empty if nothing remains).
int clip_polygon(const ClipVertex in[3], ClipVertex* out, float near_z, float f, float guard) {
    ClipVertex a[16], b[16];
    int n = 3;
    std::copy(in, in + 3, a);
    // Signed distances: inside when >= 0.
    auto run = [&](auto dist) {
        int m = 0;
        for (int i = 0; i < n; ++i) {
            const ClipVertex& p = a[i];
            const ClipVertex& q = a[(i + 1) % n];
            const float dp = dist(p.view), dq = dist(q.view);
            if (dp >= 0) b[m++] = p;
            if ((dp >= 0) != (dq >= 0)) {
                const float t = dp / (dp - dq);
                b[m].view = p.view + t * (q.view - p.view);
                b[m].bary = p.bary + t * (q.bary - p.bary);
                ++m;
            }
        }
        n = m;
        std::copy(b, b + m, a);
    };
    run([&](const Vec3& v) { return v.z - near_z; });
    if (n >= 3) run([&](const Vec3& v) { return guard * v.z - f * v.x; });
    if (n >= 3) run([&](const Vec3& v) { return guard * v.z + f * v.x; });
    if (n >= 3) run([&](const Vec3& v) { return guard * v.z - f * v.y; });
    if (n >= 3) run([&](const Vec3& v) { return guard * v.z + f * v.y; });
    if (n < 3) return 0;
    std::copy(a, a + n, out);
    return n;
}

// Plane through three (x, y, value) points; false if the points are collinear.
bool fit_plane(const DVec2 s[3], const double f[3], Plane& p) {
    const double x10 = s[1].x - s[0].x, y10 = s[1].y - s[0].y, x20 = s[2].x - s[0].x, y20 = s[2].y - s[0].y;
    const double det = x10 * y20 - x20 * y10;
    if (!(std::abs(det) > 1e-12)) return false;
    p.gx = ((f[1] - f[0]) * y20 - (f[2] - f[0]) * y10) / det;
    p.gy = ((f[2] - f[0]) * x10 - (f[1] - f[0]) * x20) / det;
    p.c = f[0] - p.gx * s[0].x - p.gy * s[0].y;
    return true;
}

// Depth test along one covered run: unconditional stores of selected values, so it vectorizes.
RELIEF_TARGET_CLONES
void depth_test_run(float* __restrict depth, int32_t* __restrict ids, int len, float q0, float qg, int32_t id) {
    for (int x = 0; x < len; ++x) {
        const float qv = q0 + static_cast<float>(x) * qg;
        const float d = depth[x];
        const int32_t mask = -static_cast<int32_t>(qv > d);  // all ones where nearer
        ids[x] = (ids[x] & ~mask) | (id & mask);
        depth[x] = qv > d ? qv : d;
    }
}

// acc (+)= one sample row: colour and coverage.
RELIEF_TARGET_CLONES
void accumulate_row(float* __restrict ar, float* __restrict ag, float* __restrict ab, float* __restrict aa,
                    const float* __restrict r, const float* __restrict g, const float* __restrict b,
                    const int32_t* __restrict ids, int w, bool first) {
    if (first) {
        for (int x = 0; x < w; ++x) {
            ar[x] = r[x];
            ag[x] = g[x];
            ab[x] = b[x];
            aa[x] = ids[x] >= 0 ? 1.0f : 0.0f;
        }
        return;
    }
    for (int x = 0; x < w; ++x) {
        ar[x] += r[x];
        ag[x] += g[x];
        ab[x] += b[x];
        aa[x] += ids[x] >= 0 ? 1.0f : 0.0f;
    }
}

// Tile size in samples: wide, so spans are rarely cut by a tile edge (span methods work
// on whole runs of a triangle along a row), and short, so a tile's buffers stay in L2.
constexpr int kTileSamplesW = 256, kTileSamplesH = 16;
static_assert(kTileSamplesW <= kMaxSpan);

struct RasterTri {
    ScanlineTriangle edges;
    uint32_t shade = 0;  // index into the TriShade array
};

struct Setup {
    std::vector<TriShade> shades;
    std::vector<RasterTri> rasters;
    std::vector<TriPatches> patches;
    int64_t clipped = 0;
    int64_t patch_triangles = 0, patch_fallbacks = 0;
};

void check_methods(const ShadeScene& scene, const ShadeSettings& st) {
    const MethodSet& m = st.methods;
    if (!scene.mesh || scene.mesh->triangles.empty()) throw Error("shade: the mesh has no triangles", ErrorKind::Usage);
    if (st.width_px < 1 || st.height_px < 1 || st.width_px > 16384 || st.height_px > 16384)
        throw Error(fmt::format("shade: image size {}x{} is outside 1..16384", st.width_px, st.height_px),
                    ErrorKind::Usage);
    if (st.supersampling < 1 || st.supersampling > 16)
        throw Error(fmt::format("shade: supersampling {} is outside 1..16", st.supersampling), ErrorKind::Usage);
    if (static_cast<int64_t>(st.width_px) * st.supersampling > (1 << 17) ||
        static_cast<int64_t>(st.height_px) * st.supersampling > (1 << 17))
        throw Error("shade: image size x supersampling exceeds 131072 samples per side", ErrorKind::Usage);
    if (st.lights.size() > static_cast<std::size_t>(kMaxLights))
        throw Error(fmt::format("shade: at most {} lights", kMaxLights), ErrorKind::Usage);
    const std::string rname(to_string(m.relief));
    if (m.relief != ReliefMethod::None && !uses_cosine_map(m.relief) && !scene.normal_map)
        throw Error("shade: relief method '" + rname + "' needs a normal map", ErrorKind::Usage);
    if (uses_cosine_map(m.relief) && !scene.cosine_map)
        throw Error("shade: relief method '" + rname + "' needs a cosine map (or a normal map to derive it from)",
                    ErrorKind::Usage);
    if (uses_height_map(m.relief) && !scene.height_map)
        throw Error("shade: relief method '" + rname + "' needs a height map (--height)", ErrorKind::Usage);
    if (uses_cosine_map(m.relief) && st.material.lobe != SpecularLobe::Blinn)
        throw Error("shade: the perturbed-BRDF methods perturb the angle between N and H; use --lobe blinn",
                    ErrorKind::Usage);
    const bool tangent_map = (scene.normal_map || scene.cosine_map) && scene.normal_info.space == NormalSpace::Tangent;
    if (m.tangent != TangentTransform::Tbn && m.relief != ReliefMethod::None && !uses_cosine_map(m.relief)) {
        if (!tangent_map || scene.normal_info.frame != TangentFrame::NormalOnly)
            throw Error("shade: tangent transform '" + std::string(to_string(m.tangent)) +
                            "' works in the seed's normal-only frame; " +
                            (scene.normal_map_name.empty() ? std::string("this map") : scene.normal_map_name) + " is " +
                            (tangent_map ? std::string(to_string(scene.normal_info.frame)) + " (use tangent=tbn)"
                                         : std::string("not a tangent-space map")),
                        ErrorKind::Usage);
        if (m.tangent == TangentTransform::PolarDot && st.material.lobe != SpecularLobe::Blinn)
            throw Error("shade: tangent transform 'polar-dot' computes N'.L' and N'.H'; use --lobe blinn",
                        ErrorKind::Usage);
    }
    const bool needs_uvs = scene.normal_map || scene.cosine_map || scene.height_map || scene.color_map;
    if (needs_uvs && !scene.mesh->has_uvs())
        throw Error(scene.mesh->name + ": has no UVs, which the maps need", ErrorKind::Input);
    const bool needs_tangents = tangent_map && scene.normal_info.frame == TangentFrame::MikkTSpace &&
                                m.relief != ReliefMethod::None;
    if (needs_tangents && scene.tangents.size() != 3 * scene.mesh->triangles.size())
        throw Error("shade: MikkTSpace tangents missing (build the scene with make_shade_scene)", ErrorKind::Internal);
}

Setup build_setup(const RenderContext& ctx, int ws, int hs) {
    const ShadeScene& scene = *ctx.scene;
    const Mesh& mesh = *scene.mesh;
    const ShadeSettings& st = *ctx.settings;
    const Projection& proj = ctx.proj;
    const bool barycentric = input_of(st.methods.unit) == UnitVectorInput::Triangle;
    const bool with_tangents = !scene.tangents.empty();
    const float guard = static_cast<float>(1 << 19);
    const std::size_t ntri = mesh.triangles.size();

    // Fixed chunks (not the scheduler's) so the order of the result never depends on threads.
    constexpr std::size_t kChunk = 2048;
    const std::size_t nchunks = (ntri + kChunk - 1) / kChunk;
    std::vector<Setup> parts(nchunks);
    parallel_for(
        0, static_cast<int64_t>(nchunks), 1,
        [&](int64_t cb, int64_t ce) {
            for (int64_t ci = cb; ci < ce; ++ci) {
                Setup& out = parts[static_cast<std::size_t>(ci)];
                const std::size_t t0 = static_cast<std::size_t>(ci) * kChunk, t1 = std::min(ntri, t0 + kChunk);
                out.shades.reserve(t1 - t0);
                out.rasters.reserve(t1 - t0);
                for (std::size_t tri = t0; tri < t1; ++tri) {
                    const Vec3 P[3] = {mesh.position(tri, 0), mesh.position(tri, 1), mesh.position(tri, 2)};
                    const Vec3 fn = glm::cross(P[1] - P[0], P[2] - P[0]);
                    if (st.cull_backfaces && !(glm::dot(fn, proj.eye - P[0]) > 0.0f)) continue;
                    ClipVertex in[3], poly[16];
                    for (int k = 0; k < 3; ++k) {
                        in[k].view = proj.view_from_world(P[k]);
                        in[k].bary = Vec3(k == 0, k == 1, k == 2);
                    }
                    const bool inside = [&] {
                        for (const auto& v : in) {
                            if (!(v.view.z >= proj.near_world)) return false;
                            if (std::abs(proj.focal_px * v.view.x) > guard * v.view.z) return false;
                            if (std::abs(proj.focal_px * v.view.y) > guard * v.view.z) return false;
                        }
                        return true;
                    }();
                    int np = 3;
                    if (inside) std::copy(in, in + 3, poly);
                    else np = clip_polygon(in, poly, proj.near_world, proj.focal_px, guard);
                    if (np < 3) continue;
                    if (!inside) ++out.clipped;

                    TriShade ts;
                    ts.tri = static_cast<uint32_t>(tri);
                    bool have_planes = false;
                    const uint32_t shade_index = static_cast<uint32_t>(out.shades.size());
                    for (int j = 1; j + 1 < np; ++j) {
                        const ClipVertex* v[3] = {&poly[0], &poly[j], &poly[j + 1]};
                        DVec2 s[3];
                        for (int k = 0; k < 3; ++k) s[k] = proj.screen_from_view(v[k]->view);
                        RasterTri rt;
                        if (!rt.edges.setup(s[0], s[1], s[2])) continue;
                        if (!have_planes) {
                            double fq[3], f1[3], f2[3];
                            for (int k = 0; k < 3; ++k) {
                                const double iz = 1.0 / v[k]->view.z;
                                fq[k] = iz;
                                f1[k] = v[k]->bary.y * iz;
                                f2[k] = v[k]->bary.z * iz;
                            }
                            if (!fit_plane(s, fq, ts.q) || !fit_plane(s, f1, ts.b1) || !fit_plane(s, f2, ts.b2))
                                continue;
                            have_planes = true;
                        }
                        rt.shade = shade_index;
                        out.rasters.push_back(rt);
                    }
                    if (!have_planes) continue;

                    for (int k = 0; k < 3; ++k) {
                        ts.p[k] = P[k];
                        ts.n[k] = mesh.has_normals() ? mesh.normal(tri, k) : safe_normalize(fn);
                        ts.uv[k] = mesh.has_uvs() ? mesh.uv(tri, k) : Vec2(0);
                        if (with_tangents) ts.t[k] = Vec3(scene.tangents[3 * tri + k]);
                    }
                    if (with_tangents) {
                        const float w = scene.tangents[3 * tri].w + scene.tangents[3 * tri + 1].w +
                                        scene.tangents[3 * tri + 2].w;
                        ts.tangent_sign = w < 0 ? -1.0f : 1.0f;
                    }
                    // u/w = q u0 + b1 (u1 - u0) + b2 (u2 - u0), likewise v.
                    const double du1 = ts.uv[1].x - ts.uv[0].x, du2 = ts.uv[2].x - ts.uv[0].x;
                    const double dv1 = ts.uv[1].y - ts.uv[0].y, dv2 = ts.uv[2].y - ts.uv[0].y;
                    ts.tc.ua = ts.q.gx * ts.uv[0].x + ts.b1.gx * du1 + ts.b2.gx * du2;
                    ts.tc.ub = ts.q.gy * ts.uv[0].x + ts.b1.gy * du1 + ts.b2.gy * du2;
                    ts.tc.uc = ts.q.c * ts.uv[0].x + ts.b1.c * du1 + ts.b2.c * du2;
                    ts.tc.va = ts.q.gx * ts.uv[0].y + ts.b1.gx * dv1 + ts.b2.gx * dv2;
                    ts.tc.vb = ts.q.gy * ts.uv[0].y + ts.b1.gy * dv1 + ts.b2.gy * dv2;
                    ts.tc.vc = ts.q.c * ts.uv[0].y + ts.b1.c * dv1 + ts.b2.c * dv2;
                    ts.tc.g = ts.q.gx;
                    ts.tc.h = ts.q.gy;
                    ts.tc.i = ts.q.c;
                    if (barycentric) {
                        ++out.patch_triangles;
                        std::array<Vec3, 3> nn, vv;
                        for (int k = 0; k < 3; ++k) {
                            nn[k] = normalize_exact(ts.n[k]);
                            vv[k] = normalize_exact(proj.eye - P[k]);
                        }
                        if (!barycentric_triangle_valid(nn)) {
                            ++out.patch_fallbacks;
                        } else {
                            TriPatches p;
                            p.pn = make_quadratic_patch(st.methods.unit, nn);
                            p.pv = make_quadratic_patch(st.methods.unit, vv);
                            for (std::size_t li = 0; li < ctx.lights.size(); ++li) {
                                const ResolvedLight& L = ctx.lights[li];
                                std::array<Vec3, 3> ll, hh;
                                for (int k = 0; k < 3; ++k) {
                                    ll[k] = L.point ? normalize_exact(L.position - P[k]) : L.dir;
                                    hh[k] = safe_normalize(ll[k] + vv[k], vv[k]);
                                }
                                p.pl[li] = make_quadratic_patch(st.methods.unit, ll);
                                p.ph[li] = make_quadratic_patch(st.methods.unit, hh);
                            }
                            ts.patch = static_cast<uint32_t>(out.patches.size());
                            out.patches.push_back(p);
                        }
                    }
                    out.shades.push_back(ts);
                }
            }
        },
        st.nthreads);

    // Concatenate in chunk order, rebasing shade indices.
    Setup all;
    std::size_t nshades = 0, nrasters = 0, npatches = 0;
    for (const Setup& p : parts) {
        nshades += p.shades.size();
        nrasters += p.rasters.size();
        npatches += p.patches.size();
    }
    all.shades.reserve(nshades);
    all.rasters.reserve(nrasters);
    all.patches.reserve(npatches);
    for (Setup& p : parts) {
        const uint32_t base = static_cast<uint32_t>(all.shades.size());
        const uint32_t pbase = static_cast<uint32_t>(all.patches.size());
        for (RasterTri& r : p.rasters) {
            r.shade += base;
            all.rasters.push_back(r);
        }
        for (TriShade& t : p.shades)
            if (t.patch != TriShade::kNoPatch) t.patch += pbase;
        all.shades.insert(all.shades.end(), p.shades.begin(), p.shades.end());
        all.patches.insert(all.patches.end(), p.patches.begin(), p.patches.end());
        all.clipped += p.clipped;
        all.patch_triangles += p.patch_triangles;
        all.patch_fallbacks += p.patch_fallbacks;
    }
    (void)ws;
    (void)hs;
    return all;
}

}  // namespace

ShadeScene make_shade_scene(const Mesh& mesh, const Texture* normal_map, const NormalMapInfo& info,
                            const Texture* cosine_map, const Texture* height_map, const Texture* color_map) {
    ShadeScene s;
    s.mesh = &mesh;
    s.normal_map = normal_map;
    s.normal_info = info;
    s.cosine_map = cosine_map;
    s.height_map = height_map;
    s.color_map = color_map;
    const bool any_map = normal_map || cosine_map || height_map || color_map;
    if (any_map && !mesh.has_uvs()) throw Error(mesh.name + ": has no UVs, which the maps need", ErrorKind::Input);
    if ((normal_map || cosine_map) && info.space == NormalSpace::Tangent && info.frame == TangentFrame::MikkTSpace)
        s.tangents = mesh_tangents(mesh);  // the file's own (glTF TANGENT) when it stores them
    return s;
}

ShadeResult render(const ShadeScene& scene, const ShadeSettings& st) {
    check_methods(scene, st);
    const auto t_setup = Clock::now();
    const int ss = st.supersampling;
    const int ws = st.width_px * ss, hs = st.height_px * ss;
    const Mesh& mesh = *scene.mesh;

    ShadeResult result;
    result.camera = frame_camera(mesh.positions, st.camera, static_cast<float>(st.width_px) / st.height_px);

    RenderContext ctx;
    ctx.scene = &scene;
    ctx.settings = &st;
    ctx.proj = make_projection(result.camera, ws, hs);
    ctx.specular = make_specular_model(st.methods.brdf, st.material.exponent);
    ctx.texcoord = st.texcoord;
    const Texture* grid = scene.normal_map ? scene.normal_map : scene.cosine_map ? scene.cosine_map : scene.color_map;
    if (grid) {
        ctx.texcoord.texture_width = grid->width();
        ctx.texcoord.texture_height = grid->height();
    }
    ctx.object_space_map = scene.normal_info.space == NormalSpace::Object;
    ctx.normal_only_map = !ctx.object_space_map && scene.normal_info.frame == TangentFrame::NormalOnly;
    ctx.albedo = st.material.albedo;
    const std::vector<Light> lights = st.lights.empty() ? std::vector<Light>{default_light()} : st.lights;
    for (const Light& l : lights) {
        ResolvedLight r;
        r.point = l.kind == Light::Kind::Point;
        r.position = l.position_world;
        r.radiance = l.colour * l.intensity;
        if (!r.point) {
            const Projection& p = ctx.proj;
            r.dir = l.camera_relative ? glm::normalize(l.direction.x * p.right + l.direction.y * p.up -
                                                       l.direction.z * p.forward)
                                      : glm::normalize(l.direction);
        }
        ctx.any_point_light = ctx.any_point_light || r.point;
        ctx.lights.push_back(r);
    }

    Setup setup = build_setup(ctx, ws, hs);
    ctx.patches = &setup.patches;

    // Tiles: at most kTileSamplesW x kTileSamplesH samples, whole pixels.
    const int tile_px_w = std::max(1, kTileSamplesW / ss), tile_px_h = std::max(1, kTileSamplesH / ss);
    const int tw = tile_px_w * ss, th = tile_px_h * ss;
    const int tiles_x = (st.width_px + tile_px_w - 1) / tile_px_w, tiles_y = (st.height_px + tile_px_h - 1) / tile_px_h;
    const int ntiles = tiles_x * tiles_y;
    // Bin triangles by tile (counting sort keeps setup order inside every bin).
    std::vector<uint32_t> bin_start(static_cast<std::size_t>(ntiles) + 1, 0), bins;
    auto tile_range = [&](const RasterTri& r, int& x0, int& x1, int& y0, int& y1) {
        const int64_t lx = std::max<int64_t>(0, r.edges.x_lo()), hx = std::min<int64_t>(ws - 1, r.edges.x_hi());
        const int64_t ly = std::max<int64_t>(0, r.edges.y_lo()), hy = std::min<int64_t>(hs - 1, r.edges.y_hi());
        if (lx > hx || ly > hy) return false;
        x0 = static_cast<int>(lx / tw);
        x1 = static_cast<int>(hx / tw);
        y0 = static_cast<int>(ly / th);
        y1 = static_cast<int>(hy / th);
        return true;
    };
    for (const RasterTri& r : setup.rasters) {
        int x0, x1, y0, y1;
        if (!tile_range(r, x0, x1, y0, y1)) continue;
        for (int ty = y0; ty <= y1; ++ty)
            for (int tx = x0; tx <= x1; ++tx) ++bin_start[static_cast<std::size_t>(ty * tiles_x + tx) + 1];
    }
    for (int i = 0; i < ntiles; ++i) bin_start[i + 1] += bin_start[i];
    bins.resize(bin_start.back());
    {
        std::vector<uint32_t> fillp(bin_start.begin(), bin_start.end() - 1);
        for (uint32_t ri = 0; ri < setup.rasters.size(); ++ri) {
            int x0, x1, y0, y1;
            if (!tile_range(setup.rasters[ri], x0, x1, y0, y1)) continue;
            for (int ty = y0; ty <= y1; ++ty)
                for (int tx = x0; tx <= x1; ++tx) bins[fillp[static_cast<std::size_t>(ty * tiles_x + tx)]++] = ri;
        }
    }
    result.timings.setup_s = seconds_since(t_setup);

    result.image = Image(st.width_px, st.height_px, 4);
    ShadeCounters total;
    total.samples_total = static_cast<int64_t>(ws) * hs;
    total.triangles_drawn = static_cast<int64_t>(setup.shades.size());
    total.triangles_clipped = setup.clipped;
    total.unit.triangles = setup.patch_triangles;
    total.unit.fallback_triangles = setup.patch_fallbacks;
    std::mutex merge;
    const auto t_tiles = Clock::now();
    const float inv_ss2 = 1.0f / static_cast<float>(ss * ss);
    const Vec3 bg = st.background;

    parallel_for(
        0, ntiles, 1,
        [&](int64_t tb, int64_t te) {
            SpanShader shader(ctx);
            // Per-thread tile buffers, reused across tasks; colour is planar (r, g, b).
            thread_local std::vector<float> depth, colour;
            thread_local std::vector<int32_t> ids;
            const std::size_t tile_samples = static_cast<std::size_t>(tw) * th;
            depth.resize(tile_samples);
            ids.resize(tile_samples);
            colour.resize(tile_samples * 3);
            // Plain pointers: a thread_local's every use goes through its TLS wrapper, which
            // keeps loops from vectorizing.
            float* const dbuf = depth.data();
            thread_local std::vector<float> acc;
            acc.resize(static_cast<std::size_t>(tw) * 4);
            float* const abuf = acc.data();
            int32_t* const ibuf = ids.data();
            float* cr = colour.data();
            float* cg = cr + tile_samples;
            float* cb = cg + tile_samples;
            double t_raster = 0, t_shade = 0, t_resolve = 0;
            for (int64_t tile = tb; tile < te; ++tile) {
                const int tx = static_cast<int>(tile % tiles_x), ty = static_cast<int>(tile / tiles_x);
                const int sx0 = tx * tw, sy0 = ty * th;
                const int sx1 = std::min(sx0 + tw, ws), sy1 = std::min(sy0 + th, hs);
                const int w = sx1 - sx0;
                // Visibility: nearest triangle per sample (largest 1/w), first in bin order on ties.
                auto t0 = Clock::now();
                std::fill(dbuf, dbuf + tile_samples, -std::numeric_limits<float>::infinity());
                std::fill(ibuf, ibuf + tile_samples, -1);
                for (uint32_t k = bin_start[tile]; k < bin_start[tile + 1]; ++k) {
                    const RasterTri& r = setup.rasters[bins[k]];
                    const Plane& q = setup.shades[r.shade].q;
                    const int32_t id = static_cast<int32_t>(r.shade);
                    const int64_t ylo = std::max<int64_t>(sy0, r.edges.y_lo()), yhi = std::min<int64_t>(sy1 - 1, r.edges.y_hi());
                    for (int64_t y = ylo; y <= yhi; ++y) {
                        int64_t xb, xe;
                        if (!r.edges.row(y, sx0, sx1, xb, xe)) continue;
                        const float q0 = static_cast<float>(q.at(xb + 0.5, y + 0.5)), qg = static_cast<float>(q.gx);
                        float* drow = dbuf + (y - sy0) * tw + (xb - sx0);
                        int32_t* irow = ibuf + (y - sy0) * tw + (xb - sx0);
                        depth_test_run(drow, irow, static_cast<int>(xe - xb), q0, qg, id);
                    }
                }
                auto t1 = Clock::now();
                // Shading: runs of one triangle along each sample row.
                for (int y = sy0; y < sy1; ++y) {
                    const std::size_t row = static_cast<std::size_t>(y - sy0) * tw;
                    const int32_t* irow = ibuf + row;
                    int x = 0;
                    while (x < w) {
                        const int32_t id = irow[x];
                        int e = x + 1;
                        while (e < w && irow[e] == id) ++e;
                        if (id < 0) {
                            std::fill(cr + row + x, cr + row + e, bg.x);
                            std::fill(cg + row + x, cg + row + e, bg.y);
                            std::fill(cb + row + x, cb + row + e, bg.z);
                        } else {
                            shader.shade(setup.shades[static_cast<std::size_t>(id)], sx0 + x, y, e - x, cr + row + x,
                                         cg + row + x, cb + row + x);
                        }
                        x = e;
                    }
                }
                auto t2 = Clock::now();
                // Resolve: box filter over ss x ss samples, one output row at a time: the ss
                // sample rows are summed column by column (vectorizable), then ss columns per pixel.
                const int px0 = sx0 / ss, py0 = sy0 / ss, px1 = sx1 / ss, py1 = sy1 / ss;
                const int npx = px1 - px0;
                float* ar = abuf;
                float* ag = ar + w;
                float* ab = ag + w;
                float* aa = ab + w;
                for (int py = py0; py < py1; ++py) {
                    const std::size_t row0 = static_cast<std::size_t>(py * ss - sy0) * tw;
                    for (int j = 0; j < ss; ++j) {
                        const std::size_t row = row0 + static_cast<std::size_t>(j) * tw;
                        accumulate_row(ar, ag, ab, aa, cr + row, cg + row, cb + row, ibuf + row, w, j == 0);
                    }
                    float* o = result.image.texel(px0, py);
                    for (int p = 0; p < npx; ++p) {
                        float r = 0, g = 0, b = 0, a = 0;
                        for (int i = 0; i < ss; ++i) {
                            r += ar[p * ss + i];
                            g += ag[p * ss + i];
                            b += ab[p * ss + i];
                            a += aa[p * ss + i];
                        }
                        o[4 * p + 0] = r * inv_ss2;
                        o[4 * p + 1] = g * inv_ss2;
                        o[4 * p + 2] = b * inv_ss2;
                        o[4 * p + 3] = a * inv_ss2;
                    }
                }
                auto t3 = Clock::now();
                t_raster += std::chrono::duration<double>(t1 - t0).count();
                t_shade += std::chrono::duration<double>(t2 - t1).count();
                t_resolve += std::chrono::duration<double>(t3 - t2).count();
            }
            std::lock_guard<std::mutex> lock(merge);
            total += shader.counters;  // integer sums: the same for any split
            result.timings.raster_s += t_raster;
            result.timings.shade_s += t_shade;
            result.timings.resolve_s += t_resolve;
        },
        st.nthreads);
    result.timings.tiles_s = seconds_since(t_tiles);
    result.counters = total;
    return result;
}

std::string describe_counters(const ShadeCounters& c) {
    auto pct = [](int64_t a, int64_t b) { return b > 0 ? 100.0 * static_cast<double>(a) / static_cast<double>(b) : 0.0; };
    std::string s;
    s += fmt::format("samples   {} shaded of {} ({} spans, {} triangles drawn, {} clipped)\n", c.samples_shaded,
                     c.samples_total, c.spans, c.triangles_drawn, c.triangles_clipped);
    s += fmt::format("unit      {} vectors in {} spans; fallback: {} spans, {} samples ({:.4f}%); barycentric "
                     "triangles {} of which {} fell back\n",
                     c.unit.samples, c.unit.spans, c.unit.fallback_spans, c.unit.fallback_samples,
                     pct(c.unit.fallback_samples, c.unit.samples), c.unit.triangles, c.unit.fallback_triangles);
    s += fmt::format("texcoord  {} spans; fallback: {} (sub)spans, {} samples ({:.4f}%); degenerate {}; additive "
                     "steps {}\n",
                     c.texcoord.spans, c.texcoord.fallback_spans, c.texcoord.fallback_samples,
                     pct(c.texcoord.fallback_samples, c.texcoord.samples), c.texcoord.degenerate_spans,
                     c.texcoord.additive_steps);
    s += fmt::format("tangent   {} transforms; fallback (N near +-z): {} ({:.4f}%)\n", c.tangent.samples,
                     c.tangent.fallback_samples, pct(c.tangent.fallback_samples, c.tangent.samples));
    s += fmt::format("relief    {} samples; fallback (grazing parallax -> pom): {} ({:.4f}%); height fetches {}\n",
                     c.relief.samples, c.relief.fallback_samples, pct(c.relief.fallback_samples, c.relief.samples),
                     c.relief.height_fetches);
    s += fmt::format("brdf      {} evaluations; fallback (n < k -> pow): {}\n", c.brdf_samples, c.brdf_fallback_samples);
    return s;
}

}  // namespace relief
