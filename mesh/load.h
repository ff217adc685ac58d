#pragma once
// Loading meshes from OBJ, PLY, glTF 2.0 (.gltf, .glb), OFF and STL into relief::Mesh, with
// validation.
//
// OBJ and PLY are parsed by relief itself: line-numbered (or face-numbered) errors,
// per-corner UVs and normals kept, polygons fan-triangulated with their corners' own UVs,
// flat arrays with no connectivity (a 400k-triangle high poly loads in a fraction of a
// second). OFF and STL go through OpenMesh after relief has checked the header against the
// file size (and ASCII OFF faces line by line), so a hostile header cannot make the reader
// allocate or loop without bound and no bad face is dropped silently.
#include "mesh/mesh.h"

#include <string>
#include <string_view>
#include <vector>

namespace relief {

struct MeshLoadOptions {
    /// Fail (naming the first face without them) unless every face has UVs.
    bool require_uvs = false;
    /// Give the mesh angle-weighted smooth normals where the file has none.
    bool compute_missing_normals = true;
    /// Threads for parsing and checking: 0 = all cores, 1 = the calling thread only. The
    /// result does not depend on it.
    int nthreads = 0;
    /// OBJ: bytes of text per parallel chunk (cut at the next line end); 0 = automatic
    /// (one piece with one thread, else about four per thread, at least 4 MiB). The result
    /// does not depend on it (tests cut every line into its own chunk).
    std::size_t obj_chunk_bytes = 0;
    /// glTF: load only the nodes with this name and their descendants (all instances of the
    /// default scene when empty). A usage error for other formats.
    std::string gltf_node = {};
    /// glTF: which TEXCOORD_n set is the mesh's UVs. Other formats have one set (0).
    int uv_set = 0;
};

struct MeshLoadReport {
    std::string format;                 ///< "obj", "ply", "gltf", "glb", "off" or "stl"
    std::size_t faces_in_file = 0;      ///< polygons read, before triangulation
    std::size_t polygons_triangulated = 0;
    std::size_t degenerate_dropped = 0; ///< zero-area triangles removed
    std::size_t faces_without_uvs = 0;
    bool normals_computed = false;
    std::vector<std::string> warnings;  ///< each names the file and the line or face
};

/// Loads a mesh, format chosen by extension (case-insensitive). Throws relief::Error
/// naming the file, and the line (OBJ) or element (others), on a missing or unreadable
/// file, a parse error, a non-finite coordinate, an out-of-range index, a file with no
/// faces, or missing UVs when options.require_uvs is set.
Mesh load_mesh(const std::string& path, const MeshLoadOptions& options = {},
               MeshLoadReport* report = nullptr);

/// Parses OBJ text already in memory; `name` is used in messages (and its file stem names
/// the object of faces before any `o`).
Mesh parse_obj(std::string_view text, const std::string& name, const MeshLoadOptions& options,
               MeshLoadReport* report);

/// Parses glTF 2.0 JSON or GLB bytes already in memory; `name` is used in messages, and its
/// folder is where external buffers are looked for (mesh/gltf_reader.cpp says what is read).
Mesh parse_gltf(std::string_view bytes, const std::string& name, const MeshLoadOptions& options,
                MeshLoadReport* report);

/// Parses PLY bytes already in memory; `name` is used in messages.
Mesh parse_ply(std::string_view data, const std::string& name, const MeshLoadOptions& options,
               MeshLoadReport* report);

/// Writes a mesh as OBJ (positions, UVs, normals, per-corner indices; objects, groups and
/// materials as o / g / usemtl where they change), atomically.
void write_obj(const std::string& path, const Mesh& mesh);

/// Writes a mesh as binary little-endian PLY with per-vertex normals (and UVs when the
/// mesh has exactly one UV per position), atomically. Loads far faster than OBJ.
void write_ply(const std::string& path, const Mesh& mesh);

// Shared by the readers: checks indices and values, removes zero-area triangles (and any
// with a repeated index), counting them, and fills missing normals per options.
// `tri_lines`, when given, holds the file line of each triangle for messages.
void finish_loaded_mesh(Mesh& mesh, const MeshLoadOptions& options, MeshLoadReport& report,
                        const std::vector<uint32_t>* tri_lines = nullptr);

}  // namespace relief
