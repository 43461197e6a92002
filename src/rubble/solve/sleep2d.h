#pragma once
// Sleeping in the 2D model (SleepParameters; model2d_sleep.cpp): which
// bodies sleep, the awake lists the step's hot loops run over, and what
// the still part of the scene adds while it stays still. The unit is a
// cluster of blocks joined by unbroken bond points. While nothing sleeps
// the awake lists are copies of the model's full lists, so a run without
// sleeping is bit for bit the same as one of a model without the unit.

#include <array>
#include <cstdint>
#include <vector>

namespace rubble::solve {

/// Sleeping (SleepParameters): what sleeps now and what it saved
/// (Model2D::sleep_stats()).
struct SleepStats2D {
  std::int32_t bodies = 0;             ///< bodies asleep now
  std::int64_t cells = 0;              ///< deformable cells asleep now
  std::int64_t cell_steps_skipped = 0; ///< deformable cells x steps not computed
  std::int64_t sleeps = 0, wakes = 0;  ///< clusters put to sleep and woken
  double kinetic_removed = 0;          ///< kinetic energy set to zero [J/m]
};

struct Sleep2D {
  /// The lists of the hot loops, over awake bodies only: the deformable
  /// cells, free nodes, loaded (non-prescribed) nodes and loaded cells (3
  /// nodes each).
  struct Awake {
    std::vector<std::int32_t> cells, free, loaded_nodes, loaded_tri;
  } awake;
  std::vector<std::int32_t> sleeping_free; // free nodes of sleeping bodies (no force moves them)

  bool on = false;
  double distance = 0;                        // a moving body wakes those this close [m]
  std::vector<std::uint8_t> asleep, anchored; // per body
  std::vector<double> rest;                   // per body: time at rest [s]
  double check_time = 0;                      // of the last check [s]
  SleepStats2D stats;
  std::vector<std::uint8_t>
      surface_frozen;                    // per surface triangle: sleeping, or prescribed and still
  std::vector<std::int32_t> cluster;     // per body: its cluster's root body
  std::vector<double> body_v2, body_box; // check scratch: per body
  std::vector<std::uint8_t> cluster_flags; // check scratch: per cluster root
  std::vector<std::int32_t> moving;        // check scratch: moving bodies
  // The still pairs' part of the contact (constant while their bodies
  // stay still), and the sleeping cells' buoyancy energy per unit g.
  double frozen_contact_energy = 0, frozen_buoyancy_per_g = 0;
  std::int64_t frozen_pairs = 0;
  std::vector<std::array<double, 2>> frozen_material_force;
};

} // namespace rubble::solve
