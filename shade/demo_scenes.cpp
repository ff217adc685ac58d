#include "shade/demo_scenes.h"

#include "bake/ray_bake.h"
#include "mesh/assets.h"

namespace relief {

float demo_plane_depth_scale_uv() { return static_cast<float>(ReliefHeightField{}.max_height() / 2.0); }

DemoShadeAsset make_demo_shade_asset(const std::string& name, int map_size, TangentFrame frame, int nthreads) {
    const DemoAsset a = make_demo_asset(name, true);
    DemoShadeAsset d;
    d.name = name;
    d.mesh = a.low;
    BakeSettings bs;
    bs.width = bs.height = map_size;
    bs.frame = frame;
    // The maps the shading studies measure on (docs/shade.md) were baked with pn, the most
    // exact evaluation on these analytic assets; kept so when flat became the default.
    bs.refinement = HitRefinement::PN;
    bs.want_object = bs.want_coverage = bs.want_distance = false;
    bs.nthreads = nthreads;
    BakeResult r = bake_from_high(a.low, nullptr, a.high, bs);
    d.normals = std::move(pad_tangent_fully(r));
    d.info.space = NormalSpace::Tangent;
    d.info.frame = frame;
    d.info.green = GreenConvention::OpenGL;
    d.info.encoding = NormalEncoding::Rgb;
    d.info.from_metadata = true;
    if (a.height_field) d.height = height_field_image(*a.height_field, map_size);
    return d;
}

}  // namespace relief
