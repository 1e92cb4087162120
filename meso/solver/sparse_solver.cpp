#include "meso/solver/sparse_solver.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/UmfPackSupport>

#include "common/errors.hpp"

namespace wovenform::meso {

struct SparseSolver::Impl {
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> llt;
  Eigen::UmfPackLU<Eigen::SparseMatrix<double>> lu;
  bool analyzed = false;
  Impl() { llt.cholmod().print = 0; }  // failures are reported by exception, not on stderr
};

LinearSolverKind linear_solver_from_string(const std::string& name) {
  if (name == "cholmod") return LinearSolverKind::cholmod;
  if (name == "umfpack") return LinearSolverKind::umfpack;
  throw common::InputError("solver", "linear_solver", "\"" + name + "\"",
                           "\"cholmod\" or \"umfpack\"");
}
std::string to_string(LinearSolverKind kind) {
  return kind == LinearSolverKind::cholmod ? "cholmod" : "umfpack";
}

SparseSolver::SparseSolver(LinearSolverKind kind) : kind_(kind), impl_(std::make_unique<Impl>()) {}
SparseSolver::~SparseSolver() = default;

void SparseSolver::analyze(const Eigen::SparseMatrix<double>& K) {
  if (kind_ == LinearSolverKind::cholmod)
    impl_->llt.analyzePattern(K);
  else
    impl_->lu.analyzePattern(K);
  impl_->analyzed = true;
}

void SparseSolver::factorize(const Eigen::SparseMatrix<double>& K) {
  if (!impl_->analyzed) analyze(K);
  if (kind_ == LinearSolverKind::cholmod) {
    impl_->llt.factorize(K);
    if (impl_->llt.info() != Eigen::Success)
      throw common::NumericalError(
          "CHOLMOD: tangent not positive definite (use the unsymmetric UMFPACK solver or a "
          "smaller increment)");
  } else {
    impl_->lu.factorize(K);
    if (impl_->lu.info() != Eigen::Success)
      throw common::NumericalError("UMFPACK: singular tangent");
  }
}

Eigen::VectorXd SparseSolver::solve(const Eigen::VectorXd& b) const {
  Eigen::VectorXd x = kind_ == LinearSolverKind::cholmod ? Eigen::VectorXd(impl_->llt.solve(b))
                                                         : Eigen::VectorXd(impl_->lu.solve(b));
  if (!x.allFinite()) throw common::NumericalError("sparse solve: non-finite correction");
  return x;
}

}  // namespace wovenform::meso
