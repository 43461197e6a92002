#pragma once
// Freeze-bond points, tie groups, bond properties and the bond passes
// (thesis section 3.3, Eq. 3.6-3.12; DESIGN.md decision 1; docs/theory/bonds.md).
//
// A bond point is a pair of coincident nodes (a, b) that shares at least one
// bond facet of the mesh; it is listed once even where it belongs to two
// facets. Its tributary length l is half of each bond facet it belongs to
// (2D; in 3D a third of each triangular face: an area), its unit normal n
// the tributary-weighted mean of those facets' normals (from side a to side
// b), normalised.
//
// Tie groups: the connected components of the graph whose vertices are
// nodes and whose edges are bond points. Where three or more blocks meet,
// one group holds several coincident nodes (a-b, b-c, a-c). At every step
// the group splits into the components of its intact points; each component
// moves as one node (masses and forces summed, one acceleration), and the
// pair forces that hold it together are the least-norm solution of the
// nodes' equilibrium (reduces to MECHANICS-NOTES' two-node formula; see
// tie_pass).
//
// One step of the stepper with bonds (DESIGN.md "One explicit step"):
//   forces f (everything but the ties) incl. cohesive_pass;
//   a = f / m for every node, then tie_pass (overwrites a of bond nodes,
//   gives the holding force of every intact point);
//   release_failed (Eq. 3.6-3.8) with those holding forces;
//   v += dt a, x += dt v.
// No pass allocates; state lives in flat arrays (BondHistory) indexed by
// point. Vectors (x, f, a per node; normal, holding force, f_c0 per point)
// have gdim components.

#include "rubble/bonds/cohesive.h"
#include "rubble/graph/AdjacencyList.h"
#include "rubble/mesh/Mesh.h"

#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace rubble::bonds {

/// The bond points of a mesh and their tie groups.
struct BondPoints {
  int gdim = 2;
  std::vector<std::int32_t> node_a, node_b; ///< per point
  std::vector<double> length;               ///< tributary length l [m] (3D: area [m^2])
  std::vector<double> normal;               ///< gdim per point: unit, from side a to side b
  std::vector<std::int32_t> interface_id;   ///< per point, into Mesh::interface_names
  std::vector<std::int32_t> group;          ///< tie group of each point
  /// 2 per point: positions of node_a and node_b in group_nodes.links(group).
  std::vector<std::int32_t> local;
  graph::AdjacencyList<std::int32_t> group_nodes;  ///< group -> its nodes
  graph::AdjacencyList<std::int32_t> group_points; ///< group -> its points
  std::vector<std::int32_t> node_group;            ///< per node: its group, or -1
  /// Per bond facet (Mesh::bonds() order), nodes_per_facet entries: the
  /// point of the facet's i-th node pair (empty from make_bond_points).
  std::vector<std::int32_t> facet_points;
  int nodes_per_facet = 0;

  std::int32_t size() const { return static_cast<std::int32_t>(node_a.size()); }
  std::int32_t num_groups() const { return group_nodes.num_nodes(); }
};

/// The bond points of a mesh's bond facets (tri3 in 2D, tet4 in 3D; throws
/// rubble::InputError for other cell types or a degenerate bond facet).
BondPoints bond_points(const mesh::Mesh& mesh);

/// Bond points from given pairs (for meshes built otherwise, tests and
/// benchmarks): groups are derived from the pairs. Throws
/// rubble::InputError on a node id outside [0, num_nodes), a pair of a node
/// with itself, a repeated pair, a non-positive length or a normal that is
/// not a unit vector (within 1e-9).
BondPoints make_bond_points(int gdim, std::int32_t num_nodes, std::span<const std::int32_t> node_a,
                            std::span<const std::int32_t> node_b, std::vector<double> length,
                            std::vector<double> normal, std::vector<std::int32_t> interface_id);

// --- properties ------------------------------------------------------------

/// Random spread of the bond properties of an interface: one factor per
/// bond point multiplies sigma_cr, tau_cr and G alike (a weaker freeze bond
/// is one bonded over a smaller part of its area), keeping beta.
enum class Spread : std::uint8_t {
  none,
  lognormal, ///< factor exp(w z - w^2 / 2), z standard normal: mean 1, sd of ln = w
  uniform    ///< factor uniform in [1 - w, 1 + w], 0 <= w < 1
};

/// Bond properties of one interface group (Mesh::interface_names).
struct InterfaceProperties {
  bool bonded = true;         ///< false: the interface starts broken (contact only)
  double sigma_cr = 0;        ///< tensile strength [Pa]
  double tau_cr = 0;          ///< shear strength [Pa]
  double fracture_energy = 0; ///< G [J/m^2]
  Spread spread = Spread::none;
  double spread_width = 0; ///< w of the spread [-]
};

/// Strength of every bond point (struct of arrays).
struct PointStrengths {
  std::vector<double> sigma_cr, tau_cr, fracture_energy;
  std::vector<std::uint8_t> bonded;
  /// Per point the friction mu of Eq. 3.7, where its materials' contact
  /// law sets one; empty: LawParameters::friction for every point.
  std::vector<double> friction;
  /// Per point a squared holding force [N^2/m^2] below which the failure
  /// check cannot fail, so that it is skipped: Eq. 3.7 gives
  /// t_e <= |t| / min(1, beta), so |g| < sigma_cr l min(1, beta) keeps
  /// t_e < sigma_cr; less 1e-9 of it for the round-off of t_e (the skip
  /// changes no result). Empty: every point checked in full.
  std::vector<double> quiet_hold2;
  Strength operator[](std::int32_t p) const { return {sigma_cr[p], tau_cr[p], fracture_energy[p]}; }
  std::int32_t size() const { return static_cast<std::int32_t>(sigma_cr.size()); }
};

/// Strengths of all points from their interfaces' properties, with the
/// spread factors drawn from rubble::Random(seed), two uniforms per point in
/// point order whatever the interface's spread (so changing one interface's
/// spread does not change the draws of the others). Throws
/// rubble::InputError naming the interface when a property names an
/// interface the mesh does not have, a used interface has no properties, or
/// a value is out of range (strengths and G must be positive and finite,
/// w >= 0, and w < 1 for a uniform spread).
PointStrengths assign_strengths(const BondPoints& points,
                                std::span<const std::string> interface_names,
                                const std::map<std::string, InterfaceProperties>& properties,
                                std::uint64_t seed);

// --- state -----------------------------------------------------------------

/// History of every bond point (struct of arrays, indexed by point).
struct BondHistory {
  BondHistory() = default;
  /// Bonded points intact, points of unbonded interfaces broken.
  BondHistory(const BondPoints& points, const PointStrengths& strengths);

  int gdim = 2;
  std::vector<BondState> state;
  std::vector<double> f0;         ///< gdim per point: f_c0 (force on node b at release) [N/m]
  std::vector<double> force0;     ///< F0 of CohesiveState [N/m]
  std::vector<double> delta_f;    ///< [m]
  std::vector<double> delta_0;    ///< [m]
  std::vector<double> delta_m;    ///< [m]
  std::vector<double> mix;        ///< [-] (-1 after an un-/reloading evaluation)
  std::vector<double> dissipated; ///< [J/m]
  /// gdim per point: the holding force (on node b) locked in when the bonds
  /// froze at rest (lock_holding_forces), or empty: none. The failure check
  /// (Eq. 3.6-3.7) of an intact point acts on the change of its holding
  /// force since then; a released point softens from its whole holding
  /// force (docs/theory/bonds.md, "Bonds frozen at rest").
  std::vector<double> locked;

  std::int32_t size() const { return static_cast<std::int32_t>(state.size()); }
  /// (delta_m - delta_0) / (delta_f - delta_0): 0 intact or just
  /// released, 1 broken (points of unbonded interfaces too).
  double damage(std::int32_t p) const;
};

struct BondCounts {
  std::int32_t intact = 0, softening = 0, broken = 0;
};
BondCounts count_states(const BondHistory& h);
/// Energy dissipated by all bond points so far [J/m].
double total_dissipated(const BondHistory& h);

// --- passes ----------------------------------------------------------------

// Threads (OpenMP): tie_pass, release_failed and cohesive_pass take a
// thread count (default 1: serial, no OpenMP call at all). Their results do
// not depend on it, bit for bit:
// - tie_pass: a tie group writes only the accelerations of its own nodes
//   and the holding forces of its own points (each node is in one group),
//   so groups run on any thread; each thread has its own scratch.
// - release_failed: the check and the release of a point read only that
//   point's holding force and history and write only its history, so the
//   points are independent (the serial order of the releases changes
//   nothing); the count is an integer sum.
// - cohesive_pass: a point whose two nodes have no other point adds its
//   force to them at once (each node gets one addition, as in the serial
//   pass); the others' forces go to a buffer, and then each of their nodes
//   adds the forces of its points in point order, the same additions in the
//   same order as the serial scatter. Histories are updated in place.

/// The holding forces of every tie group of more than one point while all
/// its points are intact, as a precomputed linear map of the nodes' forces:
/// hold_p = sum_i H_pi f_i per component, H = B L^-1 R (R the rows
/// m_i / M - delta_ij of the non-root nodes, L their grounded Laplacian, B
/// the points' incidence). The pass then costs P G multiply-adds per
/// dimension instead of a union-find, a Cholesky factorisation and two
/// solves; the accelerations are those of the general path bit for bit
/// (the same sums and division), the holding forces agree with it to
/// round-off.
struct TieMaps {
  std::vector<std::int64_t> offset; ///< per group: its H in h (points x nodes), or -1
  std::vector<double> h;
  std::vector<double> mass; ///< per group: sum of its nodes' masses, in node order [kg/m]
  /// Memory of the arrays [bytes].
  std::size_t bytes() const;
};

/// The maps of the groups of more than one point, from the nodes' masses m.
TieMaps tie_maps(const BondPoints& points, std::span<const double> m);

/// Scratch buffers of tie_pass, sized once from the largest group.
struct TieWorkspace {
  TieWorkspace() = default;
  explicit TieWorkspace(const BondPoints& points);
  std::vector<std::int32_t> parent, slot;
  std::vector<double> mass, force, rhs, matrix;
  /// The tie maps the passes use for all-intact groups (shared by the
  /// threads' copies), or none: every group by the general path. They must
  /// be those of the masses the passes are given.
  std::shared_ptr<const TieMaps> maps;
  /// Threaded tie_pass: the scratch of threads 1, 2, ... (copies of this
  /// one, sharing its maps).
  std::vector<TieWorkspace> extra;
  /// At least n extra workspaces, each with this one's maps.
  void reserve_extra(const BondPoints& points, std::size_t n);
};

/// Scratch of the threaded cohesive_pass (built once from the points).
struct CohesiveWorkspace {
  CohesiveWorkspace() = default;
  explicit CohesiveWorkspace(const BondPoints& points);
  /// Per point: 1 when neither of its nodes belongs to another point (the
  /// common two-node tie group); its force is added to both nodes at once,
  /// as no other point adds to them.
  std::vector<std::uint8_t> exclusive;
  /// Every node of the other points once, in node order, and per such node
  /// its points in point order as 2 p + 1 (the node is node_b of p) or 2 p
  /// (node_a): their forces are gathered per node.
  std::vector<std::int32_t> nodes;
  graph::AdjacencyList<std::int32_t> node_points;
  std::vector<double> g;          ///< gdim per point: the force on node_b this pass [N/m]
  std::vector<std::uint8_t> push; ///< per point: 1 when g is to be gathered this pass
};

/// The tie pass. For every tie group: the components of its intact points
/// each get one acceleration, a = (sum of f) / (sum of m), written to a for
/// every node of the group (f / m for a node with no intact point); hold
/// (gdim per point) gets, for every intact point, the force g of the tie on
/// node b (-g on node a), and zero for the others. m: mass per node; f, a:
/// gdim per node (f from everything but the ties). The pair forces solve
/// node equilibrium, g_b - g_a sums = m_i a - f_i at every node, with the
/// least Euclidean norm: g_p = phi_b - phi_a with L phi = m a - f, L the
/// graph Laplacian of the component's intact points (no force circulates
/// around a closed loop of bonds). For two nodes this is
/// g = (m_b f_a - m_a f_b) / (m_a + m_b) (MECHANICS-NOTES section 3).
void tie_pass(const BondPoints& points, std::span<const BondState> state, std::span<const double> m,
              std::span<const double> f, std::span<double> a, std::span<double> hold,
              TieWorkspace& ws, int threads = 1);

/// What merge_tied_velocities changed.
struct TieMerge {
  std::int32_t components = 0; ///< tie components whose nodes had unequal velocities
  double kinetic_energy = 0.0; ///< kinetic energy the merge removed [J/m] (>= 0)
};

/// Velocities consistent with the ties: the tie pass gives the nodes of a
/// component of intact points one acceleration, not one velocity, so nodes
/// that start apart in velocity would drift apart while their bond holds no
/// force. Every component whose nodes' velocities v (gdim per node) are not
/// all equal gets the mass-weighted mean, which keeps its momentum (a
/// perfectly inelastic joining: the kinetic energy falls by the returned
/// amount); components already moving as one are left bit for bit. m: mass
/// per node; ws from the same points. Throws rubble::InputError on sizes
/// that do not match the points.
TieMerge merge_tied_velocities(const BondPoints& points, std::span<const BondState> state,
                               std::span<const double> m, std::span<double> v, TieWorkspace& ws);

/// The tie pass and then the failure check and release (release_failed) of
/// the listed tie groups only, group by group, on the calling thread (no
/// OpenMP call): for a caller's own threads, each with its part of the
/// groups and its own ws. Over parts that hold every group once the same
/// results as tie_pass then release_failed, bit for bit: a group reads and
/// writes only its own nodes and points (groups two threads share can go
/// to tie_owned and release_groups instead). release: false = no
/// failure check (bonds held). Returns the number of points released. The
/// sizes are not checked here (tie_pass and release_failed check them).
std::int32_t tie_and_release(const BondPoints& points, const PointStrengths& strengths,
                             const LawParameters& law, std::span<const double> m,
                             std::span<const double> f, std::span<double> a, std::span<double> hold,
                             double dt, bool release, BondHistory& h, TieWorkspace& ws,
                             std::span<const std::int32_t> groups);

/// Node ids [first, last): the nodes whose accelerations a caller's thread
/// writes (the default: every node).
struct NodeRange {
  std::int32_t first = 0, last = std::numeric_limits<std::int32_t>::max();
  bool has(std::int32_t n) const { return n >= first && n < last; }
};

/// The tie pass of the listed groups (no failure check), writing the
/// accelerations of their nodes in own only (hold of all their points): for
/// the groups whose nodes two threads own, each thread computes the whole
/// group (the same results: the same reads) and writes its own nodes, so
/// that neither waits for the other's accelerations. Nothing may write the
/// groups' states meanwhile (their failure checks come after: release_groups).
void tie_owned(const BondPoints& points, std::span<const BondState> state,
               std::span<const double> m, std::span<const double> f, std::span<double> a,
               std::span<double> hold, TieWorkspace& ws, std::span<const std::int32_t> groups,
               NodeRange own);

/// A thread's part of the cohesive pass, in a caller's parallel region:
/// the softening points of pts (in point order), each one's force added to
/// its nodes in own only (node b, then node a, as cohesive_pass). role per
/// entry: cohesive_own (both nodes in own: the history written at once),
/// cohesive_first (shared with another thread, this one writes its
/// history: into deferred, for apply_deferred after the region), or
/// cohesive_other (shared, the history left to the other thread). No
/// thread writes the history of a shared point meanwhile, so every thread
/// reads the same state. Returns the points this part broke (own and
/// first). The same forces and history as cohesive_pass, bit for bit.
struct CohesiveDeferred {
  std::int32_t p;
  double delta_m, mix, dissipated;
  bool alive;
};
inline constexpr std::uint8_t cohesive_own = 0, cohesive_first = 1, cohesive_other = 2;
std::int32_t cohesive_part(const BondPoints& points, const PointStrengths& strengths,
                           const LawParameters& law, std::span<const double> x, BondHistory& h,
                           std::span<double> f, std::span<const std::int32_t> pts,
                           std::span<const std::uint8_t> role, NodeRange own,
                           std::vector<CohesiveDeferred>& deferred);
void apply_deferred(BondHistory& h, std::span<const CohesiveDeferred> deferred);

/// The failure check and release (release_failed) of the points of the
/// listed groups only, from hold. Returns the number released.
std::int32_t release_groups(const BondPoints& points, const PointStrengths& strengths,
                            const LawParameters& law, std::span<const double> hold,
                            std::span<const double> m, double dt, BondHistory& h,
                            std::span<const std::int32_t> groups);

/// Throws rubble::InputError when the law's parameters are out of range
/// (friction >= 0, 0 < shift_fraction <= 0.5).
void validate(const LawParameters& law);

/// The intact points whose holding force `hold` (gdim per point) is at or
/// above their strength (Eq. 3.6-3.7), whatever is locked in: those the
/// check would fail at once without BondHistory::locked.
std::int32_t overstressed_points(const BondPoints& points, const PointStrengths& strengths,
                                 const LawParameters& law, std::span<const double> hold,
                                 const BondHistory& h);

/// The failure check (Eq. 3.6-3.7) of every intact point from its holding
/// force (its change since BondHistory::locked, when that is set), and the
/// release (Eq. 3.8, scaled to t_e = sigma_cr; frozen at rest: from the
/// whole holding force) of those that fail, with the stiffness bound max_stiffness(m_a, m_b, dt)
/// (dt <= 0: no bound; the release shift is then shift_fraction delta_f). Returns the number of
/// points released; validates law first.
std::int32_t release_failed(const BondPoints& points, const PointStrengths& strengths,
                            const LawParameters& law, std::span<const double> hold,
                            std::span<const double> m, double dt, BondHistory& h, int threads = 1);

/// Adds the cohesive force of every softening point to f (gdim per node) at
/// positions x (gdim per node), updating the history; points whose opening
/// reaches delta_f become broken. Returns the number that broke.
std::int32_t cohesive_pass(const BondPoints& points, const PointStrengths& strengths,
                           const LawParameters& law, std::span<const double> x, BondHistory& h,
                           std::span<double> f);
/// The same on `threads` threads (threads <= 1: the serial pass above);
/// ws from the same points.
std::int32_t cohesive_pass(const BondPoints& points, const PointStrengths& strengths,
                           const LawParameters& law, std::span<const double> x, BondHistory& h,
                           std::span<double> f, CohesiveWorkspace& ws, int threads);

/// Energy stored in the softening points at positions x [J/m]
/// (cohesive_stored_energy summed).
double stored_energy(const BondPoints& points, const PointStrengths& strengths,
                     const LawParameters& law, std::span<const double> x, const BondHistory& h);

/// Energy the releases so far put into the shifted cohesive law without
/// work [J/m] (release_energy summed over softening and broken points that
/// were released). The bonds' part of the energy balance: work done on the
/// bonds = stored_energy + total_dissipated - total_release_energy.
double total_release_energy(const BondPoints& points, const PointStrengths& strengths,
                            const LawParameters& law, const BondHistory& h);

/// Per bond facet, for output (io::write_bond_facets_vtu): state 0 when all
/// its points are intact, 2 when all are broken, else 1; damage the mean of
/// its points' damage. Needs points from bond_points(mesh).
void facet_states(const BondPoints& points, const BondHistory& h, std::span<std::int32_t> state,
                  std::span<double> damage);

} // namespace rubble::bonds
