#pragma once
/// The biaxial rays' tensions as the gradient of one convex energy, for the tension tables.
///
/// Why: tables read off the rays point by point (interpolated along the rays and across them in
/// the polar angle) are no potential: near rest, where the crossovers are still settling, the
/// rays' cross slopes dT11/de22 and dT22/de11 disagree by a factor 5 on the plain glass cell, and
/// the potential nearest to such tables has a negative stiffness at rest, which the forming stage
/// refuses (common/tension_potential.hpp). A stable fabric's energy is convex in the two strains;
/// a fit that is convex by construction gives tables that are conservative and stable for any
/// fabric, and says how far the rays are from that (the misfit).
///
/// How: psi(e) = sum_k w_k Phi_k(n_k . e), w_k >= 0, with the directions n_k = (cos a, sin a) at
/// `directions` angles a from 0 to 90 deg and, along each, `knots` functions whose second
/// derivative is a hat of half-width h centred at c = h, 2 h, ..., knots h, h = emax (cos a + sin a)
/// / knots (the quadrant's extent along n_k). The Hessian of psi is then sum w_k hat_k n_k n_k^T:
/// positive semi-definite everywhere (psi convex), and along each direction a non-negative,
/// piecewise linear stiffness that can rise and fall (the rays stiffen as the crimp goes and may
/// soften as crossovers give way; ramps max(0, x)^2 / 2 could only stiffen, and missed the plain
/// cell's equibiaxial ray by 10 %). psi and its gradient are 0 at rest (the hats start at 0),
/// and the tensions grow with either strain (n_k in the first quadrant: the coupling of a woven
/// cell, whose yarns pull on each other through the crossovers). The weights are the
/// non-negative least squares fit (Lawson-Hanson) of the gradient to the rays' points (each
/// tension weighted by 1 / sqrt(T^2 + (floor_share T_max)^2): relative above 1 % of the largest
/// tension), with a ridge term (1e-4 of the columns' rms norm) that makes the solution unique,
/// symmetric for a balanced fabric, and keeps the hats that few points reach small. Past the last hat a direction's stiffness is 0;
/// the tables extend linearly beyond their grid anyway.
#include <string>
#include <vector>

namespace wovenform::meso {

struct RayPoint {
  double e1, e2;    ///< log strains
  double t11, t22;  ///< tensions per yarn [N]
};

class RayPotential {
 public:
  /// points: the rays' converged states (the state at rest may be among them), emax: the log
  /// strain spanned on each axis, p1, p2: the yarn spacings [mm].
  RayPotential(const std::vector<RayPoint>& points, double emax, double p1, double p2,
               int directions = 13, int knots = 12, double floor_share = 0.01);

  /// Tensions per yarn [N]: T11 = p1 exp(-e1) dpsi/de1, T22 = p2 exp(-e2) dpsi/de2.
  void tensions(double e1, double e2, double& t11, double& t22) const;
  double energy(double e1, double e2) const;  ///< psi [N/mm]
  /// The Hessian of psi [N/mm].
  void hessian(double e1, double e2, double& xx, double& xy, double& yy) const;

  /// How far the fit is from the rays' points.
  double rms_misfit_N() const { return rms_; }
  double max_misfit_N() const { return max_; }
  double max_at_e1() const { return max_e1_; }
  double max_at_e2() const { return max_e2_; }
  double largest_tension_N() const { return largest_; }
  int terms_used() const { return used_; }  ///< hats with a positive weight
  int terms() const { return static_cast<int>(w_.size()); }
  std::string text() const;  ///< one line for the tables' provenance

 private:
  std::vector<double> nx_, ny_, c_, h_, w_;
  double p1_, p2_;
  double rms_ = 0, max_ = 0, max_e1_ = 0, max_e2_ = 0, largest_ = 0;
  int used_ = 0;
};

/// Non-negative least squares: x >= 0 minimising |A x - b| (A row-major, m x n), by the active
/// set method of Lawson and Hanson. Exposed for its test.
std::vector<double> nonnegative_least_squares(const std::vector<double>& a, int m, int n,
                                              const std::vector<double>& b);

}  // namespace wovenform::meso
