// Throughput of the 3D potential-contact kernels (issue 22, thesis Eq.
// 3.1-3.5): the (surface triangle, tetrahedron) unit tri_tet for units that
// overlap (a triangle a shallow depth into a face of the tetrahedron, as in
// a contact between blocks) and for rejections (boxes overlapping, the
// triangle outside), and the body-pair contact law (damping, no-tension
// clamp, the turned stick-slip spring) on a pair's summed penalty result.
//
//   ./build/release/apps/rubble_bench --benchmark_filter='Contact3D' --benchmark_min_time=0.5s
//
// Issue 22's targets: 0.4 us per overlapping unit, 30 ns per rejection.

#include "rubble/common/random.h"
#include "rubble/contact/broad_phase3d.h"
#include "rubble/contact/laws3d.h"
#include "rubble/contact/potential3d.h"
#include "rubble/rigid/rotation3d.h"
#include "tests/support3d/blocks3d.h"

#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace {

using rubble::contact::tri_tet;
using rubble::contact::TriTetResult;
using Tri = std::array<double, 9>;
using Tet = std::array<double, 12>;

struct Unit {
  Tri tri;
  Tet tet;
};

double dot3(const double* a, const double* b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
void cross3(const double* a, const double* b, double* c) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

// A well-shaped positively oriented tetrahedron of size ~1: the corners of
// a regular one jittered by up to 0.15.
Tet random_tet(rubble::Random& rng) {
  static constexpr double reg[12] = {1, 1, 1, 1, -1, -1, -1, 1, -1, -1, -1, 1};
  Tet t;
  for (int i = 0; i < 12; ++i) t[i] = 0.6 * reg[i] + rng.uniform(-0.15, 0.15);
  const double a[3] = {t[3] - t[0], t[4] - t[1], t[5] - t[2]};
  const double b[3] = {t[6] - t[0], t[7] - t[1], t[8] - t[2]};
  const double c[3] = {t[9] - t[0], t[10] - t[1], t[11] - t[2]};
  double bc[3];
  cross3(b, c, bc);
  if (dot3(a, bc) < 0)
    for (int d = 0; d < 3; ++d) std::swap(t[3 + d], t[6 + d]);
  return t;
}

// A triangle of size ~1 near face 3 of tet (the face of vertices 0, 1, 2),
// tilted by up to 0.2 rad, at signed depth `depth` (> 0 inside) below the
// face's centroid, its normal (right-hand order) pointing into the
// tetrahedron: a contactor's outward surface face pressed in from outside.
Tri triangle_at_face(rubble::Random& rng, const Tet& t, double depth) {
  double fc[3], e1[3], e2[3], nin[3];
  for (int d = 0; d < 3; ++d) {
    fc[d] = (t[d] + t[3 + d] + t[6 + d]) / 3;
    e1[d] = t[3 + d] - t[d];
    e2[d] = t[6 + d] - t[d];
  }
  cross3(e1, e2, nin); // towards vertex 3 for a positive tetrahedron
  const double nl = std::sqrt(dot3(nin, nin));
  for (double& v : nin) v /= nl;
  // Tilt the normal.
  double m[3] = {nin[0] + rng.uniform(-0.2, 0.2), nin[1] + rng.uniform(-0.2, 0.2),
                 nin[2] + rng.uniform(-0.2, 0.2)};
  const double ml = std::sqrt(dot3(m, m));
  for (double& v : m) v /= ml;
  // An orthonormal pair in the tilted plane.
  double u[3] = {1, 0, 0};
  if (std::abs(m[0]) > 0.8) u[0] = 0, u[1] = 1;
  double w[3];
  cross3(m, u, w);
  const double wl = std::sqrt(dot3(w, w));
  for (double& v : w) v /= wl;
  cross3(w, m, u);
  const double c[3] = {fc[0] + depth * nin[0] + rng.uniform(-0.2, 0.2) * u[0],
                       fc[1] + depth * nin[1] + rng.uniform(-0.2, 0.2) * u[1],
                       fc[2] + depth * nin[2] + rng.uniform(-0.2, 0.2) * u[2]};
  const double a0 = rng.uniform(0, 6.283185307179586);
  Tri tri;
  for (int k = 0; k < 3; ++k) {
    // Counter-clockwise seen from +m ((u, w, m) is right-handed).
    const double a = a0 + k * 2.0943951023931953;
    const double r = 0.7 * rng.uniform(0.8, 1.0);
    for (int d = 0; d < 3; ++d)
      tri[3 * k + d] = c[d] + r * (std::cos(a) * u[d] + std::sin(a) * w[d]);
  }
  return tri;
}

bool boxes_overlap(const Tri& a, const Tet& b) {
  for (int d = 0; d < 3; ++d) {
    const double alo = std::min({a[d], a[3 + d], a[6 + d]}),
                 ahi = std::max({a[d], a[3 + d], a[6 + d]});
    const double blo = std::min({b[d], b[3 + d], b[6 + d], b[9 + d]}),
                 bhi = std::max({b[d], b[3 + d], b[6 + d], b[9 + d]});
    if (ahi < blo || bhi < alo) return false;
  }
  return true;
}

// 1024 units (in L1/L2) of one kind: overlapping at depths up to 5% of the
// size (a contact well short of h/8), or rejected with overlapping boxes.
std::vector<Unit> make_units(bool overlapping) {
  rubble::Random rng(overlapping ? 3 : 4);
  std::vector<Unit> units;
  const std::array<double, 3> o = {0, 0, 0};
  while (units.size() < 1024) {
    Unit u;
    u.tet = random_tet(rng);
    const double depth = overlapping ? rng.uniform(0.005, 0.05) : rng.uniform(-0.4, -0.01);
    u.tri = triangle_at_face(rng, u.tet, depth);
    TriTetResult r;
    const bool hit = tri_tet(u.tri, u.tet, o, 1e9, r);
    if (overlapping ? (hit && r.phi_area > 0) : (!hit && boxes_overlap(u.tri, u.tet)))
      units.push_back(u);
  }
  return units;
}

void Contact3DTriTetOverlap(benchmark::State& state) {
  const std::vector<Unit> units = make_units(true);
  const std::array<double, 3> o = {0, 0, 0};
  TriTetResult r;
  std::size_t i = 0;
  for (auto _ : state) {
    const Unit& u = units[i];
    i = (i + 1) & 1023;
    benchmark::DoNotOptimize(tri_tet(u.tri, u.tet, o, 1e9, r));
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

void Contact3DTriTetRejected(benchmark::State& state) {
  const std::vector<Unit> units = make_units(false);
  const std::array<double, 3> o = {0, 0, 0};
  TriTetResult r;
  std::size_t i = 0;
  for (auto _ : state) {
    const Unit& u = units[i];
    i = (i + 1) & 1023;
    benchmark::DoNotOptimize(tri_tet(u.tri, u.tet, o, 1e9, r));
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

// The same units with each tetrahedron's frame (centroid, face normals,
// heights) computed beforehand, as a contact pass does once per tetrahedron
// and step for all the triangles that meet it.
void run_cached(benchmark::State& state, bool overlapping) {
  const std::vector<Unit> units = make_units(overlapping);
  std::vector<rubble::contact::TetFrame> frames(units.size());
  for (std::size_t k = 0; k < units.size(); ++k)
    rubble::contact::tet_frame(units[k].tet, frames[k]);
  const std::array<double, 3> o = {0, 0, 0};
  TriTetResult r;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tri_tet(units[i].tri, frames[i], o, 1e9, r));
    benchmark::DoNotOptimize(r);
    i = (i + 1) & 1023;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
void Contact3DTriTetOverlapCachedFrame(benchmark::State& state) {
  run_cached(state, true);
}
void Contact3DTriTetRejectedCachedFrame(benchmark::State& state) {
  run_cached(state, false);
}

// The frame itself (once per tetrahedron and step).
void Contact3DTetFrame(benchmark::State& state) {
  const std::vector<Unit> units = make_units(true);
  rubble::contact::TetFrame f;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(rubble::contact::tet_frame(units[i].tet, f));
    benchmark::DoNotOptimize(f);
    i = (i + 1) & 1023;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

// A body contact: two 1 x 0.6 x 0.2 m cuboids (6 tetrahedra, 12 surface
// triangles each) face on face, 1e-4 m deep and offset sideways, turned by
// a random rotation; B's frames and A's cached as a pass would.
struct CuboidPair {
  rubble::test3d::Block a, b;
  rubble::contact::RigidMeshView va, vb;
  std::array<double, 3> o;
};

CuboidPair cuboid_pair() {
  CuboidPair p;
  p.b = rubble::test3d::cuboid(1, 0.6, 0.2, 6);
  p.a = rubble::test3d::cuboid(1, 0.6, 0.2, 5);
  rubble::test3d::move(p.a, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {0.2, 0.1, 0.2 - 1e-4});
  const auto r =
      rubble::rigid::rotation_matrix(rubble::rigid::quat_normalized({0.9, 0.2, -0.3, 0.1}));
  rubble::test3d::move(p.a, r, {0, 0, 0});
  rubble::test3d::move(p.b, r, {0, 0, 0});
  auto centre = [](const rubble::test3d::Block& b) {
    std::array<double, 3> c{};
    const double n = static_cast<double>(b.nodes.size() / 3);
    for (std::size_t i = 0; i < b.nodes.size(); ++i) c[i % 3] += b.nodes[i] / n;
    return c;
  };
  p.va = {p.a.nodes, p.a.surface, p.a.tets, centre(p.a)};
  p.vb = {p.b.nodes, p.b.surface, p.b.tets, centre(p.b)};
  for (int d = 0; d < 3; ++d) p.o[d] = 0.5 * (p.va.centre[d] + p.vb.centre[d]);
  return p;
}

// All 2 x 12 x 6 units of the pair (the reference loops).
void Contact3DBodyPairAllUnits(benchmark::State& state) {
  const CuboidPair p = cuboid_pair();
  for (auto _ : state) {
    rubble::contact::BodyPairResult r = rubble::contact::body_pair_contact(p.va, p.vb, p.o, 1e9);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

// A body contact per step as a pass would do it: the candidate units by
// boxes, the tetrahedra's frames, the units, the stick-slip law.
void Contact3DBodyContactStep(benchmark::State& state) {
  const CuboidPair p = cuboid_pair();
  rubble::contact::UnitCandidates uc;
  std::vector<rubble::contact::TetFrame> fa, fb;
  using namespace rubble::contact::law3d;
  const PairLawParams prm{.damping = 1e9,
                          .friction = 0.5,
                          .model = FrictionModel::stick_slip,
                          .kt_ratio = 1,
                          .face_stiffness = 1e10,
                          .dt = 1e-5};
  std::array<double, history_width> row{};
  const BodyMotion ma{p.va.centre, {0.01, 0, -0.01}, {0.1, 0, 0}}, mb{p.vb.centre, {}, {}};
  std::size_t units = 0;
  int overlapping = 0;
  for (auto _ : state) {
    rubble::contact::candidate_units(p.va, p.vb, 0.0, uc);
    rubble::contact::tet_frames(p.va, fa);
    rubble::contact::tet_frames(p.vb, fb);
    const rubble::contact::BodyPairResult pen =
        rubble::contact::body_pair_contact(p.va, p.vb, uc.a_in_b, uc.b_in_a, p.o, 1e9, fa, fb);
    PairLawResult r = body_pair_law(pen, ma, mb, prm, row);
    benchmark::DoNotOptimize(r);
    units = uc.a_in_b.size() + uc.b_in_a.size();
    overlapping = pen.units;
  }
  state.counters["units"] = static_cast<double>(units);
  state.counters["overlapping"] = static_cast<double>(overlapping);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

// The body-pair law alone on the pair's summed penalty (stick-slip with its
// turned spring, and the dynamic model).
void run_law(benchmark::State& state, rubble::contact::law3d::FrictionModel model) {
  const CuboidPair p = cuboid_pair();
  const rubble::contact::BodyPairResult pen =
      rubble::contact::body_pair_contact(p.va, p.vb, p.o, 1e9);
  using namespace rubble::contact::law3d;
  const PairLawParams prm{.damping = 1e9,
                          .friction = 0.5,
                          .model = model,
                          .kt_ratio = 1,
                          .face_stiffness = 1e10,
                          .dt = 1e-5};
  std::array<double, history_width> row{};
  const BodyMotion ma{p.va.centre, {0.01, 0, -0.01}, {0.1, 0, 0}}, mb{p.vb.centre, {}, {}};
  for (auto _ : state) {
    PairLawResult r = body_pair_law(pen, ma, mb, prm, row);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(row);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
void Contact3DBodyPairLawStickSlip(benchmark::State& state) {
  run_law(state, rubble::contact::law3d::FrictionModel::stick_slip);
}
void Contact3DBodyPairLawDynamic(benchmark::State& state) {
  run_law(state, rubble::contact::law3d::FrictionModel::dynamic);
}

} // namespace

BENCHMARK(Contact3DTriTetOverlap);
BENCHMARK(Contact3DTriTetRejected);
BENCHMARK(Contact3DTriTetOverlapCachedFrame);
BENCHMARK(Contact3DTriTetRejectedCachedFrame);
BENCHMARK(Contact3DTetFrame);
BENCHMARK(Contact3DBodyPairAllUnits);
BENCHMARK(Contact3DBodyContactStep);
BENCHMARK(Contact3DBodyPairLawStickSlip);
BENCHMARK(Contact3DBodyPairLawDynamic);
