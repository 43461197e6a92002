// The CGAL checks of a 2D keel (the only translation unit that includes
// CGAL, to keep compile times down): overlaps from exact polygon
// intersections (Boolean_set_operations_2 on the exact-constructions kernel),
// touching from exact segment distances, contact lengths from edges that are
// collinear within the tolerance. The deposition (ridge2d.cpp) uses its own
// inlined kernels; this is the independent check of the result.
#include "meshing/ridge.h"

#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_with_holes_2.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace rubble::meshing {
namespace {

using Epeck = CGAL::Exact_predicates_exact_constructions_kernel;
using Epick = CGAL::Exact_predicates_inexact_constructions_kernel;

// Smallest width of a convex polygon (attained across one of its edges):
// the thickness of an overlap sliver, or the depth a corner has poked in.
double min_width(const std::vector<std::array<double, 2>>& p) {
  const std::size_t n = p.size();
  double w = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    const auto& a = p[i];
    const auto& b = p[(i + 1) % n];
    const double l = std::hypot(b[0] - a[0], b[1] - a[1]);
    if (l == 0) continue;
    double far = 0;
    for (const auto& q : p)
      far = std::max(far,
                     std::abs((b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0])) / l);
    w = std::min(w, far);
  }
  return std::isfinite(w) ? w : 0.0;
}

} // namespace

double contact_length(const double* a, const double* b, double tol) {
  double total = 0;
  for (int j = 0; j < 4; ++j) {
    const double* q0 = b + 2 * j;
    const double* q1 = b + 2 * ((j + 1) % 4);
    const double lb = std::hypot(q1[0] - q0[0], q1[1] - q0[1]);
    const double tx = (q1[0] - q0[0]) / lb, ty = (q1[1] - q0[1]) / lb;
    for (int i = 0; i < 4; ++i) {
      const double* p0 = a + 2 * i;
      const double* p1 = a + 2 * ((i + 1) % 4);
      const double s0 = (p0[0] - q0[0]) * tx + (p0[1] - q0[1]) * ty;
      const double s1 = (p1[0] - q0[0]) * tx + (p1[1] - q0[1]) * ty;
      if (s1 == s0) continue;
      const double lo = std::max(std::min(s0, s1), 0.0), hi = std::min(std::max(s0, s1), lb);
      if (hi - lo <= tol) continue;
      // Offsets of a's edge from b's line at both ends of the common interval.
      auto off = [&](double s) {
        const double t = (s - s0) / (s1 - s0);
        const double x = p0[0] + t * (p1[0] - p0[0]) - q0[0],
                     y = p0[1] + t * (p1[1] - p0[1]) - q0[1];
        return std::abs(x * ty - y * tx);
      };
      if (off(lo) <= tol && off(hi) <= tol) total += hi - lo;
    }
  }
  return total;
}

KeelCheck check_keel(const Keel2D& keel, const RidgeSpec& spec) {
  const double tol = spec.tolerance;
  const std::int32_t nb = keel.num_blocks();
  const std::int32_t n = nb + static_cast<std::int32_t>(keel.layer.size() / 8);
  auto corners = [&](std::int32_t i) {
    return i < nb ? keel.blocks.data() + 8 * i : keel.layer.data() + 8 * (i - nb);
  };
  std::vector<CGAL::Polygon_2<Epeck>> exact(n);
  std::vector<std::array<double, 4>> box(n);
  for (std::int32_t i = 0; i < n; ++i) {
    const double* p = corners(i);
    for (int k = 0; k < 4; ++k) exact[i].push_back(Epeck::Point_2(p[2 * k], p[2 * k + 1]));
    box[i] = {p[0], p[1], p[0], p[1]};
    for (int k = 1; k < 4; ++k) {
      box[i][0] = std::min(box[i][0], p[2 * k]), box[i][2] = std::max(box[i][2], p[2 * k]);
      box[i][1] = std::min(box[i][1], p[2 * k + 1]), box[i][3] = std::max(box[i][3], p[2 * k + 1]);
    }
  }
  // Candidate pairs by sweeping the boxes along x.
  std::vector<std::int32_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](auto i, auto j) {
    return box[i][0] < box[j][0] || (box[i][0] == box[j][0] && i < j);
  });
  KeelCheck out;
  out.touching.assign(n, 0);
  for (std::int32_t oi = 0; oi < n; ++oi) {
    const auto i = order[oi];
    for (std::int32_t oj = oi + 1; oj < n && box[order[oj]][0] <= box[i][2] + tol; ++oj) {
      const auto j = order[oj];
      if (box[j][1] > box[i][3] + tol || box[i][1] > box[j][3] + tol) continue;
      const auto a = std::min(i, j), b = std::max(i, j);
      // Overlap: the exact intersection of the interiors.
      std::vector<CGAL::Polygon_with_holes_2<Epeck>> common;
      CGAL::intersection(exact[a], exact[b], std::back_inserter(common));
      for (const auto& ph : common) {
        std::vector<std::array<double, 2>> v;
        for (auto it = ph.outer_boundary().vertices_begin();
             it != ph.outer_boundary().vertices_end(); ++it)
          v.push_back({CGAL::to_double(it->x()), CGAL::to_double(it->y())});
        const double d = min_width(v);
        if (d > out.max_overlap) out.max_overlap = d, out.overlap_a = a, out.overlap_b = b;
      }
      // Touching: the boundaries come within the tolerance.
      const double* pa = corners(a);
      const double* pb = corners(b);
      double d2 = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 4; ++k)
        for (int m = 0; m < 4; ++m) {
          const Epick::Segment_2 sa({pa[2 * k], pa[2 * k + 1]},
                                    {pa[2 * ((k + 1) % 4)], pa[2 * ((k + 1) % 4) + 1]});
          const Epick::Segment_2 sb({pb[2 * m], pb[2 * m + 1]},
                                    {pb[2 * ((m + 1) % 4)], pb[2 * ((m + 1) % 4) + 1]});
          d2 = std::min(d2, CGAL::to_double(CGAL::squared_distance(sa, sb)));
        }
      if (d2 > tol * tol) continue;
      ++out.touching[a], ++out.touching[b];
      const double len = contact_length(pa, pb, tol);
      if (len > tol)
        out.contacts.push_back({a, b, len});
      else
        ++out.point_contacts;
    }
  }
  std::sort(out.contacts.begin(), out.contacts.end(), [](const Contact2D& x, const Contact2D& y) {
    return x.a < y.a || (x.a == y.a && x.b < y.b);
  });
  return out;
}

} // namespace rubble::meshing

namespace rubble::meshing {

std::vector<std::uint8_t> attached_blocks(const Keel2D& keel, const KeelCheck& check,
                                          const RidgeSpec& spec) {
  const std::int32_t nb = keel.num_blocks();
  const auto nl = static_cast<std::int32_t>(keel.layer.size() / 8);
  // Bodies: blocks 0..nb-1, then the layer's sections; edges: contacts that
  // are freeze bonds (mesh_keel groups those at least min_bond_length long).
  std::vector<std::vector<std::int32_t>> near(static_cast<std::size_t>(nb + nl));
  for (const auto& c : check.contacts)
    if (c.length >= spec.min_bond_length) {
      near[c.a].push_back(c.b);
      near[c.b].push_back(c.a);
    }
  std::vector<std::uint8_t> reached(static_cast<std::size_t>(nb + nl), 0);
  std::vector<std::int32_t> queue;
  // ridge.anchor = "fixed": the indentor's section neither anchors nor
  // passes a chain on; marked reached so the search never enters it.
  const std::int32_t under = indentor_section(static_cast<std::size_t>(nl));
  const std::int32_t section = spec.anchor_fixed && under >= 0 ? nb + under : -1;
  for (std::int32_t k = 0; k < nl; ++k) {
    reached[nb + k] = 1;
    if (nb + k != section) queue.push_back(nb + k);
  }
  for (std::size_t q = 0; q < queue.size(); ++q)
    for (const std::int32_t o : near[queue[q]])
      if (!reached[o]) {
        reached[o] = 1;
        queue.push_back(o);
      }
  reached.resize(static_cast<std::size_t>(nb));
  return reached;
}

Keel2D keep_blocks(const Keel2D& keel, const std::vector<std::uint8_t>& keep) {
  Keel2D out = keel;
  out.blocks.clear();
  out.block_area = 0;
  for (std::int32_t i = 0; i < keel.num_blocks(); ++i) {
    if (!keep[i]) continue;
    const double* p = keel.blocks.data() + 8 * i;
    out.blocks.insert(out.blocks.end(), p, p + 8);
    double a = 0; // the shoelace area of the rectangle
    for (int k = 0; k < 4; ++k)
      a += p[2 * k] * p[2 * ((k + 1) % 4) + 1] - p[2 * ((k + 1) % 4)] * p[2 * k + 1];
    out.block_area += 0.5 * std::abs(a);
  }
  out.porosity = 1 - out.block_area / out.keel_area;
  return out;
}

} // namespace rubble::meshing
