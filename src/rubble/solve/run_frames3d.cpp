// The VTK frames of a 3D run (run_parts3d.h).
#include "rubble/solve/run_parts3d.h"

#include "rubble/common/format.h"
#include "rubble/solve/indentor3d.h"

#include <algorithm>

namespace rubble::solve::detail {

namespace {

// The tetrahedra with their body and material ids (mesh::Mesh of the
// initial positions).
mesh::Mesh tet_mesh(const dem3d::Model3D& model, const scene::Dem3DSpec& spec) {
  std::vector<std::int32_t> offsets = {0}, cells,
                            cell_body(model.tet_body().begin(), model.tet_body().end());
  for (std::size_t t = 0; t < model.tets().size() / 4; ++t) {
    for (int k = 0; k < 4; ++k) cells.push_back(model.tets()[4 * t + k]);
    offsets.push_back(static_cast<std::int32_t>(cells.size()));
  }
  std::vector<std::int32_t> body_material;
  for (std::int32_t b = 0; b < model.num_bodies(); ++b) body_material.push_back(model.material(b));
  std::vector<std::string> names;
  for (const auto& [n, m] : spec.materials) names.push_back(n);
  return mesh::Mesh(
      3, mesh::CellType::tet4, std::vector<double>(model.nodes().begin(), model.nodes().end()),
      graph::AdjacencyList<std::int32_t>(cells, offsets), cell_body, body_material, names);
}

io::PvdSeries open_series(const std::filesystem::path& path, bool resume, std::int64_t frames) {
  return resume ? io::PvdSeries::resume(path, static_cast<std::size_t>(frames))
                : io::PvdSeries(path);
}

} // namespace

Frames3D::Frames3D(const dem3d::Model3D& model, const scene::Dem3DSpec& spec,
                   const std::filesystem::path& dir, bool resume, std::int64_t frames)
    : _dir(dir), _frames(frames), _mesh(tet_mesh(model, spec)),
      _series((std::filesystem::create_directories(dir / "vtk"),
               open_series(dir / "rubble.pvd", resume, frames))),
      _plane_ints{{"plane_id", {}}, {"hole", {}}}, _node_velocity(model.nodes().size()),
      _cell_ratio(model.tet_body().size()), _cell_displacement(3 * model.tet_body().size()) {
  if (model.num_planes() > 0) {
    _plane_series = open_series(dir / "planes.pvd", resume, frames);
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (std::size_t i = 0; i < model.nodes().size(); ++i) {
      lo[i % 3] = std::min(lo[i % 3], model.nodes()[i]);
      hi[i % 3] = std::max(hi[i % 3], model.nodes()[i]);
    }
    double ext = 0;
    for (int d = 0; d < 3; ++d) {
      _box_centre[d] = 0.5 * (lo[d] + hi[d]);
      ext = std::max(ext, hi[d] - lo[d]);
    }
    _box_half = ext > 0 ? ext : 1.0;
  }
}

void Frames3D::write_planes(const dem3d::Model3D& model) {
  _plane_points.clear();
  _plane_offsets.assign(1, 0);
  _plane_ints[0].second.clear();
  _plane_ints[1].second.clear();
  for (std::int32_t p = 0; p < model.num_planes(); ++p) {
    model.plane_outline(p, _box_centre, _box_half, _outline, _hole);
    for (const auto* poly : {&_outline, &_hole}) {
      if (poly->empty()) continue;
      _plane_points.insert(_plane_points.end(), poly->begin(), poly->end());
      _plane_offsets.push_back(static_cast<std::int64_t>(_plane_points.size() / 3));
      _plane_ints[0].second.push_back(p);
      _plane_ints[1].second.push_back(poly == &_hole ? 1 : 0);
    }
  }
  const std::string name = cat("vtk/planes_", _frames, ".vtu");
  io::write_polygons_vtu(_dir / name, _plane_points, _plane_offsets, _plane_ints);
  _plane_series->add(model.time(), name);
}

void Frames3D::write(const dem3d::Model3D& model, const IndentorGauge3D* gauge) {
  if (_plane_series) write_planes(model);
  for (std::int32_t b = 0; b < model.num_bodies(); ++b) {
    const auto c = model.centre(b), v = model.velocity(b), w = model.omega(b);
    for (std::int32_t n = model.node_begin(b); n < model.node_end(b); ++n) {
      const double* x = &model.nodes()[3 * static_cast<std::size_t>(n)];
      const double r[3] = {x[0] - c[0], x[1] - c[1], x[2] - c[2]};
      double* u = &_node_velocity[3 * static_cast<std::size_t>(n)];
      u[0] = v[0] + w[1] * r[2] - w[2] * r[1];
      u[1] = v[1] + w[2] * r[0] - w[0] * r[2];
      u[2] = v[2] + w[0] * r[1] - w[1] * r[0];
    }
  }
  const std::string name = cat("vtk/state_", _frames, ".vtu");
  if (gauge) {
    // Each block's displacement since the test started and its ratio R
    // to the indentor's (Fig. 4.4), on the block's tetrahedra.
    gauge->displacement_ratio(model, _body_ratio);
    const auto& c0 = gauge->test_centres();
    const auto tb = model.tet_body();
    for (std::size_t t = 0; t < tb.size(); ++t) {
      const std::int32_t b = tb[t];
      const auto c = model.centre(b);
      _cell_ratio[t] = _body_ratio[b];
      for (int d = 0; d < 3; ++d)
        _cell_displacement[3 * t + d] = c[d] - c0[3 * static_cast<std::size_t>(b) + d];
    }
    const io::Field fields[] = {{"R [-]", 1, _cell_ratio},
                                {"test_displacement [m]", 3, _cell_displacement}};
    io::write_vtu(_dir / name, _mesh, model.nodes(), _node_velocity, {}, fields);
  } else {
    io::write_vtu(_dir / name, _mesh, model.nodes(), _node_velocity);
  }
  _series.add(model.time(), name);
  ++_frames;
}

} // namespace rubble::solve::detail
