#pragma once
// What a run's checkpoint holds (internal to rubble::solve): the model's
// snapshot and the run loop's own state, as named datasets of an
// io::Checkpoint, and back. docs/runs.md says what a resume restores.

#include "rubble/io/checkpoint.h"
#include "rubble/solve/model2d.h"
#include "rubble/solve/run_schedule.h"

#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>

namespace rubble::solve::detail {

/// The version of the checkpoint's layout (io::Checkpoint::format): one
/// dataset per quantity, named by it (docs/output.md lists them). A
/// checkpoint of another version is refused, naming both.
inline constexpr std::int64_t checkpoint_format = 2;

/// What the run loop itself carries from step to step, besides the model:
/// the phase, the record, frame, snapshot and checkpoint schedules, the
/// running means of the indentor's force, the blow-up reference and the
/// counts of history rows and VTK frames written. A checkpoint holds all of
/// it, so a resumed run records the same rows at the same steps as the run
/// that never stopped.
struct DriverState {
  double phase = 1;    ///< 0 settling, 1 test
  double t_offset = 0; ///< simulated time of the test phase's start [s]
  double tare = 0;     ///< indentor force at the test's start [N/m]
  bool tared = false;
  bool settle_done = false; ///< settling found at rest at a record; the test begins next
  double rest_since = -1;   ///< settling: since when E_kin is below the threshold [s]; -1: not
  /// The end of the bonds' release after settling [s] (settle.release_time);
  /// -1 while settling or without a release.
  double release_end = -1;
  std::int64_t release_intact = 0;  ///< intact bond points when the release began
  std::int64_t release_failed = -1; ///< bond points that failed in it; -1: no release
  /// Bonds frozen at rest (settle.freeze = "rest"): the intact points that
  /// held more than their strength then; -1: not frozen yet.
  std::int64_t frozen_over = -1;
  /// The record, frame and checkpoint schedules (a checkpoint holds their
  /// next instants; the driver sets their intervals).
  Periodic hist, frame, cp{std::numeric_limits<double>::infinity()};
  std::int64_t next_snap = 0;                         ///< index into the sorted snapshots
  double impulse = 0, impulse_time = 0, last_raw = 0; ///< indentor force over the record interval
  double max_overlap = 0;
  Energies first; ///< at the first test record (the blow-up check's reference)
  bool have_first = false;
  std::int64_t rows = 0, frames = 0; ///< history rows and VTK frames written
};

/// The model's snapshot as datasets; `phase` is "settle" or "test".
io::Checkpoint to_checkpoint(const Model2D::Snapshot& s, const std::string& phase);
/// The model's snapshot from a checkpoint; rubble::InputError naming `file`
/// for a missing or malformed dataset.
Model2D::Snapshot from_checkpoint(const io::Checkpoint& c, const std::filesystem::path& file);
/// The run loop's state into and out of a checkpoint (the latter refuses
/// checkpoints without it, naming `file`).
void put_state(io::Checkpoint& c, const DriverState& d);
DriverState get_state(const io::Checkpoint& c, const std::filesystem::path& file);
/// A string dataset the resume needs; refuses a checkpoint without it.
std::string checkpoint_string(const io::Checkpoint& c, const char* key,
                              const std::filesystem::path& file);

} // namespace rubble::solve::detail
