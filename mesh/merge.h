#pragma once
// Several meshes as one: a high poly split across files (or a folder of them) baked with one
// BVH over all. Each input keeps its parts: its objects become objects of the result (a
// PLY, OFF or STL file is one object named after the file), so matching by name
// (mesh/match_names.h) and ID maps see them.
#include "mesh/load.h"
#include "mesh/mesh.h"

#include <string>
#include <vector>

namespace relief {

/// Appends `part` to `into`: positions, triangles (indices offset), UVs and normals; name
/// tables merged by name (equal names become one entry; `files` gets the part's file stem
/// when it has none); stored tangents kept only if both
/// have them, UVs only if both have them (a mesh without UVs makes the result UV-less).
void append_mesh(Mesh& into, const Mesh& part);

/// The mesh files of a folder (.obj, .ply, .gltf, .glb, .off, .stl, any case), sorted by
/// name, not recursing. Throws relief::Error naming the folder when it cannot be read or
/// holds none.
std::vector<std::string> mesh_files_in_folder(const std::string& folder);

/// The paths given, with each folder replaced by its mesh files.
std::vector<std::string> expand_mesh_paths(const std::vector<std::string>& paths);

/// Loads every path (folders expanded) and merges them in order into one mesh named `name`
/// (empty: the paths joined by " + "). One file gives load_mesh's mesh with `files` set to
/// its stem. Each file
/// is merged as soon as it is loaded, so peak memory is the result plus one file. The
/// report sums the counts and concatenates the warnings; its format lists the formats.
Mesh load_meshes(const std::vector<std::string>& paths, const MeshLoadOptions& options = {},
                 MeshLoadReport* report = nullptr, const std::string& name = "");

}  // namespace relief
