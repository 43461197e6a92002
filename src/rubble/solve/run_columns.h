#pragma once
// The history columns of a 2D run (docs/output.md, "History columns"),
// each defined once beside the code that gives its value: the registry the
// 2D driver (solve/run.cpp) records from.

#include "rubble/io/columns.h"
#include "rubble/mesh/Mesh.h"
#include "rubble/scene/Scene.h"
#include "rubble/solve/model2d.h"
#include "rubble/solve/run_checkpoint.h"
#include "rubble/solve/run_checks.h"

#include <functional>

namespace rubble::solve::detail {

/// What the columns read. The references must outlive the registry.
struct Columns2D {
  const scene::Scene& scene;
  const mesh::Mesh& mesh;
  const Model2D& model;
  const IndentorProbe& probe;
  /// The phase and tare; the indentor's impulse since the last record, which
  /// its group reads as the record interval's mean load and resets.
  DriverState& state;
  std::function<double()> indentor_force;   ///< its current load [N/m]
  std::function<double(double)> indentor_y; ///< its displacement at a time [m]
};

/// Adds every column of the scene's 2D run, in the history's order.
void add_history_columns(io::ColumnRegistry& columns, const Columns2D& c);

} // namespace rubble::solve::detail
