#pragma once
// What jobs of one batch share instead of loading again: meshes (a high poly that several
// low polys bake against is read once) and their Embree scenes (its BVH is built once).
// Entries are keyed by the file's identity (canonical path, size, modification time) and
// the options that change the result; concurrent requests for the same entry wait for the
// one load. Entries nobody holds are dropped, oldest first, past a byte budget.
#include "bake/embree_scene.h"
#include "mesh/load.h"
#include "mesh/mesh.h"
#include "shade/colour.h"

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace relief::jobs {

struct CacheStats {
    int64_t mesh_loads = 0, mesh_hits = 0;
    int64_t scene_builds = 0, scene_hits = 0;
    int64_t colour_loads = 0, colour_hits = 0;
    int64_t evictions = 0;
};

/// A loaded mesh and what its loader reported.
struct CachedMesh {
    Mesh mesh;
    MeshLoadReport report;
};

class JobCache {
public:
    /// budget_bytes: approximate bytes of unused entries kept for later jobs.
    explicit JobCache(int64_t budget_bytes = int64_t(2) << 30);
    ~JobCache();
    JobCache(const JobCache&) = delete;
    JobCache& operator=(const JobCache&) = delete;

    /// The mesh at `path` loaded with `options` (once per file version and options). Throws
    /// what load_mesh throws, to every caller waiting for that load.
    std::shared_ptr<const CachedMesh> mesh(const std::string& path, const MeshLoadOptions& options);
    /// Several mesh files, or folders of them, merged into one (mesh/merge.h load_meshes),
    /// once per version of every file; one path gives exactly mesh(path, options).
    std::shared_ptr<const CachedMesh> mesh(const std::vector<std::string>& paths, const MeshLoadOptions& options);

    /// The Embree scene of the mesh at `path` (as mesh() loaded it with `options`), built
    /// with `scene_options`.
    std::shared_ptr<const EmbreeScene> scene(const std::string& path, const MeshLoadOptions& options,
                                             const std::shared_ptr<const CachedMesh>& mesh,
                                             const SceneOptions& scene_options);
    /// The same for the merged mesh of several paths.
    std::shared_ptr<const EmbreeScene> scene(const std::vector<std::string>& paths, const MeshLoadOptions& options,
                                             const std::shared_ptr<const CachedMesh>& mesh,
                                             const SceneOptions& scene_options);

    /// The OpenColorIO config `options` names, loaded once per config file version.
    std::shared_ptr<const ColourConfig> colour_config(const ColourOptions& options);

    CacheStats stats() const;

private:
    struct Entry;
    std::shared_ptr<Entry> entry_for(const std::string& key, bool& created);
    /// The entry's value, made by `make` (once; others wait) and sized by `bytes`.
    template <class T, class Make, class Bytes>
    std::shared_ptr<const T> get_or_make(const std::string& key, int64_t& hits, int64_t& makes, Make make, Bytes bytes);
    void trim_locked();

    mutable std::mutex m_mutex;
    std::vector<std::shared_ptr<Entry>> m_entries;  // oldest use first
    int64_t m_budget;
    CacheStats m_stats;
};

}  // namespace relief::jobs
