// generate_ridge: placement, checks, meshing, and the checks of the mesh
// against the geometry (every contact longer than the minimum bond length is
// a conforming bond between the right two bodies, block areas or volumes are
// those placed, no shared facet is left without a named interface).
#include "meshing/ridge.h"

#include "meshing/ridge_gmsh.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/mesh/gmsh_io.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

namespace rubble::meshing {
namespace {

std::vector<std::int32_t> bodies_from_tags(const std::vector<int>& tags) {
  // The importer numbers bodies by entity tag (mesh/gmsh_io.h).
  std::vector<int> sorted = tags;
  std::sort(sorted.begin(), sorted.end());
  std::vector<std::int32_t> body(tags.size());
  for (std::size_t i = 0; i < tags.size(); ++i)
    body[i] = static_cast<std::int32_t>(std::lower_bound(sorted.begin(), sorted.end(), tags[i]) -
                                        sorted.begin());
  return body;
}

std::int32_t interface_id(const mesh::Mesh& m, const std::string& name) {
  const auto& n = m.interface_names();
  const auto it = std::find(n.begin(), n.end(), name);
  return it == n.end() ? -1 : static_cast<std::int32_t>(it - n.begin());
}

double material_measure(const mesh::Mesh& m, const std::string& material) {
  const auto& names = m.material_names();
  const auto it = std::find(names.begin(), names.end(), material);
  if (it == names.end()) return 0;
  const auto id = static_cast<std::int32_t>(it - names.begin());
  double total = 0;
  for (std::int32_t c = 0; c < m.num_cells(); ++c)
    if (m.body_material()[m.cell_body()[c]] == id) total += mesh::cell_measure(m, c);
  return total;
}

RidgeResult finish_2d(const RidgeSpec& s, const Keel2D& keel, const KeelCheck& check,
                      const detail::MeshedGroups& groups, const std::filesystem::path& out) {
  RidgeResult r;
  r.mesh = mesh::read_gmsh(out);
  r.body_of = bodies_from_tags(groups.body_tags);
  const auto& m = r.mesh;
  mesh::check_bond_facets(m, s.tolerance, out.string());

  // Bond length per body pair and interface, from the mesh.
  const auto& b = m.bonds();
  const std::int32_t freeze = interface_id(m, "freeze"), unnamed = interface_id(m, "default");
  std::map<std::pair<std::int32_t, std::int32_t>, double> mesh_bond;
  for (std::size_t f = 0; f < b.size(); ++f) {
    if (b.interface_id[f] == unnamed)
      throw RunError(cat("ridge generator: ", out.string(), ": bond facet ", f,
                         " is in no named interface (every shared curve must be grouped)"));
    const auto p = m.point(b.nodes_a[2 * f]), q = m.point(b.nodes_a[2 * f + 1]);
    const double len = std::hypot(p[0] - q[0], p[1] - q[1]);
    if (b.interface_id[f] == freeze) {
      mesh_bond[{m.cell_body()[b.side_a[f].cell], m.cell_body()[b.side_b[f].cell]}] += len;
      r.report.bond_length += len;
      ++r.report.bond_facets;
    }
  }
  // Every contact the CGAL check found longer than the minimum bond length
  // (with a margin for the tolerance) is a freeze bond of that length between
  // the same two bodies.
  const std::int32_t nb = keel.num_blocks();
  for (const auto& c : check.contacts) {
    if (c.a >= nb) continue; // the cuts of the layer
    if (c.length < s.min_bond_length + 4 * s.tolerance) {
      if (c.length < s.min_bond_length - 4 * s.tolerance) ++r.report.short_contacts;
      continue;
    }
    auto ba = r.body_of[c.a], bb = r.body_of[c.b];
    if (bb < ba) std::swap(ba, bb);
    const auto it = mesh_bond.find({ba, bb});
    const double got = it == mesh_bond.end() ? 0.0 : it->second;
    if (std::abs(got - c.length) > 4 * s.tolerance)
      throw RunError(cat("ridge generator: the contact of ", c.a < nb ? "block " : "layer section ",
                         c.a, " and ", c.b < nb ? "block " : "layer section ",
                         c.b < nb ? c.b : c.b - nb, " (", c.length,
                         " m) is not a conforming bond in the mesh (", got,
                         " m of bond facets between bodies ", ba, " and ", bb, ")"));
  }
  // And the other way: every freeze bond of the mesh is such a contact (the
  // fuzzy fragments glued nothing that the check does not call touching).
  std::map<std::pair<std::int32_t, std::int32_t>, double> contact_of;
  for (const auto& c : check.contacts) {
    auto ba = r.body_of[c.a], bb = r.body_of[c.b];
    if (bb < ba) std::swap(ba, bb);
    contact_of[{ba, bb}] = c.length;
  }
  for (const auto& [pair, len] : mesh_bond) {
    const auto it = contact_of.find(pair);
    if (it == contact_of.end() || std::abs(it->second - len) > 4 * s.tolerance)
      throw RunError(cat("ridge generator: bodies ", pair.first, " and ", pair.second, " share ",
                         len, " m of freeze-bond facets in the mesh, but touch along ",
                         it == contact_of.end() ? 0.0 : it->second, " m in the geometry"));
  }
  // The mesh holds the blocks placed: same area, up to the vertices the
  // fuzzy fragments may have moved by up to the tolerance.
  const double area = material_measure(m, "ice");
  double perimeter = 0;
  for (std::int32_t i = 0; i < nb; ++i)
    for (int k = 0; k < 4; ++k) {
      const double* p = keel.blocks.data() + 8 * i;
      perimeter +=
          std::hypot(p[2 * ((k + 1) % 4)] - p[2 * k], p[2 * ((k + 1) % 4) + 1] - p[2 * k + 1]);
    }
  if (std::abs(area - keel.block_area) > s.tolerance * perimeter + 1e-9 * keel.block_area)
    throw RunError(cat("ridge generator: the mesh's block area ", area, " m^2 differs from the ",
                       "placed block area ", keel.block_area, " m^2"));
  r.report.dimension = 2;
  r.report.blocks = nb;
  r.report.porosity = keel.porosity;
  r.report.target = s.porosity;
  r.report.bonds = groups.bond_pairs;
  r.report.point_contacts = check.point_contacts;
  r.report.max_overlap = check.max_overlap;
  r.report.attempts = keel.attempts;
  r.report.quality = mesh::quality(m);
  return r;
}

} // namespace

RidgeResult generate_ridge(const RidgeSpec& s, const std::filesystem::path& out) {
  validate(s);
  if (out.empty()) throw InputError("ridge generator: no output file given");
  if (s.dimension == 2) {
    Keel2D keel = deposit_keel(s);
    KeelCheck check = check_keel(keel, s);
    const auto attached = attached_blocks(keel, check, s);
    const auto unattached =
        static_cast<std::int32_t>(std::count(attached.begin(), attached.end(), 0));
    const double porosity_deposited = keel.porosity;
    if (s.remove_unattached && unattached > 0) {
      keel = keep_blocks(keel, attached);
      check = check_keel(keel, s);
    }
    if (check.max_overlap > s.tolerance) {
      const auto nb = keel.num_blocks();
      throw RunError(cat("ridge generator: bodies ", check.overlap_a, " and ",
                         check.overlap_b < nb ? check.overlap_b : check.overlap_b - nb,
                         check.overlap_b < nb ? "" : " (layer section)", " overlap by ",
                         check.max_overlap, " m (ridge.tolerance = ", s.tolerance, " m)"));
    }
    // The rubble under the indentor: joined to the fixed layer, or hanging
    // from the indentor's section alone (refused with ridge.anchor = "fixed").
    std::int32_t section_blocks = -1, section_attached = -1;
    if (const auto under = indentor_section(keel.layer.size() / 8); under >= 0) {
      const auto nb = keel.num_blocks(), section = nb + under;
      RidgeSpec fixed = s;
      fixed.anchor_fixed = true;
      const auto joined = attached_blocks(keel, check, fixed);
      std::vector<std::uint8_t> on_section(static_cast<std::size_t>(nb), 0);
      for (const auto& c : check.contacts)
        if (c.length >= s.min_bond_length && (c.a == section || c.b == section)) {
          const auto o = c.a == section ? c.b : c.a;
          if (o < nb) on_section[o] = 1; // not the cut to a fixed section
        }
      section_blocks = section_attached = 0;
      for (std::int32_t i = 0; i < nb; ++i) {
        section_blocks += on_section[i];
        section_attached += on_section[i] && joined[i];
      }
      if (s.anchor_fixed && section_attached == 0)
        throw InputError(cat(
            "ridge generator: none of the ", section_blocks,
            " blocks bonded to the indentor's section is joined to the fixed layer by freeze "
            "bonds (ridge.anchor = \"fixed\", seed ",
            s.seed,
            "): a punch-through of this keel meets no bonded rubble; choose another ridge.seed"));
    }
    const auto groups = detail::mesh_keel(keel, s, out);
    RidgeResult r = finish_2d(s, keel, check, groups, out);
    r.report.section_blocks = section_blocks;
    r.report.section_blocks_attached = section_attached;
    r.report.unattached = unattached;
    r.report.unattached_removed = s.remove_unattached && unattached > 0;
    r.report.porosity_before_removal = porosity_deposited;
    return r;
  }
  const Basin3D basin = place_basin(s);
  const double gap = basin_min_gap(basin, s.tolerance);
  if (gap < s.tolerance)
    throw RunError(cat("ridge generator: two blocks of the basin are ", gap,
                       " m apart, less than ridge.tolerance = ", s.tolerance, " m"));
  const auto groups = detail::mesh_basin(basin, s, out);
  RidgeResult r;
  r.mesh = mesh::read_gmsh(out);
  r.body_of = bodies_from_tags(groups.body_tags);
  const double volume = material_measure(r.mesh, "ice");
  if (std::abs(volume - basin.block_volume) > 1e-9 * basin.block_volume)
    throw RunError(cat("ridge generator: the mesh's block volume ", volume,
                       " m^3 differs from the placed block volume ", basin.block_volume, " m^3"));
  if (r.mesh.bonds().size() != 0)
    throw RunError("ridge generator: blocks of the basin share faces (they must not touch)");
  r.report.dimension = 3;
  r.report.blocks = basin.num_blocks();
  r.report.porosity = basin.porosity;
  r.report.target = s.porosity;
  r.report.max_overlap = std::max(0.0, -gap);
  r.report.attempts = basin.attempts;
  r.report.quality = mesh::quality(r.mesh);
  return r;
}

std::string describe(const RidgeReport& r) {
  std::ostringstream o;
  const auto& q = r.quality;
  o << "  blocks           " << r.blocks << " (" << r.attempts << " drawn)\n"
    << "  porosity         " << fmt_g(r.porosity, 4);
  if (r.target) o << " (target " << fmt_g(*r.target, 4) << ")";
  o << "\n";
  if (r.dimension == 2) {
    o << "  freeze bonds     " << r.bonds << " contacts, " << fmt_g(r.bond_length, 6) << " m, "
      << r.bond_facets << " bond facets\n"
      << "  short contacts   " << r.short_contacts << " (bond:short, below ridge.min_bond_length)\n"
      << "  point contacts   " << r.point_contacts << " (no bond)\n"
      << "  unattached       " << r.unattached << " blocks (no chain of freeze bonds to the layer)"
      << (r.unattached_removed
              ? cat(": removed, porosity ", fmt_g(r.porosity_before_removal, 4), " -> ",
                    fmt_g(r.porosity, 4))
              : std::string(r.unattached > 0 ? ": kept (ridge.unattached = \"remove\" drops them)"
                                             : ""))
      << "\n";
    if (r.section_blocks >= 0) {
      o << "  indentor section " << r.section_blocks << " blocks bonded to it, "
        << r.section_blocks_attached << " of them joined to the fixed layer without it\n";
      if (r.section_blocks_attached == 0)
        o << "  warning: the rubble under the indentor hangs from its section alone (or there is "
             "none): a punch-through of this keel meets no bonded rubble; ridge.anchor = "
             "\"fixed\" refuses such a keel\n";
    }
    o << "  largest overlap  " << fmt_g(r.max_overlap, 3) << " m\n";
  } else {
    o << "  bonds            none (3D blocks do not touch; rigid DEM bodies)\n";
  }
  o << "  min angle        " << fmt_g(q.min_angle_deg, 4) << " deg"
    << (r.dimension == 3 ? " (dihedral)" : "") << "\n  aspect ratio     mean "
    << fmt_g(q.mean_aspect, 4) << ", max " << fmt_g(q.max_aspect, 4) << " (1 is ideal)\n"
    << "  edge length      " << fmt_g(q.min_edge, 4) << " .. " << fmt_g(q.max_edge, 4) << " m\n";
  return o.str();
}

} // namespace rubble::meshing
