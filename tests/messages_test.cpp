// Messages of issue 11's class 7: invalid relief metadata reported as invalid (not "no
// metadata"), unknown OCIO displays and views and missing config files named, the normal-only
// tangent-transform error naming the map.
#include "bake/map_metadata.h"
#include "core/error.h"
#include "core/image_io.h"
#include "mesh/assets.h"
#include "mesh/load.h"
#include "shade/colour.h"
#include "tests/support/error_of.h"
#include "tests/support/fork_relief.h"
#include "tests/support/scratch_dir.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

using namespace relief;
using relief::tests::error_of;

TEST(Messages, InvalidHeightMetadataIsReportedAsInvalid) {
    Image img(4, 4, 1);
    // insert_or_assign, not operator[] = "...": GCC 12's -Wrestrict misfires on the latter here.
    img.attributes.insert_or_assign(kMetaHeightScale, "nan");
    img.attributes.insert_or_assign(kMetaExtent, "0");
    const HeightMapScale m = read_height_map_scale(img, "h.png");
    EXPECT_FALSE(m.height_scale);
    EXPECT_FALSE(m.extent);
    ASSERT_EQ(m.problems.size(), 2u);
    EXPECT_NE(m.problems[0].find("h.png: invalid relief:height_scale 'nan'"), std::string::npos) << m.problems[0];
    EXPECT_NE(m.problems[1].find("h.png: invalid relief:extent '0'"), std::string::npos) << m.problems[1];
    img.attributes.clear();
    EXPECT_TRUE(read_height_map_scale(img, "h.png").problems.empty());  // absent: no problem, no value
    img.attributes.insert_or_assign(kMetaHeightScale, "0.25");
    img.attributes.insert_or_assign(kMetaExtent, "2");
    const HeightMapScale ok = read_height_map_scale(img, "h.png");
    EXPECT_EQ(*ok.height_scale, 0.25);
    EXPECT_EQ(*ok.extent, 2.0);
}

TEST(Messages, ColourConfigErrorsNameTheOptionTheValueAndTheValidOnes) {
    Image img(2, 2, 3, 0.5f);
    ColourOptions o;
    o.display = "nope";
    std::string m = error_of([&] { apply_display_transform(img, o); });
    EXPECT_NE(m.find("--display 'nope'"), std::string::npos) << m;
    EXPECT_NE(m.find("displays: sRGB"), std::string::npos) << m;
    o.display.clear();
    o.view = "nope";
    m = error_of([&] { apply_display_transform(img, o); });
    EXPECT_NE(m.find("--view 'nope'"), std::string::npos) << m;
    EXPECT_NE(m.find("views: Standard"), std::string::npos) << m;
    o.view.clear();
    o.config_path = "/nonexistent/config.ocio";
    m = error_of([&] { apply_display_transform(img, o); });
    EXPECT_NE(m.find("--colorconfig /nonexistent/config.ocio: no such file"), std::string::npos) << m;
    o.config_path.clear();
    ::setenv("OCIO", "/nonexistent/env.ocio", 1);
    m = error_of([&] { apply_display_transform(img, o); });
    ::unsetenv("OCIO");
    EXPECT_NE(m.find("$OCIO=/nonexistent/env.ocio: no such file"), std::string::npos) << m;  // before: an empty name
}

TEST(Messages, NormalOnlyTangentErrorNamesTheMap) {
    relief::tests::ScratchDir dir("relief-messages");
    const std::string mesh = dir.file("sphere.obj"), map = dir.file("mikk.png");
    ASSERT_TRUE(relief::tests::in_child([&] {
        write_obj(mesh, make_uv_sphere(8, 4));
        Image n(16, 16, 3);
        for (std::size_t i = 0; i < n.pixels.size(); i += 3) n.pixels[i] = n.pixels[i + 1] = 0.5f, n.pixels[i + 2] = 1.0f;
        NormalMapInfo info;  // MikkTSpace
        set_normal_map_info(n, info);
        write_image(map, n);
    }));
    const auto r = relief::tests::fork_relief({"shade", mesh, "--normal-map", map, "-o", dir.file("p.png"), "--size",
                                               "16", "--method", "tangent=cartesian", "-q"});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(map + " is mikktspace"), std::string::npos) << r.err;
}
