#pragma once
// The run's checks and probes (internal to rubble::solve): the punch-through
// indentor's force and rubble, the initial overlap, the domain box.

#include "rubble/mesh/Mesh.h"
#include "rubble/scene/Scene.h"
#include "rubble/solve/model2d.h"

#include <cstdint>
#include <vector>

namespace rubble::solve::detail {

// The punch-through indentor: where its force is read, its direction of
// travel, and the cells of the rubble (bodies without prescribed nodes).
struct IndentorProbe {
  bool on = false;
  std::int32_t boundary = -1, material = -1; // index into boundary_force / material_force
  double dir[2] = {0, 0};                    // unit direction of travel
  double speed = 0;                          // [m/s]
  std::vector<std::int32_t> rubble_cells;
  std::vector<double> cell_area;    // reference area of each rubble cell [m^2/m]
  double rubble_density = 0;        // area-weighted density of the rubble [kg/m^3]
  double rubble_area = 0;           // [m^2/m]
  std::vector<double> cell_density; // density of each rubble cell [kg/m^3]
  // The bonded plug (bonded_plug): the bodies pushed by the indentor (its
  // boundary's or material's), the bodies holding another boundary or
  // prescribed, and the body of each node.
  std::vector<std::uint8_t> section, fixed;
  std::vector<std::int32_t> node_body;
};

/// The rubble joined to the indentor's section by bond points that have
/// not broken (intact or softening), through any chain of blocks: the plug
/// of Publication IV once the bonds around it have failed.
struct BondedPlug {
  double area = 0;         ///< its area [m^2/m]
  double buoyant_load = 0; ///< sum over its cells of (rho_w A_submerged - rho A) g [N/m]
  bool attached = false;   ///< the chain reaches a fixed body (the plug has not detached)
};
/// The kinetic energy [J/m] of the free bodies joined to the fixed
/// structure (bodies holding a boundary's nodes or of a prescribed
/// material) through intact bond points: what settle.rest_over = "bonded"
/// measures rest by.
double joined_kinetic_energy(const mesh::Mesh& mesh, const Model2D& model, const scene::Scene& s);

BondedPlug bonded_plug(const IndentorProbe& p, const mesh::Mesh& mesh, const Model2D& model,
                       const scene::Scene& s);

/// The indentor of the scene's [indentor] table (off without one).
IndentorProbe make_probe(const scene::Scene& s, const mesh::Mesh& mesh, const Model2D& model);

// Heavily overlapping initial states are refused before anything runs. The
// potential contact's force on a node inside a triangle points to the
// triangle's nearest edge: outward only while the node is nearer the surface
// edge than the others (up to about a third of the altitude), and a node
// past the surface triangles meets interior cells, which carry no contact
// at all. Physical overlaps are far smaller (a settled block sinks about
// 1e-7 m at s = 1e9 Pa, 1e-6 of the cell); a tenth of the altitude leaves a
// factor of 3 to the turning point.
constexpr double max_initial_overlap = 0.1;
/// Throws rubble::InputError naming the deepest initial overlap above the limit.
void check_initial_overlap(const scene::Scene& s, const mesh::Mesh& mesh, const Model2D& model);

/// The box the nodes must stay in (scene [domain]).
struct DomainBox {
  bool on = false;
  double lo[2] = {0, 0}, hi[2] = {0, 0};
};

DomainBox make_domain(const scene::Scene& s, const Model2D& model);

/// Throws a RunError naming the first node outside the domain (an
/// InputError when `initial`: the mesh starts outside it).
void check_domain(const DomainBox& d, const scene::Scene& s, const mesh::Mesh& mesh,
                  const Model2D& model, bool initial = false);

/// The domain is checked every this many steps and at every record: a
/// pass over the nodes, a few per cent of a step if done every step.
constexpr std::int64_t domain_check_every = 16;

} // namespace rubble::solve::detail
