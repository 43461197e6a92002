#pragma once
// Import of gmsh meshes (.msh, ASCII format 4.1 or 2.x) and meshing of gmsh geometry scripts
// (.geo) through the gmsh C++ API.
//
// Physical groups name what rubble needs (docs/meshing.md):
//   block:<material>  (2D surfaces / 3D volumes) every geometric entity in
//                     the group is one body (block) of that material;
//   boundary:<name>   (curves / surfaces) a named boundary group;
//   bond:<name>       (curves / surfaces) a bond interface group: facets
//                     shared by two blocks where freeze bonds sit.
// Any other group name is refused. Facets shared by two blocks that are in
// no bond group are still bond facets, of the interface "default".

#include "rubble/mesh/Mesh.h"

#include <filesystem>

namespace rubble::mesh {

struct GeoOptions {
  double element_size = 0; ///< cap on element size [m]; 0 keeps the script's sizes
  int order = 1;           ///< 1: tri3/tet4, 2: tri6 (2D only)
};

/// Reads a .msh file (ASCII MSH 4.1 or 2.x), checked by check_msh_file
/// (msh_check.h) before gmsh reads it. Throws rubble::InputError naming the
/// file on a missing file, a file that fails the check ("FILE:LINE: ..."),
/// unknown physical groups, unsupported element types, facets of 6-node
/// triangles that share their corners but not their mid-side node, inverted
/// or degenerate cells (with ids and coordinates).
Mesh read_gmsh(const std::filesystem::path& file);

/// Meshes a .geo script; if `msh_out` is not empty the mesh is also written
/// there (format 4.1). Same checks as read_gmsh.
Mesh mesh_geo(const std::filesystem::path& geo, const GeoOptions& options,
              const std::filesystem::path& msh_out = {});

} // namespace rubble::mesh
