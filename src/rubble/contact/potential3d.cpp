// The pair reduction of the 3D potential contact (potential3d.h).

#include "rubble/contact/potential3d.h"

#include <cstddef>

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

} // namespace rubble::contact
