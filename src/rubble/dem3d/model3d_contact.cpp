// The 3D DEM's contact passes (model3d.h): the body pairs, through their
// tetrahedral potential and the pair law, and the planes and plates.
#include "rubble/dem3d/model3d.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/common/parallel.h"
#include "rubble/contact/halfspace3d.h"
#include "rubble/contact/plate_band3d.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rubble::dem3d {

namespace {

// The least volume of a block inside a holed plate, relative to the
// block's, that is a contact. A block within the hole, or in the band along
// its rim, has the outline's part less the hole's, or the band's pieces
// added and taken away: they cancel to rounding (1e-17 of the block's
// volume), whose centroid lies hundreds of metres away, and counted as a
// contact it would set the live step bound 50 times lower. 1e-10 of a
// block's volume carries 1e-10 of the force of its whole volume pressed
// in. Without a hole nothing is taken away, and the least overlap counts.
constexpr double plate_rounding = 1e-10;

using contact::law3d::history_width;

// The largest phi a contact may have at the start: a tenth of the h/8
// stop (a penetration of h/80 between blocks, L_b/20 in a plane), far
// above the penetration of a block resting under its weight (about 5e-4
// for the shipped penalties), far below an overlap placed by mistake.
constexpr double overlap_phi = 0.05;

using contact::detail3d::cross;
using contact::detail3d::dot;

} // namespace

contact::law3d::PairLawResult Model3D::apply_law(const contact::BodyPairResult& pen,
                                                 const contact::law3d::BodyMotion& a,
                                                 const contact::law3d::BodyMotion& b,
                                                 const Law3D& lw, double k_face, double dt_law,
                                                 double* row) {
  contact::law3d::PairLawParams pp;
  pp.damping = lw.damping;
  pp.friction = lw.friction;
  pp.model = _setup.friction_model;
  pp.kt_ratio = _setup.kt_ratio;
  pp.face_stiffness = k_face;
  pp.dt = dt_law;
  std::span<double> span;
  if (row) span = std::span<double>(row, history_width);
  const contact::law3d::PairLawResult r = contact::law3d::body_pair_law(pen, a, b, pp, span);
  _contact_energy += r.penalty_energy + r.spring_energy;
  // Stick-slip books its slip per step; the dynamic model its power.
  _power += r.damping_power + (row ? 0.0 : r.friction_power);
  _slip += r.slip;
  return r;
}

void Model3D::release_spring(double* row) {
  if (row[3] > 0) _slip += (row[0] * row[0] + row[1] * row[1] + row[2] * row[2]) / (2 * row[3]);
  std::fill_n(row, history_width, 0.0);
}

void Model3D::body_contacts(double dt_law) {
  using contact::law3d::BodyMotion;
  using contact::law3d::FrictionModel;
  const auto pairs = _broad.pairs();
  const std::size_t np = pairs.size();
  _stats.body_pairs = static_cast<std::int32_t>(np);
  double* rows = _history.values();
  const bool sticky = _setup.friction_model == FrictionModel::stick_slip;
  // 1. Which pairs may touch (boxes within 0), and the blocks whose
  // tetrahedron frames they need.
  _pair_state.assign(np, 0);
  _pair_pen.resize(np);
  _pair_units.assign(np, 0);
  _needs_frames.assign(static_cast<std::size_t>(num_bodies()), 0);
  for (std::size_t k = 0; k < np; ++k) {
    const std::int32_t a = pairs[k].first, b = pairs[k].second;
    if (_kind[a] != BodyKind::free && _kind[b] != BodyKind::free) continue;
    if (!contact::boxes_within(_box[a], _box[b], 0)) {
      _pair_state[k] = 1;
      continue;
    }
    _pair_state[k] = 2;
    _needs_frames[a] = _needs_frames[b] = 1;
  }
  // 2. The gather and kernel, in parallel: frames per block, then each
  // pair's units and penalty result into its own slot.
  const int team =
      static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(_threads), np > 0 ? np : 1));
  if (_units.size() < static_cast<std::size_t>(team)) _units.resize(static_cast<std::size_t>(team));
  const auto nb = static_cast<std::int64_t>(num_bodies());
  const auto npairs = static_cast<std::int64_t>(np);
  par::region(team, [&](int t, int) {
    par::for_static(nb, [&](std::int64_t b) {
      if (_needs_frames[b]) {
        const contact::RigidMeshView v = view(static_cast<std::int32_t>(b));
        contact::tet_frames(v, _frames[b]);
        contact::face_planes(v, _face_tris[b], _planes[b]);
        contact::block_boxes(v, _unit_boxes[b]);
      }
    });
    par::for_dynamic(npairs, 16, [&](std::int64_t k) {
      if (_pair_state[k] != 2) return;
      const std::int32_t a = pairs[k].first, b = pairs[k].second;
      const contact::RigidMeshView va = view(a), vb = view(b);
      // Apart by a face plane of either block (where convex): no unit can
      // overlap, and the laws take the pair as one without units.
      if (contact::outside_a_face(_planes[a], vb.nodes) ||
          contact::outside_a_face(_planes[b], va.nodes)) {
        _pair_state[k] = 1;
        return;
      }
      contact::UnitCandidates& units = _units[static_cast<std::size_t>(t)];
      contact::candidate_units(_unit_boxes[a], _unit_boxes[b], 0, units);
      if (units.a_in_b.empty() && units.b_in_a.empty()) {
        _pair_state[k] = 1;
        return;
      }
      // The pair's volume reference: the centre of the boxes' overlap.
      std::array<double, 3> origin;
      for (int d = 0; d < 3; ++d)
        origin[d] =
            0.5 * (std::max(_box[a].lo[d], _box[b].lo[d]) + std::min(_box[a].hi[d], _box[b].hi[d]));
      _pair_pen[k] = contact::body_pair_contact(va, vb, units.a_in_b, units.b_in_a, origin,
                                                law(_material[a], _material[b]).penalty, _frames[a],
                                                _frames[b], _planes[a], _planes[b]);
      _pair_units[k] = static_cast<std::int64_t>(units.a_in_b.size() + units.b_in_a.size());
    });
  });
  // 3. Laws, histories and loads in pair order (one thread), with each
  // block's angular velocity once.
  _omega_now.resize(3 * static_cast<std::size_t>(num_bodies()));
  for (std::int32_t b = 0; b < num_bodies(); ++b) {
    const Vec3 w = omega(b);
    std::copy(w.begin(), w.end(), &_omega_now[3 * static_cast<std::size_t>(b)]);
  }
  auto omega_now = [this](std::int32_t b) {
    const double* w = &_omega_now[3 * static_cast<std::size_t>(b)];
    return Vec3{w[0], w[1], w[2]};
  };
  for (std::size_t k = 0; k < np; ++k) {
    if (_pair_state[k] == 0) continue;
    const std::int32_t a = pairs[k].first, b = pairs[k].second;
    if (_pair_state[k] == 1) {
      if (sticky) release_spring(rows + history_width * k);
      continue;
    }
    const contact::BodyPairResult& pen = _pair_pen[k];
    _stats.units += _pair_units[k];
    if (_check_overlap && pen.phi_max > overlap_phi)
      throw InputError(cat("3D DEM: blocks ", a, " and ", b, " overlap at the start by ",
                           pen.volume, " m^3, ", pen.depth, " m deep (centres at ",
                           _bodies.x[3 * a], ", ", _bodies.x[3 * a + 1], ", ", _bodies.x[3 * a + 2],
                           " and ", _bodies.x[3 * b], ", ", _bodies.x[3 * b + 1], ", ",
                           _bodies.x[3 * b + 2], " m)"));
    if (pen.phi_max > 0.5)
      throw RunError(cat("3D DEM: blocks ", a, " and ", b, " at t = ", _time + dt_law,
                         " s: a penetration passed h/8 of a tetrahedron (phi = ", pen.phi_max,
                         " > 1/2, depth ", pen.depth,
                         " m), beyond which the potential's force falls; reduce the time step or "
                         "the loads, or raise the penalty"));
    _stats.phi_max = std::max(_stats.phi_max, pen.phi_max);
    const Law3D& lw = law(_material[a], _material[b]);
    BodyMotion ma{
        {_bodies.x[3 * a], _bodies.x[3 * a + 1], _bodies.x[3 * a + 2]}, velocity(a), omega_now(a)};
    BodyMotion mb{
        {_bodies.x[3 * b], _bodies.x[3 * b + 1], _bodies.x[3 * b + 2]}, velocity(b), omega_now(b)};
    const double k_face = contact::law3d::face_contact_stiffness(lw.penalty, _face[a], _face[b]);
    const contact::law3d::PairLawResult r =
        apply_law(pen, ma, mb, lw, k_face, dt_law, sticky ? rows + history_width * k : nullptr);
    for (int d = 0; d < 3; ++d) {
      _bodies.f[3 * a + d] += r.force_a[d];
      _tau[3 * a + d] += r.torque_a[d];
      _bodies.f[3 * b + d] -= r.force_a[d];
      _tau[3 * b + d] += r.torque_b[d];
    }
    if (r.active) {
      ++_stats.active_pairs;
      _live.push_back(
          {a, b, contact::law3d::live_normal_stiffness(k_face, r.penalty_normal, r.penalty_energy),
           r.k_t, r.normal, r.point});
    }
  }
}

bool Model3D::plane_penetration(std::int32_t b, const double* o, const double* n,
                                const contact::LateralCut* outer, int n_outer,
                                const contact::LateralCut* hole, int n_hole, double k,
                                contact::BodyPairResult& pen) const {
  const double* c = &_bodies.x[3 * b];
  // Flux sums over the surface inside the region (outline less hole):
  // I1 = sum (n . n_T) int d dA, Ix = sum (n . n_T) int d (x - o) dA,
  // I2 = sum (n . n_T) int d^2 dA.
  double i1 = 0, ix[3] = {0, 0, 0}, i2 = 0, dmax = 0;
  int units = 0;
  for (std::int32_t t = _tri_begin[b]; t < _tri_begin[b + 1]; ++t) {
    const auto [x0, x1, x2] = triangle(b, t);
    contact::HalfspaceMoments m;
    if (!contact::region_moments(x0, x1, x2, o, n, outer, n_outer, m)) continue;
    double sg = dot(n, m.normal);
    i1 += sg * m.d;
    i2 += sg * m.d2;
    for (int d = 0; d < 3; ++d) ix[d] += sg * m.dy[d];
    dmax = std::max(dmax, m.d_max);
    ++units;
    if (n_hole > 0) {
      contact::HalfspaceMoments h;
      if (contact::region_moments(x0, x1, x2, o, n, hole, n_hole, h)) {
        i1 -= sg * h.d;
        i2 -= sg * h.d2;
        for (int d = 0; d < 3; ++d) ix[d] -= sg * h.dy[d];
      }
    }
  }
  const double vol = -i1;
  if (!(vol > (n_hole > 0 ? plate_rounding * _volume[b] : 0.0)) || units == 0) return false;
  const double dvol = -i2 / 2; // int d dV
  // The centroid of the part inside: int (x - o) dV = -Ix + n int d dV.
  double xc[3], force[3];
  for (int d = 0; d < 3; ++d) {
    xc[d] = o[d] + (-ix[d] + n[d] * dvol) / vol;
    force[d] = k * vol * n[d];
  }
  const double arm_a[3] = {xc[0] - c[0], xc[1] - c[1], xc[2] - c[2]};
  const double arm_o[3] = {xc[0] - o[0], xc[1] - o[1], xc[2] - o[2]};
  double ta[3], to[3];
  cross(arm_a, force, ta);
  cross(arm_o, force, to);
  for (int d = 0; d < 3; ++d) {
    pen.force[d] = force[d];
    pen.torque_a[d] = ta[d];
    pen.torque_b[d] = -to[d];
    pen.point[d] = xc[d];
  }
  pen.volume = vol;
  pen.energy = k * dvol;
  pen.phi_area = vol / _boundary_length;
  pen.phi_max = dmax / _boundary_length;
  pen.depth = dmax;
  pen.units = units;
  return true;
}

bool Model3D::plate_band(std::int32_t b, std::int32_t p, double k, contact::BodyPairResult& pen) {
  using contact::LinearField;
  const double* o = &_plane_point[3 * p];
  const double* n = &_plane_normal[3 * p];
  const PlateCuts& pc = _plates[p];
  // The block's nodes relative to o, and the fields over them.
  const std::int32_t n0 = _node_begin[b], n1 = _node_begin[b + 1];
  auto node = [&](std::int32_t i, double* y) {
    for (int d = 0; d < 3; ++d) y[d] = _nodes[3 * i + d] - o[d];
  };
  auto range = [&](const LinearField& f, double& lo, double& hi) {
    lo = std::numeric_limits<double>::infinity();
    hi = -lo;
    for (std::int32_t i = n0; i < n1; ++i) {
      double y[3];
      node(i, y);
      const double v = f.at(y);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  };
  // Whether a side's distance field (|grad| = 1) falls below `bound` on the
  // block: first from its centre and radius, then from its nodes.
  double c_rel[3];
  for (int d = 0; d < 3; ++d) c_rel[d] = _bodies.x[3 * b + d] - o[d];
  auto below = [&](const LinearField& f, double bound) {
    if (f.at(c_rel) - _radius[b] >= bound) return false;
    double lo, hi;
    range(f, lo, hi);
    return lo < bound;
  };
  const LinearField depth{{-n[0], -n[1], -n[2]}, 0};
  double dlo, dmax;
  range(depth, dlo, dmax);
  if (!(dmax > 0)) return false;
  // The outline's sides within dmax of the block (the others are farther
  // inside than any depth), and the hole's: inactive when the block lies
  // beyond one side of it by dmax or more.
  std::vector<LinearField>& s0 = _band_fields;
  s0.assign(1, depth);
  for (const contact::LateralCut& cut : pc.outer) {
    const LinearField e{{cut.w[0], cut.w[1], cut.w[2]}, -dot(cut.q, cut.w)};
    if (below(e, dmax)) s0.push_back(e);
  }
  std::vector<LinearField>& hole = _band_hole;
  hole.clear();
  bool hole_near = !pc.hole.empty();
  for (const contact::LateralCut& cut : pc.hole) {
    const LinearField h{{-cut.w[0], -cut.w[1], -cut.w[2]}, dot(cut.q, cut.w)};
    if (hole_near && !below(h, dmax)) hole_near = false;
    hole.push_back(h);
  }
  if (s0.size() == 1 && !hole_near) return false; // f = d: the surface integrals hold
  // The block's tetrahedra relative to o.
  _band_tets.clear();
  for (std::int32_t t = _tet_begin[b]; t < _tet_begin[b + 1]; ++t) {
    contact::ClipTet ct;
    for (int v = 0; v < 4; ++v) node(n0 + _tets[4 * t + v], ct.x[v]);
    _band_tets.push_back(ct);
  }
  const std::span<const contact::ClipTet> tets(_band_tets);
  const std::size_t nh = hole.size();
  // The hole's wedges the block may reach: h_k within dmax somewhere, and
  // h_k not below both neighbours everywhere.
  _band_wedge.assign(nh, 0);
  if (hole_near)
    for (std::size_t kk = 0; kk < nh; ++kk) {
      double lo, hi;
      range(hole[kk], lo, hi);
      if (lo > dmax) continue;
      double l1, h1, l2, h2;
      range(contact::difference(hole[kk], hole[(kk + 1) % nh]), l1, h1);
      range(contact::difference(hole[kk], hole[(kk + nh - 1) % nh]), l2, h2);
      if (h1 >= 0 && h2 >= 0) _band_wedge[kk] = 1;
    }
  auto in_chosen_wedge = [&](const double* y) {
    std::size_t best = 0;
    double hb = -std::numeric_limits<double>::infinity();
    for (std::size_t kk = 0; kk < nh; ++kk) {
      const double v = hole[kk].at(y);
      if (v > hb) {
        hb = v;
        best = kk;
      }
    }
    return nh > 0 && _band_wedge[best] != 0;
  };
  contact::BandMoments m;
  const std::span<const LinearField> none;
  contact::band_min(tets, std::span<const LinearField>(s0), none, depth, 1.0, _band_cons,
                    _band_scratch, m, [&](const double* y) { return !in_chosen_wedge(y); });
  for (std::size_t kk = 0; kk < nh; ++kk) {
    if (!_band_wedge[kk]) continue;
    _band_extra.clear();
    for (std::size_t l = 0; l < nh; ++l)
      if (l != kk) _band_extra.push_back(contact::difference(hole[kk], hole[l]));
    _band_s1.assign(s0.begin(), s0.end());
    _band_s1.push_back(hole[kk]);
    contact::band_min(tets, std::span<const LinearField>(_band_s1),
                      std::span<const LinearField>(_band_extra), depth, 1.0, _band_cons,
                      _band_scratch, m, [](const double*) { return true; });
    contact::band_min(tets, std::span<const LinearField>(s0),
                      std::span<const LinearField>(_band_extra), depth, -1.0, _band_cons,
                      _band_scratch, m, [](const double*) { return false; });
  }
  if (!(m.volume > (hole_near ? plate_rounding * _volume[b] : 0.0)) || m.pieces == 0) return false;
  const double* c = &_bodies.x[3 * b];
  const double co[3] = {c[0] - o[0], c[1] - o[1], c[2] - o[2]};
  double cg[3];
  cross(co, m.grad, cg);
  for (int d = 0; d < 3; ++d) {
    pen.force[d] = -k * m.grad[d];
    // About the centre: -k int (x - c) x grad f = -k (int x x g - (c - o) x int g).
    pen.torque_a[d] = -k * (m.moment_grad[d] - cg[d]);
    pen.torque_b[d] = k * m.moment_grad[d]; // the plate's, about o
    pen.point[d] = o[d] + m.moment[d] / m.volume;
  }
  pen.volume = m.volume;
  pen.energy = k * m.f;
  pen.phi_area = m.volume / _boundary_length;
  pen.phi_max = m.f_max / _boundary_length;
  pen.depth = m.d_max;
  pen.units = m.pieces;
  return true;
}

void Model3D::plane_contacts(double dt_law) {
  using contact::law3d::BodyMotion;
  using contact::law3d::FrictionModel;
  const bool sticky = _setup.friction_model == FrictionModel::stick_slip;
  const std::int32_t nb = num_bodies();
  auto release = [&](double* row) {
    if (sticky) release_spring(row);
  };
  for (std::int32_t p = 0; p < num_planes(); ++p) {
    const double* o = &_plane_point[3 * p];
    const double* n = &_plane_normal[3 * p];
    const PlateCuts& pc = _plates[p];
    // The cuts at the plate's current place: outline first, then the hole.
    _cut_scratch.clear();
    for (const auto* list : {&pc.outer, &pc.hole})
      for (contact::LateralCut c : *list) {
        for (int d = 0; d < 3; ++d) c.q[d] += o[d];
        _cut_scratch.push_back(c);
      }
    const contact::LateralCut* outer = _cut_scratch.data();
    const contact::LateralCut* hole = outer + pc.outer.size();
    const int n_outer = static_cast<int>(pc.outer.size()),
              n_hole = static_cast<int>(pc.hole.size());
    for (std::int32_t b = 0; b < nb; ++b) {
      if (_kind[b] != BodyKind::free) continue;
      double* row = &_plane_rows[(static_cast<std::size_t>(p) * nb + b) * history_width];
      const double* c = &_bodies.x[3 * b];
      const double r = _radius[b];
      const double lift = dot(c, n) - dot(o, n); // height of the centre over the plane
      bool apart = lift > r;
      if (!apart && pc.shape != PlateShape::none) { // beside the outline, or within the hole
        const double rel[3] = {c[0] - o[0], c[1] - o[1], c[2] - o[2]};
        const double cu = dot(rel, pc.u), cv = dot(rel, pc.v);
        apart = pc.shape == PlateShape::disc
                    ? std::hypot(cu, cv) > pc.half[0] + r
                    : std::abs(cu) > pc.half[0] + r || std::abs(cv) > pc.half[1] + r;
        if (!apart && pc.hole_shape != PlateShape::none) {
          const double hu = cu - pc.hole_centre[0], hv = cv - pc.hole_centre[1];
          apart = pc.hole_shape == PlateShape::disc
                      ? std::hypot(hu, hv) <
                            pc.hole_half[0] * std::cos(M_PI / contact::max_lateral_cuts) - r
                      : std::abs(hu) < pc.hole_half[0] - r && std::abs(hv) < pc.hole_half[1] - r;
        }
      }
      if (apart) {
        release(row);
        continue;
      }
      const Law3D& lw = law(_material[b], _plane_material[p]);
      const double k = lw.penalty / _boundary_length;
      contact::BodyPairResult pen;
      if (!(pc.shape != PlateShape::none && plate_band(b, p, k, pen)) &&
          !plane_penetration(b, o, n, outer, n_outer, hole, n_hole, k, pen)) {
        release(row);
        continue;
      }
      if (_check_overlap && pen.phi_max > overlap_phi)
        throw InputError(cat("3D DEM: block ", b, " starts ", pen.phi_max * _boundary_length,
                             " m deep in plane '", _plane_name[p], "' (", pen.volume,
                             " m^3 inside; more than ", overlap_phi, " L_b)"));
      if (pen.phi_max > 0.5)
        throw RunError(cat("3D DEM: block ", b, " and plane '", _plane_name[p], "' at t = ",
                           _time + dt_law, " s: the penetration ", pen.phi_max * _boundary_length,
                           " m passed L_b / 2 = ", 0.5 * _boundary_length,
                           " m; reduce the time step or the loads, or raise the penalty"));
      _stats.phi_max = std::max(_stats.phi_max, pen.phi_max);
      BodyMotion ma{{c[0], c[1], c[2]}, velocity(b), omega(b)};
      BodyMotion mp{{o[0], o[1], o[2]},
                    {_motion_scale * _plane_velocity[3 * p],
                     _motion_scale * _plane_velocity[3 * p + 1],
                     _motion_scale * _plane_velocity[3 * p + 2]},
                    {0, 0, 0}};
      const double k_face = k * _face[b].largest_face_area;
      const contact::law3d::PairLawResult res =
          apply_law(pen, ma, mp, lw, k_face, dt_law, sticky ? row : nullptr);
      for (int d = 0; d < 3; ++d) {
        _bodies.f[3 * b + d] += res.force_a[d];
        _tau[3 * b + d] += res.torque_a[d];
        _plane_force[3 * p + d] -= res.force_a[d];
        _plane_moment[3 * p + d] += res.torque_b[d];
      }
      if (res.active) {
        ++_stats.plane_contacts;
        _live.push_back(
            {b, -1 - p,
             contact::law3d::live_normal_stiffness(k_face, res.penalty_normal, res.penalty_energy),
             res.k_t, res.normal, res.point});
      }
    }
  }
}

} // namespace rubble::dem3d
