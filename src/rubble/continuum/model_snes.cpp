// The continuum model's Newton solve of one load step in PETSc SNES
// (model_snes.h holds the binding).
#include "rubble/continuum/model_snes.h"

namespace rubble::continuum {

NewtonResult Model::solve(double lambda_body, double lambda_disp, const NewtonOptions& opt) {
  NewtonResult res;
  _u_trial = _u;
  // The predictor: a displacement step at constant loads starts from the
  // last step's increment, scaled to this step (u + s (u - u_previous),
  // s = dlambda / dlambda_previous). The prescribed dofs land on their
  // targets (they are linear in lambda). Without it, the first Newton step
  // lifts the prescribed increment through the last converged tangent:
  // near the limit load that elastic-plastic tangent sends large zones far
  // past the surface (in the punch-through scenes a third of the points
  // into the tension cut-off), and Newton wanders for tens of iterations or
  // diverges (docs/continuum.md has the figures).
  const bool predicted = opt.extrapolate && _has_previous && lambda_body == _lambda_b &&
                         _lambda_d != _lambda_d_previous;
  if (predicted) {
    const double s = (lambda_disp - _lambda_d) / (_lambda_d - _lambda_d_previous);
    for (std::size_t i = 0; i < _u_trial.size(); ++i) _u_trial[i] += s * (_u[i] - _u_previous[i]);
  }
  auto& p = *_petsc;
  struct Detach { // the callbacks' view of this solve ends with it
    Petsc& p;
    ~Detach() { p.opt = nullptr, p.res = nullptr; }
  } detach{p};
  p.lambda_b = lambda_body;
  p.lambda_d = lambda_disp;
  p.opt = &opt;
  p.res = &res;
  p.met = false;
  p.ref = 0;
  p.evaluated = false;
  p.domain.clear();
  p.failure.clear();
  p.error = nullptr;
  {
    PetscScalar* x = nullptr;
    la::check(VecGetArray(p.x, &x), "VecGetArray");
    std::copy(_u_trial.begin(), _u_trial.end(), x);
    la::check(VecRestoreArray(p.x, &x), "VecRestoreArray");
  }
  la::check(SNESSetTolerances(p.snes, 0, 0, 0, opt.max_iterations, PETSC_DEFAULT),
            "SNESSetTolerances");
  // PETSc errors inside the solve (a singular tangent that the factorisation
  // reports as an error, say) come back as codes, without PETSc's message on
  // stderr: reported as a failed step, and the solver is made anew.
  const auto t0 = clock_type::now();
  la::check(PetscPushErrorHandler(PetscReturnErrorHandler, nullptr), "PetscPushErrorHandler");
  PetscErrorCode ierr = SNESSolve(p.snes, nullptr, p.x);
  SNESConvergedReason reason = SNES_CONVERGED_ITERATING;
  PetscInt its = 0;
  if (ierr == 0) ierr = SNESGetConvergedReason(p.snes, &reason);
  if (ierr == 0) ierr = SNESGetIterationNumber(p.snes, &its);
  PetscPopErrorHandler();
  res.solve_s = std::max(0.0, seconds_since(t0) - res.assembly_s);
  res.iterations = static_cast<int>(its);
  if (p.error) {
    p.make_snes();
    std::rethrow_exception(std::exchange(p.error, nullptr));
  }
  if (ierr != 0) {
    const char* text = nullptr;
    PetscErrorMessage(ierr, &text, nullptr);
    p.make_snes();
    res.reason = "PETSC_ERROR";
    res.failure = cat("PETSc error ", ierr, " in SNESSolve (", text ? text : "?", ")");
    return res;
  }
  res.reason = SNESConvergedReasons[reason];
  if (reason > 0 && !p.met) {
    // A stop of SNES's own (a step below its step tolerance, say) is not
    // the model's convergence.
    res.failure = cat("SNES stopped short of the convergence test; SNES ", res.reason);
    return res;
  }
  if (reason <= 0) {
    res.failure = cat(p.describe(reason), "; SNES ", res.reason);
    if (reason == SNES_DIVERGED_LINEAR_SOLVE) p.make_snes();
    return res;
  }
  res.converged = true;
  // The trial state at the solution: the last evaluation's (the line search
  // ends on its accepted point), evaluated again if not.
  if (!p.holds(p.x) && !p.residual_at(p.x))
    throw RunError(cat("continuum: the converged state has no admissible stress: ", p.domain));
  // Commit.
  _u_previous = _u;
  _lambda_d_previous = _lambda_d;
  _has_previous = true;
  _u = _u_trial;
  _stress = _stress_trial;
  _hist = _hist_trial;
  _state = _state_trial;
  _fslip = _fslip_trial;
  _ft = _ft_trial;
  _fn = _fn_trial;
  _fslipping = _fslipping_trial;
  for (std::size_t i = 0; i < _resid.size(); ++i)
    _reaction_force[i] = _constrained[i] ? _resid[i] : 0.0;
  _lambda_b = lambda_body;
  _lambda_d = lambda_disp;
  return res;
}

} // namespace rubble::continuum
