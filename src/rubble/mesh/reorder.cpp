#include "rubble/mesh/reorder.h"

#include "rubble/common/format.h"
#include "rubble/common/random.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <tuple>
#include <utility>

namespace rubble::mesh {

// The classic construction: at each level from the top, the quadrant of the
// point gives two bits of the index (quadrants 0..3 visited (0,0), (0,1),
// (1,1), (1,0)), then the point is rotated/flipped into the frame of that
// quadrant's sub-curve, whose entry and exit differ from the parent's.
std::uint64_t hilbert_index(std::uint32_t x, std::uint32_t y, int order) {
  if (order < 1 || order > 16) throw std::invalid_argument("hilbert_index: order not in 1..16");
  const std::uint32_t n = 1u << order;
  if (x >= n || y >= n) throw std::invalid_argument("hilbert_index: point outside the grid");
  std::uint64_t d = 0;
  for (std::uint32_t s = n >> 1; s > 0; s >>= 1) {
    const std::uint32_t rx = (x & s) ? 1 : 0;
    const std::uint32_t ry = (y & s) ? 1 : 0;
    d += static_cast<std::uint64_t>(s) * s * ((3 * rx) ^ ry);
    // Into the sub-square's frame: the lower quadrants are transposed, the
    // lower right one also flipped (only the bits below s matter from here).
    if (ry == 0) {
      if (rx == 1) {
        x = s - 1 - (x & (s - 1));
        y = s - 1 - (y & (s - 1));
      }
      std::swap(x, y);
    }
  }
  return d;
}

std::array<std::uint32_t, 2> hilbert_point(std::uint64_t d, int order) {
  if (order < 1 || order > 16) throw std::invalid_argument("hilbert_point: order not in 1..16");
  const std::uint32_t n = 1u << order;
  if (d >= static_cast<std::uint64_t>(n) * n)
    throw std::invalid_argument("hilbert_point: index beyond the curve");
  std::uint32_t x = 0, y = 0;
  std::uint64_t t = d;
  // From the bottom level up: undo the frame change of each level, then
  // place the point in its quadrant.
  for (std::uint32_t s = 1; s < n; s <<= 1) {
    const std::uint32_t rx = static_cast<std::uint32_t>(1 & (t / 2));
    const std::uint32_t ry = static_cast<std::uint32_t>(1 & (t ^ rx));
    if (ry == 0) {
      if (rx == 1) {
        x = s - 1 - x;
        y = s - 1 - y;
      }
      std::swap(x, y);
    }
    x += s * rx;
    y += s * ry;
    t /= 4;
  }
  return {x, y};
}

namespace {
// Spreads the low 21 bits of v so that bit i lands on bit 3i.
std::uint64_t spread3(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}
} // namespace

std::uint64_t morton_index(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  constexpr std::uint32_t n = 1u << 21;
  if (x >= n || y >= n || z >= n) throw std::invalid_argument("morton_index: point outside grid");
  return spread3(x) | spread3(y) << 1 | spread3(z) << 2;
}

Permutation Permutation::from_new_to_old(std::vector<std::int32_t> new_to_old) {
  Permutation p;
  p.old_to_new.assign(new_to_old.size(), -1);
  const auto n = static_cast<std::int32_t>(new_to_old.size());
  for (std::int32_t i = 0; i < n; ++i) {
    const std::int32_t o = new_to_old[i];
    if (o < 0 || o >= n || p.old_to_new[o] >= 0)
      throw std::invalid_argument(cat("Permutation: entry ", i, " (", o,
                                      ") repeats or is out of "
                                      "range: not a bijection of 0..",
                                      n - 1));
    p.old_to_new[o] = i;
  }
  p.new_to_old = std::move(new_to_old);
  return p;
}

bool Permutation::is_identity() const {
  for (std::size_t i = 0; i < new_to_old.size(); ++i)
    if (new_to_old[i] != static_cast<std::int32_t>(i)) return false;
  return true;
}

namespace {

// Nodes numbered by first appearance in the given cell order, unused nodes
// last in their old order.
std::vector<std::int32_t> nodes_by_first_use(const Mesh& m,
                                             const std::vector<std::int32_t>& cell_new_to_old) {
  const auto nn = static_cast<std::size_t>(m.num_nodes());
  std::vector<char> seen(nn, 0);
  std::vector<std::int32_t> order;
  order.reserve(nn);
  for (const auto c : cell_new_to_old)
    for (const auto n : m.cells().links(c))
      if (!seen[n]) {
        seen[n] = 1;
        order.push_back(n);
      }
  for (std::size_t n = 0; n < nn; ++n)
    if (!seen[n]) order.push_back(static_cast<std::int32_t>(n));
  return order;
}

} // namespace

MeshOrder hilbert_order(const Mesh& m) {
  const std::int32_t nc = m.num_cells();
  const int gdim = m.gdim();
  const int corners = num_corners(m.cell_type());
  const auto X = m.x();

  // Bounding box of the nodes and one scale for all axes (square key cells).
  std::array<double, 3> lo{0, 0, 0}, hi{0, 0, 0};
  for (int d = 0; d < 3; ++d) {
    lo[d] = std::numeric_limits<double>::infinity();
    hi[d] = -lo[d];
  }
  for (std::int32_t n = 0; n < m.num_nodes(); ++n)
    for (int d = 0; d < gdim; ++d) {
      lo[d] = std::min(lo[d], X[3 * n + d]);
      hi[d] = std::max(hi[d], X[3 * n + d]);
    }
  double extent = 0;
  for (int d = 0; d < gdim; ++d) extent = std::max(extent, hi[d] - lo[d]);
  if (!std::isfinite(extent))
    throw std::invalid_argument("hilbert_order: node coordinates are not finite");
  const int bits = gdim == 2 ? 16 : 21;
  const double cells_per_axis = static_cast<double>(1u << bits);
  const double scale = extent > 0 ? cells_per_axis / extent : 0.0;
  auto key = [&](const std::array<double, 3>& p) {
    std::array<std::uint32_t, 3> q{0, 0, 0};
    for (int d = 0; d < gdim; ++d) {
      const double t = std::floor((p[d] - lo[d]) * scale);
      q[d] = static_cast<std::uint32_t>(std::clamp(t, 0.0, cells_per_axis - 1));
    }
    return gdim == 2 ? hilbert_index(q[0], q[1], bits) : morton_index(q[0], q[1], q[2]);
  };

  // Cell centroids (of the corners, in the cell's own order) and body
  // centres (of the box of the body's nodes): both independent of the
  // numbering, which makes the order a function of the geometry (ties
  // aside) and reordering idempotent. (A mean over the body's cells would
  // change in the last bit with the order of the sum, and a centre on a key
  // cell boundary would then change its key.)
  const auto nb = static_cast<std::size_t>(m.num_bodies());
  std::vector<std::array<double, 3>> body_lo(nb), body_hi(nb);
  for (auto& p : body_lo) p.fill(std::numeric_limits<double>::infinity());
  for (auto& p : body_hi) p.fill(-std::numeric_limits<double>::infinity());
  std::vector<char> body_used(nb, 0);
  std::vector<std::uint64_t> cell_key(static_cast<std::size_t>(nc));
  const auto cb = m.cell_body();
  for (std::int32_t c = 0; c < nc; ++c) {
    std::array<double, 3> p{0, 0, 0};
    const auto cn = m.cells().links(c);
    for (int i = 0; i < corners; ++i)
      for (int d = 0; d < 3; ++d) p[d] += X[3 * cn[i] + d];
    for (int d = 0; d < 3; ++d) p[d] /= corners;
    cell_key[c] = key(p);
    auto& blo = body_lo[cb[c]];
    auto& bhi = body_hi[cb[c]];
    body_used[cb[c]] = 1;
    for (const auto n : cn)
      for (int d = 0; d < 3; ++d) {
        blo[d] = std::min(blo[d], X[3 * n + d]);
        bhi[d] = std::max(bhi[d], X[3 * n + d]);
      }
  }
  std::vector<std::uint64_t> body_key(nb, 0);
  for (std::size_t b = 0; b < nb; ++b) {
    if (!body_used[b]) continue;
    std::array<double, 3> p{};
    for (int d = 0; d < 3; ++d) p[d] = 0.5 * (body_lo[b][d] + body_hi[b][d]);
    body_key[b] = key(p);
  }

  // Sorted as contiguous records (no indirection in the comparisons).
  struct Entry {
    std::uint64_t body_key;
    std::int32_t body;
    std::int32_t cell;
    std::uint64_t cell_key;
  };
  std::vector<Entry> entries(static_cast<std::size_t>(nc));
  for (std::int32_t c = 0; c < nc; ++c) entries[c] = {body_key[cb[c]], cb[c], c, cell_key[c]};
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return std::tie(a.body_key, a.body, a.cell_key, a.cell) <
           std::tie(b.body_key, b.body, b.cell_key, b.cell);
  });
  std::vector<std::int32_t> cells(static_cast<std::size_t>(nc));
  for (std::int32_t i = 0; i < nc; ++i) cells[i] = entries[i].cell;
  MeshOrder o;
  o.nodes = Permutation::from_new_to_old(nodes_by_first_use(m, cells));
  o.cells = Permutation::from_new_to_old(std::move(cells));
  return o;
}

MeshOrder random_order(const Mesh& m, std::uint64_t seed) {
  Random rng(seed);
  auto shuffled = [&](std::int32_t n) {
    std::vector<std::int32_t> p(static_cast<std::size_t>(n));
    std::iota(p.begin(), p.end(), 0);
    // Fisher-Yates with rubble::Random, so the result is the same on every
    // standard library.
    for (std::int32_t i = n - 1; i > 0; --i)
      std::swap(p[i], p[rng.index(static_cast<std::uint64_t>(i) + 1)]);
    return Permutation::from_new_to_old(std::move(p));
  };
  MeshOrder o;
  o.cells = shuffled(m.num_cells());
  o.nodes = shuffled(m.num_nodes());
  return o;
}

Mesh permute(const Mesh& m, const MeshOrder& order) {
  const auto& pn = order.nodes;
  const auto& pc = order.cells;
  if (pn.new_to_old.size() != static_cast<std::size_t>(m.num_nodes()) ||
      pn.old_to_new.size() != pn.new_to_old.size() ||
      pc.new_to_old.size() != static_cast<std::size_t>(m.num_cells()) ||
      pc.old_to_new.size() != pc.new_to_old.size())
    throw std::invalid_argument(cat("permute: the order is for ", pn.new_to_old.size(),
                                    " nodes and ", pc.new_to_old.size(), " cells, the mesh has ",
                                    m.num_nodes(), " and ", m.num_cells()));
  const auto X = m.x();
  std::vector<double> x(X.size());
  for (std::size_t i = 0; i < pn.new_to_old.size(); ++i)
    std::copy_n(X.begin() + 3 * static_cast<std::ptrdiff_t>(pn.new_to_old[i]), 3,
                x.begin() + 3 * static_cast<std::ptrdiff_t>(i));

  const auto& old_cells = m.cells();
  std::vector<std::int32_t> data;
  data.reserve(old_cells.array().size());
  std::vector<std::int32_t> offsets{0};
  offsets.reserve(pc.new_to_old.size() + 1);
  std::vector<std::int32_t> cell_body(pc.new_to_old.size());
  for (std::size_t i = 0; i < pc.new_to_old.size(); ++i) {
    const std::int32_t c = pc.new_to_old[i];
    for (const auto n : old_cells.links(c)) data.push_back(pn.old_to_new[n]);
    offsets.push_back(static_cast<std::int32_t>(data.size()));
    cell_body[i] = m.cell_body()[c];
  }

  Mesh out(m.gdim(), m.cell_type(), std::move(x),
           graph::AdjacencyList<std::int32_t>(std::move(data), std::move(offsets)),
           std::move(cell_body), {m.body_material().begin(), m.body_material().end()},
           m.material_names());
  auto facet = [&](CellFacet f) { return CellFacet{pc.old_to_new[f.cell], f.local}; };
  out.boundaries() = m.boundaries();
  for (auto& g : out.boundaries())
    for (auto& f : g.facets) f = facet(f);
  auto& b = out.bonds();
  b = m.bonds();
  for (auto& f : b.side_a) f = facet(f);
  for (auto& f : b.side_b) f = facet(f);
  for (auto& n : b.nodes_a) n = pn.old_to_new[n];
  for (auto& n : b.nodes_b) n = pn.old_to_new[n];
  out.interface_names() = m.interface_names();
  return out;
}

MeshOrder hilbert_reorder(Mesh& m) {
  auto o = hilbert_order(m);
  m = permute(m, o);
  return o;
}

double near_edge_fraction(const Mesh& m, std::int32_t window) {
  std::int64_t near = 0, count = 0;
  const auto& cells = m.cells();
  // Corners only: a tri6's mid-side nodes follow its corners in the file.
  const int corners = m.cell_type() == CellType::tet4 ? 4 : 3;
  for (std::int32_t c = 0; c < cells.num_nodes(); ++c) {
    const auto cn = cells.links(c);
    for (int k = 0; k < corners; ++k) {
      const std::int64_t d = static_cast<std::int64_t>(cn[k]) - cn[(k + 1) % corners];
      near += (d < 0 ? -d : d) <= window;
      ++count;
    }
  }
  return count > 0 ? static_cast<double>(near) / static_cast<double>(count) : 1.0;
}

bool numbering_is_poor(const Mesh& m) {
  return near_edge_fraction(m) < poor_numbering_below;
}

} // namespace rubble::mesh
