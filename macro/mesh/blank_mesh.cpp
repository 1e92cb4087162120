#include "macro/mesh/blank_mesh.hpp"

#include <cmath>
#include <map>
#include <numbers>

#include "common/errors.hpp"
#include "common/table1d.hpp"

namespace wovenform::macro {

namespace {
using P2 = std::array<double, 2>;

double polygon_area(const std::vector<P2>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const P2& u = p[i];
    const P2& v = p[(i + 1) % p.size()];
    a += u[0] * v[1] - v[0] * u[1];
  }
  return 0.5 * a;
}

/// Sutherland-Hodgman clip by the half plane s * (p[axis] - c) <= 0.
std::vector<P2> clip(const std::vector<P2>& in, int axis, double c, double s) {
  std::vector<P2> out;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const P2& a = in[i];
    const P2& b = in[(i + 1) % in.size()];
    const double da = s * (a[axis] - c), db = s * (b[axis] - c);
    if (da <= 0) out.push_back(a);
    if ((da < 0 && db > 0) || (da > 0 && db < 0)) {
      const double t = da / (da - db);
      out.push_back({a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])});
    }
  }
  return out;
}
}  // namespace

FabricMesh mesh_rectangle(const BlankSpec& s) {
  using common::InputError;
  using common::to_string_g;
  if (!(s.width_mm > 0) || !(s.length_mm > 0))
    throw InputError("blank: size " + to_string_g(s.width_mm) + " x " + to_string_g(s.length_mm) + " mm, expected positive sizes");
  if (!(s.element_size_mm > 0) || s.element_size_mm > std::min(s.width_mm, s.length_mm))
    throw InputError("blank: element_size_mm = " + to_string_g(s.element_size_mm) +
                     ", expected > 0 and at most the blank's smaller side");
  const double th = s.orientation_deg * std::numbers::pi / 180.0;
  const double c = std::cos(th), sn = std::sin(th);
  FabricMesh m;
  m.warp_dir = {c, sn, 0};
  m.weft_dir = {-sn, c, 0};
  // Step that fits the outline: along x the lattice nodes repeat every h / |cos| (or h / |sin|).
  double h = s.element_size_mm;
  const double period = std::max(std::abs(c), std::abs(sn)) > 1 - 1e-9 ? 1.0
                        : (std::abs(std::abs(c) - std::abs(sn)) < 1e-9 ? std::numbers::sqrt2 : 0.0);
  if (period > 0) {
    const double n = std::max(1.0, std::round(s.width_mm / (period * h)));
    h = s.width_mm / (period * n);
  }
  m.element_size_mm = h;
  const double W = s.width_mm, L = s.length_mm;
  const double x0 = -W / 2, y0 = -L / 2;
  // lattice node (i, j) at corner + i h d1 + j h d2 (2-D, relative to the blank centre)
  auto node_at = [&](long i, long j) { return P2{x0 + h * (i * c - j * sn), y0 + h * (i * sn + j * c)}; };
  // index range covering the rectangle: project the corners on d1, d2
  double imin = 1e300, imax = -1e300, jmin = 1e300, jmax = -1e300;
  for (P2 q : {P2{0, 0}, P2{W, 0}, P2{0, L}, P2{W, L}}) {
    const double a = (q[0] * c + q[1] * sn) / h, b = (-q[0] * sn + q[1] * c) / h;
    imin = std::min(imin, a);
    imax = std::max(imax, a);
    jmin = std::min(jmin, b);
    jmax = std::max(jmax, b);
  }
  // The lattice cells to visit, before any is made: a tiny element size (or a huge blank) would
  // otherwise allocate until the machine gives out, or overflow the cell index.
  const double cells = (imax - imin + 2) * (jmax - jmin + 2);
  if (!(cells <= max_blank_cells))
    throw InputError("blank: element_size_mm = " + to_string_g(s.element_size_mm) + " on " +
                     to_string_g(W) + " x " + to_string_g(L) + " mm gives about " +
                     to_string_g(cells) + " lattice cells, expected at most " +
                     to_string_g(max_blank_cells) + " (an element size of at least " +
                     to_string_g(h * std::sqrt(cells / max_blank_cells)) + " mm)");
  std::map<std::pair<long, long>, int> ids;
  const double key_scale = 1e6 / h;
  auto node_id = [&](P2 p) {
    const std::pair<long, long> key{std::lround((p[0] - x0) * key_scale), std::lround((p[1] - y0) * key_scale)};
    auto it = ids.find(key);
    if (it != ids.end()) return it->second;
    const int id = static_cast<int>(m.x0.size());
    m.x0.push_back({s.center.x + p[0], s.center.y + p[1], s.center.z});
    ids.emplace(key, id);
    return id;
  };
  const double cell = h * h;
  for (long i = static_cast<long>(std::floor(imin - 1e-9)); i < static_cast<long>(std::ceil(imax + 1e-9)); ++i)
    for (long j = static_cast<long>(std::floor(jmin - 1e-9)); j < static_cast<long>(std::ceil(jmax + 1e-9)); ++j) {
      std::vector<P2> poly{node_at(i, j), node_at(i + 1, j), node_at(i + 1, j + 1), node_at(i, j + 1)};
      // snap lattice points that lie on the outline within round-off
      for (auto& p : poly) {
        for (int a = 0; a < 2; ++a) {
          const double lo = a == 0 ? x0 : y0, hi = a == 0 ? x0 + W : y0 + L;
          if (std::abs(p[a] - lo) < 1e-9 * h) p[a] = lo;
          if (std::abs(p[a] - hi) < 1e-9 * h) p[a] = hi;
        }
      }
      poly = clip(poly, 0, x0, -1);
      if (poly.size() >= 3) poly = clip(poly, 0, x0 + W, 1);
      if (poly.size() >= 3) poly = clip(poly, 1, y0, -1);
      if (poly.size() >= 3) poly = clip(poly, 1, y0 + L, 1);
      if (poly.size() < 3) continue;
      // drop repeated points left by clipping exactly through a vertex
      std::vector<P2> q;
      for (const P2& p : poly)
        if (q.empty() || std::hypot(p[0] - q.back()[0], p[1] - q.back()[1]) > 1e-9 * h) q.push_back(p);
      while (q.size() > 1 && std::hypot(q.front()[0] - q.back()[0], q.front()[1] - q.back()[1]) <= 1e-9 * h) q.pop_back();
      if (q.size() < 3) continue;
      const double area = polygon_area(q);
      if (area < 1e-9 * cell) continue;
      if (q.size() == 4 && std::abs(area - cell) < 1e-9 * cell && !s.triangles) {
        m.quads.push_back({node_id(q[0]), node_id(q[1]), node_id(q[2]), node_id(q[3])});
        continue;
      }
      for (std::size_t k = 1; k + 1 < q.size(); ++k) {
        const double ta = polygon_area({q[0], q[k], q[k + 1]});
        if (ta < 0.02 * cell && !(s.triangles && q.size() == 4)) {
          m.dropped_area_mm2 += ta;
          continue;
        }
        m.tris.push_back({node_id(q[0]), node_id(q[k]), node_id(q[k + 1])});
        m.tri_warp.push_back(m.warp_dir);
        m.tri_weft.push_back(m.weft_dir);
      }
    }
  // nodes only used by dropped slivers do not exist: node_id is only called for kept elements
  return m;
}

}  // namespace wovenform::macro
