// Rigid tool surfaces: exact distances at known points, normal = gradient of the distance.
#include "macro/tools/rigid_surface.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace wovenform::macro;

namespace {
template <class S>
void check_normal_is_gradient(const S& s, Vec3 lo, Vec3 hi, int n = 300) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(lo.x, hi.x), uy(lo.y, hi.y), uz(lo.z, hi.z);
  const double h = 1e-6;
  int checked = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3 x{ux(rng), uy(rng), uz(rng)};
    const SurfacePoint p = closest(s, x);
    if (std::abs(p.distance) > 3.0) continue;  // only near the surface matters for contact
    const double gx = (closest(s, x + Vec3{h, 0, 0}).distance - closest(s, x - Vec3{h, 0, 0}).distance) / (2 * h);
    const double gy = (closest(s, x + Vec3{0, h, 0}).distance - closest(s, x - Vec3{0, h, 0}).distance) / (2 * h);
    const double gz = (closest(s, x + Vec3{0, 0, h}).distance - closest(s, x - Vec3{0, 0, h}).distance) / (2 * h);
    if (std::abs(std::hypot(gx, gy, gz) - 1) > 1e-3) continue;  // on a ridge of the distance field
    EXPECT_NEAR(p.normal.x, gx, 1e-5);
    EXPECT_NEAR(p.normal.y, gy, 1e-5);
    EXPECT_NEAR(p.normal.z, gz, 1e-5);
    ++checked;
  }
  EXPECT_GT(checked, 20);
}
}  // namespace

TEST(RigidSurface, RoundedBoxPunchDistances) {
  RoundedBoxPunchShape p{{0, 0, 0}, {35, 35, 10}, 8};
  EXPECT_NEAR(closest(p, {0, 0, -2}).distance, 2.0, 1e-12);   // below the bottom face
  EXPECT_NEAR(closest(p, {40, 0, 20}).distance, 5.0, 1e-12);  // beside the wall
  // on the profile fillet: centre of the fillet at (35-8, z=8), radius 8
  const double d = closest(p, {27 + 10 * std::cos(-0.7), 0, 8 + 10 * std::sin(-0.7)}).distance;
  EXPECT_NEAR(d, 2.0, 1e-12);
  EXPECT_LT(closest(p, {0, 0, 1}).distance, 0.0);  // inside
  check_normal_is_gradient(p, {-45, -45, -3}, {45, 45, 20});
}

TEST(RigidSurface, DieOpeningAndBlankHolderDistances) {
  DieOpeningShape die{{0, 0, 0}, {37, 37, 12}, 8};
  EXPECT_NEAR(closest(die, {60, 0, 1.5}).distance, 1.5, 1e-12);  // above the flange
  EXPECT_NEAR(closest(die, {30, 0, -20}).distance, 7.0, 1e-12);  // inside the opening, wall at 37
  EXPECT_LT(closest(die, {60, 0, -1}).distance, 0.0);
  check_normal_is_gradient(die, {-60, -60, -15}, {60, 60, 3});
  DieOpeningShape holder{{0, 0, 1}, {37, 37, 12}, 8, -1};
  EXPECT_NEAR(closest(holder, {60, 0, 0.25}).distance, 0.75, 1e-12);  // below the holder face
  EXPECT_LT(closest(holder, {60, 0, 2}).distance, 0.0);
}

TEST(RigidSurface, HemisphereSphereCylinderPlane) {
  HemispherePunchShape h{{0, 0, 0}, {0, 0, 1}, 75};
  EXPECT_NEAR(closest(h, {0, 0, -80}).distance, 5.0, 1e-12);
  EXPECT_NEAR(closest(h, {80, 0, 30}).distance, 5.0, 1e-12);  // beside the cylinder part
  check_normal_is_gradient(h, {-80, -80, -80}, {80, 80, 20});
  CylinderShape c{{0, 0, 0}, {0, 1, 0}, 10};
  EXPECT_NEAR(closest(c, {0, 5, 12}).distance, 2.0, 1e-12);
  PlaneShape pl{{0, 0, 1}, {0, 0, 1}};
  EXPECT_NEAR(closest(pl, {3, 4, 3}).distance, 2.0, 1e-12);
}

TEST(RigidSurface, TriangulatedPlaneMatchesAnalyticPlane) {
  // a 100 x 100 square in z = 0 made of 2 x 20 x 20 triangles, normal +z
  std::vector<Vec3> nodes;
  std::vector<std::array<int, 3>> tris;
  for (int j = 0; j <= 20; ++j)
    for (int i = 0; i <= 20; ++i) nodes.push_back({-50 + 5.0 * i, -50 + 5.0 * j, 0});
  for (int j = 0; j < 20; ++j)
    for (int i = 0; i < 20; ++i) {
      const int a = j * 21 + i;
      tris.push_back({a, a + 1, a + 22});
      tris.push_back({a, a + 22, a + 21});
    }
  const TriangulatedShape s = make_triangulated(nodes, tris, 5.0, "square");
  EXPECT_NEAR(closest(s, {3.3, -7.1, 1.25}).distance, 1.25, 1e-12);
  EXPECT_NEAR(closest(s, {3.3, -7.1, -0.5}).distance, -0.5, 1e-12);
  EXPECT_NEAR(closest(s, {3.3, -7.1, -0.5}).normal.z, 1.0, 1e-12);
  EXPECT_TRUE(std::isinf(closest(s, {0, 0, 30}).distance));  // beyond the search radius
}
