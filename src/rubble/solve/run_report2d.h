#pragma once
// Where a 2D run's time went (internal to rubble::solve): the passes'
// wall times, the threads' shares and waits, and what sleeping skipped,
// into summary.json, with the wall-time line of the log. docs/output.md
// lists the summary's fields.

#include "rubble/io/json.h"
#include "rubble/scene/Scene.h"
#include "rubble/solve/model2d.h"

#include <ostream>

namespace rubble::solve::detail {

/// Adds, for the run of `model` on `mesh`, "pass_time [s]", "step_time [s]", the thread fields
/// (more than one thread) and "sleep" (sleeping on) to `summary`. `wall` is the run's wall time and
/// `setup` the part before the first step [s]; unless `quiet`, the shares of the wall time (and the
/// threads' waits) go to `log`.
void report_run_time(io::Json& summary, const Model2D& model, const mesh::Mesh& mesh,
                     const scene::Scene& s, double wall, double setup, bool quiet,
                     std::ostream& log);

} // namespace rubble::solve::detail
