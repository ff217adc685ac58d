// The renderer against the shading model docs/shade.md states, computed here from scratch:
// every pixel's ray from the documented pinhole camera (eye, target, up, vertical fov; pixel
// centres at +0.5), its own intersection with the mesh and the interpolated normal there, and
// colour = albedo (ambient + sum I att max(0, n.l)) + ks sum I att lobe [n.l > 0] per channel,
// att = 1 (directional) or 1/d^2 (point), lobe = max(0, n.H)^e (Blinn, H = normalize(L + V)) or
// max(0, R.V)^e (Phong, R = 2 (n.L) n - L). Nothing here is taken from the renderer: a wrong term
// in its lighting loop, camera or texture lookups changes pixels these tests predict.
#include "core/image_io.h"
#include "mesh/assets.h"
#include "mesh/load.h"
#include "shade/colour.h"
#include "shade/maps.h"
#include "shade/preview.h"
#include "shade/renderer.h"
#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

using namespace relief;

namespace {

// ---- the model, in double -------------------------------------------------------------------

struct TestLight {
    bool point = false;
    DVec3 dir{0, 0, 1};  // toward the light (directional), unit
    DVec3 pos{0};        // point light
    DVec3 radiance{1};   // colour x intensity
};

struct TestMaterial {
    DVec3 albedo{0.62};
    double ambient = 0.06, ks = 0.3, exponent = 32;
    bool phong = false;
};

DVec3 shade_model(const DVec3& P, const DVec3& n, const DVec3& eye, const DVec3& albedo, const TestMaterial& m,
                  const std::vector<TestLight>& lights) {
    const DVec3 V = glm::normalize(eye - P);
    DVec3 c = m.ambient * albedo;
    for (const TestLight& l : lights) {
        DVec3 L = l.dir;
        double att = 1.0;
        if (l.point) {
            const DVec3 d = l.pos - P;
            att = 1.0 / glm::dot(d, d);
            L = glm::normalize(d);
        }
        const double nl = glm::dot(n, L);
        if (!(nl > 0.0)) continue;
        const double cs = m.phong ? glm::dot(2.0 * nl * n - L, V) : glm::dot(n, glm::normalize(L + V));
        const double lobe = std::pow(std::clamp(cs, 0.0, 1.0), m.exponent);
        c += att * l.radiance * (albedo * nl + DVec3(m.ks * lobe));
    }
    return c;
}

// ---- the camera: a pinhole looking from eye at target, vertical fov, W x H samples -----------

struct Pinhole {
    DVec3 eye, forward, right, up;
    double focal;  // samples: (H / 2) / tan(fov / 2)
    int w, h;
    Pinhole(DVec3 e, DVec3 target, DVec3 up_hint, double fov_deg, int W, int H) : eye(e), w(W), h(H) {
        forward = glm::normalize(target - e);
        right = glm::normalize(glm::cross(forward, up_hint));
        up = glm::cross(right, forward);
        focal = 0.5 * H / std::tan(0.5 * fov_deg * kPi / 180.0);
    }
    // The ray through the centre of pixel (x, y) (one sample per pixel; y = 0 the top row).
    DVec3 dir(int x, int y) const {
        const double sx = x + 0.5 - 0.5 * w, sy = 0.5 * h - (y + 0.5);
        return glm::normalize(forward + (sx / focal) * right + (sy / focal) * up);
    }
    CameraSpec spec() const {
        CameraSpec c;
        c.eye = Vec3(eye);
        c.target = Vec3(eye + forward);
        c.up = Vec3(up);
        c.fov_y_deg = static_cast<float>(2.0 * std::atan(0.5 * h / focal) * 180.0 / kPi);
        return c;
    }
    std::string cli() const {
        const DVec3 t = eye + forward;
        return fmt::format("eye={},{},{}:target={},{},{}:up={},{},{}:fov={}", eye.x, eye.y, eye.z, t.x, t.y, t.z, up.x,
                           up.y, up.z, 2.0 * std::atan(0.5 * h / focal) * 180.0 / kPi);
    }
};

// Where a ray meets the mesh: nearest front-or-back triangle, barycentrics in double
// (Moller-Trumbore over every triangle: slow and obviously right).
struct MeshHit {
    int tri = -1;
    double t = 0, c1 = 0, c2 = 0;
    bool front = true;
};
MeshHit intersect_mesh(const Mesh& m, const DVec3& o, const DVec3& d) {
    MeshHit best;
    best.t = 1e300;
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
        const DVec3 p0(m.position(t, 0)), p1(m.position(t, 1)), p2(m.position(t, 2));
        const DVec3 e1 = p1 - p0, e2 = p2 - p0, pv = glm::cross(d, e2);
        const double det = glm::dot(e1, pv);
        if (std::abs(det) < 1e-300) continue;
        const DVec3 tv = o - p0, qv = glm::cross(tv, e1);
        const double u = glm::dot(tv, pv) / det, v = glm::dot(d, qv) / det, tt = glm::dot(e2, qv) / det;
        if (u < 0 || v < 0 || u + v > 1 || tt <= 0 || tt >= best.t) continue;
        best = {static_cast<int>(t), tt, u, v, glm::dot(glm::cross(e1, e2), d) < 0};
    }
    return best;
}
DVec3 interpolated_normal(const Mesh& m, const MeshHit& h) {
    const double c0 = 1 - h.c1 - h.c2;
    return glm::normalize(c0 * DVec3(m.normal(h.tri, 0)) + h.c1 * DVec3(m.normal(h.tri, 1)) +
                          h.c2 * DVec3(m.normal(h.tri, 2)));
}
DVec2 interpolated_uv(const Mesh& m, const MeshHit& h) {
    const double c0 = 1 - h.c1 - h.c2;
    return c0 * DVec2(m.uv(h.tri, 0)) + h.c1 * DVec2(m.uv(h.tri, 1)) + h.c2 * DVec2(m.uv(h.tri, 2));
}

// The renderer's inputs for the same scene.
Light to_light(const TestLight& t, double intensity, const DVec3& colour) {
    Light l;
    l.kind = t.point ? Light::Kind::Point : Light::Kind::Directional;
    l.direction = Vec3(t.dir);
    l.position_world = Vec3(t.pos);
    l.intensity = static_cast<float>(intensity);
    l.colour = Vec3(colour);
    return l;
}
Material to_material(const TestMaterial& m) {
    Material r;
    r.albedo = Vec3(m.albedo);
    r.ambient = static_cast<float>(m.ambient);
    r.specular = static_cast<float>(m.ks);
    r.exponent = static_cast<float>(m.exponent);
    r.lobe = m.phong ? SpecularLobe::Phong : SpecularLobe::Blinn;
    return r;
}

struct Scene {
    std::vector<TestLight> lights;
    std::vector<Light> render_lights;
    TestMaterial material;
    void add(TestLight l, double intensity, DVec3 colour) {
        l.radiance = intensity * colour;
        if (!l.point) l.dir = glm::normalize(l.dir);
        lights.push_back(l);
        render_lights.push_back(to_light(l, intensity, colour));
    }
};

ShadeSettings settings_for(const Pinhole& cam, const Scene& sc, const std::string& methods) {
    ShadeSettings s;
    s.width_px = cam.w;
    s.height_px = cam.h;
    s.supersampling = 1;
    s.camera = cam.spec();
    s.lights = sc.render_lights;
    s.material = to_material(sc.material);
    s.methods = parse_method_set(methods);
    s.background = Vec3(0.0f);
    return s;
}

// Per pixel: the expected colour, or nothing where the pixel is not well inside the mesh
// (its ray and its 4 neighbours' all hit front faces: no silhouette or edge pixel whose
// coverage depends on the rasterizer's snapping).
using Expect = std::function<std::optional<DVec3>(const MeshHit&, const DVec3& P)>;

struct Comparison {
    double max_err = 0;  // max over pixels and channels of |render - model|
    double max_value = 0;
    int pixels = 0;
};

Comparison compare_with_model(const Image& img, const Mesh& mesh, const Pinhole& cam, const Expect& expect,
                              bool back_faces = false) {
    Comparison c;
    std::vector<MeshHit> grid(std::size_t(cam.w) * cam.h);
    for (int y = 0; y < cam.h; ++y)
        for (int x = 0; x < cam.w; ++x) grid[std::size_t(y) * cam.w + x] = intersect_mesh(mesh, cam.eye, cam.dir(x, y));
    auto hits = [&](int x, int y) {
        if (x < 0 || y < 0 || x >= cam.w || y >= cam.h) return false;
        const MeshHit& h = grid[std::size_t(y) * cam.w + x];
        return h.tri >= 0 && (h.front || back_faces);
    };
    for (int y = 0; y < cam.h; ++y)
        for (int x = 0; x < cam.w; ++x) {
            if (!hits(x, y) || !hits(x - 1, y) || !hits(x + 1, y) || !hits(x, y - 1) || !hits(x, y + 1)) continue;
            const DVec3 d = cam.dir(x, y);
            const MeshHit& h = grid[std::size_t(y) * cam.w + x];
            const std::optional<DVec3> want = expect(h, cam.eye + h.t * d);
            if (!want) continue;
            ++c.pixels;
            for (int k = 0; k < 3; ++k) {
                c.max_err = std::max(c.max_err, std::abs(double(img.at(x, y, k)) - (*want)[k]));
                c.max_value = std::max(c.max_value, (*want)[k]);
            }
            EXPECT_EQ(img.at(x, y, 3), 1.0f) << x << "," << y;
        }
    return c;
}

// A plane z = 0 over [-1, 1]^2 (normal +z, u = (x + 1) / 2, v = (y + 1) / 2), in 4 x 4 quads.
const Mesh& plane() {
    static const Mesh m = make_plane(4);
    return m;
}

Scene two_light_scene(bool phong) {
    Scene sc;
    sc.material.albedo = DVec3(0.7, 0.5, 0.3);
    sc.material.ambient = 0.1;
    sc.material.ks = 0.4;
    sc.material.exponent = 20;
    sc.material.phong = phong;
    sc.add({false, DVec3(-0.3, 0.4, 0.85)}, 0.8, DVec3(1.0, 0.8, 0.6));
    sc.add({true, {}, DVec3(0.35, -0.25, 0.6)}, 0.45, DVec3(0.5, 0.7, 1.0));
    return sc;
}

}  // namespace

TEST(ShadeAnalytic, PlaneUnderDirectionalAndPointLights) {
    // Camera above and in front of the plane; a white-ish directional light and a bluish point
    // light 0.6 above it (falloff from 1/0.36 under it to 1/5 at the far corner). Reference
    // methods: the model exactly, up to float rounding. Measured max error 7.8e-7 (Blinn) and
    // 9.4e-7 (Phong) on values up to 1.3; bound 2e-6 (2-2.6x: float rounding of the per-sample
    // vectors, which varies with the compiler's vectorization).
    const Pinhole cam(DVec3(0.3, -2.2, 2.5), DVec3(0.05, 0.1, 0), DVec3(0, 0, 1), 40, 48, 48);
    for (bool phong : {false, true}) {
        const Scene sc = two_light_scene(phong);
        const ShadeScene scene = make_shade_scene(plane(), nullptr, NormalMapInfo{});
        const ShadeResult r = render(scene, settings_for(cam, sc, "reference,relief=none"));
        const Expect model = [&](const MeshHit& h, const DVec3& P) -> std::optional<DVec3> {
            return shade_model(P, interpolated_normal(plane(), h), cam.eye, sc.material.albedo, sc.material, sc.lights);
        };
        const Comparison c = compare_with_model(r.image, plane(), cam, model);
        std::printf("plane %s: %d pixels, max |render - model| %.3g (values up to %.3f)\n", phong ? "phong" : "blinn",
                    c.pixels, c.max_err, c.max_value);
        EXPECT_GT(c.pixels, 1000);
        EXPECT_LT(c.max_err, 2e-6) << (phong ? "phong" : "blinn");
        // The seed's lobe approximation w16 instead of pow: off by at most
        // max_c |(m (c - 1) + 1)^16 - c^n| (m = (n + 1) / 17, digest 5.2) times ks x the lights'
        // radiance at the surface, that maximum computed here by sampling c. (Measured 1.4e-3
        // against a bound of 2.2e-3.)
        double lobe_err = 0;
        const double n = sc.material.exponent, mm = (n + 1) / 17;
        for (int i = 0; i <= 100000; ++i) {
            const double cc = i / 100000.0;
            lobe_err = std::max(lobe_err, std::abs(std::pow(std::max(mm * (cc - 1) + 1, 0.0), 16) - std::pow(cc, n)));
        }
        double radiance = 0;
        for (const TestLight& l : sc.lights) {
            const double att = l.point ? 1.0 / (l.pos.z * l.pos.z) : 1.0;
            radiance += att * std::max({l.radiance.x, l.radiance.y, l.radiance.z});
        }
        const ShadeResult d = render(scene, settings_for(cam, sc, "reference,brdf=w16,relief=none"));
        const Comparison cd = compare_with_model(d.image, plane(), cam, model);
        std::printf("plane %s w16: max |render - model| %.3g (bound %.3g)\n", phong ? "phong" : "blinn", cd.max_err,
                    lobe_err * sc.material.ks * radiance);
        EXPECT_LT(cd.max_err, lobe_err * sc.material.ks * radiance + 2e-6) << (phong ? "phong" : "blinn");
        EXPECT_GT(cd.max_err, 1e-5);  // it is an approximation (so this comparison can fail)
    }
}

TEST(ShadeAnalytic, SphereWithInterpolatedNormals) {
    // A 48 x 24 UV sphere (vertex normals = exact sphere normals) shaded with its interpolated,
    // normalized vertex normals (docs/shade.md: N is the unit-vector family's output); the test
    // finds each pixel's triangle and barycentrics itself. Measured max error 9.6e-7 (Blinn),
    // 9.9e-7 (Phong); bound 3e-6 (3x).
    const Mesh sphere = make_uv_sphere(48, 24);
    const Pinhole cam(DVec3(0.8, -3.4, 1.3), DVec3(0, 0, 0), DVec3(0, 0, 1), 38, 56, 48);
    for (bool phong : {false, true}) {
        Scene sc = two_light_scene(phong);
        sc.lights[1].pos = DVec3(1.2, -1.4, 0.9);  // the point light outside the sphere
        sc.render_lights[1].position_world = Vec3(sc.lights[1].pos);
        const ShadeScene scene = make_shade_scene(sphere, nullptr, NormalMapInfo{});
        const ShadeResult r = render(scene, settings_for(cam, sc, "reference,relief=none"));
        const Comparison c = compare_with_model(r.image, sphere, cam, [&](const MeshHit& h, const DVec3& P) {
            return std::optional<DVec3>(
                shade_model(P, interpolated_normal(sphere, h), cam.eye, sc.material.albedo, sc.material, sc.lights));
        });
        std::printf("sphere %s: %d pixels, max |render - model| %.3g (values up to %.3f)\n", phong ? "phong" : "blinn",
                    c.pixels, c.max_err, c.max_value);
        EXPECT_GT(c.pixels, 900);
        EXPECT_LT(c.max_err, 3e-6) << (phong ? "phong" : "blinn");
        EXPECT_GT(c.max_value, 0.5);  // the highlight is in view
    }
}

TEST(ShadeAnalytic, ConstantTangentMapTiltsTheNormalInTheMikkTSpaceFrame) {
    // A constant tangent-space normal t on the plane, whose MikkTSpace frame is T = +x (+u),
    // B = +y (+v), N = +z: the shading normal is normalize(t.x T + t.y B + t.z N). A flipped
    // bitangent, green or tangent changes it. Measured max error 7.2e-7; bound 2e-6 (2.8x).
    const DVec3 t = glm::normalize(DVec3(0.35, -0.25, 0.9));
    Image map(8, 8, 3);
    for (int i = 0; i < 64; ++i)
        for (int k = 0; k < 3; ++k) map.pixels[3 * i + k] = static_cast<float>(t[k]);
    const Texture tex(map, 3);
    const Pinhole cam(DVec3(-0.4, -2.0, 2.6), DVec3(0, 0.1, 0), DVec3(0, 0, 1), 40, 40, 40);
    Scene sc = two_light_scene(false);
    const ShadeScene scene = make_shade_scene(plane(), &tex, NormalMapInfo{});
    const ShadeResult r = render(scene, settings_for(cam, sc, "reference"));
    const DVec3 n = glm::normalize(t.x * DVec3(1, 0, 0) + t.y * DVec3(0, 1, 0) + t.z * DVec3(0, 0, 1));
    const Comparison c = compare_with_model(r.image, plane(), cam, [&](const MeshHit&, const DVec3& P) {
        return std::optional<DVec3>(shade_model(P, n, cam.eye, sc.material.albedo, sc.material, sc.lights));
    });
    std::printf("tilted map: %d pixels, max |render - model| %.3g\n", c.pixels, c.max_err);
    EXPECT_GT(c.pixels, 600);
    EXPECT_LT(c.max_err, 2e-6);
    // DirectX green: the same map with y negated, read as DirectX, is the same surface.
    Image dx = map;
    for (int i = 0; i < 64; ++i) dx.pixels[3 * i + 1] = -dx.pixels[3 * i + 1];
    MapReport rep;
    NormalMapOverrides ov;
    ov.green = GreenConvention::DirectX;
    Image enc(8, 8, 3);
    for (std::size_t i = 0; i < enc.pixels.size(); ++i) enc.pixels[i] = 0.5f * dx.pixels[i] + 0.5f;
    const LoadedNormalMap dxm = decode_normal_map(enc, "dx", ov, TextureWrap::Repeat, rep);
    const ShadeResult rd = render(make_shade_scene(plane(), &dxm.texture, dxm.info), settings_for(cam, sc, "reference"));
    const Comparison cdx = compare_with_model(rd.image, plane(), cam, [&](const MeshHit&, const DVec3& P) {
        return std::optional<DVec3>(shade_model(P, n, cam.eye, sc.material.albedo, sc.material, sc.lights));
    });
    EXPECT_LT(cdx.max_err, 2e-6);
}

TEST(ShadeAnalytic, TwoSidedDrawsBackFacesWithTheMeshNormals) {
    // The plane seen from below. Culled by default (background, alpha 0); with two-sided
    // rendering drawn and shaded with the mesh's own normal (+z, not flipped: docs/shade.md),
    // so a light from below gives ambient only and a light from above lights it.
    const Pinhole cam(DVec3(0.2, -1.6, -2.4), DVec3(0, 0.05, 0), DVec3(0, 0, 1), 45, 32, 32);
    for (const DVec3& dir : {DVec3(0.2, -0.3, -0.9), DVec3(0.3, 0.2, 0.9)}) {
        Scene sc = two_light_scene(false);
        sc.lights.resize(1);
        sc.render_lights.resize(1);
        sc.lights[0].dir = glm::normalize(dir);
        sc.render_lights[0].direction = Vec3(sc.lights[0].dir);
        const ShadeScene scene = make_shade_scene(plane(), nullptr, NormalMapInfo{});
        ShadeSettings s = settings_for(cam, sc, "reference,relief=none");
        const ShadeResult culled = render(scene, s);
        for (std::size_t i = 3; i < culled.image.pixels.size(); i += 4) ASSERT_EQ(culled.image.pixels[i], 0.0f);
        s.cull_backfaces = false;
        const ShadeResult two = render(scene, s);
        const Comparison c = compare_with_model(
            two.image, plane(), cam,
            [&](const MeshHit& h, const DVec3& P) {
                EXPECT_FALSE(h.front);
                return std::optional<DVec3>(shade_model(P, interpolated_normal(plane(), h), cam.eye,
                                                        sc.material.albedo, sc.material, sc.lights));
            },
            true);
        std::printf("two-sided, light (%.1f, %.1f, %.1f): %d pixels, max |render - model| %.3g\n", dir.x, dir.y, dir.z,
                    c.pixels, c.max_err);
        EXPECT_GT(c.pixels, 300);
        EXPECT_LT(c.max_err, 5e-7);  // measured 8.4e-8 (6x: float rounding)
    }
}

TEST(ShadeAnalytic, ColourMapIsConvertedFromSrgbToSceneLinear) {
    // A 16 x 16 sRGB 8-bit texture of four 8 x 8 blocks, each its own colour; the albedo of a
    // pixel whose bilinear footprint lies inside one block is that block's colour through the
    // sRGB EOTF (IEC 61966-2-1), computed here. The blocks also pin the texture's orientation:
    // u along +x, v = 0 at the bottom of the image (OBJ convention).
    const tests::TempDir dir("shade-analytic");
    const int q[4][3] = {{200, 40, 30}, {30, 180, 60}, {20, 50, 220}, {240, 230, 90}};  // TL, TR, BL, BR
    Image tex(16, 16, 3);
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x)
            for (int k = 0; k < 3; ++k) tex.at(x, y, k) = q[(y >= 8) * 2 + (x >= 8)][k] / 255.0f;
    ImageWriteOptions w;
    w.pixel_type = PixelType::UInt8;
    write_image(dir / "colour.png", tex, w);
    MapReport rep;
    const Texture colour = load_color_map(dir / "colour.png", "sRGB", {}, TextureWrap::Repeat, rep);
    auto eotf = [](double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); };
    const Pinhole cam(DVec3(0.1, -0.3, 3.0), DVec3(0, 0, 0), DVec3(0, 1, 0), 45, 40, 40);
    Scene sc = two_light_scene(false);
    ShadeScene scene = make_shade_scene(plane(), nullptr, NormalMapInfo{}, nullptr, nullptr, &colour);
    const ShadeResult r = render(scene, settings_for(cam, sc, "reference,relief=none"));
    int per_block[4] = {0, 0, 0, 0};
    const Comparison c = compare_with_model(r.image, plane(), cam, [&](const MeshHit& h, const DVec3& P) {
        const DVec2 uv = interpolated_uv(plane(), h);
        // Texel space: x = 16 u - 0.5, row = 16 (1 - v) - 0.5; inside a block's bilinear interior?
        const double tx = 16 * uv.x - 0.5, ty = 16 * (1 - uv.y) - 0.5;
        const int bx = tx < 7 ? 0 : tx > 8 ? 1 : -1, by = ty < 7 ? 0 : ty > 8 ? 1 : -1;
        if (bx < 0 || by < 0 || tx < 0 || ty < 0 || tx > 15 || ty > 15) return std::optional<DVec3>();
        ++per_block[by * 2 + bx];
        const int* b = q[by * 2 + bx];
        const DVec3 albedo(eotf(b[0] / 255.0), eotf(b[1] / 255.0), eotf(b[2] / 255.0));
        return std::optional<DVec3>(
            shade_model(P, interpolated_normal(plane(), h), cam.eye, albedo, sc.material, sc.lights));
    });
    std::printf("colour map: %d pixels (%d %d %d %d per block), max |render - model| %.3g\n", c.pixels, per_block[0],
                per_block[1], per_block[2], per_block[3], c.max_err);
    for (int b = 0; b < 4; ++b) EXPECT_GT(per_block[b], 50) << b;
    // OCIO's sRGB curve in float against the double formula: measured 8.0e-7; bound 2e-6 (2.5x).
    EXPECT_LT(c.max_err, 2e-6);
}

TEST(ShadeAnalytic, CommandLineLightsAndMaterialAsDocumented) {
    // `relief shade` with every lighting and material option, written as a scene-linear EXR
    // (half floats: relative error <= 2^-11), against the model. A camera-space light
    // (view=x,y,z: x right, y up, z toward the viewer) is the world direction
    // x right + y up - z forward of the camera.
    const tests::TempDir dir("shade-analytic-cli");
    write_obj(dir / "plane.obj", plane());
    const Pinhole cam(DVec3(0.3, -2.2, 2.5), DVec3(0.05, 0.1, 0), DVec3(0, 0, 1), 40, 40, 40);
    for (bool phong : {false, true}) {
        Scene sc = two_light_scene(phong);
        const DVec3 view(-0.4, 0.5, 0.75);  // camera space
        TestLight vl;
        vl.dir = glm::normalize(view.x * cam.right + view.y * cam.up - view.z * cam.forward);
        vl.radiance = 0.3 * DVec3(0.9, 1.0, 0.7);
        sc.lights.push_back(vl);
        const std::string args = fmt::format(
            "shade {} -o {} --size 40 --ss 1 --camera {} --light dir=-0.3,0.4,0.85:intensity=0.8:color=1,0.8,0.6 "
            "--light point=0.35,-0.25,0.6:intensity=0.45:color=0.5,0.7,1 --light view=-0.4,0.5,0.75:intensity=0.3:"
            "color=0.9,1,0.7 --lobe {} --exponent 20 --specular 0.4 --ambient 0.1 --albedo 0.7,0.5,0.3 "
            "--method reference --background 0,0,0",
            dir.quoted("plane.obj"), dir.quoted(phong ? "p.exr" : "b.exr"), cam.cli(), phong ? "phong" : "blinn");
        const auto [rc, err] = tests::run_relief(args);
        ASSERT_EQ(rc, 0) << err;
        const Image img = read_image(dir / (phong ? "p.exr" : "b.exr"));
        ASSERT_EQ(img.channels, 4);
        const Comparison c = compare_with_model(img, plane(), cam, [&](const MeshHit& h, const DVec3& P) {
            return std::optional<DVec3>(
                shade_model(P, interpolated_normal(plane(), h), cam.eye, sc.material.albedo, sc.material, sc.lights));
        });
        std::printf("cli %s: %d pixels, max |exr - model| %.3g (values up to %.3f)\n", phong ? "phong" : "blinn",
                    c.pixels, c.max_err, c.max_value);
        EXPECT_GT(c.pixels, 700);
        // Half rounding: 2^-11 of values below 2, plus the float render's 2e-6.
        EXPECT_LT(c.max_err, c.max_value * std::ldexp(1.0, -11) + 2e-6) << (phong ? "phong" : "blinn");
    }
}

TEST(ShadeAnalytic, TexturePreviewLightsTheMapAsAFlatImage) {
    // `relief shade --normal-map MAP` without a mesh: the map seen straight on (view (0, 0, 1),
    // texture space = camera space), each pixel lit by the model with the map's normal. Two
    // halves of different normals pin the orientation (x right, v up). Measured 8.9e-8; bound
    // 5e-7 (5.6x: float rounding).
    // Quadrants of different normals (top left, top right, bottom left, bottom right).
    const DVec3 q[4] = {glm::normalize(DVec3(0.3, 0.2, 0.9)), glm::normalize(DVec3(-0.2, -0.4, 0.8)),
                        glm::normalize(DVec3(0.5, -0.1, 0.7)), glm::normalize(DVec3(-0.1, 0.6, 0.75))};
    auto quadrant = [&](int x, int y) { return q[(y >= 8) * 2 + (x >= 16)]; };
    Image map(32, 16, 3);
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 32; ++x)
            for (int k = 0; k < 3; ++k) map.at(x, y, k) = static_cast<float>(quadrant(x, y)[k]);
    const Texture tex(map, 3, TextureWrap::Clamp);
    Scene sc = two_light_scene(false);
    sc.lights.resize(1);
    sc.render_lights.resize(1);
    ShadeSettings s;
    s.width_px = 32;
    s.height_px = 16;
    s.supersampling = 1;
    s.lights = sc.render_lights;
    s.material = to_material(sc.material);
    s.methods = reference_methods();
    const Image img = texture_space_preview(tex, s);
    double worst = 0;
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 32; ++x) {
            if (x == 15 || x == 16 || y == 7 || y == 8) continue;  // bilinear blends across the boundaries
            // Directional light only: the view vector is (0, 0, 1) everywhere, P does not matter.
            const DVec3 want =
                shade_model(DVec3(0), quadrant(x, y), DVec3(0, 0, 1), sc.material.albedo, sc.material, sc.lights);
            for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(double(img.at(x, y, k)) - want[k]));
        }
    std::printf("texture preview: max |preview - model| %.3g\n", worst);
    EXPECT_LT(worst, 5e-7);
}
