// The maps of docs/maps.md against closed forms: ambient occlusion beside a wall and in a
// V-groove (and its Monte Carlo error against the number of rays), mean curvature of
// spheres and tori at several tessellations, thickness of slabs, curvature from a normal
// map of a paraboloid. Scenes are built here, in code.
#include "bake/hemisphere_samples.h"
#include "bake/normal_map_curvature.h"
#include "bake/ray_bake.h"
#include "core/error.h"
#include "mesh/assets.h"
#include "mesh/mean_curvature.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

using namespace relief;

namespace {

// ---- scene building -------------------------------------------------------------------

// Appends the quad a, b, c, d (counter-clockwise seen from its front) with the flat normal n
// and the given UVs (or (0, 0) when the mesh has none).
void add_quad(Mesh& m, const DVec3& a, const DVec3& b, const DVec3& c, const DVec3& d, const DVec3& n,
              const std::array<Vec2, 4>* uv = nullptr) {
    const uint32_t p0 = static_cast<uint32_t>(m.positions.size());
    for (const DVec3& p : {a, b, c, d}) m.positions.push_back(Vec3(p));
    const uint32_t n0 = static_cast<uint32_t>(m.normals.size());
    m.normals.push_back(Vec3(glm::normalize(n)));
    m.triangles.push_back({p0, p0 + 1, p0 + 2});
    m.triangles.push_back({p0, p0 + 2, p0 + 3});
    m.normal_tris.push_back({n0, n0, n0});
    m.normal_tris.push_back({n0, n0, n0});
    if (uv) {
        const uint32_t u0 = static_cast<uint32_t>(m.uvs.size());
        for (const Vec2& t : *uv) m.uvs.push_back(t);
        m.uv_tris.push_back({u0, u0 + 1, u0 + 2});
        m.uv_tris.push_back({u0, u0 + 2, u0 + 3});
    }
}

// The rectangle [x0, x1] x [y0, y1] of the plane z = 0, facing +z, UVs over [0, 1]^2.
Mesh floor_patch(double x0, double x1, double y0, double y1) {
    Mesh m;
    m.name = "floor-patch";
    const std::array<Vec2, 4> uv{Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1)};
    add_quad(m, {x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0}, {0, 0, 1}, &uv);
    return m;
}

// A V-groove along y: wall A is the plane z = 0 for x >= 0 (facing +z), wall B rises from
// the apex line x = z = 0 at `alpha` from A over the open side (alpha = 90 deg: a vertical
// wall standing on the floor). Both extend `reach` beyond every point the bake samples
// (x <= x1, |y| <= half_y), so within the AO distance they are infinite.
Mesh v_groove(double alpha, double x1, double half_y, double reach) {
    Mesh m;
    m.name = "v-groove";
    const double y0 = -half_y - reach, y1 = half_y + reach, xa = x1 + reach, lb = x1 + reach;
    add_quad(m, {0, y0, 0}, {xa, y0, 0}, {xa, y1, 0}, {0, y1, 0}, {0, 0, 1});
    const DVec3 b(std::cos(alpha), 0, std::sin(alpha)), nb(std::sin(alpha), 0, -std::cos(alpha));
    const DVec3 o0(0, y0, 0), o1(0, y1, 0);
    add_quad(m, o0, o1, o1 + lb * b, o0 + lb * b, nb);
    return m;
}

// ---- closed forms ------------------------------------------------------------------------

// Cosine-weighted visibility of a point on wall A of the V-groove of opening alpha
// (0 < alpha <= 90 deg) at distance s from the apex, when occluders count up to distance D.
//
// Derivation. Cosine-weighted directions w = (w_x, w_y, w_z) about A's normal +z project to
// points (w_x, w_y) uniformly distributed on the unit disk (Malley's method), so the
// visibility is 1 - (area of the disk's occluded set) / pi. B lies in the plane through the
// apex with unit normal m = (sin a, 0, -cos a); the point P = (s, 0, 0) is s sin a from it.
// A ray P + t w (w_z >= 0) meets B's half-plane (not its extension below the apex, which
// lies at z < 0) iff -m.w > 0, at t = s sin a / (-m.w), so it is occluded within D iff
//     w_z cos a - w_x sin a >= k,   k = s sin a / D.
// On the chord of the disk at height y (half-length rho = sqrt(1 - y^2)) write
// w_x = rho cos(psi), w_z = rho sin(psi), psi in [0, pi]: the condition is
// rho sin(psi - a) >= k, i.e. psi in [a + d, a + pi - d] with d = asin(k / rho) (k <= rho),
// cut at psi = pi. The chord's occluded length is the integral of rho sin(psi) dpsi:
//     rho (1 + cos(a + d))    if d <= a   (i.e. rho >= k / sin a),
//     2 rho cos(a) cos(d)     if a < d    (k <= rho < k / sin a),
// and rho cos(a + d) = cos(a) sqrt(rho^2 - k^2) - k sin(a). With
// F(R, Y) = integral over |y| <= Y of sqrt(R^2 - y^2) dy = Y sqrt(R^2 - Y^2) + R^2 asin(Y / R),
// R' = sqrt(1 - k^2), Y1 = sqrt(max(0, 1 - k^2 / sin^2 a)), Y0 = R':
//     occluded area = cos a F(R', Y1) - 2 k sin a Y1 + F(1, Y1) + 2 cos a (F(R', Y0) - F(R', Y1)).
// Checks: D -> infinity (k = 0) gives visibility (1 - cos a) / 2 = sin^2(a / 2), the
// classic wedge result; a = 90 deg (a wall at distance s beside a floor) gives the disk
// segment: 1 - (acos k - k sqrt(1 - k^2)) / pi.
double groove_visibility(double alpha, double s, double D) {
    const double k = s * std::sin(alpha) / D;
    if (k >= 1.0) return 1.0;
    auto F = [](double R, double Y) {
        if (Y <= 0.0) return 0.0;
        Y = std::min(Y, R);
        return Y * std::sqrt(std::max(0.0, R * R - Y * Y)) + R * R * std::asin(std::min(1.0, Y / R));
    };
    const double sa = std::sin(alpha), ca = std::cos(alpha);
    const double Rp = std::sqrt(1.0 - k * k);
    const double Y1 = std::sqrt(std::max(0.0, 1.0 - (k * k) / (sa * sa)));
    const double area = ca * F(Rp, Y1) - 2.0 * k * sa * Y1 + F(1.0, Y1) + 2.0 * ca * (F(Rp, Rp) - F(Rp, Y1));
    return 1.0 - area / kPi;
}

// Mean curvature of the torus (major radius R, minor r, outward normals) at the angle v
// around the tube (v = 0 on the outer equator): the principal curvatures are 1/r along the
// tube's circle and cos(v) / (R + r cos v) along the ring, so
//     H = (R + 2 r cos v) / (2 r (R + r cos v)).
double torus_mean_curvature(double R, double r, double v) {
    return (R + 2 * r * std::cos(v)) / (2 * r * (R + r * std::cos(v)));
}
double torus_angle(const DVec3& p, double R) { return std::atan2(p.z, std::hypot(p.x, p.y) - R); }

struct ErrorStats {
    double mean = 0, max = 0;
    int64_t n = 0;
    void add(double e) {
        mean += e;
        max = std::max(max, e);
        ++n;
    }
    void finish() { mean = n ? mean / n : 0; }
};

// Least-squares fit of log(err) = log(C) - p log(N).
struct PowerFit {
    double constant = 0, exponent = 0;
};
PowerFit fit_power(const std::vector<double>& n, const std::vector<double>& err) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double m = double(n.size());
    for (std::size_t i = 0; i < n.size(); ++i) {
        const double x = std::log(n[i]), y = std::log(err[i]);
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
    }
    const double slope = (m * sxy - sx * sy) / (m * sxx - sx * sx);
    return {std::exp((sy - slope * sx) / m), -slope};
}

// Bakes the ambient occlusion of wall A's strip x in [x0, x1], |y| <= half_y, of the
// V-groove, and returns (visibility from the bake, closed form) per baked texel.
struct AoSamples {
    std::vector<double> baked, exact;
};
AoSamples bake_groove_ao(double alpha, int rays, double D, int nthreads = 0) {
    const double x0 = 0.05, x1 = 1.0, half_y = 0.25;
    const Mesh low = floor_patch(x0, x1, -half_y, half_y);
    const Mesh high = v_groove(alpha, x1, half_y, 1.2 * D);
    BakeSettings s;
    s.width = 64;
    s.height = 16;
    s.want_tangent = s.want_object = s.want_coverage = s.want_distance = false;
    s.want_ao = s.want_position = true;
    s.ao.rays = rays;
    s.ao.distance = D;
    s.front_world = s.back_world = 0.01;
    s.nthreads = nthreads;
    const BakeResult r = bake_from_high(low, nullptr, high, s);
    AoSamples out;
    for (std::size_t i = 0; i < r.texel_state.size(); ++i) {
        if (r.texel_state[i] != TexelState::Baked) continue;
        const double x = r.position.pixels[3 * i];
        out.baked.push_back(r.ao.pixels[i]);
        out.exact.push_back(groove_visibility(alpha, x, D));
    }
    return out;
}

// Monte Carlo study of one scene: mean |error| per ray count, the fitted power law, and
// what independent (unstratified) samples would give: E|err| = sqrt(2 / pi) sqrt(V (1 - V) / N)
// for each texel's Bernoulli visibility V (normal approximation), averaged over the texels.
void ao_convergence(const char* scene, double alpha) {
    const double D = 1.0;
    const std::vector<int> counts{4, 16, 64, 256, 1024};
    std::vector<double> ns, errs;
    double iid_constant = 0;
    for (int n : counts) {
        const AoSamples a = bake_groove_ao(alpha, n, D);
        ASSERT_EQ(a.baked.size(), std::size_t(64 * 16));
        double abs_sum = 0, signed_sum = 0, iid = 0;
        for (std::size_t i = 0; i < a.baked.size(); ++i) {
            abs_sum += std::abs(a.baked[i] - a.exact[i]);
            signed_sum += a.baked[i] - a.exact[i];
            iid += std::sqrt(2.0 / kPi) * std::sqrt(a.exact[i] * (1.0 - a.exact[i]));
        }
        const double mean_abs = abs_sum / a.baked.size(), mean_signed = signed_sum / a.baked.size();
        iid_constant = iid / a.baked.size();
        std::printf("%s, %3d rays: mean |AO error| %.6f (x sqrt(N) = %.4f), mean signed error %+.6f, "
                    "independent samples would give %.6f\n",
                    scene, n, mean_abs, mean_abs * std::sqrt(double(n)), mean_signed,
                    iid_constant / std::sqrt(double(n)));
        // Stratified samples never do worse than independent ones (a margin for the 1,024-texel mean).
        EXPECT_LT(mean_abs, 1.1 * iid_constant / std::sqrt(double(n))) << n;
        // Unbiased: the signed errors average out (measured |mean| <= 0.002 at 4 rays, 3e-5 at 1,024).
        EXPECT_LT(std::abs(mean_signed), 0.5 * mean_abs + 1e-4) << n;
        ns.push_back(n);
        errs.push_back(mean_abs);
    }
    const PowerFit f = fit_power(ns, errs);
    std::printf("%s: mean |error| = %.4f N^-%.3f (least squares over N = 4 .. 1024); independent samples: "
                "%.4f N^-0.5\n", scene, f.constant, f.exponent, iid_constant);
    // At least the 1/sqrt(N) of Monte Carlo (stratification only makes it steeper).
    EXPECT_GT(f.exponent, 0.45);
    EXPECT_LT(f.exponent, 1.1);
}

}  // namespace

// ---- ambient occlusion ---------------------------------------------------------------------

TEST(AoValidation, ClosedFormsAgreeWithEachOther) {
    // The V-groove formula at 90 deg is the wall's disk segment, and with D -> infinity the
    // classic wedge visibility sin^2(alpha / 2).
    for (double s : {0.0, 0.1, 0.37, 0.8, 0.999}) {
        const double k = s;
        EXPECT_NEAR(groove_visibility(kPi / 2, s, 1.0), 1.0 - (std::acos(k) - k * std::sqrt(1 - k * k)) / kPi, 1e-12);
    }
    for (double a : {0.3, 0.7, 1.0, kPi / 3, kPi / 2})
        EXPECT_NEAR(groove_visibility(a, 0.5, 1e9), std::pow(std::sin(a / 2), 2), 1e-8) << a;
    // And a brute-force quadrature of the occlusion condition over the disk (2,000^2 cells).
    for (double a : {kPi / 6, kPi / 3, kPi / 2})
        for (double s : {0.1, 0.4, 0.9}) {
            const double k = s * std::sin(a);
            const int n = 2000;
            int64_t inside = 0, occluded = 0;
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) {
                    const double x = -1 + (i + 0.5) * 2.0 / n, y = -1 + (j + 0.5) * 2.0 / n;
                    if (x * x + y * y >= 1) continue;
                    ++inside;
                    if (std::sqrt(1 - x * x - y * y) * std::cos(a) - x * std::sin(a) >= k) ++occluded;
                }
            EXPECT_NEAR(groove_visibility(a, s, 1.0), 1.0 - double(occluded) / inside, 2e-4) << a << " " << s;
        }
}

TEST(AoValidation, WallBesideAFloorConvergesToTheClosedForm) { ao_convergence("wall (90 deg)", kPi / 2); }

TEST(AoValidation, VGrooveConvergesToTheClosedForm) { ao_convergence("V-groove 60 deg", kPi / 3); }

TEST(AoValidation, NoSelfOcclusionDeterminismAndOptions) {
    // A lone plane is unoccluded everywhere (no ray may hit the triangle it leaves), tilted,
    // far from the origin or not; the map is the same for 1 and 2 threads.
    for (const double shift : {0.0, 37.0, 300.0}) {
        Mesh low = floor_patch(-1, 1, -1, 1), high = floor_patch(-3, 3, -3, 3);
        const glm::dmat3 rot(DVec3(0.8, 0.0, 0.6), DVec3(0.0, 1.0, 0.0), DVec3(-0.6, 0.0, 0.8));
        for (Mesh* m : {&low, &high}) {
            for (Vec3& p : m->positions) p = Vec3(rot * DVec3(p) + DVec3(shift, -shift, 0.5 * shift));
            for (Vec3& n : m->normals) n = Vec3(rot * DVec3(n));
        }
        BakeSettings s;
        s.width = s.height = 32;
        s.want_ao = s.want_bent = s.want_thickness = true;
        s.ao.rays = 64;
        s.ao.distance = 10.0;
        s.thickness.rays = 8;
        s.thickness.distance = 1.0;
        const BakeResult r = bake_from_high(low, nullptr, high, s);
        double min_ao = 1.0, min_thick = 1.0, worst_bent = 0.0;
        for (std::size_t i = 0; i < r.texel_state.size(); ++i) {
            if (r.texel_state[i] != TexelState::Baked) continue;
            min_ao = std::min(min_ao, double(r.ao.pixels[i]));
            min_thick = std::min(min_thick, double(r.thickness.pixels[i]));
            // An unoccluded plane's bent normal is the mean cosine-weighted direction: the normal.
            const float* b = &r.bent.pixels[3 * i];
            worst_bent = std::max(worst_bent, angle_deg(Vec3(b[0], b[1], b[2]), Vec3(0, 0, 1)));
        }
        EXPECT_EQ(min_ao, 1.0) << shift;
        EXPECT_EQ(min_thick, 1.0) << shift;  // nothing behind the plane: as thick as the distance
        EXPECT_LT(worst_bent, 3.0) << shift;  // 64 rays: the mean direction wanders a little
        std::printf("plane shifted by %g: min AO %.6f, worst bent-normal tilt %.3f deg\n", shift, min_ao, worst_bent);
    }
    const AoSamples one = bake_groove_ao(kPi / 3, 16, 1.0, 1), two = bake_groove_ao(kPi / 3, 16, 1.0, 2);
    EXPECT_EQ(one.baked, two.baked);

    // Ignore back faces: the groove's wall B seen from behind occludes nothing. Flip B.
    {
        const double x0 = 0.05, x1 = 1.0;
        const Mesh low = floor_patch(x0, x1, -0.25, 0.25);
        Mesh high = v_groove(kPi / 2, x1, 0.25, 1.2);
        for (std::size_t t = 2; t < 4; ++t) std::swap(high.triangles[t][1], high.triangles[t][2]);
        BakeSettings s;
        s.width = 32;
        s.height = 8;
        s.want_ao = true;
        s.ao.rays = 16;
        s.ao.distance = 1.0;
        const BakeResult seen = bake_from_high(low, nullptr, high, s);
        s.ao.ignore_backfaces = true;
        const BakeResult ignored = bake_from_high(low, nullptr, high, s);
        double mean_seen = 0, min_ignored = 1;
        int n = 0;
        for (std::size_t i = 0; i < seen.texel_state.size(); ++i) {
            if (seen.texel_state[i] != TexelState::Baked) continue;
            mean_seen += seen.ao.pixels[i];
            min_ignored = std::min(min_ignored, double(ignored.ao.pixels[i]));
            ++n;
        }
        EXPECT_LT(mean_seen / n, 0.9);
        EXPECT_EQ(min_ignored, 1.0);
    }
    // A ground plane under a plate that faces down from height h: the ground is met at
    // t = h / cos(theta), within D when cos(theta) >= h / D, so the open fraction is
    // P(cos(theta) < h / D) = (h / D)^2 for cosine-weighted directions (sin^2(theta) is
    // uniform on [0, 1]). The ground plane lies at the bottom of the high poly's box: a small
    // marker quad far away (beyond D) puts that bottom at z = 0.
    {
        const double h = 0.4, D = 1.0;
        Mesh low, high;
        const std::array<Vec2, 4> uv{Vec2(0, 0), Vec2(0, 1), Vec2(1, 1), Vec2(1, 0)};
        add_quad(low, {-1, -1, h}, {-1, 1, h}, {1, 1, h}, {1, -1, h}, {0, 0, -1}, &uv);
        low.name = "underside";
        add_quad(high, {-5, -5, h}, {-5, 5, h}, {5, 5, h}, {5, -5, h}, {0, 0, -1});
        add_quad(high, {100, 100, 0}, {100.1, 100, 0}, {100.1, 100.1, 0}, {100, 100.1, 0}, {0, 0, 1});
        high.name = "plate";
        BakeSettings s;
        s.width = s.height = 16;
        s.want_ao = true;
        s.ao.rays = 1024;
        s.ao.distance = D;
        s.front_world = s.back_world = 0.01;
        const BakeResult open_sky = bake_from_high(low, nullptr, high, s);
        s.ao.ground = GroundPlane::Z;
        const BakeResult r = bake_from_high(low, nullptr, high, s);
        ErrorStats e;
        for (std::size_t i = 0; i < r.texel_state.size(); ++i)
            if (r.texel_state[i] == TexelState::Baked) {
                e.add(std::abs(r.ao.pixels[i] - (h / D) * (h / D)));
                EXPECT_EQ(open_sky.ao.pixels[i], 1.0f);
            }
        e.finish();
        std::printf("ground plane: mean |AO - (h/D)^2| = %.5f over %lld texels (1,024 rays)\n", e.mean,
                    static_cast<long long>(e.n));
        EXPECT_GT(e.n, 200);
        EXPECT_LT(e.mean, 0.01);
    }
}

// ---- curvature ---------------------------------------------------------------------------

// A cube-sphere whose vertices are moved along the sphere by up to 35 % of an edge in a
// pseudo-random direction: an irregular triangulation (obtuse and sliver triangles) of the
// exact sphere, the kind a remesher or a sculpt produces. Exact normals (the position).
Mesh jittered_sphere(int n) {
    Mesh m = make_cube_sphere(n);
    const double step = 0.35 * (kPi / 2) / n;
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
        const DVec3 p(m.positions[v]);
        const auto b = orthonormal_basis(p);
        const uint64_t h = mix64(v + 12345);
        const double ang = 2 * kPi * double(h & 0xffffffu) / 16777216.0, len = step * double(h >> 40) / 16777216.0;
        m.positions[v] = Vec3(glm::normalize(p + len * (std::cos(ang) * b[0] + std::sin(ang) * b[1])));
    }
    m.normals = m.positions;
    m.normal_tris = m.triangles;
    return m;
}

TEST(CurvatureValidation, SpheresAndToriAtSeveralTessellations) {
    // Relative error of the per-vertex mean curvature against 1/r (spheres) and the torus's
    // closed form at each vertex's angle around the tube, for both estimators, with the
    // meshes' exact normals and with angle-weighted normals computed from the facets.
    struct Case {
        const char* name;
        Mesh (*make)(int);
        bool torus;
    };
    const Case cases[] = {
        {"uv sphere", [](int n) { return make_uv_sphere(n, n / 2); }, false},
        {"jittered sphere", [](int n) { return jittered_sphere(n / 4); }, false},
        {"torus", [](int n) { return make_torus(2 * n, n, 1.0, 0.35); }, true},
    };
    for (const Case& c : cases)
        for (int smooth = 0; smooth < 2; ++smooth)
            for (CurvatureMethod method : all_curvature_methods())
                for (int n : {16, 32, 64, 128}) {
                    Mesh mesh = c.make(n);
                    if (smooth) compute_smooth_normals(mesh);
                    const std::vector<float> h = vertex_mean_curvature(mesh, method);
                    ErrorStats e;
                    for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
                        const DVec3 p(mesh.positions[v]);
                        const double exact = c.torus ? torus_mean_curvature(1.0, 0.35, torus_angle(p, 1.0))
                                                     : 1.0 / glm::length(p);
                        e.add(std::abs(h[v] - exact) / exact);
                    }
                    e.finish();
                    std::printf("%-16s %-15s %-10s %7zu vertices: relative error mean %.2e max %.2e\n", c.name,
                                smooth ? "smooth normals" : "exact normals", std::string(to_string(method)).c_str(),
                                mesh.positions.size(), e.mean, e.max);
                    if (method == CurvatureMethod::Divergence && !smooth && !c.torus) {
                        EXPECT_LT(e.max, 1e-5) << c.name << " " << n;  // the normal field is exact: 4e-8
                    }
                    if (method == CurvatureMethod::Divergence && !smooth && c.torus) {
                        EXPECT_LT(e.max, 40.0 / (n * n)) << n;  // second order: 3.4e-2 .. 5.4e-4
                    }
                }
}

TEST(CurvatureValidation, BakedCurvatureOfATorus) {
    // The curvature map's field at each texel's hit against the closed form at that point.
    const Mesh low = make_torus(32, 16, 1.0, 0.35);
    for (int n : {32, 64, 128}) {
        const Mesh high = make_torus(4 * n, n, 1.0, 0.35);
        BakeSettings s;
        s.width = s.height = 128;
        s.want_tangent = s.want_object = s.want_coverage = s.want_distance = false;
        s.want_curvature = s.want_position = true;
        const BakeResult r = bake_from_high(low, nullptr, high, s);
        ErrorStats e;
        for (std::size_t i = 0; i < r.texel_state.size(); ++i) {
            if (r.texel_state[i] != TexelState::Baked) continue;
            const DVec3 p(r.position.pixels[3 * i], r.position.pixels[3 * i + 1], r.position.pixels[3 * i + 2]);
            const double exact = torus_mean_curvature(1.0, 0.35, torus_angle(p, 1.0));
            e.add(std::abs(r.curvature.pixels[i] - exact) / exact);
        }
        e.finish();
        std::printf("baked curvature, torus high poly %dx%d: relative error mean %.2e max %.2e over %lld texels\n",
                    4 * n, n, e.mean, e.max, static_cast<long long>(e.n));
        EXPECT_LT(e.max, 40.0 / (n * n)) << n;  // measured 1.6e-2, 3.8e-3, 1.1e-3
    }
}

TEST(CurvatureValidation, FromANormalMapOfAParaboloid) {
    // h = -a (x^2 + y^2) / 2 in texels, centred; its exact unit normals; the graph's mean
    // curvature a (2 + a^2 r^2) / (2 (1 + a^2 r^2)^1.5) (derivation in docs/maps.md).
    const int n = 128;
    const double a = 1.0 / 40.0, c = (n - 1) / 2.0;
    for (GreenConvention g : {GreenConvention::OpenGL, GreenConvention::DirectX}) {
        Image normals(n, n, 3);
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const double u = x - c, v = c - y;  // +v is up: rows run down
                const DVec3 nn = glm::normalize(DVec3(a * u, a * v, 1.0));
                normals.at(x, y, 0) = float(nn.x);
                normals.at(x, y, 1) = float(g == GreenConvention::DirectX ? -nn.y : nn.y);
                normals.at(x, y, 2) = float(nn.z);
            }
        NormalMapCurvatureOptions o;
        o.green = g;
        const Image h = normal_map_mean_curvature(normals, o);
        ErrorStats e;
        for (int y = 1; y < n - 1; ++y)
            for (int x = 1; x < n - 1; ++x) {
                const double r2 = (x - c) * (x - c) + (c - y) * (c - y);
                const double exact = a * (2 + a * a * r2) / (2 * std::pow(1 + a * a * r2, 1.5));
                e.add(std::abs(h.at(x, y) - exact) / exact);
            }
        e.finish();
        std::printf("normal-map curvature of a paraboloid (%s): relative error mean %.2e max %.2e\n",
                    g == GreenConvention::OpenGL ? "gl" : "dx", e.mean, e.max);
        EXPECT_LT(e.max, 2e-3);
        const Image enc = curvature_map_from_normals(normals, 20.0, o);
        EXPECT_NEAR(enc.at(int(c), int(c)), 0.5 + 0.5 * std::min(1.0, a * 20.0), 2e-3);
        EXPECT_EQ(enc.attribute("relief:kind"), "curvature");
    }
    EXPECT_THROW(normal_map_mean_curvature(Image(4, 4, 1)), Error);
}

// ---- thickness ---------------------------------------------------------------------------

TEST(ThicknessValidation, SlabsOfKnownThickness) {
    // A slab between z = 0 (facing up) and z = -T (facing down); thickness rays go in from
    // the top face and reach the bottom at depth T exactly, so the map is T / distance (1 at
    // T >= distance), less the rays' start 1.5e-5 below the top face (bake/ray_offset.h).
    // The slab is 4,000 wide: a ray leaves it sideways only when cos(theta) < T / 2000,
    // which a cosine-weighted ray does with probability (T / 2000)^2 < 1e-7.
    const double D = 1.0;
    for (double T : {0.05, 0.25, 0.6, 1.5}) {
        const Mesh low = floor_patch(-1, 1, -1, 1);
        Mesh high;
        high.name = "slab";
        const double L = 2000.0;
        add_quad(high, {-L, -L, 0}, {L, -L, 0}, {L, L, 0}, {-L, L, 0}, {0, 0, 1});
        add_quad(high, {-L, -L, -T}, {-L, L, -T}, {L, L, -T}, {L, -L, -T}, {0, 0, -1});
        BakeSettings s;
        s.width = s.height = 32;
        s.want_thickness = true;
        s.thickness.rays = 64;
        s.thickness.distance = D;
        const BakeResult r = bake_from_high(low, nullptr, high, s);
        ErrorStats e;
        for (std::size_t i = 0; i < r.texel_state.size(); ++i)
            if (r.texel_state[i] == TexelState::Baked) e.add(std::abs(r.thickness.pixels[i] - std::min(1.0, T / D)));
        e.finish();
        std::printf("slab T = %.2f: thickness map mean |error| %.2e, max %.2e (expected %.4f) over %lld texels\n", T,
                    e.mean, e.max, std::min(1.0, T / D), static_cast<long long>(e.n));
        EXPECT_EQ(e.n, 32 * 32);
        EXPECT_LT(e.max, 2e-5);  // measured 1.53e-5: the origin offset
    }
}

// ---- the sampler ---------------------------------------------------------------------------

TEST(SecondaryRays, SobolPointsAreStratifiedAndCosineWeighted) {
    // Any 2^m points from the start, scrambled or not, put one point in each of the 2^m
    // cells of every elementary grid (2^i x 2^(m - i)).
    for (const Scramble& sc : {Scramble{0, 0}, texel_scramble(3, 7, 1, RayFamily::AmbientOcclusion)})
        for (int m = 0; m <= 8; ++m)
            for (int i = 0; i <= m; ++i) {
                const int nx = 1 << i, ny = 1 << (m - i);
                std::vector<int> cells(std::size_t(nx) * ny, 0);
                for (uint32_t k = 0; k < (1u << m); ++k) {
                    const DVec2 p = sobol_point(k, sc);
                    ++cells[std::size_t(std::floor(p.y * ny)) * nx + std::size_t(std::floor(p.x * nx))];
                }
                for (int c : cells) ASSERT_EQ(c, 1) << m << " " << i;
            }
    // Cosine-weighted: E[cos theta] = 2/3, E[cos^2 theta] = 1/2, unit length, z >= 0.
    double c1 = 0, c2 = 0;
    const int n = 1 << 16;
    for (int k = 0; k < n; ++k) {
        const DVec3 d = cosine_hemisphere(sobol_point(uint32_t(k), Scramble{0x1234567u, 0x89abcdefu}));
        ASSERT_NEAR(glm::length(d), 1.0, 1e-12);
        ASSERT_GE(d.z, 0.0);
        c1 += d.z;
        c2 += d.z * d.z;
    }
    EXPECT_NEAR(c1 / n, 2.0 / 3.0, 1e-4);
    EXPECT_NEAR(c2 / n, 0.5, 1e-4);
    // Orthonormal bases, including the -z pole the naive formula divides by zero at.
    for (const DVec3& nrm : {DVec3(0, 0, 1), DVec3(0, 0, -1), glm::normalize(DVec3(1, -2, 0.3)), DVec3(1, 0, 0)}) {
        const auto b = orthonormal_basis(nrm);
        EXPECT_NEAR(glm::dot(b[0], b[1]), 0.0, 1e-12);
        EXPECT_NEAR(glm::dot(b[0], nrm), 0.0, 1e-12);
        EXPECT_NEAR(glm::dot(b[1], nrm), 0.0, 1e-12);
        EXPECT_NEAR(glm::dot(glm::cross(b[0], b[1]), nrm), 1.0, 1e-12);
    }
    // Different texels, sub-samples and families get different scrambles.
    EXPECT_NE(texel_scramble(1, 2, 0, RayFamily::AmbientOcclusion).x, texel_scramble(2, 1, 0, RayFamily::AmbientOcclusion).x);
    EXPECT_NE(texel_scramble(1, 2, 0, RayFamily::AmbientOcclusion).x, texel_scramble(1, 2, 1, RayFamily::AmbientOcclusion).x);
    EXPECT_NE(texel_scramble(1, 2, 0, RayFamily::AmbientOcclusion).x, texel_scramble(1, 2, 0, RayFamily::Thickness).x);
}
