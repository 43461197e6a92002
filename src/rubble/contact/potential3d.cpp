// The pair reduction of the 3D potential contact (potential3d.h).

#include "rubble/contact/potential3d.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"

#include <cmath>
#include <cstddef>
#include <map>

namespace rubble::contact {

std::array<double, 4> tet_heights(std::span<const double, 12> tet) {
  using detail3d::cross;
  using detail3d::dot;
  double a1[3], a2[3], a3[3], b1[3], b2[3];
  for (int d = 0; d < 3; ++d) {
    a1[d] = tet[3 + d] - tet[d];
    a2[d] = tet[6 + d] - tet[d];
    a3[d] = tet[9 + d] - tet[d];
    b1[d] = tet[9 + d] - tet[3 + d];
    b2[d] = tet[6 + d] - tet[3 + d];
  }
  double nf[4][3];
  cross(b1, b2, nf[0]);
  cross(a2, a3, nf[1]);
  cross(a3, a1, nf[2]);
  cross(a1, a2, nf[3]);
  const double v6 = dot(a1, nf[1]);
  std::array<double, 4> h{};
  if (!(v6 > 0)) return h;
  for (int i = 0; i < 4; ++i) h[i] = v6 / std::sqrt(dot(nf[i], nf[i]));
  return h;
}

namespace {

/// Adds the units of contactor c's surface in target t's tetrahedra.
void one_ordering(const RigidMeshView& c, const RigidMeshView& t, bool c_is_a,
                  std::span<const double, 3> origin, double penalty, const double* ca,
                  const double* cb, BodyPairResult& r) {
  const std::size_t ntri = c.surface.size() / 3, ntet = t.tets.size() / 4;
  for (std::size_t i = 0; i < ntri; ++i) {
    double tri[9];
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d)
        tri[3 * k + d] = c.nodes[3 * static_cast<std::size_t>(c.surface[3 * i + k]) + d];
    for (std::size_t j = 0; j < ntet; ++j) {
      double tet[12];
      for (int k = 0; k < 4; ++k)
        for (int d = 0; d < 3; ++d)
          tet[3 * k + d] = t.nodes[3 * static_cast<std::size_t>(t.tets[4 * j + k]) + d];
      TriTetResult u;
      if (tri_tet(tri, tet, origin, penalty, u)) add_unit(r, u, c_is_a, ca, cb);
    }
  }
}

} // namespace

BodyPairResult body_pair_contact(const RigidMeshView& a, const RigidMeshView& b,
                                 std::span<const double, 3> origin, double penalty) {
  BodyPairResult r;
  one_ordering(a, b, true, origin, penalty, a.centre.data(), b.centre.data(), r);
  one_ordering(b, a, false, origin, penalty, a.centre.data(), b.centre.data(), r);
  finish(r, a.centre.data(), b.centre.data());
  return r;
}

namespace {

void gather_tri(const RigidMeshView& v, std::size_t i, double* tri) {
  for (int k = 0; k < 3; ++k)
    for (int d = 0; d < 3; ++d)
      tri[3 * k + d] = v.nodes[3 * static_cast<std::size_t>(v.surface[3 * i + k]) + d];
}

void gather_tet(const RigidMeshView& v, std::size_t j, double* tet) {
  for (int k = 0; k < 4; ++k)
    for (int d = 0; d < 3; ++d)
      tet[3 * k + d] = v.nodes[3 * static_cast<std::size_t>(v.tets[4 * j + k]) + d];
}

/// (x1 - x0) x (x2 - x0) of a triangle (9 coordinates) into n; its length.
double tri_normal(const double* tri, double* n) {
  double e1[3], e2[3];
  for (int d = 0; d < 3; ++d) {
    e1[d] = tri[3 + d] - tri[d];
    e2[d] = tri[6 + d] - tri[d];
  }
  detail3d::cross(e1, e2, n);
  return std::sqrt(detail3d::dot(n, n));
}

/// True when all the target's nodes lie more than cull_tolerance on one
/// side of the triangle's plane (a degenerate triangle: false).
bool plane_clears(const double* tri, const RigidMeshView& t) {
  using detail3d::dot;
  double n[3];
  const double len = tri_normal(tri, n);
  if (!(len > 0)) return false;
  const double tol = cull_tolerance * len;
  bool above = true, below = true;
  for (std::size_t i = 0; i < t.nodes.size() / 3 && (above || below); ++i) {
    const double r[3] = {t.nodes[3 * i] - tri[0], t.nodes[3 * i + 1] - tri[1],
                         t.nodes[3 * i + 2] - tri[2]};
    const double s = dot(r, n);
    above = above && s > tol;
    below = below && s < -tol;
  }
  return above || below;
}

/// Adds the listed units of contactor c's surface in target t's tetrahedra
/// (t_planes: t's face planes where t is convex, else empty).
void listed_units(const RigidMeshView& c, const RigidMeshView& t, std::span<const IndexPair> units,
                  std::span<const TetFrame> frames, std::span<const FacePlane> t_planes,
                  bool c_is_a, std::span<const double, 3> origin, double penalty, const double* ca,
                  const double* cb, BodyPairResult& r) {
  double tri[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  std::int32_t last = -1;
  bool skip = false;
  const bool small = t.nodes.size() / 3 <= small_target_nodes;
  for (const IndexPair& u : units) {
    if (u.first != last) {
      gather_tri(c, static_cast<std::size_t>(u.first), tri);
      last = u.first;
      skip = outside_a_face(t_planes, std::span<const double>(tri, 9)) ||
             (small && plane_clears(tri, t));
    }
    if (skip) continue;
    const auto j = static_cast<std::size_t>(u.second);
    TriTetResult res;
    bool hit;
    if (frames.empty()) {
      double tet[12];
      gather_tet(t, j, tet);
      hit = tri_tet(tri, tet, origin, penalty, res);
    } else {
      hit = tri_tet(tri, frames[j], origin, penalty, res);
    }
    if (hit) add_unit(r, res, c_is_a, ca, cb);
  }
}

} // namespace

BodyPairResult
body_pair_contact(const RigidMeshView& a, const RigidMeshView& b, std::span<const IndexPair> a_in_b,
                  std::span<const IndexPair> b_in_a, std::span<const double, 3> origin,
                  double penalty, std::span<const TetFrame> frames_a,
                  std::span<const TetFrame> frames_b, std::span<const FacePlane> planes_a,
                  std::span<const FacePlane> planes_b) {
  BodyPairResult r;
  const double *ca = a.centre.data(), *cb = b.centre.data();
  listed_units(a, b, a_in_b, frames_b, planes_b, true, origin, penalty, ca, cb, r);
  listed_units(b, a, b_in_a, frames_a, planes_a, false, origin, penalty, ca, cb, r);
  finish(r, ca, cb);
  return r;
}

namespace {

FacePlane plane_of(const RigidMeshView& v, std::size_t i, bool& ok) {
  using detail3d::dot;
  double tri[9];
  gather_tri(v, i, tri);
  double n[3];
  const double len = tri_normal(tri, n);
  ok = len > 0;
  FacePlane p{};
  if (!ok) return p;
  for (int d = 0; d < 3; ++d) p.n[d] = n[d] / len;
  p.offset = dot(p.n, tri);
  return p;
}

} // namespace

std::vector<int> convex_face_triangles(const RigidMeshView& v) {
  std::vector<int> tris;
  std::vector<FacePlane> kept;
  const std::size_t ns = v.surface.size() / 3, nn = v.nodes.size() / 3;
  for (std::size_t i = 0; i < ns; ++i) {
    bool ok = false;
    const FacePlane p = plane_of(v, i, ok);
    if (!ok) return {};
    for (std::size_t j = 0; j < nn; ++j)
      if (detail3d::dot(p.n, &v.nodes[3 * j]) - p.offset > cull_tolerance) return {};
    bool seen = false;
    for (const FacePlane& q : kept)
      seen = seen || (detail3d::dot(p.n, q.n) > 1 - 1e-12 &&
                      std::abs(p.offset - q.offset) <= cull_tolerance);
    if (!seen) {
      kept.push_back(p);
      tris.push_back(static_cast<int>(i));
    }
  }
  return tris;
}

void face_planes(const RigidMeshView& v, std::span<const int> triangles,
                 std::vector<FacePlane>& planes) {
  planes.resize(triangles.size());
  for (std::size_t k = 0; k < triangles.size(); ++k) {
    bool ok = false;
    planes[k] = plane_of(v, static_cast<std::size_t>(triangles[k]), ok);
  }
}

bool outside_a_face(std::span<const FacePlane> planes, std::span<const double> points) {
  const std::size_t np = points.size() / 3;
  for (const FacePlane& p : planes) {
    bool all = np > 0;
    for (std::size_t i = 0; i < np && all; ++i)
      all = detail3d::dot(p.n, &points[3 * i]) - p.offset > cull_tolerance;
    if (all) return true;
  }
  return false;
}

void tet_frames(const RigidMeshView& v, std::vector<TetFrame>& frames) {
  const std::size_t nt = v.tets.size() / 4;
  frames.resize(nt);
  for (std::size_t j = 0; j < nt; ++j) {
    double tet[12];
    gather_tet(v, j, tet);
    tet_frame(tet, frames[j]);
  }
}

BlockFaceScale block_face_scale(const RigidMeshView& v) {
  using detail3d::cross;
  using detail3d::dot;
  // Each surface triangle's tetrahedron: the one with its three nodes.
  std::map<std::array<int, 3>, std::size_t> tet_of_face;
  const std::size_t nt = v.tets.size() / 4, ns = v.surface.size() / 3;
  for (std::size_t j = 0; j < nt; ++j)
    for (int skip = 0; skip < 4; ++skip) {
      std::array<int, 3> key{};
      int m = 0;
      for (int k = 0; k < 4; ++k)
        if (k != skip) key[static_cast<std::size_t>(m++)] = v.tets[4 * j + k];
      std::sort(key.begin(), key.end());
      tet_of_face.emplace(key, j);
    }
  struct Face {
    double n[3];
    double area = 0, inv_h_area = 0;
    double moment[3] = {0, 0, 0}; // sum of area x centroid
  };
  std::vector<Face> faces;
  BlockFaceScale out;
  double area_sum = 0, h_area = 0;
  for (std::size_t i = 0; i < ns; ++i) {
    std::array<int, 3> key = {v.surface[3 * i], v.surface[3 * i + 1], v.surface[3 * i + 2]};
    std::sort(key.begin(), key.end());
    const auto it = tet_of_face.find(key);
    if (it == tet_of_face.end())
      throw InputError(cat("rigid body: surface triangle ", i, " (nodes ", key[0], ", ", key[1],
                           ", ", key[2], ") is no face of its tetrahedra"));
    double tri[9], tet[12];
    gather_tri(v, i, tri);
    gather_tet(v, it->second, tet);
    const double e1[3] = {tri[3] - tri[0], tri[4] - tri[1], tri[5] - tri[2]};
    const double e2[3] = {tri[6] - tri[0], tri[7] - tri[1], tri[8] - tri[2]};
    double nv[3];
    cross(e1, e2, nv);
    const double jac = std::sqrt(dot(nv, nv));
    if (!(jac > 0)) continue;
    const double area = 0.5 * jac;
    // The height of the tetrahedron over this triangle: its fourth vertex's
    // distance from the triangle's plane.
    double hmax = 0;
    for (int k = 0; k < 4; ++k) {
      const double r[3] = {tet[3 * k] - tri[0], tet[3 * k + 1] - tri[1], tet[3 * k + 2] - tri[2]};
      hmax = std::max(hmax, std::abs(dot(r, nv)) / jac);
    }
    if (!(hmax > 0)) continue;
    area_sum += area;
    h_area += hmax * area;
    const double n[3] = {nv[0] / jac, nv[1] / jac, nv[2] / jac};
    Face* f = nullptr;
    for (Face& g : faces)
      if (std::abs(g.n[0] - n[0]) <= 1e-9 && std::abs(g.n[1] - n[1]) <= 1e-9 &&
          std::abs(g.n[2] - n[2]) <= 1e-9)
        f = &g;
    if (f == nullptr) {
      faces.push_back(Face{{n[0], n[1], n[2]}});
      f = &faces.back();
    }
    f->area += area;
    f->inv_h_area += area / hmax;
    for (int d = 0; d < 3; ++d) f->moment[d] += area * (tri[d] + tri[3 + d] + tri[6 + d]) / 3;
  }
  out.faces = static_cast<int>(faces.size());
  // The largest face; ties to the first in surface order (deterministic).
  for (const Face& f : faces)
    if (f.area > out.largest_face_area * (1 + 1e-12)) {
      out.largest_face_area = f.area;
      out.face_inverse_height = f.inv_h_area / f.area;
      for (int d = 0; d < 3; ++d) {
        out.largest_face_normal[d] = f.n[d];
        out.largest_face_centroid[d] = f.moment[d] / f.area;
      }
    }
  out.mean_height = area_sum > 0 ? h_area / area_sum : 0.0;
  return out;
}

} // namespace rubble::contact
