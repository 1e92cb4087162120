#pragma once
/// Linear constraints of the meso problem, built once and applied at assembly (deal.II step-45
/// style): node displacements are u = T q, where the reduced dofs q are the displacements of the
/// independent nodes followed by 6 driver dofs, the in-plane columns of H = F_bar - I:
///   u(X + L) - u(X) = H L,  L = s_x Lx e1 + s_y Ly e2   (FORMULATION.md §2)
/// Driver dof of H(i, j) (i = 0..2 component, j = 0 for x-period, 1 for y-period).
/// Top and bottom faces are free (single ply). Any reduced dof can be prescribed.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "meso/mesh/hex_mesh.hpp"

namespace wovenform::meso {

struct DofTerm {
  int reduced;  ///< reduced dof index
  double coef;  ///< u_dof += coef * q[reduced]
};

class DofMap {
 public:
  /// periodic = false ignores the mesh's pairs (plain Dirichlet problems); the drivers then
  /// exist but act on nothing.
  DofMap(const HexMesh& mesh, bool periodic);

  int num_nodes() const { return num_nodes_; }
  int num_reduced() const { return num_reduced_; }
  int driver(int i, int j) const { return num_reduced_ - 6 + 3 * j + i; }
  /// Reduced dof of direction i of an independent node (throws if the node is dependent).
  int node_dof(int node, int i) const;
  bool is_dependent(int node) const { return master_[node] != node; }
  /// Terms of node dof 3*node+i (1 to 3 terms).
  const std::vector<DofTerm>& terms(int node, int i) const { return terms_[3 * node + i]; }

  /// u (3 x nodes, flat, dof 3*node+i) = T q.
  Eigen::VectorXd expand(const Eigen::VectorXd& q) const;
  void expand(const Eigen::VectorXd& q, Eigen::VectorXd& u) const;  ///< into u (no allocation when sized)
  /// T^T f for a nodal vector f (flat).
  Eigen::VectorXd restrict_to_reduced(const Eigen::VectorXd& f) const;

 private:
  int num_nodes_ = 0;
  int num_reduced_ = 0;
  std::vector<int> master_;
  std::vector<int> indep_index_;
  std::vector<std::vector<DofTerm>> terms_;
};

}  // namespace wovenform::meso
