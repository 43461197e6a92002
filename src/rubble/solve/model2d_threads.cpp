#include "rubble/common/threads.h"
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

void Model2D::set_threads(int n) {
  if (n < 1) throw std::invalid_argument(cat("Model2D::set_threads: ", n, " threads"));
  _threads = n;
  if (!_thresholds_set) {
    const ParallelThresholds d = default_thresholds();
    _min_par_cells = d.cells;
    _min_par_nodes = d.nodes;
    _min_par_pairs = d.pairs;
  }
  _parallel_nodes = n > 1 && _free_nodes.size() >= _min_par_nodes;
  _bond_threads = _bond_pass && static_cast<std::size_t>(_points.size()) >= _min_par_cells ? n : 1;
  if (_bond_threads > 1 && _par.coh_ws.push.empty())
    _par.coh_ws = bonds::CohesiveWorkspace(_points);
  _par.pair_out.resize(static_cast<std::size_t>(n));
  _par.pair_export.resize(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
  _par.thread_points.resize(static_cast<std::size_t>(n));
  for (auto& c : _par.thread_points) c.v.assign(static_cast<std::size_t>(_mesh.num_bodies()), 0.0);
  _par.thread_sum.assign(static_cast<std::size_t>(n), 0.0);
  _par.thread_released.assign(static_cast<std::size_t>(n), 0);
  _par.thread_far.assign(static_cast<std::size_t>(n), 0);
  _par.thread_bad.assign(static_cast<std::size_t>(n), 0);
  _par.thread_broke.assign(static_cast<std::size_t>(n), 0);
  _par.thread_lo.assign(static_cast<std::size_t>(n), 0);
  _par.share.assign(static_cast<std::size_t>(n), 1.0 / n);
  _par.thread_clock.assign(static_cast<std::size_t>(n), detail::ThreadParts2D::ThreadClock{});
  if (_bond_pass) _tie_ws.reserve_extra(_points, static_cast<std::size_t>(n - 1));
  if (_par.part_hold.size() < static_cast<std::size_t>(n - 1) && _bond_pass)
    _par.part_hold.resize(static_cast<std::size_t>(n - 1), std::vector<double>(_hold.size(), 0.0));
  _broad.set_threads(n, _min_par_cells, _min_par_nodes);
  if (n > 1)
    build_thread_slots(); // and partition()
  else
    partition();
  list_passes();
}

void Model2D::partition() {
  const int n = _threads;
  // Node ownership for the node loops: ranges of node ids holding the
  // threads' shares of the free nodes (the prescribed ones cost nothing in
  // them): equal unless set_thread_shares() says otherwise.
  _par.node_split.assign(static_cast<std::size_t>(n) + 1, num_nodes());
  _par.node_split[0] = 0;
  double cum = 0;
  for (int t = 1; t < n; ++t) {
    cum += _par.share[static_cast<std::size_t>(t - 1)];
    _par.node_split[t] =
        _free_nodes.empty()
            ? static_cast<std::int32_t>(static_cast<double>(num_nodes()) * cum)
            : _free_nodes[std::min(
                  _free_nodes.size() - 1,
                  static_cast<std::size_t>(cum * static_cast<double>(_free_nodes.size())))];
  }
  for (int t = 1; t <= n; ++t)
    _par.node_split[t] = std::max(_par.node_split[t], _par.node_split[t - 1]);
  // The tie groups in parts (the threaded step's ties), part q for the
  // owner of nodes [split[q], split[q + 1]), in the order of their first
  // nodes: its own groups (every node in its range), then the groups that
  // join its nodes to another part's. Those each part that owns one of
  // their nodes computes whole and writes its own nodes' accelerations of
  // (tie_owned): no thread then waits for another's accelerations, and no
  // processor writes the other's lines; their failure checks follow the
  // region, from the hold of the first such part (_par.tie_cross_off).
  _par.tie_part_off.assign(2 * static_cast<std::size_t>(n) + 1, 0);
  _par.tie_part.clear();
  _par.tie_cross.clear();
  _par.tie_cross_off.assign(static_cast<std::size_t>(n) + 1, 0);
  if (_bond_pass) {
    const std::int32_t ng = _points.num_groups();
    const auto& gn = _points.group_nodes;
    if (_par.thread_groups.size() != static_cast<std::size_t>(ng)) {
      _par.thread_groups.resize(static_cast<std::size_t>(ng));
      std::iota(_par.thread_groups.begin(), _par.thread_groups.end(), 0);
      std::stable_sort(
          _par.thread_groups.begin(), _par.thread_groups.end(),
          [&](std::int32_t a, std::int32_t b) { return gn.links(a)[0] < gn.links(b)[0]; });
    }
    auto part_of = [&](std::int32_t node) {
      return static_cast<int>(
          std::upper_bound(_par.node_split.begin() + 1, _par.node_split.end() - 1, node) -
          (_par.node_split.begin() + 1));
    };
    auto parts = [&](std::int32_t g) { // [lowest, highest] part of the group's nodes
      int lo = n, hi = -1;
      for (const std::int32_t v : gn.links(g)) {
        lo = std::min(lo, part_of(v));
        hi = std::max(hi, part_of(v));
      }
      return std::pair<int, int>{lo, hi};
    };
    auto has_part = [&](std::int32_t g, int q) {
      for (const std::int32_t v : gn.links(g))
        if (part_of(v) == q) return true;
      return false;
    };
    for (int q = 0; q < n; ++q) {
      _par.tie_part_off[2 * q] = static_cast<std::int32_t>(_par.tie_part.size());
      for (const std::int32_t g : _par.thread_groups) {
        const auto [lo, hi] = parts(g);
        if (lo == q && hi == q) _par.tie_part.push_back(g);
      }
      _par.tie_part_off[2 * q + 1] = static_cast<std::int32_t>(_par.tie_part.size());
      for (const std::int32_t g : _par.thread_groups) {
        const auto [lo, hi] = parts(g);
        if (lo != hi && lo <= q && q <= hi && has_part(g, q)) _par.tie_part.push_back(g);
        if (lo != hi && lo == q) _par.tie_cross.push_back(g);
      }
      _par.tie_cross_off[q + 1] = static_cast<std::int32_t>(_par.tie_cross.size());
    }
    _par.tie_part_off[2 * static_cast<std::size_t>(n)] =
        static_cast<std::int32_t>(_par.tie_part.size());
    // The bond points by part for the cohesive pass in the step's region
    // (bonds::cohesive_part): part q's points with a node in its range, in
    // point order, whether it owns both nodes or shares the point (then the
    // lower part writes the history).
    _par.coh_pts.clear();
    _par.coh_role.clear();
    _par.coh_off.assign(static_cast<std::size_t>(n) + 1, 0);
    _par.coh_deferred.resize(static_cast<std::size_t>(n));
    for (int q = 0; q < n; ++q) {
      for (std::int32_t p = 0; p < _points.size(); ++p) {
        const int pa = part_of(_points.node_a[p]), pb = part_of(_points.node_b[p]);
        if (pa != q && pb != q) continue;
        _par.coh_pts.push_back(p);
        _par.coh_role.push_back(pa == pb                ? bonds::cohesive_own
                                : std::min(pa, pb) == q ? bonds::cohesive_first
                                                        : bonds::cohesive_other);
      }
      _par.coh_off[static_cast<std::size_t>(q) + 1] =
          static_cast<std::int32_t>(_par.coh_pts.size());
    }
  }
  _broad.set_node_split(_par.node_split);
  if (n > 1) {
    align_blocks(
        _sleep.awake.cells.size(), sum_block,
        [&](std::size_t i) { return _cells[3 * _sleep.awake.cells[i]]; }, _par.node_split,
        _par.share, _par.elem_split);
    align_blocks(
        _sleep.awake.loaded_tri.size() / 3, sum_block,
        [&](std::size_t i) { return _sleep.awake.loaded_tri[3 * i]; }, _par.node_split, _par.share,
        _par.buoy_split);
  }
}

void Model2D::set_thread_shares(std::span<const double> shares) {
  if (shares.size() != static_cast<std::size_t>(_threads))
    throw std::invalid_argument(
        cat("Model2D::set_thread_shares: ", shares.size(), " shares for ", _threads, " threads"));
  double sum = 0;
  for (double w : shares) {
    if (!(w > 0) || !std::isfinite(w))
      throw std::invalid_argument(cat("Model2D::set_thread_shares: share ", w, " is not > 0"));
    sum += w;
  }
  for (std::size_t t = 0; t < shares.size(); ++t) _par.share[t] = shares[t] / sum;
  partition();
}

Model2D::ParallelThresholds Model2D::default_thresholds() {
  // libgomp reads the same variables: unset means spin for a while.
  auto lower = [](const char* v) {
    std::string s(v ? v : "");
    for (auto& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return s;
  };
  const std::string policy = lower(std::getenv("OMP_WAIT_POLICY"));
  const std::string spins = lower(std::getenv("GOMP_SPINCOUNT"));
  const bool sleeps = policy == "passive" || spins == "0";
  return sleeps ? ParallelThresholds{4096, 16384, 1024} : ParallelThresholds{1024, 2048, 128};
}

void Model2D::build_thread_slots() {
  std::vector<std::int32_t> tri;
  tri.reserve(3 * _sleep.awake.cells.size());
  for (auto c : _sleep.awake.cells) tri.insert(tri.end(), &_cells[3 * c], &_cells[3 * c] + 3);
  _par.elem_slots = node_slots(tri, num_nodes());
  _par.fe.assign(2 * tri.size(), 0.0);
  _par.buoy_slots = node_slots(_sleep.awake.loaded_tri, num_nodes());
  _par.wb.assign(_sleep.awake.loaded_tri.size(), 0.0);
  partition(); // the parts, the blocks' ranges over the (new) cell lists
}

std::vector<Model2D::ThreadTimes> Model2D::thread_times() const {
  std::vector<ThreadTimes> out;
  if (_threads > 1)
    for (const auto& c : _par.thread_clock) out.push_back(c.times);
  return out;
}

} // namespace rubble::solve
