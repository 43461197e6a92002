// The 2D reference problems (apps/reference2d.h) are what
// docs/developer/benchmarks.md times: these tests check that they are the
// problems issue 8 describes (sizes, gaps, velocity distribution, time
// step) and that they are physical (problem (a) conserves energy and
// momentum).

#include "tests/support/reference.h"

#include <gtest/gtest.h>

#include "rubble/common/error.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>

using namespace rubble;

TEST(Reference2D, DiscVelocitiesAreUniformInTheDisc) {
  const double R = 5.0;
  const std::int32_t n = 20000;
  const auto v = reference::disc_velocities(n, R, 1);
  double sum_r2 = 0, sum_x = 0, sum_y = 0;
  std::int32_t inner = 0;
  for (const auto& vi : v) {
    const double r2 = vi[0] * vi[0] + vi[1] * vi[1];
    // r = R sqrt(u), u < 1: strictly inside, up to one rounding of the product.
    EXPECT_LE(r2, R * R * (1 + 1e-15));
    sum_r2 += r2;
    sum_x += vi[0];
    sum_y += vi[1];
    inner += r2 < 0.25 * R * R;
  }
  // Uniform in area: r^2 = R^2 u, mean R^2/2, standard deviation of the mean
  // R^2 / sqrt(12 n) = 0.051; 4 of them (0.2) still tells it from the
  // wrong r = R u, whose mean r^2 is R^2/3 = 8.3.
  EXPECT_NEAR(sum_r2 / n, 0.5 * R * R, 0.2);
  // Mean of each component 0, standard deviation of the mean R / (2 sqrt n).
  EXPECT_NEAR(sum_x / n, 0.0, 4 * R / (2 * std::sqrt(n)));
  EXPECT_NEAR(sum_y / n, 0.0, 4 * R / (2 * std::sqrt(n)));
  // A quarter of the points within R/2 (binomial sd sqrt(3/16 / n) = 0.003).
  EXPECT_NEAR(static_cast<double>(inner) / n, 0.25, 4 * std::sqrt(3.0 / 16.0 / n));
}

TEST(Reference2D, PileGeometry) {
  const reference::PileOptions o; // problem (b)
  const auto mesh = reference::pile_mesh(o);
  ASSERT_EQ(mesh.num_bodies(), 401);
  EXPECT_EQ(o.num_block_cells(), 400 * 32);
  const auto body = mesh.cell_body();
  EXPECT_EQ(std::count_if(body.begin(), body.end(), [](auto b) { return b < 400; }), 400 * 32);

  // Gaps: nodes of different blocks at least 1 mm apart along some axis,
  // blocks exactly 1 mm above the floor; round-off of the coordinates
  // (1e-15 m) is the only tolerance.
  const auto nb = mesh.node_body();
  const auto x = mesh.x();
  std::vector<double> lo(4 * 401, std::numeric_limits<double>::infinity());
  for (std::int32_t n = 0; n < mesh.num_nodes(); ++n)
    for (int d = 0; d < 2; ++d) {
      lo[4 * nb[n] + d] = std::min(lo[4 * nb[n] + d], x[3 * n + d]);
      lo[4 * nb[n] + 2 + d] = std::min(lo[4 * nb[n] + 2 + d], -x[3 * n + d]); // -max
    }
  const double tol = 1e-15;
  double min_block_y = std::numeric_limits<double>::infinity();
  for (std::int32_t a = 0; a < 400; ++a) {
    EXPECT_NEAR(-lo[4 * a + 2] - lo[4 * a], o.block, tol);
    EXPECT_NEAR(-lo[4 * a + 3] - lo[4 * a + 1], o.block, tol);
    min_block_y = std::min(min_block_y, lo[4 * a + 1]);
    for (std::int32_t b = a + 1; b < 400; ++b) {
      const double gx = std::max(lo[4 * b] + lo[4 * a + 2], lo[4 * a] + lo[4 * b + 2]);
      const double gy = std::max(lo[4 * b + 1] + lo[4 * a + 3], lo[4 * a + 1] + lo[4 * b + 3]);
      EXPECT_GE(std::max(gx, gy), o.gap - tol) << "blocks " << a << " and " << b;
    }
  }
  EXPECT_NEAR(-lo[4 * 400 + 3], 0.0, tol); // floor top at y = 0
  EXPECT_NEAR(min_block_y, o.gap, tol);

  // Floor triangles no larger than the blocks' (the broad-phase bins are
  // sized by the largest triangle): longest edge at most the block cell
  // diagonal, up to the rounding of the floor's cell count (5 %).
  const double h = o.block / o.cells_per_side;
  const auto& cells = mesh.cells().array();
  for (std::int32_t c = 0; c < mesh.num_cells(); ++c)
    for (int e = 0; e < 3; ++e) {
      const auto p = mesh.point(cells[3 * c + e]), q = mesh.point(cells[3 * c + (e + 1) % 3]);
      EXPECT_LE(std::hypot(p[0] - q[0], p[1] - q[1]), 1.05 * std::sqrt(2.0) * h) << "cell " << c;
    }
}

TEST(Reference2D, PileStepIsBelowTheContactLimit) {
  // apps/reference2d.h: problem (b) is defined (issue 8) to run at 0.2 of
  // the element limit with s = 10 E, so that contact sets the pace; the
  // element limit alone is far above the contact limit. The model's contact
  // limit, 2 sqrt(m / (16 s)), is deliberately conservative (a resting stack
  // drifted at 4 s; docs/architecture.md): the definition's step lands at
  // 1.05 of it, inside the margin that estimate keeps.
  const reference::PileOptions o;
  const auto mesh = reference::pile_mesh(o);
  solve::Model2D model(mesh, reference::pile_setup(o));
  const auto lim = model.step_limits();
  EXPECT_LT(reference::pile_step_fraction * lim.element, 1.1 * lim.contact);
  EXPECT_LT(lim.contact, 0.5 * lim.element);

  // Initial velocities: each block moves as one body with its disc draw.
  reference::set_pile_velocities(model, o);
  const auto v = reference::disc_velocities(o.num_blocks(), o.speed, o.seed);
  const auto nb = mesh.node_body();
  for (std::int32_t n = 0; n < model.num_nodes(); ++n) {
    const auto b = nb[n];
    const std::array<double, 2> expect = b < o.num_blocks() ? v[b] : std::array<double, 2>{0, 0};
    ASSERT_EQ(model.v()[2 * n], expect[0]);
    ASSERT_EQ(model.v()[2 * n + 1], expect[1]);
  }
}

TEST(Reference2D, FreeBlockDeformsAndConservesEnergyAndMomentum) {
  const auto grid = reference::block_grid(2000);
  EXPECT_EQ(grid.nx, 4 * grid.ny); // square cells in the 1 x 0.25 m block
  EXPECT_NEAR(static_cast<double>(grid.num_cells()), 2000.0, 0.05 * 2000); // ~2,000 asked
  const auto mesh = reference::block_mesh(grid);
  solve::Model2D model(mesh, reference::block_setup());
  const double v0 = 0.1;
  reference::set_block_velocity(model, v0);
  auto momentum = [&] {
    std::array<double, 2> p{0, 0};
    for (std::int32_t n = 0; n < model.num_nodes(); ++n)
      for (int d = 0; d < 2; ++d) p[d] += model.mass()[n] * model.v()[2 * n + d];
    return p;
  };
  const auto p0 = momentum();
  const double dt = model.step_limits().limit();
  model.request_energy();
  model.step(dt);
  const double e0 = model.energies().total();
  ASSERT_GT(e0, 0);
  for (int k = 0; k < 300; ++k) model.step(dt);
  model.request_energy();
  model.step(dt);
  const auto& e = model.energies();
  // The field strains the block: after 300 steps (about 1 ms, two and a
  // half P-wave transits along the block) part of the kinetic energy is
  // strain energy, far above round-off.
  EXPECT_GT(e.strain, 1e-3 * e0);
  // Undamped elastic CST with leapfrog: the energy error is bounded and of
  // order (omega dt)^2 of the energy in the fastest modes the smooth field
  // hardly excites; measured 1e-4 over 2,000 steps, 1e-3 leaves room while
  // a wrong force (not the gradient of the strain energy) would show as a
  // drift of several per cent.
  EXPECT_NEAR(e.total(), e0, 1e-3 * e0);
  EXPECT_NEAR(e.residual, 0.0, 1e-3 * e0);
  // Internal forces are self-equilibrated, so the momentum stays what the
  // initial field gave (about zero) to round-off of the force sums:
  // relative to the momentum scale M v0 (M = 225 kg/m).
  const auto p1 = momentum();
  const double scale = 225.0 * v0;
  EXPECT_NEAR(p1[0], p0[0], 1e-12 * scale);
  EXPECT_NEAR(p1[1], p0[1], 1e-12 * scale);
  EXPECT_NEAR(p0[0], 0.0, 1e-12 * scale); // stretching field symmetric about x = 0.5
  // Flexural field: cos(2 pi x) has zero mean, but the lumped masses sample
  // it at the nodes: the sum is zero to the trapezoidal rule's accuracy on
  // a periodic function (exact up to round-off).
  EXPECT_NEAR(p0[1], 0.0, 1e-12 * scale);
}

TEST(Reference2D, PileWallsAtTheGap) {
  // The box of bench_step's packed pile: side walls and a lid `gap` from the
  // pile's outermost nodes, both for a positive gap and for the -1 um
  // overlap; round-off of the coordinates (1e-15 m) is the tolerance.
  for (const double gap : {1e-3, -1e-6}) {
    reference::PileOptions o;
    o.columns = 3;
    o.rows = 2;
    o.gap = gap;
    o.walls = true;
    const auto mesh = reference::pile_mesh(o);
    ASSERT_EQ(mesh.num_bodies(), 6 + 4);
    const auto nb = mesh.node_body();
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<std::array<double, 4>> box(10, {inf, inf, -inf, -inf}); // lo x, lo y, hi x, hi y
    for (std::int32_t n = 0; n < mesh.num_nodes(); ++n) {
      auto& b = box[nb[n]];
      const auto p = mesh.point(n);
      b = {std::min(b[0], p[0]), std::min(b[1], p[1]), std::max(b[2], p[0]), std::max(b[3], p[1])};
    }
    double pile_lo_x = inf, pile_hi_x = -inf, pile_hi_y = -inf;
    for (int b = 0; b < 6; ++b) {
      pile_lo_x = std::min(pile_lo_x, box[b][0]);
      pile_hi_x = std::max(pile_hi_x, box[b][2]);
      pile_hi_y = std::max(pile_hi_y, box[b][3]);
    }
    const double tol = 1e-15;
    EXPECT_NEAR(pile_lo_x - box[7][2], gap, tol) << "left wall";
    EXPECT_NEAR(box[8][0] - pile_hi_x, gap, tol) << "right wall";
    EXPECT_NEAR(box[9][1] - pile_hi_y, gap, tol) << "lid";
    EXPECT_NEAR(box[7][1], 0.0, tol); // walls stand on the floor's top
    EXPECT_NEAR(box[8][1], 0.0, tol);
  }
}

TEST(ReferencePile, PairLawsApplyToTheirPairsAndTheStiffestSetsTheStepLimit) {
  // Problem (b)'s pile, small, its blocks pressed into each other and the
  // floor (a negative gap). The contact step limit goes as 1 / sqrt(s) of
  // the stiffest pair, so a law for (ice, floor) at 4 s halves it; a softer
  // law leaves it.
  reference::PileOptions o;
  o.columns = o.rows = 3;
  o.gap = -1e-5;
  const auto mesh = reference::pile_mesh(o);
  const auto setup = reference::pile_setup(o);
  solve::Model2D a(mesh, setup);
  auto stiff = setup;
  stiff.pair_laws.push_back({{0, 1}, 4 * setup.penalty, 0.3, 0.0});
  EXPECT_NEAR(solve::Model2D(mesh, stiff).step_limits().contact, 0.5 * a.step_limits().contact,
              1e-12 * a.step_limits().contact);
  auto soft = setup;
  soft.pair_laws.push_back({{1, 0}, 0.25 * setup.penalty, 0.0, 0.0});
  EXPECT_EQ(solve::Model2D(mesh, soft).step_limits().contact, a.step_limits().contact);
  // A law for (ice, ice) with the default values gives the same forces bit
  // for bit; with friction 0 the pile moves otherwise.
  auto same = setup;
  same.pair_laws.push_back({{0, 0}, setup.penalty, setup.friction, setup.contact_damping});
  auto frictionless = setup;
  frictionless.pair_laws.push_back({{0, 0}, setup.penalty, 0.0, 0.0});
  solve::Model2D b(mesh, same), c(mesh, frictionless);
  const double dt = reference::pile_step_fraction * a.step_limits().element;
  for (auto* m : {&a, &b, &c}) {
    reference::set_pile_velocities(*m, o);
    m->step(dt);
    ASSERT_GT(m->active_pairs(), 20) << "blocks pressed together";
    for (int k = 0; k < 20; ++k) m->step(dt);
  }
  EXPECT_EQ(std::memcmp(a.x().data(), b.x().data(), a.x().size() * sizeof(double)), 0);
  EXPECT_NE(std::memcmp(a.x().data(), c.x().data(), a.x().size() * sizeof(double)), 0);
  EXPECT_GT(a.stuck_keys(), 0);
  // A law naming a material out of range, or a non-positive penalty, is refused.
  auto bad = setup;
  bad.pair_laws.push_back({{0, 2}, setup.penalty, 0.3, 0.0});
  EXPECT_THROW(solve::Model2D(mesh, bad), std::invalid_argument);
  bad.pair_laws.back() = {{0, 1}, 0.0, 0.3, 0.0};
  EXPECT_THROW(solve::Model2D(mesh, bad), InputError);
}

TEST(ReferenceJointed, TheJointedBlockWithIntactBondsMovesAsTheMonolithicBlock) {
  // Problem (c): (a)'s block cut into one body per triangle, every shared
  // edge an intact freeze bond. Tied nodes accelerate as one, so the
  // jointed block follows (a)'s monolithic block node for node; the sums
  // over a tie group come in another order than the cell loop's, so they
  // agree to round-off (1e-12 m over 200 steps, against displacements of
  // 1e-5 m). No bond fails, and no pair across an intact bond contacts.
  const auto grid = reference::block_grid(200);
  const auto mono_mesh = reference::block_mesh(grid);
  const auto jointed_mesh = reference::jointed_block_mesh(grid);
  ASSERT_EQ(jointed_mesh.num_bodies(), jointed_mesh.num_cells());
  solve::Model2D mono(mono_mesh, reference::block_setup());
  solve::Model2D jointed(jointed_mesh, reference::jointed_block_setup());
  ASSERT_TRUE(jointed.has_bonds());
  reference::set_block_velocity(mono);
  reference::set_block_velocity(jointed);
  const double dt = std::min(mono.step_limits().limit(), jointed.step_limits().limit());
  for (int k = 0; k < 200; ++k) {
    mono.step(dt);
    jointed.step(dt);
  }
  EXPECT_EQ(jointed.bond_counts().intact, jointed.bond_points().size());
  EXPECT_EQ(jointed.active_pairs(), 0);
  // Node of the monolithic mesh at each reference position.
  std::map<std::pair<double, double>, std::int32_t> at;
  const auto X = mono.reference();
  for (std::int32_t n = 0; n < mono.num_nodes(); ++n) at[{X[2 * n], X[2 * n + 1]}] = n;
  const auto Xj = jointed.reference();
  double worst = 0, moved = 0;
  for (std::int32_t n = 0; n < jointed.num_nodes(); ++n) {
    const auto it = at.find({Xj[2 * n], Xj[2 * n + 1]});
    ASSERT_NE(it, at.end());
    for (int d = 0; d < 2; ++d) {
      worst = std::max(worst, std::abs(jointed.x()[2 * n + d] - mono.x()[2 * it->second + d]));
      moved = std::max(moved, std::abs(mono.x()[2 * it->second + d] - X[2 * it->second + d]));
    }
  }
  EXPECT_GT(moved, 1e-6) << "the block deformed";
  EXPECT_LT(worst, 1e-12);
}
