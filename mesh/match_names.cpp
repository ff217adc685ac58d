#include "mesh/match_names.h"

#include <unordered_map>

namespace relief {

std::string match_key(const std::string& name, std::string_view suffix) {
    const std::size_t at = name.find(suffix);
    return at == std::string::npos ? name : name.substr(0, at);
}

const TriangleNames& part_names(const Mesh& mesh) {
    if (mesh.objects.names.size() <= 1 && mesh.groups.names.size() > 1) return mesh.groups;
    return mesh.objects;
}

PartMatch match_parts(const Mesh& low, const Mesh& high) {
    PartMatch m;
    std::unordered_map<std::string, uint32_t> index;
    auto intern = [&](const std::string& key) {
        auto [it, inserted] = index.emplace(key, static_cast<uint32_t>(m.keys.size()));
        if (inserted) m.keys.push_back(key);
        return it->second;
    };
    // Name index -> key index, for each mesh's table.
    auto keys_of = [&](const Mesh& mesh, std::string_view suffix) {
        const TriangleNames& t = part_names(mesh);
        std::vector<uint32_t> to_key;
        if (t.empty()) to_key.push_back(intern(match_key(mesh_stem(mesh.name), suffix)));
        for (const std::string& n : t.names) to_key.push_back(intern(match_key(n, suffix)));
        std::vector<uint32_t> per(mesh.triangle_count());
        for (std::size_t i = 0; i < per.size(); ++i) per[i] = to_key[t.empty() ? 0 : t.index(i)];
        return std::make_pair(per, to_key);
    };
    auto [low_per, low_names] = keys_of(low, kLowSuffix);
    auto [high_per, high_names] = keys_of(high, kHighSuffix);
    m.low_key = std::move(low_per);
    m.high_key = std::move(high_per);
    (void)high_names;
    // Keys actually used by high-poly triangles (a name with no triangles does not count).
    std::vector<uint8_t> used(m.keys.size(), 0);
    for (uint32_t k : m.high_key) used[k] = 1;
    m.key_in_high = used;
    for (uint8_t u : used) m.high_keys += u;
    const TriangleNames& lt = part_names(low);
    std::vector<uint8_t> low_used(low_names.size(), 0);
    for (std::size_t t = 0; t < low.triangle_count(); ++t) low_used[lt.empty() ? 0 : lt.index(t)] = 1;
    for (std::size_t i = 0; i < low_names.size(); ++i)
        if (low_used[i] && !m.key_in_high[low_names[i]])
            m.unmatched_low.push_back(lt.empty() ? mesh_stem(low.name) : lt.names[i]);
    return m;
}

}  // namespace relief
