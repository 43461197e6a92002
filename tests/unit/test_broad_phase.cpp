// Tests of the 2D contact broad phase (rubble::contact::BroadPhase2D) against brute force.
//
// The broad phase is a filter in front of an exact criterion (box gap <= margin, or segment meets
// the grown box), so on every configuration its answer must equal the O(n^2) test exactly: any
// difference is a pair lost or invented by the binning. No tolerance is involved in those
// comparisons; the brute force computes the boxes with the same min/max (exact) and the same
// comparisons, so the two agree to the last bit.

#include "rubble/common/error.h"
#include "rubble/common/random.h"
#include "rubble/contact/broad_phase.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <numbers>
#include <vector>

using rubble::contact::Box2;
using rubble::contact::BroadPhase2D;
using rubble::contact::IndexPair;

namespace {

// A set of surface triangles: 3 node ids each, 2 coordinates per node, one body id each.
struct Soup {
  std::vector<std::int32_t> tri;
  std::vector<double> x;
  std::vector<std::int32_t> body;
  std::int32_t num_tri() const { return static_cast<std::int32_t>(body.size()); }
};

std::int32_t add_node(Soup& s, double px, double py) {
  s.x.push_back(px);
  s.x.push_back(py);
  return static_cast<std::int32_t>(s.x.size() / 2 - 1);
}

// Random blocks: jittered, rotated rectangles split into two triangles (4 shared nodes) or lone
// triangles, of sizes spread over two decades plus a few large ones (they set the bin size), at
// centres drawn uniformly over an L x L square or from a few tight clusters.
Soup random_blocks(std::uint64_t seed, int num_blocks, double L, bool clustered,
                   bool large_blocks = true) {
  rubble::Random rng(seed);
  Soup s;
  std::vector<double> cluster;
  for (int c = 0; c < 4; ++c) cluster.insert(cluster.end(), {rng.uniform(0, L), rng.uniform(0, L)});
  for (int b = 0; b < num_blocks; ++b) {
    double cx, cy;
    if (clustered) {
      const auto c = static_cast<std::size_t>(rng.index(4));
      cx = rng.normal(cluster[2 * c], 0.05 * L);
      cy = rng.normal(cluster[2 * c + 1], 0.05 * L);
    } else {
      cx = rng.uniform(0, L);
      cy = rng.uniform(0, L);
    }
    // Log-uniform size in [0.02, 2] m, and one block in 200 ten times larger.
    double size = 0.02 * std::pow(100.0, rng.uniform());
    if (rng.index(200) == 0 && large_blocks) size *= 10.0;
    const double a = rng.uniform(0, 2 * std::numbers::pi);
    const double ca = std::cos(a), sa = std::sin(a);
    const double w = size * rng.uniform(0.3, 1.0), h = size * rng.uniform(0.3, 1.0);
    auto node = [&](double lx, double ly) {
      lx += rng.uniform(-0.1, 0.1) * size;
      ly += rng.uniform(-0.1, 0.1) * size;
      return add_node(s, cx + ca * lx - sa * ly, cy + sa * lx + ca * ly);
    };
    if (rng.index(3) == 0) {
      s.tri.insert(s.tri.end(), {node(-w / 2, -h / 2), node(w / 2, -h / 2), node(0, h / 2)});
      s.body.push_back(b);
    } else {
      const auto n0 = node(-w / 2, -h / 2), n1 = node(w / 2, -h / 2);
      const auto n2 = node(w / 2, h / 2), n3 = node(-w / 2, h / 2);
      s.tri.insert(s.tri.end(), {n0, n1, n2, n0, n2, n3});
      s.body.insert(s.body.end(), {b, b});
    }
  }
  return s;
}

std::vector<Box2> boxes(const Soup& s) {
  std::vector<Box2> out;
  for (std::int32_t t = 0; t < s.num_tri(); ++t) {
    Box2 b{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
           -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
    for (int k = 0; k < 3; ++k) {
      const auto v = static_cast<std::size_t>(s.tri[static_cast<std::size_t>(3 * t + k)]);
      b.lo_x = std::min(b.lo_x, s.x[2 * v]);
      b.hi_x = std::max(b.hi_x, s.x[2 * v]);
      b.lo_y = std::min(b.lo_y, s.x[2 * v + 1]);
      b.hi_y = std::max(b.hi_y, s.x[2 * v + 1]);
    }
    out.push_back(b);
  }
  return out;
}

// O(n^2): every pair of different bodies whose boxes are within `margin` along both axes,
// minus the excluded pairs; in lexicographic order by construction.
std::vector<IndexPair> brute_pairs(const Soup& s, double margin,
                                   const std::vector<IndexPair>& excluded = {}) {
  const auto b = boxes(s);
  std::vector<IndexPair> out;
  for (std::int32_t i = 0; i < s.num_tri(); ++i)
    for (std::int32_t j = i + 1; j < s.num_tri(); ++j) {
      const Box2 &p = b[static_cast<std::size_t>(i)], &q = b[static_cast<std::size_t>(j)];
      const bool near = p.lo_x <= q.hi_x + margin && q.lo_x <= p.hi_x + margin &&
                        p.lo_y <= q.hi_y + margin && q.lo_y <= p.hi_y + margin;
      if (near && s.body[static_cast<std::size_t>(i)] != s.body[static_cast<std::size_t>(j)] &&
          !std::binary_search(excluded.begin(), excluded.end(), IndexPair{i, j}))
        out.push_back({i, j});
    }
  return out;
}

// O(n m): every (triangle, segment) with the segment meeting the triangle's box grown by margin.
std::vector<IndexPair> brute_segment_pairs(const Soup& s, const std::vector<double>& seg,
                                           double margin) {
  const auto b = boxes(s);
  std::vector<IndexPair> out;
  for (std::int32_t t = 0; t < s.num_tri(); ++t)
    for (std::int32_t k = 0; k < static_cast<std::int32_t>(seg.size() / 4); ++k) {
      const Box2& p = b[static_cast<std::size_t>(t)];
      const double* g = seg.data() + 4 * k;
      if (rubble::contact::segment_meets_box(
              g[0], g[1], g[2], g[3],
              {p.lo_x - margin, p.lo_y - margin, p.hi_x + margin, p.hi_y + margin}))
        out.push_back({t, k});
    }
  return out;
}

std::vector<IndexPair> as_vector(std::span<const IndexPair> p) {
  return {p.begin(), p.end()};
}

void build(BroadPhase2D& bp, const Soup& s, double margin) {
  bp.build(s.tri, s.x, s.body, margin);
}

// Random segments over the square [x0, x0 + L]^2: long ones across the whole domain and beyond,
// diagonal ones, short ones, a zero-length one, and axis-aligned ones exactly on the bin
// boundaries of the grid the broad phase chose (and through bin corners).
std::vector<double> random_segments(std::uint64_t seed, double x0, double L,
                                    const rubble::contact::BroadPhaseStats& grid) {
  rubble::Random rng(seed);
  std::vector<double> seg;
  auto add = [&](double a, double b, double c, double d) { seg.insert(seg.end(), {a, b, c, d}); };
  add(x0 - 1e5, x0 + 0.3 * L, x0 + 1e5, x0 + 0.3 * L); // a floor far longer than the domain
  add(x0, x0, x0 + L, x0 + L);                         // the diagonals
  add(x0, x0 + L, x0 + L, x0);
  add(x0 - L, x0 + 2 * L, x0 + 2 * L, x0 - 0.5 * L); // crossing and leaving the domain
  add(x0 + 3 * L, x0, x0 + 3 * L, x0 + L);           // outside the domain
  const double p = x0 + rng.uniform(0, L), q = x0 + rng.uniform(0, L);
  add(p, q, p, q); // zero length
  for (int i = 0; i < 10; ++i) {
    const double a = x0 + rng.uniform(-0.2, 1.2) * L, b = x0 + rng.uniform(-0.2, 1.2) * L;
    const double len = (i % 2 ? 0.05 : 0.5) * L, ang = rng.uniform(0, 2 * std::numbers::pi);
    add(a, b, a + len * std::cos(ang), b + len * std::sin(ang));
  }
  const double s = grid.bin_size, ox = grid.origin_x, oy = grid.origin_y;
  for (std::int64_t k = -1; k <= grid.nx + 1; k += std::max<std::int64_t>(1, grid.nx / 7))
    add(ox + static_cast<double>(k) * s, oy - 2 * s, ox + static_cast<double>(k) * s,
        oy + static_cast<double>(grid.ny + 2) * s);
  for (std::int64_t k = -1; k <= grid.ny + 1; k += std::max<std::int64_t>(1, grid.ny / 7))
    add(ox - 2 * s, oy + static_cast<double>(k) * s, ox + static_cast<double>(grid.nx + 2) * s,
        oy + static_cast<double>(k) * s);
  add(ox, oy, ox + 5 * s, oy + 5 * s);                 // through bin corners at 45 degrees
  add(ox + 3 * s, oy + 1 * s, ox + 1 * s, oy + 3 * s); // and the other way
  add(ox + 2 * s, oy + 1 * s, ox + 2 * s, oy + 1 * s + 1e-3 * s); // short, on a bin boundary
  return seg;
}

// Independent segment-box test (Liang-Barsky clipping), for checking the kernel.
bool clip_meets_box(double px, double py, double qx, double qy, const Box2& b) {
  double t0 = 0, t1 = 1;
  const double d[2] = {qx - px, qy - py}, p0[2] = {px, py};
  const double lo[2] = {b.lo_x, b.lo_y}, hi[2] = {b.hi_x, b.hi_y};
  for (int a = 0; a < 2; ++a) {
    if (d[a] == 0) {
      if (p0[a] < lo[a] || p0[a] > hi[a]) return false;
      continue;
    }
    double ta = (lo[a] - p0[a]) / d[a], tb = (hi[a] - p0[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1;
}

} // namespace

TEST(BroadPhaseKernel, BoxesWithinMargin) {
  const Box2 a{0, 0, 1, 1};
  // Gap of 0.5 along x: within a margin of 0.5 (closed), not within 0.4999.
  EXPECT_TRUE(rubble::contact::boxes_within(a, {1.5, 0, 2, 1}, 0.5));
  EXPECT_FALSE(rubble::contact::boxes_within(a, {1.5, 0, 2, 1}, 0.4999));
  // Both gaps must be small: 0.1 in x but 0.6 in y.
  EXPECT_FALSE(rubble::contact::boxes_within(a, {1.1, 1.6, 2, 2}, 0.5));
  EXPECT_TRUE(rubble::contact::boxes_within(a, {1.1, 1.4, 2, 2}, 0.5));
  // Overlap and containment, with zero margin; symmetry.
  EXPECT_TRUE(rubble::contact::boxes_within(a, {0.2, 0.2, 0.3, 0.3}, 0.0));
  EXPECT_TRUE(rubble::contact::boxes_within({0.2, 0.2, 0.3, 0.3}, a, 0.0));
  EXPECT_TRUE(rubble::contact::boxes_within(a, {1, 1, 2, 2}, 0.0)); // corner contact
}

TEST(BroadPhaseKernel, SegmentMeetsBoxMatchesClipping) {
  using rubble::contact::segment_meets_box;
  const Box2 b{0, 0, 2, 1};
  EXPECT_TRUE(segment_meets_box(-1, 0.5, 3, 0.5, b));     // through
  EXPECT_TRUE(segment_meets_box(-1, 1, 3, 1, b));         // along the top edge
  EXPECT_FALSE(segment_meets_box(-1, 1.01, 3, 1.01, b));  // just above
  EXPECT_TRUE(segment_meets_box(1, 0.5, 1, 0.5, b));      // a point inside
  EXPECT_FALSE(segment_meets_box(3, 0.5, 3, 0.5, b));     // a point outside
  EXPECT_FALSE(segment_meets_box(1.5, 2.0, 3.0, 0.5, b)); // passes the corner (2, 1) outside
  EXPECT_TRUE(segment_meets_box(1.5, 2.0, 2.5, 0.0, b));  // cuts the corner
  // Random cases against an independent method. A case is skipped when the segment passes
  // within 1e-9 (relative to sizes of order 1) of a box corner or an endpoint lies within 1e-9
  // of the box: there the two methods may round differently, and the broad phase never relies
  // on agreement there (its brute force uses this same kernel).
  rubble::Random rng(7);
  int tested = 0;
  for (int i = 0; i < 20000; ++i) {
    const double px = rng.uniform(-2, 4), py = rng.uniform(-2, 3);
    const double qx = rng.uniform(-2, 4), qy = rng.uniform(-2, 3);
    const Box2 c{rng.uniform(-1, 1), rng.uniform(-1, 1), 0, 0};
    const Box2 box{c.lo_x, c.lo_y, c.lo_x + rng.uniform(0, 2), c.lo_y + rng.uniform(0, 2)};
    const double len = std::hypot(qx - px, qy - py);
    bool near = false;
    for (double cx : {box.lo_x, box.hi_x})
      for (double cy : {box.lo_y, box.hi_y}) {
        const double dist = std::fabs((qx - px) * (cy - py) - (qy - py) * (cx - px)) / len;
        near = near || dist < 1e-9;
      }
    for (double ex : {px, qx})
      for (double ey : {py, qy})
        near = near || (std::fabs(ex - box.lo_x) < 1e-9 || std::fabs(ex - box.hi_x) < 1e-9 ||
                        std::fabs(ey - box.lo_y) < 1e-9 || std::fabs(ey - box.hi_y) < 1e-9);
    if (near) continue;
    ++tested;
    ASSERT_EQ(segment_meets_box(px, py, qx, qy, box), clip_meets_box(px, py, qx, qy, box))
        << "case " << i;
  }
  EXPECT_GT(tested, 19000);
}

namespace {

// Exact distance of two triangles: 0 when they meet (an edge crosses an
// edge, or a corner lies inside the other), else the least corner-to-edge
// distance.
double point_segment(double px, double py, const double* p, const double* q) {
  const double ex = q[0] - p[0], ey = q[1] - p[1];
  const double t =
      std::clamp(((px - p[0]) * ex + (py - p[1]) * ey) / (ex * ex + ey * ey), 0.0, 1.0);
  return std::hypot(px - p[0] - t * ex, py - p[1] - t * ey);
}
double cross(const double* o, const double* a, const double* b) {
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}
bool inside(const double* p, const double* t) {
  const double c0 = cross(t, t + 2, p), c1 = cross(t + 2, t + 4, p), c2 = cross(t + 4, t, p);
  return (c0 >= 0 && c1 >= 0 && c2 >= 0) || (c0 <= 0 && c1 <= 0 && c2 <= 0);
}
double triangle_distance(const double* a, const double* b) {
  for (int i = 0; i < 3; ++i) {
    if (inside(a + 2 * i, b) || inside(b + 2 * i, a)) return 0.0;
    for (int j = 0; j < 3; ++j) {
      const double *p = a + 2 * i, *q = a + 2 * ((i + 1) % 3), *r = b + 2 * j,
                   *u = b + 2 * ((j + 1) % 3);
      if (cross(p, q, r) * cross(p, q, u) < 0 && cross(r, u, p) * cross(r, u, q) < 0) return 0.0;
    }
  }
  double d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      d = std::min(d, point_segment(a[2 * i], a[2 * i + 1], b + 2 * j, b + 2 * ((j + 1) % 3)));
      d = std::min(d, point_segment(b[2 * i], b[2 * i + 1], a + 2 * j, a + 2 * ((j + 1) % 3)));
    }
  return d;
}

} // namespace

TEST(BroadPhaseKernel, TrianglesApartIsALowerBoundOfTheDistance) {
  // Random pairs: a pair reported apart is farther than the margin (it may
  // be dropped from the candidates), symmetric to the bit; and the test is
  // not vacuous: it drops most pairs whose distance exceeds the margin.
  rubble::Random rng(9);
  int apart = 0, far = 0;
  for (int k = 0; k < 20000; ++k) {
    double a[6], b[6];
    for (double& v : a) v = rng.uniform(0, 1);
    for (double& v : b) v = rng.uniform(0, 1) + rng.uniform(-0.5, 1.5);
    const double margin = rng.uniform(0, 0.3);
    const bool ab = rubble::contact::triangles_apart(a, b, margin);
    ASSERT_EQ(ab, rubble::contact::triangles_apart(b, a, margin)) << k;
    const double d = triangle_distance(a, b);
    if (ab) {
      EXPECT_GT(d, margin) << k;
    }
    apart += ab;
    far += d > margin;
  }
  EXPECT_GT(apart, far / 2);
  // Tight for parallel edges: the diagonals of two neighbouring squares'
  // far triangles, 1/sqrt(2) apart.
  const double t2[] = {0, 0, 1, 1, 0, 1}, t3[] = {1, 0, 2, 0, 2, 1};
  EXPECT_TRUE(rubble::contact::triangles_apart(t2, t3, 0.7));
  EXPECT_FALSE(rubble::contact::triangles_apart(t2, t3, 0.71));
  // Touching triangles are never apart, whatever the margin.
  const double t1[] = {0, 0, 1, 0, 1, 1};
  EXPECT_FALSE(rubble::contact::triangles_apart(t1, t2, 0.0));
  EXPECT_FALSE(rubble::contact::triangles_apart(t1, t3, 0.0));
}

TEST(BroadPhase, RandomMatchesBruteForce) {
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    for (const bool clustered : {false, true}) {
      const Soup s = random_blocks(seed, 1500, 40.0, clustered);
      for (const double margin : {0.0, 0.05, 0.5}) {
        BroadPhase2D bp;
        build(bp, s, margin);
        const auto expected = brute_pairs(s, margin);
        ASSERT_EQ(as_vector(bp.pairs()), expected)
            << "seed " << seed << " clustered " << clustered << " margin " << margin;
        EXPECT_FALSE(bp.stats().hashed); // packed enough for the dense layout
        EXPECT_EQ(bp.stats().num_candidates, expected.size());
        // Not trivially passing: the configuration has pairs, and most triangles are not paired
        // with most others.
        EXPECT_GT(expected.size(), 100u);
        EXPECT_LT(expected.size(), 100u * static_cast<std::size_t>(s.num_tri()));
        // Marked: exactly the pairs an edge's normal shows more than the margin apart.
        std::size_t apart = 0;
        for (std::size_t k = 0; k < expected.size(); ++k) {
          double ti[6], tj[6];
          for (int c = 0; c < 3; ++c)
            for (int d = 0; d < 2; ++d) {
              ti[2 * c + d] =
                  s.x[2 * static_cast<std::size_t>(s.tri[3 * expected[k].first + c]) + d];
              tj[2 * c + d] =
                  s.x[2 * static_cast<std::size_t>(s.tri[3 * expected[k].second + c]) + d];
            }
          const bool a = rubble::contact::triangles_apart(ti, tj, margin);
          ASSERT_EQ(bp.excluded()[k], a ? 1 : 0) << k;
          apart += a;
        }
        EXPECT_EQ(bp.num_apart(), apart);
        EXPECT_EQ(bp.num_excluded(), apart);
      }
    }
  }
}

TEST(BroadPhase, SpreadOutBlocksUseHashedBinsAndMatchBruteForce) {
  // Four patches of blocks 1e4 m apart: a dense grid would need ~1e7 bins. No large blocks, so
  // that each patch covers some 50 bins and a short segment is walked bin by bin.
  const Soup s = random_blocks(11, 1200, 20.0, false, false);
  // Shift whole blocks (by body) so that no block is torn apart.
  Soup t = s;
  for (std::int32_t tri = 0; tri < s.num_tri(); ++tri) {
    const int patch = s.body[static_cast<std::size_t>(tri)] % 4;
    for (int k = 0; k < 3; ++k) {
      const auto v = static_cast<std::size_t>(s.tri[static_cast<std::size_t>(3 * tri + k)]);
      t.x[2 * v] = s.x[2 * v] + 1e4 * (patch % 2);
      t.x[2 * v + 1] = s.x[2 * v + 1] + 1e4 * (patch / 2);
    }
  }
  BroadPhase2D bp;
  build(bp, t, 0.05);
  EXPECT_TRUE(bp.stats().hashed);
  // Memory linear in the triangles: no more bins than triangles.
  EXPECT_LE(bp.stats().num_bins, t.num_tri());
  const auto expected = brute_pairs(t, 0.05);
  EXPECT_GT(expected.size(), 100u);
  EXPECT_EQ(as_vector(bp.pairs()), expected);

  // Segments in the hashed layout: short ones (walked bin by bin) and long ones (occupied bins
  // tested instead), against brute force.
  std::vector<double> seg = random_segments(12, 0.0, 1e4 + 20.0, bp.stats());
  for (double y : {0.3, 5.0, 1e4 + 5.0, 1e4 + 13.0})
    seg.insert(seg.end(), {2.0, y, 6.0, y + 1.0}); // short, inside a patch
  bp.set_segments(seg);
  build(bp, t, 0.05);
  const auto expected_seg = brute_segment_pairs(t, seg, 0.05);
  EXPECT_GT(expected_seg.size(), 50u);
  EXPECT_EQ(as_vector(bp.segment_pairs()), expected_seg);
}

TEST(BroadPhase, SameBodyPairsNeverReported) {
  // Few bodies, many triangles each: most near pairs are same-body pairs.
  Soup s = random_blocks(21, 1500, 15.0, true);
  for (auto& b : s.body) b %= 3;
  BroadPhase2D bp;
  build(bp, s, 0.1);
  for (const auto& [i, j] : bp.pairs())
    ASSERT_NE(s.body[static_cast<std::size_t>(i)], s.body[static_cast<std::size_t>(j)]);
  EXPECT_EQ(as_vector(bp.pairs()), brute_pairs(s, 0.1));
  // One body: nothing at all.
  std::fill(s.body.begin(), s.body.end(), 4);
  build(bp, s, 0.1);
  EXPECT_TRUE(bp.pairs().empty());
}

// The pairs of the list not marked excluded.
std::vector<IndexPair> unexcluded(const BroadPhase2D& bp) {
  std::vector<IndexPair> out;
  for (std::size_t k = 0; k < bp.pairs().size(); ++k)
    if (!bp.excluded()[k]) out.push_back(bp.pairs()[k]);
  return out;
}

TEST(BroadPhase, ExcludedPairsAreMarkedAndReleased) {
  const Soup s = random_blocks(31, 1500, 30.0, false);
  const double margin = 0.05;
  const auto all = brute_pairs(s, margin);
  ASSERT_GT(all.size(), 200u);
  // Exclude every third candidate, plus pairs that are no candidates at all (harmless).
  std::vector<IndexPair> excluded;
  for (std::size_t k = 0; k < all.size(); k += 3) excluded.push_back(all[k]);
  const std::size_t marked = excluded.size();
  excluded.push_back({0, s.num_tri() + 5});
  std::sort(excluded.begin(), excluded.end());

  BroadPhase2D bp;
  bp.set_mark_apart(false); // the exclusions alone (the apart marks: RandomMatchesBruteForce)
  bp.set_excluded_pairs(excluded);
  build(bp, s, margin);
  // Every candidate stays in the list; the excluded ones are marked.
  EXPECT_EQ(as_vector(bp.pairs()), all);
  ASSERT_EQ(bp.excluded().size(), all.size());
  EXPECT_EQ(bp.num_excluded(), marked);
  EXPECT_EQ(unexcluded(bp), brute_pairs(s, margin, excluded));
  EXPECT_EQ(bp.stats().num_candidates, all.size());
  for (std::size_t k = 0; k < all.size(); ++k)
    ASSERT_EQ(bp.excluded()[k] != 0, std::binary_search(excluded.begin(), excluded.end(), all[k]));
  EXPECT_EQ(bp.excluded_pairs(), excluded);

  // A bond breaks: the exclusions change and apply at once, without a rebuild.
  const auto builds = bp.stats().num_builds;
  excluded.erase(excluded.begin());
  bp.set_excluded_pairs(excluded);
  EXPECT_EQ(bp.stats().num_builds, builds);
  EXPECT_EQ(unexcluded(bp), brute_pairs(s, margin, excluded));

  // Released one by one (with a repeat, a pair not excluded and one that is
  // no candidate): the marks cleared at once, the list of pairs unmoved
  // (the same storage, the same order), and the release kept by a rebuild.
  const IndexPair* data = bp.pairs().data();
  const std::vector<IndexPair> released{
      excluded[1], excluded[1], excluded[4], all[1], {0, s.num_tri() + 5}};
  const std::size_t before = bp.num_excluded();
  std::vector<IndexPair> sorted_released = released;
  std::sort(sorted_released.begin(), sorted_released.end());
  const std::size_t cleared = bp.release_excluded_pairs(sorted_released);
  const bool first_is_candidate = std::binary_search(all.begin(), all.end(), excluded[1]);
  const bool second_is_candidate = std::binary_search(all.begin(), all.end(), excluded[4]);
  ASSERT_TRUE(first_is_candidate || second_is_candidate); // a mark to clear
  EXPECT_EQ(cleared, std::size_t{first_is_candidate} + std::size_t{second_is_candidate});
  EXPECT_EQ(bp.num_excluded(), before - cleared);
  EXPECT_EQ(bp.pairs().data(), data);
  EXPECT_EQ(as_vector(bp.pairs()), all);
  std::vector<IndexPair> still;
  std::set_difference(excluded.begin(), excluded.end(), sorted_released.begin(),
                      sorted_released.end(), std::back_inserter(still));
  EXPECT_EQ(bp.excluded_pairs(), still);
  EXPECT_EQ(unexcluded(bp), brute_pairs(s, margin, still));
  EXPECT_EQ(bp.release_excluded_pairs(sorted_released), 0u); // released already
  build(bp, s, margin);
  EXPECT_EQ(unexcluded(bp), brute_pairs(s, margin, still));
  EXPECT_EQ(bp.excluded_pairs(), still);

  bp.set_excluded_pairs({});
  EXPECT_EQ(unexcluded(bp), all);
  EXPECT_EQ(bp.num_excluded(), 0u);

  // Bad lists are refused.
  const std::vector<IndexPair> unsorted{{1, 5}, {0, 3}}, repeated{{0, 3}, {0, 3}}, reversed{{4, 2}};
  EXPECT_THROW(bp.set_excluded_pairs(unsorted), rubble::InputError);
  EXPECT_THROW(bp.set_excluded_pairs(repeated), rubble::InputError);
  EXPECT_THROW(bp.set_excluded_pairs(reversed), rubble::InputError);
  EXPECT_THROW(bp.release_excluded_pairs(unsorted), rubble::InputError);
}

TEST(BroadPhaseSegments, RandomMatchesBruteForce) {
  for (const std::uint64_t seed : {41u, 42u}) {
    for (const bool clustered : {false, true}) {
      const double L = 30.0, margin = 0.05;
      const Soup s = random_blocks(seed, 1200, L, clustered);
      BroadPhase2D bp;
      build(bp, s, margin); // to learn the grid, so that segments can lie on bin boundaries
      const auto grid = bp.stats();
      const std::vector<double> seg = random_segments(seed, 0.0, L, grid);
      bp.set_segments(seg);
      build(bp, s, margin);
      // The segments (one of them 2e5 m long) do not enter the bin size.
      EXPECT_EQ(bp.stats().bin_size, grid.bin_size);
      EXPECT_EQ(bp.stats().nx, grid.nx);
      const auto expected = brute_segment_pairs(s, seg, margin);
      EXPECT_GT(expected.size(), 100u);
      ASSERT_EQ(as_vector(bp.segment_pairs()), expected) << "seed " << seed;
      // The triangle pairs are unaffected by the segments.
      EXPECT_EQ(as_vector(bp.pairs()), brute_pairs(s, margin));
    }
  }
}

TEST(BroadPhaseSegments, AxisAlignedOnEveryBinBoundary) {
  // A regular lattice of small triangles and a segment on every bin boundary line, where a
  // rasterisation that rounds the wrong way would skip a row or a column of bins.
  Soup s;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) {
      const double px = 0.25 * i, py = 0.25 * j;
      const auto a = add_node(s, px, py), b = add_node(s, px + 0.2, py),
                 c = add_node(s, px, py + 0.2);
      s.tri.insert(s.tri.end(), {a, b, c});
      s.body.push_back(i * 40 + j);
    }
  BroadPhase2D bp;
  build(bp, s, 0.01);
  const auto g = bp.stats();
  std::vector<double> seg;
  for (std::int64_t k = -1; k <= g.nx + 1; ++k) {
    const double u = g.origin_x + static_cast<double>(k) * g.bin_size;
    seg.insert(seg.end(), {u, -5.0, u, 15.0});
  }
  for (std::int64_t k = -1; k <= g.ny + 1; ++k) {
    const double v = g.origin_y + static_cast<double>(k) * g.bin_size;
    seg.insert(seg.end(), {15.0, v, -5.0, v});
  }
  bp.set_segments(seg);
  build(bp, s, 0.01);
  const auto expected = brute_segment_pairs(s, seg, 0.01);
  EXPECT_GT(expected.size(), 1000u);
  EXPECT_EQ(as_vector(bp.segment_pairs()), expected);
}

TEST(BroadPhaseRebuild, MarginCoversMotionBelowHalfMargin) {
  const double margin = 0.04;
  const Soup s = random_blocks(51, 1500, 30.0, false);
  BroadPhase2D bp;
  EXPECT_TRUE(bp.needs_rebuild(s.x)); // never built
  const std::vector<double> seg{-1.0, 0.5, 31.0, 0.5, 12.0, -1.0, 14.0, 31.0};
  bp.set_segments(seg);
  build(bp, s, margin);
  EXPECT_FALSE(bp.needs_rebuild(s.x));
  EXPECT_EQ(bp.stats().num_builds, 1);
  const auto old_pairs = as_vector(bp.pairs());
  const auto old_seg_pairs = as_vector(bp.segment_pairs());

  // Every node moves by 0.999 margin/2 in a random direction (the worst case for a pair is two
  // nodes moving toward each other): no rebuild is asked for, and every pair that touches now
  // (zero-margin brute force) is in the old list.
  rubble::Random rng(52);
  Soup moved = s;
  for (std::size_t v = 0; v < s.x.size() / 2; ++v) {
    const double a = rng.uniform(0, 2 * std::numbers::pi), r = 0.999 * 0.5 * margin;
    moved.x[2 * v] += r * std::cos(a);
    moved.x[2 * v + 1] += r * std::sin(a);
  }
  EXPECT_FALSE(bp.needs_rebuild(moved.x));
  const auto touching = brute_pairs(moved, 0.0);
  EXPECT_GT(touching.size(), 100u);
  for (const auto& p : touching)
    ASSERT_TRUE(std::binary_search(old_pairs.begin(), old_pairs.end(), p))
        << p.first << " " << p.second;
  const auto touching_seg = brute_segment_pairs(moved, seg, 0.0);
  EXPECT_GT(touching_seg.size(), 10u);
  for (const auto& p : touching_seg)
    ASSERT_TRUE(std::binary_search(old_seg_pairs.begin(), old_seg_pairs.end(), p));

  // One node a little beyond margin/2: rebuild.
  moved.x[10] = s.x[10] + 0.501 * margin;
  EXPECT_TRUE(bp.needs_rebuild(moved.x));
  build(bp, moved, margin);
  EXPECT_EQ(bp.stats().num_builds, 2);
  EXPECT_FALSE(bp.needs_rebuild(moved.x));
  // New segments, or positions of another size, also ask for a rebuild.
  bp.set_segments(seg);
  EXPECT_TRUE(bp.needs_rebuild(moved.x));
  build(bp, moved, margin);
  std::vector<double> more = moved.x;
  more.insert(more.end(), {0.0, 0.0});
  EXPECT_TRUE(bp.needs_rebuild(more));
  // A NaN coordinate asks for a rebuild, and the rebuild reports it.
  std::vector<double> bad = moved.x;
  bad[static_cast<std::size_t>(2 * moved.tri[7])] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(bp.needs_rebuild(bad));
  EXPECT_THROW(bp.build(moved.tri, bad, moved.body, margin), rubble::RunError);
}

// needs_rebuild_part (the threaded step's check, each thread its part):
// the parts of a team, with and without a node split, are the whole check.
// Moved: one node at a time, every node in turn (so the one far node falls in
// every part in turn), beyond margin/2 (a rebuild) or just within (none).
TEST(BroadPhaseRebuild, PartsOfTheCheckAreTheWholeCheck) {
  const double margin = 0.04;
  const Soup s = random_blocks(53, 400, 12.0, false);
  BroadPhase2D bp;
  for (int team = 1; team <= 3; ++team)
    for (int t = 0; t < team; ++t) EXPECT_TRUE(bp.needs_rebuild_part(s.x, t, team)); // not built
  build(bp, s, margin);
  const auto nn = static_cast<std::int32_t>(s.x.size() / 2);
  auto any_part = [&](const std::vector<double>& x, int team) {
    bool far = false;
    for (int t = 0; t < team; ++t) far = far || bp.needs_rebuild_part(x, t, team);
    return far;
  };
  for (int split = 0; split < 2; ++split) {
    // A node split of 3 uneven parts (node ids [0, nn / 5), [nn / 5, nn / 2), [nn / 2, nn)).
    if (split == 1) bp.set_node_split(std::vector<std::int32_t>{0, nn / 5, nn / 2, nn});
    for (std::int32_t v = 0; v < nn; ++v) {
      for (const double f : {0.499, 0.501}) {
        std::vector<double> x = s.x;
        x[2 * static_cast<std::size_t>(v) + 1] += f * margin;
        const bool whole = bp.needs_rebuild(x);
        // A node of no triangle never asks (random_blocks: every node is in one).
        EXPECT_EQ(whole, f > 0.5) << "node " << v;
        for (int team = 1; team <= 3; ++team)
          EXPECT_EQ(any_part(x, team), whole) << "node " << v << ", team " << team;
      }
    }
  }
}

TEST(BroadPhaseRebuild, KeepsCapacityWhenWarm) {
  const Soup s = random_blocks(61, 800, 20.0, false);
  BroadPhase2D bp;
  const std::vector<double> seg{-1.0, 0.5, 21.0, 0.5};
  bp.set_segments(seg);
  build(bp, s, 0.05);
  const IndexPair* p = bp.pairs().data();
  const IndexPair* q = bp.segment_pairs().data();
  ASSERT_FALSE(bp.pairs().empty());
  ASSERT_FALSE(bp.segment_pairs().empty());
  // Same configuration again: the output arrays are reused, not reallocated.
  build(bp, s, 0.05);
  EXPECT_EQ(bp.pairs().data(), p);
  EXPECT_EQ(bp.segment_pairs().data(), q);
}

TEST(BroadPhaseDegenerate, ZeroAndOneTriangle) {
  BroadPhase2D bp;
  const std::vector<double> seg{-1.0, 0.0, 1.0, 0.0};
  bp.set_segments(seg);
  const std::vector<double> x{0.0, 0.0, 1.0, 0.0, 0.0, 1.0};
  bp.build({}, x, {}, 0.1);
  EXPECT_TRUE(bp.pairs().empty());
  EXPECT_TRUE(bp.segment_pairs().empty());
  EXPECT_EQ(bp.stats().num_bins, 0);
  EXPECT_FALSE(bp.needs_rebuild(x));
  bp.build({}, {}, {}, 0.0);
  EXPECT_TRUE(bp.pairs().empty());

  const std::vector<std::int32_t> tri{0, 1, 2}, body{0};
  bp.build(tri, x, body, 0.1);
  EXPECT_TRUE(bp.pairs().empty());
  EXPECT_EQ(bp.stats().num_occupied_bins, 1);
  // The segment y = 0 runs along the triangle's lower edge; a segment at y = -0.2 is beyond the
  // margin of 0.1, one at y = -0.1 just within it (closed criterion; -0.1 = 0 - 0.1 exactly).
  const std::vector<double> seg2{-1.0, 0.0, 1.0, 0.0, -1.0, -0.2, 1.0, -0.2, 0.5, -0.1, 0.6, -0.1};
  bp.set_segments(seg2);
  bp.build(tri, x, body, 0.1);
  EXPECT_EQ(as_vector(bp.segment_pairs()), (std::vector<IndexPair>{{0, 0}, {0, 2}}));
}

TEST(BroadPhaseDegenerate, CoincidentTriangles) {
  // n triangles on top of each other in 5 bodies: every pair of different bodies is a candidate,
  // n(n-1)/2 minus the same-body pairs: with n = 500 and 100 per body, 124750 - 5 * 4950.
  Soup s;
  for (int t = 0; t < 500; ++t) {
    const auto a = add_node(s, 1.0, 2.0), b = add_node(s, 1.5, 2.0), c = add_node(s, 1.0, 2.7);
    s.tri.insert(s.tri.end(), {a, b, c});
    s.body.push_back(t % 5);
  }
  BroadPhase2D bp;
  build(bp, s, 0.0);
  EXPECT_EQ(bp.pairs().size(), 124750u - 5u * 4950u);
  EXPECT_EQ(bp.stats().num_occupied_bins, 1);
  EXPECT_EQ(bp.stats().max_bin_occupancy, 500);
  EXPECT_EQ(as_vector(bp.pairs()), brute_pairs(s, 0.0));

  // Zero-size triangles at one point and no margin: no length scale at all.
  for (double& v : s.x) v = 3.0;
  build(bp, s, 0.0);
  EXPECT_EQ(bp.pairs().size(), 124750u - 5u * 4950u);
  EXPECT_GT(bp.stats().bin_size, 0.0);
}

TEST(BroadPhaseDegenerate, FlatCloud) {
  // All nodes on one line (zero-height triangles): one row of bins.
  rubble::Random rng(71);
  Soup s;
  for (int t = 0; t < 2000; ++t) {
    const double px = rng.uniform(0, 100), w = rng.uniform(0.01, 0.2);
    const auto a = add_node(s, px, 4.0), b = add_node(s, px + w, 4.0),
               c = add_node(s, px + 0.5 * w, 4.0);
    s.tri.insert(s.tri.end(), {a, b, c});
    s.body.push_back(t / 2);
  }
  BroadPhase2D bp;
  build(bp, s, 0.01);
  EXPECT_EQ(bp.stats().ny, 1);
  const auto expected = brute_pairs(s, 0.01);
  EXPECT_GT(expected.size(), 1000u);
  EXPECT_EQ(as_vector(bp.pairs()), expected);
  const std::vector<double> seg{50.0, 4.0, 50.0, 5.0, -1.0, 4.0, 101.0, 4.0};
  bp.set_segments(seg);
  build(bp, s, 0.01);
  EXPECT_EQ(as_vector(bp.segment_pairs()), brute_segment_pairs(s, seg, 0.01));
}

TEST(BroadPhaseDegenerate, FarFromOrigin) {
  // The same blocks 1e6 m from the origin (ulp 1.2e-10 m there, blocks 0.02-20 m).
  for (const double offset : {1e6, -3e6}) {
    Soup s = random_blocks(81, 1500, 30.0, false);
    for (double& v : s.x) v += offset;
    BroadPhase2D bp;
    build(bp, s, 0.05);
    const auto expected = brute_pairs(s, 0.05);
    EXPECT_GT(expected.size(), 100u);
    EXPECT_EQ(as_vector(bp.pairs()), expected);
    const std::vector<double> seg = random_segments(82, offset, 30.0, bp.stats());
    bp.set_segments(seg);
    build(bp, s, 0.05);
    EXPECT_EQ(as_vector(bp.segment_pairs()), brute_segment_pairs(s, seg, 0.05));
  }
}

TEST(BroadPhaseDegenerate, ExtremeSpread) {
  // Millimetre triangles in two groups 1e7 m apart: 1e10 bins of the natural size per axis. The
  // bins grow to keep 2^30 per axis (still exact, hashed, and linear in memory).
  rubble::Random rng(91);
  Soup s;
  for (int t = 0; t < 600; ++t) {
    const double px = rng.uniform(0, 0.05) + (t % 2) * 1e7, py = rng.uniform(0, 0.05);
    const auto a = add_node(s, px, py), b = add_node(s, px + 1e-3, py),
               c = add_node(s, px, py + 1e-3);
    s.tri.insert(s.tri.end(), {a, b, c});
    s.body.push_back(t);
  }
  BroadPhase2D bp;
  build(bp, s, 1e-4);
  EXPECT_TRUE(bp.stats().hashed);
  EXPECT_LE(bp.stats().nx, (std::int64_t{1} << 30) + 1);
  EXPECT_LE(bp.stats().num_bins, s.num_tri());
  const auto expected = brute_pairs(s, 1e-4);
  EXPECT_GT(expected.size(), 50u);
  EXPECT_EQ(as_vector(bp.pairs()), expected);
}

TEST(BroadPhaseDegenerate, BadInputIsRefused) {
  BroadPhase2D bp;
  const std::vector<double> x{0.0, 0.0, 1.0, 0.0, 0.0, 1.0};
  const std::vector<std::int32_t> tri{0, 1, 2}, body{0}, bad_tri{0, 1, 3}, two_bodies{0, 1};
  EXPECT_THROW(bp.build(tri, x, two_bodies, 0.1), rubble::InputError);
  EXPECT_THROW(bp.build(bad_tri, x, body, 0.1), rubble::InputError);
  EXPECT_THROW(bp.build(tri, x, body, -0.1), rubble::InputError);
  EXPECT_THROW(bp.build(tri, std::span<const double>(x).first(5), body, 0.1), rubble::InputError);
  const std::vector<double> odd{0.0, 0.0, 1.0};
  EXPECT_THROW(bp.set_segments(odd), rubble::InputError);
}
