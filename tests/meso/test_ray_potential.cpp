// The tension tables from one convex energy fitted to the biaxial rays (ray_potential.hpp): the
// non-negative least squares, the recovery of a convex potential from its rays, stability where
// the rays are no potential, and the stored plain glass run (data/meso_runs/plain_glass_default),
// whose rays read point by point gave tables the forming stage refused.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "common/tension_potential.hpp"
#include "meso/virtual_tests/ray_potential.hpp"
#include "meso/virtual_tests/virtual_tests.hpp"

using namespace wovenform;
using namespace wovenform::meso;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
const double emax = std::log1p(0.015);

/// Points along rays e2 = k e1 (both ends of the quadrant square) of a tension law.
template <class Law>
std::vector<RayPoint> rays_of(Law law, std::vector<double> ks, int per_ray = 8) {
  std::vector<RayPoint> out;
  for (double k : ks)
    for (int i = 0; i <= per_ray; ++i) {
      const double s = emax * i / per_ray;
      const double e1 = std::isinf(k) ? 0.0 : (k > 1 ? s / k : s), e2 = std::isinf(k) ? s : (k > 1 ? s : k * s);
      double t11, t22;
      law(e1, e2, t11, t22);
      out.push_back({e1, e2, t11, t22});
    }
  return out;
}
const std::vector<double> seven_rays{0, 0.25, 0.5, 1, 2, 4, kInf};

double min_eigen(const RayPotential& f, double e1, double e2) {
  double xx, xy, yy;
  f.hessian(e1, e2, xx, xy, yy);
  return 0.5 * (xx + yy) - std::hypot(0.5 * (xx - yy), xy);
}
}  // namespace

TEST(RayPotential, NonNegativeLeastSquaresMatchesTheKnownSolution) {
  // min |A x - b|, x >= 0: the free optimum (1, -1) has a negative entry; with x2 = 0 the
  // optimum of x1 alone is (A1 . b) / |A1|^2 = 1.8 / 2 = 0.9, and there the gradient of x2 points
  // outwards (A2 . r < 0), so (0.9, 0) is the solution.
  const std::vector<double> a{1, 0, 1, 1, 0, 1};  // 3 x 2, row-major
  const std::vector<double> b{1, 0.8, -1};
  const std::vector<double> x = nonnegative_least_squares(a, 3, 2, b);
  EXPECT_NEAR(x[0], 0.9, 1e-12);
  EXPECT_EQ(x[1], 0.0);
  // an interior optimum comes back as the plain least squares
  const std::vector<double> x2 = nonnegative_least_squares(a, 3, 2, {1, 3, 2});
  EXPECT_NEAR(x2[0], 1, 1e-12);
  EXPECT_NEAR(x2[1], 2, 1e-12);
}

TEST(RayPotential, RecoversAConvexPotentialOffItsRays) {
  // psi = a (e1^2 + e2^2) / 2 + b (e1 + e2)^4 / 4 (per area, spacings 5 mm): soft at rest,
  // stiffening with the strain, coupled; at 1.5 % the yarns carry 40-110 N as a glass cell does.
  const double p = 5.0, a = 500, b = 7e5;
  auto law = [&](double e1, double e2, double& t11, double& t22) {
    const double q = b * std::pow(e1 + e2, 3);
    t11 = p * std::exp(-e1) * (a * e1 + q);
    t22 = p * std::exp(-e2) * (a * e2 + q);
  };
  const RayPotential f(rays_of(law, seven_rays), emax, p, p);
  std::printf("%s\n", f.text().c_str());
  EXPECT_LT(f.rms_misfit_N(), 0.01 * f.largest_tension_N());
  // between the rays, where no point was fitted
  double worst = 0;
  for (double k : {0.1, 0.35, 0.75, 1.5, 3.0, 7.0})
    for (double s : {0.3, 0.6, 1.0}) {
      const double e1 = (k > 1 ? emax / k : emax) * s, e2 = k * e1;
      double t11, t22, r11, r22;
      f.tensions(e1, e2, t11, t22);
      law(e1, e2, r11, r22);
      worst = std::max({worst, std::abs(t11 - r11), std::abs(t22 - r22)});
    }
  std::printf("worst difference between the rays: %.3f N of %.1f N\n", worst, f.largest_tension_N());
  EXPECT_LT(worst, 0.03 * f.largest_tension_N());
  // balanced law: the fit is too (T11(a, b) = T22(b, a))
  double t11, t22, u11, u22;
  f.tensions(0.01, 0.004, t11, t22);
  f.tensions(0.004, 0.01, u11, u22);
  EXPECT_NEAR(t11, u22, 1e-8 * t11);
  EXPECT_NEAR(t22, u11, 1e-8 * t11);
  // at rest: no tension, no energy
  f.tensions(0, 0, t11, t22);
  EXPECT_EQ(t11, 0.0);
  EXPECT_EQ(t22, 0.0);
  EXPECT_EQ(f.energy(0, 0), 0.0);
}

TEST(RayPotential, RaysThatAreNoPotentialGiveAStableFitAndSaySo) {
  // Cross slopes 5 times apart (dT11/de2 = 5 dT22/de1), the plain cell's rays near rest: the
  // tables read point by point from such rays have an indefinite potential at rest.
  const double p = 5.0;
  auto law = [&](double e1, double e2, double& t11, double& t22) {
    t11 = 2e3 * e1 + 5e3 * e2;
    t22 = 2e3 * e2 + 1e3 * e1;
  };
  const RayPotential f(rays_of(law, seven_rays), emax, p, p);
  std::printf("%s\n", f.text().c_str());
  for (double e1 : {0.0, 0.003, 0.008, 0.015})
    for (double e2 : {0.0, 0.003, 0.008, 0.015}) EXPECT_GE(min_eigen(f, e1, e2), -1e-12 * f.largest_tension_N() / 5.0 / 0.015) << e1 << " " << e2;
  EXPECT_GT(f.max_misfit_N(), 0.05 * f.largest_tension_N());  // no potential fits these rays
  // the energy is the integral of the tensions round a closed path: no work is gained
  double work = 0;
  const int m = 400;
  for (int i = 0; i < m; ++i) {  // the square (0,0) -> (e,0) -> (e,e) -> (0,e) -> (0,0)
    const double e = 0.01;
    auto at = [&](double u, double& e1, double& e2) {
      const double s = 4 * u;
      e1 = s < 1 ? e * s : (s < 2 ? e : (s < 3 ? e * (3 - s) : 0));
      e2 = s < 1 ? 0 : (s < 2 ? e * (s - 1) : (s < 3 ? e : e * (4 - s)));
    };
    double a1, a2, b1, b2, t11, t22;
    at(double(i) / m, a1, a2);
    at(double(i + 1) / m, b1, b2);
    f.tensions(0.5 * (a1 + b1), 0.5 * (a2 + b2), t11, t22);
    work += t11 * std::exp(0.5 * (a1 + b1)) / p * (b1 - a1) + t22 * std::exp(0.5 * (a2 + b2)) / p * (b2 - a2);
  }
  EXPECT_NEAR(work, 0.0, 1e-3 * f.energy(0.01, 0.01));
}

namespace {
/// The stored run's cases, read back from their CSV files.
std::vector<LoadCaseResult> stored_run(const std::string& dir) {
  std::vector<LoadCaseResult> out;
  for (const auto& [name, k] : std::vector<std::pair<std::string, double>>{
           {"k0", 0}, {"k0.25", 0.25}, {"k0.5", 0.5}, {"k1", 1}, {"k2", 2}, {"k4", 4}, {"kinf", kInf}}) {
    LoadCaseResult c;
    c.name = "biaxial_" + name;
    c.k = k;
    c.ok = true;
    std::ifstream in(dir + "/cases/biaxial_" + name + ".csv");
    EXPECT_TRUE(in.good()) << dir << " " << name;
    std::string line;
    std::getline(in, line);
    for (double e1, e2, t11, t22; std::getline(in, line);) {
      std::replace(line.begin(), line.end(), ',', ' ');
      std::istringstream(line) >> e1 >> e2 >> t11 >> t22;
      c.eps11.push_back(e1), c.eps22.push_back(e2), c.t11_N.push_back(t11), c.t22_N.push_back(t22);
    }
    out.push_back(c);
  }
  LoadCaseResult s;
  s.name = "shear";
  s.ok = true;
  s.method = "explicit_quasistatic";
  std::ifstream in(dir + "/cases/shear.csv");
  std::string line;
  std::getline(in, line);
  for (double g, deg, c; std::getline(in, line);) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream(line) >> g >> deg >> c;
    s.gamma_rad.push_back(g), s.couple_Nmm.push_back(c);
  }
  out.push_back(s);
  return out;
}
}  // namespace

TEST(RayPotential, StoredPlainGlassRunGivesTablesStableAsAPotential) {
  const std::string dir = std::string(WOVENFORM_TEST_DATA) + "/../../data/meso_runs/plain_glass_default";
  const std::vector<LoadCaseResult> cases = stored_run(dir);
  HexMesh mesh;
  mesh.warp_spacing_mm = mesh.weft_spacing_mm = 5.18;
  VirtualTestSpec spec;
  spec.max_strain = 0.015;
  const common::MaterialTables t = assemble_tables(mesh, spec, cases);
  std::printf("%s\n%s\n", t.provenance.at("method").c_str(), t.provenance.at("tension_potential").c_str());
  const common::TensionPotential psi(t.t11_N, t.t22_N, 5.18, 5.18, "stored run");
  EXPECT_GE(psi.rest_stiffness_min(), 0.0);
  // the fit against the rays: within a few % of the largest tension (the rays are no potential
  // near rest, so it cannot be exact), and the tables through the potential close to the fit
  std::vector<RayPoint> points;
  for (const auto& c : cases)
    for (size_t i = 0; i < c.eps11.size(); ++i) points.push_back({c.eps11[i], c.eps22[i], c.t11_N[i], c.t22_N[i]});
  const RayPotential fit(points, std::log1p(spec.max_strain), 5.18, 5.18);
  EXPECT_LT(fit.rms_misfit_N(), 0.03 * fit.largest_tension_N());
  EXPECT_LT(psi.misfit().max_N, 0.03 * psi.misfit().largest_tension_N);
  // equibiaxial 1 % as the ray measured it
  const auto& k1 = cases[3];
  const auto tp = psi.tensions(k1.eps11[5], k1.eps22[5]);
  EXPECT_NEAR(tp.t11, k1.t11_N[5], 0.05 * k1.t11_N[5] + 1.0) << k1.eps11[5];
}

