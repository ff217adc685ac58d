#include <fmt/format.h>

#include "mesh/load.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/parallel.h"
#include "mesh/mapped_file.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <unordered_map>

namespace relief {

// Implemented in ply_reader.cpp and openmesh_reader.cpp.
Mesh load_ply(const std::string& path, std::string_view data, const MeshLoadOptions& options,
              MeshLoadReport& report);
Mesh load_with_openmesh(const std::string& path, const std::string& format,
                        const MeshLoadOptions& options, MeshLoadReport& report);

namespace {

constexpr std::size_t kMaxListedDegenerates = 5;

std::string lower_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

// A triangle is degenerate when two corners share a vertex or its area is zero relative
// to its longest edge (collinear corners).
bool is_degenerate(const Mesh& m, const Tri& t) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return true;
    {
        // Float first: when twice the area exceeds 1e-5 of the longest edge squared, the
        // double test below (threshold 1e-10) cannot call the triangle degenerate (float's
        // rounding here is below 3e-7 of the edge product), so only near-degenerate,
        // overflowing or underflowing triangles pay for doubles. Same answer, 3x faster.
        const Vec3 a = m.positions[t[0]], b = m.positions[t[1]], c = m.positions[t[2]];
        const Vec3 e1 = b - a, e2 = c - a, e3 = c - b;
        const Vec3 cr = glm::cross(e1, e2);
        const float cross_len = std::sqrt(glm::dot(cr, cr));
        const float edge2 = std::max({glm::dot(e1, e1), glm::dot(e2, e2), glm::dot(e3, e3)});
        if (edge2 >= std::numeric_limits<float>::min() && edge2 < std::numeric_limits<float>::infinity() &&
            cross_len >= std::numeric_limits<float>::min() && cross_len < std::numeric_limits<float>::infinity() &&
            cross_len > 1e-5f * edge2)
            return false;
    }
    const DVec3 a(m.positions[t[0]]), b(m.positions[t[1]]), c(m.positions[t[2]]);
    const double cross2 = glm::length(glm::cross(b - a, c - a));
    const double edge2 = std::max({glm::dot(b - a, b - a), glm::dot(c - a, c - a), glm::dot(c - b, c - b)});
    return !(edge2 > 0.0) || cross2 <= 1e-10 * edge2;
}

// The smallest i in [0, n) with bad(i), or n: the first offending element in file order,
// searched in parallel.
template <class Pred>
std::size_t first_where(std::size_t n, int nthreads, const Pred& bad) {
    const int64_t parts = std::min<int64_t>(int64_t(thread_count(nthreads)) * 8, std::max<int64_t>(1, int64_t(n) >> 14));
    std::vector<std::size_t> first(static_cast<std::size_t>(parts), n);
    parallel_for(0, parts, 1, [&](int64_t pb, int64_t pe) {
        for (int64_t part = pb; part < pe; ++part) {
            const std::size_t b = n * part / parts, e = n * (part + 1) / parts;
            for (std::size_t i = b; i < e; ++i)
                if (bad(i)) { first[part] = i; break; }
        }
    }, nthreads);
    return *std::min_element(first.begin(), first.end());
}

}  // namespace

void finish_loaded_mesh(Mesh& mesh, const MeshLoadOptions& options, MeshLoadReport& report,
                        const std::vector<uint32_t>* tri_lines) {
    auto where = [&](std::size_t t) {
        return tri_lines ? fmt::format("{}:{}", mesh.name, (*tri_lines)[t])
                         : fmt::format("{}: face {}", mesh.name, t + 1);
    };
    const int nt = options.nthreads;
    const std::size_t bad_vertex =
        first_where(mesh.positions.size(), nt, [&](std::size_t i) { return !is_finite(mesh.positions[i]); });
    if (bad_vertex < mesh.positions.size())
        throw Error(fmt::format("{}: vertex {} has a non-finite coordinate", mesh.name, bad_vertex + 1));
    const std::size_t nv = mesh.positions.size();
    const std::size_t bad_tri = first_where(mesh.triangles.size(), nt, [&](std::size_t t) {
        const Tri& tr = mesh.triangles[t];
        return tr[0] >= nv || tr[1] >= nv || tr[2] >= nv;
    });
    for (std::size_t t = bad_tri; t < mesh.triangles.size() && t == bad_tri; ++t)
        for (uint32_t i : mesh.triangles[t])
            if (i >= nv)
                throw Error(fmt::format("{}: vertex index {} out of range (have {})", where(t), i + 1, nv));

    // Drop degenerate triangles, keeping the attribute arrays and names in step.
    std::vector<std::string> listed;
    std::vector<uint8_t> keep(mesh.triangles.size(), 1);
    parallel_for(0, static_cast<int64_t>(mesh.triangles.size()), 1 << 15, [&](int64_t b, int64_t e) {
        for (int64_t t = b; t < e; ++t) keep[t] = is_degenerate(mesh, mesh.triangles[t]) ? 0 : 1;
    }, nt);
    for (std::size_t t = 0; t < keep.size(); ++t) {
        if (keep[t]) continue;
        if (listed.size() < kMaxListedDegenerates) listed.push_back(where(t));
        ++report.degenerate_dropped;
    }
    if (report.degenerate_dropped) keep_triangles(mesh, keep);
    if (report.degenerate_dropped) {
        std::string list;
        for (const auto& s : listed) list += (list.empty() ? "" : ", ") + s;
        report.warnings.push_back(fmt::format("{}: {} degenerate (zero-area) triangle(s) dropped: {}{}",
                                              mesh.name, report.degenerate_dropped, list,
                                              report.degenerate_dropped > listed.size() ? ", ..." : ""));
    }
    if (mesh.triangles.empty())
        throw Error(mesh.name + ": no faces left after dropping degenerate ones");
    // A format without names: one object named after the file, the default group, no material.
    if (mesh.objects.empty()) mesh.objects = TriangleNames::single(mesh_stem(mesh.name));
    if (mesh.groups.empty()) mesh.groups = TriangleNames::single("default");
    if (mesh.materials.empty()) mesh.materials = TriangleNames::single("");

    // Normals: computed where the file has none (all, or only some corners).
    if (!options.compute_missing_normals) return;
    if (!mesh.has_normals()) {
        compute_smooth_normals(mesh);
        report.normals_computed = true;
        return;
    }
    bool any_missing = false;
    for (const Tri& t : mesh.normal_tris)
        for (uint32_t i : t) any_missing |= (i == UINT32_MAX);
    if (!any_missing) return;
    Mesh smooth;
    smooth.positions = mesh.positions;
    smooth.triangles = mesh.triangles;
    compute_smooth_normals(smooth);
    std::unordered_map<uint32_t, uint32_t> appended;  // position -> new normal index
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        for (int k = 0; k < 3; ++k) {
            if (mesh.normal_tris[t][k] != UINT32_MAX) continue;
            const uint32_t p = mesh.triangles[t][k];
            auto [it, inserted] = appended.emplace(p, static_cast<uint32_t>(mesh.normals.size()));
            if (inserted) mesh.normals.push_back(smooth.normals[p]);
            mesh.normal_tris[t][k] = it->second;
        }
    }
    report.normals_computed = true;
    report.warnings.push_back(fmt::format("{}: {} corner normal(s) missing or zero; computed smooth normals there",
                                          mesh.name, appended.size()));
}

Mesh load_mesh(const std::string& path, const MeshLoadOptions& options, MeshLoadReport* report) {
    MeshLoadReport local;
    MeshLoadReport& rep = report ? *report : local;
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw Error(path + ": no such file");
    if (std::filesystem::is_directory(path, ec)) throw Error(path + ": is a directory, not a mesh");
    const std::string ext = lower_extension(path);
    const bool gltf = ext == ".gltf" || ext == ".glb";
    if (!gltf && !options.gltf_node.empty())
        throw Error(path + ": a node can only be chosen in a glTF file (.gltf, .glb)", ErrorKind::Usage);
    if (!gltf && options.uv_set != 0)
        throw Error(fmt::format("{}: UV set {} asked for, but only glTF files have more than one (set 0)", path,
                                options.uv_set), ErrorKind::Usage);
    if (options.uv_set < 0 || options.uv_set > 31)
        throw Error(fmt::format("UV set {} is outside 0..31", options.uv_set), ErrorKind::Usage);
    Mesh mesh;
    if (ext == ".obj") {
        const MappedFile text(path);
        if (text.size() == 0) throw Error(path + ": file is empty");
        mesh = parse_obj(text.bytes(), path, options, &rep);
    } else if (ext == ".ply") {
        const MappedFile data(path);
        if (data.size() == 0) throw Error(path + ": file is empty");
        mesh = load_ply(path, data.bytes(), options, rep);
    } else if (ext == ".gltf" || ext == ".glb") {
        const MappedFile data(path);
        if (data.size() == 0) throw Error(path + ": file is empty");
        mesh = parse_gltf(data.bytes(), path, options, &rep);
    } else if (ext == ".off" || ext == ".stl") {
        mesh = load_with_openmesh(path, ext.substr(1), options, rep);
    } else {
        throw Error(path + ": unknown mesh format '" + ext + "' (relief reads .obj, .ply, .gltf, .glb, .off, .stl)");
    }
    if (options.require_uvs && !mesh.has_uvs())
        throw Error(path + ": mesh has no texture coordinates (UVs are required)");
    return mesh;
}

Mesh parse_ply(std::string_view data, const std::string& name, const MeshLoadOptions& options,
               MeshLoadReport* report) {
    MeshLoadReport local;
    return load_ply(name, data, options, report ? *report : local);
}

void write_obj(const std::string& path, const Mesh& mesh) {
    AtomicOutput out(path);
    std::FILE* f = std::fopen(out.temp_path().c_str(), "wb");
    if (!f) throw Error(path + ": cannot open for writing: " + std::strerror(errno), ErrorKind::Output);
    std::string buf;
    buf.reserve(1 << 20);
    auto flush = [&] {
        if (std::fwrite(buf.data(), 1, buf.size(), f) != buf.size()) {
            std::fclose(f);
            throw Error(path + ": write failed", ErrorKind::Output);
        }
        buf.clear();
    };
    buf += fmt::format("# relief mesh: {} vertices, {} triangles\n", mesh.positions.size(), mesh.triangles.size());
    for (const Vec3& p : mesh.positions) buf += fmt::format("v {} {} {}\n", p.x, p.y, p.z);
    for (const Vec2& t : mesh.uvs) buf += fmt::format("vt {} {}\n", t.x, t.y);
    for (const Vec3& n : mesh.normals) buf += fmt::format("vn {} {} {}\n", n.x, n.y, n.z);
    // Names as o / g / usemtl statements where they change (meshes built in code have none).
    uint32_t current[3] = {UINT32_MAX, UINT32_MAX, UINT32_MAX};
    const TriangleNames* tables[3] = {&mesh.objects, &mesh.groups, &mesh.materials};
    static constexpr const char* kStatement[3] = {"o", "g", "usemtl"};
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        for (int k = 0; k < 3; ++k) {
            if (tables[k]->empty()) continue;
            const uint32_t i = tables[k]->index(t);
            if (i == current[k]) continue;
            current[k] = i;
            const std::string& n = tables[k]->names[i];
            buf += n.empty() ? fmt::format("{}\n", kStatement[k]) : fmt::format("{} {}\n", kStatement[k], n);
        }
        buf += 'f';
        for (int k = 0; k < 3; ++k) {
            buf += fmt::format(" {}", mesh.triangles[t][k] + 1);
            if (mesh.has_uvs() || mesh.has_normals()) buf += '/';
            if (mesh.has_uvs()) buf += fmt::format("{}", mesh.uv_tris[t][k] + 1);
            if (mesh.has_normals()) buf += fmt::format("/{}", mesh.normal_tris[t][k] + 1);
        }
        buf += '\n';
        if (buf.size() > (1 << 20) - 256) flush();
    }
    flush();
    if (std::fclose(f) != 0) throw Error(path + ": close failed", ErrorKind::Output);
    out.commit();
}

void write_ply(const std::string& path, const Mesh& mesh) {
    // Per-vertex attributes only: usable when UVs and normals are indexed like positions.
    const bool uv_per_vertex = mesh.has_uvs() && mesh.uv_tris == mesh.triangles && mesh.uvs.size() == mesh.positions.size();
    const bool n_per_vertex = mesh.has_normals() && mesh.normal_tris == mesh.triangles &&
                              mesh.normals.size() == mesh.positions.size();
    AtomicOutput out(path);
    std::FILE* f = std::fopen(out.temp_path().c_str(), "wb");
    if (!f) throw Error(path + ": cannot open for writing: " + std::strerror(errno), ErrorKind::Output);
    std::string header = fmt::format("ply\nformat binary_little_endian 1.0\ncomment relief mesh\n"
                                     "element vertex {}\nproperty float x\nproperty float y\nproperty float z\n",
                                     mesh.positions.size());
    if (n_per_vertex) header += "property float nx\nproperty float ny\nproperty float nz\n";
    if (uv_per_vertex) header += "property float u\nproperty float v\n";
    header += fmt::format("element face {}\nproperty list uchar int vertex_indices\nend_header\n", mesh.triangles.size());
    std::vector<char> body;
    const std::size_t vsize = sizeof(float) * (3 + (n_per_vertex ? 3 : 0) + (uv_per_vertex ? 2 : 0));
    body.reserve(mesh.positions.size() * vsize + mesh.triangles.size() * 13);
    auto put = [&](const void* p, std::size_t n) {
        const char* c = static_cast<const char*>(p);
        body.insert(body.end(), c, c + n);
    };
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        put(&mesh.positions[i], 12);
        if (n_per_vertex) put(&mesh.normals[i], 12);
        if (uv_per_vertex) put(&mesh.uvs[i], 8);
    }
    for (const Tri& t : mesh.triangles) {
        const unsigned char three = 3;
        put(&three, 1);
        const int32_t idx[3] = {int32_t(t[0]), int32_t(t[1]), int32_t(t[2])};
        put(idx, 12);
    }
    const bool ok = std::fwrite(header.data(), 1, header.size(), f) == header.size() &&
                    std::fwrite(body.data(), 1, body.size(), f) == body.size();
    if (std::fclose(f) != 0 || !ok) throw Error(path + ": write failed", ErrorKind::Output);
    out.commit();
}

}  // namespace relief
