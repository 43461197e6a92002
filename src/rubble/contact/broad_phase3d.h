#pragma once
// Contact broad phase of the 3D DEM (issue 22): the candidate body pairs,
// and for a candidate pair the candidate (surface triangle, tetrahedron)
// units of both orderings that potential3d's body_pair_contact evaluates.
//
// Body pairs: linked cells (the thesis's NBS of Munjiza and Andrews 1998 in
// spirit, as issue 22 asks; the 2D BroadPhase2D's scheme in 3D). Each body's
// axis-aligned box is binned by its centre into cubic cells of side at
// least the largest box extent plus the margin, so that two boxes within the
// margin of each other are in the same or in adjacent cells; the occupied
// cells are sorted by key and each looks up its 13 forward neighbours by
// binary search (memory linear in the bodies, never in the domain's
// volume). Sort-and-sweep along one axis would meet, in a basin of n
// blocks, a whole slab of about n^(2/3) bodies per body; the cells meet 27.
// Candidate criterion (boxes_within): the gap between the two boxes is at
// most the margin along each axis.
//
// Rebuild: the list stays valid while no point of any body has moved more
// than margin / 2 since the build (two bodies then approach by at most the
// margin). A point at distance r <= rho from the centre moves by at most
// |c - c_0| + rho theta, theta the angle of the rotation since the build
// (|R x - x| = 2 sin(theta / 2) |x| <= theta rho), rho the body's largest
// centre-to-vertex distance: needs_rebuild() is true once that bound passes
// margin / 2 for some body.
//
// Units of a candidate pair (candidate_units): (surface triangle of A,
// tetrahedron of B) whose boxes are within the margin (0 for exact overlap
// of the boxes), and the same with A and B swapped. A's triangles are first
// filtered against B's whole box and B's tetrahedra against A's (exact: a
// box within the margin of a tetrahedron's box is within the margin of its
// block's box), so only the elements near the overlap meet.
//
// Determinism: pairs and units are sorted (first, then second), so the
// results are bit-identical across runs, and the units come in the order of
// body_pair_contact's reference loops (the sums are the same bits).

#include "rubble/contact/broad_phase.h"
#include "rubble/contact/potential3d.h"

#include <cstdint>
#include <span>
#include <vector>

namespace rubble::contact {

/// Axis-aligned box [m].
struct Box3 {
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
};

/// True when the gap between a and b is at most margin along each axis
/// (closed boxes; symmetric in a and b to the last bit).
inline bool boxes_within(const Box3& a, const Box3& b, double margin) {
  return a.lo[0] <= b.hi[0] + margin && b.lo[0] <= a.hi[0] + margin &&
         a.lo[1] <= b.hi[1] + margin && b.lo[1] <= a.hi[1] + margin &&
         a.lo[2] <= b.hi[2] + margin && b.lo[2] <= a.hi[2] + margin;
}

/// The box of points (x y z each); an empty box at 0 for none.
Box3 box_of_points(std::span<const double> xyz);

/// The box of the nodes named by ids (x: x y z per node).
Box3 box_of_nodes(std::span<const double> x, std::span<const int> ids);

/// Diagnostics of the last build.
struct BroadPhase3DStats {
  std::int64_t num_builds = 0;
  double cell_size = 0;       ///< [m]
  std::int64_t num_cells = 0; ///< occupied cells
  std::int32_t max_cell_occupancy = 0;
  std::size_t num_pairs = 0;
};

/// Linked-cell broad phase for the bodies of the 3D DEM.
class BroadPhase3D {
public:
  /// Finds the candidate pairs. boxes: each body's box now; centres (3 per
  /// body) [m], orientations (unit quaternions w x y z, 4 per body) and
  /// radii (largest centre-to-vertex distance, 1 per body) [m]: the
  /// reference of needs_rebuild(); margin >= 0 [m]. Throws InputError for
  /// inconsistent sizes or a negative margin, RunError for non-finite boxes.
  void build(std::span<const Box3> boxes, std::span<const double> centres,
             std::span<const double> orientations, std::span<const double> radii, double margin);

  /// The largest bound |c - c_0| + rho theta over the bodies [m] (see the
  /// header comment); infinite when not built or the sizes changed.
  double max_motion(std::span<const double> centres, std::span<const double> orientations) const;
  /// True when max_motion() > margin / 2: some pair may have come within
  /// contact unlisted.
  bool needs_rebuild(std::span<const double> centres, std::span<const double> orientations) const {
    return max_motion(centres, orientations) > 0.5 * _margin;
  }

  /// Candidate body pairs (i < j), sorted.
  std::span<const IndexPair> pairs() const { return _pairs; }
  double margin() const { return _margin; }
  const BroadPhase3DStats& stats() const { return _stats; }
  /// Bytes held (vector capacities).
  std::size_t memory() const;

private:
  double _margin = 0;
  bool _built = false;
  BroadPhase3DStats _stats;
  std::vector<IndexPair> _pairs;
  // Bodies sorted by cell key, then id; the occupied cells' keys and the
  // offsets of their bodies in _sorted.
  std::vector<std::uint64_t> _key;
  std::vector<std::int32_t> _sorted;
  std::vector<std::uint64_t> _cell_key;
  std::vector<std::int32_t> _cell_start;
  std::vector<Box3> _box;
  // Reference state for the rebuild test.
  std::vector<double> _ref_centre, _ref_quat, _radius;
};

/// A block's boxes at one set of positions: its own, each surface
/// triangle's and each tetrahedron's, computed once per step for all the
/// block's pairs.
struct BlockBoxes {
  Box3 block;
  std::vector<Box3> tri, tet;
};
void block_boxes(const RigidMeshView& v, BlockBoxes& out);

/// Candidate units of one body pair (see the header comment).
struct UnitCandidates {
  std::vector<IndexPair> a_in_b; ///< (surface triangle of A, tetrahedron of B), sorted
  std::vector<IndexPair> b_in_a; ///< (surface triangle of B, tetrahedron of A), sorted
  // Scratch (kept to avoid allocations once warm).
  BlockBoxes box_a, box_b; // candidate_units on views
  std::vector<std::int32_t> tri_id, tet_id;
};

/// Fills out with the units of the pair (a, b) whose boxes are within
/// margin (>= 0) [m].
void candidate_units(const RigidMeshView& a, const RigidMeshView& b, double margin,
                     UnitCandidates& out);

/// candidate_units on the blocks' boxes (block_boxes at the same
/// positions): the same units.
void candidate_units(const BlockBoxes& a, const BlockBoxes& b, double margin, UnitCandidates& out);

} // namespace rubble::contact
