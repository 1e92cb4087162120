#include "macro/drape/fishnet.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "common/errors.hpp"
#include "common/table1d.hpp"

namespace wovenform::macro {

using common::InputError;
using common::NumericalError;

namespace {
Vec3 unit(Vec3 a) { return (1.0 / norm(a)) * a; }

Vec3 tangent_part(Vec3 d, Vec3 n) { return d - dot(d, n) * n; }

std::string str(Vec3 p) {
  return "(" + common::to_string_g(p.x) + ", " + common::to_string_g(p.y) + ", " +
         common::to_string_g(p.z) + ")";
}

/// Root of g(s) = f(curve(s)) nearest s0 by Newton (derivative from the normal), with a bracketing
/// scan over [lo, hi] as the fallback. Returns false without a root.
template <class Curve, class Deriv>
bool solve_on_curve(const DrapeSurface& surf, Curve curve, Deriv deriv, double s0, double lo,
                    double hi, double tol, double& s_out, Vec3& p_out) {
  double s = s0;
  for (int it = 0; it < 25; ++it) {
    const Vec3 p = curve(s);
    const SurfacePoint q = surf.at(p);
    if (!std::isfinite(q.distance)) break;
    if (std::abs(q.distance) < tol) {
      s_out = s;
      p_out = p;
      return s >= lo && s <= hi;
    }
    const double dg = dot(q.normal, deriv(s));
    if (std::abs(dg) < 1e-12) break;
    const double ds = std::clamp(-q.distance / dg, -0.25, 0.25);
    s += ds;
    if (s < lo || s > hi) break;
  }
  // fallback: scan outwards from s0 for the sign change nearest to it, then bisect
  const int n = 64;
  auto g = [&](double t) { return surf.at(curve(t)).distance; };
  const double g0 = g(s0);
  if (!std::isfinite(g0)) return false;
  for (int k = 1; k <= n; ++k) {
    for (int side : {1, -1}) {
      const double a = s0 + side * (k - 1) * (hi - lo) / n, b = s0 + side * k * (hi - lo) / n;
      if (b < lo || b > hi) continue;
      double ga = g(a), gb = g(b);
      if (!std::isfinite(ga) || !std::isfinite(gb) || ga * gb > 0) continue;
      double x0 = a, x1 = b;
      for (int it = 0; it < 80 && std::abs(x1 - x0) > 1e-15; ++it) {
        const double xm = 0.5 * (x0 + x1), gm = g(xm);
        if ((gm <= 0) == (ga <= 0)) {
          x0 = xm;
          ga = gm;
        } else {
          x1 = xm;
        }
      }
      s_out = 0.5 * (x0 + x1);
      p_out = curve(s_out);
      return true;
    }
  }
  return false;
}
}  // namespace

Vec3 project_to_surface(const DrapeSurface& s, Vec3 x) {
  for (int it = 0; it < 60; ++it) {
    const SurfacePoint p = s.at(x);
    if (!std::isfinite(p.distance)) break;
    x = x - p.distance * p.normal;
    if (std::abs(p.distance) < 1e-11) return x;
  }
  throw NumericalError("drape: could not project the point " + str(x) + " onto the surface");
}

Vec3 ray_to_surface(const DrapeSurface& s, Vec3 x0, Vec3 dir, double reach_mm, double step_mm) {
  dir = unit(dir);
  auto g = [&](double t) { return s.at(x0 + t * dir).distance; };
  double a = reach_mm, ga = g(a);
  for (double b = reach_mm - step_mm; b >= -reach_mm; b -= step_mm) {
    const double gb = g(b);
    if (std::isfinite(ga) && std::isfinite(gb) && ga > 0 && gb <= 0) {
      for (int it = 0; it < 100 && a - b > 1e-13; ++it) {
        const double m = 0.5 * (a + b);
        (g(m) > 0 ? a : b) = m;
      }
      return project_to_surface(s, x0 + (0.5 * (a + b)) * dir);
    }
    a = b;
    ga = gb;
  }
  throw NumericalError("drape: the line through " + str(x0) + " along " + str(dir) +
                       " does not meet the surface within " + common::to_string_g(reach_mm) +
                       " mm");
}

Fishnet drape_fishnet(const DrapeSurface& surf, const FishnetSpec& spec) {
  if (!(spec.cell_mm > 0))
    throw InputError("drape: cell size must be > 0 mm, got " + common::to_string_g(spec.cell_mm));
  if (spec.i_min > 0 || spec.i_max < 0 || spec.j_min > 0 || spec.j_max < 0)
    throw InputError("drape: the node index ranges must contain the start node (0, 0)");
  const double h = spec.cell_mm, tol = 1e-10 * std::max(1.0, h);
  const int ni = spec.i_max - spec.i_min + 1, nj = spec.j_max - spec.j_min + 1;
  std::vector<Vec3> X(static_cast<std::size_t>(ni) * nj);
  std::vector<Vec3> N(X.size());
  std::vector<char> ok(X.size(), 0);
  auto id = [&](int i, int j) {
    return static_cast<std::size_t>(i - spec.i_min) +
           static_cast<std::size_t>(ni) * (j - spec.j_min);
  };
  std::size_t failed = 0;
  auto accept = [&](int i, int j, Vec3 p) {
    if (spec.keep && !spec.keep(i, j, p)) return;
    const std::size_t k = id(i, j);
    X[k] = p;
    N[k] = surf.at(p).normal;
    ok[k] = 1;
  };

  Fishnet net;
  const Vec3 p0 = project_to_surface(surf, spec.start);
  const Vec3 n0 = surf.at(p0).normal;
  const Vec3 tw = tangent_part(spec.warp_dir, n0), tf = tangent_part(spec.weft_dir, n0);
  if (!(norm(tw) > 1e-9 * norm(spec.warp_dir)) || !(norm(tf) > 1e-9 * norm(spec.weft_dir)))
    throw InputError("drape: a start direction is normal to the surface at the start node " +
                     str(p0));
  net.start = p0;
  net.warp_dir = unit(tw);
  net.weft_dir = unit(tf);
  if (std::abs(dot(net.warp_dir, net.weft_dir)) > 1 - 1e-9)
    throw InputError("drape: the warp and weft start directions are parallel on the surface");
  accept(0, 0, p0);
  if (!ok[id(0, 0)])
    throw InputError("drape: the start node " + str(p0) + " is outside the drape region");

  // generators: discrete geodesics by normal-section steps (chord h in the plane of t and n)
  auto walk = [&](Vec3 t, int di, int dj, int steps) {
    Vec3 q = p0, n = n0;
    double alpha = 0;
    for (int s = 1; s <= steps; ++s) {
      const int i = di * s, j = dj * s;
      auto curve = [&](double a) { return q + h * (std::cos(a) * t + std::sin(a) * n); };
      auto deriv = [&](double a) { return h * (-std::sin(a) * t + std::cos(a) * n); };
      double a_new;
      Vec3 p;
      if (!solve_on_curve(surf, curve, deriv, alpha, -1.45, 1.45, tol, a_new, p)) {
        ++failed;
        return;
      }
      accept(i, j, p);
      if (!ok[id(i, j)]) return;
      alpha = a_new;
      const Vec3 np = N[id(i, j)];
      const Vec3 tc = tangent_part(unit(p - q), np);
      if (!(norm(tc) > 1e-12)) {
        ok[id(i, j)] = 0;
        ++failed;
        return;
      }
      t = unit(tc);
      q = p;
      n = np;
    }
  };
  walk(net.warp_dir, 1, 0, spec.i_max);
  walk(-1.0 * net.warp_dir, -1, 0, -spec.i_min);
  walk(net.weft_dir, 0, 1, spec.j_max);
  walk(-1.0 * net.weft_dir, 0, -1, -spec.j_min);

  // cells, quadrant by quadrant, row by row: node (i,j) from (i-si,j), (i,j-sj), diagonal
  // (i-si,j-sj)
  const double max_cos = std::sin(spec.max_shear_deg * std::numbers::pi / 180);
  for (int si : {1, -1})
    for (int sj : {1, -1}) {
      const int na = si > 0 ? spec.i_max : -spec.i_min, nb = sj > 0 ? spec.j_max : -spec.j_min;
      for (int b = 1; b <= nb; ++b)
        for (int a = 1; a <= na; ++a) {
          const int i = si * a, j = sj * b;
          const std::size_t kA = id(i - si, j), kB = id(i, j - sj), kC = id(i - si, j - sj);
          if (!ok[kA] || !ok[kB] || !ok[kC]) continue;
          const Vec3 A = X[kA], B = X[kB], C = X[kC];
          const double d = norm(B - A);
          if (!(d < 2 * h * (1 - 1e-12))) {
            ++failed;
            continue;
          }
          const Vec3 m = 0.5 * (A + B), e = (1.0 / d) * (B - A);
          const double r = std::sqrt(h * h - 0.25 * d * d);
          Vec3 u = tangent_part(m - C, e);
          if (!(norm(u) > 1e-12 * h)) u = cross(N[kA], e);
          u = unit(u);
          const Vec3 v = cross(e, u);
          auto curve = [&](double t) { return m + r * (std::cos(t) * u + std::sin(t) * v); };
          auto deriv = [&](double t) { return r * (-std::sin(t) * u + std::cos(t) * v); };
          double beta;
          Vec3 p;
          if (!solve_on_curve(surf, curve, deriv, 0.0, -1.5, 1.5, tol, beta, p)) {
            ++failed;
            continue;
          }
          // crossing angle at the new node: warp segment A->P against weft segment B->P
          const double c = dot(unit(p - A), unit(p - B));
          if (std::abs(c) > max_cos) {
            ++failed;
            continue;
          }
          accept(i, j, p);
        }
    }

  // compact numbering and cells
  std::vector<int> nid(X.size(), -1);
  for (int j = spec.j_min; j <= spec.j_max; ++j)
    for (int i = spec.i_min; i <= spec.i_max; ++i)
      if (ok[id(i, j)]) {
        nid[id(i, j)] = static_cast<int>(net.x.size());
        net.x.push_back(X[id(i, j)]);
        net.node_ij.push_back({i, j});
      }
  const double q = 1 / std::sqrt(3.0);
  for (int j = spec.j_min; j < spec.j_max; ++j)
    for (int i = spec.i_min; i < spec.i_max; ++i) {
      const std::array<std::size_t, 4> k{id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)};
      if (!ok[k[0]] || !ok[k[1]] || !ok[k[2]] || !ok[k[3]]) continue;
      const Vec3 x1 = X[k[0]], x2 = X[k[1]], x3 = X[k[2]], x4 = X[k[3]];
      double g = 0;
      for (double xi2 : {-q, q})
        for (double xi1 : {-q, q}) {
          const Vec3 g1 = unit((1 - xi2) * (x2 - x1) + (1 + xi2) * (x3 - x4));
          const Vec3 g2 = unit((1 - xi1) * (x4 - x1) + (1 + xi1) * (x3 - x2));
          g += 0.25 * std::asin(std::clamp(dot(g1, g2), -1.0, 1.0));  // pi/2 - angle(g1, g2)
        }
      double e = 0;
      for (auto [a, b] : {std::pair{x1, x2}, {x4, x3}, {x1, x4}, {x2, x3}})
        e = std::max(e, std::abs(std::log(norm(b - a) / h)));
      net.quads.push_back({nid[k[0]], nid[k[1]], nid[k[2]], nid[k[3]]});
      net.cell_ij.push_back({i, j});
      net.gamma_rad.push_back(g);
      net.yarn_strain_max.push_back(e);
    }
  net.requested_nodes = X.size();
  net.unplaced_nodes = X.size() - net.x.size();
  net.failed_nodes = failed;
  return net;
}

double shear_minimising_rotation(const DrapeSurface& s, const FishnetSpec& spec) {
  const Vec3 p0 = project_to_surface(s, spec.start);
  const Vec3 n = s.at(p0).normal;
  const Vec3 tw = unit(tangent_part(spec.warp_dir, n)), tf = unit(tangent_part(spec.weft_dir, n));
  const double gmax = spec.max_shear_deg * std::numbers::pi / 180;
  auto cost = [&](double phi) {
    FishnetSpec sp = spec;
    sp.start = p0;
    sp.warp_dir = std::cos(phi) * tw + std::sin(phi) * cross(n, tw);
    sp.weft_dir = std::cos(phi) * tf + std::sin(phi) * cross(n, tf);
    const Fishnet f = drape_fishnet(s, sp);
    double j = 0;
    for (double g : f.gamma_rad) j += g * g;
    // a node the net cannot place counts as locked: otherwise failing would look attractive
    j += static_cast<double>(f.failed_nodes) * gmax * gmax;
    return j / std::max<double>(1, static_cast<double>(f.gamma_rad.size()));
  };
  const double deg = std::numbers::pi / 180;
  double best = 0, jbest = std::numeric_limits<double>::infinity();
  for (int k = -9; k <= 9; ++k) {
    const double j = cost(5 * k * deg);
    if (j < jbest - 1e-15) {
      jbest = j;
      best = 5 * k * deg;
    }
  }
  double a = std::max(best - 5 * deg, -45 * deg), b = std::min(best + 5 * deg, 45 * deg);
  const double r = 0.5 * (std::sqrt(5.0) - 1);
  double c = b - r * (b - a), d = a + r * (b - a), jc = cost(c), jd = cost(d);
  for (int it = 0; it < 14; ++it) {
    if (jc < jd) {
      b = d;
      d = c;
      jd = jc;
      c = b - r * (b - a);
      jc = cost(c);
    } else {
      a = c;
      c = d;
      jc = jd;
      d = a + r * (b - a);
      jd = cost(d);
    }
  }
  const double phi = 0.5 * (a + b);
  return cost(phi) < jbest ? phi : best;
}

}  // namespace wovenform::macro
