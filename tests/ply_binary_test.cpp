// Binary PLY is converted in parallel straight from the file's bytes when its records have
// a fixed size; the result (and every error) must equal the value-by-value reading, which
// ASCII files and the other layouts take.
#include "core/error.h"
#include "mesh/load.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

using namespace relief;

namespace {

struct Layout {
    bool big_endian = false;
    bool ascii = false;
    const char* index_type = "int";
    const char* count_type = "uchar";
    bool with_normals = true;
};

template <class T>
void put(std::string& s, T v, bool be) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (be)
        for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    s.append(reinterpret_cast<const char*>(b), sizeof(T));
}

// A 4 x 4 grid of vertices; faces as given (lists of corners).
std::string grid_ply(const Layout& L, const std::vector<std::vector<int>>& faces) {
    std::string s = "ply\nformat ";
    s += L.ascii ? "ascii" : L.big_endian ? "binary_big_endian" : "binary_little_endian";
    s += " 1.0\nelement vertex 16\nproperty float x\nproperty float y\nproperty float z\n";
    if (L.with_normals) s += "property float nx\nproperty float ny\nproperty float nz\n";
    s += "element face " + std::to_string(faces.size()) + "\nproperty list " + L.count_type + " " + L.index_type +
         " vertex_indices\nend_header\n";
    for (int i = 0; i < 16; ++i) {
        const float v[6] = {float(i % 4) * 0.25f, float(i / 4) * 0.25f, 0.01f * float(i * i % 5), 0.0f, 0.1f, 1.0f};
        for (int k = 0; k < (L.with_normals ? 6 : 3); ++k) {
            if (L.ascii) s += std::to_string(v[k]) + (k + 1 < (L.with_normals ? 6 : 3) ? " " : "\n");
            else put<float>(s, v[k], L.big_endian);
        }
    }
    for (const auto& f : faces) {
        if (L.ascii) {
            s += std::to_string(f.size());
            for (int i : f) {
                s += ' ';
                s += std::to_string(i);
            }
            s += '\n';
            continue;
        }
        if (std::string(L.count_type) == "uchar") put<uint8_t>(s, uint8_t(f.size()), L.big_endian);
        else put<int32_t>(s, int32_t(f.size()), L.big_endian);
        for (int i : f) {
            if (std::string(L.index_type) == "int") put<int32_t>(s, i, L.big_endian);
            else if (std::string(L.index_type) == "uint") put<uint32_t>(s, uint32_t(i), L.big_endian);
            else put<uint16_t>(s, uint16_t(i), L.big_endian);
        }
    }
    return s;
}

std::vector<std::vector<int>> grid_triangles() {
    std::vector<std::vector<int>> f;
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 3; ++x) {
            const int a = y * 4 + x;
            f.push_back({a, a + 1, a + 5});
            f.push_back({a, a + 5, a + 4});
        }
    return f;
}

std::string error_of(const std::string& data, int threads) {
    try {
        MeshLoadOptions o;
        o.nthreads = threads;
        parse_ply(data, "grid.ply", o, nullptr);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

void expect_equal_meshes(const Mesh& a, const Mesh& b) {
    ASSERT_EQ(a.positions.size(), b.positions.size());
    EXPECT_EQ(0, std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(Vec3)));
    EXPECT_EQ(a.triangles, b.triangles);
    EXPECT_EQ(a.normal_tris, b.normal_tris);
    ASSERT_EQ(a.normals.size(), b.normals.size());
    EXPECT_EQ(0, std::memcmp(a.normals.data(), b.normals.data(), a.normals.size() * sizeof(Vec3)));
}

}  // namespace

TEST(PlyBinary, EveryLayoutReadsTheSameMesh) {
    MeshLoadOptions one, two;
    one.nthreads = 1;
    two.nthreads = 2;
    Layout ascii;
    ascii.ascii = true;
    const Mesh reference = parse_ply(grid_ply(ascii, grid_triangles()), "grid.ply", one, nullptr);
    ASSERT_EQ(reference.triangle_count(), 18u);
    for (bool be : {false, true})
        for (const char* it : {"int", "uint", "ushort"})
            for (const char* ct : {"uchar", "int"})
                for (int threads : {1, 2}) {
                    Layout L;
                    L.big_endian = be;
                    L.index_type = it;
                    L.count_type = ct;
                    // The ASCII file's floats were printed with 6 decimals; compare against a binary
                    // file of the same printed values instead: parse the binary at full precision and
                    // check the structure, then the values against the ASCII reading to 1e-6.
                    const Mesh m = parse_ply(grid_ply(L, grid_triangles()), "grid.ply", threads == 1 ? one : two, nullptr);
                    EXPECT_EQ(m.triangles, reference.triangles) << be << it << ct;
                    ASSERT_EQ(m.positions.size(), reference.positions.size());
                    for (std::size_t i = 0; i < m.positions.size(); ++i)
                        EXPECT_LT(glm::length(m.positions[i] - reference.positions[i]), 1e-6f);
                    EXPECT_EQ(m.objects.names, (std::vector<std::string>{"grid"}));
                }
    // Binary, fast path (all triangles) against the same file with one quad added (the
    // value-by-value path): the triangles they share come out bit-identical.
    Layout L;
    const Mesh fast = parse_ply(grid_ply(L, grid_triangles()), "grid.ply", two, nullptr);
    auto with_quad = grid_triangles();
    with_quad.push_back({0, 1, 5, 4});
    MeshLoadReport rep;
    const Mesh slow = parse_ply(grid_ply(L, with_quad), "grid.ply", two, &rep);
    EXPECT_EQ(rep.polygons_triangulated, 1u);
    ASSERT_EQ(slow.triangle_count(), fast.triangle_count() + 2);
    Mesh slow_prefix = slow;
    slow_prefix.triangles.resize(fast.triangle_count());
    slow_prefix.normal_tris.resize(fast.triangle_count());
    expect_equal_meshes(fast, slow_prefix);
}

TEST(PlyBinary, ErrorsNameTheFaceAndByteAsValueByValue) {
    Layout L;
    auto faces = grid_triangles();
    faces[7][2] = 16;  // out of range, third corner of face 8
    faces[11][0] = 99;
    // Header, 16 vertices of 24 bytes, 7 faces of 13 bytes, then the count and 3 indices.
    const std::string data = grid_ply(L, faces);
    const std::size_t header = data.find("end_header\n") + 11;
    const std::size_t byte = header + 16 * 24 + 7 * 13 + 1 + 3 * 4;
    const std::string expect =
        "grid.ply (byte " + std::to_string(byte) + "): face 8: vertex index 16 out of range (file has 16 vertices)";
    EXPECT_EQ(error_of(data, 1), expect);
    EXPECT_EQ(error_of(data, 2), expect);
    // The same with a quad before it (value-by-value path): the same face, index and byte.
    auto quad_first = faces;
    quad_first.insert(quad_first.begin(), std::vector<int>{0, 1, 5, 4});
    const std::string data2 = grid_ply(L, quad_first);
    const std::size_t byte2 = header + 16 * 24 + 17 + 7 * 13 + 1 + 3 * 4;
    EXPECT_EQ(error_of(data2, 2), "grid.ply (byte " + std::to_string(byte2) +
                                      "): face 9: vertex index 16 out of range (file has 16 vertices)");
    // A non-finite position: the first one is named.
    std::string nan = grid_ply(L, grid_triangles());
    const float q = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(&nan[header + 5 * 24 + 4], &q, 4);
    std::memcpy(&nan[header + 9 * 24], &q, 4);
    EXPECT_EQ(error_of(nan, 2), "grid.ply: vertex 6 has a non-finite coordinate");
}
