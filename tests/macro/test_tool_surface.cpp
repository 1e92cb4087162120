/// The tools' triangulations for ParaView: every node on the exact surface, every triangle facing
/// out of the solid, and the areas of the analytic shapes within 1 % of the exact ones.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "macro/tools/tool_surface.hpp"

namespace {
using namespace wovenform::macro;
constexpr double pi = std::numbers::pi;

double area(const SurfaceMesh& m) {
  double a = 0;
  for (const auto& t : m.tris)
    a += 0.5 * norm(cross(m.nodes[t[1]] - m.nodes[t[0]], m.nodes[t[2]] - m.nodes[t[0]]));
  return a;
}

/// Nodes on the surface, triangles facing out (their normal within 20 deg of the exact one at
/// the centroid: arcs are cut in steps of at most 15 deg).
void expect_on_surface_facing_out(const Shape& shape, const SurfaceMesh& m) {
  ASSERT_FALSE(m.tris.empty());
  for (const Vec3& x : m.nodes) {
    const SurfacePoint p = std::visit([&](const auto& s) { return closest(s, x); }, shape);
    ASSERT_NEAR(p.distance, 0, 1e-9) << x.x << " " << x.y << " " << x.z;
  }
  for (const auto& t : m.tris) {
    const Vec3 a = m.nodes[t[0]], b = m.nodes[t[1]], c = m.nodes[t[2]];
    const Vec3 n = cross(b - a, c - a);
    const Vec3 g = (1.0 / 3) * (a + b + c);
    const Vec3 exact = std::visit([&](const auto& s) { return closest(s, g).normal; }, shape);
    ASSERT_GT(dot(n, exact) / norm(n), std::cos(20 * pi / 180))
        << "triangle at " << g.x << " " << g.y << " " << g.z;
  }
}

/// Area enclosed by the offset {sd = r - rc} of a rounded rectangle with core half sizes ca, cb.
double rounded_area(double ca, double cb, double r) {
  return 4 * ca * cb + 4 * r * (ca + cb) + pi * r * r;
}
double rounded_perimeter(double ca, double cb, double r) { return 4 * (ca + cb) + 2 * pi * r; }

const Box3 kRegion{{-150, -150, -40}, {150, 150, 60}};
}  // namespace

TEST(ToolSurface, SphereAndCylinderAreasAndOrientation) {
  const Shape sphere = SphereShape{{1, 2, 3}, 20};
  const SurfaceMesh ms = tool_surface(sphere, kRegion, 1.0);
  expect_on_surface_facing_out(sphere, ms);
  EXPECT_NEAR(area(ms), 4 * pi * 400, 0.01 * 4 * pi * 400);

  const Shape cylinder = CylinderShape{{0, 0, 0}, {0, 0, 1}, 10};
  const SurfaceMesh mc = tool_surface(cylinder, kRegion, 1.0);
  expect_on_surface_facing_out(cylinder, mc);
  EXPECT_NEAR(area(mc), 2 * pi * 10 * 100, 0.01 * 2 * pi * 10 * 100);  // cut at z -40 .. 60
}

TEST(ToolSurface, HemispherePunchUpToTheRegionsTop) {
  const Shape punch = HemispherePunchShape{{0, 0, 10}, {0, 0, 1}, 50};
  const SurfaceMesh m = tool_surface(punch, kRegion, 1.0);
  expect_on_surface_facing_out(punch, m);
  const double exact = 2 * pi * 2500 + 2 * pi * 50 * 50;  // half ball, walls from z 10 to 60
  EXPECT_NEAR(area(m), exact, 0.01 * exact);
}

TEST(ToolSurface, RoundedBoxPunchWithRoundAndSharpBottomCorners) {
  for (const double rc : {15.0, 5.0}) {  // corner radius above and below the profile radius 10
    const double a = 50, b = 40, rp = 10, H = 60 - 2;  // bottom at z 2, walls to the top, 60
    const Shape punch = RoundedBoxPunchShape{{0, 0, 2}, {a, b, rc}, rp, 1};
    const SurfaceMesh m = tool_surface(punch, kRegion, 1.0);
    expect_on_surface_facing_out(punch, m);
    const double ca = a - rc, cb = b - rc;
    // bottom face: the offset -rp (sharp corners when rc < rp); fillet by integration over its
    // arc of the offset curves' perimeter; walls of the footprint's perimeter
    const double bottom = rc >= rp ? rounded_area(ca, cb, rc - rp) : 4 * (a - rp) * (b - rp);
    double fillet = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      const double phi = (i + 0.5) * (pi / 2) / n;
      const double r = rc - rp + rp * std::sin(phi);
      const double P = r >= 0 ? rounded_perimeter(ca, cb, r) : 4 * (ca + cb) + 8 * r;
      fillet += P * rp * (pi / 2) / n;
    }
    const double walls = rounded_perimeter(ca, cb, rc) * (H - rp);
    const double exact = bottom + fillet + walls;
    EXPECT_NEAR(area(m), exact, 0.01 * exact) << "rc " << rc;
  }
}

TEST(ToolSurface, DieOpeningFaceReachesTheRegionAndTurnsIntoTheOpening) {
  for (const int up : {1, -1}) {  // die (face up) and blank holder (face down)
    const double A = 60, rc = 20, rf = 8;
    const Shape die = DieOpeningShape{{0, 0, 0}, {A, A, rc}, rf, up};
    const SurfaceMesh m = tool_surface(die, kRegion, 1.0);
    expect_on_surface_facing_out(die, m);
    // the face reaches the region's sides
    double x_max = 0;
    for (const Vec3& v : m.nodes) x_max = std::max(x_max, std::abs(v.x));
    EXPECT_GE(x_max, 150 - 1e-9);
    // the fillet and the walls: area between the face's inner edge and the region's far end
    const double ca = A - rc;
    double fillet = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      const double phi = (i + 0.5) * (pi / 2) / n;
      fillet += rounded_perimeter(ca, ca, rc + rf - rf * std::sin(phi)) * rf * (pi / 2) / n;
    }
    const double depth = up > 0 ? 40 : 60;  // walls from the fillet's end down to the region
    const double walls = rounded_perimeter(ca, ca, rc) * (depth - rf);
    double gx, gy;  // the face's outline: the offset through the region's corners
    const double face_outer = rounded_rect_distance({A, A, rc}, 150, 150, gx, gy);
    const double face = rounded_area(ca, ca, rc + face_outer) - rounded_area(ca, ca, rc + rf);
    const double exact = face + fillet + walls;
    EXPECT_NEAR(area(m), exact, 0.01 * exact) << "facing " << up;
  }
}
