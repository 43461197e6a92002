// Coulomb friction between a prescribed-displacement boundary and the
// continuum (BoundaryCondition::friction, `boundaries.NAME.friction`): an
// elastic 1 m square on a rough base, pressed 1 cm by a rigid platen. The
// base holds the bottom's lateral expansion, the top wants to expand, and
// the platen's friction decides how far it may: mu = 0 is the smooth platen,
// a large mu the rough one, and in between every node holds |T| <= mu N,
// with |T| = mu N where it slips.
#include "rubble/common/error.h"
#include "rubble/continuum/model.h"
#include "rubble/continuum/run.h"
#include "rubble/mesh/gmsh_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

using namespace rubble;
using namespace rubble::continuum;

namespace {

const std::filesystem::path scenes = std::filesystem::path(RUBBLE_SOURCE_DIR) / "scenes/continuum";

BoundaryCondition bc(const char* group, bool fx, bool fy, double uy = 0, double mu = -1) {
  BoundaryCondition b;
  b.group = group;
  b.fix_x = fx, b.fix_y = fy, b.uy = uy, b.friction = mu;
  return b;
}

struct Pressed {
  std::array<double, 2> top;
  std::vector<Model::FrictionNode> nodes;
};

// top: "smooth", "rough" or a friction coefficient.
Pressed press(const mesh::Mesh& mesh, double mu, bool rough) {
  MohrCoulomb m;
  m.young = 2e7;
  m.poisson = 0.3;
  m.cohesion = 1e12; // elastic
  std::vector<BoundaryCondition> bcs = {bc("bottom", true, true),
                                        bc("top", rough, true, -0.01, mu)};
  Model model(mesh, {m}, {{0.0, 0.0}}, bcs);
  // Two displacement steps: the slip history carries over a committed step.
  for (double l : {0.5, 1.0}) {
    const auto r = model.solve(0.0, l, NewtonOptions{});
    EXPECT_TRUE(r.converged) << mu << ": " << r.failure;
  }
  return {model.reaction(1), model.friction_nodes()};
}

} // namespace

TEST(ContinuumFriction, BetweenSmoothAndRoughAndCoulombAtEveryNode) {
  mesh::GeoOptions o;
  o.order = 2;
  o.element_size = 0.2;
  const auto mesh = mesh::mesh_geo(scenes / "square.geo", o);
  const auto smooth = press(mesh, -1, false);
  const auto rough = press(mesh, -1, true);
  // The platen's vertical force (the body pushed down: F_y < 0). A rough
  // platen stiffens the square (it cannot expand at the top).
  ASSERT_LT(smooth.top[1], 0.0);
  ASSERT_LT(rough.top[1], smooth.top[1]);

  // mu = 0: the smooth platen, to round-off (the friction force is zero
  // exactly; the Newton tolerance 1e-8 bounds the rest).
  const auto zero = press(mesh, 0.0, false);
  EXPECT_NEAR(zero.top[1], smooth.top[1], 1e-7 * std::abs(smooth.top[1]));
  EXPECT_NEAR(zero.top[0], 0.0, 1e-7 * std::abs(smooth.top[1]));
  ASSERT_FALSE(zero.nodes.empty());

  // A large mu: the rough platen, to the stick spring's compliance: k_t =
  // 1000 E / 1 m holds the top's shear tractions (~E x 1e-3) at a slip of
  // ~1e-6 m against a lateral expansion of ~3e-3 m, so 1% is ample.
  const auto sticky = press(mesh, 1e3, false);
  EXPECT_NEAR(sticky.top[1], rough.top[1], 1e-2 * std::abs(rough.top[1] - smooth.top[1]));
  for (const auto& n : sticky.nodes) EXPECT_FALSE(n.slipping) << n.node;

  // mu = 0.05: between the two, every node within the Coulomb cone, the
  // slipping ones on it (1e-9: round-off of the return to the cone).
  const auto mid = press(mesh, 0.05, false);
  EXPECT_LT(mid.top[1], smooth.top[1]);
  EXPECT_GT(mid.top[1], rough.top[1]);
  int slipping = 0;
  double sum_n = 0;
  for (const auto& n : mid.nodes) {
    EXPECT_GE(n.normal, 0.0);
    EXPECT_LE(std::abs(n.tangential), 0.05 * n.normal * (1 + 1e-9) + 1e-12) << n.node;
    if (n.slipping) {
      ++slipping;
      EXPECT_NEAR(std::abs(n.tangential), 0.05 * n.normal, 1e-9 * n.normal) << n.node;
    }
    sum_n += n.normal;
  }
  EXPECT_GT(slipping, 0) << "mu = 0.05 must let the outer nodes slip";
  // The normal reactions of the frictional nodes are the platen's force
  // (the corners, held by no other boundary here, are frictional too).
  EXPECT_NEAR(sum_n, -mid.top[1], 1e-6 * std::abs(mid.top[1]));
}

TEST(ContinuumFriction, SceneKeysAreValidated) {
  const std::string base = R"([scene]
name = "fric"
[mesh]
file = "square.geo"
[materials.soil]
young = 2.0e7
cohesion = 1.0e4
friction_angle = 0.0
[boundaries.bottom]
type = "fixed"
[boundaries.top]
type = "displacement"
displacement = [0.0, -0.01]
)";
  auto error = [&](const std::string& extra) {
    try {
      parse_scene(base + extra, "fric.toml", scenes);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error("friction = 0.3\n"), "no error");
  EXPECT_NE(error("friction = 0.3\nsmooth = true\n").find("smooth boundary has no friction"),
            std::string::npos);
  EXPECT_NE(error("friction = -0.1\n").find("boundaries.top.friction"), std::string::npos);
  EXPECT_NE(error("friction_stiffness = 1e9\n").find("only with friction"), std::string::npos);
}
