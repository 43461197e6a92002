#pragma once
// VTK output for ParaView: the mesh and its fields as XML unstructured grids
// (.vtu), the bond facets as a grid of their own, and the .pvd index that
// makes a time series of them. No thesis equation: these files show the
// state the mechanics of chapter 3 computes.
//
// Files are written with VTK's own vtkXMLUnstructuredGridWriter (binary
// appended data, zlib compressed, 64-bit headers) under a temporary name and
// renamed into place (io::AtomicFile), so that a .pvd never points at half a
// frame.
//
// Cell types: tri3 -> VTK_TRIANGLE, tri6 -> VTK_QUADRATIC_TRIANGLE, tet4 ->
// VTK_TETRA. rubble's node orders already are VTK's (tri6: corners
// counter-clockwise, then the mid nodes of edges 0-1, 1-2, 2-0; tet4: the
// fourth node on the side the right-hand normal of the first three points
// to), so connectivity is written as it is.

#include "rubble/mesh/Mesh.h"

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace rubble::io {

/// A named array to write: `components` values per point (or cell), flat,
/// point-major. The name ends with its unit in brackets ("stress [Pa]").
struct Field {
  std::string name;
  int components = 1;
  std::span<const double> values;
};

/// Writes the mesh in its current configuration: points at x_current (3 per
/// node), cell data `body_id` and `material_id`, point data `displacement
/// [m]` (x_current minus the mesh's reference coordinates) and `velocity
/// [m/s]` (3 per node, z = 0 in 2D), then the caller's point and cell
/// fields. Throws std::invalid_argument on sizes that do not match the mesh
/// or a bad or repeated field name, rubble::InputError when the file cannot
/// be written.
void write_vtu(const std::filesystem::path& path, const mesh::Mesh& mesh,
               std::span<const double> x_current, std::span<const double> velocity,
               std::span<const Field> point_fields = {}, std::span<const Field> cell_fields = {});

/// Writes the bond facets of the mesh as line cells (tri3: VTK_LINE, tri6:
/// VTK_QUADRATIC_EDGE, end nodes first) or triangle cells (tet4:
/// VTK_TRIANGLE). Every facet has points of its own, at the midpoints of its
/// side-a and side-b nodes, with point data `opening [m]` (side b minus side
/// a). Cell data: `bond_state` (the caller's code, one per facet),
/// `interface_id`, `damage [-]` (one per facet), then the caller's cell
/// fields. Errors as for write_vtu.
void write_bond_facets_vtu(const std::filesystem::path& path, const mesh::Mesh& mesh,
                           std::span<const double> x_current,
                           std::span<const std::int32_t> bond_state, std::span<const double> damage,
                           std::span<const Field> cell_fields = {});

/// Writes polygons (VTK_POLYGON cells): points 3 per point [m], polygon k
/// the points offsets[k] .. offsets[k + 1], with integer cell data (each
/// named array one value per polygon), e.g. the 3D DEM's planes and plates.
/// Errors as for write_vtu.
void write_polygons_vtu(const std::filesystem::path& path, std::span<const double> points,
                        std::span<const std::int64_t> offsets,
                        std::span<const std::pair<std::string, std::vector<std::int32_t>>> ints);

/// One data array of a grid read back, its values converted to double
/// (exact for the Int32 and Float64 arrays rubble writes).
struct VtuArray {
  std::string name;
  int components = 0;
  std::string type; ///< VTK's type name: "double", "int", ...
  std::vector<double> values;
};

/// An unstructured grid read back from a .vtu file.
struct VtuGrid {
  std::vector<double> x;                ///< 3 per point
  std::vector<std::uint8_t> cell_types; ///< VTK cell type per cell
  std::vector<std::int64_t> offsets;    ///< CSR, size num cells + 1
  std::vector<std::int64_t> connectivity;
  std::vector<VtuArray> point_arrays;
  std::vector<VtuArray> cell_arrays;

  std::int64_t num_points() const { return static_cast<std::int64_t>(x.size() / 3); }
  std::int64_t num_cells() const { return static_cast<std::int64_t>(cell_types.size()); }
  /// The array of that name, or nullptr.
  const VtuArray* point_array(std::string_view name) const;
  const VtuArray* cell_array(std::string_view name) const;
};

/// Reads a .vtu file with vtkXMLUnstructuredGridReader (for tests and
/// tools). Throws rubble::InputError naming the path when the file is
/// missing or VTK cannot read it.
VtuGrid read_vtu(const std::filesystem::path& path);

/// A ParaView time series: a .pvd index of (time, file) entries. The whole
/// index is rewritten through write_file_atomic at construction and after
/// every entry, so a killed run leaves a readable index of the frames it
/// finished.
class PvdSeries {
public:
  struct Entry {
    double time;
    std::filesystem::path file; ///< as written: relative to the .pvd's directory
  };

  /// Starts a new, empty series at `path` (replacing any old index).
  explicit PvdSeries(std::filesystem::path path);

  /// Reopens the series of a resumed run: keeps the first `keep` entries of
  /// `path` (the frames written before the checkpoint the run resumes from)
  /// and rewrites the index. Throws rubble::InputError
  /// when the file cannot be read, is not an index this class wrote, or
  /// lists fewer entries.
  static PvdSeries resume(std::filesystem::path path, std::size_t keep);

  /// Appends an entry and rewrites the index. A relative `file` is taken
  /// relative to the .pvd's directory; an absolute one is made so.
  void add(double time, const std::filesystem::path& file);

  const std::filesystem::path& path() const { return _path; }
  const std::vector<Entry>& entries() const { return _entries; }

private:
  PvdSeries(std::filesystem::path path, std::vector<Entry> entries);
  void write() const;

  std::filesystem::path _path;
  std::vector<Entry> _entries;
};

} // namespace rubble::io
