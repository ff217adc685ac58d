// glTF 2.0 reader (.gltf with external or data: URI buffers, .glb) through TinyGLTF for the
// JSON and the buffers. TinyGLTF checks the file's structure but trusts its numbers, so
// every accessor, buffer view and buffer this reader touches is validated here before a
// byte is read (index ranges, component types, element types, offsets, strides, lengths,
// counts against the file's size, sparse indices), and every error names the file and the
// accessor (with the attribute, mesh and primitive it was read for).
//
// What is read: every triangle primitive of the default scene (or of the nodes named by
// MeshLoadOptions::gltf_node, with their descendants), with the nodes' transforms applied,
// in the file's own coordinates (glTF is Y-up like OBJ; no axis is changed): POSITION,
// NORMAL, TEXCOORD_n (n = MeshLoadOptions::uv_set; flipped to relief's v-up convention,
// v = 1 - v_glTF), TANGENT (kept per corner as the low poly's tangent frame), indices of 8,
// 16 or 32 bits, triangle strips and fans, sparse accessors, normalized integer attributes
// and KHR_mesh_quantization. Draco (KHR_draco_mesh_compression) and meshopt
// (EXT_meshopt_compression) compressed data are refused with a message saying so. Names:
// each node instance is an object (its name, else its mesh's), each mesh a group, each
// material a material.
#include <fmt/format.h>

#include "core/error.h"
#include "core/memory_budget.h"
#include "mesh/load.h"
#include "mesh/tangent_frames.h"

#include "mesh/tinygltf_config.h"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <set>

namespace relief {
namespace {

constexpr int kByte = TINYGLTF_COMPONENT_TYPE_BYTE;
constexpr int kUByte = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
constexpr int kShort = TINYGLTF_COMPONENT_TYPE_SHORT;
constexpr int kUShort = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
constexpr int kUInt = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;

// The most triangles (and vertices) a scene may instance: far above any real asset, low
// enough that the arrays fit in memory.
constexpr std::size_t kMaxSceneElements = std::size_t(1) << 28;

const char* component_name(int c) {
    switch (c) {
        case kByte: return "BYTE";
        case kUByte: return "UNSIGNED_BYTE";
        case kShort: return "SHORT";
        case kUShort: return "UNSIGNED_SHORT";
        case TINYGLTF_COMPONENT_TYPE_INT: return "INT";
        case kUInt: return "UNSIGNED_INT";
        case kFloat: return "FLOAT";
        default: return "an unknown component type";
    }
}

int component_size(int c) {
    switch (c) {
        case kByte: case kUByte: return 1;
        case kShort: case kUShort: return 2;
        case kUInt: case kFloat: return 4;
        default: return 0;
    }
}

int components_of(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR: return 1;
        case TINYGLTF_TYPE_VEC2: return 2;
        case TINYGLTF_TYPE_VEC3: return 3;
        case TINYGLTF_TYPE_VEC4: return 4;
        default: return 0;
    }
}

const char* type_name(int comps) {
    switch (comps) {
        case 1: return "SCALAR";
        case 2: return "VEC2";
        case 3: return "VEC3";
        case 4: return "VEC4";
        default: return "?";
    }
}

double read_component(const unsigned char* p, int c, bool normalized) {
    switch (c) {
        case kByte: { int8_t v; std::memcpy(&v, p, 1); return normalized ? std::max(v / 127.0, -1.0) : v; }
        case kUByte: return normalized ? p[0] / 255.0 : p[0];
        case kShort: { int16_t v; std::memcpy(&v, p, 2); return normalized ? std::max(v / 32767.0, -1.0) : v; }
        case kUShort: { uint16_t v; std::memcpy(&v, p, 2); return normalized ? v / 65535.0 : v; }
        case kUInt: { uint32_t v; std::memcpy(&v, p, 4); return v; }
        case kFloat: { float v; std::memcpy(&v, p, 4); return v; }
        default: return 0.0;
    }
}

// File access for TinyGLTF (external buffers): regular files only, read whole.
bool fs_exists(const std::string& path, void*) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}
std::string fs_expand(const std::string& path, void*) { return path; }  // no shell-style expansion
bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void*) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) {
        if (err) *err += path + ": not a regular file\n";
        return false;
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        if (err) *err += path + ": cannot open: " + std::strerror(errno) + "\n";
        return false;
    }
    out->resize(static_cast<std::size_t>(st.st_size));
    if (st.st_size > 0 && !in.read(reinterpret_cast<char*>(out->data()), st.st_size)) {
        if (err) *err += path + ": read error\n";
        return false;
    }
    return true;
}
bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err += "relief does not write glTF files\n";
    return false;
}
// Images are not decoded (relief reads geometry only).
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
    return true;
}

// TinyGLTF converts `extras` and extension objects into its own values recursively, so a
// file nested a hundred thousand levels deep would overflow the stack. glTF itself nests
// fewer than ten levels (material, texture, extension, offset); anything deeper than
// kMaxJsonDepth is refused before TinyGLTF sees it.
constexpr int kMaxJsonDepth = 64;

// The deepest nesting of arrays and objects in `json` (strings skipped), counting stops
// one past kMaxJsonDepth.
int json_depth(std::string_view json) {
    int depth = 0, deepest = 0;
    bool in_string = false;
    for (std::size_t i = 0; i < json.size(); ++i) {
        const char c = json[i];
        if (in_string) {
            if (c == '\\') ++i;
            else if (c == '"') in_string = false;
        } else if (c == '"') {
            in_string = true;
        } else if (c == '[' || c == '{') {
            deepest = std::max(deepest, ++depth);
            if (deepest > kMaxJsonDepth) break;
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
    return deepest;
}

// The JSON of a .gltf file, or the JSON chunk of a .glb (its declared length clamped to the
// file; TinyGLTF reports a lying length).
std::string_view json_text(std::string_view bytes, bool binary) {
    if (!binary) return bytes;
    if (bytes.size() < 20) return {};
    uint32_t length = 0;
    std::memcpy(&length, bytes.data() + 12, 4);
    return bytes.substr(20, std::min<std::size_t>(length, bytes.size() - 20));
}

std::string one_line(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    std::replace(s.begin(), s.end(), '\n', ';');
    return s;
}

class GltfReader {
public:
    GltfReader(const std::string& path, std::size_t file_size, const MeshLoadOptions& o, MeshLoadReport& r)
        : m_path(path), m_file_size(file_size), m_opt(o), m_rep(r) {}

    Mesh read(std::string_view bytes);

private:
    // What an accessor is being read as, for messages and type checks.
    struct Role {
        std::string what;  // "POSITION of mesh 'x' primitive 0"
        int comps;
        std::vector<int> components;  // allowed component types
        bool normalized_required = false;  // integer types must be normalized (normals, tangents)
    };

    [[noreturn]] void fail(const std::string& what) const { throw Error(fmt::format("{}: {}", m_path, what)); }
    [[noreturn]] void fail_accessor(int a, const Role& role, const std::string& what) const {
        fail(fmt::format("accessor {} ({}): {}", a, role.what, what));
    }
    void warn(const std::string& w) { m_rep.warnings.push_back(fmt::format("{}: {}", m_path, w)); }

    void check_extensions();
    std::vector<double> read_accessor(int index, const Role& role, std::size_t expect_count);
    std::vector<uint32_t> read_indices(int index, const std::string& what, std::size_t vertices);
    const unsigned char* view_bytes(int view, std::size_t offset, std::size_t stride, std::size_t elem,
                                    std::size_t count, int accessor, const Role& role, const char* part);
    bool uses(const char* ext) const {
        return std::find(m_model.extensionsUsed.begin(), m_model.extensionsUsed.end(), ext) != m_model.extensionsUsed.end();
    }
    void collect_instances();
    void add_primitive(int mesh_index, int prim_index, const glm::dmat4& world, uint32_t object, uint32_t group);
    uint32_t intern(TriangleNames& t, std::map<std::string, uint32_t>& index, const std::string& name) {
        auto [it, inserted] = index.emplace(name, static_cast<uint32_t>(t.names.size()));
        if (inserted) t.names.push_back(name);
        return it->second;
    }

    const std::string& m_path;
    std::size_t m_file_size;
    std::size_t m_bytes = 0;  // the file's bytes and its loaded buffers' (read())
    const MeshLoadOptions& m_opt;
    MeshLoadReport& m_rep;
    tinygltf::Model m_model;
    Mesh m_mesh;
    // Per triangle, where it came from; expanded into the name tables at the end.
    std::vector<uint32_t> m_tri_object, m_tri_group, m_tri_material;
    std::map<std::string, uint32_t> m_object_index, m_group_index, m_material_index;
    struct Instance { int node; glm::dmat4 world; };
    std::vector<Instance> m_instances;
    bool m_any_tangents = false, m_missing_tangents = false, m_any_uvs = false, m_missing_uvs = false;
    uint32_t m_no_uv = UINT32_MAX;
    std::size_t m_skipped_primitives = 0;
};

void GltfReader::check_extensions() {
    for (const std::string& e : m_model.extensionsRequired) {
        if (e == "KHR_draco_mesh_compression")
            fail("its meshes are Draco-compressed (KHR_draco_mesh_compression), which relief does not decode; "
                 "export the file without Draco compression");
        if (e == "EXT_meshopt_compression")
            fail("its buffers are meshopt-compressed (EXT_meshopt_compression), which relief does not decode; "
                 "export the file without compression");
        if (e == "EXT_mesh_gpu_instancing")
            fail("it requires GPU instancing (EXT_mesh_gpu_instancing), which relief does not read");
        if (e != "KHR_mesh_quantization")
            warn(fmt::format("required extension {} ignored (relief reads geometry only)", e));
    }
}

// The bytes of `count` elements of `elem` bytes, `stride` apart, from `offset` in buffer
// view `view`, after checking that they all lie inside the view and the view inside its
// buffer.
const unsigned char* GltfReader::view_bytes(int view, std::size_t offset, std::size_t stride, std::size_t elem,
                                            std::size_t count, int accessor, const Role& role, const char* part) {
    if (view < 0 || static_cast<std::size_t>(view) >= m_model.bufferViews.size())
        fail_accessor(accessor, role, fmt::format("{}buffer view {} does not exist (the file has {})", part, view,
                                                  m_model.bufferViews.size()));
    const tinygltf::BufferView& bv = m_model.bufferViews[static_cast<std::size_t>(view)];
    if (bv.buffer < 0 || static_cast<std::size_t>(bv.buffer) >= m_model.buffers.size())
        fail_accessor(accessor, role, fmt::format("{}buffer view {} names buffer {}, which does not exist (the file has {})",
                                                  part, view, bv.buffer, m_model.buffers.size()));
    const std::vector<unsigned char>& data = m_model.buffers[static_cast<std::size_t>(bv.buffer)].data;
    if (bv.byteOffset > data.size() || bv.byteLength > data.size() - bv.byteOffset)
        fail_accessor(accessor, role, fmt::format("{}buffer view {} (bytes {} + {}) lies outside buffer {} ({} bytes)", part,
                                                  view, bv.byteOffset, bv.byteLength, bv.buffer, data.size()));
    // offset + stride (count - 1) + elem <= byteLength, without overflow.
    const std::size_t len = bv.byteLength;
    bool inside = count > 0 && offset <= len && elem <= len - offset;
    if (inside && count > 1) inside = stride != 0 && (count - 1) <= (len - offset - elem) / stride;
    if (!inside)
        fail_accessor(accessor, role, fmt::format("{}{} elements of {} bytes, {} apart, from byte {} do not fit in buffer view "
                                                  "{} ({} bytes)", part, count, elem, stride, offset, view, len));
    return data.data() + bv.byteOffset + offset;
}

// An accessor's elements as doubles (count x role.comps), validated against the role; the
// count must equal `expect_count` unless that is 0.
std::vector<double> GltfReader::read_accessor(int index, const Role& role, std::size_t expect_count) {
    if (index < 0 || static_cast<std::size_t>(index) >= m_model.accessors.size())
        fail(fmt::format("{} names accessor {}, which does not exist (the file has {})", role.what, index,
                         m_model.accessors.size()));
    const tinygltf::Accessor& a = m_model.accessors[static_cast<std::size_t>(index)];
    const int comps = components_of(a.type);
    if (comps != role.comps)
        fail_accessor(index, role, fmt::format("type is {}, expected {}", comps ? type_name(comps) : "not a vector",
                                               type_name(role.comps)));
    if (std::find(role.components.begin(), role.components.end(), a.componentType) == role.components.end()) {
        std::string allowed;
        for (int c : role.components) allowed += (allowed.empty() ? "" : ", ") + std::string(component_name(c));
        const bool quantizable = a.componentType == kByte || a.componentType == kShort || a.componentType == kUByte ||
                                 a.componentType == kUShort;
        fail_accessor(index, role, fmt::format("component type {} is not allowed here (allowed: {}){}",
                                               component_name(a.componentType), allowed,
                                               quantizable && !uses("KHR_mesh_quantization")
                                                   ? "; quantized attributes need KHR_mesh_quantization, which the "
                                                     "file does not declare"
                                                   : ""));
    }
    if (a.componentType == kFloat && a.normalized) fail_accessor(index, role, "a FLOAT accessor cannot be normalized");
    if (role.normalized_required && a.componentType != kFloat && !a.normalized)
        fail_accessor(index, role, fmt::format("{} components must be normalized here", component_name(a.componentType)));
    if (a.count == 0) fail_accessor(index, role, "count is 0");
    // Every element of a real mesh takes at least one byte of the file or its buffers (a
    // vertex at least one of an index); more elements than that is a hostile count (an
    // accessor without a buffer view is all zeros and would be allocated from the count).
    if (a.count > m_bytes + 64)
        fail_accessor(index, role, fmt::format("claims {} elements, more than the file and its buffers ({} bytes) "
                                                           "could describe",
                                               a.count, m_bytes));
    if (expect_count && a.count != expect_count)
        fail_accessor(index, role, fmt::format("has {} elements, but POSITION has {}", a.count, expect_count));

    const std::size_t csize = static_cast<std::size_t>(component_size(a.componentType));
    const std::size_t elem = csize * static_cast<std::size_t>(comps);
    // Read as doubles (8 bytes per component, whatever the file stores): checked against the
    // memory budget first.
    check_memory_budget(mul_sat(a.count, 8 * static_cast<uint64_t>(comps)),
                        fmt::format("{}: accessor {} ({})", m_path, index, role.what));
    std::vector<double> out(a.count * static_cast<std::size_t>(comps), 0.0);
    if (a.bufferView >= 0) {
        if (a.byteOffset % csize != 0)
            fail_accessor(index, role, fmt::format("byte offset {} is not a multiple of the component size {}",
                                                   a.byteOffset, csize));
        std::size_t stride = elem;
        if (static_cast<std::size_t>(a.bufferView) < m_model.bufferViews.size()) {
            const std::size_t s = m_model.bufferViews[static_cast<std::size_t>(a.bufferView)].byteStride;
            if (s != 0) {
                if (s < elem || s > 252 || s % 4 != 0)
                    fail_accessor(index, role, fmt::format("buffer view {} has byte stride {}; it must be a multiple of "
                                                           "4 in [{}, 252]", a.bufferView, s, std::max<std::size_t>(4, elem)));
                stride = s;
            }
        }
        const unsigned char* p = view_bytes(a.bufferView, a.byteOffset, stride, elem, a.count, index, role, "");
        for (std::size_t i = 0; i < a.count; ++i)
            for (int c = 0; c < comps; ++c)
                out[i * comps + c] = read_component(p + i * stride + c * csize, a.componentType, a.normalized);
    }
    if (a.sparse.isSparse) {
        const auto& sp = a.sparse;
        if (sp.count < 1 || static_cast<std::size_t>(sp.count) > a.count)
            fail_accessor(index, role, fmt::format("sparse count {} is outside 1..{}", sp.count, a.count));
        const int ic = sp.indices.componentType;
        if (ic != kUByte && ic != kUShort && ic != kUInt)
            fail_accessor(index, role, fmt::format("sparse indices have component type {} (must be UNSIGNED_BYTE, "
                                                   "UNSIGNED_SHORT or UNSIGNED_INT)", component_name(ic)));
        if (sp.indices.byteOffset < 0 || sp.values.byteOffset < 0)
            fail_accessor(index, role, "sparse byte offsets must not be negative");
        const std::size_t n = static_cast<std::size_t>(sp.count), isz = static_cast<std::size_t>(component_size(ic));
        const unsigned char* ip = view_bytes(sp.indices.bufferView, static_cast<std::size_t>(sp.indices.byteOffset), isz,
                                             isz, n, index, role, "sparse indices: ");
        const unsigned char* vp = view_bytes(sp.values.bufferView, static_cast<std::size_t>(sp.values.byteOffset), elem,
                                             elem, n, index, role, "sparse values: ");
        double previous = -1.0;
        for (std::size_t k = 0; k < n; ++k) {
            const double target = read_component(ip + k * isz, ic, false);
            if (!(target > previous) || target >= static_cast<double>(a.count))
                fail_accessor(index, role, fmt::format("sparse index {} at position {} is not increasing or not below the "
                                                       "count {}", target, k, a.count));
            previous = target;
            const std::size_t i = static_cast<std::size_t>(target);
            for (int c = 0; c < comps; ++c)
                out[i * comps + c] = read_component(vp + k * elem + c * csize, a.componentType, a.normalized);
        }
    }
    for (std::size_t i = 0; i < out.size(); ++i)
        if (!std::isfinite(out[i]) || std::abs(out[i]) > std::numeric_limits<float>::max())
            fail_accessor(index, role, fmt::format("element {} has a non-finite or out-of-range value", i / comps));
    return out;
}

std::vector<uint32_t> GltfReader::read_indices(int index, const std::string& what, std::size_t vertices) {
    const Role role{"indices of " + what, 1, {kUByte, kUShort, kUInt}};
    if (index >= 0 && static_cast<std::size_t>(index) < m_model.accessors.size()) {
        const tinygltf::Accessor& a = m_model.accessors[static_cast<std::size_t>(index)];
        if (a.normalized) fail_accessor(index, role, "indices cannot be normalized");
        if (a.bufferView >= 0 && static_cast<std::size_t>(a.bufferView) < m_model.bufferViews.size()) {
            const std::size_t s = m_model.bufferViews[static_cast<std::size_t>(a.bufferView)].byteStride;
            if (s != 0 && s != static_cast<std::size_t>(component_size(a.componentType)))
                fail_accessor(index, role, fmt::format("buffer view {} of indices has byte stride {} (indices must be "
                                                       "tightly packed)", a.bufferView, s));
        }
    }
    const std::vector<double> v = read_accessor(index, role, 0);
    std::vector<uint32_t> out(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (v[i] >= static_cast<double>(vertices))
            fail_accessor(index, role, fmt::format("index {} at element {} is out of range (POSITION has {} vertices)",
                                                   v[i], i, vertices));
        out[i] = static_cast<uint32_t>(v[i]);
    }
    return out;
}

glm::dmat4 local_matrix(const tinygltf::Node& n) {
    if (n.matrix.size() == 16) {
        glm::dmat4 m;
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) m[c][r] = n.matrix[static_cast<std::size_t>(c * 4 + r)];  // column-major
        return m;
    }
    glm::dmat4 t(1.0), r(1.0), s(1.0);
    if (n.translation.size() == 3) {
        t[3] = glm::dvec4(n.translation[0], n.translation[1], n.translation[2], 1.0);
    }
    if (n.rotation.size() == 4) {
        double x = n.rotation[0], y = n.rotation[1], z = n.rotation[2], w = n.rotation[3];
        const double len = std::sqrt(x * x + y * y + z * z + w * w);
        if (len > 0.0 && std::isfinite(len)) { x /= len; y /= len; z /= len; w /= len; }
        // Column-major rotation matrix of the unit quaternion (x, y, z, w).
        r[0] = glm::dvec4(1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w), 0);
        r[1] = glm::dvec4(2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w), 0);
        r[2] = glm::dvec4(2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y), 0);
    }
    if (n.scale.size() == 3) {
        s[0][0] = n.scale[0];
        s[1][1] = n.scale[1];
        s[2][2] = n.scale[2];
    }
    return t * r * s;
}

// The node instances to load, with their world matrices: the default scene's trees (or
// every root when there is no scene), or the subtrees of the nodes named gltf_node.
void GltfReader::collect_instances() {
    const std::size_t nn = m_model.nodes.size();
    std::vector<int> roots;
    if (!m_model.scenes.empty()) {
        int s = m_model.defaultScene;
        if (s < 0) s = 0;
        if (static_cast<std::size_t>(s) >= m_model.scenes.size())
            fail(fmt::format("default scene {} does not exist (the file has {})", s, m_model.scenes.size()));
        roots = m_model.scenes[static_cast<std::size_t>(s)].nodes;
    } else {
        std::vector<uint8_t> is_child(nn, 0);
        for (const tinygltf::Node& n : m_model.nodes)
            for (int c : n.children)
                if (c >= 0 && static_cast<std::size_t>(c) < nn) is_child[static_cast<std::size_t>(c)] = 1;
        for (std::size_t i = 0; i < nn; ++i)
            if (!is_child[i]) roots.push_back(static_cast<int>(i));
        if (!m_model.meshes.empty() && nn == 0)
            fail("has meshes but no nodes that place them (no scene to load)");
    }
    // Depth-first, children in order; a node reached twice means the hierarchy is not a tree.
    std::vector<uint8_t> seen(nn, 0);
    struct Item { int node; glm::dmat4 parent; bool selected; };
    std::vector<Item> stack;
    for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({*it, glm::dmat4(1.0), m_opt.gltf_node.empty()});
    bool found = false;
    std::vector<std::string> names;
    while (!stack.empty()) {
        const Item item = stack.back();
        stack.pop_back();
        if (item.node < 0 || static_cast<std::size_t>(item.node) >= nn)
            fail(fmt::format("a scene or node names node {}, which does not exist (the file has {})", item.node, nn));
        if (seen[static_cast<std::size_t>(item.node)]++)
            fail(fmt::format("node {} is reached twice (the node hierarchy must be a tree)", item.node));
        const tinygltf::Node& n = m_model.nodes[static_cast<std::size_t>(item.node)];
        const bool selected = item.selected || n.name == m_opt.gltf_node;
        found |= !m_opt.gltf_node.empty() && n.name == m_opt.gltf_node;
        if (!n.name.empty() && names.size() < 20) names.push_back(n.name);
        for (double v : n.matrix) if (!std::isfinite(v)) fail(fmt::format("node {} has a non-finite matrix", item.node));
        for (const auto* vec : {&n.translation, &n.rotation, &n.scale})
            for (double v : *vec) if (!std::isfinite(v)) fail(fmt::format("node {} has a non-finite transform", item.node));
        const glm::dmat4 world = item.parent * local_matrix(n);
        if (selected && n.mesh >= 0) {
            if (static_cast<std::size_t>(n.mesh) >= m_model.meshes.size())
                fail(fmt::format("node {} names mesh {}, which does not exist (the file has {})", item.node, n.mesh,
                                 m_model.meshes.size()));
            m_instances.push_back({item.node, world});
        }
        for (auto c = n.children.rbegin(); c != n.children.rend(); ++c) stack.push_back({*c, world, selected});
    }
    if (!m_opt.gltf_node.empty() && !found) {
        std::string list;
        for (const auto& s : names) list += (list.empty() ? "" : ", ") + ("'" + s + "'");
        fail(fmt::format("no node named '{}' in the scene (nodes: {})", m_opt.gltf_node, list.empty() ? "none named" : list));
    }
}

void GltfReader::add_primitive(int mesh_index, int prim_index, const glm::dmat4& world, uint32_t object, uint32_t group) {
    const tinygltf::Mesh& gm = m_model.meshes[static_cast<std::size_t>(mesh_index)];
    const tinygltf::Primitive& p = gm.primitives[static_cast<std::size_t>(prim_index)];
    const std::string what = fmt::format("mesh '{}' primitive {}", gm.name.empty() ? std::to_string(mesh_index) : gm.name,
                                         prim_index);
    const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
        ++m_skipped_primitives;
        return;
    }
    if (p.extensions.count("KHR_draco_mesh_compression"))
        fail(fmt::format("{} is Draco-compressed (KHR_draco_mesh_compression), which relief does not decode; export "
                         "the file without Draco compression", what));
    auto attr = [&](const std::string& name) {
        auto it = p.attributes.find(name);
        return it == p.attributes.end() ? -1 : it->second;
    };
    const int ipos = attr("POSITION");
    if (ipos < 0) fail(fmt::format("{} has no POSITION attribute", what));
    const bool quant = uses("KHR_mesh_quantization");
    Role pos_role{"POSITION of " + what, 3, {kFloat}};
    if (quant) pos_role.components = {kFloat, kByte, kUByte, kShort, kUShort};
    const std::vector<double> pos = read_accessor(ipos, pos_role, 0);
    const std::size_t nv = pos.size() / 3;

    std::vector<double> nrm, tan, uv;
    const int inrm = attr("NORMAL"), itan = attr("TANGENT"), iuv = attr(fmt::format("TEXCOORD_{}", m_opt.uv_set));
    if (inrm >= 0) {
        Role r{"NORMAL of " + what, 3, {kFloat}, true};
        if (quant) r.components = {kFloat, kByte, kShort};
        nrm = read_accessor(inrm, r, nv);
    }
    if (iuv >= 0) {
        Role r{fmt::format("TEXCOORD_{} of {}", m_opt.uv_set, what), 2, {kFloat, kUByte, kUShort}};
        if (quant) r.components = {kFloat, kByte, kUByte, kShort, kUShort};
        else r.normalized_required = true;
        uv = read_accessor(iuv, r, nv);
    }
    bool keep_tangents = itan >= 0 && iuv >= 0;
    if (keep_tangents) {
        // Stored tangents belong to the UV set of the material's normal texture.
        int normal_uv = 0;
        if (p.material >= 0 && static_cast<std::size_t>(p.material) < m_model.materials.size())
            normal_uv = m_model.materials[static_cast<std::size_t>(p.material)].normalTexture.texCoord;
        if (normal_uv != m_opt.uv_set) {
            warn(fmt::format("{}: its TANGENT attribute is for TEXCOORD_{}, not the TEXCOORD_{} loaded; MikkTSpace "
                             "tangents are used instead", what, normal_uv, m_opt.uv_set));
            keep_tangents = false;
        }
    }
    if (keep_tangents) {
        Role r{"TANGENT of " + what, 4, {kFloat}, true};
        if (quant) r.components = {kFloat, kByte, kShort};
        tan = read_accessor(itan, r, nv);
    }

    // Triangles of the primitive, in its own vertex numbering.
    std::vector<uint32_t> idx;
    if (p.indices >= 0) {
        idx = read_indices(p.indices, what, nv);
    } else {
        idx.resize(nv);
        for (std::size_t i = 0; i < nv; ++i) idx[i] = static_cast<uint32_t>(i);
    }
    std::vector<Tri> tris;
    if (mode == TINYGLTF_MODE_TRIANGLES) {
        if (idx.size() % 3 != 0)
            fail(fmt::format("{}: {} indices do not make whole triangles", what, idx.size()));
        for (std::size_t i = 0; i + 2 < idx.size(); i += 3) tris.push_back({idx[i], idx[i + 1], idx[i + 2]});
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        for (std::size_t i = 0; i + 2 < idx.size(); ++i)
            tris.push_back(i % 2 == 0 ? Tri{idx[i], idx[i + 1], idx[i + 2]} : Tri{idx[i + 1], idx[i], idx[i + 2]});
    } else {
        for (std::size_t i = 1; i + 1 < idx.size(); ++i) tris.push_back({idx[i], idx[i + 1], idx[0]});
    }
    if (m_mesh.triangles.size() + tris.size() > kMaxSceneElements || m_mesh.positions.size() + nv > kMaxSceneElements)
        fail(fmt::format("the scene instances more than {} triangles or vertices, more than relief loads", kMaxSceneElements));

    // Vertices into world space. Normals by the inverse transpose; tangents as directions,
    // their sign flipped by a mirroring transform, whose triangles also turn around so the
    // front faces stay counter-clockwise (glTF: the determinant decides the winding).
    const glm::dmat3 m3(world);
    const double det = glm::determinant(m3);
    if (!(std::abs(det) > 0.0) || !std::isfinite(det))
        fail(fmt::format("a node placing {} has a singular or non-finite transform", what));
    const glm::dmat3 nm = glm::transpose(glm::inverse(m3));
    const uint32_t vbase = static_cast<uint32_t>(m_mesh.positions.size());
    for (std::size_t i = 0; i < nv; ++i) {
        const glm::dvec4 w = world * glm::dvec4(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2], 1.0);
        m_mesh.positions.push_back(Vec3(w));
    }
    const uint32_t nbase = static_cast<uint32_t>(m_mesh.normals.size());
    if (!nrm.empty()) {
        for (std::size_t i = 0; i < nv; ++i) {
            // Transformed in double, normalized in float as the OBJ and PLY readers do (an
            // identity transform then gives exactly their normals).
            Vec3 n(nm * DVec3(nrm[3 * i], nrm[3 * i + 1], nrm[3 * i + 2]));
            const float l = glm::length(n);
            m_mesh.normals.push_back(l > 0.0f && std::isfinite(l) ? n / l : Vec3(0.0f));
        }
    }
    const uint32_t uvbase = static_cast<uint32_t>(m_mesh.uvs.size());
    if (!uv.empty()) {
        m_any_uvs = true;
        for (std::size_t i = 0; i < nv; ++i)
            m_mesh.uvs.push_back(Vec2(static_cast<float>(uv[2 * i]), static_cast<float>(1.0 - uv[2 * i + 1])));
    } else {
        m_missing_uvs = true;
    }
    const bool mirror = det < 0.0;
    std::vector<Vec4> vtan;
    if (!tan.empty()) {
        m_any_tangents = true;
        vtan.resize(nv);
        for (std::size_t i = 0; i < nv; ++i) {
            const DVec3 t = m3 * DVec3(tan[4 * i], tan[4 * i + 1], tan[4 * i + 2]);
            const double l = glm::length(t);
            if (!(l > 0.0) || !std::isfinite(l))
                fail(fmt::format("accessor {} (TANGENT of {}): element {} is a zero vector", itan, what, i));
            const float sign = (tan[4 * i + 3] < 0.0) != mirror ? -1.0f : 1.0f;
            vtan[i] = Vec4(Vec3(t / l), sign);
        }
    } else {
        m_missing_tangents = true;
    }
    uint32_t material = 0;
    if (p.material >= 0) {
        if (static_cast<std::size_t>(p.material) >= m_model.materials.size())
            fail(fmt::format("{} names material {}, which does not exist (the file has {})", what, p.material,
                             m_model.materials.size()));
        const std::string& name = m_model.materials[static_cast<std::size_t>(p.material)].name;
        material = intern(m_mesh.materials, m_material_index, name.empty() ? fmt::format("material {}", p.material) : name);
    } else {
        material = intern(m_mesh.materials, m_material_index, "");
    }
    for (Tri t : tris) {
        if (mirror) std::swap(t[1], t[2]);
        m_mesh.triangles.push_back({vbase + t[0], vbase + t[1], vbase + t[2]});
        if (!nrm.empty()) m_mesh.normal_tris.push_back({nbase + t[0], nbase + t[1], nbase + t[2]});
        else m_mesh.normal_tris.push_back({UINT32_MAX, UINT32_MAX, UINT32_MAX});  // flat normals, below
        if (!uv.empty()) m_mesh.uv_tris.push_back({uvbase + t[0], uvbase + t[1], uvbase + t[2]});
        else m_mesh.uv_tris.push_back({UINT32_MAX, UINT32_MAX, UINT32_MAX});  // (0, 0), below
        for (int k = 0; k < 3; ++k)
            m_mesh.tangents.push_back(vtan.empty() ? Vec4(std::numeric_limits<float>::quiet_NaN()) : vtan[t[k]]);
        m_tri_object.push_back(object);
        m_tri_group.push_back(group);
        m_tri_material.push_back(material);
    }
}

Mesh GltfReader::read(std::string_view bytes) {
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(skip_image, nullptr);
    tinygltf::FsCallbacks fs{fs_exists, fs_expand, fs_read, fs_write, nullptr};
    loader.SetFsCallbacks(fs);
    std::string err, warn_text;
    const std::string base = std::filesystem::path(m_path).parent_path().string();
    const bool binary = bytes.size() >= 4 && bytes.substr(0, 4) == "glTF";
    if (bytes.size() > std::numeric_limits<unsigned int>::max()) fail("is larger than 4 GB, which glTF does not allow");
    if (json_depth(json_text(bytes, binary)) > kMaxJsonDepth)
        fail(fmt::format("its JSON nests arrays and objects more than {} levels deep (glTF's own structure needs "
                         "fewer than ten)",
                         kMaxJsonDepth));
    bool ok = false;
    try {
        if (binary)
            ok = loader.LoadBinaryFromMemory(&m_model, &err, &warn_text, reinterpret_cast<const unsigned char*>(bytes.data()),
                                             static_cast<unsigned int>(bytes.size()), base);
        else
            ok = loader.LoadASCIIFromString(&m_model, &err, &warn_text, bytes.data(),
                                            static_cast<unsigned int>(bytes.size()), base);
    } catch (const std::exception& e) {
        fail(fmt::format("not a valid {} file: {}", binary ? "GLB" : "glTF", e.what()));
    }
    if (!ok)
        fail(fmt::format("not a valid {} file: {}", binary ? "GLB" : "glTF", err.empty() ? "parse error" : one_line(err)));
    if (!err.empty()) warn(one_line(err));
    m_bytes = m_file_size;
    for (const tinygltf::Buffer& b : m_model.buffers) m_bytes += b.data.size();
    check_extensions();
    collect_instances();

    m_mesh.name = m_path;
    for (const Instance& in : m_instances) {
        const tinygltf::Node& node = m_model.nodes[static_cast<std::size_t>(in.node)];
        const tinygltf::Mesh& gm = m_model.meshes[static_cast<std::size_t>(node.mesh)];
        const std::string mesh_name = gm.name.empty() ? fmt::format("mesh {}", node.mesh) : gm.name;
        const uint32_t object = intern(m_mesh.objects, m_object_index, node.name.empty() ? mesh_name : node.name);
        const uint32_t group = intern(m_mesh.groups, m_group_index, mesh_name);
        for (std::size_t p = 0; p < gm.primitives.size(); ++p)
            add_primitive(node.mesh, static_cast<int>(p), in.world, object, group);
    }
    if (m_skipped_primitives)
        warn(fmt::format("{} point or line primitive(s) skipped", m_skipped_primitives));
    if (m_mesh.triangles.empty())
        fail(m_opt.gltf_node.empty() ? "no triangles in the default scene" : "no triangles under node '" + m_opt.gltf_node + "'");
    m_rep.faces_in_file = m_mesh.triangles.size();

    // UVs: corners of primitives without the set get (0, 0) (as OBJ faces without vt).
    if (!m_any_uvs) {
        m_mesh.uvs.clear();
        m_mesh.uv_tris.clear();
    } else if (m_missing_uvs) {
        std::size_t without = 0;
        m_mesh.uvs.push_back(Vec2(0.0f));
        const uint32_t zero = static_cast<uint32_t>(m_mesh.uvs.size() - 1);
        for (Tri& t : m_mesh.uv_tris)
            if (t[0] == UINT32_MAX) { t = {zero, zero, zero}; ++without; }
        m_rep.faces_without_uvs = without;
        warn(fmt::format("{} triangles have no TEXCOORD_{}; they get UV (0,0)", without, m_opt.uv_set));
    }
    if (m_opt.require_uvs && !m_any_uvs) fail(fmt::format("has no TEXCOORD_{} (UVs are required)", m_opt.uv_set));
    // glTF: without NORMAL, flat normals; zero normals in the file get smooth ones (finish).
    bool flat_any = false;
    for (std::size_t t = 0; t < m_mesh.triangles.size(); ++t) {
        Tri& nt = m_mesh.normal_tris[t];
        if (nt[0] != UINT32_MAX) {
            for (uint32_t& i : nt)
                if (m_mesh.normals[i] == Vec3(0.0f)) i = UINT32_MAX;
            continue;
        }
        const Vec3 fn = safe_normalize(m_mesh.face_normal_area(t), Vec3(0.0f));
        if (fn == Vec3(0.0f)) continue;  // degenerate: dropped by finish_loaded_mesh
        const uint32_t i = static_cast<uint32_t>(m_mesh.normals.size());
        m_mesh.normals.push_back(fn);
        nt = {i, i, i};
        flat_any = true;
    }
    if (flat_any) {
        m_rep.normals_computed = true;
        warn("primitives without NORMAL get flat normals (the glTF rule)");
    }
    if (!m_any_tangents) m_mesh.tangents.clear();
    auto expand = [&](TriangleNames& t, std::vector<uint32_t>& per) {
        if (t.names.size() > 1) t.of_triangle = std::move(per);
    };
    expand(m_mesh.objects, m_tri_object);
    expand(m_mesh.groups, m_tri_group);
    expand(m_mesh.materials, m_tri_material);

    m_rep.format = binary ? "glb" : "gltf";
    finish_loaded_mesh(m_mesh, m_opt, m_rep);
    if (m_any_tangents && m_missing_tangents) {
        // Primitives without TANGENT: MikkTSpace (glTF's rule), computed on the whole mesh.
        const std::vector<Tangent> mikk = compute_mikktspace_tangents(m_mesh);
        for (std::size_t c = 0; c < m_mesh.tangents.size(); ++c)
            if (std::isnan(m_mesh.tangents[c].w)) m_mesh.tangents[c] = mikk[c];
        warn("some primitives have no TANGENT; MikkTSpace tangents are used there");
    }
    return std::move(m_mesh);
}

}  // namespace

Mesh parse_gltf(std::string_view bytes, const std::string& name, const MeshLoadOptions& options, MeshLoadReport* report) {
    MeshLoadReport local;
    GltfReader reader(name, bytes.size(), options, report ? *report : local);
    return reader.read(bytes);
}

}  // namespace relief
