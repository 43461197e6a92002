#include "rubble/common/parallel.h"
#include "rubble/solve/model2d.h"
#include "rubble/solve/model2d_parts.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/loads/body_forces.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>

namespace rubble::solve {
// The parts shared by the model's files (model2d_parts.h).
using namespace detail;

void Model2D::element_pass(double* power, Lap* lap, bool check_broad, double buoy_g,
                           const ContactArgs* contact, NodeStep* ns) {
  const std::span<const std::int32_t> cells(_sleep.awake.cells);
  const std::size_t nb = blocks(cells.size(), sum_block);
  _block_sum.assign(nb, 0.0);
  _block_bad.assign(nb, -1);
  std::fill(_par.thread_bad.begin(), _par.thread_bad.end(), 0);
  std::fill(_par.thread_broke.begin(), _par.thread_broke.end(), 0);
  const bool soften = _bond_pass && _softening > 0;
  if (buoy_g != 0) _buoy_sum.assign(blocks(_sleep.awake.loaded_tri.size() / 3, sum_block), 0.0);
  if (_plan.step.where(Pass2D::elements) != Region::cells) {
    std::fill(_nodes.f.begin(), _nodes.f.end(), 0.0);
    for (std::size_t b = 0; b < nb; ++b) {
      const std::size_t begin = b * sum_block, n = std::min(sum_block, cells.size() - begin);
      _block_bad[b] = fem::cst_internal_forces(_geometry, _cells, _cell_material, _setup.materials,
                                               cells.subspan(begin, n), _nodes.x, _nodes.v,
                                               _nodes.f, power ? &_block_sum[b] : nullptr);
    }
  } else {
    const auto nn = static_cast<std::int64_t>(num_nodes());
    const std::int32_t* off = _par.elem_slots.offsets().data();
    const std::int32_t* slot = _par.elem_slots.array().data();
    int region_team = 1;
    par::region(_threads, [&](int t, int team) {
      // Each thread a contiguous range of the blocks, aligned with the nodes
      // it owns (build_thread_slots); a smaller team shares them out.
      _par.clock_start(t);
      if (t == 0) region_team = team;
      auto block = [&](std::size_t b) {
        _block_bad[b] = fem::cst_element_forces(
            _geometry, _cells, _cell_material, _setup.materials, cells, b * sum_block,
            std::min(cells.size(), (b + 1) * sum_block), _nodes.x, _nodes.v, _par.fe.data(),
            power ? &_block_sum[b] : nullptr);
        if (_block_bad[b] >= 0) _par.thread_bad[static_cast<std::size_t>(t)] = 1;
      };
      // The broad phase's check reads the positions only: its part here
      // saves the check its own region; every thread's flag is read after
      // the barrier that follows it.
      if (check_broad) {
        _par.thread_far[static_cast<std::size_t>(t)] = _broad.needs_rebuild_part(_nodes.x, t, team);
        if (t == 0 && lap) lap->to(_pass_times.broad_phase);
        par::barrier();
      }
      for (int q = t; q < _threads; q += team)
        for (std::size_t b = _par.elem_split[q]; b < _par.elem_split[q + 1]; ++b) block(b);
      _par.tick(t, &ThreadTimes::cells);
      if (buoy_g != 0) {
        if (t == 0 && lap) lap->to(_pass_times.elements);
        buoyancy_cells(t, team, buoy_g);
        if (t == 0 && lap) lap->to(_pass_times.body_loads);
      }
      _par.tick(t, &ThreadTimes::buoyancy);
      // The contact pass too, unless the broad phase must be rebuilt first
      // (every thread reads the same flags). The pairs read positions and
      // velocities only: the barrier after them serves the cells' loads
      // (the gather and the buoyancy scatter read other threads' cells) and
      // the join (other threads' exports) alike.
      // (contact: only with check_broad, whose flags it reads.)
      bool eval = contact != nullptr;
      for (int u = 0; eval && u < team; ++u)
        eval = _par.thread_far[static_cast<std::size_t>(u)] == 0;
      if (eval) {
        if (t == 0 && lap) lap->to(_pass_times.elements);
        contact_eval_part(t, team, contact->dt, contact->params, contact->hist);
        if (t == 0 && lap) lap->to(_pass_times.contact);
        _par.tick(t, &ThreadTimes::contact);
      }
      par::barrier();
      _par.tick(t, &ThreadTimes::wait);
      // Each node sums its cells' loads in cell order, as the serial scatter;
      // each thread its own nodes (the same ones in every node loop).
      const auto [n0, n1] = owned_nodes(_par.node_split, _threads, t, team, nn);
      for (std::int64_t n = n0; n < n1; ++n) {
        double fx = 0, fy = 0;
        for (std::int32_t q = off[n]; q < off[n + 1]; ++q) {
          fx += _par.fe[2 * static_cast<std::size_t>(slot[q])];
          fy += _par.fe[2 * static_cast<std::size_t>(slot[q]) + 1];
        }
        _nodes.f[2 * n] = fx;
        _nodes.f[2 * n + 1] = fy;
      }
      if (eval && t == 0) _contact_done = true; // joined in the node region
      // The node work in the same region, unless the cells or the broad
      // phase stop the step first (the rebuild, the inverted cell's error).
      bool go = ns != nullptr && eval;
      for (int u = 0; go && u < team; ++u) go = _par.thread_bad[static_cast<std::size_t>(u)] == 0;
      if (go) {
        // The cohesive forces on the thread's own nodes, after their cells'
        // (a smaller team's own nodes are not the parts': a barrier first).
        if (soften) {
          if (team != _threads) {
            par::barrier();
          }
          for (int q = t; q < _threads; q += team) {
            const auto uq = static_cast<std::size_t>(q);
            const auto c0 = static_cast<std::size_t>(_par.coh_off[uq]),
                       c1 = static_cast<std::size_t>(_par.coh_off[uq + 1]);
            _par.coh_deferred[uq].clear();
            _par.thread_broke[static_cast<std::size_t>(t)] += bonds::cohesive_part(
                _points, _strengths, _setup.bond_law, _nodes.x, _bond_history, _nodes.f,
                std::span<const std::int32_t>(_par.coh_pts).subspan(c0, c1 - c0),
                std::span<const std::uint8_t>(_par.coh_role).subspan(c0, c1 - c0),
                {_par.node_split[uq], _par.node_split[uq + 1]}, _par.coh_deferred[uq]);
          }
          // (And after them: a smaller team joins the contact forces on
          // other nodes than the parts'.)
          if (team != _threads) {
            par::barrier();
          }
          if (t == 0 && lap) lap->to(_pass_times.bonds);
        }
        _par.tick(t, &ThreadTimes::gather);
        if (t == 0) ns->done = true;
        node_part(*ns, t, team, true);
      } else {
        _par.tick(t, &ThreadTimes::gather);
      }
    });
    _par.clock_close(region_team);
    if (check_broad) {
      _broad_far = false;
      for (int u = 0; u < region_team; ++u) _broad_far = _broad_far || _par.thread_far[u] != 0;
    }
  }
  if (soften && ns && ns->done) {
    // The shared points' history, written after the region (every thread
    // read the same state meanwhile).
    for (const auto& d : _par.coh_deferred) bonds::apply_deferred(_bond_history, d);
    for (const auto b : _par.thread_broke) _softening -= b;
  }
  if (power) {
    double sum = 0;
    for (double p : _block_sum) sum += p;
    *power = sum;
  }
  if (buoy_g != 0) _buoyancy_energy = buoyancy_energy_sum();
  std::int32_t bad = -1;
  for (std::size_t b = 0; b < nb && bad < 0; ++b) bad = _block_bad[b];
  if (bad >= 0) {
    const std::int32_t* cn = &_cells[3 * bad];
    throw RunError(cat("cell ", bad, " (body ", _mesh.cell_body()[bad], ") inverted at t = ", _time,
                       " s (step ", _steps, "), corners (", _nodes.x[2 * cn[0]], ", ",
                       _nodes.x[2 * cn[0] + 1], ") (", _nodes.x[2 * cn[1]], ", ",
                       _nodes.x[2 * cn[1] + 1], ") (", _nodes.x[2 * cn[2]], ", ",
                       _nodes.x[2 * cn[2] + 1],
                       "): the time step or the penalty may be too large for "
                       "this deformation, or the material too soft"));
  }
}

double Model2D::buoyancy_pass(double g) {
  const double rho_w = _setup.water_density, yw = _setup.water_level;
  const std::span<const std::int32_t> tri(_sleep.awake.loaded_tri);
  const std::size_t nc = tri.size() / 3, nb = blocks(nc, sum_block);
  _buoy_sum.assign(nb, 0.0);
  if (_threads <= 1 || nc < _min_par_cells) {
    for (std::size_t b = 0; b < nb; ++b) {
      const std::size_t begin = b * sum_block, n = std::min(sum_block, nc - begin);
      _buoy_sum[b] =
          loads::add_buoyancy(tri.subspan(3 * begin, 3 * n), _nodes.x, rho_w, g, yw, _nodes.f);
    }
  } else {
    const auto nn = static_cast<std::int64_t>(num_nodes());
    par::region(_threads, [&](int t, int team) {
      buoyancy_cells(t, team, g);
      par::barrier();
      const auto [n0, n1] = owned_nodes(_par.node_split, _threads, t, team, nn);
      buoyancy_scatter(n0, n1);
    });
  }
  return buoyancy_energy_sum();
}

void Model2D::buoyancy_cells(int t, int team, double g) {
  const double rho_w = _setup.water_density, yw = _setup.water_level;
  const std::span<const std::int32_t> tri(_sleep.awake.loaded_tri);
  const std::size_t nc = tri.size() / 3;
  for (int q = t; q < _threads; q += team)
    for (std::size_t b = _par.buoy_split[q]; b < _par.buoy_split[q + 1]; ++b) {
      double energy = 0;
      loads::Submerged s;
      for (std::size_t c = b * sum_block; c < std::min(nc, (b + 1) * sum_block); ++c) {
        if (!loads::cell_submerged(tri, c, _nodes.x, yw, s)) {
          _par.wb[3 * c] = _par.wb[3 * c + 1] = _par.wb[3 * c + 2] = 0.0;
          continue;
        }
        for (int i = 0; i < 3; ++i) _par.wb[3 * c + i] = rho_w * g * s.w[i];
        energy += rho_w * g * s.depth_moment;
      }
      _buoy_sum[b] = energy;
    }
}

void Model2D::buoyancy_scatter(std::int64_t n0, std::int64_t n1) {
  // As loads::add_buoyancy: each node adds its cells' loads in cell order.
  const std::int32_t* off = _par.buoy_slots.offsets().data();
  const std::int32_t* slot = _par.buoy_slots.array().data();
  for (std::int64_t n = n0; n < n1; ++n)
    for (std::int32_t q = off[n]; q < off[n + 1]; ++q) _nodes.f[2 * n + 1] += _par.wb[slot[q]];
}

double Model2D::buoyancy_energy_sum() const {
  double energy = 0;
  for (double e : _buoy_sum) energy += e;
  return energy;
}

} // namespace rubble::solve
