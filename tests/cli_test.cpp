// Command-line behaviour shared by the subcommands: global options, --subdivide.
#include "mesh/assets.h"
#include "mesh/load.h"
#include "tests/support/run_command.h"

#include "tests/support/temp_dir.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

using namespace relief;
using relief::tests::run_relief;

TEST(Cli, GlobalOptionsAfterTheSubcommand) {
    const std::string mesh = std::string(RELIEF_TEST_DATA) + "/quad_seam.obj";
    // --quiet and --threads are global; they work before and after the subcommand.
    EXPECT_EQ(run_relief("-q info '" + mesh + "'").first, 0);
    EXPECT_EQ(run_relief("info '" + mesh + "' --quiet -j 1").first, 0);
    const auto [bad, bad_err] = run_relief("info '" + mesh + "' --no-such-option");
    EXPECT_EQ(bad, 2) << bad_err;
}

TEST(Cli, BakeAndShadeSubdivideTheMeshFirst) {
    const relief::tests::TempDir dir("cli-subdivide");
    const std::string low = dir / "low.obj", high = dir / "high.ply";
    write_obj(low, make_uv_sphere(8, 4));
    write_ply(high, make_cube_sphere(16));
    const std::string out = dir / "n.png";
    const auto [rc, err] = run_relief("bake '" + low + "' --high '" + high + "' -o '" + out + "' --size 64 --subdivide 4");
    EXPECT_EQ(rc, 0) << err;
    // 8x4 sphere = 48 triangles; refining to 4 degrees multiplies them (docs/subdivision.md).
    EXPECT_NE(err.find("subdivided"), std::string::npos) << err;
    EXPECT_NE(err.find("48 -> "), std::string::npos) << err;
    EXPECT_TRUE(std::filesystem::exists(out));
    // shade --subdivide refines the same way before rendering the map baked on the refined mesh.
    const std::string png = dir / "preview.png";
    const auto [shade_rc, shade_err] = run_relief("shade '" + low + "' --normal-map '" + out + "' -o '" + png +
                                                  "' --size 64 --ss 1 --subdivide 4");
    EXPECT_EQ(shade_rc, 0) << shade_err;
    EXPECT_NE(shade_err.find("48 -> "), std::string::npos) << shade_err;
    EXPECT_TRUE(std::filesystem::exists(png));
    const auto [cage_rc, cage_err] = run_relief("bake '" + low + "' --high '" + high + "' --cage '" + low + "' -o '" +
                                                out + "' --subdivide 4");
    EXPECT_EQ(cage_rc, 2) << cage_err;
    EXPECT_NE(cage_err.find("--cage"), std::string::npos) << cage_err;
}
