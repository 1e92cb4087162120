#include "meso/mesh/cell_mesh.hpp"

#include "common/errors.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

namespace wovenform::meso {
namespace {

/// Where one yarn lives in the node array: nodes of slice k, section point p at
/// first_node + k * n_section + p, slices 0..n_slices (the last one is slice 0 shifted by a period).
struct YarnLayout {
  bool warp = true;
  int index = 0;
  int first_node = 0;
  int n_section = 0;
  int n_slices = 0;  ///< hexahedra along the yarn
  double ds = 0;     ///< slice step along the yarn axis [mm]
  const SectionMesh* section = nullptr;
  int node(int k, int p) const { return first_node + k * n_section + p; }
};

std::vector<YarnLayout> layouts(const CellGeometry& g, const SectionMesh& sw, const SectionMesh& sf) {
  const auto& s = g.spec;
  const int na = s.mesh.elements_between_crossovers;
  std::vector<YarnLayout> out;
  int first = 0;
  for (int i = 0; i < s.n_warp(); ++i) {
    YarnLayout l{true, i, first, static_cast<int>(sw.points.size()), s.n_weft() * na,
                 s.weft.spacing_mm / na, &sw};
    first += (l.n_slices + 1) * l.n_section;
    out.push_back(l);
  }
  for (int j = 0; j < s.n_weft(); ++j) {
    YarnLayout l{false, j, first, static_cast<int>(sf.points.size()), s.n_warp() * na,
                 s.warp.spacing_mm / na, &sf};
    first += (l.n_slices + 1) * l.n_section;
    out.push_back(l);
  }
  return out;
}

/// Points on the boundary arc around the tip at +eta, from (yc, -tau(yc)) to (yc, +tau(yc)),
/// n segments equal in arc length (n even: the tip is a node).
std::vector<Eigen::Vector2d> tip_arc(const YarnFamilySpec& f, double yc, int n) {
  const double a = 0.5 * f.width_mm;
  const int dense = 2000;
  std::vector<Eigen::Vector2d> upper;  // from (yc, tau) to the tip (a, 0); eta = a sin(phi)
  const double phi0 = std::asin(yc / a);
  for (int k = 0; k <= dense; ++k) {
    const double phi = phi0 + (0.5 * std::numbers::pi - phi0) * k / dense;
    const double eta = k == dense ? a : a * std::sin(phi);
    upper.emplace_back(eta, section_half_thickness(f, eta / a));
  }
  std::vector<double> len(upper.size(), 0);
  for (std::size_t k = 1; k < upper.size(); ++k) len[k] = len[k - 1] + (upper[k] - upper[k - 1]).norm();
  const int half = n / 2;
  std::vector<Eigen::Vector2d> u;  // half+1 points from (yc,tau) to the tip
  std::size_t seg = 1;
  for (int k = 0; k <= half; ++k) {
    const double target = len.back() * k / half;
    while (seg < len.size() - 1 && len[seg] < target) ++seg;
    const double t = (target - len[seg - 1]) / std::max(1e-300, len[seg] - len[seg - 1]);
    u.push_back(upper[seg - 1] + std::clamp(t, 0.0, 1.0) * (upper[seg] - upper[seg - 1]));
  }
  u.front() = upper.front();
  u.back() = upper.back();
  std::vector<Eigen::Vector2d> out;
  for (int k = 0; k <= half; ++k) out.emplace_back(u[k].x(), -u[k].y());  // bottom to tip
  for (int k = half - 1; k >= 0; --k) out.push_back(u[k]);               // tip to top
  return out;
}

double quad_area(const std::vector<Eigen::Vector2d>& p, const std::array<int, 4>& q) {
  double a = 0;
  for (int k = 0; k < 4; ++k) {
    const auto& u = p[q[k]];
    const auto& v = p[q[(k + 1) % 4]];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return 0.5 * a;
}

/// Signed distance from x to a closed polygon (negative inside).
double signed_distance(const Eigen::Vector2d& x, const std::vector<Eigen::Vector2d>& poly) {
  double d2 = std::numeric_limits<double>::infinity();
  bool inside = false;
  const std::size_t n = poly.size();
  for (std::size_t k = 0, l = n - 1; k < n; l = k++) {
    const Eigen::Vector2d& a = poly[l];
    const Eigen::Vector2d& b = poly[k];
    const Eigen::Vector2d ab = b - a;
    const double t = std::clamp((x - a).dot(ab) / std::max(1e-300, ab.squaredNorm()), 0.0, 1.0);
    d2 = std::min(d2, (a + t * ab - x).squaredNorm());
    if ((a.y() > x.y()) != (b.y() > x.y()) &&
        x.x() < a.x() + (x.y() - a.y()) * ab.x() / ab.y())
      inside = !inside;
  }
  return inside ? -std::sqrt(d2) : std::sqrt(d2);
}

constexpr int corner_neighbours[8][3] = {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7},
                                         {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}};

}  // namespace

SectionMesh build_section_mesh(const YarnFamilySpec& f, const MeshDensity& m) {
  const int nr = m.elements_thickness / 4, nb = m.elements_thickness - 2 * nr;
  const int na = m.elements_width - 2 * nr;
  const int M = 2 * (na + nb);
  const double a = 0.5 * f.width_mm;
  const auto tau = [&](double eta) { return section_half_thickness(f, eta / a); };
  // Outer split points at +-yc: elements along the flat top about as long as around the tip.
  const double yc = a * std::clamp(static_cast<double>(na) / (na + nb), 0.45, 0.85);
  const double tc = tau(yc);
  // Inner block corner on the 45-degree line inward from the split point.
  const double zi = 0.5 * tc, yi = std::max(0.3 * yc, yc - 0.5 * tc);

  std::vector<Eigen::Vector2d> outer, inner;
  for (int k = 0; k < na; ++k) {  // bottom, left to right
    const double eta = -yc + 2 * yc * k / na;
    outer.emplace_back(eta, -tau(eta));
    inner.emplace_back(-yi + 2 * yi * k / na, -zi);
  }
  const auto arc = tip_arc(f, yc, nb);
  for (int k = 0; k < nb; ++k) {  // right, bottom to top through the tip
    outer.push_back(arc[k]);
    inner.emplace_back(yi, -zi + 2 * zi * k / nb);
  }
  for (int k = 0; k < na; ++k) {  // top, right to left
    const double eta = yc - 2 * yc * k / na;
    outer.emplace_back(eta, tau(eta));
    inner.emplace_back(yi - 2 * yi * k / na, zi);
  }
  for (int k = 0; k < nb; ++k) {  // left, top to bottom through the tip
    outer.emplace_back(-arc[k].x(), -arc[k].y());
    inner.emplace_back(-yi, zi - 2 * zi * k / nb);
  }

  SectionMesh s;
  const auto grid = [&](int ia, int ib) { return ia + (na + 1) * ib; };
  for (int ib = 0; ib <= nb; ++ib)
    for (int ia = 0; ia <= na; ++ia)
      s.points.emplace_back(-yi + 2 * yi * ia / na, -zi + 2 * zi * ib / nb);
  for (int ib = 0; ib < nb; ++ib)
    for (int ia = 0; ia < na; ++ia)
      s.quads.push_back({grid(ia, ib), grid(ia + 1, ib), grid(ia + 1, ib + 1), grid(ia, ib + 1)});
  std::vector<int> ring0(M);
  for (int q = 0; q < M; ++q) {
    if (q < na) ring0[q] = grid(q, 0);
    else if (q < na + nb) ring0[q] = grid(na, q - na);
    else if (q < 2 * na + nb) ring0[q] = grid(na - (q - na - nb), nb);
    else ring0[q] = grid(0, nb - (q - 2 * na - nb));
  }
  std::vector<int> prev = ring0;
  for (int r = 1; r <= nr; ++r) {
    std::vector<int> cur(M);
    for (int q = 0; q < M; ++q) {
      cur[q] = static_cast<int>(s.points.size());
      s.points.push_back(inner[q] + (outer[q] - inner[q]) * (static_cast<double>(r) / nr));
    }
    for (int q = 0; q < M; ++q) {
      const int q1 = (q + 1) % M;
      if (r == nr) s.boundary_quad.push_back(static_cast<int>(s.quads.size()));
      s.quads.push_back({prev[q], cur[q], cur[q1], prev[q1]});
    }
    prev = cur;
  }
  s.boundary = prev;
  double area = 0;
  for (const auto& q : s.quads) area += quad_area(s.points, q);
  s.area_exact = section_area(f);
  s.area_scale = std::sqrt(s.area_exact / area);
  for (auto& p : s.points) p *= s.area_scale;
  return s;
}

HexMesh build_cell_mesh(const CellGeometry& g) {
  const auto& s = g.spec;
  const SectionMesh sw = build_section_mesh(s.warp, s.mesh), sf = build_section_mesh(s.weft, s.mesh);
  HexMesh mesh;
  mesh.cell_x_mm = s.cell_x();
  mesh.cell_y_mm = s.cell_y();
  mesh.warp_spacing_mm = s.warp.spacing_mm;
  mesh.weft_spacing_mm = s.weft.spacing_mm;
  const auto lay = layouts(g, sw, sf);
  for (std::size_t y = 0; y < lay.size(); ++y) {
    const YarnLayout& l = lay[y];
    const YarnPath& path = l.warp ? g.warp_paths[l.index] : g.weft_paths[l.index];
    const SectionMesh& sec = *l.section;
    const double offset = (l.index + 0.5) * (l.warp ? s.warp.spacing_mm : s.weft.spacing_mm);
    mesh.yarns.push_back({(l.warp ? "warp_" : "weft_") + std::to_string(l.index),
                          l.warp ? YarnFamily::warp : YarnFamily::weft});
    for (int k = 0; k <= l.n_slices; ++k)
      for (int p = 0; p < l.n_section; ++p) {
        if (k == l.n_slices) {  // exact periodic image of slice 0
          const Eigen::Vector3d shift = l.warp ? Eigen::Vector3d(mesh.cell_x_mm, 0, 0)
                                               : Eigen::Vector3d(0, mesh.cell_y_mm, 0);
          mesh.nodes.push_back(mesh.nodes[l.node(0, p)] + shift);
          mesh.periodic.push_back({l.node(k, p), l.node(0, p), l.warp ? 1 : 0, l.warp ? 0 : 1});
          continue;
        }
        const double t = k * l.ds;
        const double z = path.z(t), sec_theta = std::sqrt(1 + std::pow(path.slope(t), 2));
        const Eigen::Vector2d& q = sec.points[p];
        const double zz = z + q.y() * sec_theta;
        mesh.nodes.push_back(l.warp ? Eigen::Vector3d(t, offset + q.x(), zz)
                                    : Eigen::Vector3d(offset - q.x(), t, zz));
      }
    for (int k = 0; k < l.n_slices; ++k) {
      const double t = (k + 0.5) * l.ds;
      const double dz = path.slope(t);
      const Eigen::Vector3d e1 =
          (l.warp ? Eigen::Vector3d(1, 0, dz) : Eigen::Vector3d(0, 1, dz)).normalized();
      const Eigen::Vector3d e2 = l.warp ? Eigen::Vector3d(0, 1, 0) : Eigen::Vector3d(-1, 0, 0);
      for (const auto& q : sec.quads) {
        mesh.hexes.push_back({l.node(k, q[0]), l.node(k, q[1]), l.node(k, q[2]), l.node(k, q[3]),
                              l.node(k + 1, q[0]), l.node(k + 1, q[1]), l.node(k + 1, q[2]),
                              l.node(k + 1, q[3])});
        mesh.hex_yarn.push_back(static_cast<int>(y));
        mesh.hex_fibre_dir.push_back(e1);
        mesh.hex_transverse.push_back(e2);
      }
    }
  }
  // Lateral surfaces: hex face (1, 2, 6, 5) of each boundary quad, outward.
  int hex0 = 0;
  mesh.yarn_surface.resize(lay.size());
  for (std::size_t y = 0; y < lay.size(); ++y) {
    const YarnLayout& l = lay[y];
    const int nq = static_cast<int>(l.section->quads.size());
    for (int k = 0; k < l.n_slices; ++k)
      for (int bq : l.section->boundary_quad) {
        const int h = hex0 + k * nq + bq;
        const auto& e = mesh.hexes[h];
        mesh.yarn_surface[y].push_back({{e[1], e[2], e[6], e[5]}, h});
      }
    hex0 += l.n_slices * nq;
  }
  return mesh;
}

double scaled_jacobian(const HexMesh& mesh, int hex) {
  const auto& e = mesh.hexes[hex];
  double worst = std::numeric_limits<double>::infinity();
  for (int c = 0; c < 8; ++c) {
    Eigen::Matrix3d J;
    for (int d = 0; d < 3; ++d)
      J.col(d) = (mesh.nodes[e[corner_neighbours[c][d]]] - mesh.nodes[e[c]]).normalized();
    worst = std::min(worst, J.determinant());
  }
  return worst;
}

double hex_volume(const HexMesh& mesh, int hex) {
  static constexpr double sgn[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                       {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
  const auto& e = mesh.hexes[hex];
  const double g = 1 / std::sqrt(3.0);
  double v = 0;
  for (int q = 0; q < 8; ++q) {
    const double xi[3] = {sgn[q][0] * g, sgn[q][1] * g, sgn[q][2] * g};
    Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
    for (int a = 0; a < 8; ++a) {
      const double n[3] = {1 + sgn[a][0] * xi[0], 1 + sgn[a][1] * xi[1], 1 + sgn[a][2] * xi[2]};
      const Eigen::Vector3d dn(sgn[a][0] * n[1] * n[2] / 8, sgn[a][1] * n[0] * n[2] / 8,
                               sgn[a][2] * n[0] * n[1] / 8);
      J += mesh.nodes[e[a]] * dn.transpose();
    }
    v += J.determinant();
  }
  return v;
}

CellChecks check_cell_mesh(const HexMesh& mesh, const CellGeometry& g) {
  const auto& s = g.spec;
  CellChecks c;
  c.nodes = static_cast<int>(mesh.nodes.size());
  c.hexahedra = static_cast<int>(mesh.hexes.size());
  c.other_elements = 0;  // HexMesh holds hexahedra only; the .msh read-back test counts the file
  // Jacobian distribution
  std::vector<double> sj(mesh.hexes.size());
  for (std::size_t h = 0; h < sj.size(); ++h) sj[h] = scaled_jacobian(mesh, static_cast<int>(h));
  c.jacobian_bins = {-1, 0, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9};
  c.jacobian_counts.assign(c.jacobian_bins.size(), 0);
  for (double v : sj) {
    int b = 0;
    while (b + 1 < static_cast<int>(c.jacobian_bins.size()) && v >= c.jacobian_bins[b + 1]) ++b;
    ++c.jacobian_counts[b];
  }
  std::vector<double> sorted = sj;
  std::sort(sorted.begin(), sorted.end());
  c.min_scaled_jacobian = sorted.front();
  c.jacobian_p01 = sorted[sorted.size() / 100];
  c.jacobian_p50 = sorted[sorted.size() / 2];
  // Volumes against section area x path length
  const SectionMesh sw = build_section_mesh(s.warp, s.mesh), sf = build_section_mesh(s.weft, s.mesh);
  const auto lay = layouts(g, sw, sf);
  c.yarn_volume_mm3.assign(lay.size(), 0);
  for (std::size_t h = 0; h < mesh.hexes.size(); ++h)
    c.yarn_volume_mm3[mesh.hex_yarn[h]] += hex_volume(mesh, static_cast<int>(h));
  double total = 0;
  for (std::size_t y = 0; y < lay.size(); ++y) {
    const auto& l = lay[y];
    const YarnPath& p = l.warp ? g.warp_paths[l.index] : g.weft_paths[l.index];
    const double expected = l.section->area_exact * p.length();
    c.yarn_expected_mm3.push_back(expected);
    c.max_volume_error = std::max(c.max_volume_error, std::abs(c.yarn_volume_mm3[y] / expected - 1));
    total += c.yarn_volume_mm3[y];
  }
  c.thickness_mm = g.thickness_mm;
  c.max_crimp_angle_deg = g.max_crimp_angle_deg;
  c.dwell_fraction = g.dwell_fraction;
  c.yarn_volume_fraction = total / (mesh.cell_x_mm * mesh.cell_y_mm * g.thickness_mm);
  c.fibre_volume_fraction = c.yarn_volume_fraction * s.fibre_volume_fraction;
  c.analytic_clearance_mm = g.min_clearance_mm;
  // Periodic pairs: complete and exact
  std::vector<char> is_node(mesh.nodes.size(), 0), is_image(mesh.nodes.size(), 0);
  for (const auto& p : mesh.periodic) {
    const Eigen::Vector3d shift(p.shift_x * mesh.cell_x_mm, p.shift_y * mesh.cell_y_mm, 0);
    c.periodic_max_error_mm = std::max(
        c.periodic_max_error_mm, (mesh.nodes[p.node] - shift - mesh.nodes[p.image]).norm());
    is_node[p.node] = 1;
    is_image[p.image] = 1;
  }
  bool complete = true;
  const double tol = 1e-9;
  for (std::size_t n = 0; n < mesh.nodes.size(); ++n) {
    const auto& x = mesh.nodes[n];
    const bool plus = x.x() > mesh.cell_x_mm - tol || x.y() > mesh.cell_y_mm - tol;
    const bool minus = x.x() < tol || x.y() < tol;
    if ((plus && !is_node[n]) || (minus && !is_image[n])) complete = false;
  }
  c.periodic_pairs = static_cast<int>(mesh.periodic.size());
  c.periodic_complete = complete && c.periodic_max_error_mm < tol;
  // Minimum gap: surface nodes and surface-quad centres of one yarn against the boundary polygon
  // of each crossing yarn, cut in that yarn's slice plane at the point (exact for the mesh: a
  // hexahedron between two slice planes is linear along the sweep).
  c.min_gap_mm = std::numeric_limits<double>::infinity();
  for (const auto& la : lay)
    for (const auto& lb : lay) {
      if (la.warp == lb.warp) continue;  // parallel yarns are separated by spacing > width
      const int ia = static_cast<int>(&la - lay.data()), ib = static_cast<int>(&lb - lay.data());
      // b's axis coordinate (its slice plane): x for warp b, y for weft b
      const int axis_b = lb.warp ? 0 : 1;
      const int cross_b = lb.warp ? 1 : 0;  // in-plane coordinate across b
      std::vector<Eigen::Vector3d> probes;
      for (const auto& q : mesh.yarn_surface[ia]) {
        Eigen::Vector3d mid = Eigen::Vector3d::Zero();
        for (int n : q.nodes) mid += 0.25 * mesh.nodes[n];
        probes.push_back(mid);
        probes.push_back(mesh.nodes[q.nodes[0]]);
        probes.push_back(mesh.nodes[q.nodes[1]]);
      }
      const double centre_b = (lb.index + 0.5) * (lb.warp ? s.warp.spacing_mm : s.weft.spacing_mm);
      const double half_b = 0.5 * (lb.warp ? s.warp.width_mm : s.weft.width_mm) * 1.05;
      std::vector<Eigen::Vector2d> poly(lb.section->boundary.size());
      for (const auto& x : probes) {
        if (std::abs(x[cross_b] - centre_b) > half_b) continue;
        const double t = x[axis_b] / lb.ds;
        const int k = std::clamp(static_cast<int>(std::floor(t)), 0, lb.n_slices - 1);
        const double w = t - k;
        for (std::size_t m = 0; m < poly.size(); ++m) {
          const int p = lb.section->boundary[m];
          const Eigen::Vector3d y =
              (1 - w) * mesh.nodes[lb.node(k, p)] + w * mesh.nodes[lb.node(k + 1, p)];
          poly[m] = Eigen::Vector2d(y[cross_b], y.z());
        }
        const double d = signed_distance(Eigen::Vector2d(x[cross_b], x.z()), poly);
        if (d < c.min_gap_mm) {
          c.min_gap_mm = d;
          c.min_gap_where = mesh.yarns[ia].name + " / " + mesh.yarns[ib].name;
        }
      }
    }
  return c;
}

bool cell_passes(const CellChecks& c) {
  return c.min_scaled_jacobian > 0.2 && c.min_gap_mm >= 0 && c.max_volume_error < 0.01 &&
         c.periodic_complete;
}

namespace {

CellResult mesh_as_given(const WeaveSpec& spec, const std::string& file) {
  CellResult r;
  r.geometry = build_cell_geometry(spec, file);
  for (;;) {
    r.mesh = build_cell_mesh(r.geometry);
    r.checks = check_cell_mesh(r.mesh, r.geometry);
    if (r.checks.min_gap_mm >= 0 || r.geometry.dwell_fraction >= 0.45 - 1e-12) break;
    CellGeometry longer = build_cell_geometry(spec, file, r.geometry.dwell_fraction + 0.025);
    if (longer.min_clearance_mm < 0) break;
    r.geometry = longer;
  }
  r.fit.warp_given = r.fit.warp_used = spec.warp;
  r.fit.weft_given = r.fit.weft_used = spec.weft;
  return r;
}

/// The cell of the sections scaled by s, if it can be built and passes the checks.
bool passes(const WeaveSpec& spec, SectionFit mode, double s, const std::string& file,
            CellResult* out = nullptr) {
  try {
    WeaveSpec scaled = scaled_sections(spec, mode, s);
    check_weave(scaled, file);
    CellResult r = mesh_as_given(scaled, file);
    if (!cell_passes(r.checks)) return false;
    if (out) *out = std::move(r);
    return true;
  } catch (const common::InputError&) {
    return false;  // yarns that interpenetrate, or a section the weave checks refuse
  }
}

std::string num(double x) {
  std::ostringstream o;
  o.precision(4);
  o << x;
  return o.str();
}

}  // namespace

WeaveSpec scaled_sections(WeaveSpec spec, SectionFit mode, double s) {
  for (YarnFamilySpec* f : {&spec.warp, &spec.weft}) {
    f->thickness_mm *= s;
    if (mode == SectionFit::flatten)
      f->width_mm = std::min(f->width_mm / s, std::max(f->width_mm, 0.9 * f->spacing_mm));
  }
  return spec;
}

double feasible_section_scale(const WeaveSpec& spec, SectionFit mode, const std::string& file) {
  double lo = 0;
  for (int k = 20; k >= 1 && lo == 0; --k)
    if (passes(spec, mode, 0.05 * k, file)) lo = 0.05 * k;
  if (lo == 0 || lo == 1) return lo;
  double hi = lo + 0.05;  // fails
  while (hi - lo > 0.002 * lo) {
    const double mid = 0.5 * (lo + hi);
    (passes(spec, mode, mid, file) ? lo : hi) = mid;
  }
  return lo;
}

std::string feasibility_hint(const WeaveSpec& spec, const std::string& file) {
  std::string hint;
  for (SectionFit mode : {SectionFit::thickness, SectionFit::flatten}) {
    const double s = feasible_section_scale(spec, mode, file);
    if (!(s > 0)) continue;
    const WeaveSpec t = scaled_sections(spec, mode, s);
    hint += std::string(hint.empty() ? "" : "; ") + "\"section_fit\": \"" + to_string(mode) +
            "\" would use warp " + num(t.warp.width_mm) + " x " + num(t.warp.thickness_mm) +
            " mm and weft " + num(t.weft.width_mm) + " x " + num(t.weft.thickness_mm) +
            " mm (width x thickness, thickness x " + num(s) + ")";
  }
  return hint.empty() ? hint : "nearest cells that mesh: " + hint;
}

nlohmann::json SectionFitReport::to_json() const {
  auto family = [](const YarnFamilySpec& f) {
    return nlohmann::json{{"width_mm", f.width_mm}, {"thickness_mm", f.thickness_mm}};
  };
  return {{"mode", to_string(mode)},
          {"thickness_scale", scale},
          {"warp_given", family(warp_given)},
          {"weft_given", family(weft_given)},
          {"warp_used", family(warp_used)},
          {"weft_used", family(weft_used)},
          {"section_area_ratio_warp", area_ratio_warp()},
          {"section_area_ratio_weft", area_ratio_weft()},
          {"axial_modulus_factor_warp", 1 / area_ratio_warp()},
          {"axial_modulus_factor_weft", 1 / area_ratio_weft()}};
}

CellResult mesh_cell(const WeaveSpec& spec, const std::string& file) {
  const SectionFit mode = spec.section_fit;
  if (mode == SectionFit::none) {
    try {
      return mesh_as_given(spec, file);
    } catch (const common::InputError& e) {
      const std::string hint = feasibility_hint(spec, file);
      if (hint.empty()) throw;
      throw common::InputError(std::string(e.what()) + "; " + hint);
    }
  }
  CellResult r;
  if (passes(spec, mode, 1.0, file, &r)) {
    r.fit.mode = mode;
    return r;
  }
  const double s = feasible_section_scale(spec, mode, file);
  if (!(s > 0))
    throw common::InputError(file, "/section_fit", to_string(mode),
                             "sections that mesh at some thickness scale >= 0.05 (none did)");
  passes(spec, mode, s, file, &r);
  r.fit.mode = mode;
  r.fit.scale = s;
  r.fit.warp_given = spec.warp;
  r.fit.weft_given = spec.weft;
  const double ratio[2] = {1 / r.fit.area_ratio_warp(), 1 / r.fit.area_ratio_weft()};
  for (YarnInfo& y : r.mesh.yarns) y.fibre_area_ratio = ratio[y.family == YarnFamily::warp ? 0 : 1];
  return r;
}

nlohmann::json cell_json(const HexMesh& mesh, const CellGeometry& g, const CellChecks& c) {
  nlohmann::json j;
  const auto& s = g.spec;
  j["weave"] = s.name;
  j["nodes"] = c.nodes;
  j["hexahedra"] = c.hexahedra;
  j["other_elements"] = c.other_elements;
  j["dof"] = 3 * c.nodes;
  j["yarns"] = nlohmann::json::array();
  for (std::size_t y = 0; y < mesh.yarns.size(); ++y)
    j["yarns"].push_back({{"name", mesh.yarns[y].name},
                          {"volume_mm3", c.yarn_volume_mm3[y]},
                          {"section_area_x_path_length_mm3", c.yarn_expected_mm3[y]}});
  j["min_scaled_jacobian"] = c.min_scaled_jacobian;
  j["scaled_jacobian"] = {{"bin_lower_edges", c.jacobian_bins},
                          {"counts", c.jacobian_counts},
                          {"p01", c.jacobian_p01},
                          {"median", c.jacobian_p50}};
  j["min_gap_mm"] = c.min_gap_mm;
  j["min_gap_between"] = c.min_gap_where;
  j["analytic_min_clearance_mm"] = c.analytic_clearance_mm;
  j["max_volume_error"] = c.max_volume_error;
  j["yarn_volume_fraction"] = c.yarn_volume_fraction;
  j["fibre_volume_fraction_in_yarn"] = s.fibre_volume_fraction;
  j["fibre_volume_fraction_cell"] = c.fibre_volume_fraction;
  j["periodic_complete"] = c.periodic_complete;
  j["periodic_pairs"] = c.periodic_pairs;
  j["periodic_max_error_mm"] = c.periodic_max_error_mm;
  j["cell_mm"] = {mesh.cell_x_mm, mesh.cell_y_mm, g.thickness_mm};
  j["max_crimp_angle_deg"] = c.max_crimp_angle_deg;
  j["dwell_fraction_of_spacing"] = c.dwell_fraction;
  j["mesh_density"] = {{"elements_width", s.mesh.elements_width},
                       {"elements_thickness", s.mesh.elements_thickness},
                       {"elements_between_crossovers", s.mesh.elements_between_crossovers}};
  return j;
}

}  // namespace wovenform::meso
