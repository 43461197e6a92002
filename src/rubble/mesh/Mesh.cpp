#include "rubble/mesh/Mesh.h"

#include "rubble/common/format.h"

#include <stdexcept>

namespace rubble::mesh {

Mesh::Mesh(int gdim, CellType type, std::vector<double> x, graph::AdjacencyList<std::int32_t> cells,
           std::vector<std::int32_t> cell_body, std::vector<std::int32_t> body_material,
           std::vector<std::string> material_names)
    : _gdim(gdim), _type(type), _x(std::move(x)), _cells(std::move(cells)),
      _cell_body(std::move(cell_body)), _body_material(std::move(body_material)),
      _material_names(std::move(material_names)) {
  if (gdim != tdim(type))
    throw std::invalid_argument(cat("Mesh: ", to_string(type), " cells in ", gdim, "D"));
  if (_x.size() % 3 != 0) throw std::invalid_argument("Mesh: coordinates are not 3 per node");
  if (_cell_body.size() != static_cast<std::size_t>(_cells.num_nodes()))
    throw std::invalid_argument("Mesh: one body id per cell is required");
  const std::int32_t nn = num_nodes();
  for (std::int32_t c = 0; c < _cells.num_nodes(); ++c) {
    if (_cells.num_links(c) != mesh::num_nodes(type))
      throw std::invalid_argument(cat("Mesh: cell ", c, " has ", _cells.num_links(c), " nodes"));
    for (auto n : _cells.links(c))
      if (n < 0 || n >= nn)
        throw std::invalid_argument(cat("Mesh: cell ", c, " node out of range"));
    if (_cell_body[c] < 0 || _cell_body[c] >= num_bodies())
      throw std::invalid_argument(cat("Mesh: cell ", c, " body id out of range"));
  }
  for (auto m : _body_material)
    if (m < 0 || m >= static_cast<std::int32_t>(_material_names.size()))
      throw std::invalid_argument("Mesh: body material id out of range");
  // Every node belongs to exactly one body.
  std::vector<std::int32_t> nb(static_cast<std::size_t>(nn), -1);
  for (std::int32_t c = 0; c < _cells.num_nodes(); ++c)
    for (auto n : _cells.links(c)) {
      if (nb[n] >= 0 && nb[n] != _cell_body[c])
        throw std::invalid_argument(cat("Mesh: node ", n, " is shared by bodies ", nb[n], " and ",
                                        _cell_body[c], " (bodies must own their nodes)"));
      nb[n] = _cell_body[c];
    }
}

std::vector<std::int32_t> Mesh::node_body() const {
  std::vector<std::int32_t> nb(static_cast<std::size_t>(num_nodes()), -1);
  for (std::int32_t c = 0; c < num_cells(); ++c)
    for (auto n : _cells.links(c)) nb[n] = _cell_body[c];
  return nb;
}

graph::AdjacencyList<std::int32_t> Mesh::node_cells() const {
  return graph::transpose(_cells, num_nodes());
}

const BoundaryGroup* Mesh::find_boundary(const std::string& name) const {
  for (const auto& b : _boundaries)
    if (b.name == name) return &b;
  return nullptr;
}

std::vector<std::int32_t> Mesh::facet_node_ids(CellFacet f) const {
  const auto local = facet_nodes(_type, f.local);
  const auto cn = _cells.links(f.cell);
  std::vector<std::int32_t> ids;
  ids.reserve(local.size());
  for (int i : local) ids.push_back(cn[i]);
  return ids;
}

} // namespace rubble::mesh
