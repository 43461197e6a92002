#pragma once
// Mesh checks and quality statistics.
//
// Quality measures are 1 for the ideal cell and grow as it degrades:
// aspect ratio = R / (2 r) for triangles and R / (3 r) for tetrahedra
// (circumradius over inradius, normalised). The angle measure is the
// smallest interior angle of a triangle, the smallest dihedral angle of a
// tetrahedron.

#include "rubble/mesh/Mesh.h"

#include <array>
#include <string>

namespace rubble::mesh {

struct QualityStats {
  double min_angle_deg = 0; ///< smallest angle over all cells [deg]
  std::int32_t min_angle_cell = -1;
  double max_aspect = 0; ///< worst aspect ratio [-]
  std::int32_t max_aspect_cell = -1;
  double mean_aspect = 0;
  double min_edge = 0, max_edge = 0; ///< [m]
  double total_measure = 0;          ///< area [m^2] in 2D (per metre: m^2/m), volume [m^3] in 3D
  std::array<double, 3> box_min{}, box_max{}; ///< bounding box [m]
};

/// Signed area (2D) or volume (3D) of a cell from its corner nodes.
double cell_measure(const Mesh& mesh, std::int32_t cell);
/// Smallest angle [deg] and aspect ratio of a cell.
std::pair<double, double> cell_quality(const Mesh& mesh, std::int32_t cell);

QualityStats quality(const Mesh& mesh);

/// Throws rubble::InputError listing (up to 10) inverted or degenerate cells
/// with their ids and corner coordinates. `where` prefixes the message.
void check_cells(const Mesh& mesh, const std::string& where);

/// Throws rubble::InputError when the paired nodes of a bond facet are
/// farther apart than `tolerance` [m], naming the facet, bodies and points.
void check_bond_facets(const Mesh& mesh, double tolerance, const std::string& where);

} // namespace rubble::mesh
