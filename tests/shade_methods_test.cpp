// The shade method families on their own: each fast method against its exact reference on
// swept or random inputs, the digest's numerical checks (section 10), and the fallbacks
// outside each validity range. Bounds are the measured figures with a small margin.
#include "core/raster.h"
#include "mesh/normal_interpolation.h"
#include "mesh/tangent_frames.h"
#include "shade/brdf.h"
#include "shade/colour.h"
#include "shade/compare.h"
#include "shade/relief_methods.h"
#include "shade/scanline.h"
#include "shade/settings.h"
#include "shade/tangent_transform.h"
#include "shade/texcoord.h"
#include "shade/texture.h"
#include "shade/unit_vectors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <vector>

using namespace relief;

namespace {

constexpr double kRad = kPi / 180.0;

Vec3 random_unit(std::mt19937& rng) {
    std::normal_distribution<float> d;
    for (;;) {
        const Vec3 v(d(rng), d(rng), d(rng));
        if (glm::dot(v, v) > 1e-6f) return glm::normalize(v);
    }
}

// Unit vector at angle `deg` from +z, in the xz plane.
Vec3 tilted(double deg) { return Vec3(static_cast<float>(std::sin(deg * kRad)), 0.0f, static_cast<float>(std::cos(deg * kRad))); }

struct SpanOut {
    std::vector<float> x, y, z;
    explicit SpanOut(int n) : x(n), y(n), z(n) {}
    Vec3Arrays arrays() { return Vec3Arrays{x.data(), y.data(), z.data()}; }
    Vec3 at(int i) const { return Vec3(x[i], y[i], z[i]); }
};

template <class E>
void check_table(std::span<const MethodInfo<E>> table, std::optional<E> (*parse)(std::string_view),
                 std::string_view (*name)(E)) {
    std::set<std::string_view> seen;
    for (const auto& row : table) {
        EXPECT_TRUE(seen.insert(row.name).second) << "duplicate name " << row.name;
        EXPECT_EQ(parse(row.name), row.id) << row.name;
        EXPECT_EQ(name(row.id), row.name);
    }
    EXPECT_FALSE(parse("no-such-method").has_value());
}

}  // namespace

TEST(ShadeMethods, EveryFamilyParsesItsOwnNamesAndRejectsOthers) {
    check_table<UnitVectorMethod>(unit_vector_methods(), parse_unit_vector_method, to_string);
    check_table<SpecularMethod>(specular_methods(), parse_specular_method, to_string);
    check_table<TangentTransform>(tangent_transforms(), parse_tangent_transform, to_string);
    check_table<TexcoordMethod>(texcoord_methods(), parse_texcoord_method, to_string);
    check_table<ReliefMethod>(relief_methods(), parse_relief_method, to_string);
    EXPECT_EQ(unit_vector_methods().front().id, UnitVectorMethod::Exact);
    EXPECT_EQ(specular_methods().front().id, SpecularMethod::Pow);
    EXPECT_EQ(texcoord_methods().front().id, TexcoordMethod::Exact);
    EXPECT_EQ(tangent_transforms().front().id, TangentTransform::Tbn);

    const MethodSet m = parse_method_set("reference,brdf=w16,unit=formula1");
    EXPECT_EQ(m.brdf, SpecularMethod::W16);
    EXPECT_EQ(m.unit, UnitVectorMethod::Formula1);
    EXPECT_EQ(m.texcoord, TexcoordMethod::Exact);
    EXPECT_EQ(parse_method_set(to_string(m)).brdf, m.brdf);
    try {
        parse_method_set("brdf=nope");
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage);
        EXPECT_NE(std::string(e.what()).find("w16"), std::string::npos) << e.what();  // lists the valid names
    }
    EXPECT_THROW(parse_method_set("colour=exact"), Error);
}

TEST(ShadeMethods, Formula1ErrorOnItsRangeIsTheDigestFigure) {
    // Digest 10.1: max |sqrt(K) P(K) - 1| on [0.499, 1] = 0.351 % (at K = 0.621).
    double worst = 0, worst_k = 0;
    for (int i = 0; i <= 200000; ++i) {
        const double k = 0.499 + 0.501 * i / 200000.0;
        const double e = std::abs(std::sqrt(k) * formula1_factor(static_cast<float>(k)) - 1.0);
        if (e > worst) {
            worst = e;
            worst_k = k;
        }
    }
    EXPECT_NEAR(worst, 0.00351, 0.00002);
    EXPECT_NEAR(worst_k, 0.621, 0.005);
    // Outside: K = 1/3 (three orthogonal vertex normals) errs by about -5.5 %.
    EXPECT_NEAR(std::sqrt(1.0 / 3) * formula1_factor(1.0f / 3) - 1.0, -0.055, 0.001);
}

TEST(ShadeMethods, Formula1RecurrenceMatchesDirectNormalization) {
    std::mt19937 rng(7);
    for (int trial = 0; trial < 200; ++trial) {
        const Vec3 a = random_unit(rng);
        Vec3 b = random_unit(rng);
        if (glm::dot(a, b) < 0.05f) b = -b;  // keep the ends within 90 deg
        if (glm::dot(a, b) < 0.05f) continue;
        const int n = 2 + static_cast<int>(rng() % 200);
        for (SpanLayout layout : {SpanLayout::Batch, SpanLayout::Scalar}) {
            SpanOut o(n);
            UnitVectorCounters c;
            unit_vectors_along_span(UnitVectorMethod::Formula1, a, b, n, o.arrays(), c, layout);
            EXPECT_EQ(c.fallback_spans + c.fallback_samples, 0);
            for (int i = 0; i < n; ++i) {
                const Vec3 v = a + (b - a) * (static_cast<float>(i) / (n - 1));
                const Vec3 ref = normalize_formula1(v);
                ASSERT_LT(glm::length(o.at(i) - ref), 2e-5f) << "trial " << trial << " sample " << i;
                // and the length error stays inside the 0.36 % bound
                ASSERT_LT(std::abs(glm::length(o.at(i)) - 1.0f), 0.0036f);
            }
        }
    }
}

TEST(ShadeMethods, UnitVectorSpanMethodsAgainstExactNormalization) {
    // Span of 101 samples between unit ends 40 deg apart; worst length error per method.
    const Vec3 a = tilted(0), b = tilted(40);
    const int n = 101;
    // Direction: the exact-length methods measured 5.3e-6 deg (bound 4e-5, 7.5x); formula (1) and
    // the dichotomy variants 8.5e-4 (float drift of their recurrences; bound 1e-3).
    auto worst = [&](UnitVectorMethod m, double angle_bound = 4e-5) {
        SpanOut o(n);
        UnitVectorCounters c;
        unit_vectors_along_span(m, a, b, n, o.arrays(), c);
        double w = 0, ang = 0;
        for (int i = 0; i < n; ++i) {
            const Vec3 exact = normalize_exact(a + (b - a) * (static_cast<float>(i) / (n - 1)));
            w = std::max(w, std::abs(static_cast<double>(glm::length(o.at(i))) - 1.0));
            ang = std::max(ang, angle_deg(o.at(i), exact));
        }
        EXPECT_LT(ang, angle_bound) << to_string(m) << ": only the length may err";
        return w;
    };
    EXPECT_LT(worst(UnitVectorMethod::Exact), 1e-6);
    EXPECT_LT(worst(UnitVectorMethod::Linear), 1e-6);
    EXPECT_LT(worst(UnitVectorMethod::RsqrtNewton), 1e-6);
    EXPECT_NEAR(worst(UnitVectorMethod::Formula1, 1e-3), 0.0033, 0.0003);  // K down to cos^2(20) = 0.883
    // Neighbour cosines are ~1 here: printed q errs 0.40 %, unrounded 0.35 % (digest 10.3).
    EXPECT_NEAR(worst(UnitVectorMethod::DichotomyPrinted, 1e-3), 0.0040, 0.0001);
    EXPECT_NEAR(worst(UnitVectorMethod::DichotomyUnrounded, 1e-3), 0.0030, 0.0001);
    // Simple average between neighbours 0.8 deg apart: 1 - cos(0.4 deg) = 2.4e-5.
    EXPECT_NEAR(worst(UnitVectorMethod::DichotomyAverage, 1e-3), 2.4e-5, 0.3e-5);
}

TEST(ShadeMethods, DichotomyFactorsMatchDigest10_3) {
    double printed = 0, unrounded = 0;
    for (int i = 0; i <= 100000; ++i) {
        const double c = i / 100000.0;
        const double exact = 1.0 / std::sqrt(2 * (1 + c));
        printed = std::max(printed, std::abs(dichotomy_factor_printed(static_cast<float>(c)) / exact - 1));
        unrounded = std::max(unrounded, std::abs(dichotomy_factor_unrounded(static_cast<float>(c)) / exact - 1));
    }
    EXPECT_NEAR(printed, 0.00400, 0.00002);    // the printed claim (0.36 %) fails
    EXPECT_NEAR(unrounded, 0.00351, 0.00002);  // the unrounded coefficients keep it
    // Simple average at 23 deg: 1 - cos(11.5 deg) = 2.008 % (digest 10.4).
    const Vec3 m = dichotomy_midpoint(UnitVectorMethod::DichotomyAverage, tilted(0), tilted(23));
    EXPECT_NEAR(1.0 - glm::length(m), 0.02008, 0.00002);
}

TEST(ShadeMethods, UnitVectorFallbacksOutsideTheirRanges) {
    // Ends 120 deg apart: formula (1) and the quadratic dichotomy are out of range.
    for (UnitVectorMethod m : {UnitVectorMethod::Formula1, UnitVectorMethod::DichotomyPrinted,
                               UnitVectorMethod::DichotomyUnrounded, UnitVectorMethod::DichotomyAverage}) {
        SpanOut o(33);
        UnitVectorCounters c;
        unit_vectors_along_span(m, tilted(0), tilted(120), 33, o.arrays(), c);
        EXPECT_EQ(c.fallback_spans, 1) << to_string(m);
        for (int i = 0; i < 33; ++i) EXPECT_NEAR(glm::length(o.at(i)), 1.0f, 1e-6f) << to_string(m);
    }
    // Simple average: ends 60 deg apart over 5 samples puts neighbours 30 deg apart (> 23).
    {
        SpanOut o(5);
        UnitVectorCounters c;
        unit_vectors_along_span(UnitVectorMethod::DichotomyAverage, tilted(0), tilted(60), 5, o.arrays(), c);
        EXPECT_EQ(c.fallback_spans, 1);
        // ... while 20 deg over 5 samples (neighbours 10 deg apart) stays in range.
        UnitVectorCounters c2;
        unit_vectors_along_span(UnitVectorMethod::DichotomyAverage, tilted(0), tilted(20), 5, o.arrays(), c2);
        EXPECT_EQ(c2.fallback_spans, 0);
    }
    // K below 0.499 inside a span with short ends (|a| = |b| = 0.6): every sample falls back.
    {
        SpanOut o(9);
        UnitVectorCounters c;
        unit_vectors_along_span(UnitVectorMethod::Formula1, 0.6f * tilted(0), 0.6f * tilted(10), 9, o.arrays(), c);
        EXPECT_EQ(c.fallback_spans, 0);
        EXPECT_EQ(c.fallback_samples, 9);
        for (int i = 0; i < 9; ++i) EXPECT_NEAR(glm::length(o.at(i)), 1.0f, 1e-6f);
    }
    UnitVectorCounters c;
    EXPECT_EQ(glm::length(normalize_by(UnitVectorMethod::Formula1, Vec3(0.4f, 0, 0), c)), 1.0f);
    EXPECT_EQ(c.fallback_samples, 1);
    EXPECT_THROW(normalize_by(UnitVectorMethod::Barycentric, Vec3(1, 0, 0), c), Error);
}

TEST(ShadeMethods, RsqrtNewtonIsNearlyExact) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> k(0.25f, 4.0f);
    double worst = 0;
    for (int i = 0; i < 100000; ++i) {
        const float v = k(rng);
        worst = std::max(worst, std::abs(rsqrt_newton(v) * std::sqrt(static_cast<double>(v)) - 1.0));
    }
    EXPECT_LT(worst, 3e-7);  // rsqrtps (<= 1.5 2^-12) squared by one Newton step (anchors 1c: 1.99e-7)
}

TEST(ShadeMethods, BarycentricPatchIsTheDocumentedFormula) {
    // The batch evaluation against docs/shade.md's formula written out here:
    // N(c) = sum N_i c_i (2 c_i - 1) + M_12 c_1 c_2 + M_23 c_2 c_3 + M_31 c_3 c_1,
    // M_ij = 4 (N_i + N_j) q(N_i . N_j), q = 0.10275 c^2 - 0.306 c + 0.70475 (barycentric) or
    // 0.103 c^2 - 0.306 c + 0.705 (barycentric-printed), not normalized.
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0, 1);
    double worst = 0;
    for (int t = 0; t < 50; ++t) {
        const Vec3 c0 = random_unit(rng);
        std::array<Vec3, 3> n = {c0, glm::normalize(c0 + 0.2f * random_unit(rng)),
                                 glm::normalize(c0 + 0.2f * random_unit(rng))};
        for (UnitVectorMethod m : {UnitVectorMethod::Barycentric, UnitVectorMethod::BarycentricPrinted}) {
            const bool printed = m == UnitVectorMethod::BarycentricPrinted;
            auto q = [&](double c) { return printed ? 0.103 * c * c - 0.306 * c + 0.705 : 0.10275 * c * c - 0.306 * c + 0.70475; };
            auto M = [&](int i, int j) {
                return 4.0 * (DVec3(n[i]) + DVec3(n[j])) * q(glm::dot(DVec3(n[i]), DVec3(n[j])));
            };
            const QuadraticNormalPatch patch = make_quadratic_patch(m, n);
            std::vector<float> a(16), b(16), c(16);
            for (int i = 0; i < 16; ++i) {
                a[i] = u(rng);
                b[i] = (1 - a[i]) * u(rng);
                c[i] = 1 - a[i] - b[i];
            }
            SpanOut o(16);
            eval_patch_batch(patch, a.data(), b.data(), c.data(), 16, o.arrays());
            for (int i = 0; i < 16; ++i) {
                const double w[3] = {a[i], b[i], c[i]};
                DVec3 want(0);
                for (int k = 0; k < 3; ++k) want += DVec3(n[k]) * w[k] * (2 * w[k] - 1);
                want += M(0, 1) * w[0] * w[1] + M(1, 2) * w[1] * w[2] + M(2, 0) * w[2] * w[0];
                worst = std::max(worst, glm::length(DVec3(o.at(i)) - want));
            }
        }
    }
    std::printf("barycentric patch vs the formula: max %.3g\n", worst);
    EXPECT_LT(worst, 1e-6);  // float evaluation of terms of size ~1: measured 1.5e-7 (7x)
    EXPECT_TRUE(barycentric_triangle_valid({tilted(0), tilted(29), tilted(15)}));
    EXPECT_FALSE(barycentric_triangle_valid({tilted(0), tilted(31), tilted(15)}));
}

TEST(ShadeMethods, SpecularApproximationsMatchDigest10_6) {
    // W with m = (n+1)/(k+1) is exact at n = k; the clamp keeps large n finite at 90 deg.
    const SpecularModel w16 = make_specular_model(SpecularMethod::W16, 16);
    for (double g = 0; g <= 90; g += 1) {
        const float c = static_cast<float>(std::cos(g * kRad));
        EXPECT_NEAR(w16.eval(c), std::pow(c, 16.0f), 2e-6) << g;
    }
    EXPECT_EQ(make_specular_model(SpecularMethod::W16, 100).eval(0.0f), 0.0f);
    // n < k: outside the range, pow instead.
    const SpecularModel low = make_specular_model(SpecularMethod::W16, 8);
    EXPECT_TRUE(low.fell_back());
    EXPECT_EQ(low.eval(0.9f), std::pow(0.9f, 8.0f));
    EXPECT_FALSE(make_specular_model(SpecularMethod::Schlick, 1).fell_back());
    EXPECT_THROW(make_specular_model(SpecularMethod::Pow, 0), Error);
    // Epicentre (cos^n >= 0.5: max relative error) and falloff (< 0.5: max absolute error)
    // over n = 16..1000 (every 4th n, 4001 angles each), digest 10.6: k = 16 2.70 % / 1.35 %,
    // Schlick 18.1 % / 20.3 %, m = n/k 1.5 % / 1.7 %.
    auto errors = [](SpecularMethod m) {
        double epi = 0, fall = 0;
        for (int n = 16; n <= 1000; n += 4) {
            const SpecularModel s = make_specular_model(m, static_cast<float>(n));
            for (int i = 0; i <= 4000; ++i) {
                const double c = std::cos(90.0 * i / 4000 * kRad);
                const double ref = std::pow(c, n), v = s.eval(static_cast<float>(c));
                if (ref >= 0.5) epi = std::max(epi, std::abs(v / ref - 1));
                else fall = std::max(fall, std::abs(v - ref));
            }
        }
        return std::pair<double, double>(epi, fall);
    };
    auto [e16, f16] = errors(SpecularMethod::W16);
    EXPECT_NEAR(e16, 0.0270, 0.0005);
    EXPECT_NEAR(f16, 0.0135, 0.0005);
    auto [es, fs] = errors(SpecularMethod::Schlick);
    EXPECT_NEAR(es, 0.181, 0.003);
    EXPECT_NEAR(fs, 0.203, 0.003);
    auto [enk, fnk] = errors(SpecularMethod::W16nk);
    EXPECT_NEAR(enk, 0.015, 0.001);
    EXPECT_NEAR(fnk, 0.017, 0.001);
    // Batch and scalar forms agree for every method.
    std::vector<float> c(257), out(257);
    for (int i = 0; i < 257; ++i) c[i] = -0.1f + 1.2f * i / 256.0f;
    for (const auto& row : specular_methods()) {
        const SpecularModel s = make_specular_model(row.id, 40);
        specular_batch(s, c.data(), out.data(), 257);
        for (int i = 0; i < 257; ++i) ASSERT_EQ(out[i], s.eval(c[i])) << row.name << " " << c[i];
    }
}

TEST(ShadeMethods, TangentTransformsAreTheReferenceRotation) {
    std::mt19937 rng(5);
    double cart = 0, pol = 0, dot = 0;
    for (int i = 0; i < 20000; ++i) {
        Vec3 n = random_unit(rng);
        const Vec3 l = random_unit(rng);
        if (!normal_only_forms_valid(n)) continue;
        const Vec3 ref = normal_only_frame(n).to_local(l);
        cart = std::max(cart, static_cast<double>(glm::length(tangent_from_object_cartesian(n, l) - ref)));
        pol = std::max(pol, static_cast<double>(glm::length(tangent_from_object_polar(to_polar(n), to_polar(l)) - ref)));
        const Vec3 m = random_unit(rng);
        dot = std::max(dot, std::abs(static_cast<double>(polar_dot(to_polar(m), to_polar(l))) - glm::dot(m, l)));
    }
    EXPECT_LT(cart, 1.5e-4);  // float: 1 - Nz^2 cancels as N nears the pole (10.7: 1e-4 at 0.01 rad); measured 7.8e-5
    EXPECT_LT(pol, 6e-6);   // measured 4.6e-6 (float sin/cos of the angles)
    EXPECT_LT(dot, 3.5e-6); // measured 2.6e-6
    // A proper rotation (det +1), not the printed mirror: cross products are preserved.
    const Vec3 n = glm::normalize(Vec3(0.3f, -0.5f, 0.6f)), a = random_unit(rng), b = random_unit(rng);
    const Vec3 ta = tangent_from_object_cartesian(n, a), tb = tangent_from_object_cartesian(n, b);
    EXPECT_LT(glm::length(glm::cross(ta, tb) - tangent_from_object_cartesian(n, glm::cross(a, b))), 5e-7f);  // 6.7e-8
    // Near the pole: counted fallback to the reference frame, and the result stays exact.
    std::vector<float> nx = {0, 0.3f}, ny = {0.001f, 0.2f}, nz = {std::sqrt(1 - 1e-6f), std::sqrt(1 - 0.13f)};
    std::vector<float> lx = {0.5f, 0.5f}, ly = {0.5f, 0.5f}, lz = {0.7071f, 0.7071f}, ox(2), oy(2), oz(2);
    for (TangentTransform t : {TangentTransform::Cartesian, TangentTransform::Polar}) {
        TangentCounters c;
        tangent_from_object_batch(t, {nx.data(), ny.data(), nz.data()}, {lx.data(), ly.data(), lz.data()}, 2,
                                  {ox.data(), oy.data(), oz.data()}, c);
        EXPECT_EQ(c.samples, 2);
        EXPECT_EQ(c.fallback_samples, 1) << to_string(t);
        for (int i = 0; i < 2; ++i) {
            const Vec3 ref = normal_only_frame(Vec3(nx[i], ny[i], nz[i])).to_local(Vec3(lx[i], ly[i], lz[i]));
            // measured 3e-8..9e-8, polar away from the pole 6.8e-6 (float sin/cos of its angles)
            EXPECT_LT(glm::length(Vec3(ox[i], oy[i], oz[i]) - ref), 1e-5f) << to_string(t) << " " << i;
        }
    }
}

TEST(ShadeMethods, PerturbedCosineExactAzimuthIsNDotH) {
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(0, 1);
    for (int i = 0; i < 1000; ++i) {
        const float tilt = 1.2f * u(rng), psi = 6.2831853f * u(rng);
        const Vec3 nprime(std::sin(tilt) * std::cos(psi), std::sin(tilt) * std::sin(psi), std::cos(tilt));
        Vec3 h = random_unit(rng);
        if (h.z < 0) h.z = -h.z;
        EXPECT_NEAR(perturbed_cos_azimuth(h.z, std::cos(tilt), std::sin(tilt), std::cos(psi), std::sin(psi), h.x, h.y),
                    glm::dot(nprime, h), 2e-6f);
        // The literal form is exact when the tilt and H lie in the u-z plane (sin g = |N x H|).
        const Vec3 hp = glm::normalize(Vec3(h.x, 0, h.z));
        const Vec3 np(std::sin(tilt), 0, std::cos(tilt));
        EXPECT_NEAR(perturbed_cos_literal(hp.z, glm::length(glm::cross(Vec3(0, 0, 1), hp)), std::cos(tilt),
                                          std::sin(tilt), hp.x >= 0 ? 1.0f : -1.0f),
                    glm::dot(np, hp), 1e-6f);
    }
}

namespace {

struct Span {
    TexcoordPlanes p;
    int x0, y, n;
};

// A span of n samples along which u goes from 0 to du and w from 1 to r (depth ratio r):
// u/w and 1/w are linear in x, as for a triangle in perspective.
Span perspective_span(double r, double du, int n, double dv = 0.3) {
    Span s;
    s.x0 = 100;
    s.y = 40;
    s.n = n;
    const double x0 = s.x0 + 0.5, x1 = s.x0 + n - 0.5, y = s.y + 0.5;
    const double q0 = 1.0, q1 = 1.0 / r;  // 1/w at the ends
    const double g = (q1 - q0) / (x1 - x0);
    s.p.g = g;
    s.p.h = 0.001;
    s.p.i = q0 - g * x0 - s.p.h * y;
    const double au = (du * q1 - 0) / (x1 - x0);  // u/w from 0 to du/r
    s.p.ua = au;
    s.p.ub = 0.0005;
    s.p.uc = 0 - au * x0 - s.p.ub * y;
    const double av = (0.2 * q0 + dv * q1 - 0.2 * q0) / (x1 - x0);
    s.p.va = av;
    s.p.vb = -0.0003;
    s.p.vc = 0.2 * q0 - av * x0 - s.p.vb * y;
    return s;
}

double max_texel_error(TexcoordMethod m, const Span& s, TexcoordCounters& c, const TexcoordOptions& o,
                       SpanLayout layout = SpanLayout::Batch) {
    std::vector<float> u(s.n), v(s.n);
    texcoords_along_span(m, s.p, s.x0, s.y, s.n, u.data(), v.data(), c, o, layout);
    double worst = 0;
    for (int k = 0; k < s.n; ++k) {
        double eu, ev;
        exact_texcoord(s.p, s.x0 + k + 0.5, s.y + 0.5, eu, ev);
        worst = std::max({worst, std::abs(u[k] - eu) * o.texture_width, std::abs(v[k] - ev) * o.texture_height});
    }
    return worst;
}

}  // namespace

TEST(ShadeMethods, TexcoordMethodsAgainstExactDivision) {
    TexcoordOptions o;
    o.texture_width = o.texture_height = 256;
    o.max_depth_ratio = 100;  // measure the approximations themselves here
    o.max_affine_error_texels = 1e9;
    // Digest 10.5's spans: u from 0 to 1 over 64 pixels, 256 texels; error in texels.
    const double quad_125 = [&] { TexcoordCounters c; return max_texel_error(TexcoordMethod::Quadratic, perspective_span(1.25, 1, 64), c, o); }();
    const double bez_125 = [&] { TexcoordCounters c; return max_texel_error(TexcoordMethod::Bezier, perspective_span(1.25, 1, 64), c, o); }();
    const double quad_2 = [&] { TexcoordCounters c; return max_texel_error(TexcoordMethod::Quadratic, perspective_span(2, 1, 64), c, o); }();
    const double bez_2 = [&] { TexcoordCounters c; return max_texel_error(TexcoordMethod::Bezier, perspective_span(2, 1, 64), c, o); }();
    EXPECT_NEAR(quad_125, 0.65, 0.05);
    EXPECT_NEAR(bez_125, 0.044, 0.006);
    EXPECT_NEAR(quad_2, 6.84, 0.3);
    EXPECT_NEAR(bez_2, 1.27, 0.1);
    EXPECT_GT(quad_2 / bez_2, 5.0);  // "up to 7x more accurate" with t solved per sample (10.5: 5.4x at r = 2)
    // Exact every 16 / 8: the affine error of each piece, about (sqrt r - 1)/(sqrt r + 1) x the
    // texels it spans (64 / 32 here, minified): worse than the quadratic at 16, better at 8.
    {
        TexcoordCounters c;
        EXPECT_NEAR(max_texel_error(TexcoordMethod::Span16, perspective_span(1.25, 1, 64), c, o), 1.04, 0.05);
        EXPECT_NEAR(max_texel_error(TexcoordMethod::Span8, perspective_span(1.25, 1, 64), c, o), 0.284, 0.02);
    }
    // Additive: the grid value nearest the exact coordinate, grid = 1/16 texel.
    std::mt19937 rng(13);
    std::uniform_real_distribution<double> r(1.0, 10.0), du(-3, 3);
    for (int t = 0; t < 200; ++t) {
        TexcoordCounters c;
        o.max_additive_steps = 1e9;
        const Span s = perspective_span(r(rng), du(rng), 16 + static_cast<int>(rng() % 300));
        for (SpanLayout layout : {SpanLayout::Batch, SpanLayout::Scalar})
            ASSERT_LE(max_texel_error(TexcoordMethod::Additive, s, c, o, layout), 1.0 / 32 + 1e-4) << "span " << t;
        EXPECT_EQ(c.fallback_spans, 0);
        EXPECT_GT(c.additive_steps, 0);
    }
    // Scalar (forward differences) and batch layouts agree.
    for (const auto& row : texcoord_methods()) {
        TexcoordCounters c;
        const Span s = perspective_span(1.2, 0.7, 100);
        const double a = max_texel_error(row.id, s, c, o, SpanLayout::Batch);
        const double b = max_texel_error(row.id, s, c, o, SpanLayout::Scalar);
        EXPECT_NEAR(a, b, 0.01) << row.name;
    }
}

TEST(ShadeMethods, TexcoordFallbacksOutsideTheirRanges) {
    TexcoordOptions o;
    o.texture_width = o.texture_height = 256;
    // Depth ratio 3 across the span (> 1.25): quadratic and Bezier compute it exactly.
    for (TexcoordMethod m : {TexcoordMethod::Quadratic, TexcoordMethod::Bezier}) {
        TexcoordCounters c;
        // The exact division in float, u over 256 texels: measured 3.3e-5 texel; bound 2e-4 (6x).
        EXPECT_LT(max_texel_error(m, perspective_span(3, 1, 64), c, o), 2e-4) << to_string(m);
        EXPECT_EQ(c.fallback_spans, 1) << to_string(m);
        EXPECT_EQ(c.fallback_samples, 64) << to_string(m);
    }
    // span16 / span8: a piece is exact where its affine bound, texels x (sqrt r - 1)/(sqrt r + 1),
    // exceeds 0.25 texel; the others keep their affine error, so the span stays within it.
    // Ratio 1.25 over 64 samples, u over 256 texels: pieces of 16 span about 64 texels
    // (bound 0.6-1.1 texel: all exact); pieces of 8 about 32 (bound 0.15-0.3: 2 of 8 exact).
    {
        TexcoordCounters c;
        EXPECT_LT(max_texel_error(TexcoordMethod::Span16, perspective_span(1.25, 1, 64), c, o), 1e-4);  // 1.4e-5
        EXPECT_EQ(c.fallback_spans, 4);
        TexcoordCounters c8;
        EXPECT_LT(max_texel_error(TexcoordMethod::Span8, perspective_span(1.25, 1, 64), c8, o), 0.25);
        EXPECT_EQ(c8.fallback_spans, 2);
        // Magnified (u and v over 2.56 texels), every piece stays affine.
        TexcoordCounters cm;
        EXPECT_LT(max_texel_error(TexcoordMethod::Span16, perspective_span(1.25, 0.01, 64, 0.01), cm, o), 0.08);  // 0.062
        EXPECT_EQ(cm.fallback_spans, 0);
    }
    // Additive: 40 texels per sample (minified) is over its step budget of 32 per sample.
    {
        TexcoordCounters c;
        EXPECT_LT(max_texel_error(TexcoordMethod::Additive, perspective_span(1.1, 10, 64), c, o), 1e-3);
        EXPECT_EQ(c.fallback_spans, 1);
    }
    // Bezier without perspective (equal end depths) is linear, and exact.
    {
        TexcoordCounters c;
        EXPECT_LT(max_texel_error(TexcoordMethod::Bezier, perspective_span(1.0, 1, 64), c, o), 1.5e-4);  // 1.9e-5
        EXPECT_EQ(c.degenerate_spans, 1);
        EXPECT_EQ(c.fallback_spans, 0);
    }
}

TEST(ShadeMethods, ParallaxIterationConvergesOnAFlatDepth) {
    // Digest 10.8: flat depth 0.05, view 60 deg from the normal: the first step is offset
    // limiting (h V_xy = 0.0433), the iteration converges to h V_xy / V_z = 0.0866.
    Image img(8, 8, 1, 0.5f);  // height 0.5 -> depth 0.5 x 0.1 = 0.05
    const Texture h(img, 1);
    ParallaxOptions o;
    o.depth_scale_uv = 0.1f;
    o.max_view_angle_deg = 70;
    const Vec3 v(std::sin(60 * kRad), 0, std::cos(60 * kRad));
    ReliefCounters c;
    o.seed_iterations = 1;
    EXPECT_NEAR(parallax_seed(h, Vec2(0.5f), v, o, c).x, 0.5f - 0.0433f, 1e-4f);
    o.seed_iterations = 30;
    EXPECT_NEAR(parallax_seed(h, Vec2(0.5f), v, o, c).x, 0.5f - 0.0866f, 1e-5f);
    o.pom_steps = 256;
    EXPECT_NEAR(parallax_pom(h, Vec2(0.5f), v, o, c).x, 0.5f - 0.0866f, 1e-5f);
    EXPECT_EQ(c.fallback_samples, 0);
    // Grazing (80 deg > 70): the seed's method hands the sample to pom, and counts it.
    const Vec3 graze(std::sin(80 * kRad), 0, std::cos(80 * kRad));
    ReliefCounters g;
    const Vec2 a = parallax_seed(h, Vec2(0.5f), graze, o, g), b = parallax_pom(h, Vec2(0.5f), graze, o, g);
    EXPECT_EQ(g.fallback_samples, 1);
    EXPECT_EQ(a, b);
}

TEST(ShadeMethods, ScanlineCoverageEqualsCoreRasterizer) {
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> p(-5, 45);
    for (int t = 0; t < 300; ++t) {
        const DVec2 a(p(rng), p(rng)), b(p(rng), p(rng)), c(p(rng), p(rng));
        std::set<std::pair<int, int>> core, mine;
        rasterize_triangle(a, b, c, 40, 40, [&](int x, int y, double, double, double) { core.insert({x, y}); });
        ScanlineTriangle s;
        if (s.setup(a, b, c)) {
            for (int64_t y = std::max<int64_t>(0, s.y_lo()); y <= std::min<int64_t>(39, s.y_hi()); ++y) {
                int64_t x0, x1;
                if (s.row(y, 0, 40, x0, x1))
                    for (int64_t x = x0; x < x1; ++x) mine.insert({static_cast<int>(x), static_cast<int>(y)});
            }
        }
        ASSERT_EQ(core, mine) << "triangle " << t;
    }
}

TEST(ShadeMethods, DisplayTransformLutMatchesOcio) {
    // Large images go through a 64k-entry ramp evaluated by OCIO; compare with OCIO per pixel
    // (rows of 1024 pixels are small enough to take the direct path).
    Image big(512, 256, 3);
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> d(-0.1f, 1.2f);
    for (float& v : big.pixels) v = d(rng);
    for (int i = 0; i < 3000; ++i) big.pixels[i] = i / 2999.0f * 0.01f;  // the linear toe
    Image lut = big;
    apply_display_transform(lut);
    double worst = 0;
    for (int y = 0; y < big.height; ++y) {
        Image row(big.width, 1, 3);
        for (int x = 0; x < big.width; ++x)
            for (int c = 0; c < 3; ++c) row.at(x, 0, c) = big.at(x, y, c);
        apply_display_transform(row);
        for (int x = 0; x < big.width; ++x)
            for (int c = 0; c < 3; ++c) worst = std::max(worst, static_cast<double>(std::abs(row.at(x, 0, c) - lut.at(x, y, c))));
    }
    EXPECT_LT(worst, 3e-7);
    // 0.18 scene-linear is 0.4614 on the sRGB display.
    Image grey(300, 300, 3, 0.18f);
    apply_display_transform(grey);
    EXPECT_NEAR(grey.at(7, 7, 1), 0.461356f, 2e-6f);
}

TEST(ShadeMethods, CompareMetricsFollowTheirDefinitions) {
    Image b(4, 2, 3, 0.5f), a = b;
    a.at(1, 1, 2) = 0.75f;  // one value off by 0.25
    const CompareResult r = compare_images(a, b);
    EXPECT_EQ(r.values, 24);
    EXPECT_DOUBLE_EQ(r.nmse, 0.0625 / (24 * 0.25));
    EXPECT_DOUBLE_EQ(r.mse, 0.0625 / 24);
    EXPECT_NEAR(r.psnr_db, 10 * std::log10(24 / 0.0625), 1e-9);
    EXPECT_DOUBLE_EQ(r.max_abs, 0.25);
    EXPECT_EQ(r.max_x, 1);
    EXPECT_EQ(r.max_y, 1);
    EXPECT_EQ(r.differing, 1);
    EXPECT_EQ(compare_images(b, b).nmse, 0.0);
    EXPECT_THROW(compare_images(Image(4, 3, 3), b), Error);
    Image na(1, 1, 3), nb(1, 1, 3);
    na.at(0, 0, 2) = 1;
    nb.at(0, 0, 0) = 1;
    CompareResult rn;
    compare_normals(na, nb, rn);
    EXPECT_NEAR(rn.max_angle_deg, 90.0, 1e-9);
}
