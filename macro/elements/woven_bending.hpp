#pragma once
/// Rotation-free bending of the woven membrane, per yarn direction (FORMULATION.md, bending).
///
/// Every interior edge of the blank is a hinge between its two elements. Each element is seen
/// from the edge as the triangle (edge, opposite point): a triangle's third node, a
/// quadrilateral's opposite edge midpoint. The hinge's angle theta is the dihedral angle
/// between the two triangles, so in-plane motion and rigid motion leave it unchanged. The
/// curvature across the edge is kappa = (theta - theta0) / h, with h the mean distance of the two
/// opposite points from the edge in the reference configuration: exact for a strip bent to a
/// circular arc whatever its element lengths (two chords of arc length h1, h2 meet at the angle
/// (h1 + h2) kappa / 2). The curvature across the edge (along its in-plane normal n) bends the
/// warp by kappa11 = (n.d1)^2 kappa and the weft by kappa22 = (n.d2)^2 kappa (no twist, no
/// Poisson coupling, as a fabric's yarns bend on their own), and the hinge stores
///   E = L h w(kappa),  w(kappa) = W1(kappa11) + W2(kappa22),  W_i(k) = int_0^k M_i,
/// with L the edge's reference length and L h its share of the blank's area. M_i is the bending
/// moment per unit width of fabric [N mm / mm] against the curvature [1/mm] of yarn family i.
/// Forces are the exact gradient: f = -L w'(kappa) dtheta/dx.
/// On a lattice along the yarns every edge is along a yarn, so the two families bend apart; on
/// the triangles' diagonals both share the hinge (a triangle mesh's bending is mesh-dependent).
#include <array>
#include <string>
#include <vector>

#include "common/table1d.hpp"
#include "macro/elements/woven_kernel.hpp"

namespace wovenform::macro {

/// Moment per unit width against curvature of one yarn family: a constant rigidity B [N mm]
/// (M = B kappa), or a table on kappa >= 0 (odd extension, linear beyond its last point).
struct BendingCurve {
  double rigidity_N_mm = 0;
  common::Table1D table;  ///< used when has_table
  bool has_table = false;
  /// From (kappa, M) points, kappa strictly increasing from 0, M(0) = 0, M non-decreasing.
  static BendingCurve from_points(const std::vector<double>& kappa_per_mm,
                                  const std::vector<double>& moment_N_mm_per_mm,
                                  const std::string& what);
  double moment(double k) const {
    if (!has_table) return rigidity_N_mm * k;
    return k < 0 ? -table(-k) : table(k);
  }
  /// int_0^k M (the energy per unit area of this family at curvature k).
  double energy(double k) const;
  /// Largest dM/dkappa (stable time step).
  double max_rigidity() const { return has_table ? table.max_abs_slope() : rigidity_N_mm; }
  bool zero() const { return !has_table && rigidity_N_mm == 0; }
};

struct BendingLaw {
  BendingCurve warp, weft;
  bool active() const { return !(warp.zero() && weft.zero()); }
};

/// One hinge: edge nodes a, b; opposite points p1 = w[0] x[n[0]] + w[1] x[n[1]] (the first
/// element) and p2 = w[2] x[n[2]] + w[3] x[n[3]] (the second).
struct BendingHinge {
  int a = 0, b = 0;
  std::array<int, 4> n{};
  std::array<double, 4> w{};
  int elem1 = 0, elem2 = 0;  ///< the two elements, quads first then triangles
  double length0 = 0;        ///< L [mm]
  double height0 = 0;        ///< h [mm]
  double theta0 = 0;         ///< reference dihedral angle [rad]
  double c2 = 1, s2 = 0;     ///< (n.d1)^2 and (n.d2)^2, averaged over the two elements
};

/// The hinges of every interior edge shared by exactly two elements.
std::vector<BendingHinge> make_bending_hinges(const std::vector<Vec3>& x0,
                                              const std::vector<std::array<int, 4>>& quads,
                                              const std::vector<std::array<int, 3>>& tris,
                                              Vec3 quad_warp, Vec3 quad_weft,
                                              const std::vector<Vec3>& tri_warp,
                                              const std::vector<Vec3>& tri_weft);

/// Signed dihedral angle between the triangles (x0, x1, x2) and (x1, x0, x3) (0 when flat with
/// x2 and x3 on either side of the edge x0-x1) and its gradient g[k] = dtheta/dx_k.
double dihedral_angle(Vec3 x0, Vec3 x1, Vec3 x2, Vec3 x3, Vec3 g[4]);

/// The hinge's forces on a, b, n[0..3] at positions x (all nodes) [N].
void hinge_forces(const BendingHinge& h, const BendingLaw& law, const Vec3* x, Vec3 f[6]);
/// The hinge's energy [mJ] at positions x.
double hinge_energy(const BendingHinge& h, const BendingLaw& law, const Vec3* x);

/// The hinge's stiffness bound for the stable step: max dw'/dkappa * L / h * (sum |dtheta/dx|)^2
/// [N/mm]; divided by a node mass it bounds the squared frequency the hinge adds there.
double hinge_stiffness_bound(const BendingHinge& h, const BendingLaw& law, const Vec3* x);

}  // namespace wovenform::macro
