#pragma once
// The mesh of a rubble scene: blocks (bodies) of cells, each body owning its
// own nodes, so the mesh is discontinuous between bodies from the start
// (docs/architecture.md, decision 1). Faces that two bodies share in the
// conforming mesh they came from are kept as bond facets, which pair the
// coincident nodes of the two sides: that is where freeze bonds may sit.
//
// Data are flat (dolfinx style): coordinates are 3 doubles per node even in
// 2D, cells are CSR, and every per-cell or per-facet property is an array
// indexed by cell or facet id.

#include "rubble/graph/AdjacencyList.h"
#include "rubble/mesh/cell_types.h"

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace rubble::mesh {

/// A facet of a cell: cell id and local facet number.
struct CellFacet {
  std::int32_t cell;
  std::int8_t local;
  bool operator==(const CellFacet&) const = default;
};

/// A named group of boundary facets (a physical group "boundary:NAME").
struct BoundaryGroup {
  std::string name;
  std::vector<CellFacet> facets;
};

/// Facets shared by two bodies, where a freeze bond may sit. Facet k joins
/// side a (cell cell_a[k], the body with the smaller id) to side b; node
/// nodes_a[k * n + i] coincides with nodes_b[k * n + i], n = nodes per facet.
struct BondFacets {
  std::vector<CellFacet> side_a;
  std::vector<CellFacet> side_b;
  std::vector<std::int32_t> nodes_a;
  std::vector<std::int32_t> nodes_b;
  /// Interface group of each facet, an index into Mesh::interface_names.
  std::vector<std::int32_t> interface_id;
  std::size_t size() const { return side_a.size(); }
};

class Mesh {
public:
  Mesh() = default;

  /// Builds a mesh and checks its invariants (throws std::invalid_argument).
  Mesh(int gdim, CellType type, std::vector<double> x, graph::AdjacencyList<std::int32_t> cells,
       std::vector<std::int32_t> cell_body, std::vector<std::int32_t> body_material,
       std::vector<std::string> material_names);

  int gdim() const { return _gdim; }
  CellType cell_type() const { return _type; }
  std::int32_t num_nodes() const { return static_cast<std::int32_t>(_x.size() / 3); }
  std::int32_t num_cells() const { return _cells.num_nodes(); }
  std::int32_t num_bodies() const { return static_cast<std::int32_t>(_body_material.size()); }

  /// Node coordinates, 3 per node (z = 0 in 2D).
  std::span<const double> x() const { return _x; }
  std::span<double> x() { return _x; }
  std::array<double, 3> point(std::int32_t node) const {
    return {_x[3 * node], _x[3 * node + 1], _x[3 * node + 2]};
  }
  const graph::AdjacencyList<std::int32_t>& cells() const { return _cells; }
  std::span<const std::int32_t> cell_body() const { return _cell_body; }
  std::span<const std::int32_t> body_material() const { return _body_material; }
  const std::vector<std::string>& material_names() const { return _material_names; }

  /// The body of each node (every node belongs to exactly one body).
  std::vector<std::int32_t> node_body() const;
  /// Cells of each node.
  graph::AdjacencyList<std::int32_t> node_cells() const;

  std::vector<BoundaryGroup>& boundaries() { return _boundaries; }
  const std::vector<BoundaryGroup>& boundaries() const { return _boundaries; }
  const BoundaryGroup* find_boundary(const std::string& name) const;

  BondFacets& bonds() { return _bonds; }
  const BondFacets& bonds() const { return _bonds; }
  std::vector<std::string>& interface_names() { return _interface_names; }
  const std::vector<std::string>& interface_names() const { return _interface_names; }

  /// Global node ids of facet f of cell c.
  std::vector<std::int32_t> facet_node_ids(CellFacet f) const;

private:
  int _gdim = 2;
  CellType _type = CellType::tri3;
  std::vector<double> _x;
  graph::AdjacencyList<std::int32_t> _cells;
  std::vector<std::int32_t> _cell_body;
  std::vector<std::int32_t> _body_material;
  std::vector<std::string> _material_names;
  std::vector<BoundaryGroup> _boundaries;
  BondFacets _bonds;
  std::vector<std::string> _interface_names;
};

} // namespace rubble::mesh
