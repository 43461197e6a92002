#pragma once
// gmsh for the ridge generator (internal to rubble::meshing; no thesis
// equation, the meshing behind thesis section 4.3): one session at
// a time (gmsh is a process-wide singleton), no config files, one thread so
// that meshes are the same byte for byte, and gmsh's std::string errors as
// rubble::RunError (the geometry is ours, so a gmsh failure is not the user's
// input but a failure of the generator run).

#include "meshing/ridge.h"
#include "rubble/common/error.h"
#include "rubble/common/format.h"

#include <gmsh.h>

#include <filesystem>

namespace rubble::meshing::detail {

class GmshSession {
public:
  GmshSession() {
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("General.Verbosity", 2);
    gmsh::option::setNumber("General.NumThreads", 1);
  }
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;
  ~GmshSession() { gmsh::finalize(); }
};

template <typename F>
void gmsh_call(const char* what, F&& f) {
  try {
    f();
  } catch (const std::string& e) {
    throw RunError(cat("ridge generator: gmsh could not ", what, ": ", e));
  }
}

/// Writes the current model's mesh as gmsh 4.1 ASCII.
inline void write_msh(const std::filesystem::path& out) {
  gmsh::option::setNumber("Mesh.MshFileVersion", 4.1);
  gmsh::option::setNumber("Mesh.Binary", 0);
  gmsh::option::setNumber("Mesh.SaveAll", 0);
  gmsh_call("write the mesh", [&] { gmsh::write(out.string()); });
  if (!std::filesystem::exists(out))
    throw InputError(cat(out.string(), ": gmsh could not write the mesh"));
}

/// What meshing the geometry found: one entry per physical group kind.
struct MeshedGroups {
  std::vector<int> body_tags; ///< gmsh entity of every block, then layer sections / sheet
  std::int32_t bond_pairs = 0, short_pairs = 0;
  double bond_length = 0, short_length = 0;
};

/// Builds the 2D keel in gmsh (OpenCASCADE, boolean fragments with
/// Geometry.ToleranceBoolean = spec.tolerance), names the groups, meshes it
/// and writes `out`.
MeshedGroups mesh_keel(const Keel2D& keel, const RidgeSpec& spec, const std::filesystem::path& out);
/// Tet-meshes every block's box in a gmsh model of its own, assembles the
/// basin from discrete entities (blocks turned and moved into place, the
/// sheet with its top face) and writes `out`.
MeshedGroups mesh_basin(const Basin3D& basin, const RidgeSpec& spec,
                        const std::filesystem::path& out);

} // namespace rubble::meshing::detail
