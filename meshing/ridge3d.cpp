// The 3D basin: random sequential placement of cuboid blocks under an ice
// sheet, and one tetrahedral mesh per block (gmsh built-in kernel, corners
// computed here, so the mesh depends only on our numbers).
//
// Random sequential placement: each new block, of drawn sides, yaw and tilt,
// goes to a uniformly random position inside the basin (its bounding box at
// least the tolerance from the walls, the floor and the sheet) and is kept
// when it is at least the tolerance from every block placed (separating axis
// test of oriented boxes, exact for cuboids); otherwise it is drawn again.
// Blocks never touch, so there are no shared faces and no bonds: the 3D
// blocks are rigid DEM bodies. Placement stops at basin.count blocks, or
// when the porosity reaches ridge.porosity, or after max_failures refusals
// in a row (jammed: random sequential placement cannot pack densely).
#include "meshing/ridge.h"
#include "meshing/ridge_gmsh.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/common/random.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace rubble::meshing {
namespace {

constexpr double deg = std::numbers::pi / 180.0;
constexpr int stride = 15; // centre 3, rotation 9 (row-major), half sides 3

// Signed separation of two oriented boxes by the separating axis test over
// the 15 candidate axes: positive, a lower bound of their distance (they are
// at least that far apart); negative, minus the depth of the overlap along
// the best axis.
inline double box_separation(const double* a, const double* b) {
  const double* ca = a;
  const double* ra = a + 3;
  const double* ea = a + 12;
  const double* cb = b;
  const double* rb = b + 3;
  const double* eb = b + 12;
  // R = Ra^T Rb, t = Ra^T (cb - ca): b in a's frame. Columns of ra are a's axes.
  double r[3][3], ar[3][3], t[3];
  const double d[3] = {cb[0] - ca[0], cb[1] - ca[1], cb[2] - ca[2]};
  for (int i = 0; i < 3; ++i) {
    t[i] = ra[0 * 3 + i] * d[0] + ra[1 * 3 + i] * d[1] + ra[2 * 3 + i] * d[2];
    for (int j = 0; j < 3; ++j) {
      r[i][j] = ra[0 * 3 + i] * rb[0 * 3 + j] + ra[1 * 3 + i] * rb[1 * 3 + j] +
                ra[2 * 3 + i] * rb[2 * 3 + j];
      ar[i][j] = std::abs(r[i][j]);
    }
  }
  double sep = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const double rr = ea[i] + eb[0] * ar[i][0] + eb[1] * ar[i][1] + eb[2] * ar[i][2];
    sep = std::max(sep, std::abs(t[i]) - rr);
  }
  for (int j = 0; j < 3; ++j) {
    const double rr = ea[0] * ar[0][j] + ea[1] * ar[1][j] + ea[2] * ar[2][j] + eb[j];
    sep = std::max(sep, std::abs(t[0] * r[0][j] + t[1] * r[1][j] + t[2] * r[2][j]) - rr);
  }
  // Edge-edge axes a_i x b_j, of length sqrt(1 - r_ij^2); parallel edges are
  // covered by the face axes.
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const double len = std::sqrt(std::max(0.0, 1.0 - r[i][j] * r[i][j]));
      if (len < 1e-9) continue;
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double ra_ = ea[i1] * ar[i2][j] + ea[i2] * ar[i1][j];
      const double rb_ = eb[j1] * ar[i][j2] + eb[j2] * ar[i][j1];
      const double tl = std::abs(t[i2] * r[i1][j] - t[i1] * r[i2][j]);
      sep = std::max(sep, (tl - ra_ - rb_) / len);
    }
  }
  return sep;
}

class Grid3 {
public:
  Grid3(const double lo[3], const double hi[3], double cell) : _cell(cell) {
    for (int k = 0; k < 3; ++k) {
      _lo[k] = lo[k];
      _n[k] = std::max(1, static_cast<int>(std::ceil((hi[k] - lo[k]) / cell)));
    }
    _bins.resize(static_cast<std::size_t>(_n[0]) * _n[1] * _n[2]);
  }
  void insert(std::int32_t id, const double lo[3], const double hi[3]) {
    int a[3], b[3];
    range(lo, hi, a, b);
    for (int k = a[2]; k <= b[2]; ++k)
      for (int j = a[1]; j <= b[1]; ++j)
        for (int i = a[0]; i <= b[0]; ++i) _bins[(k * _n[1] + j) * _n[0] + i].push_back(id);
    if (static_cast<std::size_t>(id) >= _stamp.size()) _stamp.resize(id + 1, 0);
  }
  void query(const double lo[3], const double hi[3], std::vector<std::int32_t>& out) {
    out.clear();
    ++_current;
    int a[3], b[3];
    range(lo, hi, a, b);
    for (int k = a[2]; k <= b[2]; ++k)
      for (int j = a[1]; j <= b[1]; ++j)
        for (int i = a[0]; i <= b[0]; ++i)
          for (auto id : _bins[(k * _n[1] + j) * _n[0] + i])
            if (_stamp[id] != _current) _stamp[id] = _current, out.push_back(id);
  }

private:
  void range(const double lo[3], const double hi[3], int a[3], int b[3]) const {
    for (int k = 0; k < 3; ++k) {
      // Clamp before converting: a double outside int's range converts to garbage.
      const double top = _n[k] - 1;
      a[k] = static_cast<int>(std::clamp(std::floor((lo[k] - _lo[k]) / _cell), 0.0, top));
      b[k] = static_cast<int>(std::clamp(std::floor((hi[k] - _lo[k]) / _cell), 0.0, top));
    }
  }
  double _lo[3], _cell;
  int _n[3];
  std::vector<std::vector<std::int32_t>> _bins;
  std::vector<std::int64_t> _stamp;
  std::int64_t _current = 0;
};

double draw(Random& rng, const SizeSpec& z, SizeLaw law) {
  if (z.spread == 0) return z.mean;
  if (law == SizeLaw::uniform) return rng.uniform(z.mean - z.spread, z.mean + z.spread);
  double v;
  do v = rng.normal();
  while (std::abs(v) > 2.0);
  return z.mean + z.spread * v;
}

// Half extents of the axis-aligned bounding box of a box.
void box_extent(const double* b, double h[3]) {
  for (int k = 0; k < 3; ++k)
    h[k] = std::abs(b[3 + 3 * k]) * b[12] + std::abs(b[4 + 3 * k]) * b[13] +
           std::abs(b[5 + 3 * k]) * b[14];
}

double max_diagonal(const RidgeSpec& s) {
  const auto& b = s.blocks;
  return std::sqrt(std::pow(b.length.max(b.law), 2) + std::pow(b.width.max(b.law), 2) +
                   std::pow(b.thickness.max(b.law), 2));
}

} // namespace

Basin3D place_basin(const RidgeSpec& s) {
  validate(s);
  Basin3D basin;
  basin.rubble_volume = s.basin_length * s.basin_width * s.basin_depth;
  const double tol = s.tolerance, diag = max_diagonal(s);
  const double lo[3] = {0, 0, -s.basin_depth}, hi[3] = {s.basin_length, s.basin_width, 0};
  Grid3 grid(lo, hi, diag);
  Random rng(s.seed);
  std::vector<std::int32_t> near;
  std::int32_t failures = 0;
  const auto& bs = s.blocks;
  auto done = [&] {
    if (s.count > 0) return basin.num_blocks() >= s.count;
    return 1.0 - basin.block_volume / basin.rubble_volume <= *s.porosity;
  };
  while (!done() && failures < s.max_failures && basin.num_blocks() < s.max_blocks) {
    ++basin.attempts;
    const double l = draw(rng, bs.length, bs.law), w = draw(rng, bs.width, bs.law),
                 t = draw(rng, bs.thickness, bs.law);
    const double yaw = rng.uniform(0, std::numbers::pi);
    const double sp = bs.orientation_spread * deg;
    const double pitch = sp > 0 ? rng.uniform(-sp, sp) : 0.0,
                 roll = sp > 0 ? rng.uniform(-sp, sp) : 0.0;
    const double u[3] = {rng.uniform(), rng.uniform(), rng.uniform()};
    // R = Rz(yaw) Ry(pitch) Rx(roll); its columns are the block's axes.
    const double cz = std::cos(yaw), sz = std::sin(yaw), cy = std::cos(pitch), sy = std::sin(pitch),
                 cx = std::cos(roll), sx = std::sin(roll);
    double b[stride] = {0,
                        0,
                        0,
                        cz * cy,
                        cz * sy * sx - sz * cx,
                        cz * sy * cx + sz * sx,
                        sz * cy,
                        sz * sy * sx + cz * cx,
                        sz * sy * cx - cz * sx,
                        -sy,
                        cy * sx,
                        cy * cx,
                        0.5 * l,
                        0.5 * w,
                        0.5 * t};
    double h[3];
    box_extent(b, h);
    bool fits = true;
    for (int k = 0; k < 3; ++k) {
      const double a = lo[k] + h[k] + tol, z = hi[k] - h[k] - tol;
      if (a > z) fits = false;
      b[k] = a + u[k] * (z - a);
    }
    if (fits) {
      const double qlo[3] = {b[0] - h[0] - tol, b[1] - h[1] - tol, b[2] - h[2] - tol};
      const double qhi[3] = {b[0] + h[0] + tol, b[1] + h[1] + tol, b[2] + h[2] + tol};
      grid.query(qlo, qhi, near);
      for (auto j : near)
        if (box_separation(b, basin.boxes.data() + stride * j) < tol) {
          fits = false;
          break;
        }
      if (fits) {
        const auto id = basin.num_blocks();
        basin.boxes.insert(basin.boxes.end(), b, b + stride);
        basin.block_volume += l * w * t;
        grid.insert(id, qlo, qhi);
        failures = 0;
        continue;
      }
    }
    ++failures;
  }
  basin.porosity = 1.0 - basin.block_volume / basin.rubble_volume;
  if (s.count > 0 && basin.num_blocks() < s.count)
    throw InputError(cat(s.source, ": key 'basin.count' = ", s.count,
                         ": random sequential placement jammed after ", basin.num_blocks(),
                         " blocks (porosity ", fmt_g(basin.porosity, 4), ", ", s.max_failures,
                         " refusals in a row): lower basin.count, use smaller blocks or a larger "
                         "basin, or raise ridge.max_failures"));
  if (s.porosity && std::abs(basin.porosity - *s.porosity) > s.porosity_tolerance)
    throw InputError(cat(
        s.source, ": key 'ridge.porosity' = ", *s.porosity,
        ": random sequential placement cannot reach this target with these blocks: it reached "
        "porosity ",
        fmt_g(basin.porosity, 4), " with ", basin.num_blocks(), " blocks (allowed: ", *s.porosity,
        " +- ", s.porosity_tolerance, ")",
        basin.porosity > *s.porosity
            ? ". Random placement jams well above the porosity of real rubble (0.2 to 0.45): use "
              "a higher ridge.porosity, more ridge.max_failures or flatter blocks with a small "
              "blocks.orientation_spread; placement = \"settled\" (realistic packings) comes "
              "with the 3D DEM"
            : ". basin.count blocks fill the basin more densely than the target: lower "
              "basin.count or leave it 0 to stop at the target"));
  return basin;
}

double basin_min_gap(const Basin3D& basin, double near) {
  const std::int32_t n = basin.num_blocks();
  std::vector<std::array<double, 6>> box(n);
  for (std::int32_t i = 0; i < n; ++i) {
    const double* b = basin.boxes.data() + stride * i;
    double h[3];
    box_extent(b, h);
    box[i] = {b[0] - h[0], b[1] - h[1], b[2] - h[2], b[0] + h[0], b[1] + h[1], b[2] + h[2]};
  }
  std::vector<std::int32_t> order(n);
  for (std::int32_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](auto i, auto j) {
    return box[i][0] < box[j][0] || (box[i][0] == box[j][0] && i < j);
  });
  // Sweep along x: every pair whose bounding boxes come closer than `near`
  // (no grid, so this also checks the placement's broad phase).
  double gap = near;
  for (std::int32_t oi = 0; oi < n; ++oi) {
    const auto i = order[oi];
    for (std::int32_t oj = oi + 1; oj < n && box[order[oj]][0] - box[i][3] < near; ++oj) {
      const auto j = order[oj];
      if (box[j][1] - box[i][4] >= near || box[i][1] - box[j][4] >= near ||
          box[j][2] - box[i][5] >= near || box[i][2] - box[j][5] >= near)
        continue;
      gap = std::min(
          gap, box_separation(basin.boxes.data() + stride * i, basin.boxes.data() + stride * j));
    }
  }
  return gap;
}

namespace detail {

MeshedGroups mesh_basin(const Basin3D& basin, const RidgeSpec& s,
                        const std::filesystem::path& out) {
  GmshSession session;
  MeshedGroups groups;
  gmsh::model::add("basin3d");
  std::vector<int> top;
  // One volume from 8 corners: corner k has local signs (bit 0: x, 1: y, 2: z);
  // faces listed counter-clockwise seen from outside.
  auto cuboid = [&](const double corners[8][3], int* top_face) {
    int pt[8];
    for (int k = 0; k < 8; ++k)
      pt[k] = gmsh::model::geo::addPoint(corners[k][0], corners[k][1], corners[k][2]);
    static constexpr int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                        {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    int line[8][8];
    for (auto& row : line)
      for (auto& v : row) v = 0;
    int surf[6];
    for (int f = 0; f < 6; ++f) {
      std::vector<int> loop;
      for (int e = 0; e < 4; ++e) {
        const int a = faces[f][e], b = faces[f][(e + 1) % 4];
        const int lo = std::min(a, b), hi = std::max(a, b);
        if (!line[lo][hi]) line[lo][hi] = gmsh::model::geo::addLine(pt[lo], pt[hi]);
        loop.push_back(a < b ? line[lo][hi] : -line[lo][hi]);
      }
      surf[f] = gmsh::model::geo::addPlaneSurface({gmsh::model::geo::addCurveLoop(loop)});
    }
    if (top_face) *top_face = surf[1];
    const int shell = gmsh::model::geo::addSurfaceLoop({surf, surf + 6});
    return gmsh::model::geo::addVolume({shell});
  };
  gmsh_call("build the blocks", [&] {
    for (std::int32_t i = 0; i < basin.num_blocks(); ++i) {
      const double* b = basin.boxes.data() + stride * i;
      double corners[8][3];
      for (int k = 0; k < 8; ++k) {
        const double l[3] = {(k & 1 ? 1 : -1) * b[12], (k & 2 ? 1 : -1) * b[13],
                             (k & 4 ? 1 : -1) * b[14]};
        for (int m = 0; m < 3; ++m)
          corners[k][m] = b[m] + b[3 + 3 * m] * l[0] + b[4 + 3 * m] * l[1] + b[5 + 3 * m] * l[2];
      }
      groups.body_tags.push_back(cuboid(corners, nullptr));
    }
    if (s.sheet_thickness > 0) {
      double corners[8][3];
      for (int k = 0; k < 8; ++k) {
        corners[k][0] = k & 1 ? s.basin_length : 0.0;
        corners[k][1] = k & 2 ? s.basin_width : 0.0;
        corners[k][2] = k & 4 ? s.sheet_thickness : 0.0;
      }
      int t = 0;
      groups.body_tags.push_back(cuboid(corners, &t));
      top.push_back(t);
    }
    gmsh::model::geo::synchronize();
  });
  gmsh_call("name the groups", [&] {
    const auto nb = static_cast<std::size_t>(basin.num_blocks());
    const int ice =
        gmsh::model::addPhysicalGroup(3, {groups.body_tags.begin(), groups.body_tags.begin() + nb});
    gmsh::model::setPhysicalName(3, ice, "block:ice");
    if (s.sheet_thickness > 0) {
      const int sheet = gmsh::model::addPhysicalGroup(3, {groups.body_tags.back()});
      gmsh::model::setPhysicalName(3, sheet, "block:sheet");
      const int t = gmsh::model::addPhysicalGroup(2, top);
      gmsh::model::setPhysicalName(2, t, "boundary:top");
    }
  });
  gmsh::option::setNumber("Mesh.MeshSizeMax", s.element_size);
  gmsh::option::setNumber("Mesh.MeshSizeMin", 0);
  gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
  gmsh::option::setNumber("Mesh.ElementOrder", 1);
  gmsh_call("mesh the basin", [&] { gmsh::model::mesh::generate(3); });
  write_msh(out);
  return groups;
}

} // namespace detail
} // namespace rubble::meshing
