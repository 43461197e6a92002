#include "rubble/solve/run_frames2d.h"

#include "rubble/bonds/bond_points.h"
#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/io/fs.h"

#include <algorithm>
#include <string>
#include <system_error>
#include <vector>

namespace rubble::solve::detail {

FrameWriter2D::FrameWriter2D(const std::filesystem::path& dir, bool vtk, bool bonds, bool resume,
                             std::int64_t& frames)
    : _dir(dir), _frames(frames) {
  const std::filesystem::path pvd_path = dir / "rubble.pvd";
  const std::filesystem::path bonds_path = dir / "bonds.pvd";
  std::error_code ec;
  const bool continue_series = resume && std::filesystem::exists(pvd_path, ec);
  const auto keep = static_cast<std::size_t>(frames);
  if (vtk && resume && !continue_series && frames > 0)
    throw InputError(cat(pvd_path.string(), ": missing, but the checkpoint was written after ",
                         frames, " frames"));
  if (!vtk) {
    // Frames off in this part: the earlier part's series still ends at the
    // checkpoint.
    if (continue_series) {
      io::PvdSeries::resume(pvd_path, keep);
      if (std::filesystem::exists(bonds_path, ec)) io::PvdSeries::resume(bonds_path, keep);
    } else {
      frames = 0;
    }
    return;
  }
  io::ensure_directory(dir / "vtk");
  _pvd = std::make_unique<io::PvdSeries>(continue_series ? io::PvdSeries::resume(pvd_path, keep)
                                                         : io::PvdSeries(pvd_path));
  if (bonds)
    _bonds_pvd =
        std::make_unique<io::PvdSeries>(continue_series && std::filesystem::exists(bonds_path, ec)
                                            ? io::PvdSeries::resume(bonds_path, keep)
                                            : io::PvdSeries(bonds_path));
}

void FrameWriter2D::write(double t, const mesh::Mesh& mesh, const Model2D& model) {
  if (!_pvd) return;
  const auto n = mesh.num_nodes();
  std::vector<double> x3(3 * static_cast<std::size_t>(n), 0.0), v3(x3.size(), 0.0),
      fc3(x3.size(), 0.0);
  const auto fc = model.contact_force_field();
  for (std::int32_t i = 0; i < n; ++i)
    for (int d = 0; d < 2; ++d) {
      x3[3 * i + d] = model.x()[2 * i + d];
      v3[3 * i + d] = model.v()[2 * i + d];
      fc3[3 * i + d] = fc[2 * i + d];
    }
  const io::Field point_fields[] = {{"contact_force [N/m]", 3, fc3}};
  const auto stress = model.cell_stress();
  std::vector<double> comp[5];
  for (int k = 0; k < 5; ++k) comp[k].resize(mesh.num_cells());
  for (std::int32_t c = 0; c < mesh.num_cells(); ++c)
    for (int k = 0; k < 5; ++k) comp[k][c] = stress[5 * c + k];
  std::vector<double> asleep(static_cast<std::size_t>(mesh.num_cells()), 0.0);
  for (std::int32_t c = 0; c < mesh.num_cells(); ++c)
    asleep[c] = model.body_asleep(mesh.cell_body()[c]) ? 1.0 : 0.0;
  const io::Field cell_fields[] = {{"sigma_xx [Pa]", 1, comp[0]},  {"sigma_yy [Pa]", 1, comp[1]},
                                   {"sigma_xy [Pa]", 1, comp[2]},  {"sigma_zz [Pa]", 1, comp[3]},
                                   {"von_mises [Pa]", 1, comp[4]}, {"asleep [-]", 1, asleep}};
  const std::string name = cat(
      "vtk/state_", std::string(6 - std::min<std::size_t>(6, std::to_string(_frames).size()), '0'),
      _frames, ".vtu");
  io::write_vtu(_dir / name, mesh, x3, v3, point_fields, cell_fields);
  _pvd->add(t, name);
  if (_bonds_pvd) {
    std::vector<std::int32_t> state(mesh.bonds().size());
    std::vector<double> damage(mesh.bonds().size());
    bonds::facet_states(model.bond_points(), model.bond_history(), state, damage);
    const std::string bname = cat("vtk/bonds_", name.substr(10));
    io::write_bond_facets_vtu(_dir / bname, mesh, x3, state, damage);
    _bonds_pvd->add(t, bname);
  }
  ++_frames;
}

} // namespace rubble::solve::detail
