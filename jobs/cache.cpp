#include <fmt/format.h>

#include "jobs/cache.h"

#include "mesh/merge.h"

#include <sys/stat.h>

#include <filesystem>
#include <future>

namespace relief::jobs {

struct JobCache::Entry {
    std::string key;
    std::shared_future<std::shared_ptr<const void>> value;
    int64_t bytes = 0;  // 0 until made
};

namespace {

// Which version of which file: a rewritten or replaced file gets a new key.
std::string file_identity(const std::string& path) {
    std::error_code ec;
    std::string canonical = std::filesystem::weakly_canonical(path, ec).string();
    if (ec) canonical = path;
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) return canonical + "|missing";
    return fmt::format("{}|{}|{}|{}.{}", canonical, st.st_dev, st.st_ino, static_cast<long long>(st.st_size),
                       static_cast<long long>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec);
}

// require_uvs only checks (a load that passes it gives the same mesh as one without it), so
// it is not part of the key: mesh() checks it against what the loader reported.
std::string mesh_key(const std::vector<std::string>& paths, const MeshLoadOptions& o) {
    std::string files;
    for (const std::string& f : expand_mesh_paths(paths)) files += file_identity(f) + "|";
    return fmt::format("mesh|{}n{}|node={}|uv{}", files, int(o.compute_missing_normals), o.gltf_node, o.uv_set);
}


int64_t mesh_bytes(const Mesh& m) {
    return int64_t(m.positions.size() * sizeof(Vec3) + m.triangles.size() * sizeof(Tri) + m.uvs.size() * sizeof(Vec2) +
                   m.uv_tris.size() * sizeof(Tri) + m.normals.size() * sizeof(Vec3) +
                   m.normal_tris.size() * sizeof(Tri) + m.tangents.size() * sizeof(Vec4) +
                   (m.objects.of_triangle.size() + m.groups.of_triangle.size() + m.materials.of_triangle.size()) *
                       sizeof(uint32_t));
}

}  // namespace

JobCache::JobCache(int64_t budget_bytes) : m_budget(budget_bytes) {}
JobCache::~JobCache() = default;

std::shared_ptr<JobCache::Entry> JobCache::entry_for(const std::string& key, bool& created) {
    // Caller holds m_mutex.
    for (std::size_t i = 0; i < m_entries.size(); ++i) {
        if (m_entries[i]->key != key) continue;
        auto e = m_entries[i];
        m_entries.erase(m_entries.begin() + static_cast<std::ptrdiff_t>(i));
        m_entries.push_back(e);  // most recently used last
        created = false;
        return e;
    }
    auto e = std::make_shared<Entry>();
    e->key = key;
    m_entries.push_back(e);
    created = true;
    return e;
}

template <class T, class Make, class Bytes>
std::shared_ptr<const T> JobCache::get_or_make(const std::string& key, int64_t& hits, int64_t& makes, Make make,
                                               Bytes bytes) {
    std::promise<std::shared_ptr<const void>> promise;
    std::shared_ptr<Entry> e;
    {
        std::unique_lock lock(m_mutex);
        bool created = false;
        e = entry_for(key, created);
        if (!created) {
            ++hits;
            auto f = e->value;
            lock.unlock();  // wait for the making thread without blocking other keys
            return std::static_pointer_cast<const T>(f.get());
        }
        ++makes;
        e->value = promise.get_future().share();
    }
    try {
        std::shared_ptr<const T> v = make();
        promise.set_value(v);
        std::lock_guard lock(m_mutex);
        e->bytes = bytes(*v);
        trim_locked();
        return v;
    } catch (...) {
        promise.set_exception(std::current_exception());
        std::lock_guard lock(m_mutex);
        // A failed load is not kept: a later job may find the file repaired.
        std::erase(m_entries, e);
        throw;
    }
}

std::shared_ptr<const CachedMesh> JobCache::mesh(const std::string& path, const MeshLoadOptions& options) {
    return mesh(std::vector<std::string>{path}, options);
}

std::shared_ptr<const CachedMesh> JobCache::mesh(const std::vector<std::string>& paths, const MeshLoadOptions& options) {
    std::shared_ptr<const CachedMesh> m = get_or_make<CachedMesh>(
        mesh_key(paths, options), m_stats.mesh_hits, m_stats.mesh_loads,
        [&] {
            auto m = std::make_shared<CachedMesh>();
            m->mesh = load_meshes(paths, options, &m->report);
            return std::shared_ptr<const CachedMesh>(std::move(m));
        },
        [](const CachedMesh& m) { return mesh_bytes(m.mesh); });
    if (options.require_uvs && (!m->mesh.has_uvs() || m->report.faces_without_uvs > 0)) {
        // Loaded for a job that did not need UVs: load again to get the reader's own error
        // (it names the first face without them).
        CachedMesh again;
        again.mesh = load_meshes(paths, options, &again.report);
        return std::make_shared<const CachedMesh>(std::move(again));
    }
    return m;
}

std::shared_ptr<const EmbreeScene> JobCache::scene(const std::string& path, const MeshLoadOptions& options,
                                                   const std::shared_ptr<const CachedMesh>& mesh,
                                                   const SceneOptions& so) {
    return scene(std::vector<std::string>{path}, options, mesh, so);
}

std::shared_ptr<const EmbreeScene> JobCache::scene(const std::vector<std::string>& paths, const MeshLoadOptions& options,
                                                   const std::shared_ptr<const CachedMesh>& mesh,
                                                   const SceneOptions& so) {
    const std::string key = fmt::format("scene|{}|q{}|r{}", mesh_key(paths, options), int(so.quality), int(so.robust));
    // Embree's BVH and its copy of the vertices: about 100 bytes per triangle (order of
    // magnitude for the medium builder).
    const int64_t bytes = int64_t(mesh->mesh.triangle_count()) * 100;
    return get_or_make<EmbreeScene>(
        key, m_stats.scene_hits, m_stats.scene_builds,
        [&] { return std::make_shared<const EmbreeScene>(mesh->mesh, so); },
        [bytes](const EmbreeScene&) { return bytes; });
}

std::shared_ptr<const ColourConfig> JobCache::colour_config(const ColourOptions& options) {
    const std::string id = colour_config_identity(options);
    const std::size_t eq = id.find('=');
    const std::string file = id.rfind("file:", 0) == 0 ? id.substr(5) : eq != std::string::npos ? id.substr(eq + 1) : "";
    const std::string key = "colour|" + id + "|" + (file.empty() ? std::string() : file_identity(file));
    return get_or_make<ColourConfig>(
        key, m_stats.colour_hits, m_stats.colour_loads, [&] { return load_colour_config(options); },
        [](const ColourConfig&) { return int64_t(1) << 16; });
}

void JobCache::trim_locked() {
    int64_t unused = 0;
    auto held_only_here = [](const Entry& e) {
        using namespace std::chrono_literals;
        if (!e.value.valid() || e.value.wait_for(0s) != std::future_status::ready) return false;  // still making
        try {
            return e.value.get().use_count() == 1;
        } catch (...) {
            return true;
        }
    };
    for (const auto& e : m_entries)
        if (held_only_here(*e)) unused += e->bytes;
    for (std::size_t i = 0; i < m_entries.size() && unused > m_budget;) {
        if (held_only_here(*m_entries[i])) {
            unused -= m_entries[i]->bytes;
            m_entries.erase(m_entries.begin() + static_cast<std::ptrdiff_t>(i));
            ++m_stats.evictions;
        } else {
            ++i;
        }
    }
}

CacheStats JobCache::stats() const {
    std::lock_guard lock(m_mutex);
    return m_stats;
}

}  // namespace relief::jobs
