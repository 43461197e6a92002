// Linked-cell broad phase (see broad_phase.h for the criterion and the layout).
//
// Why the binning is exact: a triangle sits in the bin of its bounding-box centre. If two boxes
// of extents e_i, e_j <= e_max are within the margin m of each other, their centres are at most
// (e_i + e_j)/2 + m <= e_max + m apart along each axis, so with bins of size s >= e_max + m their
// bin coordinates differ by at most one: the bin itself and its 8 neighbours hold every partner,
// and visiting the bin, its right neighbour and the three above it (the half stencil) meets every
// pair of bins once. The bin size carries a small slack (relative 1e-6, plus a few ulps of the
// largest coordinate) so that rounding in the bin coordinates can never push a pair two bins
// apart; then the final test is the exact kernel, so the result equals the brute-force test.

#include "rubble/contact/broad_phase.h"
#include "rubble/common/parallel.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"

#include <algorithm>
#include <cassert>
#include <iterator>
#include <limits>
#include <stdexcept>

namespace rubble::contact {

namespace {

constexpr std::uint64_t empty_key = std::numeric_limits<std::uint64_t>::max();

// Slack in bin units for the segment rasterisation: visiting a few bins too many costs a little,
// missing one would lose a pair. Rounding errors in bin coordinates are below 1e-6 bins.
constexpr double walk_slack = 1e-3;

inline double centre(double lo, double hi) {
  return 0.5 * (lo + hi);
}

inline IndexPair ordered(std::int32_t a, std::int32_t b) {
  return a < b ? IndexPair{a, b} : IndexPair{b, a};
}

// Finaliser of splitmix64: spreads neighbouring bin keys over the whole table.
inline std::uint64_t mix(std::uint64_t k) {
  k ^= k >> 30;
  k *= 0xbf58476d1ce4e5b9ULL;
  k ^= k >> 27;
  k *= 0x94d049bb133111ebULL;
  k ^= k >> 31;
  return k;
}

inline std::uint64_t bin_key(std::int64_t ix, std::int64_t iy) {
  return (static_cast<std::uint64_t>(ix) << 32) | static_cast<std::uint64_t>(iy);
}

// Stable counting sort of `in` by key(pair) in [0, num_keys) into `out`; `count` is scratch.
template <typename Key>
void counting_sort(const std::vector<IndexPair>& in, std::vector<IndexPair>& out,
                   std::vector<std::int64_t>& count, std::size_t num_keys, Key key) {
  count.assign(num_keys + 1, 0);
  for (const IndexPair& p : in) ++count[static_cast<std::size_t>(key(p)) + 1];
  for (std::size_t k = 1; k <= num_keys; ++k) count[k] += count[k - 1];
  out.resize(in.size());
  for (const IndexPair& p : in)
    out[static_cast<std::size_t>(count[static_cast<std::size_t>(key(p))]++)] = p;
}

// Liang-Barsky clip of the segment (u0,v0)-(u1,v1) to [ulo,uhi] x [vlo,vhi], in place.
bool clip_segment(double& u0, double& v0, double& u1, double& v1, double ulo, double uhi,
                  double vlo, double vhi) {
  const double du = u1 - u0, dv = v1 - v0;
  double t0 = 0.0, t1 = 1.0;
  // The part of the segment with p t <= q.
  auto keep = [&](double p, double q) {
    if (p == 0.0) return q >= 0.0;
    const double r = q / p;
    if (p < 0.0) {
      if (r > t1) return false;
      t0 = std::max(t0, r);
    } else {
      if (r < t0) return false;
      t1 = std::min(t1, r);
    }
    return true;
  };
  if (!keep(-du, u0 - ulo) || !keep(du, uhi - u0) || !keep(-dv, v0 - vlo) || !keep(dv, vhi - v0))
    return false;
  const double a = u0, b = v0;
  u0 = a + t0 * du;
  v0 = b + t0 * dv;
  u1 = a + t1 * du;
  v1 = b + t1 * dv;
  return true;
}

} // namespace

void BroadPhase2D::build(std::span<const std::int32_t> tri_nodes, std::span<const double> x,
                         std::span<const std::int32_t> tri_body, double margin) {
  if (tri_nodes.size() != 3 * tri_body.size())
    throw InputError(cat("BroadPhase2D::build: ", tri_nodes.size(), " triangle node ids for ",
                         tri_body.size(), " body ids (need 3 per triangle)"));
  if (x.size() % 2 != 0)
    throw InputError(cat("BroadPhase2D::build: ", x.size(), " coordinates is not 2 per node"));
  if (tri_body.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max() / 8))
    throw InputError(cat("BroadPhase2D::build: too many triangles (", tri_body.size(), ")"));
  if (!(margin >= 0.0) || !std::isfinite(margin))
    throw InputError(cat("BroadPhase2D::build: the margin must be finite and >= 0, got ", margin));

  _built = false; // until this build completes (a throw below leaves a state to rebuild)
  _margin = margin;
  _body_in.assign(tri_body.begin(), tri_body.end());
  compute_boxes(tri_nodes, x);
  _bin_of.resize(_box.size());
  _raw.clear();
  const std::int64_t nx = _stats.nx, ny = _stats.ny;
  if (_box.empty()) {
    _bin_offsets.assign(1, 0);
    _entry.clear();
    _stats.num_bins = 0;
    _stats.num_occupied_bins = 0;
    _stats.max_bin_occupancy = 0;
  } else if (!_stats.hashed) {
    bin_dense();
    find_pairs(
        [nx](std::int32_t b) {
          return std::pair<std::int64_t, std::int64_t>{b % nx, b / nx};
        },
        [nx, ny](std::int64_t ix, std::int64_t iy) {
          return (ix < 0 || ix >= nx || iy >= ny) ? -1 : static_cast<std::int32_t>(iy * nx + ix);
        });
  } else {
    bin_hashed();
    find_pairs(
        [this](std::int32_t b) {
          return std::pair<std::int64_t, std::int64_t>{_bin_ix[static_cast<std::size_t>(b)],
                                                       _bin_iy[static_cast<std::size_t>(b)]};
        },
        [this](std::int64_t ix, std::int64_t iy) { return hashed_bin(ix, iy); });
  }
  sort_pairs();
  mark_apart(tri_nodes, x);
  apply_exclusions();
  find_segment_pairs();

  ++_stats.num_builds;
  _stats.num_candidates = _candidates.size();
  _built = true;
  _segments_changed = false;
}

void BroadPhase2D::compute_boxes(std::span<const std::int32_t> tri_nodes,
                                 std::span<const double> x) {
  const std::size_t n = tri_nodes.size() / 3;
  const auto num_nodes = static_cast<std::int64_t>(x.size() / 2);
  _box.resize(n);
  _node_mark.assign(static_cast<std::size_t>(num_nodes), 0);
  _ref_nodes.clear();
  _ref_x.clear();
  _x_size = x.size();

  double e_max = 0.0, max_abs = 0.0;
  double cx_lo = std::numeric_limits<double>::infinity(), cx_hi = -cx_lo;
  double cy_lo = cx_lo, cy_hi = cx_hi;
  bool finite = true;
  for (std::size_t t = 0; t < n; ++t) {
    Box2 b{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
           -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
    for (std::size_t k = 0; k < 3; ++k) {
      const std::int32_t v = tri_nodes[3 * t + k];
      if (v < 0 || v >= num_nodes)
        throw InputError(cat("BroadPhase2D::build: triangle ", t, " has node ", v, " outside [0, ",
                             num_nodes, ")"));
      const auto vi = static_cast<std::size_t>(v);
      const double px = x[2 * vi], py = x[2 * vi + 1];
      finite = finite && std::isfinite(px) && std::isfinite(py);
      b.lo_x = std::min(b.lo_x, px);
      b.hi_x = std::max(b.hi_x, px);
      b.lo_y = std::min(b.lo_y, py);
      b.hi_y = std::max(b.hi_y, py);
      _node_mark[vi] = 1;
    }
    _box[t] = b;
    e_max = std::max({e_max, b.hi_x - b.lo_x, b.hi_y - b.lo_y});
    max_abs = std::max(
        {max_abs, std::fabs(b.lo_x), std::fabs(b.hi_x), std::fabs(b.lo_y), std::fabs(b.hi_y)});
    const double cx = centre(b.lo_x, b.hi_x), cy = centre(b.lo_y, b.hi_y);
    cx_lo = std::min(cx_lo, cx);
    cx_hi = std::max(cx_hi, cx);
    cy_lo = std::min(cy_lo, cy);
    cy_hi = std::max(cy_hi, cy);
  }
  // The reference positions of the triangles' nodes, in node order (a
  // thread of the rebuild check takes the nodes of its id range).
  for (std::int64_t v = 0; v < num_nodes; ++v)
    if (_node_mark[static_cast<std::size_t>(v)]) {
      _ref_nodes.push_back(static_cast<std::int32_t>(v));
      _ref_x.push_back(x[2 * static_cast<std::size_t>(v)]);
      _ref_x.push_back(x[2 * static_cast<std::size_t>(v) + 1]);
    }
  if (!finite) { // rare: find the culprit for the message (std::min/max skip NaNs)
    for (std::size_t t = 0; t < n; ++t)
      for (std::size_t k = 0; k < 3; ++k) {
        const auto v = static_cast<std::size_t>(tri_nodes[3 * t + k]);
        if (!std::isfinite(x[2 * v]) || !std::isfinite(x[2 * v + 1]))
          throw RunError(cat("BroadPhase2D::build: node ", v, " of triangle ", t,
                             " has a non-finite coordinate (", x[2 * v], ", ", x[2 * v + 1], ")"));
      }
  }

  // Bin size: the largest box extent plus the margin, with the slack explained at the top.
  double s =
      (e_max + _margin) * (1.0 + 1e-6) + 16.0 * std::numeric_limits<double>::epsilon() * max_abs;
  // Blocks spread over more than 2^30 bins per axis: larger bins are still exact (only slower)
  // and keep every bin coordinate in 31 bits.
  if (n > 0) s = std::max(s, std::max(cx_hi - cx_lo, cy_hi - cy_lo) * 0x1p-30);
  if (!(s > 0.0)) s = 1.0; // all centres coincide, no extent, no margin: one bin of any size
  _stats.bin_size = s;
  _stats.origin_x = n > 0 ? cx_lo : 0.0;
  _stats.origin_y = n > 0 ? cy_lo : 0.0;
  // The same expression (c - origin) * (1/s) as the binning: it is monotone in c, so no centre
  // can land beyond the last bin.
  const double inv_s = 1.0 / s;
  _stats.nx = n > 0 ? static_cast<std::int64_t>((cx_hi - cx_lo) * inv_s) + 1 : 0;
  _stats.ny = n > 0 ? static_cast<std::int64_t>((cy_hi - cy_lo) * inv_s) + 1 : 0;
  // Packed rubble has a few triangles per bin, so nx*ny is well below n; an array of up to
  // 4n + 64 bins is cheaper than hashing and still linear in memory. Beyond that, hash.
  _stats.hashed = _stats.nx * _stats.ny > 4 * static_cast<std::int64_t>(n) + 64;
}

void BroadPhase2D::bin_dense() {
  const std::int64_t nx = _stats.nx;
  const std::size_t nb = static_cast<std::size_t>(nx * _stats.ny);
  const double ox = _stats.origin_x, oy = _stats.origin_y, inv_s = 1.0 / _stats.bin_size;
  // Counting sort with offsets shifted by one slot: counts land in [b + 2], the prefix sum makes
  // [b + 1] the start of bin b, and placing advances it to the end of bin b = start of bin b + 1,
  // which leaves the CSR offsets in [0, nb] without a second cursor array.
  _bin_offsets.assign(nb + 2, 0);
  for (std::size_t t = 0; t < _box.size(); ++t) {
    const Box2& b = _box[t];
    const auto ix = static_cast<std::int64_t>((centre(b.lo_x, b.hi_x) - ox) * inv_s);
    const auto iy = static_cast<std::int64_t>((centre(b.lo_y, b.hi_y) - oy) * inv_s);
    assert(ix >= 0 && ix < nx && iy >= 0 && iy < _stats.ny);
    const auto bin = static_cast<std::int32_t>(iy * nx + ix);
    _bin_of[t] = bin;
    ++_bin_offsets[static_cast<std::size_t>(bin) + 2];
  }
  std::int32_t occupied = 0, max_occ = 0;
  for (std::size_t b = 2; b < nb + 2; ++b) {
    occupied += _bin_offsets[b] > 0;
    max_occ = std::max(max_occ, _bin_offsets[b]);
    _bin_offsets[b] += _bin_offsets[b - 1];
  }
  _entry.resize(_box.size());
  for (std::size_t t = 0; t < _box.size(); ++t) {
    const auto slot = _bin_offsets[static_cast<std::size_t>(_bin_of[t]) + 1]++;
    _entry[static_cast<std::size_t>(slot)] = {_box[t], _body_in[t], static_cast<std::int32_t>(t)};
  }
  _bin_offsets.resize(nb + 1);
  _stats.num_bins = static_cast<std::int64_t>(nb);
  _stats.num_occupied_bins = occupied;
  _stats.max_bin_occupancy = max_occ;
}

std::int32_t BroadPhase2D::hashed_bin(std::int64_t ix, std::int64_t iy) const {
  if (ix < 0 || iy < 0 || ix >= _stats.nx || iy >= _stats.ny) return -1;
  const std::uint64_t key = bin_key(ix, iy);
  for (std::uint64_t h = mix(key) & _hash_mask;; h = (h + 1) & _hash_mask) {
    if (_hash_key[h] == key) return _hash_val[h];
    if (_hash_key[h] == empty_key) return -1;
  }
}

void BroadPhase2D::bin_hashed() {
  const std::size_t n = _box.size();
  // At most n occupied bins; a power of two >= 2n slots keeps the load below 1/2, so a probe
  // sequence is short (linear probing, expected < 2.5 slots for a miss).
  std::size_t size = 16;
  while (size < 2 * n) size *= 2;
  _hash_key.assign(size, empty_key);
  _hash_val.resize(size);
  _hash_mask = size - 1;
  _bin_ix.clear();
  _bin_iy.clear();
  const double ox = _stats.origin_x, oy = _stats.origin_y, inv_s = 1.0 / _stats.bin_size;
  for (std::size_t t = 0; t < n; ++t) {
    const Box2& b = _box[t];
    const auto ix = static_cast<std::int64_t>((centre(b.lo_x, b.hi_x) - ox) * inv_s);
    const auto iy = static_cast<std::int64_t>((centre(b.lo_y, b.hi_y) - oy) * inv_s);
    const std::uint64_t key = bin_key(ix, iy);
    std::uint64_t h = mix(key) & _hash_mask;
    while (_hash_key[h] != key && _hash_key[h] != empty_key) h = (h + 1) & _hash_mask;
    if (_hash_key[h] == empty_key) {
      _hash_key[h] = key;
      _hash_val[h] = static_cast<std::int32_t>(_bin_ix.size());
      _bin_ix.push_back(static_cast<std::int32_t>(ix));
      _bin_iy.push_back(static_cast<std::int32_t>(iy));
    }
    _bin_of[t] = _hash_val[h];
  }
  const std::size_t nb = _bin_ix.size();
  _bin_offsets.assign(nb + 2, 0);
  for (std::size_t t = 0; t < n; ++t) ++_bin_offsets[static_cast<std::size_t>(_bin_of[t]) + 2];
  std::int32_t max_occ = 0;
  for (std::size_t b = 2; b < nb + 2; ++b) {
    max_occ = std::max(max_occ, _bin_offsets[b]);
    _bin_offsets[b] += _bin_offsets[b - 1];
  }
  _entry.resize(n);
  for (std::size_t t = 0; t < n; ++t) {
    const auto slot = _bin_offsets[static_cast<std::size_t>(_bin_of[t]) + 1]++;
    _entry[static_cast<std::size_t>(slot)] = {_box[t], _body_in[t], static_cast<std::int32_t>(t)};
  }
  _bin_offsets.resize(nb + 1);
  _stats.num_bins = static_cast<std::int64_t>(nb);
  _stats.num_occupied_bins = static_cast<std::int32_t>(nb);
  _stats.max_bin_occupancy = max_occ;
}

template <typename Coords, typename BinAt>
void BroadPhase2D::find_pairs_in(std::int32_t b, Coords& coords, BinAt& bin_at,
                                 std::vector<IndexPair>& out) const {
  const double m = _margin;
  const Entry* e = _entry.data();
  const std::int32_t* off = _bin_offsets.data();
  // The half stencil: right, upper-left, up, upper-right.
  constexpr std::int64_t stencil[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
  const std::int32_t b0 = off[b], b1 = off[b + 1];
  if (b0 == b1) return;
  for (std::int32_t p = b0; p < b1; ++p)
    for (std::int32_t q = p + 1; q < b1; ++q)
      if (e[p].body != e[q].body && boxes_within(e[p].box, e[q].box, m))
        out.push_back(ordered(e[p].id, e[q].id));
  const auto [ix, iy] = coords(b);
  for (const auto& d : stencil) {
    const std::int32_t c = bin_at(ix + d[0], iy + d[1]);
    if (c < 0) continue;
    const std::int32_t c0 = off[c], c1 = off[c + 1];
    for (std::int32_t p = b0; p < b1; ++p)
      for (std::int32_t q = c0; q < c1; ++q)
        if (e[p].body != e[q].body && boxes_within(e[p].box, e[q].box, m))
          out.push_back(ordered(e[p].id, e[q].id));
  }
}

template <typename Coords, typename BinAt>
void BroadPhase2D::find_pairs(Coords coords, BinAt bin_at) {
  const auto nb = static_cast<std::int32_t>(_bin_offsets.size() - 1);
  if (_threads <= 1 || _box.size() < _min_par_triangles) {
    for (std::int32_t b = 0; b < nb; ++b) find_pairs_in(b, coords, bin_at, _raw);
    return;
  }
  // Thread t takes the t-th contiguous range of bins (static schedule without a chunk size),
  // so joining the threads' lists in thread order gives the serial loop's list.
  if (_raw_thread.size() < static_cast<std::size_t>(_threads))
    _raw_thread.resize(static_cast<std::size_t>(_threads));
  int team = 1;
  par::region(_threads, [&](int t, int size) {
    std::vector<IndexPair>& out = _raw_thread[static_cast<std::size_t>(t)];
    out.clear();
    if (t == 0) team = size;
    par::for_static(nb, [&](std::int64_t b) {
      find_pairs_in(static_cast<std::int32_t>(b), coords, bin_at, out);
    });
  });
  std::size_t total = 0;
  for (int t = 0; t < team; ++t) total += _raw_thread[static_cast<std::size_t>(t)].size();
  _raw.resize(total);
  auto at = _raw.begin();
  for (int t = 0; t < team; ++t) {
    const auto& v = _raw_thread[static_cast<std::size_t>(t)];
    at = std::copy(v.begin(), v.end(), at);
  }
}

void BroadPhase2D::set_threads(int n, std::size_t min_triangles, std::size_t min_nodes) {
  if (n < 1) throw std::invalid_argument(cat("BroadPhase2D::set_threads: ", n, " threads"));
  _threads = n;
  _min_par_triangles = min_triangles;
  _min_par_nodes = min_nodes;
}

void BroadPhase2D::sort_pairs() {
  // Two stable counting sorts (by second, then by first): linear in pairs plus triangles,
  // where a comparison sort would add a log factor.
  const std::size_t n = _box.size();
  counting_sort(_raw, _scratch, _count, n, [](const IndexPair& p) { return p.second; });
  counting_sort(_scratch, _candidates, _count, n, [](const IndexPair& p) { return p.first; });
}

void BroadPhase2D::mark_apart(std::span<const std::int32_t> tri_nodes, std::span<const double> x) {
  // Pairs whose boxes are near but which an edge's axis shows more than the
  // margin apart cannot touch before the next build either (no node moves
  // half the margin): neighbours of neighbours in a block of many bodies,
  // near misses along the diagonals of a pile. They stay in the list,
  // marked with the excluded pairs (apply_exclusions), and the contact pass
  // skips them: removed, they would pack the touching pairs into other
  // fixed blocks of the contact sums, and a resumed run (whose list is
  // rebuilt at its checkpoint) would no longer repeat the energy sums to
  // the bit.
  _pair_apart.assign(_candidates.size(), 0);
  _num_apart = 0;
  if (!_mark_apart) return;
  double a[6], b[6];
  for (std::size_t k = 0; k < _candidates.size(); ++k) {
    const IndexPair& pair = _candidates[k];
    for (int c = 0; c < 3; ++c)
      for (int d = 0; d < 2; ++d) {
        a[2 * c + d] = x[2 * static_cast<std::size_t>(tri_nodes[3 * pair.first + c]) + d];
        b[2 * c + d] = x[2 * static_cast<std::size_t>(tri_nodes[3 * pair.second + c]) + d];
      }
    if (triangles_apart(a, b, _margin)) {
      _pair_apart[k] = 1;
      ++_num_apart;
    }
  }
}

void BroadPhase2D::apply_exclusions() {
  // The pairs released since the last build leave the list first (sorted
  // first: they come in batches, each sorted).
  if (!_released.empty()) {
    std::sort(_released.begin(), _released.end());
    _excluded_next.clear();
    std::set_difference(_excluded.begin(), _excluded.end(), _released.begin(), _released.end(),
                        std::back_inserter(_excluded_next));
    _excluded.swap(_excluded_next);
    _released.clear();
  }
  // Both lists sorted: one merge marks the excluded pairs, and the pairs
  // shown apart at the build are marked with them.
  _pair_excluded.assign(_pair_apart.begin(), _pair_apart.end());
  _num_excluded = _num_apart;
  auto ex = _excluded.begin();
  for (std::size_t k = 0; k < _candidates.size() && ex != _excluded.end(); ++k) {
    while (ex != _excluded.end() && *ex < _candidates[k]) ++ex;
    if (ex != _excluded.end() && *ex == _candidates[k] && !_pair_excluded[k]) {
      _pair_excluded[k] = 1;
      ++_num_excluded;
    }
  }
}

template <typename Visit>
void BroadPhase2D::walk_segment(double u0, double v0, double u1, double v1, Visit visit) const {
  // Visit once every bin within one bin (Chebyshev) of a bin that the segment crosses: those hold
  // every triangle whose grown box the segment can meet (a grown box lies in the 3x3 block
  // around its triangle's bin). Column by column: column jx needs the rows that the segment
  // crosses in columns jx-1..jx+1 (the strip u in [jx-1, jx+2]), plus one row either side.
  // Coordinates are in bin units and already clipped to the grid and its one-bin rim.
  const double du = u1 - u0, dv = v1 - v0;
  const std::int64_t nx = _stats.nx, ny = _stats.ny;
  const auto jx_lo = std::max<std::int64_t>(
      0, static_cast<std::int64_t>(std::floor(std::min(u0, u1) - walk_slack)) - 1);
  const auto jx_hi = std::min<std::int64_t>(
      nx - 1, static_cast<std::int64_t>(std::floor(std::max(u0, u1) + walk_slack)) + 1);
  for (std::int64_t jx = jx_lo; jx <= jx_hi; ++jx) {
    double ta = 0.0, tb = 1.0;
    if (du != 0.0) {
      ta = (static_cast<double>(jx) - 1.0 - walk_slack - u0) / du;
      tb = (static_cast<double>(jx) + 2.0 + walk_slack - u0) / du;
      if (ta > tb) std::swap(ta, tb);
      ta = std::max(ta, 0.0);
      tb = std::min(tb, 1.0);
      if (ta > tb) continue;
    }
    const double va = v0 + ta * dv, vb = v0 + tb * dv;
    const auto jy_lo = std::max<std::int64_t>(
        0, static_cast<std::int64_t>(std::floor(std::min(va, vb) - walk_slack)) - 1);
    const auto jy_hi = std::min<std::int64_t>(
        ny - 1, static_cast<std::int64_t>(std::floor(std::max(va, vb) + walk_slack)) + 1);
    for (std::int64_t jy = jy_lo; jy <= jy_hi; ++jy) visit(jx, jy);
  }
}

void BroadPhase2D::find_segment_pairs() {
  _seg_raw.clear();
  _seg_pairs.clear();
  const std::size_t n = _box.size();
  const std::int32_t num_seg = num_segments();
  if (n == 0 || num_seg == 0) return;

  const double m = _margin, s = _stats.bin_size, inv_s = 1.0 / s;
  const double ox = _stats.origin_x, oy = _stats.origin_y;
  const auto nx = static_cast<double>(_stats.nx), ny = static_cast<double>(_stats.ny);
  const Entry* e = _entry.data();
  const std::int32_t* off = _bin_offsets.data();

  for (std::int32_t k = 0; k < num_seg; ++k) {
    const double* g = _seg.data() + 4 * static_cast<std::size_t>(k);
    auto test_bin = [&](std::int32_t bin) {
      for (std::int32_t p = off[bin]; p < off[bin + 1]; ++p) {
        const Box2& b = e[p].box;
        const Box2 grown{b.lo_x - m, b.lo_y - m, b.hi_x + m, b.hi_y + m};
        if (segment_meets_box(g[0], g[1], g[2], g[3], grown)) _seg_raw.push_back({e[p].id, k});
      }
    };
    // To bin units, clipped to the bins and their one-bin rim (a long floor far beyond the
    // blocks costs nothing).
    double u0 = (g[0] - ox) * inv_s, v0 = (g[1] - oy) * inv_s;
    double u1 = (g[2] - ox) * inv_s, v1 = (g[3] - oy) * inv_s;
    if (!clip_segment(u0, v0, u1, v1, -1.0 - walk_slack, nx + 1.0 + walk_slack, -1.0 - walk_slack,
                      ny + 1.0 + walk_slack))
      continue;
    if (!_stats.hashed) {
      walk_segment(u0, v0, u1, v1, [&](std::int64_t jx, std::int64_t jy) {
        test_bin(static_cast<std::int32_t>(jy * _stats.nx + jx));
      });
      continue;
    }
    // Hashed: the walk visits about 3 (|du| + |dv|) bins, most of them empty when blocks are
    // spread out; when that exceeds the occupied bins, test the occupied bins' 3x3 blocks against
    // the segment instead. Either way the bins visited are a superset of those needed.
    const double walk_cost = 3.0 * (std::fabs(u1 - u0) + std::fabs(v1 - v0)) + 9.0;
    if (walk_cost <= static_cast<double>(_stats.num_occupied_bins)) {
      walk_segment(u0, v0, u1, v1, [&](std::int64_t jx, std::int64_t jy) {
        const std::int32_t bin = hashed_bin(jx, jy);
        if (bin >= 0) test_bin(bin);
      });
    } else {
      for (std::int32_t bin = 0; bin < _stats.num_occupied_bins; ++bin) {
        const double bx = ox + (_bin_ix[static_cast<std::size_t>(bin)] - 1.0 - walk_slack) * s;
        const double by = oy + (_bin_iy[static_cast<std::size_t>(bin)] - 1.0 - walk_slack) * s;
        const double w = (3.0 + 2.0 * walk_slack) * s;
        if (segment_meets_box(g[0], g[1], g[2], g[3], {bx, by, bx + w, by + w})) test_bin(bin);
      }
    }
  }
  // Generated segment by segment: a stable sort by triangle leaves segments increasing.
  counting_sort(_seg_raw, _seg_pairs, _count, n, [](const IndexPair& p) { return p.first; });
}

namespace {
template <typename T>
std::size_t bytes(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}
} // namespace

BroadPhase2D::Memory BroadPhase2D::memory() const {
  Memory m;
  m.triangles = bytes(_box) + bytes(_bin_of) + bytes(_body_in) + bytes(_bin_offsets) +
                bytes(_entry) + bytes(_bin_ix) + bytes(_bin_iy) + bytes(_hash_key) +
                bytes(_hash_val) + bytes(_seg) + bytes(_ref_nodes) + bytes(_ref_x) +
                bytes(_node_mark) + bytes(_count);
  m.pairs = bytes(_raw) + bytes(_scratch) + bytes(_candidates) + bytes(_pair_excluded) +
            bytes(_pair_apart) + bytes(_excluded) + bytes(_released) + bytes(_excluded_next) +
            bytes(_seg_raw) + bytes(_seg_pairs);
  for (const auto& v : _raw_thread) m.pairs += bytes(v);
  return m;
}

bool BroadPhase2D::needs_rebuild(std::span<const double> x) const {
  if (!_built || _segments_changed || x.size() != _x_size) return true;
  if (_threads > 1 && _ref_nodes.size() >= _min_par_nodes) {
    par::Count far;
    par::region(_threads, [&](int t, int team) { far.add(needs_rebuild_part(x, t, team)); });
    return far.value() != 0;
  }
  return needs_rebuild_part(x, 0, 1);
}

bool BroadPhase2D::needs_rebuild_part(std::span<const double> x, int t, int team) const {
  if (!_built || _segments_changed || x.size() != _x_size) return true;
  const double limit2 = 0.25 * _margin * _margin;
  // Thread t the nodes of its id range when a split is set (the nodes its
  // caller's node loops own: their positions are in its cache), else equal
  // parts. The answer is an "or", the same in any order.
  const auto nr = static_cast<std::int64_t>(_ref_nodes.size());
  std::int64_t k0 = nr * t / team, k1 = nr * (t + 1) / team;
  if (team > 1 && _node_split.size() == static_cast<std::size_t>(team) + 1) {
    const std::int32_t* r = _ref_nodes.data();
    k0 = std::lower_bound(r, r + nr, _node_split[static_cast<std::size_t>(t)]) - r;
    k1 = std::lower_bound(r, r + nr, _node_split[static_cast<std::size_t>(t) + 1]) - r;
  }
  for (auto k = static_cast<std::size_t>(k0); k < static_cast<std::size_t>(k1); ++k) {
    const auto v = static_cast<std::size_t>(_ref_nodes[k]);
    const double dx = x[2 * v] - _ref_x[2 * k], dy = x[2 * v + 1] - _ref_x[2 * k + 1];
    // Written so that a NaN asks for a rebuild (which then reports it).
    if (!(dx * dx + dy * dy <= limit2)) return true;
  }
  return false;
}

void BroadPhase2D::set_segments(std::span<const double> endpoints) {
  if (endpoints.size() % 4 != 0)
    throw InputError(cat("BroadPhase2D::set_segments: ", endpoints.size(),
                         " numbers is not 4 per segment (x0, y0, x1, y1)"));
  if (endpoints.size() / 4 > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    throw InputError("BroadPhase2D::set_segments: too many segments");
  for (std::size_t i = 0; i < endpoints.size(); ++i)
    if (!std::isfinite(endpoints[i]))
      throw InputError(cat("BroadPhase2D::set_segments: segment ", i / 4,
                           " has a non-finite endpoint coordinate"));
  _seg.assign(endpoints.begin(), endpoints.end());
  _segments_changed = true;
}

void BroadPhase2D::set_excluded_pairs(std::span<const IndexPair> excluded) {
  for (std::size_t i = 0; i < excluded.size(); ++i) {
    if (excluded[i].first < 0 || excluded[i].first >= excluded[i].second)
      throw InputError(cat("BroadPhase2D::set_excluded_pairs: pair ", i, " (", excluded[i].first,
                           ", ", excluded[i].second, ") is not 0 <= i < j"));
    if (i > 0 && !(excluded[i - 1] < excluded[i]))
      throw InputError(cat("BroadPhase2D::set_excluded_pairs: pair ", i,
                           " is not after the one before (the list must be sorted, no repeats)"));
  }
  _excluded.assign(excluded.begin(), excluded.end());
  _released.clear();
  if (_built) apply_exclusions();
}

std::vector<IndexPair> BroadPhase2D::excluded_pairs() const {
  std::vector<IndexPair> released(_released), out;
  std::sort(released.begin(), released.end());
  std::set_difference(_excluded.begin(), _excluded.end(), released.begin(), released.end(),
                      std::back_inserter(out));
  return out;
}

std::size_t BroadPhase2D::release_excluded_pairs(std::span<const IndexPair> released) {
  std::size_t cleared = 0;
  for (std::size_t i = 0; i < released.size(); ++i) {
    if (i > 0 && released[i] < released[i - 1])
      throw InputError(cat("BroadPhase2D::release_excluded_pairs: pair ", i,
                           " is before the one before (the list must be sorted)"));
    if (i > 0 && released[i] == released[i - 1]) continue;
    _released.push_back(released[i]);
    if (!_built) continue;
    const auto it = std::lower_bound(_candidates.begin(), _candidates.end(), released[i]);
    if (it == _candidates.end() || *it != released[i]) continue;
    const auto k = static_cast<std::size_t>(it - _candidates.begin());
    std::uint8_t& mark = _pair_excluded[k];
    if (!mark || _pair_apart[k]) continue; // apart: skipped until the next build all the same
    mark = 0;
    --_num_excluded;
    ++cleared;
  }
  return cleared;
}

} // namespace rubble::contact
