// The command line by value: what `info` prints about a mesh whose every figure is derived here
// from its construction, the --json documents of info, compare and mesh subdivide parsed and
// checked against the schema docs/json.md states (fields, types, presence), compare's figures
// from their definitions, --version, every exit code, -q, byte-identical files for -j 1 and
// -j 2, and `relief demo` (suite Demo, ~8 s).
#include "bake/map_metadata.h"
#include "bake/normal_encoding.h"
#include "core/image_io.h"
#include "mesh/assets.h"
#include "mesh/load.h"
#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

using namespace relief;
using nlohmann::json;
using relief::tests::CommandResult;
using relief::tests::run_relief_streams;
using relief::tests::TempDir;
namespace fs = std::filesystem;

namespace {

std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

// An EXR file's bytes with the value of its capDate header attribute (the time OpenEXR wrote
// it, "YYYY:MM:DD HH:MM:SS") blanked: the one part of a file that differs between two runs.
std::string without_capture_date(std::string bytes) {
    const std::string key("capDate\0string\0", 15);
    const std::size_t at = bytes.find(key);
    if (at != std::string::npos && at + key.size() + 4 + 19 <= bytes.size())
        std::fill_n(bytes.begin() + static_cast<std::ptrdiff_t>(at + key.size() + 4), 19, '#');
    return bytes;
}

// ---- the schema of docs/json.md --------------------------------------------------------------

struct Field {
    std::string name, type, present;
};

// The table under the heading that starts with `heading`.
std::vector<Field> schema(const std::string& heading) {
    std::istringstream doc(slurp(std::string(RELIEF_SOURCE_DIR) + "/docs/json.md"));
    std::vector<Field> fields;
    std::string line;
    bool in = false;
    const std::regex row(R"(^\| `([a-z_.]+)` \| ([^|]+?(?:\\\|[^|]+?)?) \| ([a-z_]+) \|.*)");
    while (std::getline(doc, line)) {
        if (line.rfind("## ", 0) == 0) {
            if (in) break;
            in = line.find(heading) != std::string::npos;
            continue;
        }
        std::smatch m;
        if (in && std::regex_match(line, m, row)) {
            std::string type = m[2];
            type = std::regex_replace(type, std::regex(R"(\\\|)"), "|");
            fields.push_back({m[1], type, m[3]});
        }
    }
    return fields;
}

bool has_type(const json& v, const std::string& type) {
    auto numbers = [&](std::size_t n) {
        if (!v.is_array() || v.size() != n) return false;
        for (const json& e : v)
            if (!e.is_number()) return false;
        return true;
    };
    if (type == "string") return v.is_string();
    if (type == "integer") return v.is_number_integer();
    if (type == "number") return v.is_number();
    if (type == "boolean") return v.is_boolean();
    if (type == "object") return v.is_object();
    if (type == "object[]") {
        if (!v.is_array()) return false;
        for (const json& e : v)
            if (!e.is_object()) return false;
        return true;
    }
    if (type == "number[3]") return numbers(3);
    if (type == "integer[2]") return numbers(2) && v[0].is_number_integer() && v[1].is_number_integer();
    if (type == "string[]") {
        if (!v.is_array()) return false;
        for (const json& e : v)
            if (!e.is_string()) return false;
        return true;
    }
    if (type == "number|\"inf\"") return v.is_number() || (v.is_string() && v == "inf");
    ADD_FAILURE() << "docs/json.md uses an unknown type '" << type << "'";
    return false;
}

// Checks `doc` against the schema: fields present exactly when `conditions` holds their
// "present" word ("always" always does), with the documented types, and nothing else.
void check_schema(const json& doc, const std::vector<Field>& fields, const std::vector<std::string>& conditions,
                  const std::string& what) {
    ASSERT_TRUE(doc.is_object()) << what;
    ASSERT_FALSE(fields.empty()) << what << ": no schema found in docs/json.md";
    std::map<std::string, bool> documented;
    for (const Field& f : fields) {
        const bool expected = f.present == "always" ||
                              std::find(conditions.begin(), conditions.end(), f.present) != conditions.end();
        const std::size_t dot = f.name.find('.');
        const json* parent = &doc;
        std::string key = f.name;
        if (dot != std::string::npos) {
            if (!doc.contains(f.name.substr(0, dot))) continue;  // the parent's absence is reported itself
            parent = &doc.at(f.name.substr(0, dot));
            key = f.name.substr(dot + 1);
        } else {
            documented[key] = true;
        }
        EXPECT_EQ(parent->contains(key), expected) << what << ": field " << f.name << " (present: " << f.present << ")";
        if (parent->contains(key)) {
            EXPECT_TRUE(has_type(parent->at(key), f.type))
                << what << ": " << f.name << " is " << parent->at(key).dump() << ", documented " << f.type;
        }
    }
    for (const auto& [key, value] : doc.items())
        EXPECT_TRUE(documented.count(key)) << what << ": undocumented field '" << key << "' (docs/json.md)";
}

// ---- a mesh whose info is known ----------------------------------------------------------------

// Four quads (z = 0): 1 at x in [0, 1] with UVs [0, 0.25] x [0, 0.5]; 2 at x in [1, 2], sharing
// quad 1's edge x = 1 but with mirrored UVs [0.5 -> 0.25] x [0, 0.5] (a UV seam on that edge);
// 3 at x in [3, 4] with UVs [0.6, 1] x [0.5, 1]; 4 at x in [5, 6] with UVs [0.8, 1] x
// [0.5, 0.75], inside quad 3's. No normals in the file.
const char* kInfoMesh = R"(v 0 0 0
v 1 0 0
v 2 0 0
v 0 1 0
v 1 1 0
v 2 1 0
v 3 0 0
v 4 0 0
v 4 1 0
v 3 1 0
v 5 0 0
v 6 0 0
v 6 1 0
v 5 1 0
vt 0 0
vt 0.25 0
vt 0 0.5
vt 0.25 0.5
vt 0.5 0
vt 0.25 0
vt 0.25 0.5
vt 0.5 0.5
vt 0.6 0.5
vt 1 0.5
vt 1 1
vt 0.6 1
vt 0.8 0.5
vt 1 0.5
vt 1 0.75
vt 0.8 0.75
f 1/1 2/2 5/4 4/3
f 2/5 3/6 6/7 5/8
f 7/9 8/10 9/11 10/12
f 11/13 12/14 13/15 14/16
)";

// Texel centres (i + 0.5) / 512 of the default 512^2 grid inside [a, b): none lies on a UV edge
// here (every edge is at a multiple of 1/512 away from the centres by at least 0.1 texel).
int centres(double a, double b) {
    int n = 0;
    for (int i = 0; i < 512; ++i) n += (i + 0.5) / 512 > a && (i + 0.5) / 512 < b;
    return n;
}

}  // namespace

TEST(CliInfo, TextAndJsonValuesOfAKnownMesh) {
    const TempDir dir("cli-info");
    std::ofstream(dir / "m.obj") << kInfoMesh;
    // Coverage: quads 1 and 2 side by side, 3 with 4 inside it; overlap: quad 4's texels.
    const int q1 = centres(0, 0.25) * centres(0, 0.5), q2 = centres(0.25, 0.5) * centres(0, 0.5);
    const int q3 = centres(0.6, 1) * centres(0.5, 1), q4 = centres(0.8, 1) * centres(0.5, 0.75);
    const double coverage = double(q1 + q2 + q3) / (512 * 512), overlap = double(q4) / (q1 + q2 + q3);
    const CommandResult j = run_relief_streams("info --json " + dir.quoted("m.obj"));
    ASSERT_EQ(j.status, 0) << j.err;
    const json doc = json::parse(j.out);
    ASSERT_TRUE(doc.is_array());
    ASSERT_EQ(doc.size(), 1u);
    const json& m = doc[0];
    check_schema(m, schema("`relief info"), {"has_uvs"}, "info");
    EXPECT_EQ(m["file"], dir / "m.obj");
    EXPECT_EQ(m["format"], "obj");
    EXPECT_EQ(m["vertices"], 14);
    EXPECT_EQ(m["triangles"], 8);            // 4 quads
    EXPECT_EQ(m["faces_in_file"], 4);
    EXPECT_EQ(m["polygons_triangulated"], 4);
    EXPECT_EQ(m["degenerate_dropped"], 0);
    EXPECT_EQ(m["normals_computed"], true);  // none in the file
    EXPECT_EQ(m["bounds"]["min"], json::array({0.0, 0.0, 0.0}));
    EXPECT_EQ(m["bounds"]["max"], json::array({6.0, 1.0, 0.0}));
    EXPECT_EQ(m["has_uvs"], true);
    EXPECT_NEAR(m["uv_coverage"].get<double>(), coverage, 1e-12);
    EXPECT_NEAR(m["uv_overlap"].get<double>(), overlap, 1e-12);
    EXPECT_EQ(m["uv_mirrored_triangles"], 2);  // quad 2's two, against six
    EXPECT_EQ(m["uv_seam_edges"], 1);          // the shared edge of quads 1 and 2
    EXPECT_EQ(m["boundary_edges"], 6 + 4 + 4); // the 2 x 1 strip's outline, quads 3 and 4
    EXPECT_EQ(m["nonmanifold_edges"], 0);
    EXPECT_EQ(m["warnings"], json::array());
    ASSERT_FALSE(m["problems"].empty());
    EXPECT_NE(m["problems"].dump().find(fmt::format("{:.2f}%", 100 * overlap)), std::string::npos) << m["problems"];

    // The text report holds the same figures.
    const CommandResult t = run_relief_streams("info " + dir.quoted("m.obj"));
    ASSERT_EQ(t.status, 0) << t.err;
    EXPECT_EQ(t.err, "");
    for (const std::string& line :
         {std::string("  format       obj (4 faces in file, 4 polygons triangulated)"), std::string("  vertices     14"),
          std::string("  triangles    8"), std::string("  normals      ") /* count: computed per position */,
          std::string("  bounds       (0, 0, 0) .. (6, 1, 0)"),
          std::string("  uvs          16 (1 seam edges, 2 mirrored triangles)"),
          fmt::format("  uv coverage  {:.2f}% of [0,1]^2, overlap {:.2f}% (at 512^2)", 100 * coverage, 100 * overlap),
          std::string("  edges        14 boundary, 0 non-manifold")})
        EXPECT_NE(t.out.find(line + (line.back() == ' ' ? "" : "\n")), std::string::npos) << line << "\n" << t.out;
    EXPECT_NE(t.out.find("(computed: angle-weighted)"), std::string::npos) << t.out;

    // Two meshes, one missing: the other is reported, the exit code is 3, the error names it.
    const CommandResult two = run_relief_streams("info --json " + dir.quoted("m.obj") + " " + dir.quoted("none.obj"));
    EXPECT_EQ(two.status, 3);
    EXPECT_EQ(json::parse(two.out).size(), 1u);
    EXPECT_NE(two.err.find("none.obj"), std::string::npos) << two.err;
    // A smaller grid: the same coverage figure counted at 64^2 (all edges at multiples of 1/64
    // but 0.6: (i + 0.5) / 64 > 0.6 from i = 38).
    const CommandResult g = run_relief_streams("info --json --uv-resolution 64 " + dir.quoted("m.obj"));
    ASSERT_EQ(g.status, 0) << g.err;
    const double c64 = (16 * 32 + 16 * 32 + (64 - 38) * 32) / 4096.0;
    EXPECT_NEAR(json::parse(g.out)[0]["uv_coverage"].get<double>(), c64, 1e-12);
}

TEST(CliJson, CompareFiguresFromTheirDefinitions) {
    const TempDir dir("cli-compare");
    // A = 0.5 everywhere; B = 0.25 except channel 1 of pixel (5, 2), which is 0. Over the
    // 8 x 4 x 3 = 96 values: d = 0.25 (95 times) and 0.5 (once).
    Image a(8, 4, 3, 0.5f), b(8, 4, 3, 0.25f);
    b.at(5, 2, 1) = 0.0f;
    ImageWriteOptions w;
    w.pixel_type = PixelType::Float;
    write_image(dir / "a.exr", a, w);
    write_image(dir / "b.exr", b, w);
    const double se = 95 * 0.0625 + 0.25, ref = 95 * 0.0625;
    const CommandResult r = run_relief_streams("compare --json " + dir.quoted("a.exr") + " " + dir.quoted("b.exr"));
    EXPECT_EQ(r.status, 2) << r.err;  // NMSE 1.04 > --fail 1e-4
    const json j = json::parse(r.out);
    check_schema(j, schema("`relief compare"), {}, "compare");
    EXPECT_EQ(j["width"], 8);
    EXPECT_EQ(j["height"], 4);
    EXPECT_EQ(j["values"], 96);
    EXPECT_NEAR(j["nmse"].get<double>(), se / ref, 1e-12);
    EXPECT_NEAR(j["mse"].get<double>(), se / 96, 1e-12);
    EXPECT_NEAR(j["psnr_db"].get<double>(), 10 * std::log10(96 / se), 1e-9);
    EXPECT_EQ(j["max_abs"], 0.5);
    EXPECT_EQ(j["max_at"], json::array({5, 2}));
    EXPECT_NEAR(j["mean_abs"].get<double>(), (95 * 0.25 + 0.5) / 96, 1e-12);
    EXPECT_EQ(j["differing"], 96);
    EXPECT_EQ(j["metric"], "nmse");
    EXPECT_EQ(j["value"], j["nmse"]);
    EXPECT_EQ(j["result"], "FAILURE");
    // PSNR is worse when smaller (the other verdicts and codes: ShadeMaps.ShadeAndCompareCommands).
    const CommandResult p = run_relief_streams("compare --json " + dir.quoted("a.exr") + " " + dir.quoted("b.exr") +
                                               " --metric psnr --warn 20 --fail 5");
    EXPECT_EQ(p.status, 1) << p.out;  // 11.9 dB: below the warning, above the failure
    EXPECT_EQ(json::parse(p.out)["result"], "WARNING");
    // Identical images: PSNR "inf", NMSE 0, PASS, no non-finite samples.
    const CommandResult same = run_relief_streams("compare --json " + dir.quoted("a.exr") + " " + dir.quoted("a.exr"));
    EXPECT_EQ(same.status, 0);
    const json s = json::parse(same.out);
    check_schema(s, schema("`relief compare"), {}, "compare identical");
    EXPECT_EQ(s["psnr_db"], "inf");
    EXPECT_EQ(s["nmse"], 0.0);
    EXPECT_EQ(s["differing"], 0);
    // Normal maps: the angle between (0, 0, 1) and a normal tilted 10 degrees, at every texel.
    const double t = 10 * kPi / 180;
    Image na(4, 4, 3), nb(4, 4, 3);
    for (int i = 0; i < 16; ++i) {
        encode_normal(NormalEncoding::Rgb, true, Vec3(0, 0, 1), na.pixels.data() + 3 * i);
        encode_normal(NormalEncoding::Rgb, true, Vec3(float(std::sin(t)), 0, float(std::cos(t))), nb.pixels.data() + 3 * i);
    }
    write_image(dir / "na.exr", na, w);
    write_image(dir / "nb.exr", nb, w);
    const CommandResult n = run_relief_streams("compare --json --normals --metric angle-max --warn 5 --fail 20 " +
                                               dir.quoted("na.exr") + " " + dir.quoted("nb.exr"));
    EXPECT_EQ(n.status, 1) << n.err;
    const json nj = json::parse(n.out);
    check_schema(nj, schema("`relief compare"), {"normals"}, "compare --normals");
    EXPECT_NEAR(nj["mean_angle_deg"].get<double>(), 10.0, 1e-4);
    EXPECT_NEAR(nj["max_angle_deg"].get<double>(), 10.0, 1e-4);
    EXPECT_EQ(nj["value"], nj["max_angle_deg"]);
    // Size mismatch (3) and a missing file (4) print no JSON.
    write_image(dir / "small.exr", Image(4, 4, 3, 0.5f), w);
    const CommandResult mism = run_relief_streams("compare --json " + dir.quoted("a.exr") + " " + dir.quoted("small.exr"));
    EXPECT_EQ(mism.status, 3);
    EXPECT_EQ(mism.out, "");
    EXPECT_NE(mism.err.find("8x4"), std::string::npos) << mism.err;
    const CommandResult miss = run_relief_streams("compare --json " + dir.quoted("a.exr") + " " + dir.quoted("no.exr"));
    EXPECT_EQ(miss.status, 4);
    EXPECT_EQ(miss.out, "");
    EXPECT_NE(miss.err.find("no.exr"), std::string::npos) << miss.err;
}

TEST(CliJson, MeshSubdivideReportsWhatItWrote) {
    const TempDir dir("cli-subdivide");
    write_obj(dir / "sphere.obj", make_uv_sphere(8, 4));
    const CommandResult r = run_relief_streams("mesh subdivide --json " + dir.quoted("sphere.obj") + " " +
                                               dir.quoted("fine.obj") + " --tolerance 4");
    ASSERT_EQ(r.status, 0) << r.err;
    const json j = json::parse(r.out);
    check_schema(j, schema("`relief mesh subdivide"), {"adaptive"}, "subdivide");
    const Mesh in = load_mesh(dir / "sphere.obj"), out = load_mesh(dir / "fine.obj");
    EXPECT_EQ(j["triangles_in"], in.triangle_count());
    EXPECT_EQ(j["triangles_out"], out.triangle_count());
    EXPECT_EQ(j["vertices_out"], out.vertex_count());
    EXPECT_EQ(j["input"], dir / "sphere.obj");
    EXPECT_EQ(j["output"], dir / "fine.obj");
    EXPECT_EQ(j["tolerance_deg"], 4.0);
    EXPECT_EQ(j["tolerance_met"], j["max_deviation_deg"].get<double>() <= 4.0);
    EXPECT_GT(j["max_deviation_in_deg"].get<double>(), 4.0);
    EXPECT_GT(j["iterations"].get<int>(), 0);
    // The UV sphere's seam: the rings - 2 edges along phi = 0 between ring vertices, and every
    // pole edge (each pole corner has the UV of its own segment's middle): 2 x 8 + 2.
    EXPECT_EQ(j["uv_seam_edges_in"], 2 * 8 + (4 - 2));
    // Uniform Loop subdivision, one level, of quad_seam.obj (4 triangles, 6 vertices, 9 edges):
    // 4 x 4 triangles and 6 + 9 vertices.
    const std::string qs = std::string(RELIEF_TEST_DATA) + "/quad_seam.obj";
    const CommandResult u =
        run_relief_streams("mesh subdivide --json '" + qs + "' " + dir.quoted("loop.obj") + " --uniform loop --levels 1");
    ASSERT_EQ(u.status, 0) << u.err;
    const json uj = json::parse(u.out);
    check_schema(uj, schema("`relief mesh subdivide"), {"uniform"}, "subdivide --uniform");
    EXPECT_EQ(uj["triangles_out"], 16);
    EXPECT_EQ(uj["vertices_out"], 15);
    EXPECT_EQ(uj["scheme"], "loop");
    EXPECT_EQ(uj["levels"], 1);
    EXPECT_EQ(load_mesh(dir / "loop.obj").triangle_count(), 16u);
}

TEST(CliExit, VersionAndEveryExitCode) {
    const CommandResult v = run_relief_streams("--version");
    EXPECT_EQ(v.status, 0);
    EXPECT_EQ(v.out, std::string("relief ") + RELIEF_PROJECT_VERSION + "\n");  // CMake's project version
    const TempDir dir("cli-exit");
    write_obj(dir / "low.obj", make_uv_sphere(12, 6));
    write_ply(dir / "high.ply", make_cube_sphere(8));
    std::ofstream(dir / "broken.obj") << "v 0 0 0\nv 1 0 0\nf 1 2 7\n";
    const std::string low = dir.quoted("low.obj"), high = dir.quoted("high.ply");
    // (Bake's and shade's bad option values, missing maps and directories: BakeCommand,
    // ShadeMaps; compare's own codes: CliJson; a missing mesh for info: CliInfo.)
    struct Case {
        std::string args;
        int status;
        std::string message;  // in stderr
    };
    const std::string missing_dir = dir.quoted("no/such/dir/out.png");
    const Case cases[] = {
        // 2: usage
        {"frobnicate", 2, "unknown command 'frobnicate'"},
        {"mesh subdivide " + low + " " + dir.quoted("o.obj"), 2, "--tolerance"},
        // 3: unreadable or malformed input, named
        {"info " + dir.quoted("broken.obj"), 3, "broken.obj"},
        {"bake " + dir.quoted("none.obj") + " --high " + high + " -o " + dir.quoted("a.png"), 3, "none.obj"},
        {"mesh subdivide " + dir.quoted("broken.obj") + " " + dir.quoted("o.obj") + " --tolerance 4", 3, "broken.obj"},
        // 4: output not writable
        {"shade " + low + " --size 16 -o " + missing_dir, 4, "no/such/dir"},
        {"mesh subdivide " + low + " " + dir.quoted("no/such/dir/o.obj") + " --tolerance 4", 4, "no/such/dir"},
        {"demo -o " + dir.quoted("low.obj"), 4, "low.obj"},  // a file where the directory should go
    };
    for (const Case& c : cases) {
        const CommandResult r = run_relief_streams(c.args);
        EXPECT_EQ(r.status, c.status) << c.args << "\n" << r.err;
        EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
        EXPECT_EQ(r.err.find("unexpected failure"), std::string::npos) << c.args << "\n" << r.err;
    }
    EXPECT_FALSE(fs::exists(dir / "a.png"));
    EXPECT_FALSE(fs::exists(dir / "o.obj"));
}

TEST(CliExit, OutOfMemoryIsExitFive) {
    // 5: internal failure. Provoked honestly: a 16384^2 preview needs 4.3 GB of RGBA floats,
    // and the address space is limited to 1.5 GB (a process start needs ~0.5 GB of it).
#if defined(__SANITIZE_ADDRESS__)
    GTEST_SKIP() << "AddressSanitizer reserves more address space than the limit";
#else
    const TempDir dir("cli-oom");
    write_obj(dir / "plane.obj", make_plane(1));
    const auto [status, err] =
        tests::run_command("ulimit -v 1500000; " + tests::relief_exe() + " shade " + dir.quoted("plane.obj") + " -o " +
                           dir.quoted("big.png") + " --size 16384 --ss 1");
    EXPECT_EQ(status, 5) << err;
    EXPECT_NE(err.find("out of memory"), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(dir / "big.png"));
#endif
}

TEST(CliExit, QuietSilencesMessagesNotResults) {
    const TempDir dir("cli-quiet");
    write_obj(dir / "low.obj", make_uv_sphere(12, 6));
    write_ply(dir / "high.ply", make_cube_sphere(8));
    const std::string low = dir.quoted("low.obj"), high = dir.quoted("high.ply");
    struct Case {
        std::string args;
        const char* message;  // what stderr (or stdout for mesh) shows without -q
    };
    const Case cases[] = {
        {"bake " + low + " --high " + high + " --size 32 -o " + dir.quoted("n.png"), ""},
        {"shade " + low + " --normal-map " + dir.quoted("n.png") + " --size 24 --ss 1 -o " + dir.quoted("s.png"),
         "relief shade: "},
        {"mesh subdivide " + low + " " + dir.quoted("fine.obj") + " --tolerance 8", "triangles 120 -> "},
        {"compare " + dir.quoted("s.png") + " " + dir.quoted("s.png"), "PASS"},
    };
    for (const Case& c : cases) {
        // Without -q (bake's summary: BakeCommand):
        if (*c.message) {
            const CommandResult loud = run_relief_streams(c.args);
            ASSERT_EQ(loud.status, 0) << c.args << "\n" << loud.err;
            EXPECT_NE((loud.err + loud.out).find(c.message), std::string::npos) << c.args << "\n" << loud.err << loud.out;
        }
        const CommandResult quiet = run_relief_streams("-q " + c.args);
        EXPECT_EQ(quiet.status, 0) << c.args;
        EXPECT_EQ(quiet.out, "") << "-q " << c.args;
        EXPECT_EQ(quiet.err, "") << "-q " << c.args;
    }
    // Warnings still print under -q (a reach too short for the high poly's far side), and so
    // do requested results.
    const CommandResult warn =
        run_relief_streams("-q bake " + low + " --high " + high + " --size 32 --max-distance 0.001 -o " + dir.quoted("w.png"));
    EXPECT_EQ(warn.status, 0) << warn.err;
    EXPECT_NE(warn.err.find("relief: warning:"), std::string::npos) << warn.err;
    EXPECT_EQ(warn.err.find("relief bake: "), std::string::npos) << warn.err;
    const CommandResult info = run_relief_streams("-q info --json " + low);
    EXPECT_EQ(info.status, 0);
    EXPECT_EQ(json::parse(info.out)[0]["triangles"], 2 * 12 * (6 - 1));  // 12 x 6 UV sphere
}

TEST(CliExit, ThreadCountGivesByteIdenticalFiles) {
    const TempDir dir("cli-threads");
    write_obj(dir / "low.obj", make_uv_sphere(16, 8));
    write_ply(dir / "high.ply", make_cube_sphere(12));
    const std::string low = dir.quoted("low.obj"), high = dir.quoted("high.ply");
    for (int j : {1, 2}) {
        const std::string s = std::to_string(j);
        const CommandResult b = run_relief_streams("-j " + s + " bake " + low + " --high " + high +
                                                   " --size 64 --samples 2 --depth 8 --dither --maps normal,object,polar,cosine,height,mask"
                                                   " -o " + dir.quoted("n" + s + ".png"));
        ASSERT_EQ(b.status, 0) << b.err;
        // (One map for both: outputs carry a key of their inputs, relief:job-key.)
        const CommandResult r = run_relief_streams("-j " + s + " shade " + low + " --normal-map " +
                                                   dir.quoted("n1.png") + " --size 48 --ss 2 -o " +
                                                   dir.quoted("s" + s + ".png") + " --exr " + dir.quoted("s" + s + ".exr"));
        ASSERT_EQ(r.status, 0) << r.err;
    }
    for (const char* f : {"n{}.png", "n{}_object.png", "n{}_polar.png", "n{}_cosine.png", "n{}_height.exr",
                          "n{}_mask.png", "s{}.png", "s{}.exr"}) {
        const std::string one = fmt::format(fmt::runtime(f), 1), two = fmt::format(fmt::runtime(f), 2);
        // EXR headers carry the time of writing (capDate); everything else must match.
        const bool exr = one.size() > 4 && one.substr(one.size() - 4) == ".exr";
        const std::string a = exr ? without_capture_date(slurp(dir / one)) : slurp(dir / one);
        const std::string b = exr ? without_capture_date(slurp(dir / two)) : slurp(dir / two);
        if (exr) {
            EXPECT_NE(a.find("capDate"), std::string::npos) << one;
        }
        EXPECT_GT(a.size(), 100u) << one;
        EXPECT_TRUE(a == b) << one << " and " << two << " differ";
    }
}

TEST(Demo, WritesBakesAndRendersTheEmbeddedAssets) {
    // The whole `relief demo` (~8 s on 2 cores): every file it documents, the baked maps by value
    // (the sphere's object map against the exact sphere), the previews' figures.
    const TempDir dir("demo");
    const CommandResult r = run_relief_streams("demo -o " + dir.quoted("d"));
    ASSERT_EQ(r.status, 0) << r.err;
    const std::string d = dir / "d";
    for (const std::string& name : demo_asset_names()) {
        for (const char* suffix : {"-low.obj", "-high.ply", "-normal.png", "-normal_object.png", "-normal_polar.png",
                                   "-normal_cosine.png", "-preview.png"})
            EXPECT_TRUE(fs::exists(d + "/" + name + suffix)) << name << suffix;
        const Image n = read_image(d + "/" + name + "-normal.png");
        EXPECT_EQ(n.width, 512);
        EXPECT_EQ(n.height, 512);
        EXPECT_EQ(n.attribute("file:pixel_type"), "uint16");
        const NormalMapInfo info = get_normal_map_info(n, name);
        EXPECT_TRUE(info.from_metadata) << name;
        EXPECT_EQ(info.space, NormalSpace::Tangent);
    }
    EXPECT_TRUE(fs::exists(d + "/plane-height.png"));
    EXPECT_TRUE(fs::exists(d + "/contact-sheet.png"));
    // The embedded meshes written are the embedded meshes.
    const DemoAsset sphere = make_demo_asset("sphere", false);
    EXPECT_EQ(load_mesh(d + "/sphere-low.obj").triangle_count(), sphere.low.triangle_count());
    // The sphere's object-space map: at each texel, the exact sphere normal where the UV
    // sphere's parametrization puts the texel (u = phi / 2 pi, v = 1 - theta / pi), within the
    // low poly's facet error (the bake's own error is 0.0006 deg): measured max 0.37 deg away
    // from the poles' fans; bound 1 deg. A flipped v would err up to 180 deg.
    const Image obj = read_image(d + "/sphere-normal_object.png");
    double worst = 0;
    for (int y = 48; y < 464; y += 7)
        for (int x = 0; x < 512; x += 7) {
            const double phi = 2 * kPi * (x + 0.5) / 512, theta = kPi * (y + 0.5) / 512;
            const DVec3 want(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
            worst = std::max(worst, angle_deg(DVec3(decode_normal(NormalEncoding::Rgb, false, obj.texel(x, y))), want));
        }
    std::printf("demo sphere object map vs the sphere: max %.3f deg\n", worst);
    EXPECT_LT(worst, 1.0);
    // The previews: the default methods against the references, NMSE printed per scene and
    // below the seed's 1e-4 (docs/shade.md).
    const std::regex nmse(R"(NMSE ([0-9.e+-]+))");
    int scenes = 0;
    for (std::sregex_iterator it(r.err.begin(), r.err.end(), nmse), end; it != end; ++it, ++scenes)
        EXPECT_LT(std::stod((*it)[1]), 1e-4) << (*it)[0];
    EXPECT_GE(scenes, 4) << r.err;
    // info of every mesh written, on stdout.
    EXPECT_NE(r.out.find("sphere-low.obj"), std::string::npos);
    EXPECT_NE(r.out.find("torus-high.ply"), std::string::npos);
}
