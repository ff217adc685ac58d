// MikkTSpace-compatible tangents and the seed's normal-only frame.
//
// MikkTSpace is implemented here from Mikkelsen's specification (M. Mikkelsen, "Simulation of
// Wrinkled Surfaces Revisited", MSc thesis, 2008, and the behaviour documented in the
// reference mikktspace.h; notes: shared/notes/anchors-bakers.md section 4). The steps, and the
// float arithmetic inside them, follow the reference's order so a renderer using the reference
// implementation decodes our maps with the same frames:
//   1. weld corners by exact (position, normal, UV) value;
//   2. drop triangles with two equal positions ("degenerate"), keep the others in order;
//   3. per triangle, the UV-derivative directions dP/ds, dP/dt (thesis eq. 18, 19) and the
//      orientation flag sign(UV area); triangles whose UV area or derivatives vanish
//      (|x| <= FLT_MIN) are "group with any";
//   4. neighbours through welded edges of opposite direction;
//   5. groups: the corners around one welded vertex reachable through welded edges with the
//      same orientation, "group with any" triangles taking the orientation of the first group
//      that reaches them (the one order dependency MikkTSpace has);
//   6. per group: sum over its triangles of the per-triangle tangent projected into the
//      vertex's normal plane and normalized, weighted by the corner angle measured between the
//      projected edges; normalize. The default angular threshold (180 degrees) is applied:
//      a triangle leaves another's subgroup only when their projected derivatives are exactly
//      antiparallel;
//   7. degenerate triangles copy the tangent of the first good corner with the same welded
//      vertex.
// Deliberate differences from the reference, all in cases where it would emit an unusable
// frame: a corner no group reaches (or whose group sums to zero) gets the normal-only frame's
// tangent with sign +1 instead of (1, 0, 0) with sign -1, which is not orthogonal to the
// normal; vectors too small or too large to normalize in float are normalized in double
// instead of producing Inf/NaN; any non-finite result falls back the same way. The
// threshold's subgroup test is skipped for groups of more than kMaxSubgroupTest triangles
// (quadratic cost; it only matters for exactly antiparallel derivatives).
#include <fmt/format.h>

#include "mesh/tangent_frames.h"

#include "core/error.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace relief {

namespace {

constexpr int32_t kNone = -1;
constexpr std::size_t kMaxSubgroupTest = 256;

// Float helpers with the reference's operation order (so results agree to the bit where
// the compiler does not contract multiply-adds, which it does not on x86-64 without -mfma).
bool not_zero(float x) { return std::fabs(x) > FLT_MIN; }
bool not_zero(const Vec3& v) { return not_zero(v.x) || not_zero(v.y) || not_zero(v.z); }
float dot3(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 scale(float s, const Vec3& v) { return Vec3(s * v.x, s * v.y, s * v.z); }

// Normalizes v as the reference does (v * (1 / |v|)) when that is representable; vectors
// whose squared length underflows or overflows in float are normalized in double instead.
Vec3 unit(const Vec3& v) {
    const float len = std::sqrt(dot3(v, v));
    if (len > 0.0f && std::isfinite(len)) return scale(1.0f / len, v);
    const DVec3 d(v);
    const double dl = glm::length(d);
    if (!(dl > 0.0) || !std::isfinite(dl)) return v;
    return Vec3(d / dl);
}
// Normalizes only when not (numerically) zero, as the reference's "if VNotZero" guards.
Vec3 unit_if_not_zero(const Vec3& v) { return not_zero(v) ? unit(v) : v; }
// v minus its component along n: the projection into the plane of the unit normal n.
Vec3 project(const Vec3& v, const Vec3& n) { return v - scale(dot3(n, v), n); }

// Canonical bit pattern of a float for welding: -0 and +0 compare equal, as they do in the
// reference's == comparisons (inputs are finite, checked beforehand).
uint32_t weld_bits(float x) {
    x += 0.0f;  // -0 + 0 = +0 in round-to-nearest
    uint32_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
}

struct TriInfo {
    int32_t neighbor[3] = {kNone, kNone, kNone};  ///< across edge (k, k+1)
    int32_t group[3] = {kNone, kNone, kNone};     ///< group of corner k
    Vec3 os{0.0f}, ot{0.0f};  ///< unit dP/ds, dP/dt (zero when undefined)
    bool preserving = false;  ///< UV area > 0
    bool any = true;          ///< "group with any": no usable UV derivatives
};

struct Group {
    uint32_t rep = 0;         ///< welded corner index shared by the group's corners
    bool preserving = false;
    std::size_t first = 0;    ///< range in the member buffer
    std::size_t count = 0;
};

Tangent fallback_tangent(const Vec3& n) { return Tangent(normal_only_frame(n).t, 1.0f); }

void check_input(const Mesh& mesh) {
    check_mesh_invariants(mesh);
    if (!mesh.has_uvs())
        throw Error(fmt::format("{}: MikkTSpace tangents need texture coordinates (the mesh has none)",
                                mesh.name));
    if (!mesh.has_normals())
        throw Error(fmt::format("{}: MikkTSpace tangents need vertex normals (the mesh has none)",
                                mesh.name));
    if (mesh.triangle_count() > static_cast<std::size_t>(std::numeric_limits<int32_t>::max() / 3))
        throw Error(fmt::format("{}: {} triangles is too many for tangent generation", mesh.name,
                                mesh.triangle_count()));
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) {
            if (!is_finite(mesh.uv(t, k)))
                throw Error(fmt::format("{}: face {}: non-finite texture coordinate", mesh.name, t + 1));
            if (!is_finite(mesh.normal(t, k)))
                throw Error(fmt::format("{}: face {}: non-finite normal", mesh.name, t + 1));
        }
}

}  // namespace

std::vector<Tangent> mesh_tangents(const Mesh& mesh) {
    if (mesh.has_tangents()) {
        if (mesh.tangents.size() != 3 * mesh.triangle_count())
            throw Error(mesh.name + ": stored tangents do not match the triangles (one per corner)", ErrorKind::Internal);
        return mesh.tangents;
    }
    return compute_mikktspace_tangents(mesh);
}

std::vector<Tangent> compute_mikktspace_tangents(const Mesh& mesh) {
    check_input(mesh);
    const std::size_t tri_count = mesh.triangle_count();
    const std::size_t corner_count = 3 * tri_count;
    std::vector<Tangent> out(corner_count);
    if (tri_count == 0) return out;

    auto pos = [&](std::size_t c) { return mesh.position(c / 3, static_cast<int>(c % 3)); };
    auto nrm = [&](std::size_t c) { return mesh.normal(c / 3, static_cast<int>(c % 3)); };
    auto tex = [&](std::size_t c) { return mesh.uv(c / 3, static_cast<int>(c % 3)); };

    // 1. Weld: rep[c] = the lowest corner index with the same (position, normal, UV) value.
    // Corners are sorted by a hash of the canonical bit patterns (ties by index); within a
    // run of equal hashes each corner takes the rep of the first earlier corner whose
    // values are equal, so hash collisions cannot merge different values.
    auto weld_key = [&](std::size_t c) {
        const Vec3 p = pos(c), n = nrm(c);
        const Vec2 u = tex(c);
        return std::array<uint32_t, 8>{weld_bits(p.x), weld_bits(p.y), weld_bits(p.z), weld_bits(n.x),
                                       weld_bits(n.y), weld_bits(n.z), weld_bits(u.x), weld_bits(u.y)};
    };
    struct Hashed {
        uint64_t hash;
        uint32_t corner;
    };
    std::vector<Hashed> hashed(corner_count);
    for (std::size_t c = 0; c < corner_count; ++c) {
        uint64_t h = 0x9E3779B97F4A7C15ull;
        for (uint32_t w : weld_key(c)) {  // splitmix64-style mixing of each word
            h ^= w;
            h *= 0xBF58476D1CE4E5B9ull;
            h ^= h >> 31;
        }
        hashed[c] = {h, static_cast<uint32_t>(c)};
    }
    std::sort(hashed.begin(), hashed.end(), [](const Hashed& a, const Hashed& b) {
        return a.hash != b.hash ? a.hash < b.hash : a.corner < b.corner;
    });
    std::vector<uint32_t> rep(corner_count);
    for (std::size_t begin = 0; begin < corner_count;) {
        std::size_t end = begin + 1;
        while (end < corner_count && hashed[end].hash == hashed[begin].hash) ++end;
        for (std::size_t i = begin; i < end; ++i) {
            const uint32_t c = hashed[i].corner;
            rep[c] = c;
            if (i == begin) continue;
            const auto key = weld_key(c);
            for (std::size_t j = begin; j < i; ++j)
                if (weld_key(hashed[j].corner) == key) {
                    rep[c] = rep[hashed[j].corner];
                    break;
                }
        }
        begin = end;
    }
    hashed.clear();
    hashed.shrink_to_fit();

    // 2. Degenerate triangles: two exactly equal positions.
    std::vector<uint8_t> degenerate(tri_count, 0);
    for (std::size_t t = 0; t < tri_count; ++t) {
        const Vec3 p0 = mesh.position(t, 0), p1 = mesh.position(t, 1), p2 = mesh.position(t, 2);
        degenerate[t] = (p0 == p1 || p0 == p2 || p1 == p2) ? 1 : 0;
    }

    // 3. Per-triangle derivative directions and orientation (thesis eq. 18, 19).
    std::vector<TriInfo> info(tri_count);
    for (std::size_t f = 0; f < tri_count; ++f) {
        if (degenerate[f]) continue;
        TriInfo& ti = info[f];
        const Vec3 v1 = pos(rep[3 * f]), v2 = pos(rep[3 * f + 1]), v3 = pos(rep[3 * f + 2]);
        const Vec2 t1 = tex(rep[3 * f]), t2 = tex(rep[3 * f + 1]), t3 = tex(rep[3 * f + 2]);
        const float t21x = t2.x - t1.x, t21y = t2.y - t1.y;
        const float t31x = t3.x - t1.x, t31y = t3.y - t1.y;
        const Vec3 d1 = v2 - v1, d2 = v3 - v1;
        const float signed_area2 = t21x * t31y - t21y * t31x;
        const Vec3 os = scale(t31y, d1) - scale(t21y, d2);
        const Vec3 ot = scale(-t31x, d1) + scale(t21x, d2);
        ti.preserving = signed_area2 > 0.0f;
        if (not_zero(signed_area2)) {
            const float abs_area = std::fabs(signed_area2);
            const float len_s = std::sqrt(dot3(os, os)), len_t = std::sqrt(dot3(ot, ot));
            const float sign = ti.preserving ? 1.0f : -1.0f;
            // The sign makes os the true dP/du direction for mirrored triangles too.
            if (not_zero(len_s)) ti.os = len_s > 0.0f && std::isfinite(len_s) ? scale(sign / len_s, os)
                                                                               : scale(sign, unit(os));
            if (not_zero(len_t)) ti.ot = len_t > 0.0f && std::isfinite(len_t) ? scale(sign / len_t, ot)
                                                                               : scale(sign, unit(ot));
            const float mag_s = len_s / abs_area, mag_t = len_t / abs_area;
            if (not_zero(mag_s) && not_zero(mag_t)) ti.any = false;
        }
    }

    // 4. Neighbours: welded edges of opposite direction. Edges sorted by (min, max, face);
    // each unpaired edge pairs with the next unpaired opposite one of the same key (the
    // reference's rule, which also decides non-manifold edges deterministically).
    struct Edge {
        uint32_t lo, hi, face;
        uint8_t k;
    };
    std::vector<Edge> edges;
    edges.reserve(corner_count);
    for (std::size_t f = 0; f < tri_count; ++f) {
        if (degenerate[f]) continue;
        for (int k = 0; k < 3; ++k) {
            const uint32_t a = rep[3 * f + k], b = rep[3 * f + (k + 1) % 3];
            edges.push_back({std::min(a, b), std::max(a, b), static_cast<uint32_t>(f), static_cast<uint8_t>(k)});
        }
    }
    std::sort(edges.begin(), edges.end(), [](const Edge& a, const Edge& b) {
        if (a.lo != b.lo) return a.lo < b.lo;
        if (a.hi != b.hi) return a.hi < b.hi;
        return a.face < b.face;
    });
    for (std::size_t i = 0; i < edges.size(); ++i) {
        const Edge& ea = edges[i];
        if (info[ea.face].neighbor[ea.k] != kNone) continue;
        const uint32_t a0 = rep[3 * ea.face + ea.k], a1 = rep[3 * ea.face + (ea.k + 1) % 3];
        for (std::size_t j = i + 1; j < edges.size() && edges[j].lo == ea.lo && edges[j].hi == ea.hi; ++j) {
            const Edge& eb = edges[j];
            const uint32_t b0 = rep[3 * eb.face + eb.k], b1 = rep[3 * eb.face + (eb.k + 1) % 3];
            if (a0 == b1 && a1 == b0 && info[eb.face].neighbor[eb.k] == kNone) {
                info[ea.face].neighbor[ea.k] = static_cast<int32_t>(eb.face);
                info[eb.face].neighbor[eb.k] = static_cast<int32_t>(ea.face);
                break;
            }
        }
    }
    edges.clear();
    edges.shrink_to_fit();

    // 5. Groups, grown depth-first (left edge before right edge, as the reference recurses;
    // an explicit stack keeps the same visiting order without deep recursion on big fans).
    std::vector<Group> groups;
    std::vector<uint32_t> members;
    members.reserve(corner_count);
    std::vector<uint32_t> stack;
    auto corner_of = [&](std::size_t f, uint32_t r) {
        for (int k = 0; k < 3; ++k)
            if (rep[3 * f + k] == r) return k;
        return -1;
    };
    for (std::size_t f = 0; f < tri_count; ++f) {
        if (degenerate[f] || info[f].any) continue;
        for (int i = 0; i < 3; ++i) {
            if (info[f].group[i] != kNone) continue;
            const int32_t g = static_cast<int32_t>(groups.size());
            Group grp;
            grp.rep = rep[3 * f + i];
            grp.preserving = info[f].preserving;
            grp.first = members.size();
            groups.push_back(grp);
            stack.assign(1, static_cast<uint32_t>(f));
            while (!stack.empty()) {
                const uint32_t y = stack.back();
                stack.pop_back();
                TriInfo& ty = info[y];
                const int k = corner_of(y, grp.rep);
                if (k < 0 || ty.group[k] != kNone) continue;
                if (ty.any && ty.group[0] == kNone && ty.group[1] == kNone && ty.group[2] == kNone)
                    ty.preserving = grp.preserving;  // first group to reach it decides
                if (ty.preserving != grp.preserving) continue;
                members.push_back(y);
                ty.group[k] = g;
                const int32_t left = ty.neighbor[k], right = ty.neighbor[(k + 2) % 3];
                if (right != kNone) stack.push_back(static_cast<uint32_t>(right));
                if (left != kNone) stack.push_back(static_cast<uint32_t>(left));
            }
            groups[g].count = members.size() - groups[g].first;
        }
    }

    // 6. One tangent per (sub)group.
    std::vector<uint8_t> written(corner_count, 0);
    std::vector<Vec3> proj_s, proj_t;
    std::vector<uint32_t> sub;
    // Subgroups already evaluated for the current group: member lists stored flat.
    std::vector<uint32_t> cache_members;
    std::vector<std::pair<std::size_t, std::size_t>> cache_ranges;
    std::vector<Vec3> cache_tangents;
    for (const Group& grp : groups) {
        const Vec3 n = nrm(grp.rep);
        const uint32_t* mem = members.data() + grp.first;
        const std::size_t count = grp.count;
        proj_s.resize(count);
        proj_t.resize(count);
        for (std::size_t a = 0; a < count; ++a) {
            proj_s[a] = unit_if_not_zero(project(info[mem[a]].os, n));
            proj_t[a] = unit_if_not_zero(project(info[mem[a]].ot, n));
        }
        // Angle-weighted sum of the projected tangents of the listed triangles.
        auto evaluate = [&](const std::vector<uint32_t>& list) {
            Vec3 sum(0.0f);
            for (uint32_t f : list) {
                const TriInfo& ti = info[f];
                if (ti.any) continue;
                const int k = corner_of(f, grp.rep);
                const Vec3 os = unit_if_not_zero(project(ti.os, n));
                const Vec3 p0 = pos(rep[3 * f + (k + 2) % 3]), p1 = pos(rep[3 * f + k]),
                           p2 = pos(rep[3 * f + (k + 1) % 3]);
                const Vec3 e1 = unit_if_not_zero(project(p0 - p1, n));
                const Vec3 e2 = unit_if_not_zero(project(p2 - p1, n));
                const float c = std::clamp(dot3(e1, e2), -1.0f, 1.0f);
                const float angle = static_cast<float>(std::acos(static_cast<double>(c)));
                sum = sum + scale(angle, os);
            }
            return unit_if_not_zero(sum);
        };
        auto emit = [&](uint32_t f, const Vec3& t) {
            const int k = corner_of(f, grp.rep);
            const std::size_t c = 3 * static_cast<std::size_t>(f) + static_cast<std::size_t>(k);
            out[c] = not_zero(t) && is_finite(t) ? Tangent(t, grp.preserving ? 1.0f : -1.0f) : fallback_tangent(n);
            written[c] = 1;
        };
        if (count > kMaxSubgroupTest) {  // one subgroup: the whole group
            sub.assign(mem, mem + count);
            std::sort(sub.begin(), sub.end());
            const Vec3 t = evaluate(sub);
            for (std::size_t a = 0; a < count; ++a) emit(mem[a], t);
            continue;
        }
        cache_members.clear();
        cache_ranges.clear();
        cache_tangents.clear();
        for (std::size_t a = 0; a < count; ++a) {
            const uint32_t f = mem[a];
            sub.clear();
            for (std::size_t b = 0; b < count; ++b) {
                const uint32_t t = mem[b];
                // Threshold 180 degrees: cos > cos(180) = -1 unless exactly antiparallel.
                const bool join = info[f].any || info[t].any || f == t ||
                                  (dot3(proj_s[a], proj_s[b]) > -1.0f && dot3(proj_t[a], proj_t[b]) > -1.0f);
                if (join) sub.push_back(t);
            }
            std::sort(sub.begin(), sub.end());
            std::size_t hit = 0;
            while (hit < cache_ranges.size() &&
                   !(cache_ranges[hit].second == sub.size() &&
                     std::equal(sub.begin(), sub.end(), cache_members.begin() + cache_ranges[hit].first)))
                ++hit;
            if (hit == cache_ranges.size()) {
                cache_ranges.emplace_back(cache_members.size(), sub.size());
                cache_members.insert(cache_members.end(), sub.begin(), sub.end());
                cache_tangents.push_back(evaluate(sub));
            }
            emit(f, cache_tangents[hit]);
        }
    }

    // Corners no group reached ("group with any" triangles with no good neighbour).
    for (std::size_t f = 0; f < tri_count; ++f) {
        if (degenerate[f]) continue;
        for (int k = 0; k < 3; ++k)
            if (!written[3 * f + k]) {
                out[3 * f + k] = fallback_tangent(nrm(3 * f + k));
                written[3 * f + k] = 1;
            }
    }

    // 7. Degenerate triangles: copy from the first good corner with the same welded vertex.
    std::vector<int32_t> first_good(corner_count, kNone);
    for (std::size_t c = 0; c < corner_count; ++c)
        if (!degenerate[c / 3] && first_good[rep[c]] == kNone) first_good[rep[c]] = static_cast<int32_t>(c);
    for (std::size_t c = 0; c < corner_count; ++c) {
        if (!degenerate[c / 3]) continue;
        const int32_t src = first_good[rep[c]];
        out[c] = src != kNone ? out[static_cast<std::size_t>(src)] : fallback_tangent(nrm(c));
    }
    return out;
}

Frame normal_only_frame(const Vec3& n) {
    // s = |(n.x, n.y)| from the small components themselves: 1 / sqrt(1 - n.z^2) would lose
    // all precision in float near the pole (digest 10.7).
    const float s = std::sqrt(n.x * n.x + n.y * n.y);
    Frame f;
    f.n = n;
    if (!(s >= kNormalOnlyPoleEpsilon)) {
        // Pole fallback: t = (1, 0, 0) made orthogonal to n (a change below 1e-6 here, and
        // none at exactly +-z), b = n x t, so (t, b, n) stays a proper rotation.
        const DVec3 dn(n);
        const DVec3 dt = DVec3(1.0, 0.0, 0.0) - dn.x * dn;
        const double len = glm::length(dt);
        f.t = len > 0.0 ? Vec3(dt / len) : Vec3(1.0f, 0.0f, 0.0f);
        f.b = glm::cross(n, f.t);
        return f;
    }
    const float inv = 1.0f / s;
    const float ca = n.x * inv, sa = n.y * inv;  // cos and sin of the normal's azimuth
    // t = (-n.y, n.x, 0) / s; b = (-n.z n.x / s, -n.z n.y / s, s); t x b = n (det +1).
    f.t = Vec3(-sa, ca, 0.0f);
    f.b = Vec3(-n.z * ca, -n.z * sa, s);
    return f;
}

}  // namespace relief
