#pragma once
// What a 2D model is built from (solve/model2d.h): the body kinds, the
// prescribed boundary motions, sleeping, the contact laws by material pair,
// the bonds' law and the threads' settings (ModelSetup), and the stable
// step's parts (StepLimits). solve/run_setup2d.cpp fills a ModelSetup from
// a scene.

#include "rubble/bonds/bond_points.h"
#include "rubble/contact/potential2d.h"
#include "rubble/fem/material.h"

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace rubble::solve {

enum class BodyKind : std::uint8_t { deformable, rigid, prescribed };

/// Nodes of a deformable body whose motion is prescribed (a boundary group
/// held fixed or moved at a velocity: Dirichlet conditions).
struct BoundaryMotion {
  std::string name;
  std::vector<std::int32_t> nodes;
  std::array<double, 2> velocity{0.0, 0.0}; ///< [m/s]
};

/// Sleeping (off by default): a cluster of free bodies (the blocks joined
/// by bond points that have not broken) whose nodes have all moved slower
/// than `speed` for `time`, and none of whose bodies comes within
/// `distance` of a moving body (an awake body faster than `speed`, or a
/// prescribed body or boundary in motion), stops: its velocities are set to
/// zero (their kinetic energy counted as dissipated), and it costs no
/// element, node, gravity, buoyancy or drag work, and no contact work
/// against other sleeping or still bodies. It wakes as soon as a moving
/// body comes within `distance`. Checked every `interval` steps.
/// docs/performance.md "Sleeping" gives the error this adds.
struct SleepParameters {
  bool enabled = false;
  double speed = 1e-3;        ///< [m/s]
  double time = 0.5;          ///< [s]
  double distance = 0;        ///< [m]; 0 = the largest extent of a block that may sleep
  std::int32_t interval = 16; ///< [steps]
};

/// What the model is built from, besides the mesh.
struct ModelSetup {
  /// Per mesh material (Mesh::material_names order).
  std::vector<fem::ElasticMaterial> materials;
  std::vector<BodyKind> kind;
  /// Velocity [m/s] of prescribed bodies, per material.
  std::vector<std::array<double, 2>> velocity;

  double penalty = 0;  ///< contact penalty s [Pa]
  double friction = 0; ///< Coulomb friction coefficient mu [-]
  /// Friction law: stick-slip springs with history (default) or the
  /// velocity-regularised law (contact/potential2d.h).
  contact::FrictionModel friction_model = contact::FrictionModel::stick_slip;
  double v_reg = 1e-3;        ///< regularized: friction regularisation velocity [m/s]
  double contact_damping = 0; ///< Eq. 3.3 c [N s/m^4], pairs with a rigid block only
  double margin = 0;          ///< broad-phase search margin [m]; 0 = a quarter of the mean edge
  /// The contact law of a pair of materials (indices into materials, in
  /// either order) where it differs from penalty, friction and
  /// contact_damping above, which hold for every other pair. A freeze bond
  /// between two materials takes its pair's friction in Eq. 3.7.
  struct PairLaw {
    std::int32_t materials[2];
    double penalty;  ///< s [Pa], > 0
    double friction; ///< mu [-]
    double damping;  ///< Eq. 3.3 c [N s/m^4]
  };
  std::vector<PairLaw> pair_laws;

  /// Prescribed boundary nodes of deformable bodies.
  std::vector<BoundaryMotion> boundaries;

  /// Freeze bonds per interface name (Mesh::interface_names); interfaces
  /// without an entry are unbonded (contact only). No bonded interface: no
  /// bond pass at all.
  std::map<std::string, bonds::InterfaceProperties> interfaces;
  bonds::LawParameters bond_law; ///< friction is set from `friction`
  std::uint64_t seed = 1;        ///< for the bond-strength spread

  double gravity = 0; ///< [m/s^2] along -y
  bool water = false;
  double water_density = 1010; ///< [kg/m^3]
  double water_level = 0;      ///< [m]
  double drag_linear = 0;      ///< c_lin of loads::add_drag [1/s]; 0 = off
  double drag_quadratic = 0;   ///< c_quad of loads::add_drag [1/m]; 0 = off
  /// Mass scaling (quasi-static runs): inertia = mass_scale x the physical
  /// mass (lumped nodal masses, rigid mass and moment of inertia), so the
  /// stable step grows by sqrt(mass_scale); gravity keeps the physical
  /// mass and buoyancy the displaced water. 1 = off.
  double mass_scale = 1;
  SleepParameters sleep;
};

/// Limits on the time step.
struct StepLimits {
  double element = 0; ///< deformable cells [s] (+inf without them)
  std::int32_t element_cell = -1;
  double contact = 0; ///< penalty against nodal / block mass [s]
  double limit() const { return element < contact ? element : contact; }
};

} // namespace rubble::solve
