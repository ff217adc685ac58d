// The maps around a hit as files (docs/maps.md section 6): names and paths, what `relief
// bake --maps ao,...` writes (channels, metadata, ranges), that the normal map does not
// change when they are requested, determinism, ids colours and their nearest padding, the
// bent normal's direction beside a wall, and the options' errors.
#include "bake/bake_maps.h"
#include "bake/bake_memory.h"
#include "bake/id_colors.h"
#include "bake/normal_encoding.h"
#include "bake/padding.h"
#include "bake/ray_bake.h"
#include "core/error.h"
#include "core/image_io.h"
#include "jobs/bake_ids.h"
#include "jobs/bake_job.h"
#include "mesh/assets.h"
#include "mesh/load.h"
#include "mesh/merge.h"
#include "tests/support/fork_relief.h"
#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <regex>
#include <set>
#include <string>

using namespace relief;
namespace fs = std::filesystem;

namespace {

using Dir = tests::TempDir;

std::pair<int, std::string> bake(const std::string& args) {
    return tests::run_relief("bake " + args, tests::Capture::Both);
}

// A torus low poly (its UVs in three quarters of the square) over a finer torus, written once.
const Dir& torus_files() {
    static const Dir d("maps");
    static bool written = false;
    if (!written) {
        // UVs in [0, 0.75]^2: the rest of the map is padding.
        Mesh low = make_torus(32, 16, 1.0, 0.35);
        for (Vec2& uv : low.uvs) uv *= 0.75f;
        write_obj(d / "low.obj", low);
        write_ply(d / "high.ply", make_torus(128, 32, 1.0, 0.35));
        written = true;
    }
    return d;
}

}  // namespace

TEST(BakeMapsAround, NamesAndPaths) {
    const auto maps = parse_bake_map_list("ao,bent-normal,thickness,curvature,position,world-position,world-normal,ids");
    ASSERT_EQ(maps.size(), 8u);
    EXPECT_EQ(maps[0], BakeMap::Ao);
    EXPECT_EQ(maps[7], BakeMap::Ids);
    EXPECT_EQ(bake_map_path("out/n.png", BakeMap::Ao), (fs::path("out") / "n_ao.png").string());
    EXPECT_EQ(bake_map_path("out/n.png", BakeMap::WorldPosition), (fs::path("out") / "n_world-position.exr").string());
    EXPECT_EQ(bake_map_path("n.tif", BakeMap::BentNormal), "n_bent-normal.tif");
    EXPECT_THROW(parse_bake_map_list("ao,bent"), Error);
}

TEST(BakeMapsAround, EveryMapIsWrittenAndTheNormalMapDoesNotChange) {
    const Dir& in = torus_files();
    const Dir out("maps");
    const std::string base = in / "low.obj" + " --high " + in / "high.ply" + " --size 64 ";
    const auto [rc, text] = bake(base + "-o " + out / "n.png" +
                                 " --maps normal,ao,bent-normal,thickness,curvature,position,world-position,"
                                 "world-normal,ids,mask --ao-rays 16 --thickness-rays 8 --ids mesh");
    ASSERT_EQ(rc, 0) << text;
    EXPECT_NE(text.find("occlusion"), std::string::npos) << text;
    EXPECT_NE(text.find("thickness"), std::string::npos) << text;
    const auto [rc1, text1] = bake(base + "-o " + out / "alone.png");
    ASSERT_EQ(rc1, 0) << text1;
    const Image n = read_image(out / "n.png"), alone = read_image(out / "alone.png");
    EXPECT_EQ(n.pixels, alone.pixels);  // the same normals, whatever else the bake makes

    struct Expect {
        const char* file;
        int channels;
        const char* kind;
        const char* key;  // a metadata key the map must carry
    };
    for (const Expect& e : {Expect{"n_ao.png", 1, "ao", "relief:ao-distance"},
                            Expect{"n_bent-normal.png", 3, "bent-normal", "relief:frame"},
                            Expect{"n_thickness.png", 1, "thickness", "relief:thickness-distance"},
                            Expect{"n_curvature.png", 1, "curvature", "relief:curvature-scale"},
                            Expect{"n_position.png", 3, "position", "relief:bounds-max"},
                            Expect{"n_world-position.exr", 3, "world-position", "relief:units"},
                            Expect{"n_world-normal.png", 3, "normal", "relief:map"},
                            Expect{"n_ids.png", 3, "ids", "relief:ids"}}) {
        const Image img = read_image(out / e.file);
        EXPECT_EQ(img.width, 64) << e.file;
        EXPECT_EQ(img.channels, e.channels) << e.file;
        EXPECT_EQ(img.attribute("relief:kind"), e.kind) << e.file;
        EXPECT_FALSE(img.attribute(e.key).empty()) << e.file << " " << e.key;
    }
    EXPECT_EQ(read_image(out / "n_world-position.exr").attribute("file:pixel_type"), "float");
    // The torus is convex across its tube and hollow at its hole: AO below 1 somewhere, in
    // [0, 1] everywhere; the world position on the surface (|distance to the core circle| = r).
    const Image ao = read_image(out / "n_ao.png");
    float lo = 1, hi = 0;
    for (float v : ao.pixels) lo = std::min(lo, v), hi = std::max(hi, v);
    EXPECT_LT(lo, 0.9f);
    EXPECT_LE(hi, 1.0f);
    EXPECT_GE(lo, 0.0f);
    const Image wp = read_image(out / "n_world-position.exr"), mask = read_image(out / "n_mask.png");
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            if (mask.at(x, y) < 0.99f) continue;
            const DVec3 p(wp.at(x, y, 0), wp.at(x, y, 1), wp.at(x, y, 2));
            ASSERT_NEAR(std::hypot(std::hypot(p.x, p.y) - 1.0, p.z), 0.35, 2e-3) << x << "," << y;
        }
    // Padding fills the holes of every map (an unfilled hole reads 0; the torus sees sky
    // everywhere, and no hit lies on the tube's core circle).
    int holes = 0;
    const Image thick = read_image(out / "n_thickness.png"), pos = read_image(out / "n_position.png");
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            if (mask.at(x, y) > 0.01f) continue;
            ++holes;
            EXPECT_GT(ao.at(x, y), 0.0f) << x << "," << y;
            EXPECT_GT(thick.at(x, y), 0.0f) << x << "," << y;
            EXPECT_GT(pos.at(x, y, 0) + pos.at(x, y, 1) + pos.at(x, y, 2), 0.0f) << x << "," << y;
        }
    EXPECT_GT(holes, 1500);  // 1 - 0.75^2 of 4096 texels = 1792
    // One mesh file: one colour, the one its name gets.
    const Image ids = read_image(out / "n_ids.png");
    const auto c = id_color("high");
    for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(ids.at(10, 10, k), c[k]);
    EXPECT_EQ(ids.attribute("relief:ids"), std::string("high=") + id_color_hex("high").data());
}

TEST(BakeMapsAround, DeterministicForAnyThreadCount) {
    const Mesh low = make_torus(32, 16, 1.0, 0.35), high = make_torus(128, 32, 1.0, 0.35);
    BakeSettings s;
    s.width = s.height = 64;
    s.samples = 2;
    s.want_ao = s.want_bent = s.want_thickness = s.want_curvature = s.want_position = s.want_ids = true;
    s.ao.rays = 8;
    s.thickness.rays = 4;
    s.nthreads = 1;
    const BakeResult a = bake_from_high(low, nullptr, high, s);
    // 2 threads, and 5 (oneTBB caps a request at the cores it has: on a 2-core machine, 2 again).
    for (const int threads : {2, 5}) {
        s.nthreads = threads;
        const BakeResult b = bake_from_high(low, nullptr, high, s);
        for (auto field : {&BakeResult::ao, &BakeResult::bent, &BakeResult::thickness, &BakeResult::curvature,
                           &BakeResult::position, &BakeResult::ids}) {
            ASSERT_FALSE((a.*field).pixels.empty());
            EXPECT_EQ((a.*field).pixels, (b.*field).pixels) << threads << " threads";
        }
        EXPECT_EQ(a.stats.ao_rays, b.stats.ao_rays);
    }
    EXPECT_EQ(a.stats.ao_rays, 8 * a.stats.samples);
    EXPECT_EQ(a.stats.thickness_rays, 4 * a.stats.samples);
}

TEST(BakeMapsAround, IdColoursAreStableAndIdsAreNeverBlended) {
    // FNV-1a 64 test vectors (Fowler, Noll, Vo: the reference implementation's).
    EXPECT_EQ(stable_name_hash(""), 0xcbf29ce484222325ull);
    EXPECT_EQ(stable_name_hash("a"), 0xaf63dc4c8601ec8cull);
    EXPECT_EQ(stable_name_hash("foobar"), 0x85944171f73967e8ull);
    std::set<std::string> hex;
    for (const char* name : {"body", "eyes", "teeth", "belt", "buckle", "hair", "boots", "sword"}) {
        const auto c = id_color(name);
        EXPECT_EQ(c, id_color(std::string(name)));  // a function of the name alone
        float mx = 0;
        for (float v : c) {
            EXPECT_FLOAT_EQ(v * 255.0f, std::round(v * 255.0f)) << name;  // 8-bit steps
            mx = std::max(mx, v);
        }
        EXPECT_GE(mx, 0.6f) << name;  // never dark
        hex.insert(id_color_hex(name).data());
    }
    EXPECT_EQ(hex.size(), 8u);
    // Nearest padding: two islands of IDs 1 and 3 meet with no 2 between them.
    Image ids(32, 4, 1, 0.0f);
    std::vector<uint8_t> known(32 * 4, 0);
    for (int y = 0; y < 4; ++y) {
        for (int x = 2; x < 6; ++x) ids.at(x, y) = 1.0f, known[y * 32 + x] = 1;
        for (int x = 26; x < 30; ++x) ids.at(x, y) = 3.0f, known[y * 32 + x] = 1;
    }
    for (PaddingMethod m : all_padding_methods()) {
        Image img = ids;
        PaddingOptions o;
        o.method = m;
        o.radius_px = kInfinitePadding;
        pad_images({PadTarget{&img, 0, true}}, known, o);
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 32; ++x) {
                const float v = img.at(x, y);
                EXPECT_TRUE(v == 1.0f || v == 3.0f) << x << " " << v;
                EXPECT_EQ(v, x < 16 ? 1.0f : 3.0f) << x;  // the nearest island's
            }
    }
}

TEST(BakeMapsAround, BentNormalsLeanAwayFromAWall) {
    // A floor (z = 0, x in [0.05, 1]) beside a wall standing at x = 0: the open directions
    // lean to +x, which the floor's MikkTSpace frame calls +u.
    Mesh low, high;
    low.name = "floor";
    low.positions = {{0.05f, -0.25f, 0}, {1, -0.25f, 0}, {1, 0.25f, 0}, {0.05f, 0.25f, 0}};
    low.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    low.normals = {{0, 0, 1}};
    low.triangles = {{0, 1, 2}, {0, 2, 3}};
    low.uv_tris = low.triangles;
    low.normal_tris = {{0, 0, 0}, {0, 0, 0}};
    high.name = "wall";
    high.positions = {{0, -3, 0}, {3, -3, 0}, {3, 3, 0}, {0, 3, 0}, {0, -3, 3}, {0, 3, 3}};
    high.normals = {{0, 0, 1}, {1, 0, 0}};
    high.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 5}, {0, 5, 4}};
    high.normal_tris = {{0, 0, 0}, {0, 0, 0}, {1, 1, 1}, {1, 1, 1}};
    BakeSettings s;
    s.width = 32;
    s.height = 8;
    s.want_bent = s.want_ao = true;
    s.ao.rays = 256;
    s.ao.distance = 1.0;
    s.front_world = s.back_world = 0.01;
    const BakeResult r = bake_from_high(low, nullptr, high, s);
    int n = 0;
    for (std::size_t i = 0; i < r.texel_state.size(); ++i) {
        if (r.texel_state[i] != TexelState::Baked) continue;
        const float* b = &r.bent.pixels[3 * i];
        // Towards +u, away from the wall, where the wall occludes more than the noise (the
        // far texels, 0.95 from it, see it in 0.1 % of their rays).
        if (r.ao.pixels[i] < 0.98f) {
            EXPECT_GT(b[0], 0.0f) << i;
        }
        EXPECT_NEAR(b[1], 0.0f, 0.05f) << i;     // not along the wall
        EXPECT_NEAR(b[0] * b[0] + b[1] * b[1] + b[2] * b[2], 1.0f, 1e-5f);
        ++n;
    }
    EXPECT_EQ(n, 32 * 8);
}

TEST(BakeMapsAround, BadOptionsAndMapsThatNeedAHighPoly) {
    // Through the option table (what the command line, manifests and describe use).
    struct Case {
        const char* option;
        const char* value;
    };
    for (const Case& c : {Case{"ao-rays", "0"}, Case{"ao-rays", "4097"}, Case{"ao-distance", "0"},
                          Case{"ao-distance", "-1"}, Case{"ao-distance", "5%x"}, Case{"ao-distance", "inf"},
                          Case{"ao-ground-plane", "w"}, Case{"thickness-distance", "nan"},
                          Case{"curvature-scale", "0%"}, Case{"curvature-method", "mean"}, Case{"ids", "colour"},
                          Case{"png-compression", "10"}, Case{"png-filter", "fast"}, Case{"maps", "ao,bent"}}) {
        jobs::BakeJob job;
        const auto* o = jobs::find_option(jobs::bake_job_options(), c.option);
        ASSERT_NE(o, nullptr) << c.option;
        try {
            o->set(job, c.value);
            ADD_FAILURE() << c.option << " " << c.value << " accepted";
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::Usage);
            EXPECT_NE(std::string(e.what()).find(std::string("--") + c.option), std::string::npos) << e.what();
        }
    }
    // Percentages of the diagonal read back as written.
    jobs::BakeJob job;
    const auto* ao = jobs::find_option(jobs::bake_job_options(), "ao-distance");
    ao->set(job, "12.5%");
    EXPECT_EQ(ao->get(job), "12.5%");
    ASSERT_TRUE(job.ao_distance);
    EXPECT_DOUBLE_EQ(job.ao_distance->resolve(2.0), 0.25);

    const Dir& in = torus_files();
    const Dir out("maps");
    const std::string base = in / "low.obj" + " --high " + in / "high.ply" + " --size 16 -o " + out / "n.png";
    const auto [rc0, text0] = bake(base + " --maps ao --ao-rays 0");
    EXPECT_EQ(rc0, 2) << text0;
    EXPECT_NE(text0.find("--ao-rays"), std::string::npos) << text0;
    // Distances as percentages of the diagonal, a ground plane and PNG settings work.
    const auto [rc, text] = bake(base + " --maps ao,curvature --ao-distance 10% --curvature-scale 5% --ao-rays 4 "
                                        "--png-compression 6 --png-filter adaptive --ao-ground-plane z");
    EXPECT_EQ(rc, 0) << text;
    EXPECT_NE(text.find("ground plane facing +z"), std::string::npos) << text;
    EXPECT_EQ(read_image(out / "n_ao.png").attribute("file:pixel_type"), "uint16");  // the PNG default
    // --depth and --samples reach every map: 8-bit files, 2x2 samples each casting its rays.
    const auto [rc8, text8] = bake(base + " --maps ao,thickness,curvature,position,bent-normal --ao-rays 4 "
                                          "--thickness-rays 2 --depth 8 --samples 2");
    ASSERT_EQ(rc8, 0) << text8;
    for (const char* f : {"n_ao.png", "n_thickness.png", "n_curvature.png", "n_position.png", "n_bent-normal.png"})
        EXPECT_EQ(read_image(out / f).attribute("file:pixel_type"), "uint8") << f;
    EXPECT_NE(text8.find("2x2 samples"), std::string::npos) << text8;
    // "N rays + M occlusion": each hit sample casts its 4 AO rays.
    std::smatch m;
    ASSERT_TRUE(std::regex_search(text8, m, std::regex("([0-9,]+) rays \\+ ([0-9,]+) occlusion"))) << text8;
    const auto number = [](std::string t) { return std::stoll(std::regex_replace(t, std::regex(","), "")); };
    EXPECT_GT(number(m[1]), 16 * 16);  // more hit samples than texels
    EXPECT_EQ(number(m[2]), 4 * number(m[1]));
    // A height-map conversion has no high poly to look around.
    Image h(16, 16, 1, 0.5f);
    write_image(out / "h.png", h);
    const auto [rc2, text2] = bake("--height " + out / "h.png" + " -o " + out / "hn.png" + " --maps normal,ao");
    EXPECT_EQ(rc2, 2) << text2;
    EXPECT_NE(text2.find("needs a ray bake from a high poly"), std::string::npos) << text2;
    EXPECT_FALSE(fs::exists(out / "hn.png"));
}

// A suite of its own (its own ctest process, small when it forks: a forked child's peak
// counts the parent's pages). The estimate with every hit map bounds the measured peak of
// such a bake, and counts what the maps add.
TEST(HitMapsMemory, TheEstimateBoundsABakeOfEveryMap) {
#if defined(__SANITIZE_ADDRESS__)
    GTEST_SKIP() << "AddressSanitizer's shadow memory and quarantine inflate the peak this test bounds";
#endif
    const Dir d("maps-memory");
    const Mesh low = make_torus(32, 16, 1.0, 0.35), high = make_torus(256, 64, 1.0, 0.35);
    write_obj(d / "low.obj", low);
    write_ply(d / "high.ply", high);
    const int size = 1024;
    const auto r = tests::fork_relief({"bake", d / "low.obj", "--high", d / "high.ply", "--size", std::to_string(size),
                                       "-o", d / "n.png", "--maps",
                                       "normal,ao,bent-normal,thickness,curvature,position,world-position,ids", "--ao-rays",
                                       "1", "--thickness-rays", "1", "-q", "-j", "2"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto r0 = tests::fork_relief({"bake", d / "low.obj", "--high", d / "high.ply", "--size",
                                        std::to_string(size), "-o", d / "n0.png", "-q", "-j", "2"});
    ASSERT_EQ(r0.exit_code, 0) << r0.err;
    BakeMemoryInputs m;
    m.width = m.height = size;
    m.low_vertices = int64_t(low.positions.size());
    m.low_triangles = int64_t(low.triangles.size());
    m.high_vertices = int64_t(high.positions.size());
    m.high_triangles = int64_t(high.triangles.size());
    m.write_threads = 2;
    const double normal_only = double(estimate_bake_memory(m));
    m.maps_written = 8;
    const double without = double(estimate_bake_memory(m));
    m.hit_map_floats = 1 + 3 + 1 + 1 + 3 + 1;
    m.vertex_curvature = true;
    const double estimate = double(estimate_bake_memory(m)), measured = double(r.maxrss_kb) * 1024;
    const double measured0 = double(r0.maxrss_kb) * 1024;
    std::printf("[ measured ] every hit map at %d^2: estimate %.0f MiB (%.0f without the hit maps), peak %.0f MiB; "
                "the normal map alone: estimate %.0f MiB, peak %.0f MiB\n",
                size, estimate / 1048576, without / 1048576, measured / 1048576, normal_only / 1048576,
                measured0 / 1048576);
    EXPECT_GE(estimate - without, 40.0 * size * size);  // ten floats per texel at least
    EXPECT_GE(estimate, measured);
    EXPECT_LE(estimate, 3.0 * measured);
    // What the maps add against what the estimate adds for them (measured 1.05x under load:
    // the terms are the fields the maps really hold, give or take transient buffers).
    EXPECT_LE(measured - measured0, 1.25 * (estimate - normal_only));
    EXPECT_GE(measured - measured0, 0.5 * (estimate - normal_only));
}

TEST(BakeMapsAround, IdsComeFromTheHighPolysNameTables) {
    Mesh high = make_torus(8, 4, 1.0, 0.35);
    high.materials.names = {"body", "eyes"};
    high.materials.of_triangle.assign(high.triangles.size(), 0);
    high.materials.of_triangle[3] = 1;
    high.objects = TriangleNames::single("");  // a file without object names
    const auto by_material = jobs::high_poly_ids(high, "dir/statue.obj", jobs::IdSource::Material);
    EXPECT_EQ(by_material.names, (std::vector<std::string>{"body", "eyes"}));
    EXPECT_EQ(by_material.of_triangle, high.materials.of_triangle);
    EXPECT_TRUE(by_material.warnings.empty());
    const auto by_object = jobs::high_poly_ids(high, "dir/statue.obj", jobs::IdSource::Object);
    EXPECT_EQ(by_object.names, (std::vector<std::string>{"statue"}));  // one colour, named after the file
    ASSERT_EQ(by_object.warnings.size(), 1u);
    EXPECT_NE(by_object.warnings[0].find("no object names"), std::string::npos) << by_object.warnings[0];
    const auto by_mesh = jobs::high_poly_ids(high, "dir/statue.obj", jobs::IdSource::Mesh);
    EXPECT_EQ(by_mesh.names, (std::vector<std::string>{"statue"}));
    EXPECT_TRUE(by_mesh.warnings.empty());
}

// --ids mesh over a high poly given as two files: one colour per file (the file's stem),
// each where that file's surface is, listed in relief:ids; load_meshes labels the triangles.
TEST(BakeMapsAround, IdsByMeshGiveEachHighPolyFileItsColour) {
    const Dir& in = torus_files();
    const Dir out("ids-mesh");
    const Mesh torus = make_torus(128, 32, 1.0, 0.35);
    Mesh left, right;  // the torus cut by the plane x = 0 (triangles by their centroid)
    for (Mesh* m : {&left, &right}) m->positions = torus.positions;
    for (std::size_t t = 0; t < torus.triangles.size(); ++t) {
        const float cx = torus.position(t, 0).x + torus.position(t, 1).x + torus.position(t, 2).x;
        (cx < 0 ? left : right).triangles.push_back(torus.triangles[t]);
    }
    write_ply(out / "left.ply", left);
    write_ply(out / "right.ply", right);

    const Mesh merged = load_meshes({out / "left.ply", out / "right.ply"});
    const auto by_mesh = jobs::high_poly_ids(merged, "left.ply + right.ply", jobs::IdSource::Mesh);
    ASSERT_EQ(by_mesh.names, (std::vector<std::string>{"left", "right"}));
    ASSERT_EQ(by_mesh.of_triangle.size(), left.triangles.size() + right.triangles.size());
    for (std::size_t t = 0; t < by_mesh.of_triangle.size(); ++t)
        ASSERT_EQ(by_mesh.of_triangle[t], t < left.triangles.size() ? 0u : 1u) << t;

    const auto [rc, text] = bake(in / "low.obj" + " --high " + out / "left.ply" + " --high " + out / "right.ply" +
                                 " --size 64 --maps ids,world-position,mask --ids mesh -o " + out / "n.png");
    ASSERT_EQ(rc, 0) << text;
    const Image ids = read_image(out / "n_ids.png"), wp = read_image(out / "n_world-position.exr"),
                mask = read_image(out / "n_mask.png");
    const auto cl = id_color("left"), cr = id_color("right");
    int seen_left = 0, seen_right = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            if (mask.at(x, y) < 0.99f || std::abs(wp.at(x, y, 0)) < 0.05f) continue;  // away from the cut
            const auto& c = wp.at(x, y, 0) < 0 ? cl : cr;
            for (int k = 0; k < 3; ++k) ASSERT_NEAR(ids.at(x, y, k), c[k], 1e-4) << x << "," << y;
            ++(wp.at(x, y, 0) < 0 ? seen_left : seen_right);
        }
    EXPECT_GT(seen_left, 500);
    EXPECT_GT(seen_right, 500);
    const std::string listing = ids.attribute("relief:ids");
    EXPECT_NE(listing.find(std::string("left=") + id_color_hex("left").data()), std::string::npos) << listing;
    EXPECT_NE(listing.find(std::string("right=") + id_color_hex("right").data()), std::string::npos) << listing;
}
