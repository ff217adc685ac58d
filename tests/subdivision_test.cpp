// Adaptive subdivision (mesh/subdivide.h, issue 6): crack-free refinement, the tolerance,
// flat regions left alone, seams and hard edges kept, bad input, the triangle cap, the uniform
// baselines, and the CLI. Bounds are the measured values with a small margin.
#include "core/error.h"
#include "mesh/assets.h"
#include "mesh/load.h"
#include "mesh/subdivide.h"
#include "mesh/surface_error.h"
#include "tests/support/error_of.h"
#include "tests/support/run_command.h"

#include "tests/support/temp_dir.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <unordered_map>

using namespace relief;
using relief::tests::Capture;
using relief::tests::error_of;
using relief::tests::run_relief;

namespace {

// ---- checks ---------------------------------------------------------------------------------

struct Watertightness {
    std::size_t edges = 0;
    std::size_t bad_edges = 0;            // not used exactly once in each direction
    std::size_t duplicate_positions = 0;  // two vertex indices at one position (a hidden crack)
    std::size_t t_junctions = 0;          // a vertex inside another triangle's edge
};

Watertightness check_watertight(const Mesh& m) {
    Watertightness w;
    std::map<std::pair<uint32_t, uint32_t>, int> directed;
    for (const Tri& t : m.triangles)
        for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
    std::set<std::pair<uint32_t, uint32_t>> undirected;
    for (const auto& [e, n] : directed) {
        const auto key = std::minmax(e.first, e.second);
        if (!undirected.insert({key.first, key.second}).second) continue;
        const auto fwd = directed.find({key.first, key.second});
        const auto bwd = directed.find({key.second, key.first});
        if (fwd == directed.end() || bwd == directed.end() || fwd->second != 1 || bwd->second != 1) ++w.bad_edges;
    }
    w.edges = undirected.size();
    std::vector<Vec3> sorted = m.positions;
    std::sort(sorted.begin(), sorted.end(), [](const Vec3& a, const Vec3& b) {
        return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z);
    });
    for (std::size_t i = 1; i < sorted.size(); ++i) w.duplicate_positions += sorted[i] == sorted[i - 1];
    // T-junctions: vertices hashed into cells of the longest edge's size; every edge looks at the
    // cells its bounding box touches.
    double cell = 0.0;
    for (const auto& e : undirected)
        cell = std::max(cell, double(glm::length(m.positions[e.first] - m.positions[e.second])));
    auto key = [cell](const DVec3& p) {
        return std::array<int64_t, 3>{int64_t(std::floor(p.x / cell)), int64_t(std::floor(p.y / cell)),
                                      int64_t(std::floor(p.z / cell))};
    };
    std::map<std::array<int64_t, 3>, std::vector<uint32_t>> grid;
    for (uint32_t i = 0; i < m.positions.size(); ++i) grid[key(DVec3(m.positions[i]))].push_back(i);
    for (const auto& e : undirected) {
        const DVec3 a(m.positions[e.first]), b(m.positions[e.second]);
        const auto lo = key(glm::min(a, b)), hi = key(glm::max(a, b));
        const double len = glm::length(b - a);
        for (int64_t x = lo[0]; x <= hi[0]; ++x)
            for (int64_t y = lo[1]; y <= hi[1]; ++y)
                for (int64_t z = lo[2]; z <= hi[2]; ++z) {
                    const auto it = grid.find({x, y, z});
                    if (it == grid.end()) continue;
                    for (uint32_t v : it->second) {
                        if (v == e.first || v == e.second) continue;
                        const DVec3 p(m.positions[v]);
                        const double t = glm::dot(p - a, b - a) / (len * len);
                        if (t <= 1e-4 || t >= 1 - 1e-4) continue;
                        if (glm::length(a + t * (b - a) - p) < 1e-5 * len) ++w.t_junctions;
                    }
                }
    }
    return w;
}

void expect_watertight(const Mesh& m, const std::string& what) {
    const Watertightness w = check_watertight(m);
    EXPECT_GT(w.edges, 0u) << what;
    EXPECT_EQ(w.bad_edges, 0u) << what << ": edges not shared by exactly two oppositely wound triangles";
    EXPECT_EQ(w.duplicate_positions, 0u) << what << ": vertices at one position (a crack)";
    EXPECT_EQ(w.t_junctions, 0u) << what;
}

// A closed cylinder (radius 1, z in [-1, 1]) with smooth side normals and flat caps: the rims
// are hard edges (one position, two normals).
Mesh make_capped_cylinder(int segments) {
    Mesh m;
    m.name = "capped-cylinder";
    for (int ring = 0; ring < 2; ++ring)
        for (int j = 0; j < segments; ++j) {
            const double a = 2 * kPi * j / segments;
            m.positions.push_back(Vec3(std::cos(a), std::sin(a), ring ? 1.0 : -1.0));
            m.normals.push_back(Vec3(std::cos(a), std::sin(a), 0.0));
        }
    const uint32_t bottom = static_cast<uint32_t>(m.positions.size()), top = bottom + 1;
    m.positions.push_back({0, 0, -1});
    m.positions.push_back({0, 0, 1});
    const uint32_t n_down = static_cast<uint32_t>(m.normals.size()), n_up = n_down + 1;
    m.normals.push_back({0, 0, -1});
    m.normals.push_back({0, 0, 1});
    const uint32_t s = static_cast<uint32_t>(segments);
    for (uint32_t j = 0; j < s; ++j) {
        const uint32_t a = j, b = (j + 1) % s, c = s + (j + 1) % s, d = s + j;
        m.triangles.push_back({a, b, c});
        m.normal_tris.push_back({a, b, c});
        m.triangles.push_back({a, c, d});
        m.normal_tris.push_back({a, c, d});
        m.triangles.push_back({bottom, b, a});
        m.normal_tris.push_back({n_down, n_down, n_down});
        m.triangles.push_back({top, d, c});
        m.normal_tris.push_back({n_up, n_up, n_up});
    }
    return m;
}

// make_plane(16) with one smooth bump h = A (1 + cos(pi r / R)) / 2 inside radius R of `centre`
// and analytic normals.
constexpr double kBumpA = 0.1, kBumpR = 0.3;
const DVec2 kBumpCentre(0.2, -0.1);
Mesh make_bumped_plane() {
    Mesh m = make_plane(16);
    m.normals.assign(m.positions.size(), Vec3(0, 0, 1));
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        Vec3& p = m.positions[i];
        const DVec2 d = DVec2(p.x, p.y) - kBumpCentre;
        const double r = glm::length(d);
        if (r >= kBumpR) continue;
        p.z = static_cast<float>(kBumpA * 0.5 * (1.0 + std::cos(kPi * r / kBumpR)));
        const double dh = -kBumpA * 0.5 * kPi / kBumpR * std::sin(kPi * r / kBumpR);
        const DVec2 g = r > 0 ? dh * d / r : DVec2(0.0);
        m.normals[i] = Vec3(glm::normalize(DVec3(-g.x, -g.y, 1.0)));
    }
    m.normal_tris = m.triangles;
    return m;
}

ErrorKind kind_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.kind();
    }
    return ErrorKind::Internal;
}

}  // namespace

// ---- tests ----------------------------------------------------------------------------------

TEST(Subdivision, CircularEdgeCurveReproducesArcsPnDoesNot) {
    // Quarter circle of radius 1: the circular rule's midpoint is on the circle, PN's falls short
    // by 1 - 0.625 sqrt(2) (its control length is L cos(a) / 3 instead of 4/3 tan(theta / 4)).
    const DVec3 p0(1, 0, 0), p1(0, 1, 0);
    const DVec3 circ = edge_curve_midpoint(EdgeCurve::Circular, p0, p0, p1, p1);
    const DVec3 pn = edge_curve_midpoint(EdgeCurve::PNCubic, p0, p0, p1, p1);
    const DVec3 lin = edge_curve_midpoint(EdgeCurve::Linear, p0, p0, p1, p1);
    EXPECT_NEAR(glm::length(circ), 1.0, 1e-12);
    EXPECT_NEAR(circ.x, circ.y, 1e-15);
    EXPECT_NEAR(glm::length(pn), 0.625 * std::sqrt(2.0), 1e-12);
    EXPECT_NEAR(glm::length(lin), std::sqrt(0.5), 1e-15);
    // Small arcs: the two rules agree to second order (both L / 3 as the angle goes to 0).
    const double a = 0.02;
    const DVec3 q1(std::cos(a), std::sin(a), 0);
    const DVec3 c2 = edge_curve_midpoint(EdgeCurve::Circular, p0, p0, q1, q1);
    const DVec3 p2 = edge_curve_midpoint(EdgeCurve::PNCubic, p0, p0, q1, q1);
    EXPECT_NEAR(glm::length(c2), 1.0, 1e-14);
    EXPECT_LT(1.0 - glm::length(p2), 0.0235 * std::pow(a, 4) * 1.01);  // (9/384) a^4
    // Names: every method round-trips, unknown names are rejected.
    for (EdgeCurve c : all_edge_curves()) EXPECT_EQ(parse_edge_curve(to_string(c)), c);
    for (DeviationMeasure d : all_deviation_measures()) EXPECT_EQ(parse_deviation_measure(to_string(d)), d);
    for (UniformScheme u : all_uniform_schemes()) EXPECT_EQ(parse_uniform_scheme(to_string(u)), u);
    EXPECT_FALSE(parse_edge_curve("bezier"));
    EXPECT_FALSE(parse_uniform_scheme("catmull-clark"));
}

TEST(Subdivision, WatertightOnClosedInputs) {
    const Mesh inputs[] = {make_uv_sphere(8, 4), make_torus(12, 6, 1.0, 0.35), make_cube_sphere(2),
                           make_capped_cylinder(8)};
    for (const Mesh& in : inputs) {
        expect_watertight(in, in.name + " (input)");
        for (EdgeCurve curve : all_edge_curves()) {
            SubdivisionOptions o;
            o.tolerance_deg = 4.0;
            o.edge_curve = curve;
            if (curve == EdgeCurve::Linear) o.measure = DeviationMeasure::Shading;
            SubdivisionReport rep;
            const Mesh out = subdivide_adaptive(in, o, &rep);
            const std::string what = in.name + " / " + std::string(to_string(curve));
            if (curve != EdgeCurve::Linear) {
                EXPECT_GT(out.triangle_count(), 4 * in.triangle_count()) << what;
            }
            EXPECT_TRUE(rep.tolerance_met) << what;
            EXPECT_EQ(rep.triangles_out, out.triangle_count()) << what;
            expect_watertight(out, what);
            check_mesh_invariants(out);
        }
    }
    // The uniform baselines too.
    for (UniformScheme s : all_uniform_schemes())
        expect_watertight(subdivide_uniform(make_torus(12, 6, 1.0, 0.35), s, 2), std::string(to_string(s)));
}

TEST(Subdivision, ToleranceMetWithMeasuredErrors) {
    const Mesh sphere = make_uv_sphere(8, 4);
    const SphereSurface truth;
    const SurfaceError before = measure_surface_error(sphere, truth, 8);
    struct Expect {
        double tol;
        std::size_t max_tris;
        double max_facet_deg, max_position, facet_vs_sphere;
    };
    // Measured: tolerance -> triangles, max facet error, max position error (x ~1.1), and the
    // facet deviation from the sphere at the criterion's points (x1.05, below).
    const Expect expect[] = {{8.0, 1170, 10.6, 0.0156, 10.1}, {2.0, 15400, 5.43, 0.0073, 5.19}};
    std::size_t previous = 0;
    for (const Expect& e : expect) {
        SubdivisionOptions o;
        o.tolerance_deg = e.tol;
        SubdivisionReport rep;
        const Mesh out = subdivide_adaptive(sphere, o, &rep);
        EXPECT_TRUE(rep.tolerance_met);
        EXPECT_LE(rep.max_deviation_deg, e.tol);
        EXPECT_GT(rep.max_deviation_in_deg, 25.0);
        EXPECT_FALSE(rep.hit_triangle_cap);
        EXPECT_LE(out.triangle_count(), e.max_tris) << "tolerance " << e.tol;
        EXPECT_GT(out.triangle_count(), previous);
        previous = out.triangle_count();
        // The deviation measured here, not read from the report: at each output triangle's
        // corners, edge midpoints and four interior points (the criterion's points,
        // docs/subdivision.md), the flat facet's normal and the Phong interpolation of its
        // vertex normals against the exact sphere normal there. The criterion compares with
        // the root triangle's curved patch, which on the coarse 8 x 4 sphere is not the sphere
        // (Vlachos' interior point): the facet gap to the sphere stays above the tolerance,
        // measured 9.60 / 4.94 deg at tolerance 8 / 2 (shading 0.38 / 0.38); bounds x1.05.
        // A criterion that measured half the facet angle stops at twice the tolerance (a facet
        // gap of ~9.6 deg at tolerance 2), far beyond.
        double facet = 0, shading = 0;
        const double pts[10][3] = {{1, 0, 0},       {0, 1, 0},       {0, 0, 1},       {0.5, 0.5, 0},
                                   {0, 0.5, 0.5},   {0.5, 0, 0.5},   {1. / 3, 1. / 3, 1. / 3},
                                   {4. / 6, 1. / 6, 1. / 6}, {1. / 6, 4. / 6, 1. / 6}, {1. / 6, 1. / 6, 4. / 6}};
        for (std::size_t t = 0; t < out.triangles.size(); ++t) {
            const DVec3 p0(out.position(t, 0)), p1(out.position(t, 1)), p2(out.position(t, 2));
            const DVec3 fn = glm::cross(p1 - p0, p2 - p0);
            for (int k = 0; k < 10; ++k) {
                const double* c = pts[k];
                const DVec3 exact = glm::normalize(c[0] * p0 + c[1] * p1 + c[2] * p2);
                facet = std::max(facet, angle_deg(fn, exact));
                const DVec3 phong = c[0] * DVec3(out.normal(t, 0)) + c[1] * DVec3(out.normal(t, 1)) +
                                    c[2] * DVec3(out.normal(t, 2));
                shading = std::max(shading, angle_deg(phong, exact));
            }
        }
        std::printf("tolerance %g: %zu triangles, facet %.3f deg, shading %.3f deg against the sphere\n", e.tol,
                    out.triangle_count(), facet, shading);
        EXPECT_LT(facet, e.facet_vs_sphere) << "tolerance " << e.tol;
        EXPECT_LT(shading, 0.5) << "tolerance " << e.tol;
        const SurfaceError err = measure_surface_error(out, truth, 8);
        EXPECT_LT(err.max_facet_deg, e.max_facet_deg) << "tolerance " << e.tol;
        EXPECT_LT(err.max_position, e.max_position) << "tolerance " << e.tol;
        EXPECT_LT(err.max_position, before.max_position / 8);
    }
}

TEST(Subdivision, FlatRegionIsNotRefined) {
    // A flat plane is returned unchanged.
    const Mesh flat = make_plane(8);
    SubdivisionOptions o;
    o.tolerance_deg = 1.0;
    SubdivisionReport rep;
    const Mesh same = subdivide_adaptive(flat, o, &rep);
    EXPECT_EQ(rep.iterations, 0);
    EXPECT_EQ(same.triangles, flat.triangles);
    EXPECT_EQ(same.positions, flat.positions);

    // One bump: new vertices only near it; original triangles away from it survive unchanged.
    const Mesh bumped = make_bumped_plane();
    o.tolerance_deg = 3.0;
    const Mesh out = subdivide_adaptive(bumped, o, &rep);
    EXPECT_TRUE(rep.tolerance_met);
    EXPECT_GT(out.triangle_count(), bumped.triangle_count() + 200);
    double farthest = 0.0;
    for (std::size_t i = bumped.positions.size(); i < out.positions.size(); ++i)
        farthest = std::max(farthest, glm::length(DVec2(out.positions[i].x, out.positions[i].y) - kBumpCentre));
    const double cell = 2.0 / 16;
    EXPECT_LT(farthest, kBumpR + 1.5 * cell) << "refinement spread away from the bump";
    std::set<Tri> kept(out.triangles.begin(), out.triangles.end());
    std::size_t far_tris = 0, far_kept = 0;
    for (const Tri& t : bumped.triangles) {
        bool far = true;
        for (uint32_t v : t)
            far = far && glm::length(DVec2(bumped.positions[v].x, bumped.positions[v].y) - kBumpCentre) >
                             kBumpR + 2 * cell;
        if (!far) continue;
        ++far_tris;
        far_kept += kept.count(t);
    }
    EXPECT_GT(far_tris, 300u);
    EXPECT_EQ(far_kept, far_tris);

    // Where it pays: the same max deviation as uniform 1:4 on the same patches with far fewer
    // triangles (measured: uniform x3 32768 triangles at 4.411 deg; adaptive 2446, 13.4x fewer).
    SubdivisionReport urep;
    const Mesh uniform = subdivide_uniform(bumped, UniformScheme::Midpoint, 3, EdgeCurve::Circular,
                                           NormalInterpolation::BarycentricUnrounded, 4'000'000, &urep);
    o.tolerance_deg = urep.max_deviation_deg;
    const Mesh adaptive = subdivide_adaptive(bumped, o, &rep);
    EXPECT_LE(rep.max_deviation_deg, urep.max_deviation_deg);
    EXPECT_LT(adaptive.triangle_count() * 12, uniform.triangle_count());
}

TEST(Subdivision, UvSeamAndHardEdgesKeepSplitCorners) {
    // UV sphere: the phi = 0 seam and the pole corners survive with split UVs.
    const Mesh sphere = make_uv_sphere(8, 4);
    SubdivisionOptions o;
    o.tolerance_deg = 4.0;
    SubdivisionReport rep;
    const Mesh out = subdivide_adaptive(sphere, o, &rep);
    EXPECT_GT(rep.uv_seam_edges_in, 0u);
    EXPECT_EQ(rep.hard_edges_in, 0u);
    ASSERT_TRUE(out.has_uvs());
    std::size_t flipped = 0, straddling = 0;
    for (std::size_t t = 0; t < out.triangle_count(); ++t) {
        const Vec2 a = out.uv(t, 0), b = out.uv(t, 1), c = out.uv(t, 2);
        const float area = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
        flipped += area <= 0.0f;
        straddling += std::max({a.x, b.x, c.x}) - std::min({a.x, b.x, c.x}) > 0.5f;
    }
    EXPECT_EQ(flipped, 0u) << "UV triangles flipped or collapsed";
    EXPECT_EQ(straddling, 0u) << "a triangle's UVs wrap across the seam";
    // Every vertex on the seam meridian carries two UVs, one from each side (u = 0 / 1 on the
    // meridian edges; near the poles interpolated toward the poles' per-segment UVs).
    std::map<uint32_t, std::set<float>> seam_us;
    for (std::size_t t = 0; t < out.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) {
            const Vec3 p = out.position(t, k);
            if (std::abs(p.y) < 1e-6f && p.x > 1e-4f) seam_us[out.triangles[t][k]].insert(out.uv(t, k).x);
        }
    std::size_t new_seam_vertices = 0;
    for (const auto& [v, us] : seam_us) {
        ASSERT_EQ(us.size(), 2u) << "seam vertex " << v;
        EXPECT_LT(*us.begin(), 0.07f) << "seam vertex " << v;
        EXPECT_GT(*us.rbegin(), 0.93f) << "seam vertex " << v;
        new_seam_vertices += v >= sphere.positions.size();
    }
    EXPECT_GE(new_seam_vertices, 6u);

    // Capped cylinder: the rims keep a side normal and a cap normal at every vertex, new rim
    // vertices follow the circular crease, and the caps stay flat.
    const Mesh cyl = make_capped_cylinder(8);
    o.tolerance_deg = 3.0;
    const Mesh cout = subdivide_adaptive(cyl, o, &rep);
    EXPECT_EQ(rep.hard_edges_in, 16u);
    std::map<uint32_t, std::set<std::array<float, 3>>> rim_normals;
    double worst_rim_radius = 0.0, worst_cap_z = 0.0;
    for (std::size_t t = 0; t < cout.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) {
            const Vec3 p = cout.position(t, k), n = cout.normal(t, k);
            const double r = std::hypot(p.x, p.y);
            if (std::abs(n.z) > 0.999f) worst_cap_z = std::max(worst_cap_z, std::abs(std::abs(p.z) - 1.0));
            if (std::abs(std::abs(p.z) - 1.0f) < 1e-6f && r > 0.99) {
                rim_normals[cout.triangles[t][k]].insert({n.x, n.y, n.z});
                worst_rim_radius = std::max(worst_rim_radius, std::abs(r - 1.0));
            }
        }
    EXPECT_GT(rim_normals.size(), 4 * 16u);
    for (const auto& [v, ns] : rim_normals) EXPECT_EQ(ns.size(), 2u) << "rim vertex " << v;
    EXPECT_LT(worst_rim_radius, 5e-6);  // cubic with the 4/3 tan rule on a 45-degree arc
    EXPECT_LT(worst_cap_z, 1e-6);
    expect_watertight(cout, "capped cylinder");
}

TEST(Subdivision, BadInputsAreErrorsOrDocumentedRepairs) {
    const Mesh sphere = make_uv_sphere(8, 4);
    auto adaptive = [&](const Mesh& m, double tol) {
        SubdivisionOptions o;
        o.tolerance_deg = tol;
        return [m, o] { subdivide_adaptive(m, o); };
    };
    for (double tol : {0.0, -1.0, std::nan(""), double(INFINITY), 180.0}) {
        EXPECT_EQ(kind_of(adaptive(sphere, tol)), ErrorKind::Usage) << tol;
        EXPECT_NE(error_of(adaptive(sphere, tol)).find("tolerance"), std::string::npos) << tol;
    }
    {
        SubdivisionOptions o;
        o.max_triangles = 0;
        EXPECT_EQ(kind_of([&] { subdivide_adaptive(sphere, o); }), ErrorKind::Usage);
        o.max_triangles = 100;
        o.max_edge_texels = 4.0;  // no texture size
        EXPECT_NE(error_of([&] { subdivide_adaptive(sphere, o); }).find("texture size"), std::string::npos);
        Mesh no_uv = sphere;
        no_uv.uvs.clear();
        no_uv.uv_tris.clear();
        o.texture_width_texels = o.texture_height_texels = 256;
        EXPECT_NE(error_of([&] { subdivide_adaptive(no_uv, o); }).find("needs UVs"), std::string::npos);
    }
    // Non-manifold edge: a third triangle on edge (0, 1) of the sphere.
    Mesh nm = sphere;
    nm.positions.push_back({0.3f, 0.3f, 2.0f});
    nm.triangles.push_back({0, 1, static_cast<uint32_t>(nm.positions.size() - 1)});
    nm.uv_tris.push_back(nm.uv_tris[0]);
    nm.normal_tris.push_back(nm.normal_tris[0]);
    const std::string msg = error_of(adaptive(nm, 4.0));
    EXPECT_NE(msg.find("non-manifold edge between vertices 1 and 2"), std::string::npos) << msg;
    EXPECT_NE(error_of([&] { subdivide_uniform(nm, UniformScheme::Loop, 1); }).find("non-manifold"),
              std::string::npos);
    // Non-finite and zero normals.
    Mesh bad_n = sphere;
    bad_n.normals[3] = Vec3(std::nanf(""), 0, 0);
    EXPECT_NE(error_of(adaptive(bad_n, 4.0)).find("normal 4 is not finite"), std::string::npos);
    bad_n.normals[3] = Vec3(0.0f);
    EXPECT_NE(error_of(adaptive(bad_n, 4.0)).find("normal 4 is zero"), std::string::npos);

    // Repairs: isolated vertices removed, repeated-index faces dropped, zero-area faces kept
    // (and split only as neighbours need), missing normals computed.
    Mesh messy = sphere;
    messy.positions.push_back({5, 5, 5});                    // isolated
    messy.triangles.push_back({2, 2, 3});                    // repeated index
    messy.uv_tris.push_back(messy.uv_tris[0]);
    messy.normal_tris.push_back(messy.normal_tris[0]);
    SubdivisionOptions o;
    o.tolerance_deg = 4.0;
    SubdivisionReport rep;
    const Mesh fixed = subdivide_adaptive(messy, o, &rep);
    EXPECT_EQ(rep.isolated_vertices_removed, 1u);
    EXPECT_EQ(rep.repeated_index_dropped, 1u);
    EXPECT_EQ(rep.warnings.size(), 2u);
    expect_watertight(fixed, "repaired sphere");

    // Zero-area: a flat strip whose middle triangle has three collinear vertices.
    Mesh sliver;
    sliver.name = "sliver";
    sliver.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {1, 1, 0}, {1, -1, 0}};
    // The top triangle spans 0-2; below, two triangles meet at 1; the zero-area 0-1-2 fills the
    // T-junction between them.
    sliver.triangles = {{0, 2, 3}, {0, 4, 1}, {1, 4, 2}, {0, 1, 2}};
    SubdivisionReport srep;
    o.max_edge_length = 0.3;  // forces splits through the sliver's neighbours
    const Mesh sout = subdivide_adaptive(sliver, o, &srep);
    EXPECT_EQ(srep.zero_area_triangles, 1u);
    EXPECT_TRUE(srep.normals_computed);
    EXPECT_GT(sout.triangle_count(), 40u);
    EXPECT_FALSE(srep.hit_iteration_cap);
    check_mesh_invariants(sout);
}

TEST(Subdivision, TriangleCapStopsRunawayRefinement) {
    SubdivisionOptions o;
    o.tolerance_deg = 0.05;
    o.max_triangles = 5000;
    SubdivisionReport rep;
    const Mesh out = subdivide_adaptive(make_torus(12, 6, 1.0, 0.35), o, &rep);
    EXPECT_TRUE(rep.hit_triangle_cap);
    EXPECT_FALSE(rep.tolerance_met);
    EXPECT_LE(out.triangle_count(), 5000u);
    EXPECT_GT(out.triangle_count(), 5000u / 4);
    ASSERT_FALSE(rep.warnings.empty());
    EXPECT_NE(rep.warnings[0].find("over the cap of 5000"), std::string::npos) << rep.warnings[0];
    expect_watertight(out, "capped torus");
    EXPECT_NE(error_of([] { subdivide_uniform(make_uv_sphere(8, 4), UniformScheme::Midpoint, 8, EdgeCurve::Circular,
                                              NormalInterpolation::BarycentricUnrounded, 100000); })
                  .find("over the cap"),
              std::string::npos);
}

TEST(Subdivision, EdgeLengthTargetsAndDeterminism) {
    // Texels: a flat plane (no normal criterion fires) refined until every UV edge is short.
    SubdivisionOptions o;
    o.tolerance_deg = 5.0;
    o.max_edge_texels = 8.0;
    o.texture_width_texels = o.texture_height_texels = 128;
    const Mesh plane = make_plane(4);  // 32 texel edges
    const Mesh out = subdivide_adaptive(plane, o, nullptr);
    double longest = 0.0;
    for (std::size_t t = 0; t < out.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k)
            longest = std::max(longest, 128.0 * glm::length(out.uv(t, (k + 1) % 3) - out.uv(t, k)));
    EXPECT_LE(longest, 8.0);
    EXPECT_GT(longest, 4.0);  // not more than needed: the next split would halve it
    for (const Vec3& p : out.positions) EXPECT_EQ(p.z, 0.0f);

    // Camera: a plane seen from above refines only its on-screen part.
    SubdivisionOptions c;
    c.tolerance_deg = 5.0;
    CameraEdgeTarget cam;
    cam.width_px = cam.height_px = 100;
    cam.max_edge_pixels = 10.0;
    cam.clip_from_object = glm::mat4(1.0f);  // orthographic view of [-1, 1]^2
    cam.clip_from_object[0][0] = cam.clip_from_object[1][1] = 2.0f;  // shows [-0.5, 0.5]^2 only
    c.camera = cam;
    const Mesh seen = subdivide_adaptive(make_plane(4), c, nullptr);
    std::size_t inside = 0, outside = 0;
    for (std::size_t i = make_plane(4).positions.size(); i < seen.positions.size(); ++i)
        (std::max(std::abs(seen.positions[i].x), std::abs(seen.positions[i].y)) <= 0.7501f ? inside : outside)++;
    EXPECT_GT(inside, 50u);
    EXPECT_EQ(outside, 0u);

    // The same result for any thread count.
    SubdivisionOptions d;
    d.tolerance_deg = 3.0;
    d.threads = 1;
    const Mesh one = subdivide_adaptive(make_torus(12, 6, 1.0, 0.35), d, nullptr);
    d.threads = 2;
    const Mesh two = subdivide_adaptive(make_torus(12, 6, 1.0, 0.35), d, nullptr);
    EXPECT_EQ(one.positions, two.positions);
    EXPECT_EQ(one.triangles, two.triangles);
    EXPECT_EQ(one.normals, two.normals);
    EXPECT_EQ(one.normal_tris, two.normal_tris);
    EXPECT_EQ(one.uvs, two.uvs);
    EXPECT_EQ(one.uv_tris, two.uv_tris);
}

TEST(Subdivision, UniformBaselinesBehaveAsDocumented) {
    const Mesh sphere = make_uv_sphere(8, 4);
    const SphereSurface truth;
    // Loop and sqrt(3) approximate: the 8x4 sphere shrinks toward a limit surface well inside
    // the unit sphere (measured max |r - 1| 0.18 at level 2).
    for (UniformScheme s : {UniformScheme::Loop, UniformScheme::Sqrt3}) {
        const Mesh out = subdivide_uniform(sphere, s, 2);
        EXPECT_EQ(out.triangle_count(), sphere.triangle_count() * (s == UniformScheme::Loop ? 16u : 9u));
        EXPECT_GT(measure_surface_error(out, truth, 4).mean_position, 0.13) << to_string(s);
    }
    // Butterfly interpolates: the original vertices stay put.
    const Mesh fly = subdivide_uniform(sphere, UniformScheme::Butterfly, 2);
    for (std::size_t i = 0; i < sphere.positions.size(); ++i) EXPECT_EQ(fly.positions[i], sphere.positions[i]);
    // Our midpoint split: 4^k triangles on the same patches as the adaptive refinement, UVs kept.
    const Mesh mid = subdivide_uniform(sphere, UniformScheme::Midpoint, 3);
    EXPECT_EQ(mid.triangle_count(), 64 * sphere.triangle_count());
    EXPECT_TRUE(mid.has_uvs());
    EXPECT_LT(measure_surface_error(mid, truth, 4).max_position, 0.0089);  // measured 0.0081
}

TEST(Subdivision, CliSubdividesAndReports) {
    const relief::tests::TempDir dir("subdivision");
    const std::string in = dir / "sphere.obj", out = dir / "fine.obj";
    write_obj(in, make_uv_sphere(8, 4));
    auto [rc, text] = run_relief("mesh subdivide " + in + " " + out + " --tolerance 4", Capture::Both);
    EXPECT_EQ(rc, 0) << text;
    EXPECT_NE(text.find("triangles 48 -> "), std::string::npos) << text;
    EXPECT_NE(text.find("(tolerance 4: met)"), std::string::npos) << text;
    const Mesh back = load_mesh(out);
    EXPECT_GT(back.triangle_count(), 1000u);
    expect_watertight(back, "CLI output");

    std::tie(rc, text) = run_relief("mesh subdivide " + in + " " + out + " --tolerance 0.01 --max-triangles 3000", Capture::Both);
    EXPECT_EQ(rc, 0) << text;
    EXPECT_NE(text.find("over the cap of 3000"), std::string::npos) << text;
    EXPECT_NE(text.find("NOT met, triangle cap reached"), std::string::npos) << text;

    std::tie(rc, text) = run_relief("mesh subdivide " + in + " " + out + " --tolerance nan", Capture::Both);
    EXPECT_EQ(rc, 2) << text;
    std::tie(rc, text) = run_relief("mesh subdivide " + in + " " + out + " --tolerance 4 --curve bezier", Capture::Both);
    EXPECT_EQ(rc, 2) << text;
    EXPECT_NE(text.find("known: linear, pn, circular"), std::string::npos) << text;
    std::tie(rc, text) = run_relief("mesh subdivide " + in + " " + out + " --uniform loop --levels 2", Capture::Both);
    EXPECT_EQ(rc, 0) << text;
    EXPECT_NE(text.find("triangles 48 -> 768"), std::string::npos) << text;
}
