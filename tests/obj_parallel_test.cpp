// The chunked OBJ parser gives exactly the serial parse: the same arrays bit for bit, the
// same object / group / material tables, the same warnings, and the same error messages
// with the same line numbers, however the text is cut.
#include "core/error.h"
#include "mesh/load.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

using namespace relief;

namespace {

std::string data(const std::string& name) { return std::string(RELIEF_TEST_DATA) + "/" + name; }

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// What a parse gives: the mesh and report, or the error message.
struct Outcome {
    bool ok = false;
    std::string error;
    Mesh mesh;
    MeshLoadReport report;
};

Outcome parse(const std::string& text, int threads, std::size_t chunk_bytes, bool require_uvs = false) {
    Outcome o;
    MeshLoadOptions opt;
    opt.nthreads = threads;
    opt.obj_chunk_bytes = chunk_bytes;
    opt.require_uvs = require_uvs;
    try {
        o.mesh = parse_obj(text, "dir/test_file.obj", opt, &o.report);
        o.ok = true;
    } catch (const Error& e) {
        o.error = e.what();
    }
    return o;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void expect_same_names(const TriangleNames& a, const TriangleNames& b, const char* what, const std::string& ctx) {
    EXPECT_EQ(a.names, b.names) << what << " " << ctx;
    EXPECT_EQ(a.of_triangle, b.of_triangle) << what << " " << ctx;
}

void expect_same(const Outcome& a, const Outcome& b, const std::string& ctx) {
    ASSERT_EQ(a.ok, b.ok) << ctx << ": " << a.error << " | " << b.error;
    if (!a.ok) {
        EXPECT_EQ(a.error, b.error) << ctx;
        return;
    }
    EXPECT_TRUE(same_bits(a.mesh.positions, b.mesh.positions)) << ctx;
    EXPECT_TRUE(same_bits(a.mesh.triangles, b.mesh.triangles)) << ctx;
    EXPECT_TRUE(same_bits(a.mesh.uvs, b.mesh.uvs)) << ctx;
    EXPECT_TRUE(same_bits(a.mesh.uv_tris, b.mesh.uv_tris)) << ctx;
    EXPECT_TRUE(same_bits(a.mesh.normals, b.mesh.normals)) << ctx;
    EXPECT_TRUE(same_bits(a.mesh.normal_tris, b.mesh.normal_tris)) << ctx;
    expect_same_names(a.mesh.objects, b.mesh.objects, "objects", ctx);
    expect_same_names(a.mesh.groups, b.mesh.groups, "groups", ctx);
    expect_same_names(a.mesh.materials, b.mesh.materials, "materials", ctx);
    EXPECT_EQ(a.report.faces_in_file, b.report.faces_in_file) << ctx;
    EXPECT_EQ(a.report.polygons_triangulated, b.report.polygons_triangulated) << ctx;
    EXPECT_EQ(a.report.degenerate_dropped, b.report.degenerate_dropped) << ctx;
    EXPECT_EQ(a.report.faces_without_uvs, b.report.faces_without_uvs) << ctx;
    EXPECT_EQ(a.report.normals_computed, b.report.normals_computed) << ctx;
    EXPECT_EQ(a.report.warnings, b.report.warnings) << ctx;
}

// Serial (one thread, one chunk) against several cuts, down to one line per chunk.
void expect_chunking_invariant(const std::string& text, const std::string& ctx, bool require_uvs = false) {
    const Outcome serial = parse(text, 1, 0, require_uvs);
    for (std::size_t chunk : {std::size_t(1), std::size_t(7), std::size_t(64), std::size_t(1000)})
        expect_same(serial, parse(text, 2, chunk, require_uvs), ctx + " chunk " + std::to_string(chunk));
}

// A random OBJ: vertices, UVs, normals, faces with absolute and relative indices, names,
// comments, blank lines, CRLF; optionally one defect somewhere.
std::string random_obj(std::mt19937& rng, bool with_defect) {
    std::uniform_real_distribution<float> coord(-2.0f, 2.0f);
    std::uniform_int_distribution<int> pick(0, 99);
    std::string s;
    int nv = 0, nvt = 0, nvn = 0;
    const int lines = 20 + pick(rng) * 3;
    const int defect_line = with_defect ? pick(rng) % lines : -1;
    const char* names[] = {"body_low", "wheel", "default", "", "  spaced name  ", "wheel"};
    for (int l = 0; l < lines; ++l) {
        if (l == defect_line) {
            const char* defects[] = {"f 1 2\n", "f 0 1 2\n", "v 1 2 x\n", "vt 1e99 0\n", "f -100000 1 2\n",
                                     "f 1/1 2 3\n", "bogus 1 2\n", "f 99999999999 1 2\n", "f 1/-99999 2/1 3/1\n",
                                     "f 1//-99999 2//1 3//1\n", "vn 0 0 0\n", "f 1 2 3/\n", "\x01\x02\n"};
            s += defects[pick(rng) % std::size(defects)];
            continue;
        }
        const int r = pick(rng);
        if (r < 25 || nv < 3) {
            s += "v " + std::to_string(coord(rng)) + " " + std::to_string(coord(rng)) + " " + std::to_string(coord(rng));
            s += pick(rng) < 10 ? " 1.0\n" : "\n";
            ++nv;
        } else if (r < 35) {
            s += "vt " + std::to_string(coord(rng)) + " " + std::to_string(coord(rng)) + "\n";
            ++nvt;
        } else if (r < 45) {
            s += "vn " + std::to_string(coord(rng)) + " " + std::to_string(coord(rng)) + " 1\n";
            ++nvn;
        } else if (r < 80) {
            const int corners = 3 + pick(rng) % 3;
            const bool uv = nvt > 0 && pick(rng) < 60, nrm = nvn > 0 && pick(rng) < 60;
            std::string f = "f";
            for (int c = 0; c < corners; ++c) {
                auto index = [&](int count) {
                    const int i = 1 + static_cast<int>(rng() % count);
                    return pick(rng) < 30 ? std::to_string(i - count - 1) : std::to_string(i);
                };
                f += " " + index(nv);
                if (uv || nrm) f += "/" + (uv ? index(nvt) : std::string());
                if (nrm) f += "/" + index(nvn);
            }
            s += f + (pick(rng) < 10 ? "\r\n" : "\n");
        } else if (r < 85) {
            s += std::string(pick(rng) < 50 ? "o " : "g ") + names[pick(rng) % std::size(names)] + "\n";
        } else if (r < 90) {
            s += std::string("usemtl ") + names[pick(rng) % std::size(names)] + "\n";
        } else if (r < 95) {
            s += "# comment f 1 2 3\n";
        } else {
            s += pick(rng) < 50 ? "\n" : "s off\n";
        }
    }
    if (pick(rng) < 30 && !s.empty()) s.pop_back();  // no final newline
    return s;
}

}  // namespace

TEST(ObjParallel, CorpusFilesParseAsSerially) {
    std::vector<std::string> files;
    for (const char* dir : {"", "bad/"})
        for (const auto& e : std::filesystem::directory_iterator(data(dir)))
            if (e.is_regular_file() && e.path().extension() == ".obj") files.push_back(e.path().string());
    ASSERT_GT(files.size(), 10u);
    for (const std::string& f : files) {
        const std::string text = read_file(f);
        expect_chunking_invariant(text, f);
        expect_chunking_invariant(text, f + " (require UVs)", true);
    }
}

TEST(ObjParallel, RandomFilesWithAndWithoutDefectsParseAsSerially) {
    std::mt19937 rng(1234);
    int failed = 0, ok = 0;
    for (int i = 0; i < 300; ++i) {
        const std::string text = random_obj(rng, i % 2 == 1);
        const Outcome serial = parse(text, 1, 0);
        (serial.ok ? ok : failed) += 1;
        expect_chunking_invariant(text, "random file " + std::to_string(i));
    }
    // Both kinds occur, so both paths were compared.
    EXPECT_GT(ok, 50);
    EXPECT_GT(failed, 50);
}

TEST(ObjParallel, RelativeIndicesAcrossChunksAndLateErrors) {
    // Relative indices reaching back over many chunks; an index before the first vertex
    // found only in the merge must win over a later parse error, and lose to an earlier one.
    std::string text;
    for (int i = 0; i < 50; ++i) text += "v " + std::to_string(i) + " 0 " + std::to_string(i * i % 7) + "\n";
    text += "f -50 -49 -48\nf -3 -2 -1\nf 1 -25 50\n";
    expect_chunking_invariant(text, "relative");
    const Outcome good = parse(text, 2, 1);
    ASSERT_TRUE(good.ok) << good.error;
    EXPECT_EQ(good.mesh.triangles[0], (Tri{0, 1, 2}));
    EXPECT_EQ(good.mesh.triangles[1], (Tri{47, 48, 49}));
    EXPECT_EQ(good.mesh.triangles[2], (Tri{0, 25, 49}));

    const std::string before_first = text + "f -51 1 2\nf 1 2\n";
    expect_chunking_invariant(before_first, "before first");
    EXPECT_EQ(parse(before_first, 2, 1).error, "dir/test_file.obj:54: vertex index -51 refers before the first vertex");
    const std::string same_line = text + "f -51 1 x\n";  // the relative index comes first on its line
    expect_chunking_invariant(same_line, "same line");
    EXPECT_EQ(parse(same_line, 2, 1).error, "dir/test_file.obj:54: vertex index -51 refers before the first vertex");
    const std::string earlier = text + "f 1 2\nf -51 1 2\n";
    EXPECT_EQ(parse(earlier, 2, 1).error, "dir/test_file.obj:54: face has 2 corner(s); at least 3 are needed");
    const std::string huge = text + "f 1 2 4294967297\n";
    expect_chunking_invariant(huge, "huge");
    EXPECT_EQ(parse(huge, 2, 1).error, "dir/test_file.obj:54: vertex index 4294967297 out of range (file has 50 vertices)");
}

TEST(ObjParallel, ObjectsGroupsAndMaterialsPerTriangle) {
    const std::string text =
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
        "f 1 2 3\n"                       // before any statement: defaults
        "o wheel_low\ng rim\nusemtl steel\n"
        "f 1 2 3 4\n"                     // a quad: two triangles
        "o body_low\nusemtl\n"            // empty usemtl: back to no material
        "f 2 4 3\n"
        "g\n"                             // empty g: the default group
        "o wheel_low\nusemtl steel\nf 1 3 2\n";
    expect_chunking_invariant(text, "names");
    const Outcome o = parse(text, 2, 1);
    ASSERT_TRUE(o.ok) << o.error;
    ASSERT_EQ(o.mesh.triangle_count(), 5u);
    EXPECT_EQ(o.mesh.objects.names, (std::vector<std::string>{"test_file", "wheel_low", "body_low"}));
    EXPECT_EQ(o.mesh.objects.of_triangle, (std::vector<uint32_t>{0, 1, 1, 2, 1}));
    EXPECT_EQ(o.mesh.groups.names, (std::vector<std::string>{"default", "rim"}));
    EXPECT_EQ(o.mesh.groups.of_triangle, (std::vector<uint32_t>{0, 1, 1, 1, 0}));
    EXPECT_EQ(o.mesh.materials.names, (std::vector<std::string>{"", "steel"}));
    EXPECT_EQ(o.mesh.materials.of_triangle, (std::vector<uint32_t>{0, 1, 1, 0, 1}));
    EXPECT_EQ(o.mesh.objects.name(3), "body_low");

    // One name only: no per-triangle array.
    const Outcome single = parse("o part\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 3 2\n", 1, 0);
    ASSERT_TRUE(single.ok);
    EXPECT_EQ(single.mesh.objects.names, (std::vector<std::string>{"part"}));
    EXPECT_TRUE(single.mesh.objects.of_triangle.empty());
    EXPECT_EQ(single.mesh.objects.name(1), "part");
}

TEST(ObjParallel, DegenerateTrianglesKeepTheirNeighboursNames) {
    // The dropped degenerate triangle takes its name entry with it.
    const std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\no a\nf 1 2 3\no b\nf 1 2 4\no c\nf 1 3 2\n";
    const Outcome o = parse(text, 2, 1);
    ASSERT_TRUE(o.ok) << o.error;
    EXPECT_EQ(o.report.degenerate_dropped, 1u);
    EXPECT_EQ(o.mesh.objects.names, (std::vector<std::string>{"a", "b", "c"}));
    EXPECT_EQ(o.mesh.objects.of_triangle, (std::vector<uint32_t>{0, 2}));
}
