#pragma once
// From a validated scene to the objects a run needs.

#include "rubble/mesh/Mesh.h"
#include "rubble/scene/Scene.h"

#include <cstdint>
#include <filesystem>
#include <string>

namespace rubble::scene {

/// What the ridge generator reports about a keel it made.
struct GeneratedKeel {
  double porosity = 0;     ///< 1 - block area / keel area [-]
  std::int32_t blocks = 0; ///< rubble blocks
  std::string report;      ///< for people (meshing::describe)
};

/// Reads, meshes or generates the scene's mesh (a scene with [ridge] tables
/// generates its keel with the ridge generator, meshing::generate_ridge, into
/// `run_dir`/keel.msh, and fills `keel`). A .geo script (builtin or not) is
/// meshed with gmsh and, when `run_dir` is not empty, the script and the
/// resulting mesh.msh are kept there. Checks cells and bond facets, and that
/// every material the mesh names is defined by the scene (and the dimension
/// agrees). Throws rubble::InputError naming the file and key.
/// `numbering`, if given, receives the numbering applied ("hilbert" or
/// "input"; mesh.numbering = "auto" decides by the input's locality).
mesh::Mesh build_mesh(const Scene& scene, const std::filesystem::path& run_dir = {},
                      GeneratedKeel* keel = nullptr, std::string* numbering = nullptr);

} // namespace rubble::scene
