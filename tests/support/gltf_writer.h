#pragma once
// A small glTF 2.0 writer for the tests (no downloaded assets): buffers, buffer views and
// accessors of any component type, normalization, stride and sparse storage, meshes,
// materials, nodes with TRS or matrix transforms and a scene, written as .gltf (external
// .bin or data: URI) or .glb. The JSON stays reachable so tests can break files on purpose.
#include "mesh/mesh.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace relief::tests {

namespace gltf {
constexpr int kByte = 5120, kUByte = 5121, kShort = 5122, kUShort = 5123, kUInt = 5125, kFloat = 5126;
}

struct GltfPrimitive {
    std::map<std::string, int> attributes;  // "POSITION" -> accessor
    int indices = -1;
    int material = -1;
    int mode = -1;  // -1: not written (triangles)
};

/// How add_mesh encodes a relief::Mesh.
struct GltfMeshEncoding {
    bool normals = true;
    bool uvs = true;
    const std::vector<Vec4>* tangents = nullptr;  ///< per corner (3 t + k), written as TANGENT
    int index_component = gltf::kUInt;
    /// KHR_mesh_quantization: positions as SHORT scaled by `position_scale` (the caller puts
    /// 1 / position_scale into the node's scale), normals as normalized BYTE, UVs as
    /// normalized USHORT.
    bool quantize = false;
    double position_scale = 1.0;
    int material = -1;
};

class GltfWriter {
public:
    GltfWriter();

    /// An accessor over `values` (count x comps, as doubles) stored as `component`
    /// (normalized integers are scaled by their maximum), `stride` bytes apart (0 = tight),
    /// in its own buffer view. Returns its index.
    int accessor(const std::vector<double>& values, int comps, int component = gltf::kFloat, bool normalized = false,
                 int stride = 0);
    /// A sparse accessor: `count` elements that are zero (no buffer view) except at
    /// `indices` (UNSIGNED_SHORT), where they are `values` (FLOAT).
    int sparse_accessor(std::size_t count, int comps, const std::vector<uint32_t>& indices,
                        const std::vector<double>& values, const std::vector<double>* base = nullptr);
    int material(const std::string& name, int normal_texcoord = 0);
    int mesh(const std::string& name, const std::vector<GltfPrimitive>& primitives);
    /// A relief::Mesh as one primitive: corners with equal (position, UV, normal, tangent)
    /// become one glTF vertex; UVs are written v-down (1 - v), as glTF stores them.
    int add_mesh(const Mesh& m, const std::string& name, const GltfMeshEncoding& enc = {});
    int node(const std::string& name, int mesh = -1, const std::vector<int>& children = {});
    void translate(int node, const DVec3& t);
    void rotate(int node, const glm::dquat& q);
    void scale(int node, const DVec3& s);
    void matrix(int node, const glm::dmat4& m);
    void scene(const std::vector<int>& nodes);
    void use_extension(const std::string& name, bool required);

    nlohmann::json& json() { return m_json; }
    std::vector<unsigned char>& bin() { return m_bin; }

    enum class Buffers { External, DataUri };
    /// Writes `path` (.gltf); External puts the buffer into `path` with .bin instead.
    void write_gltf(const std::string& path, Buffers buffers = Buffers::External) const;
    void write_glb(const std::string& path) const;

private:
    int view(std::size_t offset, std::size_t length, int stride);
    std::size_t append(const std::vector<unsigned char>& bytes);

    nlohmann::json m_json;
    std::vector<unsigned char> m_bin;
};

}  // namespace relief::tests
