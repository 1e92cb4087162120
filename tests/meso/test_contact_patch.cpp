// Verification of the smoothed master surfaces of yarn contact (ContactSettings::smooth_surfaces,
// meso/contact/yarn_contact.hpp): the Catmull-Rom patch reproduces a plane and passes through its
// nodes; on a faceted tube (twelve faces round, periodic along its axis) a pressed node carried
// round it sees a normal that turns with it instead of jumping by the facet angle; the forces
// are the gradient of the penalty energy, on the net's nodes across the cell's cut and on the
// drivers; the energy comes back to its start on a closed path.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include <Eigen/Dense>

#include "meso/contact/yarn_contact.hpp"

using namespace wovenform::meso;

TEST(ContactPatch, WeightsInterpolateTheNodesAndSumToOne) {
  for (const Eigen::Vector2d& xi : {Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, -1),
                                   Eigen::Vector2d(1, 1), Eigen::Vector2d(-1, 1)}) {
    const auto w = YarnContact::patch_weights(xi);
    const int slot = (xi[0] > 0 ? 2 : 1) + 4 * (xi[1] > 0 ? 2 : 1);
    for (int q = 0; q < 16; ++q) EXPECT_NEAR(w[q], q == slot ? 1.0 : 0.0, 1e-15) << q;
  }
  const auto w = YarnContact::patch_weights({0.3, -0.7});
  double sum = 0, abs_sum = 0;
  for (double v : w) sum += v, abs_sum += std::abs(v);
  EXPECT_NEAR(sum, 1.0, 1e-14);
  EXPECT_LE(abs_sum, 1.5625 + 1e-14);  // the bound the stiffness rows take
}

/// A net on a plane, its points an affine map of the grid: the patch is that plane, so the gap
/// of a point is its distance to the plane and the foot its affine preimage.
TEST(ContactPatch, ReproducesAPlane) {
  const Eigen::Vector3d o(0.1, -0.2, 0.05), a(0.2, 0.01, 0.06), b(-0.03, 0.25, 0.02);
  std::array<Eigen::Vector3d, 16> net;
  for (int j = -1; j <= 2; ++j)
    for (int i = -1; i <= 2; ++i) net[(i + 1) + 4 * (j + 1)] = o + i * a + j * b;
  const Eigen::Vector3d n = a.cross(b).normalized();
  const Eigen::Vector3d foot = o + 0.3 * a + 0.8 * b, p = foot + 0.07 * n;
  double gap;
  Eigen::Vector2d xi;
  Eigen::Vector3d normal;
  ASSERT_TRUE(YarnContact::project_patch(net, p, gap, xi, normal));
  EXPECT_NEAR(gap, 0.07, 1e-12);
  EXPECT_NEAR(xi[0], 2 * 0.3 - 1, 1e-9);
  EXPECT_NEAR(xi[1], 2 * 0.8 - 1, 1e-9);
  EXPECT_NEAR((normal - n).norm(), 0.0, 1e-12);
}

namespace {
constexpr double kPi = std::numbers::pi;
/// A tube of radius R round the x axis through (y, z) = (5, 0.5), nx segments along its length
/// Lx (the cell) and nt faces round (yarn 0; ring nx is the periodic image of ring 0 when
/// periodic), and a slave quad of side h (yarn 1) tangent to a circle of radius rho.
struct Tube {
  static constexpr double R = 0.3, Lx = 1.0, h = 0.02;
  static constexpr int nx = 10, nt = 12;
  HexMesh mesh;
  ContactSettings cs;
  int slave0 = 0;
  explicit Tube(bool periodic, bool smooth) {
    for (int i = 0; i <= nx; ++i)
      for (int j = 0; j < nt; ++j) {
        const double t = 2 * kPi * j / nt;
        mesh.nodes.emplace_back(Lx * i / nx, 5 + R * std::cos(t), 0.5 + R * std::sin(t));
      }
    auto node = [](int i, int j) { return i * nt + (j % nt); };
    mesh.yarn_surface.assign(2, {});
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < nt; ++j)  // outward: round the tube, then along it
        mesh.yarn_surface[0].push_back(
            {{node(i, j), node(i, j + 1), node(i + 1, j + 1), node(i + 1, j)}, 0});
    if (periodic)
      for (int j = 0; j < nt; ++j) mesh.periodic.push_back({node(nx, j), node(0, j), 1, 0});
    slave0 = static_cast<int>(mesh.nodes.size());
    // A square of side h (its area weights the slaves), put in place by place().
    for (const Eigen::Vector3d& c : {Eigen::Vector3d(-1, -1, 0), Eigen::Vector3d(1, -1, 0),
                                    Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(-1, 1, 0)})
      mesh.nodes.push_back(0.5 * h * c);
    mesh.yarn_surface[1].push_back({{slave0, slave0 + 1, slave0 + 2, slave0 + 3}, 1});
    mesh.yarns = {{"tube", YarnFamily::warp}, {"slave", YarnFamily::weft}};
    mesh.cell_x_mm = Lx;
    mesh.cell_y_mm = 10;
    cs.penalty_N_mm3 = 1e4;
    cs.ramp_mm = 0.01;
    cs.friction = 0;
    cs.periodic = periodic;
    cs.two_pass = false;
    cs.search_margin_mm = 0.2;
    cs.max_depth_mm = 0.05;
    cs.smooth_surfaces = smooth;
  }
  int nodes() const { return static_cast<int>(mesh.nodes.size()); }
  /// Displacements that put the slave quad's centre at angle phi, distance rho from the axis,
  /// abscissa x, tangent to the circle (its nodes start at the origin).
  Eigen::VectorXd place(double phi, double rho, double x) const {
    Eigen::VectorXd u = Eigen::VectorXd::Zero(3 * nodes());
    const Eigen::Vector3d c(x, 5 + rho * std::cos(phi), 0.5 + rho * std::sin(phi));
    const Eigen::Vector3d et(0, -std::sin(phi), std::cos(phi)), ex(1, 0, 0);
    const double s[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (int k = 0; k < 4; ++k)
      u.segment<3>(3 * (slave0 + k)) =
          c + 0.5 * h * (s[k][0] * et + s[k][1] * ex) - mesh.nodes[slave0 + k];
    return u;
  }
};

struct RoundTrip {
  double worst_angle_deg = 0;  ///< largest angle of the slaves' force from the radial direction
  double E0 = 0, E_end = 0, E_max = 0, E_min = 0, worst_balance = 0;  ///< [mJ], |E - E0 - W|
  int active_min = 4;
};

/// Carries the slave quad once round the tube at distance rho from the axis and abscissa x.
RoundTrip round_trip(const Tube& t, double rho, double x) {
  YarnContact contact(t.mesh, t.cs);
  const DriverH H = DriverH::Zero();
  const int n = t.nodes(), steps = 720;
  RoundTrip r;
  std::vector<Eigen::Triplet<double>> K;
  Eigen::VectorXd u_old = t.place(0, rho, x), f_old = Eigen::VectorXd::Zero(3 * n + 6);
  contact.update(u_old, H);
  r.E0 = r.E_max = r.E_min = contact.evaluate(u_old, H, u_old, H, false, f_old, K);
  contact.commit();
  double work = 0;
  for (int i = 1; i <= steps; ++i) {
    const double phi = 2 * kPi * i / steps;
    const Eigen::VectorXd u = t.place(phi, rho, x);
    Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * n + 6);
    contact.update(u, H);
    r.E_end = contact.evaluate(u_old, H, u, H, false, f, K);
    contact.commit();
    r.active_min = std::min(r.active_min, contact.report().active);
    work += 0.5 * (f + f_old).head(3 * n).dot(u - u_old);
    r.worst_balance = std::max(r.worst_balance, std::abs(r.E_end - r.E0 - work));
    r.E_max = std::max(r.E_max, r.E_end);
    r.E_min = std::min(r.E_min, r.E_end);
    // The force of the tube on the slaves pushes them out of it: radially outwards.
    const Eigen::Vector3d F = contact.report().total_force_on_slaves;
    const Eigen::Vector3d radial(0, std::cos(phi), std::sin(phi));
    if (F.norm() > 0)
      r.worst_angle_deg = std::max(
          r.worst_angle_deg, std::acos(std::clamp(F.normalized().dot(radial), -1.0, 1.0)) * 180 / kPi);
    u_old = u, f_old = f;
  }
  return r;
}
}  // namespace

TEST(ContactPatch, EveryFaceOfAPeriodicTubeIsAPatchAndOnlyTheInnerOnesOfAnOpenTube) {
  EXPECT_EQ(YarnContact(Tube(true, true).mesh, Tube(true, true).cs).smoothed_faces(),
            Tube::nx * Tube::nt);
  EXPECT_EQ(YarnContact(Tube(false, true).mesh, Tube(false, true).cs).smoothed_faces(),
            (Tube::nx - 2) * Tube::nt);
  EXPECT_EQ(YarnContact(Tube(true, false).mesh, Tube(true, false).cs).smoothed_faces(), 0);
}

/// A node pressed 0.02-0.03 mm into the tube and carried round it, at the cell's cut (its nets
/// take their nodes from the periodic image): on the patches its force stays within a degree of
/// the radial direction; on the faces it turns by the facet angle (30 degrees) at each edge, 15
/// degrees from the radial each way. Its penetration, hence the energy, stays nearly constant on
/// the patches; the energy is continuous and the forces conservative.
TEST(ContactPatch, APressedNodeCarriedRoundATubeSeesATurningNormal) {
  const double rho = 0.275, x = 0.004;
  const RoundTrip smooth = round_trip(Tube(true, true), rho, x);
  const RoundTrip faceted = round_trip(Tube(true, false), rho, x);
  std::printf("  force from the radial: patches %.3f deg, faces %.3f deg; energy round the tube: "
              "patches %.4e-%.4e, faces %.4e-%.4e mJ; patches' worst |E - E0 - W| %.2e mJ\n",
              smooth.worst_angle_deg, faceted.worst_angle_deg, smooth.E_min, smooth.E_max,
              faceted.E_min, faceted.E_max, smooth.worst_balance);
  EXPECT_EQ(smooth.active_min, 4);
  EXPECT_EQ(faceted.active_min, 4);
  EXPECT_LT(smooth.worst_angle_deg, 1.0);
  EXPECT_GT(faceted.worst_angle_deg, 10.0);
  // The penetration, hence the energy, stays nearly constant round the round tube on patches.
  EXPECT_LT(smooth.E_max - smooth.E_min, 0.1 * (faceted.E_max - faceted.E_min));
  EXPECT_NEAR(smooth.E_end, smooth.E0, 1e-9 * smooth.E_max);
  EXPECT_LT(smooth.worst_balance, 1e-4 * smooth.E_max);
}

/// The contact forces are the gradient of the penalty energy with respect to every node of the
/// nets (the slave near the cut: nets across it) and to the drivers H (the nets' images move
/// with the cell vectors), and the tangent matches the slave's rows; checked by central
/// differences at a sheared state.
TEST(ContactPatch, ForcesAreTheEnergysGradientAcrossTheCutAndOnTheDrivers) {
  const Tube t(true, true);
  YarnContact contact(t.mesh, t.cs);
  const int n = t.nodes();
  DriverH H = DriverH::Zero();
  H(1, 0) = 0.02, H(2, 0) = -0.01, H(0, 1) = 0.015;
  Eigen::VectorXd u = t.place(0.37, 0.278, 0.003);
  // The tube's nodes moved a little (a deformed net), the image ring with the drivers.
  for (int k = 0; k < t.slave0; ++k)
    u.segment<3>(3 * k) += Eigen::Vector3d(0.002 * std::sin(3.0 * k), 0.003 * std::cos(5.0 * k),
                                           0.002 * std::sin(7.0 * k + 1));
  for (const PeriodicPair& pp : t.mesh.periodic)
    u.segment<3>(3 * pp.node) =
        u.segment<3>(3 * pp.image) + H * (t.mesh.nodes[pp.node] - t.mesh.nodes[pp.image]).head<2>();
  contact.update(u, H);
  std::vector<Eigen::Triplet<double>> K;
  Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * n + 6);
  const double E = contact.evaluate(u, H, u, H, true, f, K);
  ASSERT_GT(E, 0);
  auto energy = [&](const Eigen::VectorXd& v, const DriverH& G) {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(3 * n + 6);
    std::vector<Eigen::Triplet<double>> unused;
    return contact.evaluate(u, H, v, G, false, g, unused);
  };
  const double eps = 1e-7;
  double worst = 0, scale = 0;
  int nets = 0;
  for (int j = 0; j < 3 * n + 6; ++j) {
    double d;
    if (j < 3 * n) {
      Eigen::VectorXd up = u, um = u;
      up[j] += eps, um[j] -= eps;
      d = (energy(up, H) - energy(um, H)) / (2 * eps);
    } else {
      DriverH Hp = H, Hm = H;
      Hp((j - 3 * n) % 3, (j - 3 * n) / 3) += eps;
      Hm((j - 3 * n) % 3, (j - 3 * n) / 3) -= eps;
      d = (energy(u, Hp) - energy(u, Hm)) / (2 * eps);
    }
    worst = std::max(worst, std::abs(d - f[j]));
    scale = std::max(scale, std::abs(f[j]));
    nets += j < 3 * t.slave0 && f[j] != 0;
  }
  std::printf("  |f - dE/dq| %.3e of %.3e N, %d tube dofs loaded, |f| on the drivers %.4e N mm\n",
              worst, scale, nets, f.tail(6).norm());
  EXPECT_GT(nets, 3 * 16);  // more than one face's net: the four slaves meet different patches
  EXPECT_GT(f.tail(6).cwiseAbs().maxCoeff(), 1e-3 * scale);  // the images carry driver forces
  EXPECT_LT(worst, 1e-5 * scale);
  // The tangent on the slaves' rows against central differences of f.
  Eigen::SparseMatrix<double> Ks(3 * n + 6, 3 * n + 6);
  Ks.setFromTriplets(K.begin(), K.end());
  const Eigen::MatrixXd Kd(Ks);
  double t_err = 0, t_scale = 0;
  for (int j = 3 * t.slave0; j < 3 * n; ++j) {
    Eigen::VectorXd up = u, um = u, fp = Eigen::VectorXd::Zero(3 * n + 6), fm = fp;
    up[j] += eps, um[j] -= eps;
    std::vector<Eigen::Triplet<double>> unused;
    contact.evaluate(u, H, up, H, false, fp, unused);
    contact.evaluate(u, H, um, H, false, fm, unused);
    const Eigen::VectorXd col = (fp - fm) / (2 * eps);
    t_err = std::max(t_err, (col - Kd.col(j)).segment(3 * t.slave0, 12).cwiseAbs().maxCoeff());
    t_scale = std::max(t_scale, col.segment(3 * t.slave0, 12).cwiseAbs().maxCoeff());
  }
  std::printf("  slave tangent error %.3e of %.3e N/mm\n", t_err, t_scale);
  // The slave's rows are exact: k n n^T and the turning of the patch's normal, p dn/dp.
  EXPECT_LT(t_err, 1e-5 * t_scale);
}
