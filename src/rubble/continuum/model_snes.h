#pragma once
// The continuum model's binding to PETSc SNES (internal to
// rubble::continuum: model.cpp and model_snes.cpp): the matrix and
// vectors, newtonls with the halving line search as a shell line search,
// the model's residual and Jacobian as callbacks, and its convergence test
// (docs/continuum.md).

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/continuum/model.h"
#include "rubble/la/petsc.h"

#include <petscsnes.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <string>
#include <vector>

namespace rubble::continuum {

namespace detail {
using clock_type = std::chrono::steady_clock;
inline double seconds_since(clock_type::time_point t0) {
  return std::chrono::duration<double>(clock_type::now() - t0).count();
}
} // namespace detail

using detail::clock_type;
using detail::seconds_since;

struct Model::Petsc {
  Mat k = nullptr;
  Vec x = nullptr, f = nullptr; // SNES's solution and function vectors
  SNES snes = nullptr;
  std::vector<PetscInt> rows; // constrained dofs
  // The scale of the constrained rows of F and of the Jacobian: the mean
  // diagonal of the elastic stiffness [N/m].
  double diag = 1;

  // The solve in progress (set by solve(), read by the callbacks).
  Model* model = nullptr;
  double lambda_b = 0, lambda_d = 0;
  const NewtonOptions* opt = nullptr;
  NewtonResult* res = nullptr;
  double ref = 0;           // the load scale of the last evaluation [N/m]
  bool evaluated = false;   // the trial state is the last evaluation's, without error
  std::string domain;       // the last domain error
  std::string failure;      // why the convergence test stopped the solve
  bool met = false;         // the convergence test was met
  std::exception_ptr error; // thrown inside a callback: rethrown after SNESSolve

  explicit Petsc(Model* m) : model(m) {}
  Petsc(const Petsc&) = delete;
  Petsc& operator=(const Petsc&) = delete;
  ~Petsc() {
    if (!la::petsc_active()) return;
    if (snes) SNESDestroy(&snes);
    if (k) MatDestroy(&k);
    if (f) VecDestroy(&f);
    if (x) VecDestroy(&x);
  }

  // SNES newtonls with the halving line search and a direct solver
  // (LU, with MUMPS when PETSc has it). Made anew after a failed linear
  // solve (a failed factorisation leaves MUMPS unusable) or a PETSc error.
  void make_snes() {
    if (snes) SNESDestroy(&snes);
    la::check(SNESCreate(PETSC_COMM_SELF, &snes), "SNESCreate");
    la::check(SNESSetOptionsPrefix(snes, "continuum_"), "SNESSetOptionsPrefix");
    la::check(SNESSetType(snes, SNESNEWTONLS), "SNESSetType");
    la::check(SNESSetFunction(snes, f, &Petsc::function, this), "SNESSetFunction");
    la::check(SNESSetJacobian(snes, k, k, &Petsc::jacobian, this), "SNESSetJacobian");
    la::check(SNESSetConvergenceTest(snes, &Petsc::converged, this, nullptr),
              "SNESSetConvergenceTest");
    la::check(SNESSetCheckJacobianDomainError(snes, PETSC_TRUE), "SNESSetCheckJacobianDomainError");
    // The line search: backtracking by halving (SNESLINESEARCHSHELL, below),
    // at most 4 halvings. PETSc's backtracking line search (bt: quadratic
    // and cubic models of ||F||^2) was measured against it on the
    // punch-through scene and took more iterations (docs/continuum.md);
    // -continuum_snes_linesearch_type bt selects it.
    SNESLineSearch ls;
    la::check(SNESGetLineSearch(snes, &ls), "SNESGetLineSearch");
    la::check(SNESLineSearchSetType(ls, SNESLINESEARCHSHELL), "SNESLineSearchSetType");
    la::check(SNESLineSearchShellSetUserFunc(ls, &Petsc::halving, this),
              "SNESLineSearchShellSetUserFunc");
    la::check(SNESLineSearchSetTolerances(ls, PETSC_DEFAULT, PETSC_DEFAULT, PETSC_DEFAULT,
                                          PETSC_DEFAULT, PETSC_DEFAULT, 4),
              "SNESLineSearchSetTolerances");
    KSP ksp;
    la::check(SNESGetKSP(snes, &ksp), "SNESGetKSP");
    la::check(KSPSetType(ksp, KSPPREONLY), "KSPSetType");
    PC pc;
    la::check(KSPGetPC(ksp, &pc), "KSPGetPC");
    la::check(PCSetType(pc, PCLU), "PCSetType");
    PetscBool mumps = PETSC_FALSE;
    la::check(MatGetFactorAvailable(k, MATSOLVERMUMPS, MAT_FACTOR_LU, &mumps),
              "MatGetFactorAvailable");
    if (mumps) la::check(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS), "PCFactorSetMatSolverType");
    // PETSC_OPTIONS="-continuum_snes_monitor -continuum_snes_linesearch_monitor"
    // and the like reach the solver (diagnostics).
    la::check(SNESSetFromOptions(snes), "SNESSetFromOptions");
  }

  // The line search: the full Newton step x - y, halved while ||F|| grows
  // (a non-finite F, a domain error, counts as growth) at most max_it times;
  // the last halving is taken as it is if F is finite there. No admissible
  // state down to that point ends the solve: SNES_DIVERGED_FUNCTION_DOMAIN
  // (or SNES_DIVERGED_FNORM_NAN), and the caller cuts the load step.
  static PetscErrorCode halving(SNESLineSearch ls, void*) {
    SNES s;
    Vec x, f, y, w, g;
    PetscReal xnorm, fnorm, ynorm, gnorm = 0, unused;
    PetscInt max_halvings = 0;
    PetscCall(SNESLineSearchGetSNES(ls, &s));
    PetscCall(SNESLineSearchGetVecs(ls, &x, &f, &y, &w, &g));
    PetscCall(SNESLineSearchGetNorms(ls, &xnorm, &fnorm, &ynorm));
    PetscCall(VecNorm(y, NORM_2, &ynorm));
    PetscCall(SNESLineSearchGetTolerances(ls, &unused, &unused, &unused, &unused, &unused,
                                          &max_halvings));
    PetscCall(SNESLineSearchSetReason(ls, SNES_LINESEARCH_SUCCEEDED));
    PetscReal lambda = 1;
    for (PetscInt halvings = 0;; ++halvings) {
      PetscCall(VecWAXPY(w, -lambda, y, x));
      PetscCall(SNESComputeFunction(s, w, g));
      PetscCall(VecNorm(g, NORM_2, &gnorm));
      if ((std::isfinite(gnorm) && gnorm <= fnorm) || halvings >= max_halvings) break;
      lambda *= 0.5;
    }
    if (!std::isfinite(gnorm)) {
      PetscBool domain = PETSC_FALSE;
      PetscCall(SNESGetFunctionDomainError(s, &domain));
      PetscCall(SNESLineSearchSetReason(ls, domain ? SNES_LINESEARCH_FAILED_DOMAIN
                                                   : SNES_LINESEARCH_FAILED_NANORINF));
      PetscCall(SNESSetConvergedReason(s, domain ? SNES_DIVERGED_FUNCTION_DOMAIN
                                                 : SNES_DIVERGED_FNORM_NAN));
      return 0;
    }
    PetscCall(VecCopy(w, x));
    PetscCall(VecCopy(g, f));
    PetscCall(VecNorm(x, NORM_2, &xnorm));
    PetscCall(SNESLineSearchSetLambda(ls, lambda));
    PetscCall(SNESLineSearchSetNorms(ls, xnorm, gnorm, lambda * ynorm));
    return 0;
  }

  // The trial state from a SNES vector.
  void take(Vec v) {
    const PetscScalar* a = nullptr;
    la::check(VecGetArrayRead(v, &a), "VecGetArrayRead");
    std::copy(a, a + model->_u_trial.size(), model->_u_trial.begin());
    la::check(VecRestoreArrayRead(v, &a), "VecRestoreArrayRead");
  }
  // True when the trial state is the last evaluation's at v.
  bool holds(Vec v) const {
    if (!evaluated) return false;
    const PetscScalar* a = nullptr;
    la::check(VecGetArrayRead(v, &a), "VecGetArrayRead");
    const bool same = std::equal(a, a + model->_u_trial.size(), model->_u_trial.begin());
    la::check(VecRestoreArrayRead(v, &a), "VecRestoreArrayRead");
    return same;
  }
  // Evaluates the residual at v into the trial state and the load scale;
  // false on a domain error (its message in `domain`).
  bool residual_at(Vec v) {
    const auto t0 = clock_type::now();
    take(v);
    evaluated = false;
    try {
      model->evaluate(lambda_b, false);
    } catch (const std::runtime_error& e) {
      domain = e.what();
      res->assembly_s += seconds_since(t0);
      return false;
    }
    const Model& m = *model;
    double f_ext = 0, r_c = 0;
    for (std::size_t i = 0; i < m._resid.size(); ++i) {
      const double fb = lambda_b * m._f_body[i];
      f_ext += fb * fb;
      if (m._constrained[i]) r_c += m._resid[i] * m._resid[i];
    }
    ref = std::sqrt(std::max(f_ext, r_c));
    evaluated = true;
    res->assembly_s += seconds_since(t0);
    return true;
  }

  // F = R on the free dofs, diag (u - u_prescribed) on the constrained ones.
  static PetscErrorCode function(SNES s, Vec xv, Vec fv, void* ctx) {
    auto& p = *static_cast<Petsc*>(ctx);
    try {
      if (!p.residual_at(xv)) {
        la::check(SNESSetFunctionDomainError(s), "SNESSetFunctionDomainError");
        la::check(VecSetInf(fv), "VecSetInf");
        return 0;
      }
      const Model& m = *p.model;
      PetscScalar* a = nullptr;
      la::check(VecGetArray(fv, &a), "VecGetArray");
      std::copy(m._resid.begin(), m._resid.end(), a);
      for (std::size_t c = 0; c < m._cdof.size(); ++c) {
        const auto d = m._cdof[c];
        a[d] = p.diag * (m._u_trial[d] - p.lambda_d * m._cvalue[c]);
      }
      la::check(VecRestoreArray(fv, &a), "VecRestoreArray");
    } catch (...) {
      p.error = std::current_exception();
      return PETSC_ERR_USER;
    }
    return 0;
  }

  // The consistent tangent at x, its constrained rows diag times the
  // identity.
  static PetscErrorCode jacobian(SNES s, Vec xv, Mat, Mat pm, void* ctx) {
    auto& p = *static_cast<Petsc*>(ctx);
    try {
      const auto t0 = clock_type::now();
      p.take(xv);
      p.evaluated = false;
      try {
        p.model->evaluate(p.lambda_b, true);
      } catch (const std::runtime_error& e) {
        p.domain = e.what();
        p.res->assembly_s += seconds_since(t0);
        // Leave the matrix assembled (the next assembly zeroes it).
        la::check(MatAssemblyBegin(pm, MAT_FINAL_ASSEMBLY), "MatAssemblyBegin");
        la::check(MatAssemblyEnd(pm, MAT_FINAL_ASSEMBLY), "MatAssemblyEnd");
        la::check(SNESSetJacobianDomainError(s), "SNESSetJacobianDomainError");
        return 0;
      }
      // The trial state is the function's at x (the same evaluation), so
      // the load scale stands.
      p.evaluated = true;
      la::check(MatZeroRows(pm, static_cast<PetscInt>(p.rows.size()), p.rows.data(), p.diag,
                            nullptr, nullptr),
                "MatZeroRows");
      p.res->assembly_s += seconds_since(t0);
    } catch (...) {
      p.error = std::current_exception();
      return PETSC_ERR_USER;
    }
    return 0;
  }

  // The convergence test of the model (see model.h), in place of SNES's.
  static PetscErrorCode converged(SNES s, PetscInt it, PetscReal, PetscReal, PetscReal fnorm,
                                  SNESConvergedReason* reason, void* ctx) {
    auto& p = *static_cast<Petsc*>(ctx);
    *reason = SNES_CONVERGED_ITERATING;
    try {
      // The load scale of the current iterate: the line search ends on its
      // accepted point, whose evaluation is the last one; evaluated again
      // if not.
      Vec xv;
      la::check(SNESGetSolution(s, &xv), "SNESGetSolution");
      if (!p.holds(xv) && !p.residual_at(xv)) {
        *reason = SNES_DIVERGED_FUNCTION_DOMAIN;
        return 0;
      }
      const NewtonOptions& opt = *p.opt;
      const double r = p.ref > 0 ? fnorm / p.ref : fnorm;
      p.res->residual = r;
      if (!std::isfinite(r)) {
        *reason = SNES_DIVERGED_FNORM_NAN;
        p.failure = "the residual is not finite";
      } else if (fnorm == 0) {
        *reason = SNES_CONVERGED_FNORM_ABS;
        p.met = true;
      } else if (it > 0 && r <= opt.tolerance) {
        *reason = SNES_CONVERGED_FNORM_RELATIVE;
        p.met = true;
      } else if (it > 0 && r > 1e8) {
        *reason = SNES_DIVERGED_DTOL;
        p.failure = cat("diverged: relative residual ", fmt_g(r));
      } else if (it >= opt.max_iterations) {
        *reason = SNES_DIVERGED_MAX_IT;
        p.failure = cat("no convergence in ", opt.max_iterations, " iterations (relative residual ",
                        fmt_g(r), ")");
      }
    } catch (...) {
      p.error = std::current_exception();
      return PETSC_ERR_USER;
    }
    return 0;
  }

  // Why the solve stopped, for a reason < 0.
  std::string describe(SNESConvergedReason reason) {
    if (!failure.empty()) return failure;
    switch (reason) {
    case SNES_DIVERGED_FUNCTION_DOMAIN:
      return cat("no admissible state: ", domain);
    case SNES_DIVERGED_JACOBIAN_DOMAIN:
      return cat("the tangent could not be assembled: ", domain);
    case SNES_DIVERGED_LINEAR_SOLVE: {
      KSP ksp;
      KSPConvergedReason kr = KSP_CONVERGED_ITERATING;
      if (SNESGetKSP(snes, &ksp) == 0) KSPGetConvergedReason(ksp, &kr);
      return cat("the linear solve failed (KSP ", KSPConvergedReasons[kr], ")");
    }
    case SNES_DIVERGED_FNORM_NAN:
      return "the residual is not finite";
    case SNES_DIVERGED_LINE_SEARCH:
    case SNES_DIVERGED_LOCAL_MIN: {
      SNESLineSearch ls;
      SNESLineSearchReason lr = SNES_LINESEARCH_SUCCEEDED;
      if (SNESGetLineSearch(snes, &ls) == 0) SNESLineSearchGetReason(ls, &lr);
      const char* why = lr == SNES_LINESEARCH_FAILED_NANORINF ? "a non-finite residual"
                        : lr == SNES_LINESEARCH_FAILED_DOMAIN ? "a domain error"
                        : lr == SNES_LINESEARCH_FAILED_REDUCT ? "no sufficient decrease"
                                                              : "a failure";
      const bool inadmissible =
          lr == SNES_LINESEARCH_FAILED_NANORINF || lr == SNES_LINESEARCH_FAILED_DOMAIN;
      return cat("the line search failed (", why, ")",
                 inadmissible && !domain.empty() ? cat(": ", domain) : std::string());
    }
    default:
      return "SNES did not converge";
    }
  }
};

} // namespace rubble::continuum
