#pragma once
// Everything `relief shade` can be told: the methods of each family, lights, material,
// image size and sampling. Plain structs with in-class defaults; units in field names.
#include "core/math.h"
#include "shade/brdf.h"
#include "shade/camera.h"
#include "shade/relief_methods.h"
#include "shade/tangent_transform.h"
#include "shade/texcoord.h"
#include "shade/texture.h"
#include "shade/unit_vectors.h"

#include <string>
#include <vector>

namespace relief {

/// One method per family. The defaults are the ones `relief bench` chose (docs/performance.md:
/// per family the fastest method whose image NMSE stays <= 1e-4 on every demo scene; it warns
/// when a run chooses differently).
struct MethodSet {
    UnitVectorMethod unit = UnitVectorMethod::Linear;
    TexcoordMethod texcoord = TexcoordMethod::Exact;
    SpecularMethod brdf = SpecularMethod::W16;
    TangentTransform tangent = TangentTransform::Tbn;
    ReliefMethod relief = ReliefMethod::Normal;
};

/// Every family at its reference (exact, exact, pow, tbn, and the reference of `relief`).
MethodSet reference_methods(ReliefMethod relief = ReliefMethod::Normal);

/// "unit=formula1,brdf=w16,..." (families: unit, texcoord, brdf, tangent, relief); the
/// words "reference" and "default" select those sets and may be followed by overrides
/// ("reference,brdf=w16"). Unknown families or methods are Usage errors listing the
/// valid names.
MethodSet parse_method_set(const std::string& text, MethodSet base = {});
std::string to_string(const MethodSet& m);

struct Light {
    enum class Kind { Directional, Point };
    Kind kind = Kind::Directional;
    Vec3 direction{0, 0, 1};    ///< directional: unit vector toward the light (world)
    bool camera_relative = false;  ///< directional: `direction` is in camera space (x right, y up, z to the viewer)
    Vec3 position_world{0};     ///< point light
    Vec3 colour{1, 1, 1};
    float intensity = 1.0f;     ///< directional: irradiance; point: intensity (irradiance at distance 1)
};

/// "dir=x,y,z" | "view=x,y,z" | "point=x,y,z", then optional ":intensity=I:color=r,g,b".
Light parse_light(const std::string& text);
/// The key light used when none is given: from the upper left, in front of the object.
Light default_light();

struct Material {
    Vec3 albedo{0.62f, 0.62f, 0.62f};  ///< scene-linear; not used where a colour map (--color) is given
    float ambient = 0.06f;             ///< fraction of albedo added everywhere
    float specular = 0.30f;            ///< weight of the lobe
    float exponent = 32.0f;            ///< n of cos^n
    SpecularLobe lobe = SpecularLobe::Blinn;
};

struct ShadeSettings {
    int width_px = 1024;
    int height_px = 1024;
    int supersampling = 4;  ///< samples per pixel along each axis (4 -> 16 samples)
    CameraSpec camera;
    std::vector<Light> lights;  ///< empty: default_light()
    Material material;
    MethodSet methods;
    TexcoordOptions texcoord;     ///< texture sizes are filled in by the renderer
    ParallaxOptions parallax;
    TextureWrap wrap = TextureWrap::Repeat;
    bool cull_backfaces = true;
    Vec3 background{0.03f, 0.03f, 0.035f};  ///< scene-linear colour behind the object
    int nthreads = 0;
};

}  // namespace relief
