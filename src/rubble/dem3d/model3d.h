#pragma once
// The 3D DEM (issue 22; thesis sections 3.1-3.2 and 3.5): rigid polyhedral
// blocks meshed into linear tetrahedra, tetrahedral potential contact with
// Eq. 3.3 damping, the no-tension rule and friction, analytic plane
// boundaries, gravity, buoyancy of the exact submerged part and pressure
// drag, integrated by velocity Verlet with the NO_SQUISH rotation.
//
// It is composed of the core's parts, not a copy of the 2D model:
//   rigid/mass3d.h       mass, centre and principal axes of each block;
//   rigid/rotation3d.h   quaternion and conjugate momentum, the free
//                        rotation and the torque kick;
//   contact/broad_phase3d.h  candidate body pairs and their units;
//   contact/potential3d.h    the (surface triangle, tetrahedron) kernel and
//                        its reduction to a body pair;
//   contact/laws3d.h     the body-pair law (normal, damping, no tension,
//                        friction), also for a block against a plane;
//   contact/halfspace3d.h    a block's surface against a half-space: the
//                        planes' potential phi = d / L_b and the buoyancy;
//   loads/drag3d.h       pressure drag;
//   contact/friction_history.h  the stick-slip springs of the body pairs;
//   solve/energies.h     the energy ledger.
//
// State (flat arrays, stride 3 or 4 per body): centre x, velocity v,
// orientation q and conjugate momentum p (rotation3d.h), and the force and
// torque of the current positions. Both velocities live at the integer
// steps: a step is
//   1. half kick: v += dt/2 F/m, p += torque kick (tau, dt/2);
//   2. drift: x += dt v, free rotation (q, p) over dt; prescribed bodies and
//      planes move at their velocity;
//   3. nodes placed from (x, q) and the body-frame coordinates;
//   4. loads at the new positions (velocities of the half step for damping,
//      friction and drag): gravity, buoyancy, drag, body contact, planes;
//   5. half kick with the new loads.
// Passes run only when the scene has what they act on (no contact pass for
// a single body and no planes, no water pass without water).
//
// Prescribed bodies and planes move at constant velocity (bodies also at a
// constant angular velocity); the force the free blocks put on each is
// recorded, and its work on the blocks booked as work_in.
//
// Units: SI (m, s, kg, N, N m, J, Pa).

#include "rubble/contact/broad_phase3d.h"
#include "rubble/contact/friction_history.h"
#include "rubble/contact/halfspace3d.h"
#include "rubble/contact/laws3d.h"
#include "rubble/contact/plate_band3d.h"
#include "rubble/contact/potential3d.h"
#include "rubble/mesh/blocks3d.h"
#include "rubble/rigid/modes3d.h"
#include "rubble/rigid/rotation3d.h"
#include "rubble/solve/energy_ledger.h"
#include "rubble/solve/point_state.h"

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace rubble::dem3d {

using Vec3 = std::array<double, 3>;
using Quat = std::array<double, 4>;

enum class BodyKind : std::uint8_t {
  free,       ///< moves under its loads
  fixed,      ///< never moves
  prescribed, ///< moves at its given velocity and angular velocity
};

/// One block as given: its mesh in world coordinates at t = 0.
struct BodySpec {
  mesh::Block block;
  std::int32_t material = 0;
  BodyKind kind = BodyKind::free;
  Vec3 velocity{}; ///< initial (free) or prescribed velocity of the centre [m/s]
  Vec3 omega{};    ///< initial (free) or prescribed angular velocity [rad/s]
};

/// The outline of a plate, or of its hole.
enum class PlateShape : std::uint8_t {
  none,      ///< an infinite plane (outline), no hole (hole)
  rectangle, ///< size[0] x size[1] along axis and normal x axis
  disc,      ///< diameter size[0] (a 64-gon of the disc's area)
};

/// An analytic boundary: the half-space behind the plane through point with
/// unit normal (pointing into the domain) is solid, either everywhere (a
/// plane: basin floors and walls) or within an outline less a hole (a
/// plate: basin covers, an ice sheet cut around an indentor, an indentor
/// platen), bounded laterally by the outline's prism along the normal.
struct PlaneSpec {
  std::string name;
  Vec3 point{};
  Vec3 normal{0, 0, 1};
  std::int32_t material = 0;
  Vec3 velocity{}; ///< prescribed translation [m/s]
  PlateShape shape = PlateShape::none;
  Vec3 axis{1, 0, 0};      ///< the outline's first axis (projected into the plane)
  double size[2] = {0, 0}; ///< outline extents [m] (disc: diameter in size[0])
  PlateShape hole = PlateShape::none;
  double hole_size[2] = {0, 0};   ///< [m] (disc: diameter in hole_size[0])
  double hole_centre[2] = {0, 0}; ///< along axis and normal x axis from point [m]
};

/// A contact law: penalty s [Pa], Eq. 3.3 damping c [N s/m^4], friction mu [-].
struct Law3D {
  double penalty = 1e8;
  double damping = 0;
  double friction = 0;
};

/// The law of one pair of materials (either order).
struct PairLaw3D {
  std::int32_t materials[2] = {0, 0};
  Law3D law;
};

struct Setup3D {
  std::vector<std::string> material_names; ///< at least one
  std::vector<double> density;             ///< per material [kg/m^3], > 0 for free blocks
  Law3D contact;                           ///< the default law
  std::vector<PairLaw3D> pair_laws;        ///< laws of particular material pairs
  contact::law3d::FrictionModel friction_model = contact::law3d::FrictionModel::stick_slip;
  double kt_ratio = 1; ///< k_t / k_face at first touch [-]
  /// L_b of the planes' potential phi = d / L_b [m]; 0: the blocks' mean
  /// surface-tetrahedron height.
  double boundary_length = 0;
  /// Broad-phase margin [m]; 0: 0.2 of the smallest block radius.
  double margin = 0;
  Vec3 gravity{0, 0, -9.81}; ///< [m/s^2]
  bool water = false;
  double water_density = 1025; ///< [kg/m^3]
  double water_level = 0;      ///< z of the still water surface [m]
  double drag_coefficient = 0; ///< C_d of the pressure drag (loads/drag3d.h); 0 = off
};

/// The stable-step bound (issue 22): dt <= (2 / omega)(sqrt(1 + xi^2) - xi).
struct StepBound3D {
  double dt = 0;             ///< the bound [s] (no safety factor)
  double omega = 0;          ///< omega_max [rad/s]
  double xi = 0;             ///< the damping ratio used [-]
  std::int32_t body = -1;    ///< the block that sets omega_max
  std::int32_t contacts = 0; ///< its contacts counted (2 before any contact: both faces)
};

/// Diagnostics of the last load evaluation.
struct ContactStats3D {
  std::int32_t body_pairs = 0;     ///< candidate body pairs
  std::int32_t active_pairs = 0;   ///< body pairs in contact
  std::int32_t plane_contacts = 0; ///< (block, plane) contacts
  std::int64_t units = 0;          ///< (triangle, tetrahedron) units evaluated
  double phi_max = 0;              ///< largest phi over every contact [-]
  double submerged_volume = 0;     ///< of all free blocks [m^3]
};

class Model3D {
public:
  /// Builds the model: mass properties, principal frames, surfaces, the
  /// loads at t = 0. Throws InputError for an unknown material, a free
  /// block of non-positive density, an inverted or degenerate tetrahedron,
  /// a non-convex block, a zero plane normal, bad setup values, or blocks
  /// that overlap each other or a plane at the start by more than phi =
  /// 0.05 (a tenth of the h/8 stop; naming them).
  Model3D(std::vector<BodySpec> bodies, std::vector<PlaneSpec> planes, Setup3D setup);

  /// One step of size dt [s] (> 0). Throws RunError (naming the time and the
  /// bodies) when a contact's penetration passes h/8 (phi > 1/2), or on a
  /// non-finite state.
  void step(double dt);

  /// The stable-step bound: the smaller of initial_step_bound() and
  /// live_step_bound().
  StepBound3D step_bound() const;
  /// The bound of the last load evaluation's contacts alone, each with the
  /// normal stiffness min(k_face, F^2 / E) of its penalty force and energy
  /// (laws3d.h live_normal_stiffness); infinite without contacts.
  StepBound3D live_step_bound() const;
  /// The bound before any contact (infinite for a single block without
  /// planes: nothing to touch).
  StepBound3D initial_step_bound() const;

  double time() const { return _time; }
  std::int64_t steps() const { return _steps; }
  std::int32_t num_bodies() const { return static_cast<std::int32_t>(_kind.size()); }
  std::int32_t num_planes() const { return static_cast<std::int32_t>(_plane_point.size() / 3); }

  BodyKind kind(std::int32_t b) const { return _kind[b]; }
  std::int32_t material(std::int32_t b) const { return _material[b]; }
  double mass(std::int32_t b) const { return _bodies.m[b]; }
  double volume(std::int32_t b) const { return _volume[b]; }
  Vec3 principal_inertia(std::int32_t b) const { return get3(_inertia, b); }
  Vec3 centre(std::int32_t b) const { return get3(_bodies.x, b); }
  /// Velocity of the centre [m/s] (of a moving block: its prescribed one
  /// times the motion scale).
  Vec3 velocity(std::int32_t b) const {
    const Vec3 v = get3(_bodies.v, b);
    if (_kind[b] == BodyKind::free) return v;
    return {_motion_scale * v[0], _motion_scale * v[1], _motion_scale * v[2]};
  }
  Quat orientation(std::int32_t b) const {
    return {_q[4 * b], _q[4 * b + 1], _q[4 * b + 2], _q[4 * b + 3]};
  }
  /// World angular velocity [rad/s].
  Vec3 omega(std::int32_t b) const;
  /// World angular momentum about the centre [kg m^2/s].
  Vec3 angular_momentum(std::int32_t b) const;
  /// Force and torque (about the centre) of the current positions [N, N m]:
  /// on a prescribed or fixed body, what the free blocks put on it.
  Vec3 force(std::int32_t b) const { return get3(_bodies.f, b); }
  Vec3 torque(std::int32_t b) const { return get3(_tau, b); }
  /// Largest centre-to-vertex distance [m].
  double radius(std::int32_t b) const { return _radius[b]; }

  /// Sets a free block's velocity and angular velocity (initial conditions).
  void set_velocity(std::int32_t b, const Vec3& v, const Vec3& omega);

  /// Scales the prescribed motion of the moving blocks and planes (0 holds
  /// them: a settling phase; 1 their given velocities).
  void set_motion_scale(double s) { _motion_scale = s; }
  double motion_scale() const { return _motion_scale; }
  /// Mass-proportional damping of the free blocks [1/s] (settling): the
  /// force -rate m v and the torque -rate L on each, their power booked as
  /// dissipation. 0 = off.
  void set_mass_damping(double rate) {
    _mass_damping = rate;
    list_passes();
  }
  /// The load passes of a step, in their order, from what the scene has:
  /// gravity (g != 0), mass damping (while set), water (buoyancy and
  /// drag), block pairs (more than one block), planes (any).
  enum class LoadPass : std::uint8_t { gravity, mass_damping, water, block_pairs, planes };
  std::span<const LoadPass> passes() const { return _passes; }
  /// The passes by name, for logs and summaries.
  std::string describe_passes() const;
  /// Threads of the body-pair penalty pass (OpenMP; 1 without it). The
  /// pairs' penalty results are computed in parallel into one slot per
  /// pair, and the laws, histories and loads applied in pair order by one
  /// thread: the results are bit-identical for any count.
  void set_threads(int n);
  int threads() const { return _threads; }

  /// Solid volume of the free blocks inside the axis-aligned box [lo, hi]
  /// [m^3], exact (each block's surface clipped by the box's prism,
  /// contact::region_moments): porosity = 1 - it / the box's volume.
  double solid_volume_in_box(const Vec3& lo, const Vec3& hi) const;

  const std::string& plane_name(std::int32_t p) const { return _plane_name[p]; }
  Vec3 plane_point(std::int32_t p) const { return get3(_plane_point, p); }
  Vec3 plane_normal(std::int32_t p) const { return get3(_plane_normal, p); }
  /// Force of the blocks on plane p [N] and its moment about the plane's
  /// point [N m], current positions.
  Vec3 plane_force(std::int32_t p) const { return get3(_plane_force, p); }
  Vec3 plane_moment(std::int32_t p) const { return get3(_plane_moment, p); }
  double boundary_length() const { return _boundary_length; }
  /// The outline of plane p at its current place, for drawing: a plate's
  /// rectangle or 64-gon (outer) and its hole's (hole, empty without one);
  /// an infinite plane as a square of half side `half` [m] centred on the
  /// projection of `centre` onto it. 3 coordinates per corner, in order.
  void plane_outline(std::int32_t p, const Vec3& centre, double half, std::vector<double>& outer,
                     std::vector<double>& hole) const;
  double margin() const { return _margin; }

  /// World node positions (3 per node), block after block, and the node
  /// range of each block; tetrahedra and surface triangles by global node.
  std::span<const double> nodes() const { return _nodes; }
  std::int32_t node_begin(std::int32_t b) const { return _node_begin[b]; }
  std::int32_t node_end(std::int32_t b) const { return _node_begin[b + 1]; }
  std::span<const std::int32_t> tets() const { return _tet_global; }
  std::span<const std::int32_t> tet_body() const { return _tet_body; }

  /// The energy ledger at the current step.
  solve::Energies energies() const;
  /// Restart the balance from the current state.
  void reset_energy_balance();
  const ContactStats3D& contact_stats() const { return _stats; }
  /// The face-contact stiffness k_face of blocks a and b [N/m] (laws3d.h).
  double face_stiffness(std::int32_t a, std::int32_t b) const;

  /// Bytes the model holds (vector capacities): per body (state, mass
  /// properties, laws' scales), per mesh (reference and world nodes,
  /// tetrahedra, triangles, frames), and for contact (broad phase, unit
  /// lists, per-pair results, friction histories, plane rows).
  struct Memory {
    std::size_t bodies = 0, meshes = 0, contact = 0;
    std::int64_t num_bodies = 0, num_tets = 0, num_pairs = 0; ///< candidate pairs
    std::size_t total() const { return bodies + meshes + contact; }
  };
  Memory memory() const;

  /// Everything a run needs to continue bit for bit.
  struct Snapshot {
    double time = 0;
    std::int64_t steps = 0;
    std::vector<double> x, v, q, p, f, tau, plane_point, plane_force, plane_moment, plane_rows;
    std::vector<std::int32_t> history_pairs;
    std::vector<double> history_values;
    double work_in = 0, dissipated = 0, energy0 = 0, power = 0, power_in = 0, contact_energy = 0,
           buoyancy_energy = 0;
    bool energy0_set = false;
  };
  Snapshot snapshot() const;
  /// Restores a snapshot of this model (sizes checked: InputError otherwise).
  void restore(const Snapshot& s);

private:
  static Vec3 get3(const std::vector<double>& a, std::int32_t i) {
    return {a[3 * i], a[3 * i + 1], a[3 * i + 2]};
  }
  contact::RigidMeshView view(std::int32_t b) const;
  /// The world positions of the corners of surface triangle t of block b.
  std::array<const double*, 3> triangle(std::int32_t b, std::int32_t t) const {
    const int* tri = &_tris[3 * static_cast<std::size_t>(t)];
    const auto n0 = static_cast<std::size_t>(_node_begin[b]);
    return {&_nodes[3 * (n0 + tri[0])], &_nodes[3 * (n0 + tri[1])], &_nodes[3 * (n0 + tri[2])]};
  }
  const Law3D& law(std::int32_t ma, std::int32_t mb) const {
    return _laws[static_cast<std::size_t>(ma * _num_materials + mb)];
  }
  void place_nodes();
  void update_broad_phase();
  /// Loads at the current positions; dt_law is the step the friction
  /// springs advance over (0 at t = 0).
  void compute_loads(double dt_law);
  void list_passes();
  void gravity_loads();
  void damping_loads();
  std::vector<LoadPass> _passes;
  void body_contacts(double dt_law);
  /// Ends a contact's stick-slip spring: its energy counted as slip, its
  /// history row zeroed (the next touch is a first touch).
  void release_spring(double* row);
  /// The body-pair law of one contact (laws3d.h) with the pair's law and
  /// face stiffness, its energies and dissipation booked; row: the pair's
  /// history row (stick-slip), or null (dynamic).
  contact::law3d::PairLawResult apply_law(const contact::BodyPairResult& pen,
                                          const contact::law3d::BodyMotion& a,
                                          const contact::law3d::BodyMotion& b, const Law3D& lw,
                                          double k_face, double dt_law, double* row);
  void plane_contacts(double dt_law);
  /// Block b against the region (o, n) less the hole by its surface
  /// triangles (f = d on its part inside); false without a positive volume.
  bool plane_penetration(std::int32_t b, const double* o, const double* n,
                         const contact::LateralCut* outer, int n_outer,
                         const contact::LateralCut* hole, int n_hole, double k,
                         contact::BodyPairResult& pen) const;
  /// Block b against plate p where it reaches the band along the outline
  /// or the hole's rim (contact/plate_band3d.h); false when it does not
  /// (then plane_penetration is exact) or has no volume inside.
  bool plate_band(std::int32_t b, std::int32_t p, double k, contact::BodyPairResult& pen);
  void water_loads();
  void check_state() const;
  void kick(double h);

  Setup3D _setup;
  std::int32_t _num_materials = 0;
  std::vector<Law3D> _laws; // material x material

  // Bodies.
  std::vector<BodyKind> _kind;
  std::vector<std::int32_t> _material;
  solve::PointState<3> _bodies;                   // centres, their velocities, forces, masses
  std::vector<double> _volume, _inertia, _radius; // inertia: principal, 3 per body
  std::vector<double> _q, _p, _tau;               // quaternion, its momentum, torque: 4, 4, 3
  std::vector<double> _omega_pres;                // prescribed angular velocity, 3 per body
  std::vector<contact::BlockFaceScale> _face;
  std::vector<double> _extent_min; // smallest extent of each block [m]
  std::int32_t _num_free = 0;

  // Meshes: body-frame coordinates and world positions, 3 per node; local
  // node indices per block (views), and global ones for output.
  std::vector<std::int32_t> _node_begin, _tet_begin, _tri_begin;
  std::vector<double> _ref, _nodes;
  std::vector<int> _tets, _tris;
  std::vector<std::int32_t> _tet_global, _tet_body;
  std::vector<std::vector<contact::TetFrame>> _frames; // per block, when in contact
  // Per block: one surface triangle per face plane where the block is convex
  // (else none), and those planes at the step's positions, when in contact.
  std::vector<std::vector<int>> _face_tris;
  std::vector<std::vector<contact::FacePlane>> _planes;
  std::vector<contact::BlockBoxes> _unit_boxes; // per block, when in contact
  std::vector<double> _omega_now;               // the law pass's angular velocities [rad/s]
  std::vector<contact::Box3> _box;              // of each block now

  // Planes.
  std::vector<std::string> _plane_name;
  std::vector<double> _plane_point, _plane_normal, _plane_velocity, _plane_force, _plane_moment;
  std::vector<std::int32_t> _plane_material;
  // Plates: lateral cuts of each plane's outline and hole, relative to its
  // point (contact::LateralCut; q moves with the plane), and the in-plane
  // extents for the quick rejection.
  struct PlateCuts {
    std::vector<contact::LateralCut> outer, hole;
    double u[3] = {1, 0, 0}, v[3] = {0, 1, 0};
    PlateShape shape = PlateShape::none, hole_shape = PlateShape::none;
    double half[2] = {0, 0}, hole_half[2] = {0, 0}, hole_centre[2] = {0, 0};
  };
  std::vector<PlateCuts> _plates;
  static PlateCuts plate_cuts(const PlaneSpec& pl, double normal_length);
  std::vector<contact::LateralCut> _cut_scratch;
  // plate_band's scratch (allocation-free once warm).
  std::vector<contact::LinearField> _band_fields, _band_hole, _band_s1, _band_extra, _band_cons;
  std::vector<contact::ClipTet> _band_tets;
  std::vector<std::uint8_t> _band_wedge;
  contact::BandScratch _band_scratch;
  std::vector<double> _plane_rows; // history rows per (plane, block), law3d::history_width each
  double _boundary_length = 0;

  // Contact.
  double _margin = 0;
  contact::BroadPhase3D _broad;
  std::vector<contact::UnitCandidates> _units; // per thread
  int _threads = 1;
  // Per candidate pair of the last evaluation: 0 skipped (two non-free
  // bodies), 1 apart (release its spring), 2 its penalty result in
  // _pair_pen; and the blocks whose frames the pairs need.
  std::vector<std::uint8_t> _pair_state;
  std::vector<contact::BodyPairResult> _pair_pen;
  std::vector<std::int64_t> _pair_units;
  std::vector<std::uint8_t> _needs_frames;
  contact::FrictionHistory _history{contact::law3d::history_width};
  // A contact of the last load evaluation, for the step bound: its blocks,
  // normal and tangential stiffness [N/m], normal (on a) and point [m].
  struct LiveContact {
    std::int32_t a, b; // b < 0: plane -1 - b
    double k_n, k_t;
    Vec3 normal, point;
  };
  std::vector<LiveContact> _live;
  // The largest face of each block in its principal frame: outward normal,
  // then its centroid from the centre of mass (6 per block; the initial
  // bound's two face contacts).
  std::vector<double> _face_axes;
  // live_step_bound's scratch: per block its stiffness, contact count and
  // frequency bound.
  mutable std::vector<rigid::BlockStiffness> _bound_k;
  mutable std::vector<std::int32_t> _bound_count;
  mutable std::vector<std::pair<double, std::int32_t>> _bound_order;
  mutable StepBound3D _initial_bound;
  mutable bool _initial_bound_set = false;
  StepBound3D compute_initial_step_bound() const;
  ContactStats3D _stats;

  // Time and the ledger.
  double _time = 0;
  std::int64_t _steps = 0;
  solve::EnergyLedger _ledger;        // E(0), work and dissipation
  double _power = 0, _power_prev = 0; // dissipative power of the last two load evaluations [W]
  double _slip = 0;                   // friction slip of the last load evaluation [J]
  double _contact_energy = 0, _buoyancy_energy = 0;
  double _power_in = 0, _power_in_prev = 0; // power of the prescribed motion on the blocks [W]
  double _motion_scale = 1, _mass_damping = 0;
  bool _check_overlap = false; // refuse overlaps (the loads at t = 0)
};

} // namespace rubble::dem3d
