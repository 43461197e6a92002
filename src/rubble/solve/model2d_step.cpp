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
#include <thread>

namespace rubble::solve {
// The parts shared by the model's files (model2d_parts.h).
using namespace detail;

void Model2D::list_passes() {
  StepPlanInputs in;
  in.deformable = !_deformable_cells.empty();
  in.contact = _contact_pass;
  in.bonds = _bond_pass;
  in.rigid = !_rigid.empty();
  in.prescribed = !_kinematic_nodes.empty() || !_bc_nodes.empty();
  in.gravity = _setup.gravity != 0;
  in.water = _setup.water;
  in.drag = _setup.drag_linear > 0 || _setup.drag_quadratic > 0;
  in.mass_damping = _alpha > 0;
  in.sleeping = _sleep.on;
  in.cells_threaded =
      _threads > 1 && !_sleep.awake.cells.empty() && _sleep.awake.cells.size() >= _min_par_cells;
  in.nodes_threaded = _parallel_nodes;
  _plan = plan_step(in);
}

void Model2D::compute_forces(double dt, Lap& lap, const StepSchedule& sched, NodeStep* ns) {
  PassTimes& pt = _pass_times;
  const bool fused = sched.fused;
  const double g = _setup.gravity * _load_scale;
  const bool buoyant = _setup.water && g != 0;
  // Viscous dissipation rate of the cells, from the force pass itself.
  // Threaded, the element region also takes the broad phase's check and,
  // in a fused step, the cells' buoyancy loads (a region less each).
  double element_power = 0;
  const bool check_broad = sched.where(Pass2D::broad_phase) == Region::cells;
  // And, in a fused step, the contact pass's pairs (threaded: its parts
  // drawn first) when the check asks for no rebuild; their forces join the
  // nodes in the node region (contact_join_part), after the cohesive ones.
  const bool with_contact =
      sched.where(Pass2D::contact) == Region::cells && contact_threaded(false);
  ContactArgs args{dt, contact_params(dt), _sticky ? _friction.values() : nullptr};
  if (with_contact) {
    if (_sticky && !_friction.matches(_broad.pairs().size()))
      throw std::logic_error("Model2D: the friction history does not follow the pair list");
    contact_prepare_parts();
    std::fill(_points_next.begin(), _points_next.end(), 0.0);
    _contact_sums = ContactSums{};
  }
  _buoyancy_energy = 0;
  _contact_done = false;
  _contact_energy = 0;
  _slip_work = 0;
  _active_pairs = 0;
  double dissipation = 0;
  if (!_plan.has(Pass2D::elements)) {
    std::fill(_nodes.f.begin(), _nodes.f.end(), 0.0);
    lap.to(pt.elements);
  }
  // The force passes in the list's order, the same on any number of
  // threads: the cells', the cohesive ones, then the contact forces. The
  // load passes follow as one unit (body_loads(), or the node region of a
  // fused step), the update passes in step().
  for (const Pass2D p : _plan.passes) switch (p) {
    case Pass2D::elements:
      // The element region also runs the node work (the step in one
      // parallel region), the cohesive forces by each thread on its own nodes.
      element_pass(_has_viscosity ? &element_power : nullptr, &lap, check_broad,
                   fused && buoyant ? g : 0.0, with_contact ? &args : nullptr,
                   with_contact ? ns : nullptr);
      lap.to(pt.elements);
      break;
    case Pass2D::cohesive:
      if (ns && ns->done) break; // in the element region
      _softening -= bonds::cohesive_pass(_points, _strengths, _setup.bond_law, _nodes.x,
                                         _bond_history, _nodes.f, _par.coh_ws, _bond_threads);
      lap.to(pt.bonds);
      break;
    case Pass2D::broad_phase:
      if (check_broad ? _broad_far : _broad.needs_rebuild(_nodes.x)) rebuild_contacts();
      lap.to(pt.broad_phase);
      break;
    case Pass2D::contact:
      if (!_contact_done) {
        std::fill(_points_next.begin(), _points_next.end(), 0.0);
        take_contact_sums(contact_pass(dt, _nodes.f, _sticky ? _friction.values() : nullptr),
                          dissipation);
      }
      lap.to(pt.contact);
      break;
    default:
      break;
    }
  if (fused) { // the body loads (and the contact forces) in step()'s node region
    _pending_dissipation = dissipation;
    _pending_element_power = element_power;
    return;
  }
  body_loads(g, buoyant, dissipation, element_power);
  lap.to(pt.body_loads);
}

void Model2D::take_contact_sums(const ContactSums& c, double& dissipation) {
  // Rigid blocks: the points on the block share its mass; a deformable
  // node takes the loads of at most about 8 points (two edges, two Gauss
  // points, both orderings).
  for (std::size_t b = 0; b < _body_points.size(); ++b)
    _body_points[b] = _body_kind[b] == BodyKind::rigid ? std::max(1.0, _points_next[b]) : 8.0;
  _contact_energy = c.energy + c.spring;
  _slip_work = c.slip;
  dissipation += c.dissipation;
  _active_pairs = c.pairs;
}

void Model2D::node_part(NodeStep& ns, int t, int team, bool joined) {
  // Each thread its own nodes: in a fused step first their contact forces
  // (the element region's pairs, when it evaluated them) and body loads
  // (weight, buoyancy, damping, in the serial order; each node's loads by
  // its owner); with ties, a barrier (a tie group reads the forces of nodes
  // that other threads own), the accelerations of the nodes in no group
  // and the thread's part of the tie groups and failure checks (a group's
  // nodes take their accelerations from the tie pass only); then the update.
  PassTimes& pt = _pass_times;
  if (t == 0) ns.team = team;
  const std::int32_t* fn = _sleep.awake.free.data();
  const auto nf = static_cast<std::int64_t>(_sleep.awake.free.size());
  const auto [n0, n1] = owned_nodes(_par.node_split, _threads, t, team, num_nodes());
  const auto [lo, hi] = entries_in(fn, nf, n0, n1);
  if (joined) { // the element region's contact pairs, on the thread's own nodes
    contact_join_part(t, team, _nodes.f, _contact_sums);
    if (t == 0) ns.lap->to(pt.contact);
  }
  if (ns.loads) {
    if (ns.weight) {
      const std::int32_t* ln = _sleep.awake.loaded_nodes.data();
      const auto [l0, l1] =
          entries_in(ln, static_cast<std::int64_t>(_sleep.awake.loaded_nodes.size()), n0, n1);
      for (std::int64_t i = l0; i < l1; ++i) weigh_node(ln[i], ns.gm);
    }
    if (ns.buoyant) buoyancy_scatter(n0, n1);
    if (ns.damped) {
      for (std::int64_t i = lo; i < hi; ++i)
        _par.dnode[static_cast<std::size_t>(i)] = damp_node(fn[i]);
      // The blocks wholly in the thread's entries (the others after the region).
      const auto ulo = static_cast<std::size_t>(lo), uhi = static_cast<std::size_t>(hi);
      const auto unf = static_cast<std::size_t>(nf);
      _par.thread_lo[static_cast<std::size_t>(t)] = lo;
      for (std::size_t b = (ulo + sum_block - 1) / sum_block;
           b * sum_block < uhi && std::min(unf, (b + 1) * sum_block) <= uhi; ++b)
        damp_block(b);
    }
    if (t == 0) ns.lap->to(pt.body_loads);
  }
  _par.tick(t, &ThreadTimes::loads);
  if (_bond_pass) {
    if (ns.loads) {
      par::barrier();
      _par.tick(t, &ThreadTimes::wait);
    }
    const std::int32_t* group = _points.node_group.data();
    for (std::int64_t i = lo; i < hi; ++i)
      if (group[fn[i]] < 0) accelerate_node(fn[i]);
    // The tie groups in parts, part q for thread q of a full team: its own
    // groups with their failure checks, then the groups it shares with
    // other parts (their checks after the region).
    std::int32_t released = 0;
    for (int q = t; q < _threads; q += team) {
      const auto uq = static_cast<std::size_t>(q);
      std::span<double> hold = q == 0 ? std::span<double>(_hold) : _par.part_hold[uq - 1];
      bonds::TieWorkspace& ws = q == 0 ? _tie_ws : _tie_ws.extra[uq - 1];
      const std::span<const std::int32_t> part(_par.tie_part);
      const auto o0 = static_cast<std::size_t>(_par.tie_part_off[2 * uq]),
                 o1 = static_cast<std::size_t>(_par.tie_part_off[2 * uq + 1]),
                 o2 = static_cast<std::size_t>(_par.tie_part_off[2 * uq + 2]);
      released +=
          bonds::tie_and_release(_points, _strengths, _setup.bond_law, _nodes.m, _nodes.f, _a, hold,
                                 ns.dt, ns.release, _bond_history, ws, part.subspan(o0, o1 - o0));
      bonds::tie_owned(_points, _bond_history.state, _nodes.m, _nodes.f, _a, hold, ws,
                       part.subspan(o1, o2 - o1), {_par.node_split[uq], _par.node_split[uq + 1]});
    }
    _par.thread_released[static_cast<std::size_t>(t)] = released;
    if (t == 0) ns.lap->to(pt.bonds);
    _par.tick(t, &ThreadTimes::ties);
    // A smaller team's own nodes are not the parts' nodes.
    if (team != _threads) {
      par::barrier();
      _par.tick(t, &ThreadTimes::wait);
    }
  }
  // vsum: a NaN anywhere in the velocities reaches it (the blow-up check).
  double sum = 0;
  for (std::int64_t i = lo; i < hi; ++i) sum += update_node(fn[i], ns.dt, ns.accelerate);
  _par.thread_sum[static_cast<std::size_t>(t)] = sum;
  if (t == 0) ns.lap->to(pt.update);
  _par.tick(t, &ThreadTimes::update);
}

void Model2D::step(double dt) {
  if (_merge_ties) merge_tie_velocities();
  Lap lap;
  PassTimes& pt = _pass_times;
  const bool want_energy = _want_energy || !_ledger.started();
  _want_energy = false;
  const StepSchedule& sched = _plan.schedule(want_energy);
  const bool fused_loads = sched.fused;
  // Threaded node loops without energies: one parallel region for the
  // node work of the step (node_part()), or none of its own when the
  // element region runs it. Without ties nothing stands between a node's
  // acceleration and its update: one loop does both.
  const bool region = sched.where(Pass2D::update) == Region::nodes;
  const bool fused = !_bond_pass && !want_energy;
  const bool release_now = _bonds_breakable && dt > 0;
  NodeStep ns;
  if (region) {
    const double g = _setup.gravity * _load_scale;
    ns.dt = dt;
    ns.gm = g / _setup.mass_scale;
    ns.loads = fused_loads;
    ns.weight = fused_loads && g != 0;
    ns.buoyant = fused_loads && _setup.water && g != 0;
    ns.damped = fused_loads && _plan.has(Pass2D::mass_damping);
    ns.accelerate = fused;
    ns.release = release_now;
    ns.lap = &lap;
    std::fill(_par.thread_sum.begin(), _par.thread_sum.end(), 0.0);
    std::fill(_par.thread_released.begin(), _par.thread_released.end(), 0);
    if (fused_loads) // (else summed in compute_forces)
      _damp_sum.assign(ns.damped ? blocks(_sleep.awake.free.size(), sum_block) : 0, 0.0);
    if (ns.damped) _par.dnode.resize(_sleep.awake.free.size());
  }
  compute_forces(dt, lap, sched, region && fused_loads ? &ns : nullptr);
  if (want_energy) {
    // Strain and gravitational energy at x(n), before the update.
    _energy.strain =
        _deformable_cells.empty()
            ? 0.0
            : fem::cst_strain_energy(_geometry, _cells, _cell_material, _setup.materials, _nodes.x);
    if (_bond_pass) {
      _energy.bond =
          bonds::stored_energy(_points, _strengths, _setup.bond_law, _nodes.x, _bond_history) -
          bonds::total_release_energy(_points, _strengths, _setup.bond_law, _bond_history);
      _energy.bond_dissipated = bonds::total_dissipated(_bond_history);
    }
    double gravity = 0;
    const double gm = _setup.gravity * _load_scale / _setup.mass_scale;
    for (auto n : _loaded_nodes) gravity += _nodes.m[n] * gm * _nodes.x[2 * n + 1];
    _energy.gravity = gravity;
    lap.to(pt.energies);
  }

  // Accelerations of the deformable nodes; tied nodes (intact freeze
  // bonds) move as one, and the force that holds them decides failure.
  const std::int32_t* fn = _sleep.awake.free.data();
  const auto nf = static_cast<std::int64_t>(_sleep.awake.free.size());
  auto accelerate = [&](std::int64_t i) { accelerate_node(fn[i]); };
  const auto nn = static_cast<std::int64_t>(num_nodes());
  // Each thread its own nodes, as in the other node loops.
  auto owned_loop = [&](const auto& f) {
    par::region(_threads, [&](int t, int team) {
      const auto [n0, n1] = owned_nodes(_par.node_split, _threads, t, team, nn);
      const auto [lo, hi] = entries_in(fn, nf, n0, n1);
      f(t, lo, hi);
    });
  };
  if (!fused && !region) {
    if (_parallel_nodes)
      owned_loop([&](int, std::int64_t lo, std::int64_t hi) {
        for (std::int64_t i = lo; i < hi; ++i) accelerate(i);
      });
    else
      for (std::int64_t i = 0; i < nf; ++i) accelerate(i);
  }
  lap.to(pt.update);
  if (_bond_pass && sched.where(Pass2D::ties) == Region::own) {
    bonds::tie_pass(_points, _bond_history.state, _nodes.m, _nodes.f, _a, _hold, _tie_ws,
                    _bond_threads);
    const std::int32_t released =
        release_now ? bonds::release_failed(_points, _strengths, _setup.bond_law, _hold, _nodes.m,
                                            dt, _bond_history, _bond_threads)
                    : 0;
    _softening += released;
    if (released > 0 && _contact_pass) release_contact_exclusions();
    lap.to(pt.bonds);
  }

  // Energies at x(n) with v(n) = v(n-1/2) + dt/2 a(n) (state functions).
  // Only when a record asks: a pass over the nodes is a few percent of a step.
  // A zero step (the end-of-run record) moves nothing, but v(n) still is
  // half a step of the last dt on from v(n-1/2).
  const double kick = 0.5 * (dt > 0 ? dt : std::max(_last_dt, 0.0));
  double kinetic = 0;
  if (want_energy)
    for (auto n : _sleep.awake.free)
      for (int d = 0; d < 2; ++d) {
        const double vn = _nodes.v[2 * n + d] + kick * _a[2 * n + d];
        kinetic += 0.5 * _nodes.m[n] * vn * vn;
      }
  lap.to(pt.energies);

  // Deformable nodes.
  // vsum: a NaN anywhere in the velocities reaches it (blow-up check below).
  // (Its order across threads does not matter: only whether it is finite
  // is used.)
  double vsum = 0;
  auto update = [&](std::int64_t i) { return update_node(fn[i], dt, fused); };
  if (region) {
    if (!ns.done) {
      par::region(_threads, [&](int t, int team) {
        _par.clock_start(t);
        node_part(ns, t, team, _contact_done);
      });
      _par.clock_close(ns.team);
    }
    const auto unf = static_cast<std::size_t>(nf);
    if (fused_loads) {
      // The damping blocks that straddle two threads' entries.
      for (int t = 1; ns.damped && t < ns.team; ++t) {
        const auto lo = static_cast<std::size_t>(_par.thread_lo[static_cast<std::size_t>(t)]);
        if (lo % sum_block != 0 && lo < unf) damp_block(lo / sum_block);
      }
      if (_contact_done) take_contact_sums(_contact_sums, _pending_dissipation);
      close_loads(_pending_dissipation, kinematic_loads(), _pending_element_power);
    }
    for (double v : _par.thread_sum) vsum += v;
    std::int32_t released = 0;
    for (auto r : _par.thread_released) released += r;
    // The shared groups' failure checks, from the hold of their first part.
    for (int q = 0; _bond_pass && release_now && q < _threads; ++q) {
      const auto uq = static_cast<std::size_t>(q);
      released += bonds::release_groups(
          _points, _strengths, _setup.bond_law,
          q == 0 ? std::span<const double>(_hold) : std::span<const double>(_par.part_hold[uq - 1]),
          _nodes.m, dt, _bond_history,
          std::span<const std::int32_t>(_par.tie_cross)
              .subspan(
                  static_cast<std::size_t>(_par.tie_cross_off[uq]),
                  static_cast<std::size_t>(_par.tie_cross_off[uq + 1] - _par.tie_cross_off[uq])));
    }
    _softening += released;
    if (released > 0 && _contact_pass) release_contact_exclusions();
  } else if (_parallel_nodes) {
    std::fill(_par.thread_sum.begin(), _par.thread_sum.end(), 0.0);
    owned_loop([&](int t, std::int64_t lo, std::int64_t hi) {
      double sum = 0;
      for (std::int64_t i = lo; i < hi; ++i) sum += update(i);
      _par.thread_sum[static_cast<std::size_t>(t)] = sum;
    });
    for (double v : _par.thread_sum) vsum += v;
  } else {
    for (std::int64_t i = 0; i < nf; ++i) vsum += update(i);
  }
  move_bodies(dt, kick, want_energy, kinetic, vsum);
  lap.to(pt.update);

  // Energy balance at time n: the potentials were taken at x(n) in
  // evaluate_potentials(), before the update.
  Energies& e = _energy;
  // Slip over x(n-1) -> x(n), the increment the record at n closes; an
  // increment before the balance's reference state is not counted.
  _ledger.add_loss(_slip_work);
  if (want_energy) {
    e.kinetic = kinetic;
    e.contact = _contact_energy;
    e.buoyancy = _buoyancy_energy;
    if (!_ledger.started()) _ledger.start(e.total());
    e.residual = _ledger.residual(e);
    _energy_time = _time;
    _energy_step = _steps;
  }
  // Work and dissipation over [t(n), t(n+1)].
  _ledger.add_dissipation(_dissipation_rate * dt);
  _ledger.add_work(_power_in * dt);
  _time += dt;
  _last_dt = dt;
  if (dt > 0) ++_steps; // a zero step only evaluates forces and energies

  if (!std::isfinite(vsum) || !std::isfinite(kinetic) || !std::isfinite(_contact_energy)) {
    std::int32_t bad = -1;
    for (std::int32_t n = 0; n < num_nodes() && bad < 0; ++n)
      if (!std::isfinite(_nodes.x[2 * n]) || !std::isfinite(_nodes.x[2 * n + 1]) ||
          !std::isfinite(_nodes.v[2 * n]) || !std::isfinite(_nodes.v[2 * n + 1]))
        bad = n;
    throw RunError(cat("the solution blew up at t = ", _time, " s (step ", _steps, "): ",
                       bad >= 0 ? cat("node ", bad, " (body ", _node_body[bad], ") is not finite")
                                : std::string("the energy is not finite"),
                       "; is the time step above the stable limit?"));
  }
  if (_sleep.on && dt > 0) {
    _sleep.stats.cell_steps_skipped += _sleep.stats.cells;
    if (_steps % _setup.sleep.interval == 0) check_sleep();
  }
  lap.to(pt.other);
}

} // namespace rubble::solve
