#include "common/tension_potential.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "test_support.hpp"

using namespace wovenform;
using namespace wovenform::common;

namespace {
constexpr double p1 = 5.0, p2 = 4.0;  // yarn spacings [mm], unequal to catch a mix-up

/// Tables sampled from functions of (e1, e2) on a grid with unequal axes.
struct Tables {
  Table2D t11, t22;
};
Tables sample(const std::function<double(double, double)>& f11, const std::function<double(double, double)>& f22,
              Outside below, Outside above, double x0 = -0.01, double hx = 0.005, int nx = 9,
              double y0 = -0.012, double hy = 0.004, int ny = 11) {
  std::vector<double> z11, z22;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      z11.push_back(f11(x0 + i * hx, y0 + j * hy));
      z22.push_back(f22(x0 + i * hx, y0 + j * hy));
    }
  return {Table2D(x0, hx, nx, y0, hy, ny, z11, below, above, "T11"),
          Table2D(x0, hx, nx, y0, hy, ny, z22, below, above, "T22")};
}

/// Points inside the grid, past each side and in the corners beyond it.
std::vector<std::pair<double, double>> probe_points() {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u1(-0.04, 0.07), u2(-0.05, 0.06);
  std::vector<std::pair<double, double>> p;
  for (int k = 0; k < 400; ++k) p.emplace_back(u1(gen), u2(gen));
  return p;
}
}  // namespace

TEST(TensionPotential, ReproducesAQuadraticEnergyInsideAndPastTheGrid) {
  // psi = a e1^2 + b e2^2 + c e1 e2 + d e1 + f e2: its tensions are linear in the gradient, the
  // trapezoidal edge means exact, so the fit, the Hermite patches and the second-order extension
  // (`linear` policy) must all give it back to round-off.
  const double a = 3e4, b = 2e4, c = 8e3, d = 5, f = 3;
  auto g1 = [&](double e1, double e2) { return 2 * a * e1 + c * e2 + d; };
  auto g2 = [&](double e1, double e2) { return 2 * b * e2 + c * e1 + f; };
  const Tables t = sample([&](double x, double y) { return p1 * std::exp(-x) * g1(x, y); },
                          [&](double x, double y) { return p2 * std::exp(-y) * g2(x, y); },
                          Outside::linear, Outside::linear);
  const TensionPotential psi(t.t11, t.t22, p1, p2);
  const double psi0 = psi.energy(-0.01, -0.012) - (a * 1e-4 + b * 1.44e-4 + c * 1.2e-4 - d * 0.01 - f * 0.012);
  for (auto [e1, e2] : probe_points()) {
    const auto g = psi.gradient(e1, e2);
    EXPECT_NEAR(g.t11, g1(e1, e2), 1e-8 * 2000) << e1 << ", " << e2;
    EXPECT_NEAR(g.t22, g2(e1, e2), 1e-8 * 2000) << e1 << ", " << e2;
    EXPECT_NEAR(psi.energy(e1, e2) - psi0, a * e1 * e1 + b * e2 * e2 + c * e1 * e2 + d * e1 + f * e2, 1e-9 * 100);
    const auto h = psi.hessian(e1, e2);
    EXPECT_NEAR(h.xx, 2 * a, 1e-6 * a);
    EXPECT_NEAR(h.xy, c, 1e-6 * a);
    EXPECT_NEAR(h.yy, 2 * b, 1e-6 * a);
    const auto tt = psi.tensions(e1, e2);
    EXPECT_NEAR(tt.t11, p1 * std::exp(-e1) * g1(e1, e2), 1e-8 * 1e4);
  }
  // the bilinear tables themselves miss T = p exp(-e) (linear) by h^2/8 T'' between the nodes:
  // that is all the reported difference may be
  EXPECT_LT(psi.misfit().max_N, 3e-4 * psi.misfit().largest_tension_N) << psi.misfit_text();
}

TEST(TensionPotential, GradientAndHessianAreTheDerivativesOfTheEnergyAndLanesAgree) {
  // Tables that are no potential (cross slopes 300 against -120) and curved, clamped below and
  // linear above: whatever the data, the tensions are the exact gradient of the energy.
  const Tables t = sample([](double x, double y) { return 2e5 * x * x + 300 * y + 5e4 * x * y * y; },
                          [](double x, double y) { return 9e4 * std::max(y, 0.0) * (1 + 30 * y) - 120 * x; },
                          Outside::clamp, Outside::linear);
  const TensionPotential psi(t.t11, t.t22, p1, p2);
  // h: far past the grid psi is a sum of large cancelling terms (round-off ~1e-12 relative), a
  // smaller step would measure that. Points within 3h of a grid line are left out (the Hessian
  // jumps there, the differences would straddle it).
  const double h = 1e-5;
  const auto pts = probe_points();
  auto near_line = [h](double e, double e0, double de) {
    const double u = (e - e0) / de;
    return std::abs(u - std::round(u)) * de < 3 * h;
  };
  for (auto [e1, e2] : pts) {
    if (near_line(e1, -0.01, 0.005) || near_line(e2, -0.012, 0.004)) continue;
    const auto g = psi.gradient(e1, e2);
    // fourth-order differences: exact on the cubics psi is made of in each variable
    auto d = [h](auto f) { return (8 * (f(h) - f(-h)) - (f(2 * h) - f(-2 * h))) / (12 * h); };
    const double fd1 = d([&](double s) { return psi.energy(e1 + s, e2); });
    const double fd2 = d([&](double s) { return psi.energy(e1, e2 + s); });
    EXPECT_NEAR(g.t11, fd1, 1e-5 + 1e-6 * std::abs(fd1)) << e1 << ", " << e2;
    EXPECT_NEAR(g.t22, fd2, 1e-5 + 1e-6 * std::abs(fd2)) << e1 << ", " << e2;
    const auto H = psi.hessian(e1, e2);
    const double scale = 1e-6 * (1e3 + std::abs(H.xx) + std::abs(H.yy));
    EXPECT_NEAR(H.xx, d([&](double s) { return psi.gradient(e1 + s, e2).t11; }), scale) << e1 << ", " << e2;
    EXPECT_NEAR(H.xy, d([&](double s) { return psi.gradient(e1 + s, e2).t22; }), scale) << e1 << ", " << e2;
    EXPECT_NEAR(H.xy, d([&](double s) { return psi.gradient(e1, e2 + s).t11; }), scale) << e1 << ", " << e2;
    EXPECT_NEAR(H.yy, d([&](double s) { return psi.gradient(e1, e2 + s).t22; }), scale) << e1 << ", " << e2;
  }
  for (std::size_t k = 0; k + 4 <= pts.size(); k += 4) {
    Lanes x, y, il1, il2;
    for (int l = 0; l < 4; ++l) {
      x[l] = pts[k + l].first, y[l] = pts[k + l].second;
      il1[l] = std::exp(-x[l]), il2[l] = std::exp(-y[l]);
    }
    const auto v = psi.tensions(x, y, il1, il2);
    for (int l = 0; l < 4; ++l) {
      const auto s = psi.tensions(x[l], y[l]);
      EXPECT_NEAR(v.t11[l], s.t11, 1e-12 * (1 + std::abs(s.t11)));
      EXPECT_NEAR(v.t22[l], s.t22, 1e-12 * (1 + std::abs(s.t22)));
    }
  }
}

TEST(TensionPotential, TablesThatAreAPotentialComeBackAtTheNodesAndCloseBetween) {
  // The shipped default's form: a crimp-then-linear yarn law of its own strain, 0 in compression,
  // clamped below.
  const double EA = 32246, ec = 0.005;
  auto law = [&](double e) { return e > 0 ? EA * (e - ec * (1 - std::exp(-e / ec))) : 0.0; };
  const Tables t = sample([&](double x, double) { return law(x); }, [&](double, double y) { return law(y); },
                          Outside::clamp, Outside::linear, -0.01, 0.001, 61, -0.01, 0.001, 61);
  const TensionPotential psi(t.t11, t.t22, p1, p2);
  for (int i = 0; i < 61; i += 3)
    for (int j = 0; j < 61; j += 5) {
      const double e1 = -0.01 + i * 0.001, e2 = -0.01 + j * 0.001;
      const auto tt = psi.tensions(e1, e2);
      EXPECT_NEAR(tt.t11, law(e1), 1e-9 * EA);
      EXPECT_NEAR(tt.t22, law(e2), 1e-9 * EA);
    }
  // between the nodes: within 0.1 % of the largest tension of the bilinear tables, T11 blind to e22
  EXPECT_LT(psi.misfit().max_N, 1e-3 * psi.misfit().largest_tension_N) << psi.misfit_text();
  for (auto [e1, e2] : probe_points()) {
    const auto a = psi.tensions(e1, e2), b = psi.tensions(e1, 0.5 * e2 + 0.01);
    EXPECT_NEAR(a.t11, b.t11, 1e-8 * EA) << e1 << ", " << e2;
    if (e1 >= -0.01 && e1 <= 0.05) {
      EXPECT_NEAR(a.t11, law(e1), 2e-3 * law(0.05)) << e1;
    }
  }
  EXPECT_NEAR(psi.tensions(-0.03, 0.02).t11, 0.0, 1e-6);  // compression past the grid: slack
  // the tangent bound covers the yarn stiffness EA (dT/de -> EA at large strain)
  EXPECT_GT(psi.max_row_tangent_1(), 0.95 * EA);
  EXPECT_LT(psi.max_row_tangent_1(), 1.2 * EA);
}

TEST(TensionPotential, NonPotentialTablesDoNoWorkRoundAClosedPath) {
  // T11 = k e11 + a e22, T22 = k e22 - a e11 per yarn (the macro flutter test's tables): bilinear,
  // they do work a (2 pi r^2)-ish round a circle of strain; through the potential, none.
  const double k = 2e4, a = 1e4;
  const Tables t = sample([&](double x, double y) { return k * x + a * y; }, [&](double x, double y) { return k * y - a * x; },
                          Outside::linear, Outside::linear, -0.02, 0.005, 9, -0.02, 0.005, 9);
  const TensionPotential psi(t.t11, t.t22, p1, p2);
  const double r = 0.01, c1 = 0.0, c2 = 0.0;
  const int n = 20000;
  double w_tables = 0, w_psi = 0;
  for (int s = 0; s < n; ++s) {
    const double th = 2 * M_PI * (s + 0.5) / n, dth = 2 * M_PI / n;
    const double e1 = c1 + r * std::cos(th), e2 = c2 + r * std::sin(th);
    const double de1 = -r * std::sin(th) * dth, de2 = r * std::cos(th) * dth;
    // work per reference area: T11 exp(e1)/p1 de1 + T22 exp(e2)/p2 de2
    w_tables += t.t11(e1, e2) * std::exp(e1) / p1 * de1 + t.t22(e1, e2) * std::exp(e2) / p2 * de2;
    const auto tt = psi.tensions(e1, e2);
    w_psi += tt.t11 * std::exp(e1) / p1 * de1 + tt.t22 * std::exp(e2) / p2 * de2;
  }
  const double expected = -a * M_PI * r * r * (1 / p1 + 1 / p2);  // curl of (a e2/p1, -a e1/p2)
  EXPECT_NEAR(w_tables, expected, 0.02 * std::abs(expected));
  EXPECT_NEAR(w_psi, 0.0, 1e-6 * std::abs(expected));
  EXPECT_GT(psi.misfit().rms_N, 10.0) << psi.misfit_text();  // the rotational part is reported
}

TEST(TensionPotential, TablesOnDifferentGridsAreRefused) {
  const Tables a = sample([](double, double) { return 1.0; }, [](double, double) { return 1.0; }, Outside::linear, Outside::linear);
  const Tables b = sample([](double, double) { return 1.0; }, [](double, double) { return 1.0; }, Outside::linear,
                          Outside::linear, -0.01, 0.005, 9, -0.012, 0.004, 12);
  const std::string m = wovenform::testing::message_of([&] { TensionPotential(a.t11, b.t22, p1, p2, "x.h5"); });
  EXPECT_NE(m.find("x.h5"), std::string::npos) << m;
  EXPECT_NE(m.find("different grids"), std::string::npos) << m;
}

TEST(TensionPotential, TablesWhosePotentialIsUnstableAtRestAreRefused) {
  // T11 = k e11 + c e22, T22 = c e11 + k e22 with c > k: a potential, but a saddle at rest (one
  // yarn shortening while the other stretches gives energy back); c < k is stable.
  auto make = [](double c) {
    return sample([c](double x, double y) { return 2e4 * x + c * y; }, [c](double x, double y) { return c * x + 2e4 * y; },
                  Outside::linear, Outside::linear, -0.02, 0.005, 9, -0.02, 0.005, 9);
  };
  const Tables ok = make(1.5e4);
  const TensionPotential stable(ok.t11, ok.t22, p1, p1);
  // (the fit of g = T exp(e) / p between nodes 0.005 apart: within 10 %)
  EXPECT_NEAR(stable.rest_stiffness_min(), 0.5e4 / p1, 0.1 * 0.5e4 / p1);
  EXPECT_NEAR(stable.rest_stiffness_max(), 3.5e4 / p1, 0.1 * 3.5e4 / p1);
  const Tables bad = make(2.5e4);
  const std::string m = wovenform::testing::message_of([&] { TensionPotential(bad.t11, bad.t22, p1, p1, "t.h5"); });
  EXPECT_NE(m.find("t.h5"), std::string::npos) << m;
  EXPECT_NE(m.find("not stable at rest"), std::string::npos) << m;
  EXPECT_NE(m.find("stiffness eigenvalues"), std::string::npos) << m;
  EXPECT_NE(m.find("bilinear"), std::string::npos) << m;
}
