// Contact pass of the 2D FEM-DEM (Model2D, model2d.h): the candidate pairs'
// narrow phase (contact/potential2d.h), serial or in threads, and its join
// into the nodal forces. In a file of its own so that the inlining of the
// narrow-phase kernels does not change with the rest of the step (in
// model2d.cpp, its growth cost the punch-through's contact pass 2-4 % on
// one thread).

#include "rubble/common/parallel.h"
#include "rubble/solve/model2d.h"

#include "rubble/solve/model2d_parts.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace rubble::solve {
namespace {

using detail::blocks;
using detail::owned_nodes;
using detail::owner_of;

// The narrow phase's first test (contact::contact_tri_tri): the bounding
// boxes of two triangles (x0 y0 x1 y1 x2 y2) are apart.
inline bool boxes_apart(const double* a, const double* b) {
  const double amin_x = std::min({a[0], a[2], a[4]}), amax_x = std::max({a[0], a[2], a[4]});
  const double bmin_x = std::min({b[0], b[2], b[4]}), bmax_x = std::max({b[0], b[2], b[4]});
  if (amax_x < bmin_x || bmax_x < amin_x) return true;
  const double amin_y = std::min({a[1], a[3], a[5]}), amax_y = std::max({a[1], a[3], a[5]});
  const double bmin_y = std::min({b[1], b[3], b[5]}), bmax_y = std::max({b[1], b[3], b[5]});
  return amax_y < bmin_y || bmax_y < amin_y;
}

// The pairs of [k0, k0 + n) (n <= 32) not joined by intact bonds, as bits
// (bit q: pair k0 + q): built without branches, so that a list mostly of
// excluded pairs (an intact bonded pile's) costs no mispredicted skips. A
// full block packs its 0/1 marks eight at a time: the multiplication moves
// bit 0 of byte i of a word to bit 56 + i.
std::uint32_t live_pairs(const std::uint8_t* excluded, std::size_t k0, std::size_t n) {
  if (n == 32 && std::endian::native == std::endian::little) {
    std::uint32_t ex = 0;
    for (int w = 0; w < 4; ++w) {
      std::uint64_t v;
      std::memcpy(&v, excluded + k0 + 8 * w, 8);
      ex |= static_cast<std::uint32_t>(((v & 0x0101010101010101ull) * 0x0102040810204080ull) >> 56)
            << (8 * w);
    }
    return ~ex;
  }
  std::uint32_t live = 0;
  for (std::size_t q = 0; q < n; ++q)
    live |= static_cast<std::uint32_t>(excluded[k0 + q] == 0) << q;
  return live;
}

} // namespace

bool Model2D::eval_pair(std::size_t k, double dt, contact::ContactParams& p, double* hist,
                        double* h, contact::PairResult& r, bool frozen) const {
  const auto [i, j] = _broad.pairs()[k];
  r.slip_work = 0;
  if (_surface_kinematic[i] && _surface_kinematic[j]) return false;
  // Two still bodies: the step skips them (their part is held in the
  // _frozen_ caches), their stick-slip history stays as it is.
  if (_sleep.on && !frozen && _sleep.surface_frozen[i] && _sleep.surface_frozen[j]) return false;
  double damping = _setup.contact_damping;
  if (_pair_laws) {
    const Law& law =
        _laws[_law_of[static_cast<std::size_t>(_surface_material[i]) * _setup.materials.size() +
                      static_cast<std::size_t>(_surface_material[j])]];
    p.penalty = law.penalty;
    p.friction = law.friction;
    p.k_t = law.k_t;
    damping = law.damping;
  }
  double xa[6], va[6], xb[6], vb[6];
  const std::int32_t* na = &_surface_nodes[3 * i];
  const std::int32_t* nb = &_surface_nodes[3 * j];
  for (int c = 0; c < 3; ++c)
    for (int d = 0; d < 2; ++d) {
      xa[2 * c + d] = _nodes.x[2 * na[c] + d];
      xb[2 * c + d] = _nodes.x[2 * nb[c] + d];
    }
  // Most candidates of a pile have boxes apart: the kernel's first test,
  // done here before the velocities are gathered (the same outcome: no
  // force, the pair's stick-slip history released).
  if (boxes_apart(xa, xb)) {
    if (_sticky && hist)
      contact::detail::release_history(hist + contact::keys_per_pair * k, p.k_t, r.slip_work);
    return false;
  }
  for (int c = 0; c < 3; ++c)
    for (int d = 0; d < 2; ++d) {
      va[2 * c + d] = _nodes.v[2 * na[c] + d];
      vb[2 * c + d] = _nodes.v[2 * nb[c] + d];
    }
  // Eq. 3.3 damping acts where a rigid block takes part; deformable
  // blocks dissipate through their material damping (thesis 3.2).
  p.damping = (_surface_rigid[i] || _surface_rigid[j]) ? damping : 0.0;
  // Regularized friction: the bound divides a body's mass among the
  // contact points that act on it (counted at the previous step for rigid
  // blocks).
  p.dt_over_mass = 0.5 * dt /
                   std::min(_surface_mass[i] / _body_points[_surface_body[i]],
                            _surface_mass[j] / _body_points[_surface_body[j]]);
  // Stick-slip history of the pair: updated in place when asked, else on
  // a copy (the forces of the current state without moving it on).
  double* hp = nullptr;
  if (_sticky) {
    const double* old = &_friction.values()[contact::keys_per_pair * k];
    hp = hist ? hist + contact::keys_per_pair * k : h;
    if (!hist) std::copy_n(old, contact::keys_per_pair, h);
  }
  return contact::contact_tri_tri(xa, va, xb, vb, p, r, hp);
}

void Model2D::add_pair(std::size_t k, bool touching, const contact::PairResult& r,
                       std::span<double> f, ContactSums& sums) const {
  add_pair_sums(k, touching, r, sums, _points_next.data());
  if (touching) add_pair_forces(k, r, f, 0, num_nodes());
}

void Model2D::add_pair_sums(std::size_t k, bool touching, const contact::PairResult& r,
                            ContactSums& sums, double* points) const {
  sums.slip += r.slip_work;
  if (!touching) return;
  const auto [i, j] = _broad.pairs()[k];
  ++sums.pairs;
  points[_surface_body[i]] += r.npoints;
  points[_surface_body[j]] += r.npoints;
  sums.energy += r.energy;
  sums.dissipation += r.dissipation;
  sums.spring += r.spring_energy;
}

void Model2D::add_pair_forces(std::size_t k, const contact::PairResult& r, std::span<double> f,
                              std::int32_t n0, std::int32_t n1) const {
  const auto [i, j] = _broad.pairs()[k];
  const std::int32_t* na = &_surface_nodes[3 * i];
  const std::int32_t* nb = &_surface_nodes[3 * j];
  for (int c = 0; c < 3; ++c) {
    if (na[c] >= n0 && na[c] < n1)
      for (int d = 0; d < 2; ++d) f[2 * na[c] + d] += r.f[2 * c + d];
    if (nb[c] >= n0 && nb[c] < n1)
      for (int d = 0; d < 2; ++d) f[2 * nb[c] + d] += r.f[6 + 2 * c + d];
  }
}

contact::ContactParams Model2D::contact_params(double dt) const {
  contact::ContactParams p{_setup.penalty, 0.0, _setup.friction, _setup.v_reg, 0.0, true};
  p.model = _setup.friction_model;
  p.k_t = friction_stiffness();
  // The increment x(n) - x(n-1) = (last step) v(n-1/2).
  p.du_dt = _last_dt >= 0 ? _last_dt : dt;
  return p;
}

Model2D::ContactSums Model2D::contact_pass(double dt, std::span<double> f, double* hist,
                                           bool frozen) const {
  ContactSums sums;
  const contact::ContactParams p = contact_params(dt);
  const auto pairs = _broad.pairs();
  if (_sticky && !_friction.matches(pairs.size()))
    throw std::logic_error("Model2D: the friction history does not follow the pair list");
  if (!contact_threaded(frozen)) {
    contact::ContactParams q = p;
    contact::PairResult r;
    double h[contact::keys_per_pair];
    // The sums in blocks of pair_sum_block pairs, as the threads sum them.
    // Pairs joined by intact bonds are skipped (they would add nothing).
    const std::uint8_t* excluded = _broad.excluded().data();
    static_assert(pair_sum_block <= 32);
    for (std::size_t kb = 0; kb < pairs.size(); kb += pair_sum_block) {
      ContactSums block;
      for (std::uint32_t live =
               live_pairs(excluded, kb, std::min(pair_sum_block, pairs.size() - kb));
           live != 0; live &= live - 1) {
        const std::size_t k = kb + static_cast<std::size_t>(std::countr_zero(live));
        const bool touching = eval_pair(k, dt, q, hist, h, r, frozen);
        add_pair(k, touching, r, f, block);
      }
      sums.add(block);
    }
    return sums;
  }
  contact_prepare_parts();
  par::region(_threads, [&](int t, int team) {
    contact_eval_part(t, team, dt, p, hist);
    par::barrier();
    contact_join_part(t, team, f, sums);
  });
  return sums;
}

bool Model2D::contact_threaded(bool frozen) const {
  const std::size_t n = _broad.pairs().size() - _broad.num_excluded();
  return _threads > 1 && n >= _min_par_pairs && n > 0 && !frozen;
}

void Model2D::contact_prepare_parts() const {
  const auto pairs = _broad.pairs();
  // Each thread takes a contiguous range of chunks, the ranges balanced by
  // the cost the chunks had at the last step (a pair that touches costs
  // about ten near misses): a thread then reads the nodes of its own part
  // of the pile, mostly the nodes its node loops own, where interleaved
  // chunks made both processors' caches trade every node position each
  // step. The ranges' results are joined in range order, i.e. pair order.
  const auto nt = static_cast<std::size_t>(_threads);
  // Pairs in chunks (the unit of the threads' ranges): about 8 per thread,
  // of 32 to 256 pairs (whole blocks of the sums), so that a few hundred
  // pairs, a few of them touching, still divide evenly. The results are
  // added in pair order, as the serial loop adds them, whatever the chunks.
  static_assert(pair_sum_block == 32);
  const std::size_t chunk =
      std::clamp<std::size_t>(pairs.size() / (8 * nt), 32, 256) / pair_sum_block * pair_sum_block;
  const std::size_t nch = blocks(pairs.size(), chunk);
  _par.pair_block_sums.resize(blocks(pairs.size(), pair_sum_block));
  if (_par.chunk_cost.size() != nch || _par.chunk_size != chunk) _par.chunk_cost.assign(nch, 1.0);
  _par.chunk_size = chunk;
  _par.chunk_split.assign(nt + 1, nch);
  {
    // The ranges' costs in proportion to the threads' shares.
    double total = 0;
    for (double c : _par.chunk_cost) total += c;
    double run = 0, want = _par.share[0];
    std::size_t t = 1;
    _par.chunk_split[0] = 0;
    // Each cut at the chunk boundary nearest its target (a cut always after
    // the chunk that crosses it gave thread 0 half a chunk too much).
    for (std::size_t c = 0; c < nch && t < nt; ++c) {
      const double before = run;
      run += _par.chunk_cost[c];
      while (t < nt && run >= total * want) {
        const double target = total * want;
        _par.chunk_split[t] = run - target <= target - before ? c + 1 : c;
        want += _par.share[t++];
      }
    }
    for (std::size_t u = 1; u <= nt; ++u)
      _par.chunk_split[u] = std::max(_par.chunk_split[u], _par.chunk_split[u - 1]);
  }
}

void Model2D::contact_eval_part(int t, int team, double dt, const contact::ContactParams& p,
                                double* hist) const {
  const auto pairs = _broad.pairs();
  const auto nt = static_cast<std::size_t>(_threads);
  const std::size_t chunk = _par.chunk_size;
  const std::int64_t nn = num_nodes();
  const auto [n0, n1] = owned_nodes(_par.node_split, _threads, t, team, nn);
  contact::ContactParams q = p;
  double h[contact::keys_per_pair];
  // The thread's own count of the contact points per body (summed over
  // the threads in the join: whole numbers, so in any order).
  std::vector<double>& points = _par.thread_points[static_cast<std::size_t>(t)].v;
  std::fill(points.begin(), points.end(), 0.0);
  // Evaluated in place; the sums taken here, block by block; a touching
  // pair kept for the join of the thread's own nodes, its forces on other
  // threads' nodes exported to them: every line of a thread's list would
  // otherwise be read by the other processor in the join and, at the next
  // step's writing, taken back from it (the shortened punch-through's
  // contact pass 20 % slower on two threads for that alone).
  detail::ThreadParts2D::PairEntry e;
  const std::uint8_t* excluded = _broad.excluded().data();
  for (auto r = static_cast<std::size_t>(t); r < nt; r += static_cast<std::size_t>(team)) {
    auto& out = _par.pair_out[r].v;
    out.clear();
    detail::ThreadParts2D::ExportList* ex = &_par.pair_export[r * nt];
    for (int u = 0; u < team; ++u) ex[u].v.clear();
    auto send = [&](std::int32_t node, const double* fn) {
      if (node >= n0 && node < n1) return;
      ex[owner_of(_par.node_split, _threads, team, nn, node)].v.push_back({node, {fn[0], fn[1]}});
    };
    for (std::size_t c = _par.chunk_split[r]; c < _par.chunk_split[r + 1]; ++c) {
      const std::size_t begin = out.size(), k0 = c * chunk,
                        k1 = std::min(pairs.size(), (c + 1) * chunk);
      std::size_t skipped = 0; // joined by intact bonds: they would add nothing
      for (std::size_t kb = k0; kb < k1; kb += pair_sum_block) {
        ContactSums block;
        const std::size_t n = std::min(k1, kb + pair_sum_block) - kb;
        std::uint32_t live = live_pairs(excluded, kb, n);
        skipped += n - static_cast<std::size_t>(std::popcount(live));
        for (; live != 0; live &= live - 1) {
          const std::size_t k = kb + static_cast<std::size_t>(std::countr_zero(live));
          const bool touching = eval_pair(k, dt, q, hist, h, e.r);
          add_pair_sums(k, touching, e.r, block, points.data());
          if (!touching) continue;
          e.k = static_cast<std::int32_t>(k);
          out.push_back(e);
          // In add_pair_forces' order.
          const auto [i, j] = pairs[k];
          for (int d = 0; d < 3; ++d) {
            send(_surface_nodes[3 * i + d], &e.r.f[2 * d]);
            send(_surface_nodes[3 * j + d], &e.r.f[6 + 2 * d]);
          }
        }
        _par.pair_block_sums[kb / pair_sum_block] = block;
      }
      // (A skipped pair costs about a tenth of a near miss.)
      _par.chunk_cost[c] = static_cast<double>(k1 - k0 - skipped) +
                           0.1 * static_cast<double>(skipped) +
                           10.0 * static_cast<double>(out.size() - begin);
    }
  }
}

void Model2D::contact_join_part(int t, int team, std::span<double> f, ContactSums& sums) const {
  // The join: each thread adds the forces on its own nodes, in pair order
  // (each node the serial join's additions in its order): from its own
  // ranges' pairs, and what the other threads' ranges exported to it, range
  // by range; so a node's force stays in its owner's cache for the node
  // loops. Thread 0 also takes the sums (the blocks in order).
  const auto nt = static_cast<std::size_t>(_threads);
  const auto [n0, n1] = owned_nodes(_par.node_split, _threads, t, team, num_nodes());
  for (std::size_t r = 0; r < nt; ++r)
    if (r % static_cast<std::size_t>(team) == static_cast<std::size_t>(t)) {
      for (const auto& o : _par.pair_out[r].v)
        add_pair_forces(static_cast<std::size_t>(o.k), o.r, f, n0, n1);
    } else {
      for (const auto& o : _par.pair_export[r * nt + static_cast<std::size_t>(t)].v) {
        f[2 * static_cast<std::size_t>(o.node)] += o.f[0];
        f[2 * static_cast<std::size_t>(o.node) + 1] += o.f[1];
      }
    }
  if (t != 0) return;
  for (const auto& b : _par.pair_block_sums) sums.add(b);
  for (std::size_t b = 0; b < _points_next.size(); ++b) {
    double n = 0;
    for (int u = 0; u < team; ++u) n += _par.thread_points[static_cast<std::size_t>(u)].v[b];
    _points_next[b] = n;
  }
}

std::vector<double> Model2D::contact_force_field() const {
  std::vector<double> f(_nodes.x.size(), 0.0);
  if (_contact_pass) contact_pass(0.0, f, nullptr, true);
  return f;
}

} // namespace rubble::solve
