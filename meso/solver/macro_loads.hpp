#pragma once
/// Macro load paths of the unit cell through the periodic drivers H = F_bar - I (in-plane
/// columns, FORMULATION.md §2) and the cell quantities from the driver reactions.
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "meso/solver/meso_model.hpp"
#include "meso/solver/newton_solver.hpp"

namespace wovenform::meso {

/// Columns H e1, H e2 of H = F_bar - I [-].
using MacroH = Eigen::Matrix<double, 3, 2>;

/// Biaxial tension, F_bar = diag(1 + eps11, 1 + k eps11) in the plane.
MacroH biaxial_H(double eps11, double k);
/// In-plane shear, picture-frame kinematics: F_bar e1 = (cos g/2, sin g/2), F_bar e2 =
/// (sin g/2, cos g/2); shear_dH is dH/dgamma.
MacroH shear_H(double gamma);
MacroH shear_dH(double gamma);

/// Prescribed reduced dofs of a macro path: the 3 dofs of the pinned (independent) node, then
/// the 6 drivers H(i, j) in the order j-major (H(0,0), H(1,0), H(2,0), H(0,1), ...).
std::vector<int> macro_prescribed(const DofMap& dofs, int pinned_node);
/// Values for macro_prescribed along H(lambda), lambda in [0, 1].
PrescribedPath macro_path(std::function<MacroH(double)> H);

/// Driver reactions R(i, j) = dW/dH(i, j) at the converged state [N mm]; R : dH is the power.
MacroH driver_reactions(const MesoModel& model);
/// Yarn tensions [N per yarn]: warp T11 = R(0,0) / Lx / (Ly / warp spacing), weft likewise.
double warp_tension_per_yarn(const HexMesh& mesh, const MacroH& R);
double weft_tension_per_yarn(const HexMesh& mesh, const MacroH& R);
/// Shear couple per cell C = sum R : dH/dgamma [N mm] (power balance C dgamma = R : dH).
double shear_couple(const MacroH& R, double gamma);

}  // namespace wovenform::meso
