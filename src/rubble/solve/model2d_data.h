#pragma once
// The 2D model's data (model2d.h): the arrays and scalars Model2D holds,
// apart from its contracts. Model2D derives from Model2DData privately, so
// its member functions use these members as their own and nothing outside
// the model sees them; the files that define them (model2d*.cpp) describe
// what each pass does with them.

#include "rubble/bonds/bond_points.h"
#include "rubble/contact/broad_phase.h"
#include "rubble/contact/friction_history.h"
#include "rubble/contact/potential2d.h"
#include "rubble/fem/cst.h"
#include "rubble/mesh/Mesh.h"
#include "rubble/rigid/rigid2d.h"
#include "rubble/solve/energies.h"
#include "rubble/solve/energy_ledger.h"
#include "rubble/solve/model2d_setup.h"
#include "rubble/solve/model2d_threading.h"
#include "rubble/solve/point_state.h"
#include "rubble/solve/sleep2d.h"
#include "rubble/solve/step_plan2d.h"

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace rubble::solve {

/// Wall time [s] the steps spent in each pass (Model2D::pass_times()).
struct PassTimes2D {
  double elements = 0;    ///< internal forces of the deformable cells
  double broad_phase = 0; ///< rebuild checks and rebuilds of the candidate pairs
  double contact = 0;     ///< contact forces and friction
  /// Cohesive forces, ties, failure checks, contact exclusions (with threaded
  /// node loops the ties and failure checks run in the update's parallel
  /// region and count there).
  double bonds = 0;
  double body_loads = 0; ///< gravity, buoyancy, drag, mass damping, forces on prescribed bodies
  double update = 0;     ///< accelerations, velocities, positions, rigid blocks, prescribed motion
  double energies = 0;   ///< state energies, on the steps that record them
  double other = 0;      ///< blow-up check, sleeping
  double total() const {
    return elements + broad_phase + contact + bonds + body_loads + update + energies + other;
  }
};

namespace detail {

struct Model2DData {
  Model2DData(const mesh::Mesh& mesh, ModelSetup setup) : _mesh(mesh), _setup(std::move(setup)) {}

  const mesh::Mesh& _mesh;
  ModelSetup _setup;

  std::vector<double> _X;           // reference positions [m], 2 per node
  PointState<2> _nodes;             // x(n), v(n-1/2), forces, lumped masses (times mass_scale)
  std::vector<std::int32_t> _cells; // 3 per cell
  std::vector<std::int32_t> _cell_material; // per cell
  std::vector<std::int32_t> _node_body;
  std::vector<BodyKind> _body_kind;
  std::vector<std::int32_t> _body_material;

  // Deformable cells and nodes.
  fem::CstGeometry _geometry;
  std::vector<std::int32_t> _deformable_cells;
  std::vector<std::int32_t> _free_nodes;      // nodes of deformable bodies
  std::vector<std::int32_t> _kinematic_nodes; // nodes of prescribed bodies
  std::vector<std::int32_t> _loaded_cells;    // cells of non-prescribed bodies (buoyancy)
  std::vector<std::int32_t> _loaded_nodes;    // nodes of non-prescribed bodies (gravity)

  // Rigid blocks.
  rigid::RigidBodies2D _rigid;
  graph::AdjacencyList<std::int32_t> _body_nodes; // body -> its nodes (set_body_velocity)

  // Contact.
  std::vector<std::int32_t> _surface;       // surface triangle -> cell
  std::vector<std::int32_t> _surface_nodes; // 3 per surface triangle
  std::vector<std::int32_t> _surface_body;
  std::vector<std::uint8_t> _surface_kinematic; // prescribed body
  std::vector<std::uint8_t> _surface_rigid;     // rigid or prescribed body
  std::vector<double> _surface_mass;            // mass a contact moves (friction bound)
  std::vector<double> _body_points;             // contact points sharing that mass, per body
  mutable std::vector<double> _points_next;     // counted during a contact pass
  contact::BroadPhase2D _broad;
  double _margin = 0;
  bool _contact_pass = false;
  std::int64_t _active_pairs = 0;
  std::vector<double> _cell_h; // smallest altitude per cell, for overlap ratios
  // Contact laws: _laws[_law_of[ma * materials + mb]] for surface
  // triangles of materials ma and mb (law 0: the setup's penalty, friction
  // and damping); _pair_laws: more than law 0.
  struct Law {
    double penalty, friction, damping, k_t;
  };
  std::vector<Law> _laws;
  std::vector<std::uint8_t> _law_of;
  std::vector<std::int32_t> _surface_material;
  bool _pair_laws = false;
  // Stick-slip friction history: contact::keys_per_pair key forces per
  // pair of the broad phase's list.
  bool _sticky = false;
  contact::FrictionHistory _friction{contact::keys_per_pair};
  double _last_dt = 0;   // dt of the last step [s]; < 0: take the next one's
  double _slip_work = 0; // slip dissipation of the last contact pass [J/m]

  std::vector<std::array<double, 2>> _material_force;
  std::vector<std::array<double, 2>> _boundary_force;
  std::vector<std::int32_t> _bc_nodes, _bc_index; // constrained nodes and their boundary
  double _alpha = 0, _load_scale = 1, _motion_scale = 1;
  double _time = 0;
  std::int64_t _steps = 0;
  bool _has_viscosity = false;
  bool _want_energy = false;
  double _energy_time = 0;
  std::int64_t _energy_step = 0;

  // Freeze bonds (tie groups, bonds/).
  bool _bond_pass = false, _bonds_breakable = true;
  bonds::BondPoints _points;
  bonds::PointStrengths _strengths;
  bonds::BondHistory _bond_history;
  bonds::TieWorkspace _tie_ws;
  std::vector<double> _a, _hold;
  std::int64_t _softening = 0; // bond points softening (the cohesive pass has work)
  graph::AdjacencyList<std::int32_t> _node_surface;   // node -> surface triangles
  std::vector<std::uint8_t> _ex_intact;               // per bond point: intact at the last update
  std::vector<std::uint8_t> _ex_group;                // per tie group: all its points intact then
  mutable std::vector<contact::IndexPair> _ex_corner; // scratch of add_corner_pairs
  bool _merge_ties = false;                           // merge tied velocities before the next step
  bonds::TieMerge _tie_merge;                         // what the merges changed so far
  std::vector<contact::IndexPair> _ex_drop; // the pairs of the points failed since (sorted)

  // Sleeping (model2d_sleep.cpp): what sleeps, and the awake lists the
  // hot loops run over (sleep2d.h).
  Sleep2D _sleep;

  // Threads. Sums over cells and nodes are taken in blocks of sum_block
  // entries, then over the blocks in order, whatever the thread count.
  static constexpr std::size_t sum_block = 128;
  int _threads = 1;
  bool _parallel_nodes = false; // node loops threaded (enough nodes)
  // Below these sizes a pass runs on one thread (the same results): the
  // start of a parallel region costs about as much as a few thousand cells'
  // element work, or some ten thousand nodes' update.
  std::size_t _min_par_cells = 4096, _min_par_nodes = 16384, _min_par_pairs = 1024;
  bool _thresholds_set = false; // set_parallel_thresholds() called
  int _bond_threads = 1;        // threads of the bond passes (bond points >= _min_par_cells)
  PassTimes2D _pass_times;
  std::vector<double> _block_sum;
  std::vector<double> _damp_sum; // mass-damping dissipation per block of free nodes
  std::vector<double> _buoy_sum; // buoyancy energy per block of loaded cells
  bool _broad_far = false;       // the element region's broad-phase check
  bool _contact_done = false;    // the element region evaluated the contact pairs
  ContactSums _contact_sums;     // its sums
  // Fused step: compute_forces()'s sums for close_loads() after the node region.
  double _pending_dissipation = 0, _pending_element_power = 0;
  std::vector<std::int32_t> _block_bad;
  // The threads' parts and the threaded passes' results (model2d_threading.h).
  detail::ThreadParts2D _par;

  Energies _energy;     // state energies of the last step that asked for them
  EnergyLedger _ledger; // E(0), work and dissipation
  double _contact_energy = 0, _buoyancy_energy = 0, _dissipation_rate = 0, _power_in = 0;
  StepPlan _plan; // the step's passes and their schedule (Model2D::plan())
};

} // namespace detail
} // namespace rubble::solve
