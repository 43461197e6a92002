#pragma once
// Splitting a conforming mesh into bodies that own their nodes.

#include "rubble/mesh/Mesh.h"

#include <map>

namespace rubble::mesh {

/// A conforming mesh as a mesh generator delivers it: nodes shared between
/// the cells of touching blocks, a body id per cell.
struct ConformingMesh {
  int gdim = 2;
  CellType type = CellType::tri3;
  std::vector<double> x;               ///< 3 per node
  std::vector<std::int32_t> cells;     ///< num_nodes(type) per cell
  std::vector<std::int32_t> cell_body; ///< body of each cell
  std::vector<std::int32_t> body_material;
  std::vector<std::string> material_names;
  /// Named boundary groups, each a list of facets given by their corner
  /// node ids (2 per edge in 2D, 3 per face in 3D), in conforming numbering.
  std::vector<std::pair<std::string, std::vector<std::int32_t>>> boundaries;
  /// Named bond interface groups, same form. Facets shared by two bodies
  /// that are in no group get the interface "default".
  std::vector<std::pair<std::string, std::vector<std::int32_t>>> interfaces;
};

/// Gives every body its own copy of the nodes it touches (new ids in order
/// of first use by the cells) and records every facet shared by two bodies
/// as a bond facet with its coincident node pairs. Throws rubble::InputError
/// when a boundary or interface facet is not a facet of any cell, or an
/// interface facet is not shared by two bodies.
Mesh split_by_body(const ConformingMesh& in);

} // namespace rubble::mesh
