// The history columns of a 2D run (run_columns.h).
#include "rubble/solve/run_columns.h"

#include "rubble/bonds/failure_mode.h"
#include "rubble/common/format.h"

#include <vector>

namespace rubble::solve::detail {

void add_history_columns(io::ColumnRegistry& columns, const Columns2D& c) {
  columns.add("t [s]", [c] { return c.model.energy_time(); });
  columns.add("step [-]", [c] { return static_cast<double>(c.model.energy_step()); });
  columns.add("phase [-]", [c] { return c.state.phase; });
  columns.add("E_kin [J/m]", [c] { return c.model.energies().kinetic; });
  columns.add("E_strain [J/m]", [c] { return c.model.energies().strain; });
  columns.add("E_contact [J/m]", [c] { return c.model.energies().contact; });
  columns.add("E_grav [J/m]", [c] { return c.model.energies().gravity; });
  columns.add("E_buoy [J/m]", [c] { return c.model.energies().buoyancy; });
  columns.add("W_in [J/m]", [c] { return c.model.energies().work_in; });
  columns.add("E_diss [J/m]", [c] { return c.model.energies().dissipated; });
  columns.add("E_residual [J/m]", [c] { return c.model.energies().residual; });
  columns.add("overlap_max [-]", [c] { return c.model.max_overlap_ratio(); });
  columns.add("contacts [-]", [c] { return static_cast<double>(c.model.active_pairs()); });
  // Forces on prescribed blocks, by material, and on moving boundaries.
  for (std::size_t m = 0; m < c.mesh.material_names().size(); ++m)
    if (c.scene.materials.at(c.mesh.material_names()[m]).prescribed())
      columns.add({cat("F_", c.mesh.material_names()[m], "_x [N/m]"),
                   cat("F_", c.mesh.material_names()[m], "_y [N/m]")},
                  [c, m](std::vector<double>& row) {
                    row.push_back(c.model.material_force()[m][0]);
                    row.push_back(c.model.material_force()[m][1]);
                  });
  std::size_t b = 0;
  for (const auto& [name, spec] : c.scene.boundaries) {
    columns.add({cat("F_", name, "_x [N/m]"), cat("F_", name, "_y [N/m]")},
                [c, b](std::vector<double>& row) {
                  row.push_back(c.model.boundary_force()[b][0]);
                  row.push_back(c.model.boundary_force()[b][1]);
                });
    ++b;
  }
  if (c.model.has_bonds())
    columns.add(
        {"bonds_intact [-]", "bonds_softening [-]", "bonds_broken [-]", "E_bond [J/m]",
         "E_bond_diss [J/m]", "bonds_failed_tensile [-]", "bonds_failed_shear [-]"},
        [c](std::vector<double>& row) {
          const Energies& en = c.model.energies();
          const auto n = c.model.bond_counts();
          const auto modes = bonds::failure_modes(c.model.bond_points(), c.model.bond_strengths(),
                                                  c.model.bond_history());
          row.insert(row.end(),
                     {static_cast<double>(n.intact), static_cast<double>(n.softening),
                      static_cast<double>(n.broken), en.bond, en.bond_dissipated,
                      static_cast<double>(modes.tensile), static_cast<double>(modes.shear)});
        });
  if (c.model.sleeping_enabled())
    columns.add({"bodies_asleep [-]", "cells_asleep [-]"}, [c](std::vector<double>& row) {
      row.push_back(static_cast<double>(c.model.sleep_stats().bodies));
      row.push_back(static_cast<double>(c.model.sleep_stats().cells));
    });
  if (c.probe.on) {
    std::vector<std::string> names = {"y_I [m]", "F_I [N/m]"};
    for (double thr : c.scene.indentor.thresholds) names.push_back(cat("A_down_", thr, " [m^2/m]"));
    names.push_back("A_plug [m^2/m]");
    columns.add(std::move(names), [c](std::vector<double>& row) {
      // The mean force over the record interval (impulse / time), as a
      // load cell with an averaging filter would read it: the explicit
      // dynamics make the instantaneous force noisy.
      c.state.last_raw =
          c.state.impulse_time > 0 ? c.state.impulse / c.state.impulse_time : c.indentor_force();
      c.state.impulse = c.state.impulse_time = 0;
      row.push_back(c.indentor_y(c.model.energy_time()));
      row.push_back(c.state.last_raw - (c.state.phase > 0 ? c.state.tare : 0.0));
      // Displaced area: rubble cells whose centroid moves along the
      // indentor's travel faster than each threshold. The plug: rubble
      // displaced along the travel by more than half the indentor's
      // displacement (it moves with the indentor).
      const auto v = c.model.v();
      const auto x = c.model.x();
      const auto X = c.model.reference();
      const double yi = c.indentor_y(c.model.energy_time());
      std::vector<double> area(c.scene.indentor.thresholds.size() + 1, 0.0);
      for (std::size_t k = 0; k < c.probe.rubble_cells.size(); ++k) {
        const auto nodes = c.mesh.cells().links(c.probe.rubble_cells[k]);
        double vd = 0, ud = 0;
        for (auto n : nodes) {
          vd += v[2 * n] * c.probe.dir[0] + v[2 * n + 1] * c.probe.dir[1];
          ud += (x[2 * n] - X[2 * n]) * c.probe.dir[0] +
                (x[2 * n + 1] - X[2 * n + 1]) * c.probe.dir[1];
        }
        vd /= static_cast<double>(nodes.size());
        ud /= static_cast<double>(nodes.size());
        for (std::size_t j = 0; j + 1 < area.size(); ++j)
          if (vd > c.scene.indentor.thresholds[j]) area[j] += c.probe.cell_area[k];
        if (yi > 0 && ud > 0.5 * yi) area.back() += c.probe.cell_area[k];
      }
      row.insert(row.end(), area.begin(), area.end());
    });
    // The plug by its bonds: the rubble still joined to the indentor's
    // section by bond points that have not broken (Publication IV's plug
    // at the end of the load drop), its area and buoyant load.
    if (c.model.has_bonds())
      columns.add(
          {"A_bonded [m^2/m]", "F_b_bonded [N/m]", "bonded_attached [-]"},
          [c](std::vector<double>& row) {
            const BondedPlug plug = bonded_plug(c.probe, c.mesh, c.model, c.scene);
            row.insert(row.end(), {plug.area, plug.buoyant_load, plug.attached ? 1.0 : 0.0});
          });
  }
}

} // namespace rubble::solve::detail
