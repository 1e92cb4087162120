#pragma once
/// Rotation-free bending of the woven membrane, per yarn direction (FORMULATION.md, bending).
///
/// Every interior edge of the blank is a hinge between its two elements. Each element is seen
/// from the edge as the triangle (edge, opposite point): a triangle's third node, a
/// quadrilateral's opposite edge midpoint. The hinge's angle theta is the dihedral angle
/// between the two triangles, so in-plane motion and rigid motion leave it unchanged. The
/// curvature across the edge is kappa = (theta - theta0) / h, with h the current mean distance of
/// the two opposite points from the edge: shortening an element at a given curvature then
/// neither stores nor releases bending energy (with the reference distance, a bent strip would
/// lower its energy by shortening its yarns, which carry no compression, and collapse). On a
/// strip bent to an arc of radius R with elements of arc length s, h is the chord 2 R sin(s/2R)
/// and kappa comes out high by (s/R)^2 / 24.
/// The curvature across the edge (along its in-plane normal n) bends the warp by
/// kappa11 = (n.d1)^2 kappa and the weft by kappa22 = (n.d2)^2 kappa (no twist, no Poisson
/// coupling: a fabric's yarns bend on their own), and the hinge stores
///   E = L h0 w(kappa),  w(kappa) = W1(kappa11) + W2(kappa22),  W_i(k) = int_0^k M_i,
/// with L the edge's reference length, L h0 its share of the reference area, and M_i the bending
/// moment per unit width of fabric [N mm / mm] against the curvature [1/mm] of yarn family i.
/// The internal forces are the exact gradient, dE/dx = L h0 w'(kappa) dkappa/dx (the elements'
/// sign). On a lattice along the yarns every edge is along a yarn, so the two families bend
/// apart; on the triangles' diagonals both share the hinge (a triangle mesh's bending is
/// mesh-dependent). The quadrilaterals' diagonals are hinges too, at half weight: they give the
/// twist a rigidity (B1 + B2) / 4, without which a quadrilateral's warping is free and a bent
/// blank folds.
#include <array>
#include <string>
#include <vector>

#include "common/table1d.hpp"
#include "macro/elements/woven_kernel.hpp"
#include "macro/mesh/blank_mesh.hpp"

namespace wovenform::macro {

/// g [mm/s^2], for weights and Peirce's bending length.
inline constexpr double standard_gravity_mm_s2 = 9806.65;

/// Moment per unit width against curvature of one yarn family: a constant rigidity B [N mm]
/// (M = B kappa), or a table on kappa >= 0 (odd extension, linear beyond its last point).
struct BendingCurve {
  double rigidity_N_mm = 0;
  common::Table1D table;  ///< used when has_table
  bool has_table = false;
  static BendingCurve constant(double rigidity) {
    BendingCurve c;
    c.rigidity_N_mm = rigidity;
    return c;
  }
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
  double weight = 1;         ///< share of the energy (1/2 on a quadrilateral's diagonals)
  /// 1, or 0 for a side whose element is held rigid (every node prescribed): the slope there is
  /// the clamp's, so the curvature is the angle over half the free side's height (a clamped edge
  /// of a rotation-free shell), and the hinge's area is the free side's half.
  std::array<double, 2> side{1, 1};
};

/// The hinges of every interior edge shared by exactly two elements, and of both diagonals of
/// every quadrilateral (which see its warping; see the .cpp). `rigid` (per element, quads then
/// triangles; empty: none) marks elements held rigid: no hinge between two of them, and the
/// side of a hinge on one counts as clamped (BendingHinge::side).
std::vector<BendingHinge> make_bending_hinges(const FabricMesh& mesh, const std::vector<char>& rigid = {});

/// Signed dihedral angle between the triangles (x0, x1, x2) and (x1, x0, x3) (0 when flat with
/// x2 and x3 on either side of the edge x0-x1) and its gradient g[k] = dtheta/dx_k.
double dihedral_angle(Vec3 x0, Vec3 x1, Vec3 x2, Vec3 x3, Vec3 g[4]);

/// The hinge's internal forces dE/dx on a, b, n[0..3] at positions x (all nodes) [N], with the
/// elements' sign: the node's acceleration is (external - internal) / mass.
void hinge_forces(const BendingHinge& h, const BendingLaw& law, const Vec3* x, Vec3 f[6]);
/// The hinge's energy [mJ] at positions x.
double hinge_energy(const BendingHinge& h, const BendingLaw& law, const Vec3* x);

/// The hinge's stiffness bound for the stable step: max dw'/dkappa * L h0 * (sum |dkappa/dx|)^2
/// [N/mm]; divided by a node mass it bounds the squared frequency the hinge adds there.
double hinge_stiffness_bound(const BendingHinge& h, const BendingLaw& law, const Vec3* x);

}  // namespace wovenform::macro
