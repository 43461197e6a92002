#include "rubble/mesh/quality.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace rubble::mesh {
namespace {

Eigen::Vector3d pt(const Mesh& m, std::int32_t node) {
  const auto x = m.x();
  return {x[3 * node], x[3 * node + 1], x[3 * node + 2]};
}

std::string corners(const Mesh& m, std::int32_t cell) {
  std::string s;
  const auto c = m.cells().links(cell);
  for (int i = 0; i < num_corners(m.cell_type()); ++i) {
    const auto p = pt(m, c[i]);
    s += cat(i ? " " : "", "(", p[0], ", ", p[1], m.gdim() == 3 ? cat(", ", p[2]) : "", ")");
  }
  return s;
}

} // namespace

double cell_measure(const Mesh& mesh, std::int32_t cell) {
  const auto c = mesh.cells().links(cell);
  const auto p0 = pt(mesh, c[0]), p1 = pt(mesh, c[1]), p2 = pt(mesh, c[2]);
  if (mesh.cell_type() == CellType::tet4)
    return (p1 - p0).dot((p2 - p0).cross(pt(mesh, c[3]) - p0)) / 6.0;
  return 0.5 * ((p1 - p0).x() * (p2 - p0).y() - (p2 - p0).x() * (p1 - p0).y());
}

std::pair<double, double> cell_quality(const Mesh& mesh, std::int32_t cell) {
  const auto c = mesh.cells().links(cell);
  constexpr double deg = 180.0 / std::numbers::pi;
  if (mesh.cell_type() != CellType::tet4) {
    const Eigen::Vector3d p[3] = {pt(mesh, c[0]), pt(mesh, c[1]), pt(mesh, c[2])};
    const double a = (p[1] - p[2]).norm(), b = (p[2] - p[0]).norm(), d = (p[0] - p[1]).norm();
    double min_angle = std::numeric_limits<double>::max();
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d u = p[(i + 1) % 3] - p[i], v = p[(i + 2) % 3] - p[i];
      const double cosang = std::clamp(u.dot(v) / (u.norm() * v.norm()), -1.0, 1.0);
      min_angle = std::min(min_angle, std::acos(cosang) * deg);
    }
    const double area = std::abs(cell_measure(mesh, cell));
    if (area <= 0) return {0.0, std::numeric_limits<double>::infinity()};
    const double s = 0.5 * (a + b + d);
    const double r = area / s, R = a * b * d / (4 * area);
    return {min_angle, R / (2 * r)};
  }
  const Eigen::Vector3d p[4] = {pt(mesh, c[0]), pt(mesh, c[1]), pt(mesh, c[2]), pt(mesh, c[3])};
  const double vol = std::abs(cell_measure(mesh, cell));
  if (vol <= 0) return {0.0, std::numeric_limits<double>::infinity()};
  // Face normals (outward up to sign) for dihedral angles and the inradius.
  static constexpr int faces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  Eigen::Vector3d n[4];
  double area_sum = 0;
  for (int f = 0; f < 4; ++f) {
    n[f] = (p[faces[f][1]] - p[faces[f][0]]).cross(p[faces[f][2]] - p[faces[f][0]]);
    area_sum += 0.5 * n[f].norm();
    n[f].normalize();
  }
  double min_dihedral = std::numeric_limits<double>::max();
  for (int f = 0; f < 4; ++f)
    for (int g = f + 1; g < 4; ++g) {
      const double cosang = std::clamp(-n[f].dot(n[g]), -1.0, 1.0);
      min_dihedral = std::min(min_dihedral, std::acos(cosang) * deg);
    }
  const double r = 3 * vol / area_sum;
  // Circumcentre: solve 2 (p_i - p_0) . c = |p_i|^2 - |p_0|^2.
  Eigen::Matrix3d A;
  Eigen::Vector3d rhs;
  for (int i = 1; i < 4; ++i) {
    A.row(i - 1) = 2 * (p[i] - p[0]).transpose();
    rhs[i - 1] = p[i].squaredNorm() - p[0].squaredNorm();
  }
  const Eigen::Vector3d cc = A.partialPivLu().solve(rhs);
  const double R = (cc - p[0]).norm();
  return {min_dihedral, R / (3 * r)};
}

QualityStats quality(const Mesh& mesh) {
  QualityStats q;
  q.min_angle_deg = std::numeric_limits<double>::max();
  q.min_edge = std::numeric_limits<double>::max();
  const auto x = mesh.x();
  for (int k = 0; k < 3; ++k) {
    q.box_min[k] = std::numeric_limits<double>::max();
    q.box_max[k] = std::numeric_limits<double>::lowest();
  }
  for (std::int32_t n = 0; n < mesh.num_nodes(); ++n)
    for (int k = 0; k < 3; ++k) {
      q.box_min[k] = std::min(q.box_min[k], x[3 * n + k]);
      q.box_max[k] = std::max(q.box_max[k], x[3 * n + k]);
    }
  const int nc = num_corners(mesh.cell_type());
  for (std::int32_t c = 0; c < mesh.num_cells(); ++c) {
    const auto [angle, aspect] = cell_quality(mesh, c);
    if (angle < q.min_angle_deg) q.min_angle_deg = angle, q.min_angle_cell = c;
    if (aspect > q.max_aspect) q.max_aspect = aspect, q.max_aspect_cell = c;
    q.mean_aspect += aspect;
    q.total_measure += cell_measure(mesh, c);
    const auto cn = mesh.cells().links(c);
    for (int i = 0; i < nc; ++i)
      for (int j = i + 1; j < nc; ++j) {
        const double l = (pt(mesh, cn[i]) - pt(mesh, cn[j])).norm();
        q.min_edge = std::min(q.min_edge, l);
        q.max_edge = std::max(q.max_edge, l);
      }
  }
  if (mesh.num_cells() > 0)
    q.mean_aspect /= mesh.num_cells();
  else
    q.min_angle_deg = q.min_edge = 0;
  return q;
}

void check_cells(const Mesh& mesh, const std::string& where) {
  std::string problems;
  int count = 0;
  for (std::int32_t c = 0; c < mesh.num_cells(); ++c) {
    const auto cn = mesh.cells().links(c);
    double l = 0;
    for (int i = 0; i < num_corners(mesh.cell_type()); ++i)
      for (int j = i + 1; j < num_corners(mesh.cell_type()); ++j)
        l = std::max(l, (pt(mesh, cn[i]) - pt(mesh, cn[j])).norm());
    const double m = cell_measure(mesh, c);
    const double tol = 1e-10 * std::pow(l, mesh.gdim());
    if (m > tol) continue;
    if (++count <= 10)
      problems += cat("\n  cell ", c, " (body ", mesh.cell_body()[c], ", ",
                      m < -tol ? "inverted" : "degenerate", ", ",
                      mesh.gdim() == 2 ? "area " : "volume ", m, ") at ", corners(mesh, c));
  }
  if (count > 0)
    throw InputError(cat(where, ": ", count, " inverted or degenerate cell", count > 1 ? "s" : "",
                         ":", problems, count > 10 ? "\n  ..." : ""));
}

void check_bond_facets(const Mesh& mesh, double tolerance, const std::string& where) {
  const auto& b = mesh.bonds();
  const auto n = static_cast<std::size_t>(num_facet_nodes(mesh.cell_type()));
  const auto nn = mesh.num_nodes();
  if (b.nodes_a.size() != n * b.size() || b.nodes_b.size() != n * b.size())
    throw InputError(cat(where, ": the bond facets list ", b.nodes_a.size(), " and ",
                         b.nodes_b.size(), " nodes for ", b.size(), " facets of ", n, " nodes"));
  for (std::size_t f = 0; f < b.size(); ++f)
    for (std::size_t i = 0; i < n; ++i) {
      const auto a = b.nodes_a[f * n + i], c = b.nodes_b[f * n + i];
      if (a < 0 || a >= nn || c < 0 || c >= nn)
        throw InputError(cat(where, ": bond facet ", f, " between bodies ",
                             mesh.cell_body()[b.side_a[f].cell], " and ",
                             mesh.cell_body()[b.side_b[f].cell], ": its node pair ", i, " is (", a,
                             ", ", c, "), not two nodes of the mesh (", nn, " nodes)"));
      const double d = (pt(mesh, a) - pt(mesh, c)).norm();
      if (d > tolerance) {
        const auto pa = pt(mesh, a), pc = pt(mesh, c);
        throw InputError(cat(where, ": bond facet ", f, " between bodies ",
                             mesh.cell_body()[b.side_a[f].cell], " and ",
                             mesh.cell_body()[b.side_b[f].cell], ": nodes ", a, " (", pa[0], ", ",
                             pa[1], ", ", pa[2], ") and ", c, " (", pc[0], ", ", pc[1], ", ", pc[2],
                             ") are ", d, " m apart (tolerance ", tolerance, " m)"));
      }
    }
}

} // namespace rubble::mesh
