// The 2D step's plan (solve/step_plan2d.h): which passes a scene runs, in
// which order, and where the threaded schedule puts them. plan_step is a
// pure function of what the scene has; the model's plan must follow the
// changes that decide it (mass damping, threads).
#include "rubble/solve/model2d.h"
#include "rubble/solve/step_plan2d.h"
#include "tests/support/reference.h"

#include <gtest/gtest.h>

#include <vector>

using namespace rubble;
using solve::Pass2D;
using solve::Region;

namespace {

solve::StepPlanInputs keel() {
  // A deformable keel in water: what the 2D punch-through has.
  solve::StepPlanInputs in;
  in.deformable = in.contact = in.bonds = in.prescribed = in.gravity = in.water = true;
  return in;
}

} // namespace

TEST(StepPlan2D, ListsOnlyWhatTheSceneHasInTheStepOrder) {
  // Rigid blocks on a floor, dry, no bonds: no element, buoyancy, tie or
  // node-update pass.
  solve::StepPlanInputs in;
  in.contact = in.rigid = in.prescribed = in.gravity = true;
  const auto plan = solve::plan_step(in);
  const std::vector<Pass2D> want{Pass2D::broad_phase,  Pass2D::contact,
                                 Pass2D::gravity,      Pass2D::prescribed_loads,
                                 Pass2D::rigid_blocks, Pass2D::prescribed_motion};
  EXPECT_EQ(plan.passes, want);
  EXPECT_FALSE(plan.has(Pass2D::elements));
  EXPECT_FALSE(plan.has(Pass2D::buoyancy));
  // Gravity alone gives no buoyancy, water alone neither.
  in.water = true;
  EXPECT_TRUE(solve::plan_step(in).has(Pass2D::buoyancy));
  in.gravity = false;
  EXPECT_FALSE(solve::plan_step(in).has(Pass2D::buoyancy));

  // The full keel: every pass in the enumeration's order, each once.
  auto full = keel();
  full.rigid = full.drag = full.mass_damping = full.sleeping = true;
  const auto p = solve::plan_step(full);
  ASSERT_EQ(p.passes.size(), solve::num_passes2d);
  for (std::size_t i = 0; i < p.passes.size(); ++i)
    EXPECT_EQ(static_cast<std::size_t>(p.passes[i]), i) << solve::pass_name(p.passes[i]);
}

TEST(StepPlan2D, OneThreadRunsEveryPassOnTheCallingThread) {
  const auto plan = solve::plan_step(keel());
  for (const auto* s : {&plan.step, &plan.record}) {
    EXPECT_FALSE(s->fused);
    for (const Pass2D p : plan.passes) EXPECT_EQ(s->where(p), Region::own) << solve::pass_name(p);
  }
}

TEST(StepPlan2D, ThreadedKeelRunsItsStepInTwoRegions) {
  auto in = keel();
  in.mass_damping = true;
  in.cells_threaded = in.nodes_threaded = true;
  const auto plan = solve::plan_step(in);
  const auto& s = plan.step;
  EXPECT_TRUE(s.fused);
  for (const Pass2D p : {Pass2D::elements, Pass2D::broad_phase, Pass2D::contact, Pass2D::buoyancy})
    EXPECT_EQ(s.where(p), Region::cells) << solve::pass_name(p);
  for (const Pass2D p : {Pass2D::gravity, Pass2D::mass_damping, Pass2D::ties, Pass2D::update})
    EXPECT_EQ(s.where(p), Region::nodes) << solve::pass_name(p);
  // The cohesive forces run on the calling thread, or per thread in the
  // cells region's node work (a fused step's runtime choice); the
  // prescribed loads after the node region.
  EXPECT_EQ(s.where(Pass2D::cohesive), Region::own);
  EXPECT_EQ(s.where(Pass2D::prescribed_loads), Region::own);
  // A recording step: its energies stand between the loads and the
  // update, so no node region and no fused loads; the cells stay threaded.
  const auto& r = plan.record;
  EXPECT_FALSE(r.fused);
  EXPECT_EQ(r.where(Pass2D::elements), Region::cells);
  EXPECT_EQ(r.where(Pass2D::broad_phase), Region::cells);
  EXPECT_EQ(r.where(Pass2D::contact), Region::own);
  EXPECT_EQ(r.where(Pass2D::update), Region::own);
  EXPECT_EQ(r.where(Pass2D::ties), Region::own);
}

TEST(StepPlan2D, DragSleepingOrSerialCellsKeepTheLoadsOutOfTheNodeRegion) {
  auto base = keel();
  base.cells_threaded = base.nodes_threaded = true;
  auto check = [](const solve::StepPlanInputs& in, const char* what) {
    const auto plan = solve::plan_step(in);
    EXPECT_FALSE(plan.step.fused) << what;
    EXPECT_EQ(plan.step.where(Pass2D::gravity), Region::own) << what;
    EXPECT_EQ(plan.step.where(Pass2D::contact), Region::own) << what;
    // The node loops stay threaded.
    EXPECT_EQ(plan.step.where(Pass2D::update), Region::nodes) << what;
  };
  auto drag = base;
  drag.drag = true;
  check(drag, "drag");
  auto sleeping = base;
  sleeping.sleeping = true;
  check(sleeping, "sleeping");
  auto serial_cells = base;
  serial_cells.cells_threaded = false;
  check(serial_cells, "cells on one thread");
  // Drag in a dry scene is no pass and keeps the fused step.
  auto dry = base;
  dry.water = false;
  dry.drag = true;
  EXPECT_TRUE(solve::plan_step(dry).step.fused);
}

TEST(StepPlan2D, TheModelsPlanFollowsDampingAndThreads) {
  reference::PileOptions o;
  o.columns = o.rows = 2;
  const auto mesh = reference::pile_mesh(o);
  solve::Model2D model(mesh, reference::pile_setup(o));
  EXPECT_TRUE(model.plan().has(Pass2D::elements));
  EXPECT_TRUE(model.plan().has(Pass2D::contact));
  EXPECT_FALSE(model.plan().has(Pass2D::mass_damping));
  model.set_mass_damping(10.0);
  EXPECT_TRUE(model.plan().has(Pass2D::mass_damping));
  EXPECT_NE(model.describe_passes().find("mass damping"), std::string::npos);
  model.set_mass_damping(0.0);
  EXPECT_FALSE(model.plan().has(Pass2D::mass_damping));

  EXPECT_EQ(model.plan().step.where(Pass2D::elements), Region::own);
  model.set_parallel_thresholds(0, 0, 0);
  model.set_threads(2);
  EXPECT_EQ(model.plan().step.where(Pass2D::elements), Region::cells);
  EXPECT_EQ(model.plan().step.where(Pass2D::update), Region::nodes);
  EXPECT_NE(model.describe_passes().find("[node region]"), std::string::npos);
  model.set_threads(1);
  EXPECT_EQ(model.plan().step.where(Pass2D::update), Region::own);
}
