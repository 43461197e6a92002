#include "rubble/mesh/gmsh_io.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/mesh/msh_check.h"
#include "rubble/mesh/split.h"

#include <gmsh.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>

namespace rubble::mesh {
namespace {

// gmsh is a process-wide singleton: one session at a time, always finalised.
class GmshSession {
public:
  GmshSession() {
    // No config files: a user's ~/.gmshrc must not change rubble's meshes.
    gmsh::initialize(0, nullptr, false);
    // The ONELAB parameters outlive gmsh::finalize(), and a script's
    // DefineNumber[v, Name "..."] takes the stored value of that name over
    // v: without this, a script's mesh would depend on the scripts meshed
    // before it in the same process.
    gmsh::onelab::clear();
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("General.Verbosity", 2);
  }
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;
  ~GmshSession() { gmsh::finalize(); }
};

void require_file(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) throw InputError(cat(file.string(), ": no such file"));
  if (!std::filesystem::is_regular_file(file, ec))
    throw InputError(cat(file.string(), ": not a regular file"));
  std::ifstream probe(file);
  if (!probe) throw InputError(cat(file.string(), ": cannot be read"));
}

// gmsh reports errors by throwing std::string.
template <typename F>
void gmsh_call(const std::filesystem::path& file, const char* what, F&& f) {
  try {
    f();
  } catch (const std::string& e) {
    throw InputError(cat(file.string(), ": gmsh could not ", what, ": ", e));
  }
}

CellType cell_type_of(int gmsh_type, int dim, const std::filesystem::path& file) {
  switch (gmsh_type) {
  case 2:
    return CellType::tri3;
  case 9:
    return CellType::tri6;
  case 4:
    return CellType::tet4;
  default:
    break;
  }
  std::string name;
  int d = 0, order = 0, nn = 0, nprim = 0;
  std::vector<double> coords;
  gmsh::model::mesh::getElementProperties(gmsh_type, name, d, order, nn, coords, nprim);
  throw InputError(cat(file.string(), ": element type '", name, "' in a ", dim,
                       "D block is not supported (rubble needs 3-node or 6-node triangles in 2D, "
                       "4-node tetrahedra in 3D; do not recombine into quadrilaterals)"));
}

double signed_measure(CellType t, const std::vector<double>& x, const std::int32_t* c) {
  auto p = [&](int i, int k) { return x[3 * c[i] + k]; };
  if (t == CellType::tet4) {
    double a[3], b[3], d[3];
    for (int k = 0; k < 3; ++k) {
      a[k] = p(1, k) - p(0, k);
      b[k] = p(2, k) - p(0, k);
      d[k] = p(3, k) - p(0, k);
    }
    return (a[0] * (b[1] * d[2] - b[2] * d[1]) - a[1] * (b[0] * d[2] - b[2] * d[0]) +
            a[2] * (b[0] * d[1] - b[1] * d[0])) /
           6.0;
  }
  return 0.5 *
         ((p(1, 0) - p(0, 0)) * (p(2, 1) - p(0, 1)) - (p(2, 0) - p(0, 0)) * (p(1, 1) - p(0, 1)));
}

double longest_edge(CellType t, const std::vector<double>& x, const std::int32_t* c) {
  const int nc = num_corners(t);
  double l2 = 0;
  for (int i = 0; i < nc; ++i)
    for (int j = i + 1; j < nc; ++j) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += std::pow(x[3 * c[i] + k] - x[3 * c[j] + k], 2);
      l2 = std::max(l2, s);
    }
  return std::sqrt(l2);
}

std::string corner_coordinates(CellType t, const std::vector<double>& x, const std::int32_t* c,
                               int gdim) {
  std::string s;
  for (int i = 0; i < num_corners(t); ++i) {
    s += cat(i ? " " : "", "(", x[3 * c[i]], ", ", x[3 * c[i] + 1]);
    if (gdim == 3) s += cat(", ", x[3 * c[i] + 2]);
    s += ")";
  }
  return s;
}

// Reverses the orientation of a cell in place.
void flip(CellType t, std::int32_t* c) {
  std::swap(c[1], c[2]);
  if (t == CellType::tri6) std::swap(c[3], c[5]); // (0,2,1,5,4,3)
}

Mesh extract_from_model(const std::filesystem::path& file) {
  const int dim = gmsh::model::getDimension();
  if (dim != 2 && dim != 3)
    throw InputError(cat(file.string(), ": not a 2D or 3D mesh (dimension ", dim, ")"));

  std::vector<std::size_t> node_tags;
  std::vector<double> coords, param;
  gmsh::model::mesh::getNodes(node_tags, coords, param, -1, -1, false, false);
  if (node_tags.empty()) throw InputError(cat(file.string(), ": the file holds no mesh nodes"));
  std::map<std::size_t, std::int32_t> node_index;
  for (std::size_t i = 0; i < node_tags.size(); ++i)
    node_index[node_tags[i]] = static_cast<std::int32_t>(i);

  ConformingMesh cm;
  cm.gdim = dim;
  cm.x = coords;
  if (dim == 2)
    for (std::size_t i = 0; i < node_tags.size(); ++i) cm.x[3 * i + 2] = 0.0;

  gmsh::vectorpair groups;
  gmsh::model::getPhysicalGroups(groups);
  struct Group {
    int dim, tag;
    std::string name;
  };
  std::vector<Group> blocks, boundaries, bonds;
  for (auto [gd, gt] : groups) {
    std::string name;
    gmsh::model::getPhysicalName(gd, gt, name);
    auto starts = [&](const char* p) {
      return name.rfind(p, 0) == 0 && name.size() > std::string_view(p).size();
    };
    const std::string where =
        cat(file.string(), ": physical group '", name, "' (dimension ", gd, ", tag ", gt, ")");
    if (starts("block:")) {
      if (gd != dim) throw InputError(cat(where, ": block groups must be of dimension ", dim));
      blocks.push_back({gd, gt, name.substr(6)});
    } else if (starts("boundary:")) {
      if (gd != dim - 1)
        throw InputError(cat(where, ": boundary groups must be of dimension ", dim - 1));
      boundaries.push_back({gd, gt, name.substr(9)});
    } else if (starts("bond:")) {
      if (gd != dim - 1)
        throw InputError(cat(where, ": bond groups must be of dimension ", dim - 1));
      bonds.push_back({gd, gt, name.substr(5)});
    } else {
      throw InputError(cat(where, " is not a rubble group: names must start with 'block:', "
                                  "'boundary:' or 'bond:' (docs/meshing.md)"));
    }
  }
  if (blocks.empty())
    throw InputError(cat(file.string(), ": no physical group 'block:<material>' of dimension ", dim,
                         ": rubble needs to know which ", dim == 2 ? "surfaces" : "volumes",
                         " are blocks"));

  // Bodies: one per geometric entity of a block group, in entity-tag order.
  std::map<int, std::string> entity_material;
  for (const auto& g : blocks) {
    std::vector<int> tags;
    gmsh::model::getEntitiesForPhysicalGroup(g.dim, g.tag, tags);
    for (int t : tags) {
      auto [it, inserted] = entity_material.emplace(t, g.name);
      if (!inserted && it->second != g.name)
        throw InputError(cat(file.string(), ": entity ", t, " is in block groups 'block:",
                             it->second, "' and 'block:", g.name, "'"));
    }
  }
  std::map<std::string, std::int32_t> material_id;
  for (const auto& [t, m] : entity_material)
    if (!material_id.count(m)) {
      material_id[m] = static_cast<std::int32_t>(cm.material_names.size());
      cm.material_names.push_back(m);
    }

  bool have_type = false;
  std::vector<std::string> problems;
  std::int32_t body = 0;
  for (const auto& [entity, material] : entity_material) {
    std::vector<int> types;
    std::vector<std::vector<std::size_t>> etags, enodes;
    gmsh::model::mesh::getElements(types, etags, enodes, dim, entity);
    if (types.empty())
      throw InputError(cat(file.string(), ": block entity ", entity, " ('block:", material,
                           "') has no elements"));
    for (std::size_t k = 0; k < types.size(); ++k) {
      const CellType t = cell_type_of(types[k], dim, file);
      if (have_type && t != cm.type)
        throw InputError(cat(file.string(), ": mixed cell types ", to_string(cm.type), " and ",
                             to_string(t), " (use one element order)"));
      cm.type = t;
      have_type = true;
      const int nper = num_nodes(t);
      const std::size_t first = cm.cells.size();
      for (std::size_t n : enodes[k]) cm.cells.push_back(node_index.at(n));
      const std::size_t ncell = (cm.cells.size() - first) / nper;
      // Orientation: gmsh orients a surface's triangles along its normal, so
      // the majority sign of an entity decides; a cell of the other sign is
      // folded over (inverted), and a cell of (nearly) no area is degenerate.
      std::vector<double> meas(ncell);
      int positive = 0;
      for (std::size_t c = 0; c < ncell; ++c) {
        meas[c] = signed_measure(t, cm.x, &cm.cells[first + c * nper]);
        positive += meas[c] > 0;
      }
      const bool reverse = 2 * positive < static_cast<int>(ncell);
      for (std::size_t c = 0; c < ncell; ++c) {
        std::int32_t* cell = &cm.cells[first + c * nper];
        const double m = reverse ? -meas[c] : meas[c];
        const double l = longest_edge(t, cm.x, cell);
        const double tol = 1e-10 * std::pow(l, dim);
        if (m <= tol && problems.size() < 10)
          problems.push_back(cat(
              "element ", etags[k][c], " (", m < -tol ? "inverted" : "degenerate", ", ",
              dim == 2 ? "area " : "volume ", m, ") at ", corner_coordinates(t, cm.x, cell, dim)));
        if (reverse) flip(t, cell);
        cm.cell_body.push_back(body);
      }
    }
    cm.body_material.push_back(material_id.at(material));
    ++body;
  }
  if (!problems.empty()) {
    std::string msg = cat(file.string(), ": bad cells:");
    for (const auto& p : problems) msg += "\n  " + p;
    throw InputError(msg);
  }

  auto facet_list = [&](const Group& g, const char* kind) {
    std::vector<int> tags;
    gmsh::model::getEntitiesForPhysicalGroup(g.dim, g.tag, tags);
    std::vector<std::int32_t> out;
    const int nc = dim == 2 ? 2 : 3;
    for (int t : tags) {
      std::vector<int> types;
      std::vector<std::vector<std::size_t>> etags, enodes;
      gmsh::model::mesh::getElements(types, etags, enodes, g.dim, t);
      for (std::size_t k = 0; k < types.size(); ++k) {
        int nn = 0;
        switch (types[k]) {
        case 1:
          nn = 2;
          break; // line2
        case 8:
          nn = 3;
          break; // line3
        case 2:
          nn = 3;
          break; // tri3 face
        default:
          throw InputError(cat(file.string(), ": ", kind, " group '", g.name,
                               "' has an unsupported element type ", types[k]));
        }
        for (std::size_t e = 0; e + nn <= enodes[k].size(); e += nn)
          for (int i = 0; i < nc; ++i) out.push_back(node_index.at(enodes[k][e + i]));
      }
    }
    return out;
  };
  for (const auto& g : boundaries) cm.boundaries.emplace_back(g.name, facet_list(g, "boundary"));
  for (const auto& g : bonds) cm.interfaces.emplace_back(g.name, facet_list(g, "bond"));

  try {
    return split_by_body(cm);
  } catch (const InputError& e) {
    throw InputError(cat(file.string(), ": ", e.what()));
  }
}

} // namespace

Mesh read_gmsh(const std::filesystem::path& file) {
  require_file(file);
  // gmsh parses a file without a mesh header as a geometry script (a syntax
  // error there leaves its parser broken for the rest of the process), and
  // trusts the numbers of a mesh file (a bad node tag can crash it): the
  // file is checked first (msh_check.h).
  check_msh_file(file);
  GmshSession session;
  gmsh_call(file, "read the file", [&] { gmsh::open(file.string()); });
  return extract_from_model(file);
}

Mesh mesh_geo(const std::filesystem::path& geo, const GeoOptions& options,
              const std::filesystem::path& msh_out) {
  require_file(geo);
  if (options.order != 1 && options.order != 2)
    throw InputError(cat(geo.string(), ": element order must be 1 or 2, not ", options.order));
  if (options.element_size < 0 || !std::isfinite(options.element_size))
    throw InputError(cat(geo.string(), ": element size must be positive"));
  GmshSession session;
  gmsh_call(geo, "read the script", [&] { gmsh::open(geo.string()); });
  const int dim = gmsh::model::getDimension();
  if (dim != 2 && dim != 3)
    throw InputError(cat(geo.string(), ": the script defines no surfaces or volumes"));
  if (options.order == 2 && dim == 3)
    throw InputError(cat(geo.string(), ": second-order elements are for 2D meshes only"));
  if (options.element_size > 0) gmsh::option::setNumber("Mesh.MeshSizeMax", options.element_size);
  gmsh::option::setNumber("Mesh.RecombineAll", 0);
  gmsh_call(geo, "mesh the geometry", [&] {
    gmsh::model::mesh::generate(dim);
    if (options.order == 2) gmsh::model::mesh::setOrder(2);
  });
  if (!msh_out.empty()) {
    gmsh::option::setNumber("Mesh.MshFileVersion", 4.1);
    gmsh::option::setNumber("Mesh.Binary", 0);
    gmsh_call(msh_out, "write the mesh", [&] { gmsh::write(msh_out.string()); });
    if (!std::filesystem::exists(msh_out))
      throw InputError(cat(msh_out.string(), ": gmsh could not write the mesh"));
  }
  return extract_from_model(geo);
}

} // namespace rubble::mesh
