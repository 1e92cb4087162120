#include <algorithm>
#include <cmath>

#include "common/errors.hpp"
#include "common/table1d.hpp"
#include "macro/elements/woven_quad4.hpp"
#include "macro/elements/woven_tri3.hpp"

namespace wovenform::macro {

namespace {
using common::to_string_g;
double angle_between(Vec3 a, Vec3 b) {
  return std::atan2(norm(cross(a, b)), dot(a, b));
}
}  // namespace

QuadRef make_quad_ref(const std::array<Vec3, 4>& X, double p1, double p2) {
  // shape-function derivatives of nodes (-1,-1), (1,-1), (1,1), (-1,1)
  const double s1[4] = {-1, 1, 1, -1}, s2[4] = {-1, -1, 1, 1};
  const double xi[2] = {-quad_gauss, quad_gauss};
  QuadRef r{};
  Vec3 g1[2], g2[2];
  for (int b = 0; b < 2; ++b) {  // N^k_,1(xi2) = s1_k (1 + s2_k xi2) / 4
    Vec3 g{0, 0, 0};
    double d[4];
    for (int k = 0; k < 4; ++k) {
      d[k] = s1[k] * (1 + s2[k] * xi[b]) / 4;
      g = g + d[k] * X[k];
    }
    const double L = norm(g);
    if (!(L > 1e-12)) throw common::InputError("woven quadrilateral: warp edge of zero length, expected a non-degenerate element");
    for (int k = 0; k < 4; ++k) r.c[b][k] = d[k] / L;
    g1[b] = g;
  }
  for (int a = 0; a < 2; ++a) {  // N^k_,2(xi1) = s2_k (1 + s1_k xi1) / 4
    Vec3 g{0, 0, 0};
    double d[4];
    for (int k = 0; k < 4; ++k) {
      d[k] = s2[k] * (1 + s1[k] * xi[a]) / 4;
      g = g + d[k] * X[k];
    }
    const double L = norm(g);
    if (!(L > 1e-12)) throw common::InputError("woven quadrilateral: weft edge of zero length, expected a non-degenerate element");
    for (int k = 0; k < 4; ++k) r.c[2 + a][k] = d[k] / L;
    g2[a] = g;
  }
  r.area0 = 0;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) {
      const double J = norm(cross(g1[b], g2[a]));  // Gauss weight 1
      if (!(J > 1e-12)) throw common::InputError("woven quadrilateral: zero area at a sampling point, expected a non-degenerate element");
      const int p = 2 * a + b;
      r.w1[p] = J / p1;
      r.w2[p] = J / p2;
      r.wc[p] = J / (p1 * p2);
      r.theta0[p] = angle_between(g1[b], g2[a]);
      r.area0 += J;
    }
  return r;
}

QuadBatch make_quad_batch(const QuadRef* r, int count) {
  QuadBatch b;
  for (int i = 0; i < lane_count; ++i) {
    const bool real = i < count;
    const QuadRef& q = r[real ? i : 0];
    const double w = real ? 1.0 : 0.0;
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) b.c[j][k][i] = q.c[j][k];
    for (int p = 0; p < 4; ++p) {
      b.w1[p][i] = w * q.w1[p];
      b.w2[p][i] = w * q.w2[p];
      b.wc[p][i] = w * q.wc[p];
      b.theta0[p][i] = q.theta0[p];
    }
    b.area0[i] = w * q.area0;
  }
  return b;
}

TriRef make_tri_ref(const std::array<Vec3, 3>& X, Vec3 d1, Vec3 d2, double p1, double p2) {
  const Vec3 a = X[1] - X[0], b = X[2] - X[0];
  const Vec3 n = cross(a, b);
  const double twoA = norm(n);
  if (!(twoA > 1e-12)) throw common::InputError("woven triangle: zero area, expected a non-degenerate element");
  // grad N_k = (n x edge opposite k) / (2A)^2 * ... : gradient of the barycentric coordinate k
  const Vec3 nh = (1.0 / twoA) * n;
  const Vec3 e0 = X[2] - X[1], e1 = X[0] - X[2], e2 = X[1] - X[0];
  const Vec3 gN[3] = {(1.0 / twoA) * cross(nh, e0), (1.0 / twoA) * cross(nh, e1),
                      (1.0 / twoA) * cross(nh, e2)};
  // directions projected in the plane and normalized
  auto in_plane = [&](Vec3 d, const char* what) {
    d = d - dot(d, nh) * nh;
    const double L = norm(d);
    if (!(L > 1e-9)) throw common::InputError(std::string("woven triangle: ") + what + " yarn direction normal to the element, expected an in-plane direction");
    return (1.0 / L) * d;
  };
  d1 = in_plane(d1, "warp");
  d2 = in_plane(d2, "weft");
  TriRef r{};
  for (int k = 0; k < 3; ++k) {
    r.c1[k] = dot(gN[k], d1);
    r.c2[k] = dot(gN[k], d2);
  }
  r.area0 = 0.5 * twoA;
  r.w1 = r.area0 / p1;
  r.w2 = r.area0 / p2;
  r.wc = r.area0 / (p1 * p2);
  r.theta0 = angle_between(d1, d2);
  return r;
}

}  // namespace wovenform::macro
