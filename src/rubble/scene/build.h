#pragma once
// From a validated scene to the objects a run needs.

#include "rubble/mesh/Mesh.h"
#include "rubble/scene/Scene.h"

#include <filesystem>

namespace rubble::scene {

/// Reads or meshes the scene's mesh. A .geo script (builtin or not) is
/// meshed with gmsh and, when `run_dir` is not empty, the script and the
/// resulting mesh.msh are kept there. Checks cells and bond facets, and that
/// every material the mesh names is defined by the scene (and the dimension
/// agrees). Throws rubble::InputError naming the file and key.
mesh::Mesh build_mesh(const Scene& scene, const std::filesystem::path& run_dir = {});

} // namespace rubble::scene
