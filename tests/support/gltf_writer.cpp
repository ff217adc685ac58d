#include "tests/support/gltf_writer.h"

#include <glm/gtc/quaternion.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <tuple>

namespace relief::tests {

namespace {

int component_size(int c) {
    switch (c) {
        case gltf::kByte: case gltf::kUByte: return 1;
        case gltf::kShort: case gltf::kUShort: return 2;
        default: return 4;
    }
}

const char* type_of(int comps) {
    static const char* k[] = {"", "SCALAR", "VEC2", "VEC3", "VEC4"};
    return k[comps];
}

void put_component(std::vector<unsigned char>& out, double v, int c, bool normalized) {
    auto put = [&out](const auto x) {
        unsigned char b[sizeof(x)];
        std::memcpy(b, &x, sizeof(x));
        out.insert(out.end(), b, b + sizeof(x));
    };
    switch (c) {
        case gltf::kByte: put(static_cast<int8_t>(std::lround(normalized ? v * 127.0 : v))); break;
        case gltf::kUByte: put(static_cast<uint8_t>(std::lround(normalized ? v * 255.0 : v))); break;
        case gltf::kShort: put(static_cast<int16_t>(std::lround(normalized ? v * 32767.0 : v))); break;
        case gltf::kUShort: put(static_cast<uint16_t>(std::lround(normalized ? v * 65535.0 : v))); break;
        case gltf::kUInt: put(static_cast<uint32_t>(std::llround(v))); break;
        default: put(static_cast<float>(v)); break;
    }
}

std::string base64(const std::vector<unsigned char>& d) {
    static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string s;
    for (std::size_t i = 0; i < d.size(); i += 3) {
        const uint32_t v = (uint32_t(d[i]) << 16) | (i + 1 < d.size() ? uint32_t(d[i + 1]) << 8 : 0) |
                           (i + 2 < d.size() ? uint32_t(d[i + 2]) : 0);
        s += k[(v >> 18) & 63];
        s += k[(v >> 12) & 63];
        s += i + 1 < d.size() ? k[(v >> 6) & 63] : '=';
        s += i + 2 < d.size() ? k[v & 63] : '=';
    }
    return s;
}

void write_bytes(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace

GltfWriter::GltfWriter() {
    m_json["asset"] = {{"version", "2.0"}, {"generator", "relief tests"}};
    for (const char* k : {"accessors", "bufferViews", "meshes", "nodes", "materials"}) m_json[k] = nlohmann::json::array();
}

std::size_t GltfWriter::append(const std::vector<unsigned char>& bytes) {
    while (m_bin.size() % 4) m_bin.push_back(0);
    const std::size_t at = m_bin.size();
    m_bin.insert(m_bin.end(), bytes.begin(), bytes.end());
    return at;
}

int GltfWriter::view(std::size_t offset, std::size_t length, int stride) {
    nlohmann::json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}};
    if (stride) v["byteStride"] = stride;
    m_json["bufferViews"].push_back(v);
    return static_cast<int>(m_json["bufferViews"].size()) - 1;
}

int GltfWriter::accessor(const std::vector<double>& values, int comps, int component, bool normalized, int stride) {
    const std::size_t count = values.size() / comps;
    const int elem = component_size(component) * comps;
    const int step = stride ? stride : elem;
    std::vector<unsigned char> bytes;
    for (std::size_t i = 0; i < count; ++i) {
        const std::size_t start = bytes.size();
        for (int c = 0; c < comps; ++c) put_component(bytes, values[i * comps + c], component, normalized);
        while (bytes.size() - start < static_cast<std::size_t>(step)) bytes.push_back(0xee);  // stride padding
    }
    const int v = view(append(bytes), bytes.size(), stride);
    nlohmann::json a = {{"bufferView", v}, {"componentType", component}, {"count", count}, {"type", type_of(comps)}};
    if (normalized) a["normalized"] = true;
    if (comps == 3 && component == gltf::kFloat) {  // POSITION needs min / max
        std::vector<double> lo(3, 1e300), hi(3, -1e300);
        for (std::size_t i = 0; i < count; ++i)
            for (int c = 0; c < 3; ++c) {
                lo[c] = std::min(lo[c], double(float(values[i * 3 + c])));
                hi[c] = std::max(hi[c], double(float(values[i * 3 + c])));
            }
        a["min"] = lo;
        a["max"] = hi;
    }
    m_json["accessors"].push_back(a);
    return static_cast<int>(m_json["accessors"].size()) - 1;
}

int GltfWriter::sparse_accessor(std::size_t count, int comps, const std::vector<uint32_t>& indices,
                                const std::vector<double>& values, const std::vector<double>* base) {
    std::vector<unsigned char> ib, vb;
    for (uint32_t i : indices) put_component(ib, i, gltf::kUShort, false);
    for (double v : values) put_component(vb, v, gltf::kFloat, false);
    const int iv = view(append(ib), ib.size(), 0);
    const int vv = view(append(vb), vb.size(), 0);
    nlohmann::json a = {{"componentType", gltf::kFloat}, {"count", count}, {"type", type_of(comps)}};
    if (base) {
        std::vector<unsigned char> bb;
        for (double v : *base) put_component(bb, v, gltf::kFloat, false);
        a["bufferView"] = view(append(bb), bb.size(), 0);
    }
    a["sparse"] = {{"count", indices.size()},
                   {"indices", {{"bufferView", iv}, {"componentType", gltf::kUShort}}},
                   {"values", {{"bufferView", vv}}}};
    m_json["accessors"].push_back(a);
    return static_cast<int>(m_json["accessors"].size()) - 1;
}

int GltfWriter::material(const std::string& name, int normal_texcoord) {
    nlohmann::json m = {{"name", name}};
    if (normal_texcoord != 0) m["normalTexture"] = {{"index", 0}, {"texCoord", normal_texcoord}};
    m_json["materials"].push_back(m);
    return static_cast<int>(m_json["materials"].size()) - 1;
}

int GltfWriter::mesh(const std::string& name, const std::vector<GltfPrimitive>& primitives) {
    nlohmann::json prims = nlohmann::json::array();
    for (const GltfPrimitive& p : primitives) {
        nlohmann::json j = {{"attributes", p.attributes}};
        if (p.indices >= 0) j["indices"] = p.indices;
        if (p.material >= 0) j["material"] = p.material;
        if (p.mode >= 0) j["mode"] = p.mode;
        prims.push_back(j);
    }
    nlohmann::json m = {{"primitives", prims}};
    if (!name.empty()) m["name"] = name;
    m_json["meshes"].push_back(m);
    return static_cast<int>(m_json["meshes"].size()) - 1;
}

int GltfWriter::add_mesh(const Mesh& m, const std::string& name, const GltfMeshEncoding& enc) {
    // Unweld: one glTF vertex per distinct (position, UV, normal, tangent) combination.
    using Key = std::tuple<uint32_t, uint32_t, uint32_t, uint32_t, uint32_t, uint32_t, uint32_t>;
    std::map<Key, uint32_t> index;
    std::vector<double> pos, nrm, uv, tan;
    std::vector<double> idx;
    for (std::size_t t = 0; t < m.triangles.size(); ++t)
        for (int k = 0; k < 3; ++k) {
            const uint32_t pi = m.triangles[t][k];
            const uint32_t ui = enc.uvs && m.has_uvs() ? m.uv_tris[t][k] : 0;
            const uint32_t ni = enc.normals && m.has_normals() ? m.normal_tris[t][k] : 0;
            const std::size_t ti = 3 * t + static_cast<std::size_t>(k);
            uint32_t tb[4] = {0, 0, 0, 0};  // corners with bit-identical tangents share a vertex too
            if (enc.tangents) std::memcpy(tb, &(*enc.tangents)[ti], 16);
            const Key key{pi, ui, ni, tb[0], tb[1], tb[2], tb[3]};
            auto [it, inserted] = index.emplace(key, static_cast<uint32_t>(pos.size() / 3));
            if (inserted) {
                const Vec3 p = m.positions[pi];
                for (int c = 0; c < 3; ++c) pos.push_back(enc.quantize ? std::round(p[c] * enc.position_scale) : p[c]);
                if (enc.normals && m.has_normals())
                    for (int c = 0; c < 3; ++c) nrm.push_back(m.normals[ni][c]);
                if (enc.uvs && m.has_uvs()) {
                    uv.push_back(m.uvs[ui].x);
                    uv.push_back(1.0 - double(m.uvs[ui].y));
                }
                if (enc.tangents)
                    for (int c = 0; c < 4; ++c) tan.push_back((*enc.tangents)[ti][c]);
            }
            idx.push_back(it->second);
        }
    GltfPrimitive p;
    p.attributes["POSITION"] = enc.quantize ? accessor(pos, 3, gltf::kShort, false) : accessor(pos, 3);
    if (!nrm.empty()) p.attributes["NORMAL"] = enc.quantize ? accessor(nrm, 3, gltf::kByte, true) : accessor(nrm, 3);
    if (!uv.empty()) p.attributes["TEXCOORD_0"] = enc.quantize ? accessor(uv, 2, gltf::kUShort, true) : accessor(uv, 2);
    if (!tan.empty()) p.attributes["TANGENT"] = accessor(tan, 4);
    p.indices = accessor(idx, 1, enc.index_component);
    p.material = enc.material;
    return mesh(name, {p});
}

int GltfWriter::node(const std::string& name, int mesh, const std::vector<int>& children) {
    nlohmann::json n = nlohmann::json::object();
    if (!name.empty()) n["name"] = name;
    if (mesh >= 0) n["mesh"] = mesh;
    if (!children.empty()) n["children"] = children;
    m_json["nodes"].push_back(n);
    return static_cast<int>(m_json["nodes"].size()) - 1;
}

void GltfWriter::translate(int n, const DVec3& t) { m_json["nodes"][n]["translation"] = {t.x, t.y, t.z}; }
void GltfWriter::rotate(int n, const glm::dquat& q) { m_json["nodes"][n]["rotation"] = {q.x, q.y, q.z, q.w}; }
void GltfWriter::scale(int n, const DVec3& s) { m_json["nodes"][n]["scale"] = {s.x, s.y, s.z}; }
void GltfWriter::matrix(int n, const glm::dmat4& m) {
    std::vector<double> v;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) v.push_back(m[c][r]);
    m_json["nodes"][n]["matrix"] = v;
}
void GltfWriter::scene(const std::vector<int>& nodes) {
    m_json["scenes"] = nlohmann::json::array({{{"nodes", nodes}}});
    m_json["scene"] = 0;
}
void GltfWriter::use_extension(const std::string& name, bool required) {
    m_json["extensionsUsed"].push_back(name);
    if (required) m_json["extensionsRequired"].push_back(name);
}

void GltfWriter::write_gltf(const std::string& path, Buffers buffers) const {
    nlohmann::json j = m_json;
    std::vector<unsigned char> bin = m_bin;
    while (bin.size() % 4) bin.push_back(0);
    if (buffers == Buffers::External) {
        const std::filesystem::path bin_path = std::filesystem::path(path).replace_extension(".bin");
        write_bytes(bin_path.string(), std::string(bin.begin(), bin.end()));
        j["buffers"] = nlohmann::json::array({{{"byteLength", bin.size()}, {"uri", bin_path.filename().string()}}});
    } else {
        j["buffers"] = nlohmann::json::array(
            {{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
    }
    write_bytes(path, j.dump(1));
}

void GltfWriter::write_glb(const std::string& path) const {
    nlohmann::json j = m_json;
    std::vector<unsigned char> bin = m_bin;
    while (bin.size() % 4) bin.push_back(0);
    j["buffers"] = nlohmann::json::array({{{"byteLength", bin.size()}}});
    std::string text = j.dump();
    while (text.size() % 4) text += ' ';
    std::string out = "glTF";
    auto u32 = [&out](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
    u32(2);
    u32(static_cast<uint32_t>(12 + 8 + text.size() + 8 + bin.size()));
    u32(static_cast<uint32_t>(text.size()));
    u32(0x4E4F534A);  // JSON
    out += text;
    u32(static_cast<uint32_t>(bin.size()));
    u32(0x004E4942);  // BIN
    out.append(bin.begin(), bin.end());
    write_bytes(path, out);
}

}  // namespace relief::tests
