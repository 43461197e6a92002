// Linked-cell broad phase of the 3D DEM (see broad_phase3d.h).
//
// Why the binning is exact: a body sits in the cell of its box's centre. If
// two boxes of extents e_i, e_j <= e_max are within the margin m of each
// other, their centres are at most (e_i + e_j) / 2 + m <= e_max + m apart
// along each axis, so with cells of side s >= e_max + m their cell
// coordinates differ by at most one: the cell and its 26 neighbours hold
// every partner, and visiting the cell itself and its 13 forward neighbours
// (those after it in the key order) meets every pair of cells once. The
// side carries a slack (relative 1e-6 plus a few ulps of the largest
// coordinate) so that rounding cannot push a pair two cells apart; the final
// test is the exact boxes_within, so the pairs equal the brute-force set.

#include "rubble/contact/broad_phase3d.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/rigid/rotation3d.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rubble::contact {

namespace {

constexpr int key_bits = 21;
constexpr std::int64_t key_max = (std::int64_t{1} << key_bits) - 1;

inline std::uint64_t cell_key(std::int64_t ix, std::int64_t iy, std::int64_t iz) {
  return static_cast<std::uint64_t>(ix) | (static_cast<std::uint64_t>(iy) << key_bits) |
         (static_cast<std::uint64_t>(iz) << (2 * key_bits));
}

inline IndexPair ordered(std::int32_t a, std::int32_t b) {
  return a < b ? IndexPair{a, b} : IndexPair{b, a};
}

void grow(Box3& b, const double* x) {
  for (int d = 0; d < 3; ++d) {
    b.lo[d] = std::min(b.lo[d], x[d]);
    b.hi[d] = std::max(b.hi[d], x[d]);
  }
}

Box3 point_box(const double* x) {
  Box3 b;
  for (int d = 0; d < 3; ++d) b.lo[d] = b.hi[d] = x[d];
  return b;
}

} // namespace

Box3 box_of_points(std::span<const double> xyz) {
  if (xyz.size() < 3) return Box3{};
  Box3 b = point_box(xyz.data());
  for (std::size_t i = 3; i + 2 < xyz.size(); i += 3) grow(b, &xyz[i]);
  return b;
}

Box3 box_of_nodes(std::span<const double> x, std::span<const int> ids) {
  if (ids.empty()) return Box3{};
  Box3 b = point_box(&x[3 * static_cast<std::size_t>(ids[0])]);
  for (std::size_t k = 1; k < ids.size(); ++k) grow(b, &x[3 * static_cast<std::size_t>(ids[k])]);
  return b;
}

void BroadPhase3D::build(std::span<const Box3> boxes, std::span<const double> centres,
                         std::span<const double> orientations, std::span<const double> radii,
                         double margin) {
  const std::size_t n = boxes.size();
  if (centres.size() != 3 * n || orientations.size() != 4 * n || radii.size() != n)
    throw InputError(cat("3D broad phase: ", n, " boxes but ", centres.size(),
                         " centre coordinates, ", orientations.size(),
                         " quaternion components and ", radii.size(), " radii"));
  if (!(margin >= 0) || !std::isfinite(margin))
    throw InputError(cat("3D broad phase: margin ", margin, " m is not a finite value >= 0"));
  if (n > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    throw InputError(cat("3D broad phase: ", n, " bodies are too many"));

  // Cell side and origin.
  double e_max = 0, max_abs = 0;
  double o[3] = {0, 0, 0}, top[3] = {0, 0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    const Box3& b = boxes[i];
    for (int d = 0; d < 3; ++d) {
      if (!std::isfinite(b.lo[d]) || !std::isfinite(b.hi[d]) || b.hi[d] < b.lo[d])
        throw RunError(cat("3D broad phase: body ", i, " has the box [", b.lo[d], ", ", b.hi[d],
                           "] m along axis ", d));
      e_max = std::max(e_max, b.hi[d] - b.lo[d]);
      max_abs = std::max({max_abs, std::abs(b.lo[d]), std::abs(b.hi[d])});
      const double c = 0.5 * (b.lo[d] + b.hi[d]);
      o[d] = i == 0 ? c : std::min(o[d], c);
      top[d] = i == 0 ? c : std::max(top[d], c);
    }
  }
  double s = (e_max + margin) * (1 + 1e-6) + 8 * std::numeric_limits<double>::epsilon() * max_abs;
  if (!(s > 0)) s = 1.0; // point boxes and no margin: any side will do
  for (int d = 0; d < 3; ++d) s = std::max(s, (top[d] - o[d]) / static_cast<double>(key_max - 2));

  // Bodies sorted by cell, then id.
  _key.resize(n);
  _sorted.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::int64_t ic[3];
    for (int d = 0; d < 3; ++d) {
      const double c = 0.5 * (boxes[i].lo[d] + boxes[i].hi[d]);
      ic[d] = std::clamp(static_cast<std::int64_t>(std::floor((c - o[d]) / s)), std::int64_t{0},
                         key_max - 1);
    }
    _key[i] = cell_key(ic[0], ic[1], ic[2]);
    _sorted[i] = static_cast<std::int32_t>(i);
  }
  std::sort(_sorted.begin(), _sorted.end(), [&](std::int32_t a, std::int32_t b) {
    const std::uint64_t ka = _key[static_cast<std::size_t>(a)],
                        kb = _key[static_cast<std::size_t>(b)];
    return ka != kb ? ka < kb : a < b;
  });
  _cell_key.clear();
  _cell_start.clear();
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint64_t key = _key[static_cast<std::size_t>(_sorted[k])];
    if (_cell_key.empty() || _cell_key.back() != key) {
      _cell_key.push_back(key);
      _cell_start.push_back(static_cast<std::int32_t>(k));
    }
  }
  _cell_start.push_back(static_cast<std::int32_t>(n));

  // Pairs: within each cell and with its 13 forward neighbours.
  _box.assign(boxes.begin(), boxes.end());
  _pairs.clear();
  std::int32_t max_occ = 0;
  const std::size_t nc = _cell_key.size();
  for (std::size_t c = 0; c < nc; ++c) {
    const std::int32_t b0 = _cell_start[c], b1 = _cell_start[c + 1];
    max_occ = std::max(max_occ, b1 - b0);
    for (std::int32_t p = b0; p < b1; ++p)
      for (std::int32_t q = p + 1; q < b1; ++q) {
        const std::int32_t i = _sorted[static_cast<std::size_t>(p)],
                           j = _sorted[static_cast<std::size_t>(q)];
        if (boxes_within(_box[static_cast<std::size_t>(i)], _box[static_cast<std::size_t>(j)],
                         margin))
          _pairs.push_back(ordered(i, j));
      }
    const std::uint64_t key = _cell_key[c];
    const auto ix = static_cast<std::int64_t>(key & key_max),
               iy = static_cast<std::int64_t>((key >> key_bits) & key_max),
               iz = static_cast<std::int64_t>(key >> (2 * key_bits));
    for (int dz = 0; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (dz == 0 && (dy < 0 || (dy == 0 && dx <= 0))) continue; // not forward
          const std::int64_t jx = ix + dx, jy = iy + dy, jz = iz + dz;
          if (jx < 0 || jy < 0 || jx > key_max || jy > key_max || jz > key_max) continue;
          const std::uint64_t nkey = cell_key(jx, jy, jz);
          const auto it = std::lower_bound(_cell_key.begin() + static_cast<std::ptrdiff_t>(c) + 1,
                                           _cell_key.end(), nkey);
          if (it == _cell_key.end() || *it != nkey) continue;
          const auto nb = static_cast<std::size_t>(it - _cell_key.begin());
          for (std::int32_t p = b0; p < b1; ++p)
            for (std::int32_t q = _cell_start[nb]; q < _cell_start[nb + 1]; ++q) {
              const std::int32_t i = _sorted[static_cast<std::size_t>(p)],
                                 j = _sorted[static_cast<std::size_t>(q)];
              if (boxes_within(_box[static_cast<std::size_t>(i)], _box[static_cast<std::size_t>(j)],
                               margin))
                _pairs.push_back(ordered(i, j));
            }
        }
  }
  std::sort(_pairs.begin(), _pairs.end());

  _margin = margin;
  _ref_centre.assign(centres.begin(), centres.end());
  _ref_quat.assign(orientations.begin(), orientations.end());
  _radius.assign(radii.begin(), radii.end());
  _built = true;
  ++_stats.num_builds;
  _stats.cell_size = s;
  _stats.num_cells = static_cast<std::int64_t>(nc);
  _stats.max_cell_occupancy = max_occ;
  _stats.num_pairs = _pairs.size();
}

double BroadPhase3D::max_motion(std::span<const double> centres,
                                std::span<const double> orientations) const {
  const std::size_t n = _radius.size();
  if (!_built || centres.size() != 3 * n || orientations.size() != 4 * n)
    return std::numeric_limits<double>::infinity();
  double worst = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = centres[3 * i] - _ref_centre[3 * i],
                 dy = centres[3 * i + 1] - _ref_centre[3 * i + 1],
                 dz = centres[3 * i + 2] - _ref_centre[3 * i + 2];
    const rigid::Quat q = {orientations[4 * i], orientations[4 * i + 1], orientations[4 * i + 2],
                           orientations[4 * i + 3]};
    const rigid::Quat q0 = {_ref_quat[4 * i], _ref_quat[4 * i + 1], _ref_quat[4 * i + 2],
                            _ref_quat[4 * i + 3]};
    const rigid::Quat dq = rigid::quat_mul(q, rigid::quat_conj(q0));
    const double theta =
        2 * std::atan2(std::sqrt(dq[1] * dq[1] + dq[2] * dq[2] + dq[3] * dq[3]), std::abs(dq[0]));
    const double bound = std::sqrt(dx * dx + dy * dy + dz * dz) + _radius[i] * theta;
    if (std::isnan(bound)) return std::numeric_limits<double>::infinity();
    worst = std::max(worst, bound);
  }
  return worst;
}

std::size_t BroadPhase3D::memory() const {
  return _pairs.capacity() * sizeof(IndexPair) + _key.capacity() * sizeof(std::uint64_t) +
         _sorted.capacity() * sizeof(std::int32_t) + _cell_key.capacity() * sizeof(std::uint64_t) +
         _cell_start.capacity() * sizeof(std::int32_t) + _box.capacity() * sizeof(Box3) +
         (_ref_centre.capacity() + _ref_quat.capacity() + _radius.capacity()) * sizeof(double);
}

namespace {

/// The units (surface triangle of c, tetrahedron of t) whose boxes are
/// within margin, sorted.
void boxed_ordering(const BlockBoxes& c, const BlockBoxes& t, double margin, UnitCandidates& s,
                    std::vector<IndexPair>& out) {
  out.clear();
  s.tri_id.clear();
  s.tet_id.clear();
  for (std::size_t i = 0; i < c.tri.size(); ++i)
    if (boxes_within(c.tri[i], t.block, margin)) s.tri_id.push_back(static_cast<std::int32_t>(i));
  if (s.tri_id.empty()) return;
  for (std::size_t j = 0; j < t.tet.size(); ++j)
    if (boxes_within(t.tet[j], c.block, margin)) s.tet_id.push_back(static_cast<std::int32_t>(j));
  for (const std::int32_t i : s.tri_id)
    for (const std::int32_t j : s.tet_id)
      if (boxes_within(c.tri[static_cast<std::size_t>(i)], t.tet[static_cast<std::size_t>(j)],
                       margin))
        out.emplace_back(i, j);
}

} // namespace

void block_boxes(const RigidMeshView& v, BlockBoxes& out) {
  out.block = box_of_points(v.nodes);
  const std::size_t ntri = v.surface.size() / 3, ntet = v.tets.size() / 4;
  out.tri.resize(ntri);
  out.tet.resize(ntet);
  for (std::size_t i = 0; i < ntri; ++i)
    out.tri[i] = box_of_nodes(v.nodes, v.surface.subspan(3 * i, 3));
  for (std::size_t j = 0; j < ntet; ++j)
    out.tet[j] = box_of_nodes(v.nodes, v.tets.subspan(4 * j, 4));
}

void candidate_units(const BlockBoxes& a, const BlockBoxes& b, double margin, UnitCandidates& out) {
  if (!boxes_within(a.block, b.block, margin)) {
    out.a_in_b.clear();
    out.b_in_a.clear();
    return;
  }
  boxed_ordering(a, b, margin, out, out.a_in_b);
  boxed_ordering(b, a, margin, out, out.b_in_a);
}

void candidate_units(const RigidMeshView& a, const RigidMeshView& b, double margin,
                     UnitCandidates& out) {
  out.box_a.block = box_of_points(a.nodes);
  out.box_b.block = box_of_points(b.nodes);
  if (!boxes_within(out.box_a.block, out.box_b.block, margin)) {
    out.a_in_b.clear();
    out.b_in_a.clear();
    return;
  }
  block_boxes(a, out.box_a);
  block_boxes(b, out.box_b);
  candidate_units(out.box_a, out.box_b, margin, out);
}

} // namespace rubble::contact
