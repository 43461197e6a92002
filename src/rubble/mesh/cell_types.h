#pragma once
// Cell types and their local facet numbering.
//
// tri3 and tri6 follow gmsh's node order (corners counter-clockwise, then the
// mid-edge nodes of edges 0-1, 1-2, 2-0). tet4 corners are ordered so that
// (x1-x0, x2-x0, x3-x0) has positive determinant. The facets of each cell are
// listed so that their outward normal follows the right-hand rule.

#include <array>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string_view>

namespace rubble::mesh {

enum class CellType : std::uint8_t { tri3, tri6, tet4 };

constexpr int num_nodes(CellType t) {
  switch (t) {
  case CellType::tri3:
    return 3;
  case CellType::tri6:
    return 6;
  case CellType::tet4:
    return 4;
  }
  return 0;
}
/// Number of corner (vertex) nodes: the ones the geometry is defined by.
constexpr int num_corners(CellType t) {
  return t == CellType::tet4 ? 4 : 3;
}
constexpr int tdim(CellType t) {
  return t == CellType::tet4 ? 3 : 2;
}
constexpr int num_facets(CellType t) {
  return t == CellType::tet4 ? 4 : 3;
}
/// Nodes on one facet (edges of tri6 carry their mid node).
constexpr int num_facet_nodes(CellType t) {
  return t == CellType::tri3 ? 2 : 3;
}

constexpr std::string_view to_string(CellType t) {
  switch (t) {
  case CellType::tri3:
    return "tri3";
  case CellType::tri6:
    return "tri6";
  case CellType::tet4:
    return "tet4";
  }
  return "?";
}

/// Local node indices of facet f. The first num_corners of the facet are its
/// corners; for tri6 the third is the mid-edge node.
inline std::span<const int> facet_nodes(CellType t, int f) {
  static constexpr int tri3[3][3] = {{0, 1, -1}, {1, 2, -1}, {2, 0, -1}};
  static constexpr int tri6[3][3] = {{0, 1, 3}, {1, 2, 4}, {2, 0, 5}};
  // Face opposite vertex k is facet k, outward oriented for a positive tet.
  static constexpr int tet4[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  switch (t) {
  case CellType::tri3:
    return {tri3[f], 2};
  case CellType::tri6:
    return {tri6[f], 3};
  case CellType::tet4:
    return {tet4[f], 3};
  }
  throw std::logic_error("facet_nodes: unknown cell type");
}

/// Corners of a facet (2 for an edge, 3 for a triangular face).
constexpr int num_facet_corners(CellType t) {
  return t == CellType::tet4 ? 3 : 2;
}

} // namespace rubble::mesh
