// glTF 2.0 loading on files the tests write themselves (tests/support/gltf_writer.h): scenes
// with node transforms, stored and missing tangents, quantized attributes, sparse
// accessors, index widths, strips and fans, .gltf with external and embedded buffers and
// .glb giving the same mesh, broken files naming the accessor, `relief info` and
// `relief bake` on them, and a glTF bake equal to the bake of the same geometry as OBJ.
#include "bake/ray_bake.h"
#include "core/error.h"
#include "core/memory_budget.h"
#include "mesh/assets.h"
#include "mesh/load.h"
#include "mesh/tangent_frames.h"
#include "tests/support/error_of.h"
#include "tests/support/gltf_writer.h"
#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

#include <glm/gtc/quaternion.hpp>
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

using namespace relief;
using relief::tests::error_of;
using relief::tests::GltfMeshEncoding;
using relief::tests::GltfPrimitive;
using relief::tests::GltfWriter;
using relief::tests::TempDir;
namespace gl = relief::tests::gltf;

namespace {

// A unit quad in z = 0 with UVs, two triangles, as raw glTF accessors.
struct Quad {
    std::vector<double> pos{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    std::vector<double> nrm{0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    std::vector<double> uv{0, 1, 1, 1, 1, 0, 0, 0};  // glTF v-down: relief UVs (0,0) (1,0) (1,1) (0,1)
    std::vector<double> idx{0, 1, 2, 0, 2, 3};
};

int add_quad(GltfWriter& w, const std::string& name, int material = -1, int index_component = gl::kUShort) {
    Quad q;
    GltfPrimitive p;
    p.attributes["POSITION"] = w.accessor(q.pos, 3);
    p.attributes["NORMAL"] = w.accessor(q.nrm, 3);
    p.attributes["TEXCOORD_0"] = w.accessor(q.uv, 2);
    p.indices = w.accessor(q.idx, 1, index_component);
    p.material = material;
    return w.mesh(name, {p});
}

Mesh load(const std::string& path, const MeshLoadOptions& o = {}, MeshLoadReport* rep = nullptr) {
    return load_mesh(path, o, rep);
}

double max_angle(const Vec3& a, const Vec3& b) { return angle_deg(a, b); }

}  // namespace

TEST(Gltf, SceneWithNodeTransformsNamesAndMaterials) {
    TempDir dir("gltf");
    GltfWriter w;
    const int steel = w.material("steel");
    const int rubber = w.material("rubber");
    const int body = add_quad(w, "body_mesh", steel, gl::kUByte);
    const int wheel = add_quad(w, "wheel_mesh", rubber, gl::kUInt);
    // root: translate (10, 0, 0), rotate 90 degrees about z; its child "wheel_low" scales by 2;
    // a second root "mirror" with scale (-1, 1, 1) (its triangles must turn around).
    const int wheel_node = w.node("wheel_low", wheel);
    const int root = w.node("body_low", body, {wheel_node});
    w.translate(root, DVec3(10, 0, 0));
    w.rotate(root, glm::angleAxis(kPi / 2, DVec3(0, 0, 1)));
    w.scale(wheel_node, DVec3(2, 2, 2));
    const int mirror = w.node("", body);  // unnamed: takes its mesh's name
    glm::dmat4 m(1.0);
    m[0][0] = -1.0;
    m[3] = glm::dvec4(0, 0, 5, 1);
    w.matrix(mirror, m);
    const int unused = w.node("not_in_scene", wheel);
    (void)unused;
    w.scene({root, mirror});
    w.write_gltf(dir / "scene.gltf");

    MeshLoadReport rep;
    const Mesh mesh = load(dir / "scene.gltf", {}, &rep);
    EXPECT_EQ(rep.format, "gltf");
    ASSERT_EQ(mesh.triangle_count(), 6u);
    // body_low: (x, y) -> (10 - y, x); its corner (1, 0, 0) lands at (10, 1, 0).
    EXPECT_LT(glm::length(mesh.position(0, 1) - Vec3(10, 1, 0)), 1e-6f);
    // wheel_low: scaled by 2 under the root: (1, 1, 0) -> (2, 2) -> (8, 2, 0).
    EXPECT_LT(glm::length(mesh.position(2, 2) - Vec3(8, 2, 0)), 1e-5f);
    // mirror: (1, 0, 0) -> (-1, 0, 5), and the winding turned so the normal (still +z)
    // agrees with the counter-clockwise face normal.
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        const Vec3 fn = glm::normalize(mesh.face_normal_area(t));
        EXPECT_GT(glm::dot(fn, mesh.normal(t, 0)), 0.999f) << "triangle " << t;
    }
    EXPECT_EQ(mesh.objects.names, (std::vector<std::string>{"body_low", "wheel_low", "body_mesh"}));
    EXPECT_EQ(mesh.objects.of_triangle, (std::vector<uint32_t>{0, 0, 1, 1, 2, 2}));
    EXPECT_EQ(mesh.groups.names, (std::vector<std::string>{"body_mesh", "wheel_mesh"}));
    EXPECT_EQ(mesh.materials.names, (std::vector<std::string>{"steel", "rubber"}));
    EXPECT_EQ(mesh.materials.of_triangle, (std::vector<uint32_t>{0, 0, 1, 1, 0, 0}));
    // UVs are flipped to relief's v-up convention: corner 1 of the quad is (1, 0).
    EXPECT_EQ(mesh.uv(0, 1), Vec2(1, 0));
    EXPECT_TRUE(mesh.tangents.empty());

    // --node: that node and its descendants only.
    MeshLoadOptions o;
    o.gltf_node = "wheel_low";
    const Mesh only = load(dir / "scene.gltf", o);
    ASSERT_EQ(only.triangle_count(), 2u);
    EXPECT_LT(glm::length(only.position(0, 2) - Vec3(8, 2, 0)), 1e-5f);
    o.gltf_node = "body_low";
    EXPECT_EQ(load(dir / "scene.gltf", o).triangle_count(), 4u);
    o.gltf_node = "nope";
    EXPECT_NE(error_of([&] { load(dir / "scene.gltf", o); }).find("no node named 'nope' in the scene (nodes: 'body_low', 'wheel_low')"),
              std::string::npos);
}

TEST(Gltf, StoredMikkTSpaceTangentsAgreeWithReliefsMikkTSpace) {
    TempDir dir("gltf");
    // A UV sphere with its MikkTSpace tangents stored (as an exporter writes them), placed by
    // a rotated, scaled node: the loaded tangents must be what relief's MikkTSpace computes
    // on the loaded (transformed) mesh.
    const Mesh sphere = make_uv_sphere(24, 12);
    const std::vector<Tangent> tangents = compute_mikktspace_tangents(sphere);
    GltfWriter w;
    GltfMeshEncoding enc;
    enc.tangents = &tangents;
    const int mesh = w.add_mesh(sphere, "sphere", enc);
    const int n = w.node("sphere_low", mesh);
    w.rotate(n, glm::angleAxis(0.7, glm::normalize(DVec3(1, 2, 3))));
    w.scale(n, DVec3(2, 2, 2));
    w.scene({n});
    w.write_glb(dir / "sphere.glb");

    MeshLoadReport rep;
    const Mesh loaded = load(dir / "sphere.glb", {}, &rep);
    EXPECT_EQ(rep.format, "glb");
    ASSERT_EQ(loaded.triangle_count(), sphere.triangle_count());
    ASSERT_EQ(loaded.tangents.size(), 3 * loaded.triangle_count());
    Mesh bare = loaded;
    bare.tangents.clear();
    const std::vector<Tangent> mikk = compute_mikktspace_tangents(bare);
    double worst = 0.0;
    std::size_t sign_differs = 0;
    for (std::size_t c = 0; c < mikk.size(); ++c) {
        worst = std::max(worst, max_angle(Vec3(loaded.tangents[c]), Vec3(mikk[c])));
        sign_differs += loaded.tangents[c].w != mikk[c].w;
    }
    EXPECT_EQ(sign_differs, 0u);
    // float storage of positions, UVs (1 - v twice) and tangents, and the rotation.
    EXPECT_LT(worst, 0.01) << "max angle between stored and recomputed tangents, degrees";

    // A mirroring node flips the stored signs, as MikkTSpace on the mirrored mesh does.
    GltfWriter wm;
    const int mm = wm.add_mesh(sphere, "sphere", enc);
    const int nm = wm.node("mirrored", mm);
    wm.scale(nm, DVec3(-1, 1, 1));
    wm.scene({nm});
    wm.write_gltf(dir / "mirrored.gltf", GltfWriter::Buffers::DataUri);
    const Mesh mir = load(dir / "mirrored.gltf");
    Mesh mir_bare = mir;
    mir_bare.tangents.clear();
    const std::vector<Tangent> mir_mikk = compute_mikktspace_tangents(mir_bare);
    std::size_t mir_signs = 0;
    double mir_worst = 0.0;
    for (std::size_t c = 0; c < mir_mikk.size(); ++c) {
        mir_signs += mir.tangents[c].w != mir_mikk[c].w;
        mir_worst = std::max(mir_worst, max_angle(Vec3(mir.tangents[c]), Vec3(mir_mikk[c])));
    }
    EXPECT_EQ(mir_signs, 0u);
    EXPECT_LT(mir_worst, 0.01);
    EXPECT_LT(mir.tangents[0].w, 0.0f);
}

TEST(Gltf, QuantizedAttributesSparseAccessorsAndIndexWidths) {
    TempDir dir("gltf");
    const Mesh plane = make_plane(4);
    // KHR_mesh_quantization: SHORT positions (x 1000, the node scales back), normalized BYTE
    // normals, normalized USHORT UVs.
    GltfWriter w;
    w.use_extension("KHR_mesh_quantization", true);
    GltfMeshEncoding enc;
    enc.quantize = true;
    enc.position_scale = 1000.0;
    enc.index_component = gl::kUByte;
    const int mesh = w.add_mesh(plane, "plane", enc);
    const int n = w.node("plane_low", mesh);
    w.scale(n, DVec3(1e-3, 1e-3, 1e-3));
    w.scene({n});
    w.write_gltf(dir / "quantized.gltf");
    const Mesh q = load(dir / "quantized.gltf");
    ASSERT_EQ(q.triangle_count(), plane.triangle_count());
    for (std::size_t t = 0; t < q.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) {
            EXPECT_LT(glm::length(q.position(t, k) - plane.position(t, k)), 1e-6f);
            EXPECT_LT(glm::length(q.uv(t, k) - plane.uv(t, k)), 1.0f / 65535);
            EXPECT_LT(max_angle(q.normal(t, k), plane.normal(t, k)), 0.5);
        }
    // The same file without declaring the extension: the accessor is named.
    w.json().erase("extensionsUsed");
    w.json().erase("extensionsRequired");
    w.write_gltf(dir / "undeclared.gltf");
    EXPECT_EQ(error_of([&] { load(dir / "undeclared.gltf"); }),
              dir / "undeclared.gltf" + ": accessor 0 (POSITION of mesh 'plane' primitive 0): component type SHORT is not "
                                        "allowed here (allowed: FLOAT); quantized attributes need KHR_mesh_quantization, "
                                        "which the file does not declare");

    // Sparse: positions all zero but for the four corners of a quad; 8-, 16- and 32-bit indices.
    for (int ic : {gl::kUByte, gl::kUShort, gl::kUInt}) {
        GltfWriter s;
        GltfPrimitive p;
        p.attributes["POSITION"] = s.sparse_accessor(6, 3, {1, 2, 3, 5}, {1, 0, 0, 1, 1, 0, 0, 1, 0, 2, 2, 2});
        p.indices = s.accessor({0, 1, 2, 0, 2, 3}, 1, ic);
        const int m = s.mesh("sparse", {p});
        s.scene({s.node("s", m)});
        s.write_glb(dir / "sparse.glb");
        MeshLoadReport rep;
        const Mesh sp = load(dir / "sparse.glb", {}, &rep);
        ASSERT_EQ(sp.triangle_count(), 2u) << ic;
        EXPECT_EQ(sp.position(0, 0), Vec3(0, 0, 0));
        EXPECT_EQ(sp.position(0, 1), Vec3(1, 0, 0));
        EXPECT_EQ(sp.position(1, 2), Vec3(0, 1, 0));
        EXPECT_EQ(sp.positions[5], Vec3(2, 2, 2));
        EXPECT_TRUE(rep.normals_computed);  // no NORMAL: flat normals (the glTF rule)
        EXPECT_EQ(sp.normal(0, 0), Vec3(0, 0, 1));
    }

    // Strips and fans: a quad as a 4-vertex strip and as a fan, both counter-clockwise.
    for (int mode : {5, 6}) {
        GltfWriter s;
        GltfPrimitive p;
        p.attributes["POSITION"] = s.accessor(mode == 5 ? std::vector<double>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}
                                                        : std::vector<double>{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0},
                                              3);
        p.mode = mode;
        s.scene({s.node("q", s.mesh("q", {p}))});
        s.write_glb(dir / "strip.glb");
        const Mesh sm = load(dir / "strip.glb");
        ASSERT_EQ(sm.triangle_count(), 2u) << mode;
        for (std::size_t t = 0; t < 2; ++t) EXPECT_GT(sm.face_normal_area(t).z, 0.0f) << mode;
    }
}

TEST(Gltf, ExternalEmbeddedAndBinaryBuffersGiveTheSameMesh) {
    TempDir dir("gltf");
    const Mesh torus = make_torus(16, 8, 1.0, 0.35);
    GltfWriter w;
    w.scene({w.node("torus_high", w.add_mesh(torus, "torus"))});
    w.write_gltf(dir / "ext.gltf");
    w.write_gltf(dir / "data.gltf", GltfWriter::Buffers::DataUri);
    w.write_glb(dir / "bin.glb");
    const Mesh a = load(dir / "ext.gltf"), b = load(dir / "data.gltf"), c = load(dir / "bin.glb");
    for (const Mesh* m : {&b, &c}) {
        ASSERT_EQ(m->positions.size(), a.positions.size());
        EXPECT_EQ(0, std::memcmp(m->positions.data(), a.positions.data(), a.positions.size() * sizeof(Vec3)));
        EXPECT_EQ(m->triangles, a.triangles);
        EXPECT_EQ(m->uv_tris, a.uv_tris);
        EXPECT_EQ(0, std::memcmp(m->uvs.data(), a.uvs.data(), a.uvs.size() * sizeof(Vec2)));
    }
    // And the geometry is the torus's, corner for corner.
    ASSERT_EQ(a.triangle_count(), torus.triangle_count());
    for (std::size_t t = 0; t < a.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) EXPECT_EQ(a.position(t, k), torus.position(t, k));
}

TEST(Gltf, BrokenFilesNameTheAccessor) {
    TempDir dir("gltf");
    struct Case {
        const char* name;
        std::function<void(GltfWriter&)> breaks;
        std::string expect;
    };
    const Case cases[] = {
        {"accessor_missing", [](GltfWriter& w) { w.json()["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 99; },
         "NORMAL of mesh 'quad' primitive 0 names accessor 99, which does not exist (the file has 4)"},
        {"view_missing", [](GltfWriter& w) { w.json()["accessors"][0]["bufferView"] = 42; },
         "accessor 0 (POSITION of mesh 'quad' primitive 0): buffer view 42 does not exist (the file has 4)"},
        {"beyond_view", [](GltfWriter& w) { w.json()["accessors"][0]["byteOffset"] = 12; },
         "accessor 0 (POSITION of mesh 'quad' primitive 0): 4 elements of 12 bytes, 12 apart, from byte 12 do not fit in "
         "buffer view 0 (48 bytes)"},
        {"wrong_component", [](GltfWriter& w) { w.json()["accessors"][0]["componentType"] = gl::kUInt; },
         "accessor 0 (POSITION of mesh 'quad' primitive 0): component type UNSIGNED_INT is not allowed here (allowed: FLOAT)"},
        {"wrong_type", [](GltfWriter& w) { w.json()["accessors"][2]["type"] = "VEC3"; },
         "accessor 2 (TEXCOORD_0 of mesh 'quad' primitive 0): type is VEC3, expected VEC2"},
        {"count_mismatch", [](GltfWriter& w) { w.json()["accessors"][2]["count"] = 3; },
         "accessor 2 (TEXCOORD_0 of mesh 'quad' primitive 0): has 3 elements, but POSITION has 4"},
        {"hostile_count", [](GltfWriter& w) { w.json()["accessors"][0]["count"] = 4000000000ull; w.json()["accessors"][0].erase("bufferView"); },
         "accessor 0 (POSITION of mesh 'quad' primitive 0): claims 4000000000 elements, more than the file and its buffers"},
        {"bad_stride", [](GltfWriter& w) { w.json()["bufferViews"][1]["byteStride"] = 8; },
         "accessor 1 (NORMAL of mesh 'quad' primitive 0): buffer view 1 has byte stride 8; it must be a multiple of 4 in [12, 252]"},
        {"misaligned", [](GltfWriter& w) { w.json()["accessors"][0]["byteOffset"] = 2; },
         "accessor 0 (POSITION of mesh 'quad' primitive 0): byte offset 2 is not a multiple of the component size 4"},
        {"view_outside_buffer", [](GltfWriter& w) { w.json()["bufferViews"][0]["byteLength"] = 100000; },
         "accessor 0 (POSITION of mesh 'quad' primitive 0): buffer view 0 (bytes 0 + 100000) lies outside buffer 0"},
        {"index_range", [](GltfWriter& w) { w.json()["meshes"][0]["primitives"][0]["indices"] = w.accessor({0, 1, 7}, 1, gl::kUShort); },
         "accessor 4 (indices of mesh 'quad' primitive 0): index 7 at element 2 is out of range (POSITION has 4 vertices)"},
        {"whole_triangles", [](GltfWriter& w) { w.json()["accessors"][3]["count"] = 5; },
         "mesh 'quad' primitive 0: 5 indices do not make whole triangles"},
        {"draco", [](GltfWriter& w) { w.use_extension("KHR_draco_mesh_compression", true); },
         "its meshes are Draco-compressed (KHR_draco_mesh_compression), which relief does not decode"},
        {"cycle", [](GltfWriter& w) { w.json()["nodes"][0]["children"] = {0}; },
         "node 0 is reached twice (the node hierarchy must be a tree)"},
        {"missing_node", [](GltfWriter& w) { w.json()["scenes"][0]["nodes"] = {7}; },
         "a scene or node names node 7, which does not exist (the file has 1)"},
        {"missing_buffer", [](GltfWriter& w) { w.json()["__external_missing"] = true; }, "not a valid glTF file"},
        {"not_json", [](GltfWriter& w) { w.json()["__garbage"] = true; }, "not a valid glTF file"},
    };
    std::string all;
    for (const Case& c : cases) {
        GltfWriter w;
        w.scene({w.node("quad_low", add_quad(w, "quad"))});
        c.breaks(w);
        const std::string path = dir / (std::string(c.name) + ".gltf");
        if (w.json().contains("__external_missing")) {
            w.json().erase("__external_missing");
            w.write_gltf(path);
            std::filesystem::remove(dir / (std::string(c.name) + ".bin"));
        } else if (w.json().contains("__garbage")) {
            std::ofstream(path) << "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [";
        } else {
            w.write_gltf(path);
        }
        const std::string msg = error_of([&] { load(path); });
        EXPECT_NE(msg.find(c.expect), std::string::npos) << c.name << ": " << msg;
        EXPECT_EQ(msg.rfind(path, 0), 0u) << c.name << ": the message names the file: " << msg;
        all += " '" + path + "'";
    }
    // A truncated GLB, and a GLB whose JSON chunk claims more bytes than the file has.
    GltfWriter w;
    w.scene({w.node("quad_low", add_quad(w, "quad"))});
    w.write_glb(dir / "ok.glb");
    std::ifstream in(dir / "ok.glb", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(dir / "truncated.glb", std::ios::binary).write(bytes.data(), 40);
    EXPECT_NE(error_of([&] { load(dir / "truncated.glb"); }).find("not a valid GLB file"), std::string::npos);
    std::string lying = bytes;
    const uint32_t huge = 0x7fffffff;
    std::memcpy(&lying[12], &huge, 4);
    std::ofstream(dir / "lying.glb", std::ios::binary).write(lying.data(), static_cast<std::streamsize>(lying.size()));
    EXPECT_NE(error_of([&] { load(dir / "lying.glb"); }).find("not a valid GLB file"), std::string::npos);

    // Hostile files: JSON nested 100,000 deep in a node's extras (TinyGLTF would recurse
    // into it until the stack overflows), as .gltf and as the JSON chunk of a .glb; a buffer
    // that is a link to /dev/zero (would read forever); a GLB whose BIN chunk claims 2 GB; an
    // indices accessor that does not exist (TinyGLTF's own check).
    const std::vector<std::pair<std::string, std::string>> hostile = [&] {
        GltfWriter h;
        h.scene({h.node("quad_low", add_quad(h, "quad"))});
        h.json()["nodes"][0]["extras"] = "DEEP";
        h.write_gltf(dir / "deep.gltf", GltfWriter::Buffers::DataUri);
        std::ifstream din(dir / "deep.gltf");
        std::string text((std::istreambuf_iterator<char>(din)), {});
        text.replace(text.find("\"DEEP\""), 6, std::string(100000, '[') + std::string(100000, ']'));
        std::ofstream(dir / "deep.gltf") << text;
        // A GLB of one JSON chunk (its buffer in a data: URI), padded to 4 bytes.
        std::string json = text;
        json.resize((json.size() + 3) / 4 * 4, ' ');
        std::string glb = "glTF";
        const uint32_t head[4] = {2, static_cast<uint32_t>(20 + json.size()), static_cast<uint32_t>(json.size()), 0x4E4F534A};
        glb.append(reinterpret_cast<const char*>(head), sizeof head);
        glb += json;
        std::ofstream(dir / "deep.glb", std::ios::binary) << glb;

        GltfWriter z;
        z.scene({z.node("quad_low", add_quad(z, "quad"))});
        z.write_gltf(dir / "zero.gltf");
        std::filesystem::remove(dir / "zero.bin");
        std::filesystem::create_symlink("/dev/zero", dir / "zero.bin");

        std::string binlie = bytes;  // ok.glb: JSON chunk, then the BIN chunk's length
        uint32_t json_len = 0;
        std::memcpy(&json_len, &binlie[12], 4);
        const uint32_t two_gb = 0x7ffffff0;
        std::memcpy(&binlie[20 + json_len], &two_gb, 4);
        std::ofstream(dir / "binlie.glb", std::ios::binary).write(binlie.data(), static_cast<std::streamsize>(binlie.size()));

        GltfWriter m;
        m.scene({m.node("quad_low", add_quad(m, "quad"))});
        m.json()["meshes"][0]["primitives"][0]["indices"] = 40;
        m.write_glb(dir / "noindices.glb");
        const std::string deep = "its JSON nests arrays and objects more than 64 levels deep";
        return std::vector<std::pair<std::string, std::string>>{
            {dir / "deep.gltf", deep},
            {dir / "deep.glb", deep},
            {dir / "zero.gltf", "not a valid glTF file: File not found : zero.bin"},
            {dir / "binlie.glb", "not a valid GLB file: BIN Chunk data length exceeds the GLB size"},
            {dir / "noindices.glb", "not a valid GLB file: primitive indices accessor out of bounds"}};
    }();
    for (const auto& [path, expect] : hostile) {
        const std::string msg = error_of([&] { load(path); });
        EXPECT_EQ(msg.rfind(path + ": " + expect, 0), 0u) << msg;
        all += " '" + path + "'";
    }

    // `relief info` on all of them in one process: every file named, exit status 3.
    const auto [rc, out] = tests::run_relief("info" + all + " '" + (dir / "truncated.glb") + "'");
    EXPECT_EQ(rc, 3) << out;
    for (const Case& c : cases) EXPECT_NE(out.find(c.expect), std::string::npos) << c.name;
    for (const auto& [path, expect] : hostile) EXPECT_NE(out.find(path + ": " + expect), std::string::npos) << out;
}

TEST(Gltf, InfoAndBakeOnGltfFilesAndTheBakeEqualsTheObjBake) {
    TempDir dir("gltf");
    // The bumpy-sphere low poly with dyadic UVs (segments and rings powers of two, so
    // 1 - (1 - v) is exact) as glTF without tangents, and as OBJ: the same bake.
    Mesh low = make_uv_sphere(32, 16);
    low.name = "low";
    const DemoAsset a = make_demo_asset("bumpy-sphere");
    GltfWriter w;
    w.scene({w.node("sphere_low", w.add_mesh(low, "sphere"))});
    w.write_glb(dir / "low.glb");
    write_obj(dir / "low.obj", low);
    write_ply(dir / "high.ply", a.high);

    const Mesh from_gltf = load(dir / "low.glb"), from_obj = load(dir / "low.obj"), high = load(dir / "high.ply");
    BakeSettings s;
    s.width = s.height = 128;
    s.want_coverage = s.want_distance = false;
    const BakeResult bg = bake_from_high(from_gltf, nullptr, high, s), bo = bake_from_high(from_obj, nullptr, high, s);
    ASSERT_EQ(bg.tangent.pixels.size(), bo.tangent.pixels.size());
    EXPECT_EQ(0, std::memcmp(bg.tangent.pixels.data(), bo.tangent.pixels.data(), bg.tangent.pixels.size() * sizeof(float)));
    EXPECT_EQ(0, std::memcmp(bg.object.pixels.data(), bo.object.pixels.data(), bg.object.pixels.size() * sizeof(float)));
    EXPECT_EQ(bg.stats.texels_covered, bo.stats.texels_covered);

    // The command line on the glTF files: info (text and JSON) and a bake.
    const auto [rc, out] = tests::run_relief("info --json '" + (dir / "low.glb") + "'", tests::Capture::Both);
    EXPECT_EQ(rc, 0) << out;
    EXPECT_NE(out.find("\"format\": \"glb\""), std::string::npos) << out;
    EXPECT_NE(out.find("sphere_low"), std::string::npos) << out;
    const auto [rc2, out2] = tests::run_relief("bake '" + (dir / "low.glb") + "' --high '" + (dir / "high.ply") + "' -o '" +
                                                   (dir / "n.png") + "' --size 64 -q",
                                               tests::Capture::Both);
    EXPECT_EQ(rc2, 0) << out2;
    EXPECT_TRUE(std::filesystem::exists(dir / "n.png"));
}

TEST(Gltf, StoredTangentsAreTheBakesFrame) {
    TempDir dir("gltf");
    // The bumpy-sphere low poly stored twice: with its MikkTSpace tangents, and with tangents
    // turned 90 degrees about the normal (T' = B, so B' = -T). Baked against the bumpy high
    // poly, the second map must be the first expressed in the turned frame: x' = y, y' = -x.
    const DemoAsset a = make_demo_asset("bumpy-sphere");
    const Mesh low = make_uv_sphere(32, 16);
    const std::vector<Tangent> mikk = compute_mikktspace_tangents(low);
    std::vector<Tangent> turned(mikk.size());
    for (std::size_t c = 0; c < mikk.size(); ++c) {
        const Vec3 n = low.normal(c / 3, static_cast<int>(c % 3));
        turned[c] = Tangent(mikk[c].w * glm::cross(n, Vec3(mikk[c])), mikk[c].w);
    }
    using Named = std::pair<const char*, const std::vector<Tangent>*>;
    for (const auto& [name, tan] : {Named{"mikk", &mikk}, Named{"turned", &turned}}) {
        GltfWriter w;
        GltfMeshEncoding enc;
        enc.tangents = tan;
        w.scene({w.node("sphere_low", w.add_mesh(low, "sphere", enc))});
        w.write_glb(dir / (std::string(name) + ".glb"));
    }
    const Mesh lm = load(dir / "mikk.glb"), lt = load(dir / "turned.glb");
    ASSERT_EQ(lt.tangents.size(), 3 * lt.triangle_count());
    BakeSettings s;
    s.width = s.height = 64;
    s.want_coverage = s.want_distance = s.want_object = false;
    const BakeResult bm = bake_from_high(lm, nullptr, a.high, s), bt = bake_from_high(lt, nullptr, a.high, s);
    ASSERT_EQ(bm.texel_state, bt.texel_state);
    double worst = 0.0, tilt = 0.0;
    std::size_t baked = 0;
    for (std::size_t i = 0; i < bm.texel_state.size(); ++i) {
        if (bm.texel_state[i] != TexelState::Baked) continue;
        ++baked;
        const float* m = &bm.tangent.pixels[3 * i];
        const float* t = &bt.tangent.pixels[3 * i];
        worst = std::max(worst, angle_deg(Vec3(t[0], t[1], t[2]), Vec3(m[1], -m[0], m[2])));
        tilt = std::max(tilt, angle_deg(Vec3(m[0], m[1], m[2]), Vec3(0, 0, 1)));
    }
    EXPECT_GT(baked, 1000u);
    // A bake that ignored the stored tangents would be off by about 1.4 x the tilt there.
    EXPECT_GT(tilt, 5.0) << "the bumps tilt the normals, so the frames are told apart";
    // Not exact: the bake interpolates T' = w N_k x T_k across a triangle, which is not
    // w N x T of the interpolated N and T (second order in the normals' turn across a
    // triangle, about 11 degrees here: measured 0.16 degrees at worst).
    EXPECT_LT(worst, 0.3) << "the turned file's map is the MikkTSpace map in the turned frame";
}

TEST(Gltf, InfoAndBakeOnEveryFileOfTheSet) {
    TempDir dir("gltf");
    // The test set: a multi-node scene with transforms (and a mirror), a mesh with stored
    // tangents (.glb), one without (data: URI), one with quantized attributes, and broken
    // files. Each good file is baked against itself (flat hits, linear normals): every
    // covered texel's tangent-space normal is +z, whatever the transforms and frames, so a
    // wrong transform, winding or frame shows as a tilt. And `relief info` / `relief bake`
    // on each: exit 0 and a map, or exit 3 naming the file and the accessor.
    const Mesh sphere = make_uv_sphere(24, 12);
    const std::vector<Tangent> tangents = compute_mikktspace_tangents(sphere);
    std::vector<std::string> good;
    {
        GltfWriter w;
        const int m = w.add_mesh(sphere, "sphere");
        const int child = w.node("ball_low", m);
        w.translate(child, DVec3(3, 0, 0));
        w.scale(child, DVec3(0.5, 0.5, 0.5));
        const int root = w.node("rig", m, {child});
        w.rotate(root, glm::angleAxis(0.4, glm::normalize(DVec3(1, 1, 0))));
        const int mirror = w.node("mirror_low", m);
        w.scale(mirror, DVec3(-1, 1, 1));
        w.translate(mirror, DVec3(0, 0, -4));
        w.scene({root, mirror});
        w.write_gltf(dir / "scene.gltf");
        good.push_back(dir / "scene.gltf");
    }
    {
        GltfWriter w;
        GltfMeshEncoding enc;
        enc.tangents = &tangents;
        const int n = w.node("tangents_low", w.add_mesh(sphere, "sphere", enc));
        w.rotate(n, glm::angleAxis(1.1, glm::normalize(DVec3(0, 1, 2))));
        w.scene({n});
        w.write_glb(dir / "tangents.glb");
        good.push_back(dir / "tangents.glb");
    }
    {
        GltfWriter w;
        w.scene({w.node("plain_low", w.add_mesh(sphere, "sphere"))});
        w.write_gltf(dir / "plain.gltf", GltfWriter::Buffers::DataUri);
        good.push_back(dir / "plain.gltf");
    }
    {
        GltfWriter w;
        w.use_extension("KHR_mesh_quantization", true);
        GltfMeshEncoding enc;
        enc.quantize = true;
        enc.position_scale = 10000.0;
        enc.index_component = gl::kUShort;
        const int n = w.node("quantized_low", w.add_mesh(sphere, "sphere", enc));
        w.scale(n, DVec3(1e-4, 1e-4, 1e-4));
        w.scene({n});
        w.write_gltf(dir / "quantized.gltf");
        good.push_back(dir / "quantized.gltf");
    }
    BakeSettings s;
    s.width = s.height = 64;
    s.refinement = HitRefinement::Flat;
    s.want_coverage = s.want_distance = s.want_object = false;
    for (const std::string& f : good) {
        const Mesh m = load(f);
        const BakeResult r = bake_from_high(m, nullptr, m, s);
        double worst = 0.0;
        std::size_t baked = 0;
        for (std::size_t i = 0; i < r.texel_state.size(); ++i)
            if (r.texel_state[i] == TexelState::Baked) {
                ++baked;
                const float* p = &r.tangent.pixels[3 * i];
                worst = std::max(worst, angle_deg(Vec3(p[0], p[1], p[2]), Vec3(0, 0, 1)));
            }
        EXPECT_GT(baked, 1000u) << f;
        // Quantized normals (8-bit) against the mesh's own: the same normals, the same frame.
        EXPECT_LT(worst, 0.01) << f << ": a mesh baked against itself is flat in its own frames";
    }

    std::string all;
    for (const std::string& f : good) all += " '" + f + "'";
    const auto [rc, out] = tests::run_relief("info" + all, tests::Capture::Both);
    EXPECT_EQ(rc, 0) << out;
    for (const char* name : {"rig", "ball_low", "mirror_low", "tangents_low", "plain_low", "quantized_low"})
        EXPECT_NE(out.find(name), std::string::npos) << name << " in\n" << out;
    for (const std::string& f : good) {
        const std::string png = f + ".png";
        const auto [brc, bout] = tests::run_relief("bake '" + f + "' --high '" + f + "' -o '" + png + "' --size 32 -q",
                                                   tests::Capture::Both);
        EXPECT_EQ(brc, 0) << f << ": " << bout;
        EXPECT_TRUE(std::filesystem::exists(png)) << png;
    }

    // Broken: a bake of a low poly, or against a high poly, that names a missing accessor
    // stops with exit 3 and the file and accessor named, and writes nothing.
    GltfWriter w;
    w.scene({w.node("quad_low", add_quad(w, "quad"))});
    w.json()["meshes"][0]["primitives"][0]["indices"] = w.accessor({0, 1, 7}, 1, gl::kUShort);
    w.write_glb(dir / "broken.glb");
    const std::string broken = dir / "broken.glb";
    for (const std::string& args : {"bake '" + broken + "' --high '" + good[0] + "'", "bake '" + good[0] + "' --high '" + broken + "'"}) {
        const auto [brc, bout] = tests::run_relief(args + " -o '" + (dir / "broken.png") + "' --size 32");
        EXPECT_EQ(brc, 3) << bout;
        EXPECT_NE(bout.find(broken + ": accessor 4 (indices of mesh 'quad' primitive 0): index 7 at element 2 is out of "
                                     "range (POSITION has 4 vertices)"),
                  std::string::npos)
            << bout;
        EXPECT_FALSE(std::filesystem::exists(dir / "broken.png"));
    }
}

TEST(MeshMemoryBudget, ObjArraysAndGltfAccessorsAreCheckedBeforeTheyAreAllocated) {
    // A 1 MiB budget (main's --max-memory): 100,000 one-digit triangles (800 KB of text,
    // 1.6 MB of arrays) and a 200,000-vertex glTF POSITION (4.8 MB as doubles) are refused
    // with what they need; under the default budget both load.
    TempDir dir("gltf");
    std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    for (int i = 0; i < 100000; ++i) text += "f 1 2 3\n";
    std::ofstream(dir / "many.obj") << text;
    std::vector<double> pos(3 * 200000, 0.0), idx{0, 1, 2};
    pos[3] = pos[7] = 1.0;
    GltfWriter w;
    GltfPrimitive p;
    p.attributes["POSITION"] = w.accessor(pos, 3);
    p.indices = w.accessor(idx, 1, gl::kUShort);
    w.scene({w.node("big", w.mesh("big", {p}))});
    w.write_glb(dir / "big.glb");

    MeshLoadOptions o;
    o.nthreads = 2;
    o.obj_chunk_bytes = 64 * 1024;  // several chunks: the counted path
    EXPECT_EQ(load(dir / "many.obj", o).triangle_count(), 100000u);
    EXPECT_EQ(load(dir / "big.glb").triangle_count(), 1u);
    set_memory_budget(1ull << 20);
    const std::string obj_msg = error_of([&] { load(dir / "many.obj", o); });
    const std::string gltf_msg = error_of([&] { load(dir / "big.glb"); });
    set_memory_budget(0);
    EXPECT_EQ(obj_msg.rfind(dir / "many.obj" + ": reading 3 vertices and 100000 triangles needs about 2 MiB of memory", 0), 0u)
        << obj_msg;
    EXPECT_NE(obj_msg.find("more than the budget of 1 MiB"), std::string::npos) << obj_msg;
    EXPECT_EQ(gltf_msg.rfind(dir / "big.glb" + ": accessor 0 (POSITION of mesh 'big' primitive 0) needs about 5 MiB of memory", 0), 0u)
        << gltf_msg;

    // One piece (one thread): refused from the sampled estimate, before the arrays grow.
    MeshLoadOptions one;
    one.nthreads = 1;
    EXPECT_EQ(load(dir / "many.obj", one).triangle_count(), 100000u);
    set_memory_budget(1ull << 20);
    const std::string one_msg = error_of([&] { load(dir / "many.obj", one); });
    set_memory_budget(0);
    EXPECT_EQ(one_msg.rfind(dir / "many.obj" + ": reading about ", 0), 0u) << one_msg;
    EXPECT_NE(one_msg.find("estimated from samples of the file"), std::string::npos) << one_msg;
    EXPECT_NE(one_msg.find("more than the budget of 1 MiB"), std::string::npos) << one_msg;
}
