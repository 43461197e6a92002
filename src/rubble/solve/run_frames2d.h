#pragma once
// The 2D run's VTK frames (internal to rubble::solve): rubble.pvd with a
// .vtu per frame (positions, velocities, contact forces, cell stresses,
// sleeping), and bonds.pvd with the bond facets' states when the scene has
// bonds. docs/output.md lists the fields.

#include "rubble/io/vtk.h"
#include "rubble/mesh/Mesh.h"
#include "rubble/solve/model2d.h"

#include <cstdint>
#include <filesystem>
#include <memory>

namespace rubble::solve::detail {

class FrameWriter2D {
public:
  /// The series in run directory `dir`. `frames` counts the frames written
  /// (the driver's state, kept in checkpoints). A resumed run keeps the
  /// first `frames` entries of the series and drops the rest; with `vtk`
  /// off, a resumed run's series still ends at its checkpoint and a new run
  /// writes none. rubble::InputError when a resumed run's series is missing
  /// although frames were written.
  FrameWriter2D(const std::filesystem::path& dir, bool vtk, bool bonds, bool resume,
                std::int64_t& frames);

  /// Writes the model's state at time `t` as the next frame (nothing when
  /// frames are off).
  void write(double t, const mesh::Mesh& mesh, const Model2D& model);

private:
  std::filesystem::path _dir;
  std::unique_ptr<io::PvdSeries> _pvd, _bonds_pvd;
  std::int64_t& _frames;
};

} // namespace rubble::solve::detail
