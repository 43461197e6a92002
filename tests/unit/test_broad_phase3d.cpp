// Tests of the 3D broad phase (rubble/contact/broad_phase3d.h): body pairs
// against an O(n^2) brute force on random boxes (identical sets), the
// margin, the rebuild bound and its validity under random rigid motions,
// the candidate units against brute force with the pair's sums unchanged to
// the bit, and the per-tetrahedron frames of potential3d giving the same
// bits as the kernel on coordinates.

#include "rubble/common/error.h"
#include "rubble/common/random.h"
#include "rubble/contact/broad_phase3d.h"
#include "rubble/contact/potential3d.h"
#include "rubble/rigid/rotation3d.h"
#include "tests/support3d/blocks3d.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

namespace {

using rubble::contact::BodyPairResult;
using rubble::contact::Box3;
using rubble::contact::BroadPhase3D;
using rubble::contact::IndexPair;
using rubble::contact::RigidMeshView;
using V3 = std::array<double, 3>;

std::vector<IndexPair> brute_force(const std::vector<Box3>& boxes, double margin) {
  std::vector<IndexPair> out;
  for (std::size_t i = 0; i < boxes.size(); ++i)
    for (std::size_t j = i + 1; j < boxes.size(); ++j)
      if (rubble::contact::boxes_within(boxes[i], boxes[j], margin))
        out.emplace_back(static_cast<std::int32_t>(i), static_cast<std::int32_t>(j));
  return out;
}

struct Bodies {
  std::vector<Box3> boxes;
  std::vector<double> centres, quats, radii;
};

/// n random boxes in a cube of side `domain`, extents in [lo, hi] (a few
/// up to `big`), identity orientations.
Bodies random_boxes(rubble::Random& rng, int n, double domain, double lo, double hi,
                    double big = 0) {
  Bodies b;
  for (int i = 0; i < n; ++i) {
    Box3 x;
    for (int d = 0; d < 3; ++d) {
      const double c = rng.uniform(0, domain);
      const double e = (big > 0 && i % 50 == 0) ? big : rng.uniform(lo, hi);
      x.lo[d] = c - 0.5 * e * rng.uniform(0.5, 1.0);
      x.hi[d] = c + 0.5 * e * rng.uniform(0.5, 1.0);
      b.centres.push_back(c);
    }
    b.boxes.push_back(x);
    b.quats.insert(b.quats.end(), {1, 0, 0, 0});
    b.radii.push_back(hi);
  }
  return b;
}

TEST(BroadPhase3D, PairsEqualBruteForceOnRandomBoxes) {
  // Dense and sparse packings, a few large bodies among small ones, no
  // margin and wide margins, far from the origin: the pair lists are the
  // brute force's, element for element (sorted).
  struct Case {
    int n;
    double domain, lo, hi, big, margin, shift;
  };
  const Case cases[] = {{400, 3, 0.05, 0.4, 0, 0.0, 0},   {400, 3, 0.05, 0.4, 0, 0.05, 0},
                        {300, 2, 0.1, 0.5, 1.5, 0.1, 0},  {200, 1000, 0.5, 2, 0, 0.2, 0},
                        {500, 4, 0.01, 0.3, 0, 0.3, 1e4}, {50, 0.5, 0.2, 0.3, 0, 0.0, 0},
                        {1, 1, 0.1, 0.2, 0, 0.1, 0},      {0, 1, 0.1, 0.2, 0, 0.1, 0}};
  rubble::Random rng(2024);
  BroadPhase3D bp;
  std::size_t total = 0;
  for (const Case& c : cases) {
    Bodies b = random_boxes(rng, c.n, c.domain, c.lo, c.hi, c.big);
    for (Box3& x : b.boxes)
      for (int d = 0; d < 3; ++d) x.lo[d] += c.shift, x.hi[d] += c.shift;
    bp.build(b.boxes, b.centres, b.quats, b.radii, c.margin);
    const std::vector<IndexPair> got(bp.pairs().begin(), bp.pairs().end());
    EXPECT_EQ(got, brute_force(b.boxes, c.margin)) << "n " << c.n << " margin " << c.margin;
    total += got.size();
    // The same input twice: the same list (deterministic).
    BroadPhase3D again;
    again.build(b.boxes, b.centres, b.quats, b.radii, c.margin);
    EXPECT_TRUE(std::equal(got.begin(), got.end(), again.pairs().begin(), again.pairs().end()));
  }
  EXPECT_GT(total, 1000u);
  RecordProperty("pairs_checked", static_cast<int>(total));
}

TEST(BroadPhase3D, MarginIsTheLargestGapListed) {
  // Two unit boxes with a gap g along x (and overlapping in y, z): listed
  // for g <= margin, not beyond. Touching boxes (g = 0) are listed with no
  // margin. A gap along a diagonal counts per axis.
  // Box 0 is [0, 1]^3, box 1 [1 + gx, 2 + gx] x [1 + gy, 2 + gy] x [0, 1].
  auto two = [](double gx, double gy, double margin) {
    std::vector<Box3> boxes(2);
    for (int d = 0; d < 3; ++d) boxes[0].hi[d] = 1;
    boxes[1].lo[0] = 1 + gx;
    boxes[1].hi[0] = 2 + gx;
    boxes[1].lo[1] = 1 + gy;
    boxes[1].hi[1] = 2 + gy;
    boxes[1].hi[2] = 1;
    const std::vector<double> centres = {0.5, 0.5, 0.5, 1.5 + gx, 1.5 + gy, 0.5};
    const std::vector<double> quats = {1, 0, 0, 0, 1, 0, 0, 0};
    const std::vector<double> radii = {1, 1};
    BroadPhase3D bp;
    bp.build(boxes, centres, quats, radii, margin);
    return bp.pairs().size();
  };
  EXPECT_EQ(two(-1, -1, 0), 1u); // overlapping
  EXPECT_EQ(two(0, -1, 0), 1u);  // touching
  EXPECT_EQ(two(0.1, -1, 0), 0u);
  EXPECT_EQ(two(0.1, -1, 0.1), 1u);
  EXPECT_EQ(two(0.1000001, -1, 0.1), 0u);
  EXPECT_EQ(two(0.08, 0.08, 0.1), 1u); // corner to corner, each gap within
  EXPECT_EQ(two(0.08, 0.12, 0.1), 0u);
  // Bad input.
  BroadPhase3D bp;
  const std::vector<Box3> one(1);
  const std::vector<double> c3 = {0, 0, 0}, q4 = {1, 0, 0, 0}, r1 = {1};
  EXPECT_THROW(bp.build(one, c3, q4, r1, -0.1), rubble::InputError);
  EXPECT_THROW(bp.build(one, c3, q4, {}, 0.1), rubble::InputError);
  std::vector<Box3> nan_box(1);
  nan_box[0].hi[1] = std::nan("");
  EXPECT_THROW(bp.build(nan_box, c3, q4, r1, 0.1), rubble::RunError);
}

TEST(BroadPhase3D, RebuildBoundIsCentreMotionPlusRadiusTimesRotation) {
  // max_motion = max over bodies of |c - c_0| + rho theta, hand values:
  // body 1 moved by (0.03, 0.04, 0) (0.05 m) and turned by 0.01 rad with
  // rho = 2 m: 0.07 m. With margin 0.1 (half 0.05) that is a rebuild; the
  // translation alone (0.05 = half the margin) is not.
  Bodies b;
  b.boxes.resize(2);
  b.centres = {0, 0, 0, 5, 0, 0};
  b.quats = {1, 0, 0, 0, 1, 0, 0, 0};
  b.radii = {1, 2};
  BroadPhase3D bp;
  EXPECT_TRUE(bp.needs_rebuild(b.centres, b.quats)); // not built
  bp.build(b.boxes, b.centres, b.quats, b.radii, 0.1);
  EXPECT_EQ(bp.max_motion(b.centres, b.quats), 0.0);
  EXPECT_FALSE(bp.needs_rebuild(b.centres, b.quats));
  std::vector<double> c = {0, 0, 0, 5.03, 0.04, 0};
  EXPECT_NEAR(bp.max_motion(c, b.quats), 0.05, 1e-15);
  c = {0, 0, 0, 5.03, 0.04 * (1 - 1e-9), 0};
  EXPECT_FALSE(bp.needs_rebuild(c, b.quats));
  const auto q = rubble::rigid::quat_from_axis_angle({0, 0.6, 0.8}, 0.01);
  const std::vector<double> qs = {1, 0, 0, 0, q[0], q[1], q[2], q[3]};
  EXPECT_NEAR(bp.max_motion(c, qs), 0.05 + 0.02, 1e-10); // |dc| is 0.05 (1 - 8e-10)
  EXPECT_TRUE(bp.needs_rebuild(c, qs));
  // q and -q are the same orientation.
  const std::vector<double> qneg = {-1, 0, 0, 0, -q[0], -q[1], -q[2], -q[3]};
  EXPECT_NEAR(bp.max_motion(c, qneg), 0.07, 1e-10);
  // Another number of bodies: rebuild.
  const std::vector<double> c1 = {0, 0, 0}, q1 = {1, 0, 0, 0};
  EXPECT_TRUE(bp.needs_rebuild(c1, q1));
  EXPECT_EQ(bp.stats().num_builds, 1);
}

/// A rigid cloud of points (a body's vertices) in its body frame.
struct Cloud {
  std::vector<V3> local;
  V3 c{};
  rubble::rigid::Quat q{1, 0, 0, 0};
  double radius = 0;
  Box3 box() const {
    std::vector<double> xyz;
    for (const V3& p : local) {
      const V3 w = rubble::rigid::rotate(q, p);
      xyz.insert(xyz.end(), {w[0] + c[0], w[1] + c[1], w[2] + c[2]});
    }
    return rubble::contact::box_of_points(xyz);
  }
};

TEST(BroadPhase3D, ListStaysValidUntilTheRebuildBound) {
  // 150 random bodies (8 vertices each, up to 0.3 m from the centre) in a
  // 2 m cube move by random translations and rotations; the list built with
  // margin 0.05 m is kept until needs_rebuild(). At every step, every pair
  // whose current boxes overlap must be in the list in use.
  rubble::Random rng(77);
  const int n = 150;
  std::vector<Cloud> bodies(static_cast<std::size_t>(n));
  for (Cloud& b : bodies) {
    for (int k = 0; k < 8; ++k) {
      V3 p = {rng.normal(), rng.normal(), rng.normal()};
      const double l = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
      const double r = rng.uniform(0.1, 0.3);
      for (double& x : p) x *= r / l;
      b.local.push_back(p);
      b.radius = std::max(b.radius, r);
    }
    b.c = {rng.uniform(0, 2), rng.uniform(0, 2), rng.uniform(0, 2)};
  }
  const double margin = 0.05;
  BroadPhase3D bp;
  auto state = [&](std::vector<Box3>& boxes, std::vector<double>& cs, std::vector<double>& qs,
                   std::vector<double>& rs) {
    boxes.clear(), cs.clear(), qs.clear(), rs.clear();
    for (const Cloud& b : bodies) {
      boxes.push_back(b.box());
      cs.insert(cs.end(), b.c.begin(), b.c.end());
      qs.insert(qs.end(), b.q.begin(), b.q.end());
      rs.push_back(b.radius);
    }
  };
  std::vector<Box3> boxes;
  std::vector<double> cs, qs, rs;
  state(boxes, cs, qs, rs);
  bp.build(boxes, cs, qs, rs, margin);
  std::size_t checked = 0;
  for (int step = 0; step < 400; ++step) {
    for (Cloud& b : bodies) {
      for (double& x : b.c) x += rng.normal(0, 0.002);
      const V3 axis = {rng.normal(), rng.normal(), rng.normal()};
      const double l = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
      b.q = rubble::rigid::quat_normalized(
          rubble::rigid::quat_mul(rubble::rigid::quat_from_axis_angle(
                                      {axis[0] / l, axis[1] / l, axis[2] / l}, rng.normal(0, 0.01)),
                                  b.q));
    }
    state(boxes, cs, qs, rs);
    if (bp.needs_rebuild(cs, qs)) bp.build(boxes, cs, qs, rs, margin);
    for (const IndexPair& p : brute_force(boxes, 0.0)) {
      ++checked;
      EXPECT_TRUE(std::binary_search(bp.pairs().begin(), bp.pairs().end(), p))
          << "step " << step << " pair " << p.first << " " << p.second;
    }
  }
  EXPECT_GT(checked, 1000u);
  EXPECT_GT(bp.stats().num_builds, 3);
  EXPECT_LT(bp.stats().num_builds, 200);
  RecordProperty("builds", static_cast<int>(bp.stats().num_builds));
}

// ---------------------------------------------------------------------------
// Units of a body pair.

using rubble::test3d::Block;

RigidMeshView view(const Block& b, const V3& c) {
  return RigidMeshView{b.nodes, b.surface, b.tets, c};
}

struct Pose {
  Block a, b;
  V3 ca, cb;
};

/// Two blocks (finer meshes: many units apart), each turned about its
/// centre, B's centre 0.3-0.5 m from A's: mostly overlapping.
Pose random_pose(rubble::Random& rng) {
  Pose p;
  p.a = rubble::test3d::cuboid(0.8, 0.5, 0.4, 6, 3, 2, 2);
  p.b = rubble::test3d::cuboid(0.6, 0.6, 0.3, 5, 2, 2, 1);
  const std::array<double, 9> id = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  rubble::test3d::move(p.a, id, {-0.4, -0.25, -0.2});
  rubble::test3d::move(p.b, id, {-0.3, -0.3, -0.15});
  auto rot = [&] {
    return rubble::rigid::rotation_matrix(
        rubble::rigid::quat_normalized({rng.normal(), rng.normal(), rng.normal(), rng.normal()}));
  };
  V3 t = {rng.normal(), rng.normal(), rng.normal()};
  const double l = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]), r = rng.uniform(0.3, 0.5);
  for (double& x : t) x *= r / l;
  rubble::test3d::move(p.a, rot(), {0, 0, 0});
  rubble::test3d::move(p.b, rot(), t);
  p.ca = {0, 0, 0};
  p.cb = t;
  return p;
}

std::vector<IndexPair> brute_units(const RigidMeshView& c, const RigidMeshView& t, double margin) {
  std::vector<IndexPair> out;
  for (std::size_t i = 0; i < c.surface.size() / 3; ++i)
    for (std::size_t j = 0; j < t.tets.size() / 4; ++j)
      if (rubble::contact::boxes_within(
              rubble::contact::box_of_nodes(c.nodes, c.surface.subspan(3 * i, 3)),
              rubble::contact::box_of_nodes(t.nodes, t.tets.subspan(4 * j, 4)), margin))
        out.emplace_back(static_cast<std::int32_t>(i), static_cast<std::int32_t>(j));
  return out;
}

void expect_same_bits(const BodyPairResult& x, const BodyPairResult& y) {
  EXPECT_EQ(std::memcmp(x.force, y.force, sizeof x.force), 0);
  EXPECT_EQ(std::memcmp(x.torque_a, y.torque_a, sizeof x.torque_a), 0);
  EXPECT_EQ(std::memcmp(x.torque_b, y.torque_b, sizeof x.torque_b), 0);
  EXPECT_EQ(std::memcmp(x.point, y.point, sizeof x.point), 0);
  EXPECT_EQ(x.phi_area, y.phi_area);
  EXPECT_EQ(x.volume, y.volume);
  EXPECT_EQ(x.energy, y.energy);
  EXPECT_EQ(x.units, y.units);
}

TEST(BroadPhase3D, CandidateUnitsEqualBruteForceAndKeepThePairSums) {
  // The units of both orderings equal the brute-force box test over every
  // (surface triangle, tetrahedron); the pair evaluated on them (with and
  // without cached tetrahedron frames) gives the bits of the reference
  // loops over all units; they are a small part of all units. The units
  // from boxes computed per block first are the same.
  rubble::Random rng(31);
  rubble::contact::UnitCandidates uc;
  rubble::contact::BlockBoxes ba, bb;
  std::vector<rubble::contact::TetFrame> fa, fb;
  std::size_t listed = 0, all = 0;
  int contacts = 0;
  for (int n = 0; n < 20; ++n) {
    const Pose p = random_pose(rng);
    const RigidMeshView va = view(p.a, p.ca), vb = view(p.b, p.cb);
    for (double margin : {0.0, 0.02}) {
      rubble::contact::candidate_units(va, vb, margin, uc);
      EXPECT_EQ(uc.a_in_b, brute_units(va, vb, margin));
      EXPECT_EQ(uc.b_in_a, brute_units(vb, va, margin));
      // The same on the blocks' boxes computed once (a model's per step).
      rubble::contact::block_boxes(va, ba);
      rubble::contact::block_boxes(vb, bb);
      rubble::contact::UnitCandidates boxed;
      rubble::contact::candidate_units(ba, bb, margin, boxed);
      EXPECT_EQ(boxed.a_in_b, uc.a_in_b);
      EXPECT_EQ(boxed.b_in_a, uc.b_in_a);
    }
    listed += uc.a_in_b.size() + uc.b_in_a.size();
    all +=
        va.surface.size() / 3 * (vb.tets.size() / 4) + vb.surface.size() / 3 * (va.tets.size() / 4);
    const V3 o = {0.5 * p.cb[0], 0.5 * p.cb[1], 0.5 * p.cb[2]};
    const BodyPairResult ref = rubble::contact::body_pair_contact(va, vb, o, 1e6);
    if (ref.units > 0) ++contacts;
    expect_same_bits(rubble::contact::body_pair_contact(va, vb, uc.a_in_b, uc.b_in_a, o, 1e6), ref);
    rubble::contact::tet_frames(va, fa);
    rubble::contact::tet_frames(vb, fb);
    expect_same_bits(
        rubble::contact::body_pair_contact(va, vb, uc.a_in_b, uc.b_in_a, o, 1e6, fa, fb), ref);
  }
  EXPECT_GT(contacts, 10);
  EXPECT_LT(listed, all / 2);
  char ratio[32];
  std::snprintf(ratio, sizeof ratio, "%.3f",
                static_cast<double>(listed) / static_cast<double>(all));
  RecordProperty("listed_over_all", ratio);
  // Apart: no units.
  Pose p = random_pose(rng);
  rubble::test3d::move(p.b, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {10, 0, 0});
  rubble::contact::candidate_units(view(p.a, p.ca), view(p.b, p.cb), 0.1, uc);
  EXPECT_TRUE(uc.a_in_b.empty());
  EXPECT_TRUE(uc.b_in_a.empty());
}

// An L-shaped block (not convex): a 1 x 1 x 0.2 m slab of 2 x 2 cells
// without the cell at x, y > 0.5 m, about its middle.
Block l_block() {
  Block full = rubble::test3d::cuboid(1.0, 1.0, 0.2, 6, 2, 2, 1);
  Block b;
  b.nodes = full.nodes;
  for (std::size_t t = 0; t < full.tets.size(); t += 4) {
    double c[2] = {0, 0};
    for (int k = 0; k < 4; ++k)
      for (int d = 0; d < 2; ++d)
        c[d] += 0.25 * full.nodes[3 * static_cast<std::size_t>(full.tets[t + k]) + d];
    if (c[0] > 0.5 && c[1] > 0.5) continue;
    b.tets.insert(b.tets.end(), full.tets.begin() + t, full.tets.begin() + t + 4);
  }
  rubble::test3d::finish(b);
  rubble::test3d::move(b, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {-0.5, -0.5, -0.1});
  return b;
}

TEST(BroadPhase3D, FacePlaneCullsKeepThePairSums) {
  // The culls by face planes (potential3d.h) skip only units the kernel
  // finds empty: over poses from overlapping to apart (centres 0.3 to
  // 1.1 m), a cuboid against a cuboid and against an L-shaped block, the
  // pair evaluated with the planes gives the bits of the pair without them;
  // a pair that one block's face plane separates has no unit that overlaps.
  // The L-block, not convex, has no planes (its notch's planes do not bound
  // it); a cuboid has its six.
  rubble::Random rng(47);
  rubble::contact::UnitCandidates uc;
  std::vector<rubble::contact::TetFrame> fa, fb;
  std::vector<rubble::contact::FacePlane> pa, pb;
  const Block l = l_block();
  EXPECT_TRUE(rubble::contact::convex_face_triangles(view(l, {0, 0, 0})).empty());
  int separated = 0, touching = 0, both = 0;
  for (int n = 0; n < 400; ++n) {
    Pose p = random_pose(rng);
    if (n % 2) {
      // The L-block at B's pose: turned at random about its middle, moved to B's centre.
      p.b = l;
      rubble::test3d::move(p.b,
                           rubble::rigid::rotation_matrix(rubble::rigid::quat_normalized(
                               {rng.normal(), rng.normal(), rng.normal(), rng.normal()})),
                           p.cb);
    }
    // Centres 0.3 to 1.1 m apart along B's direction.
    const double r = rng.uniform(0.3, 1.1);
    const double l0 = std::sqrt(p.cb[0] * p.cb[0] + p.cb[1] * p.cb[1] + p.cb[2] * p.cb[2]);
    const V3 shift = {p.cb[0] * (r / l0 - 1), p.cb[1] * (r / l0 - 1), p.cb[2] * (r / l0 - 1)};
    rubble::test3d::move(p.b, {1, 0, 0, 0, 1, 0, 0, 0, 1}, shift);
    for (int d = 0; d < 3; ++d)
      p.cb[static_cast<std::size_t>(d)] += shift[static_cast<std::size_t>(d)];
    const RigidMeshView va = view(p.a, p.ca), vb = view(p.b, p.cb);
    const std::vector<int> ta = rubble::contact::convex_face_triangles(va),
                           tb = rubble::contact::convex_face_triangles(vb);
    EXPECT_EQ(ta.size(), 6u);
    EXPECT_EQ(tb.size(), n % 2 ? 0u : 6u);
    rubble::contact::face_planes(va, ta, pa);
    rubble::contact::face_planes(vb, tb, pb);
    rubble::contact::candidate_units(va, vb, 0, uc);
    rubble::contact::tet_frames(va, fa);
    rubble::contact::tet_frames(vb, fb);
    const V3 o = {0.5 * p.cb[0], 0.5 * p.cb[1], 0.5 * p.cb[2]};
    const BodyPairResult ref =
        rubble::contact::body_pair_contact(va, vb, uc.a_in_b, uc.b_in_a, o, 1e6, fa, fb);
    expect_same_bits(
        rubble::contact::body_pair_contact(va, vb, uc.a_in_b, uc.b_in_a, o, 1e6, fa, fb, pa, pb),
        ref);
    const bool apart = rubble::contact::outside_a_face(pa, vb.nodes) ||
                       rubble::contact::outside_a_face(pb, va.nodes);
    if (apart) {
      ++separated;
      EXPECT_EQ(ref.units, 0) << n;
    }
    if (ref.units > 0) ++touching;
    if (!apart && ref.units == 0 && !(uc.a_in_b.empty() && uc.b_in_a.empty())) ++both;
  }
  // Every kind of pose occurs: separated by a face, overlapping, and boxes
  // overlapping without contact that no face plane separates.
  EXPECT_GT(separated, 50);
  EXPECT_GT(touching, 50);
  RecordProperty("separated", separated);
  RecordProperty("touching", touching);
  RecordProperty("unseparated_without_contact", both);
}

TEST(TetFrame3D, KernelOnAFrameGivesTheSameBits) {
  // tri_tet on tet_frame(tet) and on the coordinates: the same result to
  // the bit (the same arithmetic in the same order), hits and misses; the
  // frame's heights are tet_heights' (to round-off: that works relative to
  // the first vertex, the frame relative to the centroid).
  rubble::Random rng(5);
  int hits = 0;
  for (int n = 0; n < 2000; ++n) {
    std::array<double, 12> tet;
    for (double& x : tet) x = rng.uniform(-1, 1);
    std::array<double, 9> tri;
    for (double& x : tri) x = rng.uniform(-1.2, 1.2);
    const V3 o = {0.1, 0.2, -0.3};
    rubble::contact::TetFrame f;
    const bool ok = rubble::contact::tet_frame(tet, f);
    rubble::contact::TriTetResult r1, r2;
    const bool h1 = rubble::contact::tri_tet(tri, tet, o, 1e6, r1);
    const bool h2 = rubble::contact::tri_tet(tri, f, o, 1e6, r2);
    EXPECT_EQ(h1, h2);
    EXPECT_EQ(r1.phi_area, r2.phi_area);
    EXPECT_EQ(std::memcmp(r1.point, r2.point, sizeof r1.point), 0);
    EXPECT_EQ(std::memcmp(r1.force, r2.force, sizeof r1.force), 0);
    EXPECT_EQ(r1.area, r2.area);
    EXPECT_EQ(r1.volume, r2.volume);
    EXPECT_EQ(r1.energy, r2.energy);
    EXPECT_EQ(r1.phi_max, r2.phi_max);
    EXPECT_EQ(r1.depth, r2.depth);
    EXPECT_EQ(r1.pieces, r2.pieces);
    EXPECT_EQ(r1.coplanar, r2.coplanar);
    if (h1) ++hits;
    if (ok) {
      const auto h = rubble::contact::tet_heights(tet);
      for (int i = 0; i < 4; ++i) EXPECT_NEAR(h[static_cast<std::size_t>(i)], f.h[i], 1e-14);
    } else {
      EXPECT_FALSE(h2);
    }
  }
  EXPECT_GT(hits, 100);
}

} // namespace
