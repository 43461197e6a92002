#include "rubble/dem3d/model3d.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/rigid/mass3d.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rubble::dem3d {

namespace {

double norm3(const Vec3& a) {
  return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

bool finite3(const Vec3& a) {
  return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]);
}

// A rectangle's four sides or a disc's 64-gon of equal area, as lateral
// cuts keeping the inside, relative to the plate's point.
void outline_cuts(PlateShape shape, const double* size, const double* centre, const double* u,
                  const double* v, std::vector<contact::LateralCut>& cuts) {
  auto add = [&](double cu, double cv, double wu, double wv) {
    contact::LateralCut c;
    for (int d = 0; d < 3; ++d) {
      c.q[d] = cu * u[d] + cv * v[d];
      c.w[d] = wu * u[d] + wv * v[d];
    }
    cuts.push_back(c);
  };
  if (shape == PlateShape::rectangle) {
    const double a = 0.5 * size[0], b = 0.5 * size[1];
    add(centre[0] - a, centre[1], 1, 0);
    add(centre[0] + a, centre[1], -1, 0);
    add(centre[0], centre[1] - b, 0, 1);
    add(centre[0], centre[1] + b, 0, -1);
  } else if (shape == PlateShape::disc) {
    const int n = contact::max_lateral_cuts;
    const double r = 0.5 * size[0];
    // Circumradius of the n-gon with the disc's area, and its apothem.
    const double rho = r * std::sqrt(2 * M_PI / (n * std::sin(2 * M_PI / n)));
    const double apothem = rho * std::cos(M_PI / n);
    for (int k = 0; k < n; ++k) {
      const double th = 2 * M_PI * (k + 0.5) / n;
      add(centre[0] + apothem * std::cos(th), centre[1] + apothem * std::sin(th), -std::cos(th),
          -std::sin(th));
    }
  }
}

} // namespace

Model3D::PlateCuts Model3D::plate_cuts(const PlaneSpec& pl, double normal_length) {
  PlateCuts c;
  const double n[3] = {pl.normal[0] / normal_length, pl.normal[1] / normal_length,
                       pl.normal[2] / normal_length};
  c.shape = pl.shape;
  c.hole_shape = pl.hole;
  if (pl.shape == PlateShape::none) {
    if (pl.hole != PlateShape::none)
      throw InputError(cat("3D DEM: plane '", pl.name, "': an infinite plane has no hole"));
    return c;
  }
  // u: the axis projected into the plane; v = n x u.
  const double an = pl.axis[0] * n[0] + pl.axis[1] * n[1] + pl.axis[2] * n[2];
  double u[3] = {pl.axis[0] - an * n[0], pl.axis[1] - an * n[1], pl.axis[2] - an * n[2]};
  const double ul = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  if (!(ul > 1e-9 * (1 + std::abs(an))))
    throw InputError(cat("3D DEM: plane '", pl.name, "': its axis lies along its normal"));
  for (double& x : u) x /= ul;
  const double v[3] = {n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2],
                       n[0] * u[1] - n[1] * u[0]};
  std::copy_n(u, 3, c.u);
  std::copy_n(v, 3, c.v);
  const bool disc = pl.shape == PlateShape::disc;
  if (!(pl.size[0] > 0) || (!disc && !(pl.size[1] > 0)))
    throw InputError(cat("3D DEM: plate '", pl.name, "' needs a size > 0"));
  c.half[0] = 0.5 * pl.size[0];
  c.half[1] = disc ? c.half[0] : 0.5 * pl.size[1];
  const double zero[2] = {0, 0};
  outline_cuts(pl.shape, pl.size, zero, u, v, c.outer);
  if (pl.hole != PlateShape::none) {
    const bool hdisc = pl.hole == PlateShape::disc;
    if (!(pl.hole_size[0] > 0) || (!hdisc && !(pl.hole_size[1] > 0)))
      throw InputError(cat("3D DEM: plate '", pl.name, "': its hole needs a size > 0"));
    c.hole_half[0] = 0.5 * pl.hole_size[0];
    c.hole_half[1] = hdisc ? c.hole_half[0] : 0.5 * pl.hole_size[1];
    c.hole_centre[0] = pl.hole_centre[0];
    c.hole_centre[1] = pl.hole_centre[1];
    // The hole within the outline (its integrals are subtracted).
    const double hu = std::abs(c.hole_centre[0]) + c.hole_half[0],
                 hv = std::abs(c.hole_centre[1]) + c.hole_half[1];
    const bool within = disc ? std::hypot(std::abs(c.hole_centre[0]) + c.hole_half[0],
                                          std::abs(c.hole_centre[1]) + c.hole_half[1]) <=
                                   c.half[0] * std::cos(M_PI / contact::max_lateral_cuts)
                             : hu <= c.half[0] && hv <= c.half[1];
    if (!within)
      throw InputError(cat("3D DEM: plate '", pl.name, "': its hole must lie within its outline"));
    outline_cuts(pl.hole, pl.hole_size, pl.hole_centre, u, v, c.hole);
  }
  return c;
}

Model3D::Model3D(std::vector<BodySpec> bodies, std::vector<PlaneSpec> planes, Setup3D setup)
    : _setup(std::move(setup)) {
  using contact::law3d::FrictionModel;
  _num_materials = static_cast<std::int32_t>(_setup.material_names.size());
  if (_num_materials == 0) throw InputError("3D DEM: no materials");
  if (_setup.density.size() != _setup.material_names.size())
    throw InputError("3D DEM: one density per material is needed");
  auto check_law = [](const Law3D& l, const std::string& what) {
    if (!(l.penalty > 0) || !std::isfinite(l.penalty))
      throw InputError(
          cat("3D DEM: ", what, " penalty must be > 0 and finite (got ", l.penalty, " Pa)"));
    if (!(l.damping >= 0) || !std::isfinite(l.damping))
      throw InputError(cat("3D DEM: ", what, " damping must be >= 0 (got ", l.damping, ")"));
    if (!(l.friction >= 0) || !std::isfinite(l.friction))
      throw InputError(cat("3D DEM: ", what, " friction must be >= 0 (got ", l.friction, ")"));
  };
  check_law(_setup.contact, "contact");
  _laws.assign(static_cast<std::size_t>(_num_materials * _num_materials), _setup.contact);
  for (const PairLaw3D& pl : _setup.pair_laws) {
    for (const std::int32_t m : pl.materials)
      if (m < 0 || m >= _num_materials)
        throw InputError(cat("3D DEM: pair law names material ", m, " of ", _num_materials));
    check_law(pl.law, "pair law");
    _laws[static_cast<std::size_t>(pl.materials[0] * _num_materials + pl.materials[1])] = pl.law;
    _laws[static_cast<std::size_t>(pl.materials[1] * _num_materials + pl.materials[0])] = pl.law;
  }
  if (!(_setup.kt_ratio >= 0) || !std::isfinite(_setup.kt_ratio))
    throw InputError(cat("3D DEM: kt_ratio must be >= 0 (got ", _setup.kt_ratio, ")"));
  if (!(_setup.boundary_length >= 0) || !(_setup.margin >= 0))
    throw InputError("3D DEM: boundary_length and margin must be >= 0");
  if (!finite3(_setup.gravity)) throw InputError("3D DEM: gravity must be finite");
  if (_setup.water && (!(_setup.water_density > 0) || !std::isfinite(_setup.water_level) ||
                       !(_setup.drag_coefficient >= 0)))
    throw InputError("3D DEM: water density must be > 0, its level finite and C_d >= 0");
  if (bodies.empty()) throw InputError("3D DEM: no blocks");

  const auto nb = static_cast<std::int32_t>(bodies.size());
  _kind.resize(nb);
  _material.resize(nb);
  _bodies.resize(nb);
  _volume.assign(nb, 0);
  _inertia.assign(3 * nb, 0);
  _radius.assign(nb, 0);
  _q.assign(4 * nb, 0);
  _p.assign(4 * nb, 0);
  _tau.assign(3 * nb, 0);
  _omega_pres.assign(3 * nb, 0);
  _face.resize(nb);
  _extent_min.assign(nb, 0);
  _frames.resize(nb);
  _box.resize(nb);
  _node_begin.assign(nb + 1, 0);
  _tet_begin.assign(nb + 1, 0);
  _tri_begin.assign(nb + 1, 0);
  double height_sum = 0, radius_min = std::numeric_limits<double>::infinity();
  for (std::int32_t b = 0; b < nb; ++b) {
    BodySpec& s = bodies[b];
    const std::string who = cat("3D DEM: block ", b);
    if (s.material < 0 || s.material >= _num_materials)
      throw InputError(cat(who, ": material ", s.material, " is not one of the ", _num_materials));
    _kind[b] = s.kind;
    _material[b] = s.material;
    mesh::Block& blk = s.block;
    if (blk.tets.empty() || blk.nodes.size() % 3 != 0 || blk.tets.size() % 4 != 0)
      throw InputError(cat(who, ": no tetrahedra"));
    if (blk.surface.empty()) mesh::finish_block(blk);
    for (const double c : blk.nodes)
      if (!std::isfinite(c)) throw InputError(cat(who, ": a node coordinate is not finite"));
    const double density = _setup.density[static_cast<std::size_t>(s.material)];
    if (s.kind == BodyKind::free && !(density > 0 && std::isfinite(density)))
      throw InputError(cat(who, ": material '", _setup.material_names[s.material],
                           "' of a free block needs a density > 0 (got ", density, " kg/m^3)"));
    rigid::MassProperties mp;
    try {
      mp = rigid::mass_properties(blk.nodes, blk.tets, density > 0 ? density : 1.0);
    } catch (const InputError& e) {
      throw InputError(cat(who, ": ", e.what()));
    }
    const rigid::PrincipalAxes ax = rigid::principal_axes(mp.inertia);
    _volume[b] = mp.volume;
    _bodies.m[b] = density > 0 ? mp.mass : 0.0;
    for (int d = 0; d < 3; ++d) {
      _bodies.x[3 * b + d] = mp.centre[d];
      _inertia[3 * b + d] = density > 0 ? ax.moments[d] : 0.0;
    }
    const Quat q = rigid::quat_normalized(rigid::quat_from_matrix(ax.axes));
    std::copy(q.begin(), q.end(), &_q[4 * b]);
    // Body-frame coordinates r = R^T (x - c).
    const std::array<double, 9> r = rigid::rotation_matrix(q);
    double lo[3] = {std::numeric_limits<double>::infinity(),
                    std::numeric_limits<double>::infinity(),
                    std::numeric_limits<double>::infinity()};
    double hi[3] = {-lo[0], -lo[1], -lo[2]};
    _node_begin[b + 1] = _node_begin[b] + blk.num_nodes();
    for (std::size_t n = 0; n < blk.nodes.size(); n += 3) {
      const double y[3] = {blk.nodes[n] - mp.centre[0], blk.nodes[n + 1] - mp.centre[1],
                           blk.nodes[n + 2] - mp.centre[2]};
      double rr = 0;
      for (int d = 0; d < 3; ++d) {
        const double c = r[d] * y[0] + r[3 + d] * y[1] + r[6 + d] * y[2];
        _ref.push_back(c);
        lo[d] = std::min(lo[d], c);
        hi[d] = std::max(hi[d], c);
        rr += c * c;
      }
      _radius[b] = std::max(_radius[b], std::sqrt(rr));
    }
    _extent_min[b] = std::min({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    radius_min = std::min(radius_min, _radius[b]);
    _tet_begin[b + 1] = _tet_begin[b] + blk.num_tets();
    _tri_begin[b + 1] = _tri_begin[b] + blk.num_triangles();
    for (const int t : blk.tets) {
      _tets.push_back(t);
      _tet_global.push_back(_node_begin[b] + t);
    }
    for (int t = 0; t < blk.num_tets(); ++t) _tet_body.push_back(b);
    _tris.insert(_tris.end(), blk.surface.begin(), blk.surface.end());
    // Convexity: every node on the inner side of every surface triangle's plane.
    const double tol = 1e-9 * (_radius[b] > 0 ? _radius[b] : 1.0);
    for (int t = 0; t < blk.num_triangles(); ++t) {
      const double* x0 = &blk.nodes[3 * blk.surface[3 * t]];
      const double* x1 = &blk.nodes[3 * blk.surface[3 * t + 1]];
      const double* x2 = &blk.nodes[3 * blk.surface[3 * t + 2]];
      const Vec3 e1 = {x1[0] - x0[0], x1[1] - x0[1], x1[2] - x0[2]};
      const Vec3 e2 = {x2[0] - x0[0], x2[1] - x0[1], x2[2] - x0[2]};
      Vec3 nt = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                 e1[0] * e2[1] - e1[1] * e2[0]};
      const double len = norm3(nt);
      if (!(len > 0)) throw InputError(cat(who, ": surface triangle ", t, " is degenerate"));
      for (double& c : nt) c /= len;
      for (std::size_t n = 0; n < blk.nodes.size(); n += 3) {
        const double h = (blk.nodes[n] - x0[0]) * nt[0] + (blk.nodes[n + 1] - x0[1]) * nt[1] +
                         (blk.nodes[n + 2] - x0[2]) * nt[2];
        if (h > tol)
          throw InputError(cat(who, " is not convex: node ", n / 3, " lies ", h,
                               " m outside the plane of its surface triangle ", t,
                               " (the 3D DEM takes convex blocks)"));
      }
    }
    // Thin tetrahedra: the contact stiffness 4 s / h of a thin one is huge.
    for (int t = 0; t < blk.num_tets(); ++t) {
      std::array<double, 12> tx;
      for (int k = 0; k < 4; ++k)
        for (int d = 0; d < 3; ++d) tx[3 * k + d] = blk.nodes[3 * blk.tets[4 * t + k] + d];
      const std::array<double, 4> h = contact::tet_heights(tx);
      const double hmin = std::min({h[0], h[1], h[2], h[3]});
      if (hmin < 0.1 * _extent_min[b])
        throw InputError(cat(who, ": tetrahedron ", t, " is ", hmin,
                             " m high over a face, below 0.1 of the block's smallest extent ",
                             _extent_min[b], " m (remesh the block)"));
    }
    if (s.kind == BodyKind::free) ++_num_free;
    if (s.kind == BodyKind::prescribed)
      for (int d = 0; d < 3; ++d) _omega_pres[3 * b + d] = s.omega[d];
    if (s.kind != BodyKind::fixed)
      for (int d = 0; d < 3; ++d) _bodies.v[3 * b + d] = s.velocity[d];
  }
  _bodies.set_masses(_bodies.m);
  _nodes.assign(_ref.size(), 0);
  place_nodes();
  _face_tris.resize(nb);
  _planes.resize(nb);
  _unit_boxes.resize(nb);
  _face_axes.assign(6 * static_cast<std::size_t>(nb), 0.0);
  for (std::int32_t b = 0; b < nb; ++b) {
    _face[b] = contact::block_face_scale(view(b));
    height_sum += _face[b].mean_height;
    _face_tris[b] = contact::convex_face_triangles(view(b));
    const contact::BlockFaceScale& f = _face[b];
    const Quat q = orientation(b);
    const Vec3 n = rigid::rotate_back(
        q, {f.largest_face_normal[0], f.largest_face_normal[1], f.largest_face_normal[2]});
    const Vec3 r = rigid::rotate_back(q, {f.largest_face_centroid[0] - _bodies.x[3 * b],
                                          f.largest_face_centroid[1] - _bodies.x[3 * b + 1],
                                          f.largest_face_centroid[2] - _bodies.x[3 * b + 2]});
    std::copy(n.begin(), n.end(), &_face_axes[6 * b]);
    std::copy(r.begin(), r.end(), &_face_axes[6 * b + 3]);
  }
  for (std::int32_t b = 0; b < nb; ++b)
    if (bodies[b].kind == BodyKind::free) {
      const Vec3 in = principal_inertia(b);
      const Quat q = orientation(b);
      const Quat p = rigid::conjugate_momentum_from_velocity(q, in, bodies[b].omega);
      std::copy(p.begin(), p.end(), &_p[4 * b]);
    }
  _boundary_length = _setup.boundary_length > 0 ? _setup.boundary_length : height_sum / nb;
  _margin = _setup.margin > 0 ? _setup.margin : 0.2 * radius_min;

  for (const PlaneSpec& pl : planes) {
    const double len = norm3(pl.normal);
    if (!(len > 0) || !finite3(pl.normal) || !finite3(pl.point) || !finite3(pl.velocity))
      throw InputError(cat("3D DEM: plane '", pl.name,
                           "' needs a finite point, velocity and a "
                           "non-zero normal"));
    if (pl.material < 0 || pl.material >= _num_materials)
      throw InputError(cat("3D DEM: plane '", pl.name, "': material ", pl.material,
                           " is not one of the ", _num_materials));
    _plane_name.push_back(pl.name);
    for (int d = 0; d < 3; ++d) {
      _plane_point.push_back(pl.point[d]);
      _plane_normal.push_back(pl.normal[d] / len);
      _plane_velocity.push_back(pl.velocity[d]);
    }
    _plane_material.push_back(pl.material);
    _plates.push_back(plate_cuts(pl, len));
  }
  _plane_force.assign(_plane_point.size(), 0);
  _plane_moment.assign(_plane_point.size(), 0);
  _plane_rows.assign(
      _plane_material.size() * static_cast<std::size_t>(nb) * contact::law3d::history_width, 0.0);

  list_passes();
  update_broad_phase();
  _check_overlap = true;
  compute_loads(0);
  _check_overlap = false;
  reset_energy_balance();
}

contact::RigidMeshView Model3D::view(std::int32_t b) const {
  contact::RigidMeshView v;
  const auto n0 = static_cast<std::size_t>(_node_begin[b]),
             n1 = static_cast<std::size_t>(_node_begin[b + 1]);
  v.nodes = std::span<const double>(_nodes).subspan(3 * n0, 3 * (n1 - n0));
  const auto t0 = static_cast<std::size_t>(_tet_begin[b]),
             t1 = static_cast<std::size_t>(_tet_begin[b + 1]);
  v.tets = std::span<const int>(_tets).subspan(4 * t0, 4 * (t1 - t0));
  const auto s0 = static_cast<std::size_t>(_tri_begin[b]),
             s1 = static_cast<std::size_t>(_tri_begin[b + 1]);
  v.surface = std::span<const int>(_tris).subspan(3 * s0, 3 * (s1 - s0));
  v.centre = {_bodies.x[3 * b], _bodies.x[3 * b + 1], _bodies.x[3 * b + 2]};
  return v;
}

Vec3 Model3D::omega(std::int32_t b) const {
  if (_kind[b] != BodyKind::free) {
    const Vec3 w = get3(_omega_pres, b);
    return {_motion_scale * w[0], _motion_scale * w[1], _motion_scale * w[2]};
  }
  return rigid::angular_velocity(orientation(b),
                                 {_p[4 * b], _p[4 * b + 1], _p[4 * b + 2], _p[4 * b + 3]},
                                 principal_inertia(b));
}

Vec3 Model3D::angular_momentum(std::int32_t b) const {
  if (_kind[b] != BodyKind::free) return {0, 0, 0};
  return rigid::angular_momentum(orientation(b),
                                 {_p[4 * b], _p[4 * b + 1], _p[4 * b + 2], _p[4 * b + 3]});
}

void Model3D::set_velocity(std::int32_t b, const Vec3& v, const Vec3& w) {
  if (b < 0 || b >= num_bodies() || _kind[b] != BodyKind::free)
    throw InputError(cat("3D DEM: set_velocity: block ", b, " is not a free block"));
  for (int d = 0; d < 3; ++d) _bodies.v[3 * b + d] = v[d];
  const Quat p = rigid::conjugate_momentum_from_velocity(orientation(b), principal_inertia(b), w);
  std::copy(p.begin(), p.end(), &_p[4 * b]);
  if (_steps == 0) { // the loads at t = 0 see the new velocities
    compute_loads(0);
    reset_energy_balance();
  }
}

void Model3D::plane_outline(std::int32_t p, const Vec3& centre, double half,
                            std::vector<double>& outer, std::vector<double>& hole) const {
  outer.clear();
  hole.clear();
  const PlateCuts& pc = _plates[p];
  const double* o = &_plane_point[3 * p];
  const double* n = &_plane_normal[3 * p];
  double u[3], v[3];
  if (pc.shape == PlateShape::none) {
    // Any in-plane axes: u from the world axis least along n.
    const int k = std::abs(n[0]) <= std::abs(n[1]) && std::abs(n[0]) <= std::abs(n[2]) ? 0
                  : std::abs(n[1]) <= std::abs(n[2])                                   ? 1
                                                                                       : 2;
    double e[3] = {0, 0, 0};
    e[k] = 1;
    const double en = e[0] * n[0] + e[1] * n[1] + e[2] * n[2];
    for (int d = 0; d < 3; ++d) u[d] = e[d] - en * n[d];
    const double ul = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (double& c : u) c /= ul;
  } else {
    std::copy_n(pc.u, 3, u);
  }
  v[0] = n[1] * u[2] - n[2] * u[1];
  v[1] = n[2] * u[0] - n[0] * u[2];
  v[2] = n[0] * u[1] - n[1] * u[0];
  double c0[3];
  if (pc.shape == PlateShape::none) {
    const double dn =
        (centre[0] - o[0]) * n[0] + (centre[1] - o[1]) * n[1] + (centre[2] - o[2]) * n[2];
    for (int d = 0; d < 3; ++d) c0[d] = centre[d] - dn * n[d];
  } else {
    std::copy_n(o, 3, c0);
  }
  auto polygon = [&](PlateShape shape, double cu, double cv, double a, double b,
                     std::vector<double>& out) {
    auto add = [&](double pu, double pv) {
      for (int d = 0; d < 3; ++d) out.push_back(c0[d] + (cu + pu) * u[d] + (cv + pv) * v[d]);
    };
    if (shape == PlateShape::disc) {
      const int m = contact::max_lateral_cuts;
      const double rho = a * std::sqrt(2 * M_PI / (m * std::sin(2 * M_PI / m)));
      for (int k = 0; k < m; ++k)
        add(rho * std::cos(2 * M_PI * k / m), rho * std::sin(2 * M_PI * k / m));
    } else {
      add(-a, -b);
      add(a, -b);
      add(a, b);
      add(-a, b);
    }
  };
  if (pc.shape == PlateShape::none)
    polygon(PlateShape::rectangle, 0, 0, half, half, outer);
  else
    polygon(pc.shape, 0, 0, pc.half[0], pc.half[1], outer);
  if (pc.hole_shape != PlateShape::none)
    polygon(pc.hole_shape, pc.hole_centre[0], pc.hole_centre[1], pc.hole_half[0], pc.hole_half[1],
            hole);
}

double Model3D::solid_volume_in_box(const Vec3& lo, const Vec3& hi) const {
  contact::LateralCut cuts[4];
  const double w[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  const double q[4][2] = {{lo[0], 0}, {hi[0], 0}, {0, lo[1]}, {0, hi[1]}};
  for (int k = 0; k < 4; ++k) {
    cuts[k].q[0] = q[k][0];
    cuts[k].q[1] = q[k][1];
    cuts[k].q[2] = 0;
    cuts[k].w[0] = w[k][0];
    cuts[k].w[1] = w[k][1];
    cuts[k].w[2] = 0;
  }
  const double n[3] = {0, 0, 1};
  const double top[3] = {0, 0, hi[2]}, bottom[3] = {0, 0, lo[2]};
  contact::Box3 box;
  for (int d = 0; d < 3; ++d) {
    box.lo[d] = lo[d];
    box.hi[d] = hi[d];
  }
  double volume = 0;
  for (std::int32_t b = 0; b < num_bodies(); ++b) {
    if (_kind[b] != BodyKind::free || !contact::boxes_within(_box[b], box, 0)) continue;
    for (std::int32_t t = _tri_begin[b]; t < _tri_begin[b + 1]; ++t) {
      const auto [x0, x1, x2] = triangle(b, t);
      contact::HalfspaceMoments m;
      // Below the top less below the bottom, within the sides: -(n . n_T) int d dA.
      if (contact::region_moments(x0, x1, x2, top, n, cuts, 4, m)) volume -= m.normal[2] * m.d;
      if (contact::region_moments(x0, x1, x2, bottom, n, cuts, 4, m)) volume += m.normal[2] * m.d;
    }
  }
  return volume;
}

double Model3D::face_stiffness(std::int32_t a, std::int32_t b) const {
  return contact::law3d::face_contact_stiffness(law(_material[a], _material[b]).penalty, _face[a],
                                                _face[b]);
}

solve::Energies Model3D::energies() const {
  solve::Energies e;
  for (std::int32_t b = 0; b < num_bodies(); ++b) {
    if (_kind[b] != BodyKind::free) continue;
    const double* v = &_bodies.v[3 * b];
    e.kinetic += 0.5 * _bodies.m[b] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    e.kinetic += rigid::rotational_energy(orientation(b),
                                          {_p[4 * b], _p[4 * b + 1], _p[4 * b + 2], _p[4 * b + 3]},
                                          principal_inertia(b));
    const double* x = &_bodies.x[3 * b];
    e.gravity -= _bodies.m[b] *
                 (_setup.gravity[0] * x[0] + _setup.gravity[1] * x[1] + _setup.gravity[2] * x[2]);
  }
  e.contact = _contact_energy;
  e.buoyancy = _buoyancy_energy;
  return _ledger.closed(e);
}

void Model3D::reset_energy_balance() {
  _ledger.clear();
  _ledger.start(energies().total());
}

namespace {

// The spread of a contact patch on a block (modes3d.h), at most the mean
// squared distance from the centre over the block, (I1 + I2 + I3) / (2 m):
// a cuboid's (a^2 + b^2 + c^2) / 12, that of its widest (diagonal) section.
double patch_spread2(double mass, const Vec3& inertia) {
  return (inertia[0] + inertia[1] + inertia[2]) / (2 * mass);
}

// The leapfrog's bound with the damping ratio xi.
double damped_bound(double omega, double xi) {
  return 2 / omega * (std::sqrt(1 + xi * xi) - xi);
}

} // namespace

StepBound3D Model3D::initial_step_bound() const {
  // Masses, inertia, faces and laws are fixed at construction: computed once.
  if (_initial_bound_set) return _initial_bound;
  _initial_bound = compute_initial_step_bound();
  _initial_bound_set = true;
  return _initial_bound;
}

StepBound3D Model3D::compute_initial_step_bound() const {
  using contact::law3d::FrictionModel;
  const double kt = _setup.friction_model == FrictionModel::stick_slip ? _setup.kt_ratio : 0.0;
  double c_max = _setup.contact.damping;
  for (const PairLaw3D& pl : _setup.pair_laws) c_max = std::max(c_max, pl.law.damping);
  StepBound3D r;
  r.dt = std::numeric_limits<double>::infinity();
  if (num_bodies() < 2 && num_planes() == 0) return r; // nothing to touch
  rigid::BlockStiffness k6;
  for (std::int32_t b = 0; b < num_bodies(); ++b) {
    if (_kind[b] != BodyKind::free) continue;
    const Vec3 in = principal_inertia(b);
    const double i_min = std::min({in[0], in[1], in[2]});
    const double k = face_stiffness(b, b);
    // Pressed on its largest face and on the mirror of it through the
    // centre by blocks like it (principal frame).
    const double* fa = &_face_axes[6 * static_cast<std::size_t>(b)];
    const Vec3 n{fa[0], fa[1], fa[2]}, x{fa[3], fa[4], fa[5]};
    const double spread2 = patch_spread2(_bodies.m[b], in);
    k6.clear();
    rigid::add_contact_stiffness(k6, x, n, k, kt * k, spread2, 2);
    rigid::add_contact_stiffness(k6, {-x[0], -x[1], -x[2]}, {-n[0], -n[1], -n[2]}, k, kt * k,
                                 spread2, 2);
    const double w = std::sqrt(rigid::largest_frequency2(k6, _bodies.m[b], in, {1, 0, 0, 0}));
    // The damping ratio of Eq. 3.3 at an overlap of h/8 over the face.
    const double m_eff = 1 / (1 / _bodies.m[b] + _radius[b] * _radius[b] / i_min);
    const double h = _face[b].face_inverse_height > 0 ? 1 / _face[b].face_inverse_height : 0.0;
    const double xi = c_max * _face[b].largest_face_area * h / 8 / (2 * std::sqrt(k * m_eff));
    const double dt = damped_bound(w, xi);
    if (dt < r.dt) r = StepBound3D{dt, w, xi, b, 2};
  }
  return r;
}

StepBound3D Model3D::step_bound() const {
  const StepBound3D initial = initial_step_bound(), live = live_step_bound();
  return live.dt < initial.dt ? live : initial;
}

StepBound3D Model3D::live_step_bound() const {
  const StepBound3D initial = initial_step_bound();
  StepBound3D r;
  r.dt = std::numeric_limits<double>::infinity();
  const std::size_t nb = static_cast<std::size_t>(num_bodies());
  _bound_k.resize(nb);
  for (rigid::BlockStiffness& k6 : _bound_k) k6.clear();
  _bound_count.assign(nb, 0);
  auto free_block = [&](std::int32_t b) { return b >= 0 && _kind[b] == BodyKind::free; };
  auto add = [&](std::int32_t b, std::int32_t other, const LiveContact& c) {
    if (!free_block(b)) return;
    const Vec3 in = principal_inertia(b);
    double spread2 = patch_spread2(_bodies.m[b], in);
    if (other >= 0)
      spread2 = std::min(spread2, patch_spread2(_bodies.m[other], principal_inertia(other)));
    const Vec3 arm{c.point[0] - _bodies.x[3 * b], c.point[1] - _bodies.x[3 * b + 1],
                   c.point[2] - _bodies.x[3 * b + 2]};
    rigid::add_contact_stiffness(_bound_k[static_cast<std::size_t>(b)], arm, c.normal, c.k_n, c.k_t,
                                 spread2, free_block(other) ? 2.0 : 1.0);
    ++_bound_count[static_cast<std::size_t>(b)];
  };
  for (const LiveContact& c : _live) {
    add(c.a, c.b, c);
    add(c.b, c.a, c);
  }
  // The blocks by their Gershgorin bound, largest first: the eigenvalues
  // are needed only until the bound falls below the largest found.
  _bound_order.clear();
  for (std::int32_t b = 0; b < num_bodies(); ++b)
    if (_bound_count[static_cast<std::size_t>(b)] > 0)
      _bound_order.emplace_back(rigid::frequency2_bound(_bound_k[static_cast<std::size_t>(b)],
                                                        _bodies.m[b], principal_inertia(b),
                                                        orientation(b)),
                                b);
  std::sort(_bound_order.begin(), _bound_order.end(), [](const auto& x, const auto& y) {
    return x.first > y.first || (x.first == y.first && x.second < y.second);
  });
  double w2_max = 0;
  std::int32_t body = -1;
  for (const auto& [g, b] : _bound_order) {
    if (g <= w2_max) break;
    const double w2 = rigid::largest_frequency2(_bound_k[static_cast<std::size_t>(b)], _bodies.m[b],
                                                principal_inertia(b), orientation(b));
    if (w2 > w2_max) {
      w2_max = w2;
      body = b;
    }
  }
  if (body < 0) return r;
  const double w = std::sqrt(w2_max);
  // The damping ratio of the initial bound, scaled to the stiffer block.
  const double xi = std::isfinite(initial.dt) ? initial.xi * initial.omega / w : 0.0;
  return StepBound3D{damped_bound(w, xi), w, xi, body,
                     _bound_count[static_cast<std::size_t>(body)]};
}

Model3D::Snapshot Model3D::snapshot() const {
  Snapshot s;
  s.time = _time;
  s.steps = _steps;
  s.x = _bodies.x;
  s.v = _bodies.v;
  s.q = _q;
  s.p = _p;
  s.f = _bodies.f;
  s.tau = _tau;
  s.plane_point = _plane_point;
  s.plane_force = _plane_force;
  s.plane_moment = _plane_moment;
  s.plane_rows = _plane_rows;
  _history.save(s.history_pairs, s.history_values);
  s.work_in = _ledger.work_in();
  s.dissipated = _ledger.dissipated();
  s.energy0 = _ledger.reference();
  s.energy0_set = _ledger.started();
  s.power = _power;
  s.power_in = _power_in;
  s.contact_energy = _contact_energy;
  s.buoyancy_energy = _buoyancy_energy;
  return s;
}

void Model3D::restore(const Snapshot& s) {
  if (s.x.size() != _bodies.x.size() || s.v.size() != _bodies.v.size() || s.q.size() != _q.size() ||
      s.p.size() != _p.size() || s.f.size() != _bodies.f.size() || s.tau.size() != _tau.size() ||
      s.plane_point.size() != _plane_point.size() || s.plane_rows.size() != _plane_rows.size() ||
      s.history_pairs.size() % 2 != 0 ||
      s.history_values.size() !=
          s.history_pairs.size() / 2 * static_cast<std::size_t>(contact::law3d::history_width))
    throw InputError("3D DEM: the snapshot does not belong to this model (sizes differ)");
  for (std::size_t k = 0; k < s.history_pairs.size(); ++k)
    if (s.history_pairs[k] < 0 || s.history_pairs[k] >= num_bodies())
      throw InputError("3D DEM: the snapshot's friction history names a block out of range");
  _time = s.time;
  _steps = s.steps;
  _bodies.x = s.x;
  _bodies.v = s.v;
  _q = s.q;
  _p = s.p;
  _bodies.f = s.f;
  _tau = s.tau;
  _plane_point = s.plane_point;
  _plane_force = s.plane_force;
  _plane_moment = s.plane_moment;
  _plane_rows = s.plane_rows;
  _ledger.restore(s.energy0, s.energy0_set, s.work_in, s.dissipated);
  _power = s.power;
  _power_in = s.power_in;
  _contact_energy = s.contact_energy;
  _buoyancy_energy = s.buoyancy_energy;
  place_nodes();
  _history.load(s.history_pairs, s.history_values);
  _broad = contact::BroadPhase3D{};
  update_broad_phase();
}

namespace {
template <class T>
std::size_t bytes(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}
} // namespace

Model3D::Memory Model3D::memory() const {
  Memory m;
  m.bodies = bytes(_kind) + bytes(_material) + _bodies.bytes() + bytes(_volume) + bytes(_inertia) +
             bytes(_radius) + bytes(_q) + bytes(_p) + bytes(_tau) + bytes(_omega_pres) +
             bytes(_face) + bytes(_extent_min) + bytes(_box) + bytes(_needs_frames) +
             bytes(_omega_now) + bytes(_bound_k) + bytes(_bound_count) + bytes(_bound_order) +
             bytes(_face_axes);
  m.meshes = bytes(_node_begin) + bytes(_tet_begin) + bytes(_tri_begin) + bytes(_ref) +
             bytes(_nodes) + bytes(_tets) + bytes(_tris) + bytes(_tet_global) + bytes(_tet_body) +
             bytes(_frames) + bytes(_face_tris) + bytes(_planes) + bytes(_unit_boxes);
  for (const auto& f : _frames) m.meshes += bytes(f);
  for (const auto& f : _face_tris) m.meshes += bytes(f);
  for (const auto& p : _planes) m.meshes += bytes(p);
  for (const auto& u : _unit_boxes) m.meshes += bytes(u.tri) + bytes(u.tet);
  m.contact = _broad.memory() + bytes(_units) + bytes(_pair_state) + bytes(_pair_pen) +
              bytes(_pair_units) + _history.memory() + bytes(_live) + bytes(_plane_rows);
  for (const auto& u : _units)
    m.contact += bytes(u.a_in_b) + bytes(u.b_in_a) + bytes(u.box_a.tri) + bytes(u.box_a.tet) +
                 bytes(u.box_b.tri) + bytes(u.box_b.tet) + bytes(u.tri_id) + bytes(u.tet_id);
  m.num_bodies = num_bodies();
  m.num_tets = static_cast<std::int64_t>(_tet_body.size());
  m.num_pairs = static_cast<std::int64_t>(_broad.pairs().size());
  return m;
}

} // namespace rubble::dem3d
