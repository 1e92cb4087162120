#include "meso/solver/macro_loads.hpp"

#include <cmath>
#include <string>

namespace wovenform::meso {

MacroH biaxial_H(double eps11, double k) {
  MacroH H = MacroH::Zero();
  H(0, 0) = eps11;
  H(1, 1) = k * eps11;
  return H;
}

MacroH shear_H(double g) {
  MacroH H = MacroH::Zero();
  H(0, 0) = std::cos(g / 2) - 1;
  H(1, 0) = std::sin(g / 2);
  H(0, 1) = std::sin(g / 2);
  H(1, 1) = std::cos(g / 2) - 1;
  return H;
}

MacroH shear_dH(double g) {
  MacroH d = MacroH::Zero();
  d(0, 0) = -0.5 * std::sin(g / 2);
  d(1, 0) = 0.5 * std::cos(g / 2);
  d(0, 1) = 0.5 * std::cos(g / 2);
  d(1, 1) = -0.5 * std::sin(g / 2);
  return d;
}

std::vector<int> macro_prescribed(const DofMap& dofs, int pinned_node) {
  std::vector<int> p;
  for (int i = 0; i < 3; ++i) p.push_back(dofs.node_dof(pinned_node, i));
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 3; ++i) p.push_back(dofs.driver(i, j));
  return p;
}

PrescribedPath macro_path(std::function<MacroH(double)> H) {
  return [H = std::move(H)](double lambda) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(9);
    const MacroH h = H(lambda);
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i) v[3 + 3 * j + i] = h(i, j);
    return v;
  };
}

MacroH driver_reactions(const MesoModel& model) {
  MacroH R;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 3; ++i) R(i, j) = model.reactions()[model.dofs().driver(i, j)];
  return R;
}

double warp_tension_per_yarn(const HexMesh& mesh, const MacroH& R) {
  return R(0, 0) / mesh.cell_x_mm / (mesh.cell_y_mm / mesh.warp_spacing_mm);
}
double weft_tension_per_yarn(const HexMesh& mesh, const MacroH& R) {
  return R(1, 1) / mesh.cell_y_mm / (mesh.cell_x_mm / mesh.weft_spacing_mm);
}
double shear_couple(const MacroH& R, double gamma) { return R.cwiseProduct(shear_dH(gamma)).sum(); }

}  // namespace wovenform::meso
