#pragma once
// The 3D run driver's parts (run3d.cpp): the checkpoint layout, the loads
// recorded as means over each record interval, and the VTK frames.

#include "rubble/dem3d/model3d.h"
#include "rubble/io/checkpoint.h"
#include "rubble/io/vtk.h"
#include "rubble/mesh/Mesh.h"
#include "rubble/scene/Scene.h"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace rubble::solve {
class IndentorGauge3D;
}

namespace rubble::solve::detail {

/// The checkpoint layout of a 3D run (its own datasets beside the 2D ones'
/// names; docs/output.md): the model's state, without the driver's.
inline constexpr std::int64_t checkpoint_format3d = 4;
io::Checkpoint to_checkpoint3d(const dem3d::Model3D::Snapshot& s);
/// rubble::InputError (naming `file`) for a malformed dataset.
dem3d::Model3D::Snapshot from_checkpoint3d(const io::Checkpoint& c,
                                           const std::filesystem::path& file);
/// rubble::InputError unless `c` is a 3D checkpoint of this build's format.
void check_format3d(const io::Checkpoint& c, const std::filesystem::path& file);

/// The loads the history records: each plane's force and moment (about its
/// point), then each prescribed or fixed material's force on its blocks
/// (the blocks' loads on them), as means over the record interval: the
/// steps' trapezoid impulses over the interval's time, so that the
/// momentum balance of a record holds exactly; the current values at a
/// record without steps since the last.
class Loads3D {
public:
  Loads3D(const dem3d::Model3D& model, const scene::Dem3DSpec& spec);
  /// The columns' names with their units, in the order of means().
  const std::vector<std::string>& names() const { return _names; }
  bool empty() const { return _names.empty(); }
  /// Where a plane's columns (force x, y, z, moment x, y, z) and a
  /// material's (force x, y, z) start among names(); a material without
  /// columns (a free one) has none (npos).
  std::size_t plane_column(std::int32_t plane) const { return 6 * static_cast<std::size_t>(plane); }
  std::size_t material_column(std::int32_t material) const;
  /// After the model's step of h [s]: the step's impulse.
  void add_step(const dem3d::Model3D& model, double h);
  /// The means since the last clear() (computed: call once per record).
  const std::vector<double>& means(const dem3d::Model3D& model);
  /// The last means() (the columns that derive from them in the same row).
  const std::vector<double>& last_means() const { return _means; }
  /// A new record interval.
  void clear();
  /// The interval's impulses and time (checkpoints), and their restoring
  /// with the restored state's loads as the last step's.
  const std::vector<double>& impulse() const { return _impulse; }
  double impulse_time() const { return _time; }
  void restore(const dem3d::Model3D& model, std::vector<double> impulse, double time);

private:
  void now(const dem3d::Model3D& model, std::vector<double>& out) const;
  std::vector<std::int32_t> _materials; // those with columns, in the scene's order
  std::vector<std::string> _names;
  std::vector<double> _impulse, _prev, _cur, _means;
  double _time = 0;
};

/// The VTK frames of a 3D run: the tetrahedra at their current positions
/// with body and material ids, displacement and velocity (rubble.pvd), with
/// the indentor the test's displacement and its ratio R to the indentor's
/// (Fig. 4.4) per block; the planes and plates as polygons of their own
/// series (planes.pvd): plates by their outline and hole, infinite planes as
/// squares reaching past the blocks' initial box by half its largest
/// extent.
class Frames3D {
public:
  /// frames: those written so far (a resumed run's, from its checkpoint).
  Frames3D(const dem3d::Model3D& model, const scene::Dem3DSpec& spec,
           const std::filesystem::path& dir, bool resume, std::int64_t frames);
  /// gauge: the indentor's, or nullptr.
  void write(const dem3d::Model3D& model, const IndentorGauge3D* gauge);
  std::int64_t written() const { return _frames; }

private:
  void write_planes(const dem3d::Model3D& model);
  std::filesystem::path _dir;
  std::int64_t _frames = 0;
  mesh::Mesh _mesh;
  io::PvdSeries _series;
  std::optional<io::PvdSeries> _plane_series;
  dem3d::Vec3 _box_centre{};
  double _box_half = 1;
  std::vector<double> _outline, _hole, _plane_points;
  std::vector<std::int64_t> _plane_offsets;
  std::vector<std::pair<std::string, std::vector<std::int32_t>>> _plane_ints;
  std::vector<double> _node_velocity, _body_ratio, _cell_ratio, _cell_displacement;
};

} // namespace rubble::solve::detail
