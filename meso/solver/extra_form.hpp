#pragma once
/// An additional term of the meso residual besides the hexahedra (polyfem "forms"): contact
/// between yarns. It works on generalized dofs: node dofs 3*node+i (0 <= node < num_nodes) and
/// the 6 driver dofs of H = F_bar - I at 3*num_nodes + 3*j + i (periodic images of nodes are
/// shifted by (I + H) L). MesoModel maps them through the dof map, keeps the couplings in its
/// fixed pattern and rebuilds the pattern only when the couplings change (at commit).
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <utility>
#include <vector>

#include "common/work_sharing.hpp"

namespace wovenform::meso {

/// Columns H e1, H e2 of H = F_bar - I [-].
using DriverH = Eigen::Matrix<double, 3, 2>;

class ExtraForm {
 public:
  virtual ~ExtraForm() = default;
  /// From the converged state (nodal displacements u [mm], drivers H): updates the candidate
  /// couplings (e.g. contact pairs under large sliding). Returns true if couplings() changed.
  virtual bool update(const Eigen::VectorXd& u, const DriverH& H) = 0;
  /// Groups of generalized dofs that are coupled (each group: a dense block in the tangent).
  virtual const std::vector<std::vector<int>>& couplings() const = 0;
  /// Trial evaluation from the converged state (u0, H0) to (u1, H1): adds the generalized
  /// internal force [N] to f (size 3*num_nodes + 6) and, with tangent, df/du1 to K as
  /// triplets (generalized dofs, entries inside one coupling group). Returns the trial energy
  /// stored in the form [mJ]. Without tangent the form may split its work over the threads
  /// of `sharing` (if given); its results must not depend on their number.
  virtual double evaluate(const Eigen::VectorXd& u0, const DriverH& H0, const Eigen::VectorXd& u1,
                          const DriverH& H1, bool tangent, Eigen::VectorXd& f,
                          std::vector<Eigen::Triplet<double>>& K,
                          const common::WorkSharing* sharing = nullptr) = 0;
  /// Accepts the last trial evaluation as converged (history such as friction tractions).
  virtual void commit() = 0;
  /// Adds a Gershgorin bound of the form's stiffness to per node dof row sums (flat, 3 per
  /// node) [N/mm], for the stable step of an explicit solver.
  virtual void add_row_bound(Eigen::VectorXd& rows) const = 0;
};

}  // namespace wovenform::meso
