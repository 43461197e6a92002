#pragma once
// What a sweep reads back from its run directories (internal to
// rubble::analysis): a run's state from its summary.json, the row the
// table gives it, and the table itself (sweep.csv). docs/sweeps.md lists
// the table's columns and statuses.

#include "rubble/analysis/sweep.h"

#include <cmath>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

namespace rubble::analysis::detail {

struct RunState {
  std::string status; // "complete", "failed", "stopped", "missing"
  std::string error;
  double wall = NAN;
  /// The binary that wrote the run (summary.json's rubble_commit, "(not
  /// recorded)" in summaries without one); empty without a summary.
  std::string commit;
};

/// The state summary.json in `dir` records ("missing" without one, "failed"
/// when it cannot be read).
RunState read_state(const std::filesystem::path& dir);

// In a run directory: the message of the sweep's last failed analysis of
// the run (removed when an analysis succeeds or the run runs again).
inline constexpr const char* analysis_error_file = "analysis_error.txt";

// A run directory as the table reports it. status: a summary's ("complete",
// "failed", "stopped"), "missing", "other_scene", "unanalysed" or
// "analysis_failed".
struct Row {
  std::string status;
  std::string error;
  double wall = NAN;
  bool numbers = false; // the analysis belongs to this run
  std::string commit;   // RunState::commit
};

/// The row of the run in `dir`, whose effective scene should be `expected`.
Row row_state(const SweepSpec& spec, const std::filesystem::path& dir, const std::string& expected);

/// Writes the sweep's table, DIR/sweep.csv, from the runs' analyses;
/// `scenes` are the runs' effective scenes (sweep_scenes).
std::filesystem::path write_table(const SweepSpec& spec, const std::vector<std::string>& scenes,
                                  std::ostream& log);

} // namespace rubble::analysis::detail
