#pragma once
// The 2D model's step as a list of passes and a schedule (model2d.h).
//
// The list holds the passes the scene needs, in the order they act on the
// nodal forces and the state: no element pass without deformable cells, no
// contact without two bodies, no buoyancy without water and gravity. The
// schedule places each pass: on the calling thread (its own parallel
// region when it is threaded alone), in the cells region (the threaded
// element pass, with the broad phase's check, the cells' buoyancy loads and
// the contact pairs), or in the node region (each thread its own nodes:
// the contact forces' join, the body loads, the tie groups and the update).
// Consecutive passes share a region, so that a threaded step costs one or
// two regions, not one per pass (docs/performance.md, "Threads").
//
// The plan is computed from what the scene has (StepPlanInputs) when the
// model is built and again when an input changes: the thread count and
// thresholds, the mass damping, the sleeping set. A step that records energies has a
// schedule of its own: its state energies stand between the loads and the
// update, which then runs on the calling thread's node loops.

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

namespace rubble::solve {

/// The passes of a 2D step, in the order they run.
enum class Pass2D : std::uint8_t {
  elements,     ///< internal forces of the deformable cells (CST, viscous)
  cohesive,     ///< cohesive forces of the softening bond points (Eq. 3.8-3.12)
  broad_phase,  ///< the rebuild check and, when needed, the rebuild of the candidate pairs
  contact,      ///< potential contact: penalty, no tension, damping, friction
  gravity,      ///< weight of the free bodies
  buoyancy,     ///< buoyancy of the free bodies' cells below the water line
  drag,         ///< pressure drag of the free bodies in water
  mass_damping, ///< mass-proportional damping (settling)
  /// The forces on prescribed bodies and boundaries (what the passes above
  /// put on their nodes) and the power they put in. No later pass changes
  /// them: after a node region that holds the loads, it runs after it.
  prescribed_loads,
  ties,              ///< tie groups of intact bond points and their failure (Eq. 3.6-3.7)
  update,            ///< leapfrog of the deformable nodes
  rigid_blocks,      ///< rigid blocks: force and torque, the rigid-body step
  prescribed_motion, ///< prescribed bodies and boundaries follow their velocities
  sleeping,          ///< the rest check of the bodies, every interval steps
};
inline constexpr std::size_t num_passes2d = 14;

/// The pass's name, for logs.
std::string_view pass_name(Pass2D p);

/// Where a pass runs in a step (the file's header).
enum class Region : std::uint8_t { own, cells, nodes };

/// What decides the plan: what the scene has, and what is large enough to
/// run threaded (Model2D's thresholds).
struct StepPlanInputs {
  bool deformable = false; ///< deformable cells
  bool contact = false;    ///< two bodies or more with surfaces and a penalty
  bool bonds = false;      ///< bonded interfaces
  bool rigid = false;      ///< rigid blocks
  bool prescribed = false; ///< prescribed bodies or boundaries
  bool gravity = false;    ///< g != 0
  bool water = false;
  bool drag = false; ///< a drag coefficient > 0 (with water)
  bool mass_damping = false;
  bool sleeping = false;
  bool cells_threaded = false; ///< the element pass runs threaded
  bool nodes_threaded = false; ///< the node loops run threaded
};

/// One schedule: each pass's region (own for passes not in the list).
struct StepSchedule {
  std::array<Region, num_passes2d> region{};
  /// The step fuses its loads: the body loads (weight, buoyancy's nodal
  /// scatter, damping) in the node region, the cells' buoyancy loads and
  /// the contact pairs in the cells region; the cells region then also runs
  /// the node region's work when nothing stops the step between them (a
  /// rebuild of the pairs, an inverted cell): the step in one region.
  bool fused = false;
  Region where(Pass2D p) const { return region[static_cast<std::size_t>(p)]; }
};

struct StepPlan {
  std::vector<Pass2D> passes;
  StepSchedule step;      ///< a step without an energy record
  StepSchedule record;    ///< a step that records the energies
  std::uint32_t mask = 0; ///< bit p: pass p is in the list
  bool has(Pass2D p) const { return (mask >> static_cast<unsigned>(p)) & 1u; }
  const StepSchedule& schedule(bool record_energy) const { return record_energy ? record : step; }
};

/// The plan of a scene. The schedules:
///   - the cells region (element pass threaded): the elements, and with
///     contact the broad phase's check; in a step that fuses its loads
///     also the buoyancy's cell loads and the contact pairs (these join
///     the region at a step whose pairs are many enough to thread and whose
///     check asks for no rebuild);
///   - the node region (node loops threaded, no energy record): the
///     update, with bonds the ties; the body loads too when the step fuses
///     its loads (cells region as well, no sleeping: the sleeping set
///     changes the lists between steps, no drag: its pass runs over the
///     cells on one thread);
///   - the rest on the calling thread, in the list's order (the prescribed
///     loads after the node region that holds the body loads).
StepPlan plan_step(const StepPlanInputs& in);

} // namespace rubble::solve
