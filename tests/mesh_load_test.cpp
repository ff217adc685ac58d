// Loaders on good files and on the malformed corpus in tests/data/bad.
#include "core/error.h"
#include "mesh/info.h"
#include "mesh/load.h"
#include "tests/support/run_command.h"

#include "tests/support/temp_dir.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

using namespace relief;
using relief::tests::run_relief;

namespace {

std::string data(const std::string& name) { return std::string(RELIEF_TEST_DATA) + "/" + name; }

std::string load_error(const std::string& path, const MeshLoadOptions& o = {}) {
    try {
        load_mesh(path, o);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(MeshLoad, QuadWithUvSeamKeepsEveryTrianglesUvs) {
    MeshLoadReport rep;
    const Mesh m = load_mesh(data("quad_seam.obj"), {}, &rep);
    ASSERT_EQ(m.triangle_count(), 4u);
    EXPECT_EQ(rep.polygons_triangulated, 2u);
    // The file's corners: quad 1 = v1/vt1 v2/vt2 v5/vt3 v4/vt4, quad 2 = v2/vt5 v3/vt6 v6/vt7 v5/vt8.
    const Vec2 vt[8] = {{0, 0}, {0.4f, 0}, {0.4f, 0.4f}, {0, 0.4f}, {0.6f, 0.6f}, {1, 0.6f}, {1, 1}, {0.6f, 1}};
    const int quad_v[2][4] = {{0, 1, 4, 3}, {1, 2, 5, 4}};
    const int quad_t[2][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}};
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const int q = static_cast<int>(t / 2);
        for (int k = 0; k < 3; ++k) {
            const uint32_t v = m.triangles[t][k];
            int corner = -1;
            for (int c = 0; c < 4; ++c)
                if (quad_v[q][c] == static_cast<int>(v)) corner = c;
            ASSERT_GE(corner, 0) << "triangle " << t << " uses a vertex outside its quad";
            EXPECT_EQ(m.uv(t, k), vt[quad_t[q][corner]]) << "triangle " << t << " corner " << k;
        }
    }
    // The shared edge (v2, v5) carries different UVs on its two sides: one seam edge.
    EXPECT_EQ(analyze_mesh(m).uv_seam_edges, 1u);
}

TEST(MeshLoad, PolygonFanAndComputedNormals) {
    MeshLoadReport rep;
    const Mesh m = load_mesh(data("pentagon.obj"), {}, &rep);
    ASSERT_EQ(m.triangle_count(), 3u);
    EXPECT_TRUE(rep.normals_computed);
    for (std::size_t t = 0; t < 3; ++t) {
        EXPECT_EQ(m.triangles[t][0], 0u);  // fan from the first corner
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(m.normal(t, k).z, 1.0f, 1e-6f);
        EXPECT_GT(glm::cross(m.position(t, 1) - m.position(t, 0), m.position(t, 2) - m.position(t, 0)).z, 0.0f);
    }
}

TEST(MeshLoad, NegativeIndicesAreRelative) {
    const Mesh m = load_mesh(data("negative_indices.obj"));
    ASSERT_EQ(m.triangle_count(), 1u);
    EXPECT_EQ(m.triangles[0], (Tri{0, 1, 2}));
    EXPECT_EQ(m.uv(0, 2), Vec2(0, 1));
}

TEST(MeshLoad, DegenerateTrianglesDroppedAndCounted) {
    MeshLoadReport rep;
    const Mesh m = load_mesh(data("degenerate.obj"), {}, &rep);
    EXPECT_EQ(m.triangle_count(), 2u);
    EXPECT_EQ(rep.degenerate_dropped, 2u);
    ASSERT_FALSE(rep.warnings.empty());
    EXPECT_NE(rep.warnings[0].find("degenerate.obj:7"), std::string::npos) << rep.warnings[0];
}

TEST(MeshLoad, OtherFormats) {
    const Mesh ply = load_mesh(data("uv_plane.ply"));
    EXPECT_EQ(ply.triangle_count(), 2u);
    ASSERT_TRUE(ply.has_uvs());
    EXPECT_EQ(ply.uv(0, 1), Vec2(1, 0));
    const Mesh off = load_mesh(data("cube.off"));
    EXPECT_EQ(off.triangle_count(), 12u);
    EXPECT_EQ(analyze_mesh(off).boundary_edges, 0u);
    const Mesh stl = load_mesh(data("tri.stl"));
    EXPECT_EQ(stl.triangle_count(), 2u);
    EXPECT_EQ(stl.vertex_count(), 4u);  // STL corners merged by position
    // Found by fuzzing: an element with a huge count but no properties holds no data.
    EXPECT_EQ(load_mesh(data("empty_element.ply")).triangle_count(), 1u);
    // Also found by fuzzing: more than 64 vertex properties, x/y/z after them.
    const Mesh many = load_mesh(data("many_properties.ply"));
    ASSERT_EQ(many.vertex_count(), 3u);
    EXPECT_EQ(many.positions[1], Vec3(1, 0, 0));
}

TEST(MeshLoad, RequireUvs) {
    const std::string e = load_error(data("pentagon.obj"), {.require_uvs = true});
    EXPECT_TRUE(e.empty()) << e;
    const std::string e2 = load_error(data("cube.off"), {.require_uvs = true});
    EXPECT_NE(e2.find("cube.off"), std::string::npos);
    EXPECT_NE(e2.find("no texture coordinates"), std::string::npos) << e2;
}

TEST(MeshLoad, WriteReadRoundTrip) {
    const Mesh a = load_mesh(data("quad_seam.obj"));
    const relief::tests::TempDir dir("mesh-load");
    const std::string obj = dir / "roundtrip.obj", ply = dir / "roundtrip.ply";
    write_obj(obj, a);
    write_ply(ply, load_mesh(data("uv_plane.ply")));
    const Mesh b = load_mesh(obj);
    EXPECT_EQ(a.positions, b.positions);
    EXPECT_EQ(a.triangles, b.triangles);
    EXPECT_EQ(a.uv_tris, b.uv_tris);
    EXPECT_EQ(a.uvs, b.uvs);
    const Mesh c = load_mesh(ply);
    EXPECT_EQ(c.uvs, load_mesh(data("uv_plane.ply")).uvs);
}

// Each malformed file: an error naming the file and the line or face, through the library
// and through `relief info` (non-zero exit, no crash).
struct BadCase {
    const char* file;
    const char* expect;  // a fragment the message must contain (location and problem)
};

TEST(MeshLoad, MalformedFilesGiveLocatedErrors) {
    const BadCase cases[] = {
        {"bad_index.obj", "bad_index.obj:5: vertex index 7 out of range"},
        {"bad_uv_index.obj", "bad_uv_index.obj:5: texture index 2 out of range"},
        {"zero_index.obj", "zero_index.obj:4: vertex index 0 is invalid"},
        {"nan.obj", "nan.obj:2: vertex y is not finite"},
        {"inf.obj", "inf.obj:3: vertex y is out of float range"},
        {"bad_number.obj", "bad_number.obj:2: expected a number for vertex z"},
        {"truncated.obj", "truncated.obj:7: face has 2 corner(s)"},
        {"truncated_number.obj", "truncated_number.obj:5: expected a number"},
        {"two_corners.obj", "two_corners.obj:3: face has 2 corner(s)"},
        {"mixed_uvs.obj", "mixed_uvs.obj:6: face gives texture indices for some corners"},
        {"unknown_statement.obj", "unknown_statement.obj:4: unknown statement 'vertex'"},
        {"garbage.obj", "garbage.obj:1: binary data"},
        {"empty.obj", "empty.obj: file is empty"},
        {"no_faces.obj", "no_faces.obj: no faces"},
        {"bad_index.ply", "face 1: vertex index 9 out of range"},
        {"truncated.ply", "truncated.ply: element 'vertex' claims 4 entries"},
        {"huge_count.ply", "huge_count.ply: element 'vertex' claims 1000000000 entries"},
        {"garbage.ply", "garbage.ply:3: unknown header keyword"},
        {"nan.ply", "nan.ply: vertex 2 has a non-finite coordinate"},
        {"bad_index.off", "bad_index.off:6: face 1: vertex index 5 out of range"},
        {"truncated.off", "truncated.off: OFF header claims 4 vertices and 100000 faces"},
        {"garbage.off", "garbage.off: bad OFF element count"},
        {"truncated.stl", "truncated.stl: not an STL file"},
        {"garbage.stl", "garbage.stl: not an STL file"},
    };
    // Every file in tests/data/bad must be covered here.
    std::size_t files = 0;
    for (const auto& e : std::filesystem::directory_iterator(data("bad"))) files += e.is_regular_file();
    EXPECT_EQ(files, std::size(cases));

    std::string all_paths;
    for (const BadCase& c : cases) {
        const std::string path = data("bad/") + c.file;
        const std::string msg = load_error(path);
        EXPECT_NE(msg.find(c.expect), std::string::npos) << c.file << ": got '" << msg << "'";
        all_paths += " '" + path + "'";
    }
    // Through the CLI, all files in one process (each process costs ~0.4 s of library
    // start-up): every file's message appears and the exit status is 3.
    const auto [rc, err] = run_relief("info" + all_paths);
    EXPECT_EQ(rc, 3) << err;
    for (const BadCase& c : cases) EXPECT_NE(err.find(c.expect), std::string::npos) << c.file << ": " << err;
    // And one file per format alone, so a single bad file sets the exit status by itself.
    for (const char* f : {"nan.obj", "truncated.ply", "bad_index.off", "garbage.stl"}) {
        const auto [rc1, err1] = run_relief("info '" + data("bad/") + f + "'");
        EXPECT_EQ(rc1, 3) << f << ": " << err1;
    }
}
