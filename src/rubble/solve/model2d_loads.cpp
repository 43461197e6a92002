// The 2D model's body loads (model2d.h): the forces on prescribed bodies
// and boundaries and the power they put in, gravity, buoyancy, drag and
// mass-proportional damping of the free bodies, outside the threaded
// step's node region (which takes the same loads per thread: node_part).
#include "rubble/common/parallel.h"
#include "rubble/solve/model2d.h"
#include "rubble/solve/model2d_parts.h"

#include "rubble/loads/body_forces.h"

#include <algorithm>

namespace rubble::solve {
using namespace detail;

void Model2D::body_loads(double g, bool buoyant, double dissipation, double element_power) {
  const double power_in = kinematic_loads();
  // Weight from the physical mass: _nodes.m is the (scaled) inertia.
  const double gm = g / _setup.mass_scale;
  const std::int32_t* ln = _sleep.awake.loaded_nodes.data();
  const auto nl = static_cast<std::int64_t>(_sleep.awake.loaded_nodes.size());
  auto weigh = [&](std::int64_t i) { weigh_node(ln[i], gm); };
  // Mass-proportional damping, its dissipation summed in blocks, then over
  // the blocks in order.
  const std::size_t nf = _sleep.awake.free.size(),
                    nbf = _plan.has(Pass2D::mass_damping) ? blocks(nf, sum_block) : 0;
  _damp_sum.assign(nbf, 0.0);
  auto damp = [&](std::int64_t b) {
    double d = 0;
    const auto ub = static_cast<std::size_t>(b);
    for (std::size_t i = ub * sum_block; i < std::min(nf, (ub + 1) * sum_block); ++i)
      d += damp_node(_sleep.awake.free[i]);
    _damp_sum[ub] = d;
  };
  const auto nbd = static_cast<std::int64_t>(nbf);
  // Weight, then (in water) buoyancy and drag, then damping, in this order.
  auto node_loads = [&](bool weight, bool damping) {
    const std::int64_t nw = weight && g != 0 ? nl : 0, nd = damping ? nbd : 0;
    if (_parallel_nodes && nw + nd > 0) {
      // One team for both loops (a parallel region costs a wake-up of the
      // other threads); the barrier between them keeps a node's weight
      // before its damping, as in the serial order.
      par::region(_threads, [&](int t, int team) {
        if (team == _threads) {
          const auto [lo, hi] = entries_in(ln, nw, _par.node_split[t], _par.node_split[t + 1]);
          for (std::int64_t i = lo; i < hi; ++i) weigh(i);
          par::barrier();
        } else {
          par::for_static(nw, weigh);
        }
        par::for_static(nd, damp);
      });
    } else {
      for (std::int64_t i = 0; i < nw; ++i) weigh(i);
      for (std::int64_t b = 0; b < nd; ++b) damp(b);
    }
  };
  const bool wet = _setup.water && (g != 0 || _setup.drag_linear > 0 || _setup.drag_quadratic > 0);
  node_loads(true, !wet);
  if (buoyant) _buoyancy_energy = buoyancy_pass(g);
  if (_setup.water && (_setup.drag_linear > 0 || _setup.drag_quadratic > 0))
    dissipation +=
        loads::add_drag(_sleep.awake.loaded_tri, _nodes.x, _nodes.v, _setup.water_density,
                        _setup.water_level, _setup.drag_linear, _setup.drag_quadratic, _nodes.f);
  if (wet) node_loads(false, true);
  close_loads(dissipation, power_in, element_power);
}

double Model2D::kinematic_loads() {
  // Forces on prescribed bodies: what the others do to them.
  for (auto& mf : _material_force) mf = {0.0, 0.0};
  double power_in = 0;
  for (auto n : _kinematic_nodes) {
    const std::int32_t mat = _body_material[_node_body[n]];
    _material_force[mat][0] += _nodes.f[2 * n];
    _material_force[mat][1] += _nodes.f[2 * n + 1];
    power_in -= _nodes.f[2 * n] * _nodes.v[2 * n] + _nodes.f[2 * n + 1] * _nodes.v[2 * n + 1];
  }
  return power_in;
}

void Model2D::close_loads(double dissipation, double power_in, double element_power) {
  for (double d : _damp_sum) dissipation += d;
  for (auto& bf : _boundary_force) bf = {0.0, 0.0};
  for (std::size_t i = 0; i < _bc_nodes.size(); ++i) {
    const std::int32_t n = _bc_nodes[i];
    const auto& vp = _setup.boundaries[_bc_index[i]].velocity;
    _boundary_force[_bc_index[i]][0] += _nodes.f[2 * n];
    _boundary_force[_bc_index[i]][1] += _nodes.f[2 * n + 1];
    power_in -= _motion_scale * (_nodes.f[2 * n] * vp[0] + _nodes.f[2 * n + 1] * vp[1]);
  }
  if (_has_viscosity) dissipation += element_power;
  _dissipation_rate = dissipation;
  _power_in = power_in;
  if (_sleep.on) {
    // Still pairs (constant), and no force moves a sleeping node.
    _contact_energy += _sleep.frozen_contact_energy;
    _active_pairs += _sleep.frozen_pairs;
    _buoyancy_energy += _sleep.frozen_buoyancy_per_g * (_setup.gravity * _load_scale);
    for (std::size_t m = 0; m < _material_force.size(); ++m)
      for (int d = 0; d < 2; ++d) _material_force[m][d] += _sleep.frozen_material_force[m][d];
    for (auto n : _sleep.sleeping_free) _nodes.f[2 * n] = _nodes.f[2 * n + 1] = 0.0;
  }
}

void Model2D::damp_block(std::size_t b) {
  // The damping dissipation of block b of the free nodes (the block's
  // entries summed in order, whoever computed them).
  const std::size_t nf = _sleep.awake.free.size();
  double d = 0;
  for (std::size_t i = b * sum_block; i < std::min(nf, (b + 1) * sum_block); ++i)
    d += _par.dnode[i];
  _damp_sum[b] = d;
}

} // namespace rubble::solve
