#include "rubble/scene/build.h"

#include "meshing/ridge.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/io/fs.h"
#include "rubble/mesh/builtin.h"
#include "rubble/mesh/gmsh_io.h"
#include "rubble/mesh/quality.h"
#include "rubble/mesh/reorder.h"

#include <fstream>
#include <unistd.h>

namespace rubble::scene {

mesh::Mesh build_mesh(const Scene& s, const std::filesystem::path& run_dir, GeneratedKeel* keel,
                      std::string* numbering) {
  std::filesystem::path file = s.mesh.file;
  mesh::Mesh m;
  if (s.ridge) {
    const auto dir = run_dir.empty() ? std::filesystem::temp_directory_path() : run_dir;
    std::filesystem::create_directories(dir);
    file = run_dir.empty() ? dir / cat("rubble_keel_", s.name, "_", s.ridge->seed, ".msh")
                           : dir / "keel.msh";
    meshing::RidgeResult r = meshing::generate_ridge(*s.ridge, file);
    if (keel) *keel = {r.report.porosity, r.report.blocks, meshing::describe(r.report)};
    m = std::move(r.mesh);
  } else {
    if (s.mesh.builtin) {
      // Builtin scripts are written out so that gmsh reads a real file and the
      // run directory records the geometry it used.
      // Without a run directory (--estimate, tests) the file is this
      // process's own: another one writing the same name in /tmp while
      // gmsh read it gave gmsh an empty script.
      const auto dir = run_dir.empty() ? std::filesystem::temp_directory_path() : run_dir;
      std::filesystem::create_directories(dir);
      file = run_dir.empty()
                 ? dir / cat("rubble_", ::getpid(), "_", s.mesh.file.filename().string())
                 : dir / s.mesh.file.filename();
      io::write_file_atomic(file, *mesh::builtin_geo(s.mesh.file.string()));
    }
    const io::RemoveOnExit own_copy(s.mesh.builtin && run_dir.empty() ? file
                                                                      : std::filesystem::path());
    m = file.extension() == ".geo"
            ? mesh::mesh_geo(file, {s.mesh.element_size, s.mesh.order},
                             run_dir.empty() ? std::filesystem::path() : run_dir / "mesh.msh")
            : mesh::read_gmsh(file);
  }
  const std::string where = file.string();
  if (m.gdim() != s.dimension)
    throw InputError(cat(s.source, ": key 'scene.dimension' = ", s.dimension, " but the mesh ",
                         where, " is ", m.gdim(), "D"));
  // Nodes and cells along a space-filling curve (cache locality, issue 8);
  // bodies keep their ids. Boundary groups and bond facets are renumbered
  // with them, so the checks below see the mesh the model will use.
  // "auto" only where the input's numbering is poor (mesh/reorder.h).
  const bool reorder =
      s.mesh.numbering == "hilbert" || (s.mesh.numbering == "auto" && mesh::numbering_is_poor(m));
  if (reorder) mesh::hilbert_reorder(m);
  if (numbering) *numbering = reorder ? "hilbert" : "input";
  mesh::check_cells(m, where);
  mesh::check_bond_facets(m, s.mesh.bond_tolerance, where);
  for (const auto& name : m.material_names())
    if (s.dem3d ? !s.dem3d->materials.count(name) : !s.materials.count(name))
      throw InputError(cat(s.source, ": the mesh ", where, " has blocks of material '", name,
                           "' (physical group 'block:", name, "') but the scene has no [materials.",
                           name, "]"));
  return m;
}

} // namespace rubble::scene
