#pragma once
// The largest natural frequency of a rigid block held by contact springs:
// the 3D DEM's step bound (docs/theory/boundaries3d.md#the-step-bound).
//
// A block's six degrees of freedom u = (translation, rotation) about its
// centre of mass meet the springs of its contacts. A contact c at the point
// x_c (r = x_c - centre) with normal n, normal stiffness k_n, tangential
// stiffness k_t and a patch of stiffness spread about x_c (its second
// moment over its stiffness, at most `spread2` [m^2]) has the stiffness
//   K_c = k_n J_n J_n^T + k_n spread2 [0 0; 0 (I - n n^T)]
//         + k_t (J_1 J_1^T + J_2 J_2^T),
// J_v = (v, r x v) the generalised direction of a force along v at x_c, t_1
// and t_2 orthonormal tangents. The patch term: for point springs k_u at
// r + e_u with sum k_u e_u = 0 (x_c the patch's centre), sum k_u J_u J_u^T
// = k_n J_n J_n^T + sum k_u [0 0; 0 (e_u x n)(e_u x n)^T] and (e x n)(e x
// n)^T <= |e|^2 (I - n n^T) for e in the patch's plane.
//
// Two blocks in contact: the pair's 12 x 12 stiffness [K_aa -K_ab; -K_ba
// K_bb] is at most twice its block diagonal in the Loewner order (the
// matrix with the off-diagonal blocks' signs flipped is congruent to it, so
// also positive semi-definite), so a contact with another free block counts
// twice on each side and one with a fixed or moving body (a plane, a
// prescribed platen) once. Then omega_max^2 of the whole pile is at most
// the largest over blocks of lambda_max(M^-1/2 K M^-1/2), K = sum_c w_c K_c
// and M = diag(m, m, m, I_world): the leapfrog's bound dt <= 2 / omega_max.
//
// Units: m, N/m, kg, kg m^2; frequencies rad/s. Pure and allocation-free.

#include <array>

namespace rubble::rigid {

/// The stiffness on one block's six degrees of freedom (translation, then
/// rotation, world components) [N/m, N, N m]: symmetric, row-major.
struct BlockStiffness {
  std::array<double, 36> k{};
  void clear() { k.fill(0); }
};

/// Adds the contact at r (from the block's centre [m]) with unit normal n,
/// normal and tangential stiffness k_n, k_t [N/m] and patch spread2 [m^2],
/// counted `weight` times (2 against another free block, 1 otherwise). A
/// zero n adds nothing.
void add_contact_stiffness(BlockStiffness& s, const std::array<double, 3>& r,
                           const std::array<double, 3>& n, double k_n, double k_t, double spread2,
                           double weight);

/// lambda_max(M^-1/2 K M^-1/2) [rad^2/s^2] of a block of mass m [kg],
/// principal moments (I1, I2, I3) [kg m^2] and orientation q (unit
/// quaternion w x y z, body to world).
double largest_frequency2(const BlockStiffness& s, double mass,
                          const std::array<double, 3>& inertia, const std::array<double, 4>& q);

/// A cheap upper bound of largest_frequency2 (the largest row sum of
/// |M^-1/2 K M^-1/2|, Gershgorin): blocks whose bound is below a frequency
/// already found need no eigenvalues.
double frequency2_bound(const BlockStiffness& s, double mass, const std::array<double, 3>& inertia,
                        const std::array<double, 4>& q);

} // namespace rubble::rigid
