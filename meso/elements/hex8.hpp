#pragma once
/// 8-node hexahedron for the yarn law, updated incrementally from the last converged state.
///  uniform_strain: one point, mean gradient b = dV/dx / V (Flanagan & Belytschko 1981) plus a
///    corotational hourglass control (FORMULATION.md §2), either
///    stiffness: one modulus for the 12 modes, chosen by hand (hourglass_modulus), or
///    physical: each mode's linear strain field, without the parasitic shear of the bending
///      modes (Belytschko & Bindeman 1993, assumed strain), integrated over the element with the
///      yarn law's tangent moduli at the element's centre, in its material axes: a mode that
///      stretches the fibres is as stiff as the fibres, one that distorts the section as soft as
///      the section. No parameter. Rate form: the modes' forces are history (YarnPointState).
///  full: 2x2x2 Gauss integration, no stabilization (the weave schema's default).
/// Node order VTK (meso/mesh/hex_mesh.hpp). Element dof 3a+i: node a, direction i. Units mm, N.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "meso/materials/yarn_fibre_frame.hpp"

namespace wovenform::meso {

enum class HexIntegration { uniform_strain, full };
enum class HourglassControl { stiffness, physical };
HourglassControl hourglass_control_from_string(const std::string& name);  ///< "stiffness", "physical"
std::string to_string(HourglassControl control);
HexIntegration hex_integration_from_string(const std::string& name);  ///< "uniform_strain", "full"
std::string to_string(HexIntegration integration);
inline int hex8_points(HexIntegration k) { return k == HexIntegration::full ? 8 : 1; }

using Nodes8 = Eigen::Matrix<double, 3, 8>;
using Vec24 = Eigen::Matrix<double, 24, 1>;
using Mat24 = Eigen::Matrix<double, 24, 24>;

struct Hex8Settings {
  HexIntegration integration = HexIntegration::uniform_strain;
  YarnFrame frame = YarnFrame::fibre;
  /// Hourglass modulus E_hg [MPa]; mode stiffness k = E_hg * sum_a |dV/dX_a|^2 / V [N/mm].
  /// Chosen on purpose, neither the yarn's shear modulus (too weak) nor E1 (far too stiff):
  /// a negative value means the default 1e-3 * E1.
  double hourglass_modulus = -1.0;
  HourglassControl hourglass = HourglassControl::stiffness;
};

/// Reference data of one element, computed once. The explicit step reads every element's
/// reference once per step: what the one-point element does not need (the Gauss points' shape
/// gradients, 1.5 kB) lies apart on the heap, so that the streamed part stays about 0.7 kB.
struct Hex8Reference {
  Nodes8 X;                                ///< reference coordinates [mm]
  Eigen::Matrix3d E0;                      ///< initial material axes e_i^0 (columns)
  double volume = 0;                       ///< V0 [mm^3]
  Nodes8 B0;                               ///< uniform gradient dV/dX / V0 [1/mm]
  Eigen::Matrix<double, 8, 4> gamma;       ///< hourglass vectors (orthogonal to linear fields)
  double hourglass_stiffness = 0;          ///< k [N/mm] per unit E_hg [MPa]
  Eigen::Matrix3d G_mat;                   ///< columns: grad xi_k at the centre, material axes [1/mm]
  std::array<int, 3> natural_axis{};       ///< the natural direction k nearest material axis j
  std::vector<Nodes8> dNdX;                ///< shape gradients at the 2x2x2 Gauss points [1/mm]
  std::vector<double> detJ0;               ///< det dX/dxi there: the points' volumes [mm^3]
};

/// Physical hourglass control: the modes' stiffness in the material axes, K[alpha](j, j') [N/mm]
/// for the amplitudes q(j, alpha) (hourglass vectors xi eta, eta zeta, zeta xi, xi eta zeta).
std::array<Eigen::Matrix3d, 4> physical_hourglass_stiffness(const Hex8Reference& ref,
                                                            const YarnModuli& moduli);

/// Throws InputError if the element is inverted or degenerate.
Hex8Reference make_hex8_reference(const Nodes8& X, const Eigen::Vector3d& fibre,
                                  const Eigen::Vector3d& transverse);

struct Hex8Result {
  Vec24 f;                                  ///< internal force at n+1 [N]
  Mat24 K;                                  ///< df/du_{n+1} (consistent, unsymmetric) [N/mm]
  std::array<YarnPointState, 8> state;      ///< trial history at n+1 (hex8_points entries)
  std::array<Eigen::Matrix3d, 8> sigma;     ///< Cauchy stress at n+1 [MPa]
  std::array<Eigen::Matrix3d, 8> frame;     ///< constitutive axes kappa_i at n+1 (columns)
  double hourglass_energy = 0;              ///< stiffness: stored; physical: work done [mJ]
  double work_increment = 0;                ///< internal work of the increment, midpoint [mJ]
};

/// Evaluates the element from the converged (u_n, state_n) to the trial u_np1 [mm].
/// With want_tangent the tangent K is exact (forward automatic differentiation).
/// Throws NumericalError if the element inverts.
void hex8_evaluate(const Hex8Reference& ref, const Hex8Settings& settings, const YarnParams& mat,
                   const Nodes8& u_n, const Nodes8& u_np1, const YarnPointState* state_n,
                   bool want_tangent, Hex8Result& out);

}  // namespace wovenform::meso
