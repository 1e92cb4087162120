#include "macro/tools/tool_surface.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace wovenform::macro {

namespace {

constexpr double kMaxArcStep = 15 * std::numbers::pi / 180;

Vec3 unit_of(Vec3 v) {
  const double n = norm(v);
  return n > 0 ? (1 / n) * v : v;
}

/// Two unit vectors completing `axis` (unit) to a right-handed frame (e1, e2, axis).
std::array<Vec3, 2> frame_of(Vec3 axis) {
  const Vec3 t = std::abs(axis.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 e1 = unit_of(t - dot(t, axis) * axis);
  return {e1, cross(axis, e1)};
}

std::array<Vec3, 8> corners(const Box3& b) {
  std::array<Vec3, 8> c;
  for (int i = 0; i < 8; ++i)
    c[i] = {i & 1 ? b.hi.x : b.lo.x, i & 2 ? b.hi.y : b.lo.y, i & 4 ? b.hi.z : b.lo.z};
  return c;
}

/// Steps of an arc of `angle` at radius r: chords of about `size`, at most 15 deg each.
int arc_steps(double angle, double r, double size) {
  const int by_size = static_cast<int>(std::ceil(std::abs(angle) * std::max(r, 0.0) / size));
  const int by_angle = static_cast<int>(std::ceil(std::abs(angle) / kMaxArcStep));
  return std::clamp(std::max(by_size, by_angle), 1, 256);
}

/// Values from a to b in steps of at most `size` (a and b included).
std::vector<double> spaced(double a, double b, double size) {
  const int n = std::max(1, static_cast<int>(std::ceil(std::abs(b - a) / size)));
  std::vector<double> v;
  for (int i = 0; i <= n; ++i) v.push_back(a + (b - a) * i / n);
  return v;
}

/// A surface swept as rows of closed rings: row i, station j -> nodes[i * n + j]; neighbouring
/// rows are joined by two triangles per station. `fan_first` / `fan_last`: the first or last
/// row closes on one point (a pole or a face's centre) given as its own node.
struct RingGrid {
  std::vector<std::vector<Vec3>> rows;
  bool fan_first = false, fan_last = false;
  Vec3 first_point{}, last_point{};
};

SurfaceMesh mesh_of(const RingGrid& g) {
  SurfaceMesh m;
  const int n = static_cast<int>(g.rows.front().size());
  for (const auto& r : g.rows) m.nodes.insert(m.nodes.end(), r.begin(), r.end());
  const int rows = static_cast<int>(g.rows.size());
  for (int i = 0; i + 1 < rows; ++i)
    for (int j = 0; j < n; ++j) {
      const int a = i * n + j, b = i * n + (j + 1) % n, c = a + n, d = b + n;
      m.tris.push_back({a, b, d});
      m.tris.push_back({a, d, c});
    }
  auto fan = [&](Vec3 p, int row) {
    const int centre = static_cast<int>(m.nodes.size());
    m.nodes.push_back(p);
    for (int j = 0; j < n; ++j) m.tris.push_back({centre, row * n + j, row * n + (j + 1) % n});
  };
  if (g.fan_first) fan(g.first_point, 0);
  if (g.fan_last) fan(g.last_point, rows - 1);
  return m;
}

/// Drops triangles of no area (sharp corners swept at zero radius, poles) and turns every
/// triangle to face the way the shape's outward normal does at its centroid.
template <class S>
SurfaceMesh oriented(SurfaceMesh m, const S& shape) {
  std::vector<std::array<int, 3>> kept;
  for (auto t : m.tris) {
    const Vec3 a = m.nodes[t[0]], b = m.nodes[t[1]], c = m.nodes[t[2]];
    const Vec3 n = cross(b - a, c - a);
    const double scale = std::max({dot(b - a, b - a), dot(c - a, c - a), 1e-300});
    if (norm(n) <= 1e-12 * scale) continue;
    if (dot(n, closest(shape, (1.0 / 3) * (a + b + c)).normal) < 0) std::swap(t[1], t[2]);
    kept.push_back(t);
  }
  m.tris = std::move(kept);
  return m;
}

/// Stations around a rounded rectangle's family of offset curves {sd = const}: the quarter arcs
/// about the four corners of the core rectangle (a - rc, b - rc), joined by straight edges.
/// Evaluated at any sd, so that rows at different offsets line up station by station.
class RectStations {
 public:
  RectStations(const RoundedRect& r, double sd_max, double size) : r_(r) {
    const double ca = r.a - r.rc, cb = r.b - r.rc;
    const int arc = arc_steps(std::numbers::pi / 2, r.rc + std::max(sd_max, 0.0), size);
    const int sx[4] = {1, -1, -1, 1}, sy[4] = {1, 1, -1, -1};
    for (int k = 0; k < 4; ++k) {
      const double start = k * std::numbers::pi / 2;
      for (int i = 0; i <= arc; ++i)
        st_.push_back({sx[k], sy[k], sx[k] * ca, sy[k] * cb,
                       start + (std::numbers::pi / 2) * i / arc, -1});
      // the straight edge to the next corner: along x after corners 0 and 2, along y after 1, 3
      const double length = 2 * (k % 2 == 0 ? ca : cb);
      const int n = std::max(1, static_cast<int>(std::ceil(length / size)));
      for (int i = 1; i < n; ++i) st_.push_back({0, 0, 0, 0, 0, static_cast<double>(i) / n});
    }
  }
  std::size_t size() const { return st_.size(); }
  /// Station j on the curve sd (2-D, about the rectangle's centre).
  std::array<double, 2> at(std::size_t j, double sd) const {
    const Station& s = st_[j];
    if (s.t < 0) return corner(s, sd);
    // between the last arc point of corner k and the first of corner k + 1
    std::size_t before = j, after = j;
    while (st_[before].t >= 0) --before;
    while (st_[after % st_.size()].t >= 0) ++after;
    const auto p = corner(st_[before], sd), q = corner(st_[after % st_.size()], sd);
    return {p[0] + s.t * (q[0] - p[0]), p[1] + s.t * (q[1] - p[1])};
  }

 private:
  struct Station {
    int sx, sy;               ///< the corner's quadrant
    double cx, cy, theta, t;  ///< t >= 0: a point of a straight edge (fraction along it)
  };
  std::array<double, 2> corner(const Station& s, double sd) const {
    const double rad = r_.rc + sd;
    if (rad >= 0) return {s.cx + rad * std::cos(s.theta), s.cy + rad * std::sin(s.theta)};
    // inside the core rectangle the level set has sharp corners
    return {s.cx + rad * s.sx, s.cy + rad * s.sy};
  }
  RoundedRect r_;
  std::vector<Station> st_;
};

/// The largest signed distance to the rectangle over the region's corners (the footprint a
/// flat face must cover there).
double farthest_sd(const RoundedRect& r, Vec3 centre, const Box3& region) {
  double d = 0, gx, gy;
  for (const Vec3& c : corners(region))
    d = std::max(d, rounded_rect_distance(r, c.x - centre.x, c.y - centre.y, gx, gy));
  return d;
}

/// Height range of the region along up_sign * z about z0.
std::array<double, 2> heights(const Box3& region, double z0, int up_sign) {
  const double a = up_sign * (region.lo.z - z0), b = up_sign * (region.hi.z - z0);
  return {std::min(a, b), std::max(a, b)};
}

/// A profile (sd, h) swept along the rounded rectangle's offset curves; the corner arcs are cut
/// for chords of about `size` on the offset arc_sd (a flat face's far outline needs no more
/// than the 15 deg steps).
RingGrid rect_sweep(const RoundedRect& r, Vec3 centre, int up_sign,
                    const std::vector<std::array<double, 2>>& profile, double arc_sd, double size) {
  const RectStations st(r, arc_sd, size);
  RingGrid g;
  for (const auto& [sd, h] : profile) {
    std::vector<Vec3> row;
    for (std::size_t j = 0; j < st.size(); ++j) {
      const auto p = st.at(j, sd);
      row.push_back({centre.x + p[0], centre.y + p[1], centre.z + up_sign * h});
    }
    g.rows.push_back(std::move(row));
  }
  return g;
}

SurfaceMesh surface(const PlaneShape& s, const Box3& region, double) {
  const auto [e1, e2] = frame_of(s.normal);
  double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
  for (const Vec3& c : corners(region)) {
    const Vec3 d = c - s.point;
    u0 = std::min(u0, dot(d, e1)), u1 = std::max(u1, dot(d, e1));
    v0 = std::min(v0, dot(d, e2)), v1 = std::max(v1, dot(d, e2));
  }
  SurfaceMesh m;
  for (auto [u, v] : {std::array{u0, v0}, {u1, v0}, {u1, v1}, {u0, v1}})
    m.nodes.push_back(s.point + u * e1 + v * e2);
  m.tris = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

/// A surface of revolution about `axis` through `centre`: profile (radius, height along axis).
RingGrid revolution(Vec3 centre, Vec3 axis, const std::vector<std::array<double, 2>>& profile,
                    double size) {
  double r_max = 0;
  for (const auto& p : profile) r_max = std::max(r_max, p[0]);
  const auto [e1, e2] = frame_of(axis);
  const int n = arc_steps(2 * std::numbers::pi, r_max, size);
  RingGrid g;
  for (const auto& [rho, t] : profile) {
    std::vector<Vec3> row;
    for (int j = 0; j < n; ++j) {
      const double th = 2 * std::numbers::pi * j / n;
      row.push_back(centre + t * axis + rho * (std::cos(th) * e1 + std::sin(th) * e2));
    }
    g.rows.push_back(std::move(row));
  }
  return g;
}

/// Quarter or half arcs of a circle of radius R about the origin of a (radius, height) profile.
std::vector<std::array<double, 2>> arc_profile(double R, double from, double to, double size) {
  std::vector<std::array<double, 2>> p;
  const int n = arc_steps(to - from, R, size);
  for (int i = 0; i <= n; ++i) {
    const double phi = from + (to - from) * i / n;
    p.push_back({R * std::sin(phi), -R * std::cos(phi)});
  }
  return p;
}

std::array<double, 2> axial_range(Vec3 point, Vec3 axis, const Box3& region) {
  double lo = 1e300, hi = -1e300;
  for (const Vec3& c : corners(region)) {
    lo = std::min(lo, dot(c - point, axis));
    hi = std::max(hi, dot(c - point, axis));
  }
  return {lo, hi};
}

SurfaceMesh surface(const SphereShape& s, const Box3&, double size) {
  auto p = arc_profile(s.radius, 0, std::numbers::pi, size);
  p = std::vector<std::array<double, 2>>(p.begin() + 1, p.end() - 1);  // the poles: fans
  RingGrid g = revolution(s.center, {0, 0, 1}, p, size);
  g.fan_first = g.fan_last = true;
  g.first_point = s.center - Vec3{0, 0, s.radius};
  g.last_point = s.center + Vec3{0, 0, s.radius};
  return mesh_of(g);
}

SurfaceMesh surface(const CylinderShape& s, const Box3& region, double size) {
  const auto [lo, hi] = axial_range(s.point, s.axis, region);
  std::vector<std::array<double, 2>> p;
  for (double t : spaced(lo, hi, std::max(hi - lo, size))) p.push_back({s.radius, t});
  return mesh_of(revolution(s.point, s.axis, p, size));
}

SurfaceMesh surface(const HemispherePunchShape& s, const Box3& region, double size) {
  auto p = arc_profile(s.radius, 0, std::numbers::pi / 2, size);
  p.erase(p.begin());  // the pole: a fan
  const double top = std::max(axial_range(s.center, s.axis, region)[1], size);
  p.push_back({s.radius, top});
  RingGrid g = revolution(s.center, s.axis, p, size);
  g.fan_first = true;
  g.first_point = s.center - s.radius * s.axis;
  return mesh_of(g);
}

SurfaceMesh surface(const RoundedBoxPunchShape& s, const Box3& region, double size) {
  // bottom face (a fan from its centre), the profile fillet, the walls up to the region's top
  std::vector<std::array<double, 2>> p;
  const int n = arc_steps(std::numbers::pi / 2, s.rp, size);
  for (int i = 0; i <= n; ++i) {
    const double phi = (std::numbers::pi / 2) * i / n;
    p.push_back({-s.rp + s.rp * std::sin(phi), s.rp - s.rp * std::cos(phi)});
  }
  const double top = std::max(heights(region, s.bottom.z, s.up_sign)[1], s.rp + size);
  p.push_back({0, top});
  RingGrid g = rect_sweep(s.rect, s.bottom, s.up_sign, p, 0, size);
  g.fan_first = true;
  g.first_point = s.bottom;
  return mesh_of(g);
}

SurfaceMesh surface(const DieOpeningShape& s, const Box3& region, double size) {
  // the face out to the region's corners, the fillet into the opening, its walls down
  std::vector<std::array<double, 2>> p;
  p.push_back({std::max(farthest_sd(s.rect, s.top, region), s.rf + size), 0});
  const int n = arc_steps(std::numbers::pi / 2, s.rf, size);
  for (int i = 0; i <= n; ++i) {
    const double phi = (std::numbers::pi / 2) * i / n;
    p.push_back({s.rf - s.rf * std::sin(phi), -s.rf + s.rf * std::cos(phi)});
  }
  const double bottom = std::min(heights(region, s.top.z, s.up_sign)[0], -s.rf - size);
  p.push_back({0, bottom});
  return mesh_of(rect_sweep(s.rect, s.top, s.up_sign, p, s.rf, size));
}

SurfaceMesh surface(const TriangulatedShape& s, const Box3&, double) {
  return {s.nodes, s.tris};
}

}  // namespace

SurfaceMesh tool_surface(const Shape& shape, const Box3& region, double size_mm) {
  const double size = std::max(size_mm, 1e-3);
  return std::visit(
      [&](const auto& s) {
        SurfaceMesh m = surface(s, region, size);
        if constexpr (std::is_same_v<std::decay_t<decltype(s)>, TriangulatedShape>)
          return m;
        else
          return oriented(std::move(m), s);
      },
      shape);
}

}  // namespace wovenform::macro
