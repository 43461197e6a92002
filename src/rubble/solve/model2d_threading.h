#pragma once
// The 2D model's threading state (model2d.h): how the cells, free nodes,
// bond points, tie groups and contact pairs are split among the threads
// (Model2D::partition, build_thread_slots), the per-cell and per-thread
// results the threaded passes write and then gather in a fixed order, and
// the per-thread clocks. Nothing here is part of the model's state (its
// Snapshot), and results do not depend on it.

#include "rubble/bonds/bond_points.h"
#include "rubble/contact/potential2d.h"
#include "rubble/graph/AdjacencyList.h"

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace rubble::solve {

/// Per thread, where it spent the threaded steps' parallel regions (the
/// element region and the node work after it) [s]: its own work by phase
/// and its time waiting for the others (at the barriers and the regions'
/// ends).
struct ThreadTimes2D {
  double cells = 0;         ///< broad-phase check, cell forces
  double buoyancy = 0;      ///< buoyancy of the cells
  double contact = 0;       ///< contact pairs
  double gather = 0;        ///< the cells' forces on the thread's nodes, cohesive forces
  double loads = 0;         ///< the contact join and the body loads of the thread's nodes
  double ties = 0;          ///< accelerations and tie groups (with bonds)
  double update = 0;        ///< velocities and positions of the thread's nodes
  double wait = 0;          ///< waiting for the other threads
  std::int64_t regions = 0; ///< parallel regions timed
  double busy() const { return cells + buoyancy + contact + gather + loads + ties + update; }
};

namespace detail {

/// The contact pass's sums. Summed in blocks of a fixed number of pairs of
/// the pair list, the blocks then in order, on any number of threads (a
/// thread sums the blocks of its own chunks: the entries it keeps need no
/// other processor's reading).
struct ContactSums {
  double energy = 0, dissipation = 0, spring = 0, slip = 0;
  std::int64_t pairs = 0;
  void add(const ContactSums& b) {
    energy += b.energy;
    dissipation += b.dissipation;
    spring += b.spring;
    slip += b.slip;
    pairs += b.pairs;
  }
};

struct ThreadParts2D {
  // Node ownership: thread t owns node ids [node_split[t], node_split[t + 1])
  // in every node loop, so that the node arrays' cache lines stay with one
  // processor from pass to pass.
  std::vector<std::int32_t> node_split;
  // Each thread's share of the work (sums to 1; equal unless set).
  std::vector<double> share;

  // Threaded element and buoyancy passes: per-cell nodal loads (fe: 6 per
  // deformable cell; wb: 3 per loaded cell, y only), gathered per node in
  // cell order through node -> slot (3 i + corner) lists.
  graph::AdjacencyList<std::int32_t> elem_slots, buoy_slots;
  std::vector<double> fe, wb;
  // Per thread its first block of the element / buoyancy pass's cells
  // (threads + 1 entries), aligned with the node split.
  std::vector<std::size_t> elem_split, buoy_split;

  // Per-thread results of a region, a value per thread.
  std::vector<double> thread_sum;            // the update's velocity sum
  std::vector<std::int32_t> thread_released; // bond points it released
  std::vector<std::uint8_t> thread_bad;      // an inverted cell in its blocks
  std::vector<std::uint8_t> thread_far;      // its part of the broad-phase check
  std::vector<std::int32_t> thread_broke;    // points its cohesive part broke
  std::vector<std::int64_t> thread_lo;       // fused step: its first free-node entry
  std::vector<double> dnode;                 // fused step: damping dissipation per free node

  // Bonds: the cohesive pass's points by part (partition()), part q's in
  // point order, with each entry's role (bonds::cohesive_own, _first or
  // _other) and part q's range [coh_off[q], coh_off[q + 1]); the shared
  // points' history writes of this step, per part.
  bonds::CohesiveWorkspace coh_ws; // the threaded cohesive pass of bonds::cohesive_pass
  std::vector<std::int32_t> coh_pts;
  std::vector<std::uint8_t> coh_role;
  std::vector<std::int32_t> coh_off;
  std::vector<std::vector<bonds::CohesiveDeferred>> coh_deferred;
  // Tie groups: in the order of their first nodes; part q's own groups,
  // then its shared ones (own [off[2q], off[2q + 1]), shared to
  // off[2q + 2]); the shared groups by their first part, for the failure
  // checks after the region (first part q: [off[q], off[q + 1])).
  std::vector<std::int32_t> thread_groups;
  std::vector<std::int32_t> tie_part, tie_part_off;
  std::vector<std::int32_t> tie_cross, tie_cross_off;
  // The holding forces of the tie parts 1, 2, ... (part 0: the model's
  // own array): each part's own array (the points of two parts interleave
  // in one array's lines), read by its own groups' failure checks at once
  // and by those of the groups it shares as their first part, after the
  // region.
  std::vector<std::vector<double>> part_hold;

  // Threaded contact pass: per range of chunks its touching pairs' results,
  // for the join of its thread's own nodes.
  struct PairEntry { // a touching pair
    std::int32_t k;
    contact::PairResult r;
  };
  // Per range of chunks (one per thread), each list on its own cache line
  // (the threads' vector headers side by side would share the line that
  // every push_back writes).
  struct alignas(64) PairList {
    std::vector<PairEntry> v;
  };
  mutable std::vector<PairList> pair_out;
  // The forces of range r's touching pairs on thread u's nodes, in pair
  // and node order (list r * threads + u; u of the team that evaluated):
  // the only part of another thread's pairs a thread reads in the join.
  struct ForceOnNode {
    std::int32_t node;
    double f[2];
  };
  struct alignas(64) ExportList {
    std::vector<ForceOnNode> v;
  };
  mutable std::vector<ExportList> pair_export;
  mutable std::vector<ContactSums> pair_block_sums; // per block of pairs
  struct alignas(64) BodyCounts {
    std::vector<double> v;
  };
  mutable std::vector<BodyCounts> thread_points; // per thread: contact points per body
  mutable std::vector<double> chunk_cost;        // per chunk, at the last step
  mutable std::size_t chunk_size = 0;            // pairs per chunk at the last step
  mutable std::vector<std::size_t> chunk_split;  // ranges: chunks [split[r], split[r + 1])

  // ThreadTimes2D per thread with the clock of its current phase, a cache
  // line each. tick(t, slot): the time since the last tick goes to slot.
  struct alignas(64) ThreadClock {
    ThreadTimes2D times;
    std::chrono::steady_clock::time_point t;
  };
  mutable std::vector<ThreadClock> thread_clock;
  void tick(int t, double ThreadTimes2D::*slot) const {
    ThreadClock& c = thread_clock[static_cast<std::size_t>(t)];
    const auto now = std::chrono::steady_clock::now();
    c.times.*slot += std::chrono::duration<double>(now - c.t).count();
    c.t = now;
  }
  void clock_start(int t) const {
    ThreadClock& c = thread_clock[static_cast<std::size_t>(t)];
    c.t = std::chrono::steady_clock::now();
    ++c.times.regions;
  }
  // After a region: each thread's time from its last tick to the region's end.
  void clock_close(int team) const {
    const auto now = std::chrono::steady_clock::now();
    for (int t = 0; t < team; ++t) {
      ThreadClock& c = thread_clock[static_cast<std::size_t>(t)];
      c.times.wait += std::chrono::duration<double>(now - c.t).count();
    }
  }
};

} // namespace detail
} // namespace rubble::solve
