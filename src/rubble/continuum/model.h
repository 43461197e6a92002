#pragma once
// Quasi-static plane-strain (or axisymmetric) finite elements with
// Mohr-Coulomb plasticity
// (continuum/mohr_coulomb.h), solved with PETSc's SNES (Newton with a line
// search, SNESNEWTONLS) on an assembled PETSc matrix (consistent tangent,
// direct LU: MUMPS when PETSc has it).
//
// Elements: tri6 (quadratic, isoparametric) with the 3-point Gauss rule
// (exact for the quadratic integrands of straight-sided elements), which
// does not lock under isochoric plastic flow in plane strain; tri3 (constant
// strain, 1 point) is kept for comparison: it locks (docs/continuum.md).
//
// The mesh's bodies own their nodes (mesh/Mesh.h); the continuum joins them:
// the paired nodes of every bond facet become one node, so a mesh of several
// blocks is one conforming continuum.
//
// Equilibrium: R(u) = f_int(u) - lambda_b f_load = 0 on the free dofs
// (f_load: body force and boundary tractions), with
// the prescribed dofs at lambda_d times their final values. The SNES
// function is F = R on the free dofs and F = d (u - u_prescribed) on the
// constrained ones (d: the mean diagonal of the elastic stiffness), its
// Jacobian the consistent tangent K = sum B^T C_ep B with the constrained
// rows replaced by d times the identity (PETSc MatZeroRows): the Newton
// step then carries the prescribed increment (the lifting) wherever the
// constrained dofs are off their targets. The line search (a SNES shell
// line search) halves the Newton step while ||F|| grows, at most 4 times;
// a stress update with no admissible state (a failed return mapping, a
// non-finite stress) is a domain error (SNESSetFunctionDomainError): the
// line search backs off from it, or the solve fails and the caller cuts
// the load step. The convergence test (SNES's is replaced) is
//
//   ||F||_2 <= tolerance * max(||lambda_b f_load||_2, ||r||_2)
//
// with r the reactions (f_int - f_ext on the constrained dofs): the residual
// relative to the external load, body force or support reactions, whichever
// is larger. At least one iteration is always made (unless F = 0 exactly).

#include "rubble/continuum/mohr_coulomb.h"
#include "rubble/mesh/Mesh.h"

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace rubble::continuum {

/// A boundary group with constrained displacement components.
struct BoundaryCondition {
  std::string group;  ///< mesh boundary group (boundary:NAME)
  bool fix_x = false; ///< u_x prescribed
  bool fix_y = false; ///< u_y prescribed
  /// Final prescribed value of each constrained component [m] (0 for a
  /// fixed or roller boundary); applied as lambda_d times this.
  double ux = 0, uy = 0;
  /// Traction on the group's facets (x, y) [Pa], applied with the load
  /// factor lambda_b of the body force; for a traction-only group leave
  /// fix_x and fix_y false.
  double tx = 0, ty = 0;
  /// Coulomb friction on a boundary that prescribes one component (the
  /// normal: fix_x or fix_y, not both): friction >= 0 is mu [-], and each
  /// node of the group carries a tangential force T = k_t w (u_t - s),
  /// limited to mu N (N the node's compressive normal reaction, zero where
  /// the body pulls away; w the node's tributary length, times r in
  /// axisymmetry; s its slip). friction < 0: none (smooth, or rough when
  /// both components are fixed).
  double friction = -1;
  /// k_t [Pa/m]: the tangential stiffness of the stuck contact per unit
  /// length; 0 = 1000 x the largest Young's modulus over the group's length.
  double friction_stiffness = 0;
  /// True for a moving (displacement) boundary: where it shares nodes with a
  /// fixed or roller boundary, its values win.
  bool moving() const { return ux != 0 || uy != 0; }
};

struct NewtonOptions {
  double tolerance = 1e-8; ///< relative residual (see above) [-]
  int max_iterations = 25; ///< Newton iterations (linear solves) before the step fails
  /// Start a displacement step from the previous step's increment,
  /// extrapolated to the new load factor (see solve()).
  bool extrapolate = true;
};

struct NewtonResult {
  bool converged = false;
  int iterations = 0;    ///< Newton iterations (linear solves) made
  double residual = 0;   ///< final relative residual [-]
  double assembly_s = 0; ///< wall time in element loops and matrix assembly [s]
  double solve_s = 0;    ///< wall time in the linear solver and line search [s]
  std::string failure;   ///< why it did not converge (naming the SNES reason)
  /// SNES's converged reason without its prefix ("CONVERGED_FNORM_RELATIVE",
  /// "DIVERGED_MAX_IT", ...); empty before a solve.
  std::string reason;
};

class Model {
public:
  /// materials[m] and body_force[m] (N/m^3, x and y) for mesh material m.
  /// Throws rubble::InputError on a boundary group the mesh does not have,
  /// conflicting prescribed values on a shared node, an unsupported cell
  /// type, or a material the model cannot use (naming it).
  /// axisymmetric: x is the radius r >= 0 and y the axis z; the hoop strain
  /// u_r / r is the out-of-plane strain, integrals are per radian (forces,
  /// reactions and loads in N/rad: times 2 pi for the whole ring).
  Model(const mesh::Mesh& mesh, std::vector<MohrCoulomb> materials,
        std::vector<std::array<double, 2>> body_force, std::vector<BoundaryCondition> bcs,
        bool axisymmetric = false);
  ~Model();
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  /// Solves for equilibrium at load factors (lambda_b, lambda_d) from the
  /// last committed state (SNES, see above). On convergence the state is
  /// committed; otherwise the committed state is kept (the caller may retry
  /// with a smaller step).
  NewtonResult solve(double lambda_body, double lambda_disp, const NewtonOptions& options);

  std::int32_t num_nodes() const { return static_cast<std::int32_t>(_xy.size() / 2); }
  std::int32_t num_cells() const { return _ncells; }
  std::int64_t num_dofs() const { return static_cast<std::int64_t>(_xy.size()); }
  int gauss_points() const { return _ngp; }
  /// Merged (continuum) node of each mesh node.
  const std::vector<std::int32_t>& node_map() const { return _node_map; }
  /// Committed displacement, 2 per continuum node [m].
  const std::vector<double>& u() const { return _u; }
  /// Committed Gauss-point stress (xx, yy, xy, zz), 4 per point [Pa].
  const std::vector<double>& stress() const { return _stress; }
  const std::vector<PointHistory>& history() const { return _hist; }
  const std::vector<std::int8_t>& yield_state() const { return _state; }
  double lambda_body() const { return _lambda_b; }
  double lambda_disp() const { return _lambda_d; }

  /// Force the boundary group's constraints exert on the body (x, y) at the
  /// committed state [N/m]: the sum of f_int - f_ext over the dofs the group
  /// constrains.
  std::array<double, 2> reaction(std::size_t bc) const;
  const std::vector<BoundaryCondition>& boundary_conditions() const { return _bcs; }
  /// Total external load (body force and tractions) at lambda_b = 1 (x, y)
  /// [N/m].
  std::array<double, 2> total_load() const;
  /// Potential energy of the body force at the committed state, relative to
  /// the undeformed body: -lambda_b f_body . u (tractions not included)
  /// [J/m] (per radian in axisymmetry).
  double body_force_potential() const;
  /// Area of a cell [m^2] (per radian times r in axisymmetry: its volume
  /// per radian [m^3]).
  double cell_measure(std::int32_t c) const;

  /// The frictional contact nodes at the committed state: boundary
  /// condition, tangential force T on the boundary's side [N/m] (the body
  /// feels -T), compressive normal reaction N [N/m], and whether it slips.
  struct FrictionNode {
    std::int32_t bc = -1, node = -1;
    double tangential = 0, normal = 0;
    bool slipping = false;
  };
  std::vector<FrictionNode> friction_nodes() const;

private:
  // The PETSc objects (matrix, vectors, SNES) and the SNES callbacks, which
  // reach the model's state as members of a nested class.
  struct Petsc;
  // Evaluates stresses and (optionally) the tangent at _u_trial; fills
  // _resid (f_int - lambda_b f_body on every dof).
  void evaluate(double lambda_body, bool tangent);

  bool _axisymmetric = false;
  int _nn = 0; // nodes per cell
  int _ngp = 0;
  std::int32_t _ncells = 0;
  std::vector<double> _xy; // 2 per continuum node
  std::vector<std::int32_t> _node_map;
  std::vector<std::int32_t> _conn; // _nn per cell, continuum nodes
  std::vector<std::int32_t> _cell_material;
  std::vector<MohrCoulomb> _materials;
  std::vector<std::array<double, 2>> _body;
  std::vector<BoundaryCondition> _bcs;
  // Per Gauss point: dN/dx, dN/dy (2 _nn), and weight x det J.
  std::vector<double> _dn;
  std::vector<double> _wdet;      // weight x det J (x r in axisymmetry)
  std::vector<double> _rgp;       // radius of each Gauss point (axisymmetric)
  std::vector<double> _shape;     // N_i at each Gauss point of the reference cell
  std::vector<double> _f_body;    // body force and tractions at lambda_b = 1, per dof
  std::vector<double> _f_gravity; // the body force alone at lambda_b = 1, per dof
  // Constraints: dof, owner bc, final value.
  std::vector<std::int32_t> _cdof;
  std::vector<std::int32_t> _cowner;
  std::vector<double> _cvalue;
  std::vector<std::uint8_t> _constrained; // per dof
  // Frictional contact (BoundaryCondition::friction): per node, its bc, its
  // tangential and normal dofs, the sign that makes a compressive normal
  // reaction positive, mu, k_t w, and the slip s (committed and trial); the
  // trial tangential force, normal reaction and state.
  struct Friction {
    std::int32_t bc, node, t_dof, n_dof;
    double sign, mu, k;
  };
  std::vector<Friction> _fric;
  std::vector<double> _fslip, _fslip_trial, _ft_trial, _fn_trial, _ft, _fn;
  std::vector<std::uint8_t> _fslipping_trial, _fslipping;
  /// Adds the friction forces to _resid (and their stick stiffness to the
  /// matrix), from the normal reactions in _resid.
  void friction_pass(bool tangent);

  // Committed state.
  std::vector<double> _u;
  std::vector<double> _stress;
  std::vector<PointHistory> _hist;
  std::vector<std::int8_t> _state;
  std::vector<double> _reaction_force; // f_int - f_ext per dof at the committed state
  double _lambda_b = 0, _lambda_d = 0;
  // The committed state before the last step, for the predictor.
  std::vector<double> _u_previous;
  double _lambda_d_previous = 0;
  bool _has_previous = false;
  // Trial state.
  std::vector<double> _u_trial, _stress_trial, _resid;
  std::vector<PointHistory> _hist_trial;
  std::vector<std::int8_t> _state_trial;
  std::vector<double> _ke; // per-cell scratch

  std::unique_ptr<Petsc> _petsc;
};

} // namespace rubble::continuum
