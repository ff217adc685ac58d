#include <fmt/format.h>

#include "mesh/merge.h"

#include "core/error.h"

#include <algorithm>
#include <filesystem>
#include <unordered_map>

namespace relief {

namespace {

// Merges `part`'s table into `into`'s: names new to `into` are appended, so the indices
// `into`'s triangles hold stay valid and only the part's triangles are written.
void merge_names(TriangleNames& into, std::size_t into_tris, const TriangleNames& part, std::size_t part_tris) {
    std::unordered_map<std::string, uint32_t> index;
    for (std::size_t i = 0; i < into.names.size(); ++i) index.emplace(into.names[i], static_cast<uint32_t>(i));
    std::vector<uint32_t> map_part;
    for (const std::string& n : part.names) {
        auto [it, inserted] = index.emplace(n, static_cast<uint32_t>(into.names.size()));
        if (inserted) into.names.push_back(n);
        map_part.push_back(it->second);
    }
    if (into.names.size() <= 1) return;  // still one name: no per-triangle array
    if (into.of_triangle.empty()) into.of_triangle.assign(into_tris, 0);
    into.of_triangle.reserve(into_tris + part_tris);
    for (std::size_t t = 0; t < part_tris; ++t) into.of_triangle.push_back(map_part[part.index(t)]);
}

bool is_mesh_extension(std::string ext) {
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext == ".obj" || ext == ".ply" || ext == ".gltf" || ext == ".glb" || ext == ".off" || ext == ".stl";
}

}  // namespace

void append_mesh(Mesh& into, const Mesh& part) {
    const std::size_t nt = into.triangles.size(), pt = part.triangles.size();
    if (into.positions.size() + part.positions.size() >= UINT32_MAX || nt + pt >= UINT32_MAX)
        throw Error(fmt::format("{} + {}: more than 2^32 vertices or triangles", into.name, part.name));
    const bool first = into.triangles.empty() && into.positions.empty();
    const bool uvs = first ? part.has_uvs() : into.has_uvs() && part.has_uvs();
    const bool normals = first ? part.has_normals() : into.has_normals() && part.has_normals();
    const bool tangents = first ? part.has_tangents() : into.has_tangents() && part.has_tangents();
    auto offset = [](std::vector<Tri>& out, const std::vector<Tri>& in, std::size_t base) {
        for (const Tri& t : in)
            out.push_back({static_cast<uint32_t>(t[0] + base), static_cast<uint32_t>(t[1] + base),
                           static_cast<uint32_t>(t[2] + base)});
    };
    // Names (with each mesh's defaults when it has none).
    TriangleNames po = part.objects, pg = part.groups, pm = part.materials, pf = part.files;
    if (po.empty()) po = TriangleNames::single(mesh_stem(part.name));
    if (pf.empty()) pf = TriangleNames::single(mesh_stem(part.name));
    if (pg.empty()) pg = TriangleNames::single("default");
    if (pm.empty()) pm = TriangleNames::single("");
    if (!first) {
        merge_names(into.objects, nt, po, pt);
        merge_names(into.groups, nt, pg, pt);
        merge_names(into.materials, nt, pm, pt);
        merge_names(into.files, nt, pf, pt);
    } else {
        into.objects = po;
        into.groups = pg;
        into.materials = pm;
        into.files = pf;
    }
    const std::size_t vbase = into.positions.size();
    into.positions.insert(into.positions.end(), part.positions.begin(), part.positions.end());
    offset(into.triangles, part.triangles, vbase);
    if (uvs) {
        const std::size_t b = into.uvs.size();
        into.uvs.insert(into.uvs.end(), part.uvs.begin(), part.uvs.end());
        offset(into.uv_tris, part.uv_tris, b);
    } else {
        into.uvs.clear();
        into.uv_tris.clear();
    }
    if (normals) {
        const std::size_t b = into.normals.size();
        into.normals.insert(into.normals.end(), part.normals.begin(), part.normals.end());
        offset(into.normal_tris, part.normal_tris, b);
    } else {
        into.normals.clear();
        into.normal_tris.clear();
    }
    if (tangents) into.tangents.insert(into.tangents.end(), part.tangents.begin(), part.tangents.end());
    else into.tangents.clear();
}

std::vector<std::string> mesh_files_in_folder(const std::string& folder) {
    std::error_code ec;
    std::vector<std::string> files;
    std::filesystem::directory_iterator it(folder, ec);
    if (ec) throw Error(fmt::format("{}: cannot read the folder: {}", folder, ec.message()));
    for (const auto& e : it) {
        std::error_code fe;
        if (e.is_regular_file(fe) && is_mesh_extension(e.path().extension().string())) files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end());
    if (files.empty())
        throw Error(folder + ": the folder holds no mesh files (.obj, .ply, .gltf, .glb, .off, .stl)");
    return files;
}

std::vector<std::string> expand_mesh_paths(const std::vector<std::string>& paths) {
    std::vector<std::string> out;
    for (const std::string& p : paths) {
        std::error_code ec;
        if (std::filesystem::is_directory(p, ec)) {
            const auto files = mesh_files_in_folder(p);
            out.insert(out.end(), files.begin(), files.end());
        } else {
            out.push_back(p);
        }
    }
    return out;
}

Mesh load_meshes(const std::vector<std::string>& paths, const MeshLoadOptions& options, MeshLoadReport* report,
                 const std::string& name) {
    const std::vector<std::string> files = expand_mesh_paths(paths);
    if (files.empty()) throw Error("no mesh files given", ErrorKind::Usage);
    MeshLoadReport local;
    MeshLoadReport& rep = report ? *report : local;
    if (files.size() == 1) {
        Mesh m = load_mesh(files[0], options, &rep);
        m.files = TriangleNames::single(mesh_stem(files[0]));
        return m;
    }
    Mesh all;
    std::vector<std::string> formats;
    for (const std::string& f : files) {
        MeshLoadReport r;
        const Mesh m = load_mesh(f, options, &r);
        append_mesh(all, m);
        rep.faces_in_file += r.faces_in_file;
        rep.polygons_triangulated += r.polygons_triangulated;
        rep.degenerate_dropped += r.degenerate_dropped;
        rep.faces_without_uvs += r.faces_without_uvs;
        rep.normals_computed |= r.normals_computed;
        rep.warnings.insert(rep.warnings.end(), r.warnings.begin(), r.warnings.end());
        if (std::find(formats.begin(), formats.end(), r.format) == formats.end()) formats.push_back(r.format);
    }
    for (const std::string& f : formats) rep.format += (rep.format.empty() ? "" : "+") + f;
    if (!name.empty()) {
        all.name = name;
    } else {
        for (std::size_t i = 0; i < files.size() && i < 3; ++i) all.name += (i ? " + " : "") + files[i];
        if (files.size() > 3) all.name += fmt::format(" + ... ({} files)", files.size());
    }
    return all;
}

}  // namespace relief
