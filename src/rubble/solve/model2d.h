#pragma once
// The 2D FEM-DEM model: blocks of constant-strain triangles (deformable),
// rigid blocks (2D DEM) and bodies with prescribed motion (walls, floors,
// indentors), potential contact with friction, gravity and buoyancy, and an
// explicit central-difference (leapfrog) step (thesis chapter 3).
//
// State: positions x(n) and velocities v(n-1/2), 2 values per node, in flat
// arrays; lumped nodal masses. A step runs the passes the scene needs
// (plan(): no element pass without deformable cells, no contact pass with a
// single body, no buoyancy without water; step_plan2d.h): the forces at
// x(n) (internal, cohesive, contact after the broad phase's check, then
// gravity, buoyancy, drag and mass damping on the free bodies), the ties of
// intact bond points, the update of the deformable nodes (v += dt f/m,
// x += dt v), the rigid blocks (their nodes' forces reduced to a force and
// a torque, the block moved as a rigid body), and the prescribed bodies
// (moved at their velocity, the forces on them measured).
// The model's arrays are in model2d_data.h, the threads' parts in
// model2d_threading.h, the sleeping unit in sleep2d.h.
// Units: SI, per metre of out-of-plane thickness (forces N/m, energies J/m,
// masses kg/m).

#include "rubble/solve/model2d_data.h"

#include <chrono>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace rubble::solve {

class Model2D : private detail::Model2DData {
public:
  Model2D(const mesh::Mesh& mesh, ModelSetup setup);

  /// Stable-step limits (no safety factor applied).
  StepLimits step_limits() const;

  /// One leapfrog step of size dt. Throws rubble::RunError (naming the time,
  /// step and cell or node) on an inverted cell or a non-finite state.
  void step(double dt);

  /// Sets the velocity [m/s] of every node of a free body (initial conditions).
  /// With bonds, the next step first gives the nodes of each intact tie
  /// component their mass-weighted mean velocity where they differ
  /// (bonds::merge_tied_velocities; tie_merge() says what it changed).
  void set_body_velocity(std::int32_t body, double vx, double vy);
  /// What the merges of tied velocities changed so far (components and the
  /// kinetic energy removed, which the energy balance counts as dissipated
  /// once its reference state is set).
  bonds::TieMerge tie_merge() const { return _tie_merge; }

  /// Mass-proportional damping rate alpha [1/s]: f -= alpha m v (settling).
  void set_mass_damping(double alpha) {
    _alpha = alpha;
    list_passes();
  }
  /// While false, intact bonds do not fail (settling).
  void set_bonds_breakable(bool b) { _bonds_breakable = b; }
  /// Freezes the bonds at rest: the force each intact bond point holds in
  /// the last step is locked in, and from now on the failure check acts on
  /// the change of its holding force (bonds::BondHistory::locked; settle.freeze
  /// = "rest"). Call after a step. Returns the number of intact points
  /// whose locked force is at or above their strength (those that would
  /// fail at once unlocked); nothing and 0 without bonds.
  std::int32_t lock_bond_forces();
  /// Bond points: intact, softening, broken.
  bonds::BondCounts bond_counts() const;
  bool has_bonds() const { return _bond_pass; }
  const bonds::BondPoints& bond_points() const { return _points; }
  /// Surface-triangle pairs that do not contact (sorted; a copy, for tests
  /// and diagnostics): those of two bodies whose every bond point joining
  /// them is intact, and those that meet only at a tie group (no point joins
  /// them directly) while every point of the group is intact.
  std::vector<contact::IndexPair> contact_exclusions() const { return _broad.excluded_pairs(); }
  /// Body of each surface triangle (the indices of contact_exclusions()).
  std::span<const std::int32_t> surface_body() const { return _surface_body; }
  const bonds::BondHistory& bond_history() const { return _bond_history; }
  const bonds::PointStrengths& bond_strengths() const { return _strengths; }

  /// Threads (OpenMP) for the element, contact and buoyancy passes and the
  /// node update; n >= 1 (more than the build's OpenMP allows runs that
  /// many). Results do not depend on n: the passes write per-cell and
  /// per-pair results, which are gathered and summed in a fixed order
  /// (docs/performance.md, "Threads").
  void set_threads(int n);
  int threads() const { return _threads; }
  /// Each thread's share of the cells, free nodes and contact pairs' cost
  /// (sums to 1): equal unless set. set_thread_shares: one share per
  /// thread, each > 0, normalised to sum 1 (processors of known unequal
  /// speed; tests of lopsided parts); call after set_threads. Results do
  /// not depend on the shares.
  std::span<const double> thread_shares() const { return _par.share; }
  void set_thread_shares(std::span<const double> shares);
  /// The smallest pass that runs threaded: cells (element and buoyancy
  /// passes; bond points for the bond passes, triangles for the broad
  /// phase's pair search), free nodes (node loops, the broad phase's
  /// rebuild check), candidate pairs (contact); smaller
  /// passes run on one thread. Tests set 0 to thread every pass. Call
  /// before set_threads. Without this call set_threads takes the
  /// defaults, which depend on how the threads wait
  /// (default_thresholds()).
  void set_parallel_thresholds(std::size_t cells, std::size_t nodes, std::size_t pairs) {
    _min_par_cells = cells;
    _min_par_nodes = nodes;
    _min_par_pairs = pairs;
    _thresholds_set = true;
    list_passes();
  }
  /// The thresholds set_threads takes without set_parallel_thresholds():
  /// a pass pays threaded only where it outweighs the parallel region that
  /// runs it, and a region costs about 1 us when the OpenMP threads spin
  /// while they wait (libgomp's default, OMP_WAIT_POLICY=active) but about
  /// 30 us when they sleep at once (OMP_WAIT_POLICY=passive or
  /// GOMP_SPINCOUNT=0) on the project's machine (docs/performance.md, "The
  /// waiting policy"). Spinning: 1,024 cells, 2,048 free nodes, 128
  /// candidate pairs; sleeping: 4,096 cells, 16,384 free nodes, 1,024 pairs.
  struct ParallelThresholds {
    std::size_t cells, nodes, pairs;
  };
  static ParallelThresholds default_thresholds();

  /// Scale on gravity and buoyancy in [0, 1] (ramped in while settling).
  /// A change wakes every sleeping body and restarts the rest timers: a
  /// body at rest under one load is not at rest under another.
  void set_load_scale(double s);
  /// Scale on every prescribed velocity (boundaries and prescribed bodies):
  /// 0 holds indentors still while the keel settles, 1 runs the test.
  void set_motion_scale(double s);
  double motion_scale() const { return _motion_scale; }

  // --- state --------------------------------------------------------------
  double time() const { return _time; }
  std::int64_t steps() const { return _steps; }
  std::int32_t num_nodes() const { return static_cast<std::int32_t>(_nodes.m.size()); }
  std::span<const double> x() const { return _nodes.x; }
  std::span<const double> v() const { return _nodes.v; }
  std::span<const double> reference() const { return _X; }
  /// Lumped nodal masses [kg/m]: the inertia, i.e. mass_scale x the
  /// physical masses.
  std::span<const double> mass() const { return _nodes.m; }
  double mass_scale() const { return _setup.mass_scale; }
  const mesh::Mesh& mesh() const { return _mesh; }

  /// Ask for the energies at the start of the next step (state functions
  /// cost a pass over the cells; they are evaluated only when asked for).
  void request_energy() { _want_energy = true; }
  /// Energies at the start of the last step that asked for them, time
  /// energy_time(), with v(n) = v(n-1/2) + dt/2 a(n). Work and dissipation
  /// are accumulated every step (work_in and dissipated are their values
  /// now).
  Energies energies() const {
    Energies e = _energy;
    e.work_in = _ledger.work_in();
    e.dissipated = _ledger.dissipated();
    return e;
  }
  double energy_time() const { return _energy_time; }
  std::int64_t energy_step() const { return _energy_step; }
  /// Restart the energy balance from the current state (after settling).
  void reset_energy_balance() {
    _energy = Energies{};
    _ledger.clear();
  }
  /// Contact force [N/m] of the other bodies on the bodies of each material
  /// (zero for materials that are not prescribed), at the last step.
  const std::vector<std::array<double, 2>>& material_force() const { return _material_force; }
  /// Force [N/m] of the model on each prescribed boundary (ModelSetup order):
  /// the sum of all other forces on its nodes, i.e. what holds them.
  const std::vector<std::array<double, 2>>& boundary_force() const { return _boundary_force; }
  /// Largest overlap depth estimate over element size, at the last step [-].
  double max_overlap_ratio() const;
  /// The deepest node of one body inside a cell of another, at the current
  /// state (every cell; pairs of two prescribed bodies are not looked at).
  /// depth is the node's distance to the other body's boundary [m] (its
  /// boundary edges at the corners of that cell, all of them for a cell off
  /// the boundary); ratio is depth over the cell's smallest altitude [-].
  /// node = -1: no node inside another body. Setup cost (it allocates): for
  /// the check of the initial state.
  struct Penetration {
    double depth = 0, ratio = 0;
    std::int32_t node = -1, body = -1, other_body = -1, other_cell = -1;
  };
  Penetration deepest_penetration() const;
  /// Number of contacting pairs at the last step.
  std::int64_t active_pairs() const { return _active_pairs; }
  /// Candidate pairs of the broad phase's list, those of them the contact
  /// pass skips, and of those the pairs shown apart at the last build (the
  /// others are joined by intact bonds).
  std::size_t candidate_pairs() const { return _broad.pairs().size(); }
  std::size_t skipped_candidates() const { return _broad.num_excluded(); }
  std::size_t apart_candidates() const { return _broad.num_apart(); }
  /// Contact forces [N/m] on every node (2 per node) at the current state.
  std::vector<double> contact_force_field() const;
  /// Cauchy stress per cell (5 values: xx, yy, xy, zz, von Mises) [Pa];
  /// zero for rigid and prescribed cells.
  std::vector<double> cell_stress() const;
  /// The passes of a step and their schedule (step_plan2d.h), from what
  /// the scene has; computed again when the threads, the mass damping or
  /// the sleeping set change.
  const StepPlan& plan() const { return _plan; }
  /// The passes the model runs, for the log.
  std::string describe_passes() const;
  /// Wall time [s] the steps spent in each pass since the model was built,
  /// on the calling thread (a threaded pass counts from the start of its
  /// parallel region to its end, the wait for the slowest thread included).
  /// Always measured: a clock read costs about 20 ns, a few per step.
  using PassTimes = PassTimes2D;
  const PassTimes& pass_times() const { return _pass_times; }
  /// Per thread, where it spent the threaded steps' parallel regions (the
  /// element region and the node work after it) [s]: its own work by phase
  /// and its time waiting for the others (at the barriers and the regions'
  /// ends). What the balance of the threads' parts is judged by; the pass
  /// times above are thread 0's. Empty on one thread.
  /// (model2d_threading.h)
  using ThreadTimes = ThreadTimes2D;
  std::vector<ThreadTimes> thread_times() const;
  /// Stick-slip tangential spring stiffness k_t of one contact key [Pa]
  /// (ContactParams::k_t): friction_stiffness_factor x the penalty.
  double friction_stiffness() const { return friction_stiffness_factor * _setup.penalty; }
  static constexpr double friction_stiffness_factor = 1.0;
  /// Contact keys with a non-zero stick-slip force (diagnostics, tests).
  std::int64_t stuck_keys() const;

  /// Memory held by the model's arrays (vector capacities) [bytes]: per
  /// node, per cell (element, surface, buoyancy and threading arrays, the
  /// bond arrays and the broad phase's per-triangle bins), and per
  /// candidate contact pair (the broad phase's pair lists, the friction
  /// history and its merge scratch, the threaded pass's results); the mesh
  /// the model was built from is counted apart. The pair arrays' size
  /// follows the current number of candidates (they grow with it).
  struct Memory {
    std::size_t nodes = 0, cells = 0, pairs = 0, mesh = 0;
    std::int64_t num_nodes = 0, num_cells = 0, num_pairs = 0;
    std::size_t total() const { return nodes + cells + pairs + mesh; }
  };
  Memory memory() const;

  /// Sleeping (SleepParameters): what sleeps now and what it saved.
  using SleepStats = SleepStats2D;
  const SleepStats& sleep_stats() const { return _sleep.stats; }
  bool sleeping_enabled() const { return _sleep.on; }
  bool body_asleep(std::int32_t b) const { return _sleep.on && _sleep.asleep[b] != 0; }
  /// The distance [m] within which a moving body wakes a sleeping one.
  double sleep_distance() const { return _sleep.distance; }

  /// Everything needed to continue bit for bit (checkpoint).
  struct Snapshot {
    double time;
    std::int64_t steps;
    std::vector<double> x, v, rigid;
    bonds::BondHistory bonds;
    Energies energy;
    double energy0;
    bool energy0_set;
    /// Stick-slip history: the pairs (surface triangles i < j, 2 per pair)
    /// that hold a non-zero key force, and their keys_per_pair forces [N/m].
    std::vector<std::int32_t> friction_pairs;
    std::vector<double> friction_force;
    /// The last step's dt [s] (the next step's tangential increment); < 0:
    /// unknown, the next step's own dt is taken.
    double last_dt = 0;
    /// Regularized friction: contact points per body at the last step.
    std::vector<double> body_points;
    /// Sleeping: per body asleep (0/1) and time at rest [s], the time of
    /// the last check [s], and the counters of SleepStats.
    std::vector<std::uint8_t> asleep;
    std::vector<double> rest;
    double sleep_check_time = 0;
    SleepStats sleep;
  };
  Snapshot snapshot() const;
  void restore(const Snapshot& s);

private:
  // Lap timer of the passes: adds the time since the last lap to a slot.
  struct Lap {
    std::chrono::steady_clock::time_point t = std::chrono::steady_clock::now();
    void to(double& slot) {
      const auto now = std::chrono::steady_clock::now();
      slot += std::chrono::duration<double>(now - t).count();
      t = now;
    }
  };
  /// The threaded node work of a step (node_part()): what step() sets up
  /// for it. loads: the body loads too (a fused step).
  struct NodeStep {
    double dt = 0, gm = 0;
    bool loads = false, weight = false, buoyant = false, damped = false;
    bool accelerate = false; // the accelerations in the update's loop (no ties)
    bool release = false;    // the tie groups' failure checks
    Lap* lap = nullptr;
    int team = 1;      // the team that ran it (thread 0 writes it)
    bool done = false; // it ran at the end of the element region
  };
  /// Thread t's part of the node work: its own nodes' contact forces (when
  /// the element region evaluated the pairs) and body loads, with ties a
  /// barrier and its part of the tie groups, then the update of its nodes.
  // joined: the element region's contact pairs to join (_contact_done,
  // which that region's thread 0 sets for after it).
  void node_part(NodeStep& ns, int t, int team, bool joined);
  /// The damping dissipation of block b of sum_block free nodes (_par.dnode).
  void damp_block(std::size_t b);
  /// The forces of a step. fused: the body loads are left to step()'s node
  /// work (StepSchedule::fused), which then calls close_loads(); ns: that work,
  /// which the element region then runs itself when it can (the step in one
  /// parallel region: ns->done).
  void compute_forces(double dt, Lap& lap, const StepSchedule& sched, NodeStep* ns = nullptr);
  /// The sums of the loads (damping, boundaries, viscosity, still bodies)
  /// into _dissipation_rate and _power_in, after the body loads.
  void close_loads(double dissipation, double power_in, double element_power);
  /// The forces on the prescribed bodies' nodes (_material_force) and the
  /// power they put in [W/m].
  double kinematic_loads();
  // The body loads after the cells', bonds' and contact forces, outside
  // the threaded step's node region (model2d_loads.cpp).
  void body_loads(double g, bool buoyant, double dissipation, double element_power);
  // Rigid blocks and prescribed motion after the deformable nodes' update
  // (model2d_bodies.cpp): their kinetic energy at v(n) into `kinetic` when
  // asked, their velocities' sum into `vsum` (the blow-up check).
  void move_bodies(double dt, double kick, bool want_energy, double& kinetic, double& vsum);
  /// The plan from the scene's state (_plan).
  void list_passes();
  /// Weight of node n (gm: g over the mass scale) and its mass-proportional
  /// damping (returns its dissipation rate [W/m]), as every node loop adds them.
  void weigh_node(std::int32_t n, double gm) { _nodes.f[2 * n + 1] -= _nodes.m[n] * gm; }
  void accelerate_node(std::int32_t n) {
    points::accelerate<2>(&_a[2 * n], _nodes.fp(n), _nodes.inv_m[n]);
  }
  double update_node(std::int32_t n, double dt, bool accelerate) {
    if (accelerate) accelerate_node(n);
    return points::leapfrog<2>(_nodes.xp(n), _nodes.vp(n), &_a[2 * n], dt);
  }
  double damp_node(std::int32_t n) {
    return points::damp<2>(_nodes.fp(n), _nodes.vp(n), _alpha * _nodes.m[n]);
  }
  /// The contact pass's sums, in blocks of pair_sum_block pairs (model2d_threading.h).
  using ContactSums = detail::ContactSums;
  static constexpr std::size_t pair_sum_block = 32;
  /// Adds the contact forces of the current pair list into f.
  /// hist: the stick-slip history to update (nullptr: read it, keep it).
  /// frozen: also the pairs of two still bodies (sleeping, or prescribed
  /// and at rest), which the step skips.
  ContactSums contact_pass(double dt, std::span<double> f, double* hist, bool frozen = false) const;
  /// The contact pass's sums into the model (contact energy, slip work,
  /// pairs, the points per body) and its dissipation rate into dissipation.
  void take_contact_sums(const ContactSums& c, double& dissipation);
  /// The threaded contact pass in parts, for contact_pass() and the
  /// element region (element_pass()): whether it is threaded; the threads'
  /// ranges of pair chunks (before the region); thread t's evaluation of
  /// its chunks (its blocks' sums, its touching pairs' forces: on its own
  /// nodes kept, on other threads' nodes exported to them); after a barrier,
  /// thread t's part of the join (its own nodes' forces, in pair order;
  /// thread 0 also the sums).
  bool contact_threaded(bool frozen) const;
  void contact_prepare_parts() const;
  void contact_eval_part(int t, int team, double dt, const contact::ContactParams& p,
                         double* hist) const;
  void contact_join_part(int t, int team, std::span<double> f, ContactSums& sums) const;
  void rebuild_contacts();
  /// Evaluates candidate pair k of the broad phase's list into r (params:
  /// this thread's copy; h: scratch keys for hist == nullptr); true when the
  /// pair touches. r.slip_work is set in every case. Not for a pair the
  /// broad phase marks excluded (the callers skip those).
  bool eval_pair(std::size_t k, double dt, contact::ContactParams& params, double* hist, double* h,
                 contact::PairResult& r, bool frozen = false) const;
  contact::ContactParams contact_params(double dt) const;
  /// Adds a pair's result to f and the sums, in the serial pass's order:
  /// its sums (add_pair_sums), and its forces on the nodes with ids in
  /// [n0, n1) (add_pair_forces: the threaded join's part of a thread).
  void add_pair(std::size_t k, bool touching, const contact::PairResult& r, std::span<double> f,
                ContactSums& sums) const;
  /// points: the contact points per body, counted (_points_next, or a
  /// thread's own count in the threaded pass).
  void add_pair_sums(std::size_t k, bool touching, const contact::PairResult& r, ContactSums& sums,
                     double* points) const;
  void add_pair_forces(std::size_t k, const contact::PairResult& r, std::span<double> f,
                       std::int32_t n0, std::int32_t n1) const;
  /// The cells' internal forces into _nodes.f. Threaded, the same region also
  /// checks the broad phase when check_broad (into _broad_far) and computes
  /// the cells' buoyancy loads when buoy_g != 0 (buoyancy_cells(), the
  /// buoyancy energy into _buoyancy_energy) and, with contact, the threaded
  /// contact pass into _nodes.f after the cells' forces (_contact_sums,
  /// _contact_done) unless the check asks for a rebuild first; lap: thread 0
  /// times its parts.
  struct ContactArgs {
    double dt;
    contact::ContactParams params;
    double* hist;
  };
  void element_pass(double* power, Lap* lap = nullptr, bool check_broad = false, double buoy_g = 0,
                    const ContactArgs* contact = nullptr, NodeStep* ns = nullptr);
  double buoyancy_pass(double g);
  /// Threaded buoyancy: thread t of a team its blocks' cell loads (_par.wb) and
  /// energies (_buoy_sum); then each node's loads added in cell order.
  void buoyancy_cells(int t, int team, double g);
  void buoyancy_scatter(std::int64_t n0, std::int64_t n1);
  double buoyancy_energy_sum() const;
  /// Carries the stick-slip history over to the broad phase's new pair list.
  void remap_friction_history();

  // Freeze bonds' contact exclusions and tie merges (model2d.cpp),
  // sleeping (model2d_sleep.cpp), the threads' parts (model2d_threads.cpp).
  void update_contact_exclusions();  // from all bond states (construction, restore)
  void release_contact_exclusions(); // after a step: drop the pairs of the points that failed
  void add_point_pairs(std::int32_t point, std::vector<contact::IndexPair>& out) const;
  void add_corner_pairs(std::int32_t group, std::vector<contact::IndexPair>& out) const;
  void merge_tie_velocities();
  void check_sleep();        // every interval steps
  void apply_sleep_set();    // after a change: lists, flags, caches
  void build_thread_slots(); // node -> slot lists of the threaded passes
  void compute_clusters();   // _sleep.cluster from the bond points not broken
  double default_sleep_distance() const;
  void partition();
};

} // namespace rubble::solve
