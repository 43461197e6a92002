// The 2D keel: sequential deposition of rectangular blocks under the
// consolidated layer, and its conforming mesh with gmsh (OpenCASCADE boolean
// fragments).
//
// Deposition. The water is below and the blocks are buoyant, so the keel
// grows downwards from the layer's underside (y = 0). Each new block, of
// drawn length, thickness and tilt, at a random x, starts below everything
// placed and rises along +y by the exact first-contact distance (vertex-edge
// gaps of convex polygons). Resting on one point with its centroid to one
// side, a buoyant block turns about that point (the side with the centroid
// goes up) until it touches again: the exact first-contact angle, so that a
// block turning about a vertex on a flat face ends flush on that face. It
// turns until its contact points bracket its centroid horizontally (at most
// max_turns times). A contact closer than min_bond_length to a corner of the
// other body slides onto the corner or away from it, and a block that would
// still leave two points closer than that on one edge is refused: no tiny
// contact segments or slivers of free edge, so no tiny elements. A block
// that ends below the keel depth is refused too.
//
// Each block is tried at ridge.candidates positions and the one resting
// highest is kept (the main control of porosity: more candidates, denser
// keel). Placement ends when the porosity reaches ridge.porosity (with or
// without the last block, whichever is closer), or when max_failures blocks
// in a row found no place (the keel is full).
#include "meshing/geometry2d.h"
#include "meshing/ridge.h"
#include "meshing/ridge_gmsh.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/common/random.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>

namespace rubble::meshing {
namespace {

constexpr int max_turns = 8;
constexpr double deg = std::numbers::pi / 180.0;

/// Uniform bins over a box; every block is listed in every bin its bounding
/// box overlaps. Queries reuse the caller's buffer and a stamp array, so
/// they allocate nothing once warmed up.
class Grid {
public:
  Grid(double x0, double y0, double x1, double y1, double cell)
      : _x0(x0), _y0(y0), _cell(cell),
        _nx(std::max(1, static_cast<int>(std::ceil((x1 - x0) / cell)))),
        _ny(std::max(1, static_cast<int>(std::ceil((y1 - y0) / cell)))), _bins(_nx * _ny) {}

  void insert(std::int32_t id, const double b[4]) {
    int i0, j0, i1, j1;
    range(b, i0, j0, i1, j1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) _bins[j * _nx + i].push_back(id);
    if (static_cast<std::size_t>(id) >= _stamp.size()) _stamp.resize(id + 1, 0);
  }

  /// Ids of the blocks in the bins that the box b touches (no duplicates).
  void query(const double b[4], std::vector<std::int32_t>& out) {
    out.clear();
    ++_current;
    int i0, j0, i1, j1;
    range(b, i0, j0, i1, j1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        for (auto id : _bins[j * _nx + i])
          if (_stamp[id] != _current) _stamp[id] = _current, out.push_back(id);
  }

private:
  void range(const double b[4], int& i0, int& j0, int& i1, int& j1) const {
    // Clamp before converting: a double outside int's range converts to garbage.
    auto clampi = [](double v, int n) {
      return static_cast<int>(std::clamp(std::floor(v), 0.0, static_cast<double>(n - 1)));
    };
    i0 = clampi((b[0] - _x0) / _cell, _nx);
    i1 = clampi((b[2] - _x0) / _cell, _nx);
    j0 = clampi((b[1] - _y0) / _cell, _ny);
    j1 = clampi((b[3] - _y0) / _cell, _ny);
  }
  double _x0, _y0, _cell;
  int _nx, _ny;
  std::vector<std::vector<std::int32_t>> _bins;
  std::vector<std::int64_t> _stamp;
  std::int64_t _current = 0;
};

class Deposition {
public:
  explicit Deposition(const RidgeSpec& s)
      : _s(s), _tol(s.tolerance),
        _diag(std::hypot(s.blocks.length.max(s.blocks.law), s.blocks.thickness.max(s.blocks.law))),
        _grid(0, -s.depth - _diag, s.width, s.consolidated_thickness, std::max(_diag, 1e-3)) {
    const double w = s.width, tall = s.depth + 4 * _diag;
    const double tc = s.consolidated_thickness;
    const double walls[12] = {0, -tall, 0, tc, w, -tall, w, tc, 0, 0, w, 0};
    std::copy(walls, walls + 12, _walls);
    _ceiling_points = {0.0, w};
    if (s.indentor_width > 0) {
      const double xl = 0.5 * (w - s.indentor_width);
      _ceiling_points.insert(_ceiling_points.end(), {xl, xl + s.indentor_width});
    }
    // The layer's sections as rectangles (ridge.prefer = "bonded").
    std::vector<double> xs = _ceiling_points;
    std::sort(xs.begin(), xs.end());
    for (std::size_t k = 0; k + 1 < xs.size(); ++k)
      _sections.insert(_sections.end(), {xs[k], 0, xs[k + 1], 0, xs[k + 1], tc, xs[k], tc});
  }

  Keel2D run() {
    Random rng(_s.seed);
    std::int32_t failures = 0;
    _keel.keel_area = _s.width * _s.depth;
    while (failures < _s.max_failures && num_blocks() < _s.max_blocks) {
      ++_keel.attempts;
      const Outcome o = place_one(rng);
      if (o == Outcome::stop) break;
      failures = o == Outcome::placed ? 0 : failures + 1;
    }
    _keel.porosity = 1.0 - _keel.block_area / _keel.keel_area;
    const double t = _s.consolidated_thickness;
    auto section = [&](double x0, double x1) {
      const double r[8] = {x0, 0, x1, 0, x1, t, x0, t};
      _keel.layer.insert(_keel.layer.end(), r, r + 8);
    };
    if (_s.indentor_width > 0) {
      const double xl = 0.5 * (_s.width - _s.indentor_width), xr = xl + _s.indentor_width;
      section(0, xl);
      section(xl, xr);
      section(xr, _s.width);
    } else {
      section(0, _s.width);
    }
    return std::move(_keel);
  }

private:
  std::int32_t num_blocks() const { return _keel.num_blocks(); }
  const double* block(std::int32_t i) const { return _keel.blocks.data() + 8 * i; }

  // One placement: a block of drawn size tried at `candidates` drawn
  // positions and tilts; the valid pose whose lowest point is highest wins
  // (fills the holes near the layer first: a denser keel).
  enum class Outcome { placed, failed, stop };

  Outcome place_one(Random& rng) {
    const auto& b = _s.blocks;
    const double l = draw(rng, b.length, b.law), t = draw(rng, b.thickness, b.law);
    double best[8], best_low = -geo2d::inf;
    double best_bonded[8], bonded_low = -geo2d::inf; // ridge.prefer = "bonded"
    for (std::int32_t k = 0; k < _s.candidates; ++k) {
      const double theta = b.orientation_spread > 0
                               ? rng.uniform(-b.orientation_spread, b.orientation_spread) * deg
                               : 0.0;
      const double u = rng.uniform();
      double a[8];
      if (!deposit(l, t, theta, u, a)) continue;
      double box[4];
      geo2d::bbox(a, 4, box);
      if (box[1] > best_low) best_low = box[1], std::copy(a, a + 8, best);
      if (_s.prefer_bonded && box[1] > bonded_low && bonded_to_attached(a))
        bonded_low = box[1], std::copy(a, a + 8, best_bonded);
    }
    if (best_low == -geo2d::inf) return Outcome::failed;
    if (bonded_low > -geo2d::inf) std::copy(best_bonded, best_bonded + 8, best);
    // At the porosity target: stop with or without this block, whichever
    // lands closer (within half a block's share of the keel area).
    if (_s.porosity) {
      const double before = 1.0 - _keel.block_area / _keel.keel_area;
      const double after = before - l * t / _keel.keel_area;
      if (after<*_s.porosity&& * _s.porosity - after> before - *_s.porosity) return Outcome::stop;
    }
    const auto id = num_blocks();
    const bool attached = _s.prefer_bonded && bonded_to_attached(best);
    _keel.blocks.insert(_keel.blocks.end(), best, best + 8);
    double box[4];
    geo2d::bbox(best, 4, box);
    _grid.insert(id, box);
    if (_s.prefer_bonded) {
      _attached.push_back(0);
      if (attached) attach_from(id);
    }
    _keel.block_area += l * t;
    if (_s.porosity && 1.0 - _keel.block_area / _keel.keel_area <= *_s.porosity)
      return Outcome::stop;
    return Outcome::placed;
  }

  // True when the pose a has a bond (a contact of at least min_bond_length)
  // with the layer or with a block joined to it.
  bool bonded_to_attached(const double* a) {
    double box[4];
    geo2d::bbox(a, 4, box);
    for (std::size_t k = 0; k < _sections.size(); k += 8)
      if (!(_s.anchor_fixed &&
            static_cast<std::int32_t>(k / 8) == indentor_section(_sections.size() / 8)) &&
          contact_length(a, _sections.data() + k, _tol) >= _s.min_bond_length)
        return true;
    const double q[4] = {box[0] - _tol, box[1] - _tol, box[2] + _tol, box[3] + _tol};
    _grid.query(q, _near);
    for (auto j : _near)
      if (_attached[j] && contact_length(a, block(j), _tol) >= _s.min_bond_length) return true;
    return false;
  }

  // Marks block id joined to the layer, and every block bonded to it that
  // was not (blocks placed before their link to the layer was).
  void attach_from(std::int32_t id) {
    std::vector<std::int32_t> queue = {id};
    _attached[id] = 1;
    std::vector<std::int32_t> near;
    for (std::size_t k = 0; k < queue.size(); ++k) {
      const double* a = block(queue[k]);
      double box[4];
      geo2d::bbox(a, 4, box);
      const double q[4] = {box[0] - _tol, box[1] - _tol, box[2] + _tol, box[3] + _tol};
      _grid.query(q, near);
      for (auto j : near)
        if (!_attached[j] && contact_length(a, block(j), _tol) >= _s.min_bond_length) {
          _attached[j] = 1;
          queue.push_back(j);
        }
    }
  }

  // Rise, turn and snap one block of length l, thickness t, tilt theta at
  // the fraction u of the free width; false if it ends outside the keel or
  // with a feature too small to mesh.
  bool deposit(double l, double t, double theta, double u, double* a) {
    geo2d::rectangle(l, t, theta, 0, 0, a);
    double box[4];
    geo2d::bbox(a, 4, box);
    const double half = 0.5 * (box[2] - box[0]);
    if (2 * half > _s.width) return false;
    // Start entirely below everything placed (nothing reaches below -depth - tol).
    geo2d::translate(a, 4, half + u * (_s.width - 2 * half), -_s.depth - 2 * _tol - box[3] - 1e-3);

    // Rise: the ceiling (the layer's underside, y = 0) or the first block above.
    geo2d::bbox(a, 4, box);
    double d = -box[3];
    const double column[4] = {box[0], -1e300, box[2], 1e300};
    _grid.query(column, _near);
    for (auto j : _near) d = std::min(d, geo2d::rise_distance(a, 4, block(j), 4));
    geo2d::translate(a, 4, 0, d);

    for (int turn = 0; turn < max_turns; ++turn)
      if (!turn_once(a)) break;
    snap(a);

    geo2d::bbox(a, 4, box);
    return box[1] >= -_s.depth - _tol && clean(a);
  }

  // Contact points of a (vertices within the tolerance of another boundary).
  void contact_points(const double* a) {
    _points.clear();
    double box[4];
    geo2d::bbox(a, 4, box);
    for (int i = 0; i < 4; ++i)
      if (a[2 * i + 1] >= -_tol) _points.push_back({a[2 * i], a[2 * i + 1]});
    const double q[4] = {box[0] - _tol, box[1] - _tol, box[2] + _tol, box[3] + _tol};
    _grid.query(q, _near);
    for (auto j : _near) {
      const double* b = block(j);
      for (int i = 0; i < 4; ++i) {
        if (geo2d::point_boundary_distance(a + 2 * i, b, 4) <= _tol)
          _points.push_back({a[2 * i], a[2 * i + 1]});
        if (geo2d::point_boundary_distance(b + 2 * i, a, 4) <= _tol)
          _points.push_back({b[2 * i], b[2 * i + 1]});
      }
    }
  }

  // True when a pose is free: no overlap with a block beyond round-off,
  // inside the walls and below the ceiling within the tolerance.
  bool free_pose(const double* a) {
    double box[4];
    geo2d::bbox(a, 4, box);
    if (box[0] < -_tol || box[2] > _s.width + _tol || box[3] > _tol) return false;
    const double q[4] = {box[0] - _tol, box[1] - _tol, box[2] + _tol, box[3] + _tol};
    _grid.query(q, _near);
    // The moves are exact, so a pose that overlaps by more than round-off
    // has met a contact the move did not see: refuse it rather than keep an
    // overlap of up to the tolerance.
    const double roundoff = 1e-9 * _diag;
    for (auto j : _near)
      if (geo2d::overlap_depth(a, 4, block(j), 4) > roundoff) return false;
    return true;
  }

  bool stable(const double* a, int& side, double c[2]) {
    contact_points(a);
    if (_points.empty()) return true;
    double gx, gy;
    geo2d::corner_mean(a, 4, gx, gy);
    auto lo = _points.front(), hi = _points.front();
    for (const auto& p : _points) {
      if (p[0] < lo[0]) lo = p;
      if (p[0] > hi[0]) hi = p;
    }
    const double slack = 1e-9 * _diag;
    if (gx >= lo[0] - slack && gx <= hi[0] + slack) return true;
    side = gx > hi[0] ? 1 : -1;
    c[0] = side > 0 ? hi[0] : lo[0];
    c[1] = side > 0 ? hi[1] : lo[1];
    return false;
  }

  // One turn about the outermost contact point towards the centroid's side;
  // false when the block already rests (or cannot turn).
  bool turn_once(double* a) {
    int s = 0;
    double c[2];
    if (stable(a, s, c)) return false;
    double r = 0;
    for (int i = 0; i < 4; ++i) r = std::max(r, std::hypot(a[2 * i] - c[0], a[2 * i + 1] - c[1]));
    const double q[4] = {c[0] - r - _tol, c[1] - r - _tol, c[0] + r + _tol, c[1] + r + _tol};
    // Angles below this are the contacts the block already has.
    const double phi_min = 1e-9;
    double phi = geo2d::inf;
    for (int k = 0; k < 3; ++k)
      phi = std::min(phi, geo2d::turn_angle(a, 4, _walls + 4 * k, 2, c, s, phi_min));
    _grid.query(q, _near);
    for (auto j : _near) phi = std::min(phi, geo2d::turn_angle(a, 4, block(j), 4, c, s, phi_min));
    if (!(phi < std::numbers::pi)) return false;
    double b[8];
    std::copy(a, a + 8, b);
    geo2d::rotate(b, 4, c[0], c[1], s * phi);
    if (!free_pose(b)) return false;
    std::copy(b, b + 8, a);
    ++_keel.pivots;
    return true;
  }

  // Slides a block so that a contact closer than min_bond_length to a corner
  // of the other body moves onto that corner, or away from it to
  // min_bond_length: a vertex of the block on an
  // edge near the edge's end, or a vertex of the other body on the block's
  // edge near the block's corner. Flush contacts then have no short shared
  // segment and no sliver of free edge next to it, point contacts no short
  // free edge piece, so the mesher needs no tiny elements there. The
  // shortest slide that keeps the block free and resting wins.
  void snap(double* a) {
    const double limit = _s.min_bond_length;
    if (limit <= _tol) return;
    double box[4];
    geo2d::bbox(a, 4, box);
    const double q[4] = {box[0] - _tol, box[1] - _tol, box[2] + _tol, box[3] + _tol};
    _grid.query(q, _near);
    _faces.clear();
    _faces.push_back(_walls + 8); // the ceiling, a segment
    for (auto j : _near) _faces.push_back(block(j));
    _shifts.clear();
    // Onto the corner, or (when that is blocked) away from it, to
    // min_bond_length from it; along the edge (e0, e1) the contact lies on,
    // so the block moves neither into nor away from that edge.
    auto candidate = [&](const double* to, const double* from, const double* e0, const double* e1) {
      const double l = std::hypot(e1[0] - e0[0], e1[1] - e0[1]);
      const double tx = (e1[0] - e0[0]) / l, ty = (e1[1] - e0[1]) / l;
      const double d = (to[0] - from[0]) * tx + (to[1] - from[1]) * ty, ad = std::abs(d);
      if (ad <= _tol || ad >= limit) return;
      _shifts.push_back({ad, d * tx, d * ty});
      const double away = (d > 0 ? -1 : 1) * (limit - ad);
      _shifts.push_back({limit - ad, away * tx, away * ty});
    };
    for (std::size_t f = 0; f < _faces.size(); ++f) {
      const double* b = _faces[f];
      const int nb = f == 0 ? 2 : 4, eb = f == 0 ? 1 : 4;
      for (int j = 0; j < eb; ++j) {
        const double* q0 = b + 2 * j;
        const double* q1 = b + 2 * ((j + 1) % nb);
        for (int i = 0; i < 4; ++i)
          if (geo2d::point_segment_distance(a + 2 * i, q0, q1) <= _tol)
            candidate(q0, a + 2 * i, q0, q1), candidate(q1, a + 2 * i, q0, q1);
      }
      for (int j = 0; j < nb; ++j)
        for (int i = 0; i < 4; ++i) {
          const double* p0 = a + 2 * i;
          const double* p1 = a + 2 * ((i + 1) % 4);
          if (geo2d::point_segment_distance(b + 2 * j, p0, p1) <= _tol)
            candidate(b + 2 * j, p0, p0, p1), candidate(b + 2 * j, p1, p0, p1);
        }
    }
    std::sort(_shifts.begin(), _shifts.end());
    for (const auto& [d, dx, dy] : _shifts) {
      double b[8];
      std::copy(a, a + 8, b);
      geo2d::translate(b, 4, dx, dy);
      int side;
      double c[2];
      if (!free_pose(b) || !stable(b, side, c)) continue;
      std::copy(b, b + 8, a);
      ++_keel.snaps;
      return;
    }
  }

  // False when the block would leave two distinct points closer than
  // min_bond_length (but farther than the tolerance) on one edge: a corner
  // and a contact point, or two contact points. The mesher would need
  // elements that small there. Points within the tolerance are one point.
  bool clean(const double* a) {
    const double limit = _s.min_bond_length;
    if (limit <= _tol) return true;
    double box[4];
    geo2d::bbox(a, 4, box);
    const double m = limit + _tol;
    const double q[4] = {box[0] - m, box[1] - m, box[2] + m, box[3] + m};
    _grid.query(q, _near);
    _pts.clear();
    for (int i = 0; i < 4; ++i) _pts.push_back({a[2 * i], a[2 * i + 1], 1.0});
    for (auto j : _near)
      for (int i = 0; i < 4; ++i) _pts.push_back({block(j)[2 * i], block(j)[2 * i + 1], 0.0});
    for (double x : _ceiling_points) _pts.push_back({x, 0.0, 0.0});
    auto check_edge = [&](const double* e0, const double* e1, bool own) {
      _on.clear();
      for (const auto& p : _pts)
        if (geo2d::point_segment_distance(p.data(), e0, e1) <= _tol) _on.push_back(&p);
      for (std::size_t i = 0; i < _on.size(); ++i)
        for (std::size_t j = i + 1; j < _on.size(); ++j) {
          if (!own && (*_on[i])[2] == 0 && (*_on[j])[2] == 0) continue; // not ours
          const double d = std::hypot((*_on[i])[0] - (*_on[j])[0], (*_on[i])[1] - (*_on[j])[1]);
          if (d > _tol && d < limit) return false;
        }
      return true;
    };
    auto touched = [&](const double* e0, const double* e1) {
      for (int i = 0; i < 4; ++i)
        if (geo2d::point_segment_distance(a + 2 * i, e0, e1) <= _tol) return true;
      return false;
    };
    for (int i = 0; i < 4; ++i)
      if (!check_edge(a + 2 * i, a + 2 * ((i + 1) % 4), true)) return false;
    if (box[3] >= -_tol && !check_edge(_walls + 8, _walls + 10, false)) return false;
    for (auto j : _near) {
      const double* b = block(j);
      for (int i = 0; i < 4; ++i) {
        const double* e0 = b + 2 * i;
        const double* e1 = b + 2 * ((i + 1) % 4);
        if (touched(e0, e1) && !check_edge(e0, e1, false)) return false;
      }
    }
    return true;
  }

  const RidgeSpec& _s;
  double _tol, _diag;
  Grid _grid;
  double _walls[12]; ///< left wall, right wall, ceiling: segments (x0, y0, x1, y1)
  Keel2D _keel;
  std::vector<std::int32_t> _near;
  std::vector<std::uint8_t>
      _attached; ///< ridge.prefer = "bonded": per block, joined to the layer by bonds
  std::vector<std::array<double, 2>> _points;
  std::vector<const double*> _faces;
  std::vector<std::array<double, 3>> _shifts; ///< (length, dx, dy)
  std::vector<std::array<double, 3>> _pts;    ///< (x, y, 1 if of the new block)
  std::vector<const std::array<double, 3>*> _on;
  std::vector<double> _ceiling_points; ///< x of the layer's corners on y = 0
  std::vector<double> _sections;       ///< the layer's sections, 8 corner coordinates each
};

} // namespace

Keel2D deposit_keel(const RidgeSpec& spec) {
  validate(spec);
  Keel2D keel = Deposition(spec).run();
  if (spec.porosity && std::abs(keel.porosity - *spec.porosity) > spec.porosity_tolerance) {
    // Deposition stops at the target, so only a target below the porosity
    // of the full keel is out of reach (or one block is too large a share).
    throw InputError(cat(
        spec.source, ": key 'ridge.porosity' = ", *spec.porosity,
        ": sequential deposition cannot reach this target with these blocks and this mode: the ",
        spec.width, " m x ", spec.depth, " m keel was full with ", keel.num_blocks(),
        " blocks at porosity ", fmt_g(keel.porosity, 4), " (allowed: ", *spec.porosity, " +- ",
        spec.porosity_tolerance, "). For a lower porosity raise ridge.candidates (now ",
        spec.candidates,
        "; positions tried per block), use less elongated blocks (smaller "
        "blocks.length / blocks.thickness) or a wider size spread, or raise ridge.max_failures; "
        "blocks.orientation_spread matters little, since blocks turn as they come to rest. "
        "Otherwise raise ridge.porosity (placement = \"settled\" comes with the mechanics)"));
  }
  return keel;
}

namespace detail {

MeshedGroups mesh_keel(const Keel2D& keel, const RidgeSpec& s, const std::filesystem::path& out) {
  GmshSession session;
  MeshedGroups groups;
  gmsh::model::add("ridge2d");
  gmsh::option::setNumber("Geometry.ToleranceBoolean", s.tolerance);
  gmsh::option::setNumber("Geometry.OCCBooleanPreserveNumbering", 1);
  const std::int32_t nb = keel.num_blocks();
  const std::int32_t nl = static_cast<std::int32_t>(keel.layer.size() / 8);
  gmsh::vectorpair inputs;
  gmsh_call("build the blocks", [&] {
    auto polygon = [&](const double* p) {
      int pt[4], ln[4];
      for (int i = 0; i < 4; ++i) pt[i] = gmsh::model::occ::addPoint(p[2 * i], p[2 * i + 1], 0);
      for (int i = 0; i < 4; ++i) ln[i] = gmsh::model::occ::addLine(pt[i], pt[(i + 1) % 4]);
      const int loop = gmsh::model::occ::addCurveLoop({ln[0], ln[1], ln[2], ln[3]});
      inputs.emplace_back(2, gmsh::model::occ::addPlaneSurface({loop}));
    };
    for (std::int32_t i = 0; i < nb; ++i) polygon(keel.blocks.data() + 8 * i);
    for (std::int32_t k = 0; k < nl; ++k) polygon(keel.layer.data() + 8 * k);
  });
  gmsh::vectorpair fragments;
  std::vector<gmsh::vectorpair> pieces;
  gmsh_call("fragment the blocks", [&] {
    gmsh::model::occ::fragment(inputs, {}, fragments, pieces);
    gmsh::model::occ::synchronize();
  });
  // Every block must stay one surface: a block split by the fragments
  // overlaps another by more than the tolerance.
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    if (pieces[i].size() != 1 || pieces[i][0].first != 2)
      throw RunError(
          cat("ridge generator: ", i < static_cast<std::size_t>(nb) ? "block " : "layer section ",
              i < static_cast<std::size_t>(nb) ? i : i - nb, " became ", pieces[i].size(),
              " pieces in the boolean fragments (an overlap deeper than ridge.tolerance)"));
    groups.body_tags.push_back(pieces[i][0].second);
  }
  std::map<int, std::int32_t> body_of_tag; // gmsh surface -> our body (block i, layer nb + k)
  for (std::size_t i = 0; i < groups.body_tags.size(); ++i)
    body_of_tag[groups.body_tags[i]] = static_cast<std::int32_t>(i);

  // Shared curves, grouped by the pair of bodies they join; free curves of
  // the layer are the domain's boundaries.
  gmsh::vectorpair curves;
  gmsh::model::getEntities(curves, 1);
  std::map<std::pair<std::int32_t, std::int32_t>, std::pair<double, std::vector<int>>> shared;
  std::vector<int> top, indentor, left, right;
  const double tol = s.tolerance, w = s.width, tc = s.consolidated_thickness;
  for (auto [dim, c] : curves) {
    std::vector<int> up, down;
    gmsh::model::getAdjacencies(1, c, up, down);
    double len = 0;
    gmsh::model::occ::getMass(1, c, len);
    if (up.size() == 2) {
      auto a = body_of_tag.at(up[0]), b = body_of_tag.at(up[1]);
      if (b < a) std::swap(a, b);
      auto& e = shared[{a, b}];
      e.first += len;
      e.second.push_back(c);
    } else if (up.size() == 1) {
      double x0, y0, z0, x1, y1, z1;
      gmsh::model::getBoundingBox(1, c, x0, y0, z0, x1, y1, z1);
      const auto body = body_of_tag.at(up[0]);
      if (y0 >= tc - tol && body >= nb)
        (nl == 3 && body == nb + 1 ? indentor : top).push_back(c);
      else if (x1 <= tol)
        left.push_back(c);
      else if (x0 >= w - tol)
        right.push_back(c);
    }
  }
  std::vector<int> freeze, short_bonds, cut;
  for (const auto& [pair, e] : shared) {
    auto& dest = pair.first >= nb ? cut : e.first >= s.min_bond_length ? freeze : short_bonds;
    dest.insert(dest.end(), e.second.begin(), e.second.end());
    if (pair.first >= nb) continue;
    if (e.first >= s.min_bond_length)
      ++groups.bond_pairs, groups.bond_length += e.first;
    else
      ++groups.short_pairs, groups.short_length += e.first;
  }

  gmsh_call("name the groups", [&] {
    auto group = [](int dim, const std::vector<int>& tags, const std::string& name) {
      if (tags.empty()) return;
      const int g = gmsh::model::addPhysicalGroup(dim, tags);
      gmsh::model::setPhysicalName(dim, g, name);
    };
    group(2, {groups.body_tags.begin(), groups.body_tags.begin() + nb}, "block:ice");
    group(2, {groups.body_tags.begin() + nb, groups.body_tags.end()}, "block:consolidated");
    group(1, freeze, "bond:freeze");
    group(1, short_bonds, "bond:short");
    group(1, cut, "bond:cut");
    group(1, top, "boundary:top");
    group(1, indentor, "boundary:indentor");
    group(1, left, "boundary:left");
    group(1, right, "boundary:right");
  });
  gmsh::option::setNumber("Mesh.MeshSizeMax", s.element_size);
  gmsh::option::setNumber("Mesh.MeshSizeMin", 0);
  gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
  gmsh::option::setNumber("Mesh.RecombineAll", 0);
  gmsh::option::setNumber("Mesh.ElementOrder", 1);
  gmsh_call("mesh the keel", [&] { gmsh::model::mesh::generate(2); });
  write_msh(out);
  return groups;
}

} // namespace detail
} // namespace rubble::meshing
