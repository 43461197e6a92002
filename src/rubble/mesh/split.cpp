#include "rubble/mesh/split.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"

#include <algorithm>
#include <map>

namespace rubble::mesh {
namespace {

using FacetKey = std::array<std::int32_t, 3>;

FacetKey make_key(std::span<const std::int32_t> corners) {
  // Two or three corners, sorted by hand (a sorting network).
  FacetKey k{corners[0], corners[1], corners.size() > 2 ? corners[2] : -1};
  if (k[0] > k[1]) std::swap(k[0], k[1]);
  if (corners.size() > 2) {
    if (k[1] > k[2]) std::swap(k[1], k[2]);
    if (k[0] > k[1]) std::swap(k[0], k[1]);
  }
  return k;
}

std::string describe(const ConformingMesh& in, std::span<const std::int32_t> corners) {
  std::string s;
  for (auto n : corners)
    s += cat(s.empty() ? "" : ", ", "(", in.x[3 * n], ", ", in.x[3 * n + 1],
             in.gdim == 3 ? cat(", ", in.x[3 * n + 2]) : std::string(), ")");
  return s;
}

} // namespace

Mesh split_by_body(const ConformingMesh& in) {
  const int nper = num_nodes(in.type);
  const std::int32_t ncells = static_cast<std::int32_t>(in.cells.size() / nper);
  const std::int32_t nold = static_cast<std::int32_t>(in.x.size() / 3);

  // New ids: one per (old node, body), numbered in order of first use.
  std::vector<std::vector<std::pair<std::int32_t, std::int32_t>>> copies(nold);
  std::vector<double> x;
  std::vector<std::int32_t> cells(in.cells.size());
  auto new_id = [&](std::int32_t old, std::int32_t body) {
    for (auto [b, id] : copies[old])
      if (b == body) return id;
    const std::int32_t id = static_cast<std::int32_t>(x.size() / 3);
    x.insert(x.end(), in.x.begin() + 3 * old, in.x.begin() + 3 * old + 3);
    copies[old].emplace_back(body, id);
    return id;
  };
  auto find_id = [&](std::int32_t old, std::int32_t body) {
    for (auto [b, id] : copies[old])
      if (b == body) return id;
    return -1;
  };
  for (std::int32_t c = 0; c < ncells; ++c)
    for (int i = 0; i < nper; ++i) {
      const auto old = in.cells[c * nper + i];
      if (old < 0 || old >= nold)
        throw InputError(cat("cell ", c, ": node ", old, " does not exist"));
      cells[c * nper + i] = new_id(old, in.cell_body[c]);
    }

  // Facets of all cells keyed by their sorted corner nodes (old numbering).
  const int nf = num_facets(in.type);
  const int nfc = num_facet_corners(in.type);
  std::map<FacetKey, std::vector<CellFacet>> facets;
  for (std::int32_t c = 0; c < ncells; ++c)
    for (int f = 0; f < nf; ++f) {
      const auto local = facet_nodes(in.type, f);
      std::array<std::int32_t, 3> corners{};
      for (int i = 0; i < nfc; ++i) corners[i] = in.cells[c * nper + local[i]];
      facets[make_key({corners.data(), static_cast<std::size_t>(nfc)})].push_back(
          {c, static_cast<std::int8_t>(f)});
    }

  Mesh out(in.gdim, in.type, std::move(x),
           graph::AdjacencyList<std::int32_t>::uniform(std::move(cells), nper), in.cell_body,
           in.body_material, in.material_names);

  auto lookup = [&](const std::string& what,
                    std::span<const std::int32_t> corners) -> const std::vector<CellFacet>& {
    for (auto n : corners)
      if (n < 0 || n >= nold) throw InputError(cat(what, ": node ", n, " does not exist"));
    auto it = facets.find(make_key(corners));
    if (it == facets.end())
      throw InputError(
          cat(what, ": the facet at ", describe(in, corners), " is not a facet of any cell"));
    return it->second;
  };

  for (const auto& [name, list] : in.boundaries) {
    BoundaryGroup g{name, {}};
    for (std::size_t k = 0; k + nfc <= list.size(); k += nfc) {
      const auto& occ = lookup(cat("boundary '", name, "'"), {list.data() + k, std::size_t(nfc)});
      g.facets.insert(g.facets.end(), occ.begin(), occ.end());
    }
    out.boundaries().push_back(std::move(g));
  }

  // Interface names: "default" first, then the named groups.
  auto& names = out.interface_names();
  names.push_back("default");
  std::map<FacetKey, std::int32_t> facet_interface;
  for (const auto& [name, list] : in.interfaces) {
    const auto id = static_cast<std::int32_t>(names.size());
    names.push_back(name);
    for (std::size_t k = 0; k + nfc <= list.size(); k += nfc) {
      std::span<const std::int32_t> corners{list.data() + k, std::size_t(nfc)};
      const auto& occ = lookup(cat("bond interface '", name, "'"), corners);
      if (occ.size() != 2 || in.cell_body[occ[0].cell] == in.cell_body[occ[1].cell])
        throw InputError(cat("bond interface '", name, "': the facet at ", describe(in, corners),
                             " is not shared by two blocks"));
      facet_interface[make_key(corners)] = id;
    }
  }

  auto& bonds = out.bonds();
  for (const auto& [key, occ] : facets) {
    if (occ.size() > 2)
      throw InputError(cat("the mesh is not manifold: ", occ.size(), " cells share the facet at ",
                           describe(in, {key.data(), std::size_t(nfc)})));
    if (occ.size() != 2) continue;
    CellFacet a = occ[0], b = occ[1];
    const auto body_a = in.cell_body[a.cell], body_b = in.cell_body[b.cell];
    if (body_b < body_a) std::swap(a, b);
    // The facets are keyed by their corners: a second-order facet's
    // mid-side node must be a node of both cells too, or the two cells are
    // not joined along it (and a bond facet would have no partner for it).
    const auto facet_a = facet_nodes(in.type, a.local), facet_b = facet_nodes(in.type, b.local);
    for (int i : facet_a) {
      const auto old = in.cells[a.cell * nper + i];
      if (std::any_of(facet_b.begin(), facet_b.end(),
                      [&](int j) { return in.cells[b.cell * nper + j] == old; }))
        continue;
      std::vector<std::int32_t> others; // b's facet nodes that are not a's
      for (int j : facet_b) {
        const auto o = in.cells[b.cell * nper + j];
        if (std::none_of(facet_a.begin(), facet_a.end(),
                         [&](int k) { return in.cells[a.cell * nper + k] == o; }))
          others.push_back(o);
      }
      const std::string corners = describe(in, {key.data(), std::size_t(nfc)});
      if (body_a == body_b)
        throw InputError(cat("body ", body_a, ": cells ", a.cell, " and ", b.cell,
                             " share the corners ", corners, " but not the mid-side node at ",
                             describe(in, {&old, 1}), " (the other cell's is at ",
                             describe(in, others), "): the cells are not joined there"));
      auto it = facet_interface.find(key);
      throw InputError(cat("bond facet ", bonds.size(), " (interface '",
                           names[it == facet_interface.end() ? 0 : it->second], "', corners ",
                           corners, ") between bodies ", in.cell_body[a.cell], " and ",
                           in.cell_body[b.cell], ": the mid-side node at ", describe(in, {&old, 1}),
                           " of body ", in.cell_body[a.cell], " is not a node of body ",
                           in.cell_body[b.cell], "'s cell (its mid-side node there is at ",
                           describe(in, others),
                           "); the blocks must share the nodes of a bonded edge (mesh them as one "
                           "conforming mesh)"));
    }
    if (body_a == body_b) continue;
    const auto bb = in.cell_body[b.cell];
    for (int i : facet_a) {
      const auto old = in.cells[a.cell * nper + i];
      bonds.nodes_a.push_back(out.cells().links(a.cell)[i]);
      bonds.nodes_b.push_back(find_id(old, bb));
    }
    bonds.side_a.push_back(a);
    bonds.side_b.push_back(b);
    auto it = facet_interface.find(key);
    bonds.interface_id.push_back(it == facet_interface.end() ? 0 : it->second);
  }
  return out;
}

} // namespace rubble::mesh
