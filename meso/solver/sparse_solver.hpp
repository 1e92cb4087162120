#pragma once
/// Sparse direct solvers for the Newton tangent: CHOLMOD (supernodal LL^T) for symmetric
/// tangents, UMFPACK (LU) for unsymmetric ones, through Eigen. The symbolic factorization is
/// done once for the fixed sparsity pattern and reused. The SuiteSparse headers are included in
/// sparse_solver.cpp only (they cost ~9 s and 600 MB per translation unit).
#include <Eigen/SparseCore>
#include <memory>
#include <string>

namespace wovenform::meso {

enum class LinearSolverKind { cholmod, umfpack };
LinearSolverKind linear_solver_from_string(const std::string& name);  ///< "cholmod", "umfpack"
std::string to_string(LinearSolverKind kind);

class SparseSolver {
 public:
  explicit SparseSolver(LinearSolverKind kind);
  ~SparseSolver();
  SparseSolver(const SparseSolver&) = delete;
  SparseSolver& operator=(const SparseSolver&) = delete;

  /// Symbolic analysis of the pattern (once). For CHOLMOD only the lower triangle is read.
  void analyze(const Eigen::SparseMatrix<double>& K);
  /// Numeric factorization (reuses the analysis). Throws NumericalError when it fails
  /// (CHOLMOD: matrix not positive definite; UMFPACK: singular).
  void factorize(const Eigen::SparseMatrix<double>& K);
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  LinearSolverKind kind() const { return kind_; }

 private:
  struct Impl;
  LinearSolverKind kind_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wovenform::meso
