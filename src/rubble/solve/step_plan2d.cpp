#include "rubble/solve/step_plan2d.h"

namespace rubble::solve {

std::string_view pass_name(Pass2D p) {
  switch (p) {
  case Pass2D::elements:
    return "elements";
  case Pass2D::cohesive:
    return "cohesive";
  case Pass2D::broad_phase:
    return "broad phase";
  case Pass2D::contact:
    return "contact";
  case Pass2D::gravity:
    return "gravity";
  case Pass2D::buoyancy:
    return "buoyancy";
  case Pass2D::drag:
    return "drag";
  case Pass2D::mass_damping:
    return "mass damping";
  case Pass2D::prescribed_loads:
    return "prescribed loads";
  case Pass2D::ties:
    return "ties";
  case Pass2D::update:
    return "update";
  case Pass2D::rigid_blocks:
    return "rigid blocks";
  case Pass2D::prescribed_motion:
    return "prescribed motion";
  case Pass2D::sleeping:
    return "sleeping";
  }
  return "?";
}

StepPlan plan_step(const StepPlanInputs& in) {
  StepPlan plan;
  auto add = [&](bool present, Pass2D p) {
    if (!present) return;
    plan.passes.push_back(p);
    plan.mask |= 1u << static_cast<unsigned>(p);
  };
  add(in.deformable, Pass2D::elements);
  add(in.bonds, Pass2D::cohesive);
  add(in.contact, Pass2D::broad_phase);
  add(in.contact, Pass2D::contact);
  add(in.gravity, Pass2D::gravity);
  add(in.water && in.gravity, Pass2D::buoyancy);
  add(in.water && in.drag, Pass2D::drag);
  add(in.mass_damping, Pass2D::mass_damping);
  add(in.prescribed, Pass2D::prescribed_loads);
  add(in.bonds, Pass2D::ties);
  add(in.deformable, Pass2D::update);
  add(in.rigid, Pass2D::rigid_blocks);
  add(in.prescribed, Pass2D::prescribed_motion);
  add(in.sleeping, Pass2D::sleeping);

  auto place = [&](StepSchedule& s, bool record) {
    s.region.fill(Region::own);
    auto put = [&](Pass2D p, Region r) {
      if (plan.has(p)) s.region[static_cast<std::size_t>(p)] = r;
    };
    const bool cells = in.cells_threaded && plan.has(Pass2D::elements);
    const bool nodes = in.nodes_threaded && !record;
    const bool fused = cells && nodes && !in.sleeping && !plan.has(Pass2D::drag);
    s.fused = fused;
    if (cells) {
      put(Pass2D::elements, Region::cells);
      // The check only: a rebuild runs after the region, on the calling thread.
      put(Pass2D::broad_phase, Region::cells);
    }
    if (fused) {
      put(Pass2D::contact, Region::cells);
      put(Pass2D::buoyancy, Region::cells); // its cells' loads; the scatter in the node region
      put(Pass2D::gravity, Region::nodes);
      put(Pass2D::mass_damping, Region::nodes);
    }
    if (nodes) {
      put(Pass2D::ties, Region::nodes);
      put(Pass2D::update, Region::nodes);
    }
  };
  place(plan.step, false);
  place(plan.record, true);
  return plan;
}

} // namespace rubble::solve
