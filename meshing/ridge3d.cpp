// The 3D basin: random sequential placement of cuboid blocks under an ice
// sheet, and one tetrahedral mesh per block (gmsh meshes each block's box in
// its own model, rubble turns and moves it into place and assembles the
// basin as discrete entities, so the mesh depends only on our numbers).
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
#include <map>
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

namespace {

// The tet mesh of one axis-aligned box centred at the origin: nodes (3 per
// node) and tetrahedra and top-face triangles as 0-based node indices.
struct BoxMesh {
  std::vector<double> x;
  std::vector<std::size_t> tets, top;
};

// Meshes a box of half sides h in a model of its own. gmsh 4.8's 3D Delaunay
// takes time quadratic in the number of volumes of a model (0.5 s for 125
// blocks, 8 s for 500), and HXT, which is linear, leaves flat tetrahedra on
// some boxes; one box at a time is linear and clean.
BoxMesh mesh_box(const std::array<double, 3>& h, double size) {
  gmsh::model::add("box");
  int pt[8];
  // The size at the corners: without it gmsh takes a fraction of the
  // model's (here: the box's) extent.
  for (int k = 0; k < 8; ++k)
    pt[k] = gmsh::model::geo::addPoint(k & 1 ? h[0] : -h[0], k & 2 ? h[1] : -h[1],
                                       k & 4 ? h[2] : -h[2], size);
  // Corner k has local signs (bit 0: x, 1: y, 2: z); faces counter-clockwise
  // seen from outside, the second one is the top (+z).
  static constexpr int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                      {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  int line[8][8] = {};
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
  gmsh::model::geo::addVolume({gmsh::model::geo::addSurfaceLoop({surf, surf + 6})});
  gmsh::model::geo::synchronize();
  gmsh::model::mesh::generate(3);
  BoxMesh m;
  std::vector<std::size_t> tags, etags, enodes;
  std::vector<double> param;
  gmsh::model::mesh::getNodes(tags, m.x, param, -1, -1, false, false);
  std::map<std::size_t, std::size_t> index;
  for (std::size_t i = 0; i < tags.size(); ++i) index[tags[i]] = i;
  gmsh::model::mesh::getElementsByType(4, etags, enodes);
  for (auto n : enodes) m.tets.push_back(index.at(n));
  // Fresh vectors: getElementsByType writes into non-empty ones as if they
  // were preallocated for it.
  std::vector<std::size_t> ttags, tnodes;
  gmsh::model::mesh::getElementsByType(2, ttags, tnodes, surf[1]);
  for (auto n : tnodes) m.top.push_back(index.at(n));
  gmsh::model::remove();
  return m;
}

} // namespace

MeshedGroups mesh_basin(const Basin3D& basin, const RidgeSpec& s,
                        const std::filesystem::path& out) {
  GmshSession session;
  MeshedGroups groups;
  gmsh::option::setNumber("Mesh.MeshSizeMax", s.element_size);
  gmsh::option::setNumber("Mesh.MeshSizeMin", 0);
  gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
  gmsh::option::setNumber("Mesh.ElementOrder", 1);
  // Blocks of equal sides share one mesh (fixed sizes: one gmsh run).
  std::map<std::array<double, 3>, BoxMesh> meshes;
  auto box_mesh = [&](const std::array<double, 3>& h) -> const BoxMesh& {
    auto it = meshes.find(h);
    if (it == meshes.end()) {
      BoxMesh m;
      gmsh_call("mesh a block", [&] { m = mesh_box(h, s.element_size); });
      it = meshes.emplace(h, std::move(m)).first;
    }
    return it->second;
  };
  const std::int32_t nb = basin.num_blocks();
  std::vector<const BoxMesh*> block_mesh(nb);
  for (std::int32_t i = 0; i < nb; ++i) {
    const double* b = basin.boxes.data() + stride * i;
    block_mesh[i] = &box_mesh({b[12], b[13], b[14]});
  }
  const std::array<double, 3> sheet_half = {0.5 * s.basin_length, 0.5 * s.basin_width,
                                            0.5 * s.sheet_thickness};
  const BoxMesh* sheet = s.sheet_thickness > 0 ? &box_mesh(sheet_half) : nullptr;

  // The basin: one discrete volume per block, its box mesh turned and moved
  // into place (corners exactly where the placement put them, up to
  // round-off), and the sheet with its top face as a discrete surface.
  gmsh::model::add("basin3d");
  std::size_t next_node = 1, next_element = 1;
  std::vector<std::size_t> ntags, etags, enodes;
  std::vector<double> coords;
  auto add_body = [&](int tag, const BoxMesh& m, const double* centre, const double* rot,
                      const std::vector<char>* on_top, int top_tag) {
    const std::size_t first = next_node, n = m.x.size() / 3;
    for (int pass = 0; pass < (on_top ? 2 : 1); ++pass) {
      // Nodes of the top face go to the surface entity, the rest to the volume.
      ntags.clear();
      coords.clear();
      for (std::size_t k = 0; k < n; ++k) {
        if (on_top && ((*on_top)[k] != 0) != (pass == 1)) continue;
        ntags.push_back(first + k);
        for (int r = 0; r < 3; ++r)
          coords.push_back(centre[r] + rot[3 * r] * m.x[3 * k] + rot[3 * r + 1] * m.x[3 * k + 1] +
                           rot[3 * r + 2] * m.x[3 * k + 2]);
      }
      gmsh::model::mesh::addNodes(pass == 1 ? 2 : 3, pass == 1 ? top_tag : tag, ntags, coords);
    }
    next_node += n;
    auto add = [&](int entity, int type, const std::vector<std::size_t>& nodes, int per) {
      etags.clear();
      enodes.clear();
      for (std::size_t e = 0; e < nodes.size() / per; ++e) etags.push_back(next_element++);
      for (auto k : nodes) enodes.push_back(first + k);
      gmsh::model::mesh::addElementsByType(entity, type, etags, enodes);
    };
    add(tag, 4, m.tets, 4);
    if (on_top) add(top_tag, 2, m.top, 3);
  };
  gmsh_call("assemble the basin", [&] {
    for (std::int32_t i = 0; i < nb; ++i) {
      const double* b = basin.boxes.data() + stride * i;
      const int tag = gmsh::model::addDiscreteEntity(3, i + 1);
      add_body(tag, *block_mesh[i], b, b + 3, nullptr, 0);
      groups.body_tags.push_back(tag);
    }
    if (sheet) {
      const int top = gmsh::model::addDiscreteEntity(2, 1);
      const int tag = gmsh::model::addDiscreteEntity(3, nb + 1, {top});
      std::vector<char> on_top(sheet->x.size() / 3, 0);
      for (auto k : sheet->top) on_top[k] = 1;
      const double centre[3] = {sheet_half[0], sheet_half[1], sheet_half[2]};
      const double identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
      add_body(tag, *sheet, centre, identity, &on_top, top);
      groups.body_tags.push_back(tag);
      const int g = gmsh::model::addPhysicalGroup(2, {top});
      gmsh::model::setPhysicalName(2, g, "boundary:top");
      const int v = gmsh::model::addPhysicalGroup(3, {tag});
      gmsh::model::setPhysicalName(3, v, "block:sheet");
    }
    const int ice =
        gmsh::model::addPhysicalGroup(3, {groups.body_tags.begin(), groups.body_tags.begin() + nb});
    gmsh::model::setPhysicalName(3, ice, "block:ice");
  });
  write_msh(out);
  return groups;
}

} // namespace detail
} // namespace rubble::meshing
