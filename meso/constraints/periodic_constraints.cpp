#include "meso/constraints/periodic_constraints.hpp"

#include <string>

#include "common/errors.hpp"

namespace wovenform::meso {

DofMap::DofMap(const HexMesh& mesh, bool periodic) {
  num_nodes_ = static_cast<int>(mesh.nodes.size());
  master_.resize(num_nodes_);
  std::vector<int> sx(num_nodes_, 0), sy(num_nodes_, 0);
  for (int n = 0; n < num_nodes_; ++n) master_[n] = n;
  if (periodic) {
    if (!(mesh.cell_x_mm > 0) || !(mesh.cell_y_mm > 0))
      throw common::InputError("hex mesh", "cell_x_mm/cell_y_mm",
                               std::to_string(mesh.cell_x_mm) + "/" + std::to_string(mesh.cell_y_mm),
                               "a positive cell size for periodic conditions");
    for (const PeriodicPair& p : mesh.periodic) {
      if (p.node < 0 || p.node >= num_nodes_ || p.image < 0 || p.image >= num_nodes_ ||
          p.node == p.image)
        throw common::InputError("hex mesh", "periodic", std::to_string(p.node) + "->" +
                                 std::to_string(p.image), "distinct valid node indices");
      if (master_[p.node] != p.node)
        throw common::InputError("hex mesh", "periodic", "node " + std::to_string(p.node) +
                                 " paired twice", "each dependent node once");
      const Eigen::Vector3d L(p.shift_x * mesh.cell_x_mm, p.shift_y * mesh.cell_y_mm, 0.0);
      const double err = (mesh.nodes[p.node] - L - mesh.nodes[p.image]).norm();
      if (err > 1e-6 * (mesh.cell_x_mm + mesh.cell_y_mm))
        throw common::InputError("hex mesh", "periodic", "pair " + std::to_string(p.node) + "->" +
                                 std::to_string(p.image) + " off by " + std::to_string(err) +
                                 " mm", "X[image] = X[node] - shift * L");
      master_[p.node] = p.image;
      sx[p.node] = p.shift_x;
      sy[p.node] = p.shift_y;
    }
    // Follow chains (an image may itself be dependent): accumulate the shifts.
    for (int n = 0; n < num_nodes_; ++n) {
      int m = master_[n], hops = 0;
      while (master_[m] != m) {
        sx[n] += sx[m];
        sy[n] += sy[m];
        m = master_[m];
        if (++hops > 4)
          throw common::InputError("hex mesh", "periodic", "a cycle at node " + std::to_string(n),
                                   "acyclic node pairs");
      }
      master_[n] = m;
    }
  }
  indep_index_.assign(num_nodes_, -1);
  int count = 0;
  for (int n = 0; n < num_nodes_; ++n)
    if (master_[n] == n) indep_index_[n] = count++;
  num_reduced_ = 3 * count + 6;
  terms_.resize(3 * num_nodes_);
  for (int n = 0; n < num_nodes_; ++n)
    for (int i = 0; i < 3; ++i) {
      auto& t = terms_[3 * n + i];
      t.push_back({3 * indep_index_[master_[n]] + i, 1.0});
      if (sx[n]) t.push_back({driver(i, 0), sx[n] * mesh.cell_x_mm});
      if (sy[n]) t.push_back({driver(i, 1), sy[n] * mesh.cell_y_mm});
    }
}

int DofMap::node_dof(int node, int i) const {
  if (is_dependent(node))
    throw common::InputError("dof map", "node " + std::to_string(node), "a dependent node",
                             "an independent node to prescribe");
  return 3 * indep_index_[node] + i;
}

Eigen::VectorXd DofMap::expand(const Eigen::VectorXd& q) const {
  Eigen::VectorXd u;
  expand(q, u);
  return u;
}

void DofMap::expand(const Eigen::VectorXd& q, Eigen::VectorXd& u) const {
  u.setZero(3 * num_nodes_);
  for (int d = 0; d < 3 * num_nodes_; ++d)
    for (const DofTerm& t : terms_[d]) u[d] += t.coef * q[t.reduced];
}

Eigen::VectorXd DofMap::restrict_to_reduced(const Eigen::VectorXd& f) const {
  Eigen::VectorXd r = Eigen::VectorXd::Zero(num_reduced_);
  for (int d = 0; d < 3 * num_nodes_; ++d)
    for (const DofTerm& t : terms_[d]) r[t.reduced] += t.coef * f[d];
  return r;
}

}  // namespace wovenform::meso
