#pragma once
// Contact broad phase in 2D: the candidate pairs of surface triangles (and of surface triangles
// and fixed boundary segments) for the potential contact force of Eq. 3.1-3.2, found in time
// linear in the number of triangles. Thesis Sec. 3.1 uses the neighbour search of Munjiza and
// Andrews (1998, NBS); this is the same idea written from scratch: a counting sort of the
// triangles into a uniform grid of square bins as large as the largest triangle bounding box plus
// the search margin, so that two triangles that can touch sit in the same or in adjacent bins.
//
// Candidate criterion (pure kernels below): two bounding boxes are candidates when the gap
// between them is at most the margin along both axes, i.e. one box grown by the margin on every
// side overlaps the other. A triangle and a segment are candidates when the segment meets the
// triangle's box grown by the margin. Since a node may move by up to margin/2 before
// needs_rebuild() says so, two triangles approach each other by at most the margin between
// rebuilds, and a triangle and a fixed segment by at most margin/2: the list stays valid.

#include <cmath>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace rubble::contact {

/// A candidate pair: (triangle i, triangle j) with i < j, or (triangle, segment).
using IndexPair = std::pair<std::int32_t, std::int32_t>;

/// Axis-aligned bounding box: lo_x, lo_y, hi_x, hi_y.
struct Box2 {
  double lo_x, lo_y, hi_x, hi_y;
};

/// True when the gap between boxes a and b is at most `margin` along both axes. Symmetric in a
/// and b to the last bit (the same four comparisons either way round), so a pair's fate does not
/// depend on which triangle the loop sees first.
inline bool boxes_within(const Box2& a, const Box2& b, double margin) {
  return a.lo_x <= b.hi_x + margin && b.lo_x <= a.hi_x + margin && a.lo_y <= b.hi_y + margin &&
         b.lo_y <= a.hi_y + margin;
}

/// True when triangles a and b (x, y of their three corners each) are more than `margin` apart
/// along the normal of one of their six edges: a lower bound of their distance (separating
/// axes), so a pair it reports is more than `margin` apart and one it does not may still be.
/// Symmetric in a and b to the last bit. A degenerate edge gives no axis.
inline bool triangles_apart(const double* a, const double* b, double margin) {
  const auto apart_along = [margin](const double* e, int i, const double* p, const double* q) {
    const int j = (i + 1) % 3;
    const double nx = e[2 * i + 1] - e[2 * j + 1], ny = e[2 * j] - e[2 * i]; // not unit
    const double n2 = nx * nx + ny * ny;
    if (!(n2 > 0)) return false;
    double lo_p = 0, hi_p = 0, lo_q = 0, hi_q = 0;
    for (int c = 0; c < 3; ++c) {
      const double u = nx * p[2 * c] + ny * p[2 * c + 1], w = nx * q[2 * c] + ny * q[2 * c + 1];
      lo_p = c == 0 ? u : std::fmin(lo_p, u);
      hi_p = c == 0 ? u : std::fmax(hi_p, u);
      lo_q = c == 0 ? w : std::fmin(lo_q, w);
      hi_q = c == 0 ? w : std::fmax(hi_q, w);
    }
    const double gap = std::fmax(lo_q - hi_p, lo_p - hi_q);
    return gap > 0 && gap * gap > margin * margin * n2;
  };
  // Each edge's axis sees the two triangles in the same order, whichever is a.
  for (int i = 0; i < 3; ++i)
    if (apart_along(a, i, a, b) || apart_along(b, i, a, b)) return true;
  return false;
}

/// True when the closed segment p-q meets the closed box b. Separating axes: the box's two axes
/// (bounding-box test) and the segment's normal (the box's projection radius on the normal
/// against the distance of its centre from the line). A zero-length segment is a point test.
inline bool segment_meets_box(double px, double py, double qx, double qy, const Box2& b) {
  if (std::fmax(px, qx) < b.lo_x || std::fmin(px, qx) > b.hi_x) return false;
  if (std::fmax(py, qy) < b.lo_y || std::fmin(py, qy) > b.hi_y) return false;
  const double nx = py - qy, ny = qx - px; // normal of the segment's line (not unit)
  const double cx = 0.5 * (b.lo_x + b.hi_x), cy = 0.5 * (b.lo_y + b.hi_y);
  const double dist = nx * (cx - px) + ny * (cy - py);
  const double radius =
      std::fabs(nx) * 0.5 * (b.hi_x - b.lo_x) + std::fabs(ny) * 0.5 * (b.hi_y - b.lo_y);
  return std::fabs(dist) <= radius;
}

/// Diagnostics of the last build.
struct BroadPhaseStats {
  std::int64_t num_builds = 0; ///< builds since construction (the rebuild count)
  bool hashed = false;         ///< bins in a hash table (true) or a dense nx*ny array
  std::int64_t nx = 0, ny = 0; ///< grid size in bins
  std::int64_t num_bins = 0;   ///< bins stored: nx*ny (dense) or occupied bins (hashed)
  std::int32_t num_occupied_bins = 0;
  std::int32_t max_bin_occupancy = 0;
  double bin_size = 0.0;                 ///< [m]
  double origin_x = 0.0, origin_y = 0.0; ///< lower-left corner of bin (0, 0) [m]
  std::size_t num_candidates = 0;        ///< triangle pairs before the exclusions
};

/// Linked-cell broad phase for surface triangles and fixed boundary segments.
///
/// Layout: bins are a dense row-major array when nx*ny <= 4 n + 64 (n triangles), which is the
/// case for packed rubble; otherwise (blocks spread far apart) the occupied bins are numbered
/// through an open-addressing hash table of 2n..4n slots keyed by the bin coordinates. Either way
/// the memory is linear in n, never in the domain's area.
///
/// Exclusions (triangle pairs joined by an intact bond, which must not contact each other) are a
/// sorted list applied to the sorted candidates by one linear merge, so the binning loop carries
/// no test for them. An excluded pair stays in the list of pairs, marked (excluded()): releasing
/// it (a bond fails) clears its mark and moves no pair, so the callers' per-pair arrays (the
/// stick-slip history) stay aligned, at a cost in the released pairs only.
///
/// Every array is a member whose capacity is kept: once warm, build() does not allocate unless
/// the problem grows.
class BroadPhase2D {
public:
  /// Bin the triangles and find the candidate pairs.
  /// tri_nodes: 3 node ids per triangle (the surface triangles only); x: 2 coordinates per node
  /// [m]; tri_body: body id per triangle (pairs of one body are never reported); margin >= 0 [m].
  /// Throws InputError for inconsistent input, RunError for non-finite coordinates.
  void build(std::span<const std::int32_t> tri_nodes, std::span<const double> x,
             std::span<const std::int32_t> tri_body, double margin);

  /// True when build() has not run, the segments changed since, x has another size, or some
  /// node of a triangle moved more than margin/2 since the last build.
  bool needs_rebuild(std::span<const double> x) const;
  /// Part t of a team of `team` of needs_rebuild()'s check, on the calling thread (no OpenMP
  /// call): for a caller's own parallel region, each thread its part; needs_rebuild() is the "or"
  /// of the parts. Thread t checks the nodes of its range of set_node_split() when it has team + 1
  /// entries, else an equal part of the nodes. True in every part when build() has not run, the
  /// segments changed or x has another size.
  bool needs_rebuild_part(std::span<const double> x, int t, int team) const;

  /// Candidate triangle pairs (i < j) of different bodies whose boxes are at most the margin
  /// apart along both axes, sorted; those not to be evaluated are marked in excluded().
  std::span<const IndexPair> pairs() const { return _candidates; }
  /// Per pair of pairs(): 1 where no contact is to be evaluated, else 0: the excluded pairs
  /// (set_excluded_pairs) and those an edge's normal showed more than the margin apart at the
  /// build (triangles_apart), which cannot touch before the next build.
  std::span<const std::uint8_t> excluded() const { return _pair_excluded; }
  /// The pairs of pairs() marked in excluded().
  std::size_t num_excluded() const { return _num_excluded; }
  /// Of those, the pairs marked at the last build because an edge's normal showed them apart.
  std::size_t num_apart() const { return _num_apart; }
  /// Whether builds mark the pairs shown apart (on by default; off: every pair not excluded is
  /// evaluated, for tests of the exclusions alone and for comparisons). Takes effect at the
  /// next build.
  void set_mark_apart(bool on) { _mark_apart = on; }

  /// Fixed boundaries: 4 numbers per segment (x0, y0, x1, y1) [m]; a segment's id is its index.
  /// Segments do not enter the bin size. They take effect at the next build (needs_rebuild()
  /// turns true).
  void set_segments(std::span<const double> endpoints);
  std::int32_t num_segments() const { return static_cast<std::int32_t>(_seg.size() / 4); }

  /// Candidate (triangle, segment) pairs, sorted by triangle, then segment.
  std::span<const IndexPair> segment_pairs() const { return _seg_pairs; }

  /// Triangle pairs to mark excluded, sorted strictly increasing with first < second. Applied at
  /// once to the current candidates (no rebinning) and at every later build.
  void set_excluded_pairs(std::span<const IndexPair> excluded);
  /// Excluded pairs released (sorted, repeats allowed; pairs not excluded are ignored): their
  /// marks cleared at once, and they stay released at later builds. The pairs do not change.
  /// O(r log n) for r released pairs of n (the stored list is updated at the next build).
  /// Returns the number of marks cleared.
  std::size_t release_excluded_pairs(std::span<const IndexPair> released);
  /// The excluded pairs as set and released so far (sorted), whether candidates or not.
  std::vector<IndexPair> excluded_pairs() const;

  /// Threads (OpenMP) for the candidate-pair search of build() (over the bins) and for
  /// needs_rebuild() (over the nodes): n >= 1; a build of fewer than min_triangles triangles and
  /// a check of fewer than min_nodes nodes run on one thread. The pairs do not depend on n: each
  /// thread collects the pairs of a contiguous range of bins, the ranges are joined in bin order
  /// (the serial loop's order) and then sorted as before.
  void set_threads(int n, std::size_t min_triangles = 4096, std::size_t min_nodes = 16384);
  int threads() const { return _threads; }
  /// Optional: needs_rebuild()'s thread t checks the nodes with ids in
  /// [split[t], split[t + 1]) (n + 1 entries, from 0 to the number of
  /// nodes), as the caller's node loops own them; empty: equal parts.
  void set_node_split(std::span<const std::int32_t> split) {
    _node_split.assign(split.begin(), split.end());
  }

  const BroadPhaseStats& stats() const { return _stats; }
  /// Bytes held (vector capacities): arrays per triangle and bin, and
  /// arrays per candidate pair (raw, scratch, candidates, exclusion marks and lists).
  struct Memory {
    std::size_t triangles = 0, pairs = 0;
  };
  Memory memory() const;
  double margin() const { return _margin; }

private:
  struct Entry { // one triangle in bin order: what the pair loop reads, contiguous
    Box2 box;
    std::int32_t body;
    std::int32_t id;
  };

  void compute_boxes(std::span<const std::int32_t> tri_nodes, std::span<const double> x);
  void bin_dense();
  void bin_hashed();
  template <typename Coords, typename BinAt>
  void find_pairs(Coords coords, BinAt bin_at);
  template <typename Coords, typename BinAt>
  void find_pairs_in(std::int32_t b, Coords& coords, BinAt& bin_at,
                     std::vector<IndexPair>& out) const;
  void sort_pairs();
  void mark_apart(std::span<const std::int32_t> tri_nodes, std::span<const double> x);
  void apply_exclusions();
  void find_segment_pairs();
  template <typename Visit>
  void walk_segment(double u0, double v0, double u1, double v1, Visit visit) const;
  std::int32_t hashed_bin(std::int64_t ix, std::int64_t iy) const;

  double _margin = 0.0;
  BroadPhaseStats _stats;
  bool _built = false;
  bool _segments_changed = false;

  // Per triangle, in input order.
  std::vector<Box2> _box;
  std::vector<std::int32_t> _bin_of; // compact bin index
  std::vector<std::int32_t> _body_in;

  // Bins: CSR offsets into _entry; bin coordinates of each compact bin (hashed layout).
  std::vector<std::int32_t> _bin_offsets;
  std::vector<Entry> _entry;
  std::vector<std::int32_t> _bin_ix, _bin_iy;
  std::vector<std::uint64_t> _hash_key;
  std::vector<std::int32_t> _hash_val;
  std::uint64_t _hash_mask = 0;

  // Pairs: raw (unsorted) candidates, sort scratch, sorted candidates (the output) and their
  // exclusion marks; the excluded pairs (sorted) and those released since the last build.
  std::vector<IndexPair> _raw, _scratch, _candidates;
  std::vector<std::uint8_t> _pair_excluded;
  std::size_t _num_excluded = 0, _num_apart = 0;
  std::vector<std::uint8_t> _pair_apart; // per candidate: shown apart at the build
  bool _mark_apart = true;
  std::vector<std::int64_t> _count;
  std::vector<IndexPair> _excluded, _released, _excluded_next;
  // Threads: per thread, the raw pairs of its bins.
  int _threads = 1;
  std::size_t _min_par_triangles = 4096, _min_par_nodes = 16384;
  std::vector<std::vector<IndexPair>> _raw_thread;

  // Segments and their pairs.
  std::vector<double> _seg;
  std::vector<IndexPair> _seg_raw, _seg_pairs;

  // Reference positions of the triangles' nodes at the last build (for needs_rebuild).
  std::vector<std::int32_t> _ref_nodes; // in node order
  std::vector<std::int32_t> _node_split;
  std::vector<double> _ref_x;
  std::vector<std::uint8_t> _node_mark;
  std::size_t _x_size = 0;
};

} // namespace rubble::contact
