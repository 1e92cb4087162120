#pragma once
/// Incremental Newton-Raphson for the meso problem: consistent first iteration for the
/// prescribed increment, backtracking line search on |r|, automatic increment cut-back.
/// The loop does no IO: it reports each increment through a callback.
///   cholmod: symmetric part of the tangent, CHOLMOD LL^T (quasi-Newton: the exact tangent of
///            the hypoelastic law is unsymmetric); when that part is not positive definite (a
///            tensioned yarn: skew part ~ sigma11 >> transverse moduli) the run switches to
///            UMFPACK on the exact tangent, and the report says so;
///   umfpack: exact unsymmetric tangent, UMFPACK LU (quadratic convergence).
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "common/errors.hpp"
#include "meso/solver/meso_model.hpp"
#include "meso/solver/sparse_solver.hpp"

namespace wovenform::meso {

struct NewtonOptions {
  int increments = 10;             ///< initial number of equal load increments
  int max_iterations = 25;         ///< per increment before a cut-back
  double tol_residual = 1e-8;      ///< |r_active| <= tol * max(|T^T f_int|, |f_ext|) + tol_abs
  double tol_abs = 1e-10;          ///< [N]
  int max_cutbacks = 8;            ///< halvings of the increment in a row before giving up
  int line_search_steps = 6;       ///< backtracking halvings
  LinearSolverKind solver = LinearSolverKind::cholmod;
};

struct IncrementReport {
  int increment = 0;                  ///< 1-based, counting converged increments
  double load_factor = 0;             ///< at the end of the increment
  double step = 0;                    ///< load-factor increment
  int iterations = 0;                 ///< Newton iterations (factorizations)
  int cutbacks = 0;                   ///< failed attempts before this one converged
  std::vector<double> residual_norms; ///< |r_active| per iteration [N]
  double assembly_s = 0, factorization_s = 0, solve_s = 0, wall_s = 0;
  std::string linear_solver;          ///< the one used last: "cholmod" or "umfpack"
  bool converged = false;
};

/// Thrown after max_cutbacks: the model keeps the last converged state.
class NoConvergence : public common::NumericalError {
 public:
  NoConvergence(const std::string& what, IncrementReport last, double last_converged_factor)
      : common::NumericalError(what), report(std::move(last)),
        last_converged_load_factor(last_converged_factor) {}
  IncrementReport report;             ///< the failed attempt (residual history)
  double last_converged_load_factor;
};

/// Prescribed values (in model.prescribed() order) at load factor lambda in [0, 1].
using PrescribedPath = std::function<Eigen::VectorXd(double lambda)>;

/// Drives the model from its converged state to load factor 1. Returns the increment reports.
std::vector<IncrementReport> solve_newton(
    MesoModel& model, const PrescribedPath& path, const NewtonOptions& options,
    const std::function<void(const IncrementReport&)>& on_increment = {});

}  // namespace wovenform::meso

namespace wovenform::meso {
/// Exit code of the command for an error of the meso solver (ARCHITECTURE.md): 2 bad input,
/// 3 numerical failure, 1 anything else.
int meso_exit_code(const std::exception& e);
}  // namespace wovenform::meso
