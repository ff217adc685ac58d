#include <fmt/format.h>

#include "jobs/cache.h"

#include <sys/stat.h>

#include <filesystem>
#include <future>

namespace relief::jobs {

struct JobCache::Entry {
    std::string key;
    std::shared_future<std::shared_ptr<const CachedMesh>> mesh;
    std::shared_future<std::shared_ptr<const EmbreeScene>> scene;
    int64_t bytes = 0;  // 0 until loaded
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

std::string mesh_key(const std::string& path, const MeshLoadOptions& o) {
    return fmt::format("mesh|{}|uv{}|n{}", file_identity(path), int(o.require_uvs), int(o.compute_missing_normals));
}

int64_t mesh_bytes(const Mesh& m) {
    return int64_t(m.positions.size() * sizeof(Vec3) + m.triangles.size() * sizeof(Tri) + m.uvs.size() * sizeof(Vec2) +
                   m.uv_tris.size() * sizeof(Tri) + m.normals.size() * sizeof(Vec3) +
                   m.normal_tris.size() * sizeof(Tri));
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

std::shared_ptr<const CachedMesh> JobCache::mesh(const std::string& path, const MeshLoadOptions& options) {
    std::promise<std::shared_ptr<const CachedMesh>> promise;
    std::shared_ptr<Entry> e;
    {
        std::unique_lock lock(m_mutex);
        bool created = false;
        e = entry_for(mesh_key(path, options), created);
        if (!created) {
            ++m_stats.mesh_hits;
            auto f = e->mesh;
            lock.unlock();  // wait for the loading thread without blocking other keys
            return f.get();
        }
        ++m_stats.mesh_loads;
        e->mesh = promise.get_future().share();
    }
    try {
        auto m = std::make_shared<CachedMesh>();
        m->mesh = load_mesh(path, options, &m->report);
        std::shared_ptr<const CachedMesh> v = std::move(m);
        promise.set_value(v);
        std::lock_guard lock(m_mutex);
        e->bytes = mesh_bytes(v->mesh);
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

std::shared_ptr<const EmbreeScene> JobCache::scene(const std::string& path, const MeshLoadOptions& options,
                                                   const std::shared_ptr<const CachedMesh>& mesh,
                                                   const SceneOptions& so) {
    const std::string key = fmt::format("scene|{}|q{}|r{}", mesh_key(path, options), int(so.quality), int(so.robust));
    std::promise<std::shared_ptr<const EmbreeScene>> promise;
    std::shared_ptr<Entry> e;
    {
        std::unique_lock lock(m_mutex);
        bool created = false;
        e = entry_for(key, created);
        if (!created) {
            ++m_stats.scene_hits;
            auto f = e->scene;
            lock.unlock();
            return f.get();
        }
        ++m_stats.scene_builds;
        e->scene = promise.get_future().share();
    }
    try {
        std::shared_ptr<const EmbreeScene> v = std::make_shared<const EmbreeScene>(mesh->mesh, so);
        promise.set_value(v);
        std::lock_guard lock(m_mutex);
        // Embree's BVH and its copy of the vertices: about 100 bytes per triangle (measured
        // order of magnitude for the medium builder).
        e->bytes = int64_t(mesh->mesh.triangle_count()) * 100;
        trim_locked();
        return v;
    } catch (...) {
        promise.set_exception(std::current_exception());
        std::lock_guard lock(m_mutex);
        std::erase(m_entries, e);
        throw;
    }
}

void JobCache::trim_locked() {
    int64_t unused = 0;
    auto held_only_here = [](const Entry& e) {
        using namespace std::chrono_literals;
        if (e.mesh.valid() && e.mesh.wait_for(0s) == std::future_status::ready) {
            try {
                return e.mesh.get().use_count() == 1;
            } catch (...) {
                return true;
            }
        }
        if (e.scene.valid() && e.scene.wait_for(0s) == std::future_status::ready) {
            try {
                return e.scene.get().use_count() == 1;
            } catch (...) {
                return true;
            }
        }
        return false;  // still loading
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
