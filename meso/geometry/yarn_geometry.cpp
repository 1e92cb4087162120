#include "meso/geometry/yarn_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "common/errors.hpp"

namespace wovenform::meso {

double section_half_thickness(const YarnFamilySpec& f, double u) {
  const double uu = std::min(1.0, std::abs(u));
  const double h2 = 0.5 * f.thickness_mm, a = 0.5 * f.width_mm;
  switch (f.shape) {
    case SectionShape::ellipse: return h2 * std::sqrt(std::max(0.0, 1 - uu * uu));
    case SectionShape::power_ellipse:
      return h2 * std::pow(std::max(0.0, 1 - uu * uu), 0.5 * f.power);
    case SectionShape::lenticular: {
      // two circular arcs of sagitta h/2 over the chord w: R = (a^2 + (h/2)^2) / h
      const double r = (a * a + h2 * h2) / f.thickness_mm;
      const double y = uu * a;
      return std::max(0.0, std::sqrt(std::max(0.0, r * r - y * y)) - (r - h2));
    }
  }
  return 0;
}

double section_area(const YarnFamilySpec& f) {
  // 2 * integral of the half-thickness over the width; u = sin(phi) removes the sqrt endpoint
  // singularity of the ellipse-like shapes. Midpoint rule, 4000 points: error < 1e-8 relative.
  const int n = 4000;
  double sum = 0;
  for (int k = 0; k < n; ++k) {
    const double phi = -0.5 * std::numbers::pi + (k + 0.5) * std::numbers::pi / n;
    sum += section_half_thickness(f, std::sin(phi)) * std::cos(phi);
  }
  return 2 * sum * (std::numbers::pi / n) * 0.5 * f.width_mm;
}

YarnPath::YarnPath(std::vector<double> levels, double pitch, double dwell)
    : levels_(std::move(levels)), pitch_(pitch), dwell_(dwell) {
  const int n = 400 * static_cast<int>(levels_.size());  // Simpson, even
  const double h = period() / n;
  double sum = 0;
  for (int k = 0; k <= n; ++k) {
    const double w = (k == 0 || k == n) ? 1 : (k % 2 ? 4 : 2);
    sum += w * std::sqrt(1 + std::pow(slope(k * h), 2));
  }
  length_ = sum * h / 3;
}

void YarnPath::locate(double s, int& k, double& t, double& scale) const {
  const int n = static_cast<int>(levels_.size());
  double r = std::fmod(s - 0.5 * pitch_, period());
  if (r < 0) r += period();
  k = std::min(n - 1, static_cast<int>(std::floor(r / pitch_)));
  const double local = r - k * pitch_;  // distance from crossover k, in [0, pitch)
  const double span = pitch_ - 2 * dwell_;
  t = std::clamp((local - dwell_) / span, 0.0, 1.0);
  scale = 1 / span;
}

double YarnPath::z(double s) const {
  int k;
  double t, scale;
  locate(s, k, t, scale);
  const double a = levels_[k], b = levels_[(k + 1) % levels_.size()];
  const double step = t * t * t * (10 - 15 * t + 6 * t * t);
  return a + (b - a) * step;
}

double YarnPath::slope(double s) const {
  int k;
  double t, scale;
  locate(s, k, t, scale);
  const double a = levels_[k], b = levels_[(k + 1) % levels_.size()];
  const double dstep = 30 * t * t * (1 - t) * (1 - t);
  return (b - a) * dstep * scale;
}

double crossover_clearance(const WeaveSpec& s, const std::vector<YarnPath>& warp,
                           const std::vector<YarnPath>& weft) {
  const int m = 24;  // samples per footprint side
  const double pw = s.warp.spacing_mm, pf = s.weft.spacing_mm;
  double worst = std::numeric_limits<double>::infinity();
  for (int i = 0; i < s.n_warp(); ++i)
    for (int j = 0; j < s.n_weft(); ++j) {
      const double x0 = (j + 0.5) * pf, y0 = (i + 0.5) * pw;
      for (int a = 0; a <= m; ++a)
        for (int b = 0; b <= m; ++b) {
          const double ua = -1 + 2.0 * a / m, ub = -1 + 2.0 * b / m;  // weft width, warp width
          const double x = x0 + ua * 0.5 * s.weft.width_mm;
          const double y = y0 + ub * 0.5 * s.warp.width_mm;
          const double sec_w = std::sqrt(1 + std::pow(warp[i].slope(x), 2));
          const double sec_f = std::sqrt(1 + std::pow(weft[j].slope(y), 2));
          const double tw = section_half_thickness(s.warp, ub) * sec_w;
          const double tf = section_half_thickness(s.weft, ua) * sec_f;
          const double zw = warp[i].z(x), zf = weft[j].z(y);
          const double c = s.pattern[i][j] ? (zw - tw) - (zf + tf) : (zf - tf) - (zw + tw);
          worst = std::min(worst, c);
        }
    }
  return worst;
}

namespace {

std::vector<YarnPath> make_paths(const WeaveSpec& s, bool warp_family, double fraction) {
  std::vector<YarnPath> paths;
  const int n_self = warp_family ? s.n_warp() : s.n_weft();
  const int n_cross = warp_family ? s.n_weft() : s.n_warp();
  const double pitch = warp_family ? s.weft.spacing_mm : s.warp.spacing_mm;
  // upper yarn centre at +(h_other + gap)/2
  const double h_other = warp_family ? s.weft.thickness_mm : s.warp.thickness_mm;
  const double level = 0.5 * (h_other + s.gap_mm);
  for (int a = 0; a < n_self; ++a) {
    std::vector<double> levels;
    for (int b = 0; b < n_cross; ++b) {
      const bool warp_over = warp_family ? s.pattern[a][b] : s.pattern[b][a];
      const bool self_over = warp_family ? warp_over : !warp_over;
      levels.push_back(self_over ? level : -level);
    }
    paths.emplace_back(levels, pitch, fraction * pitch);
  }
  return paths;
}

}  // namespace

CellGeometry build_cell_geometry(const WeaveSpec& spec, const std::string& file,
                                 double min_dwell_fraction) {
  CellGeometry g;
  g.spec = spec;
  const double target = 0.5 * spec.gap_mm;
  double best_fraction = 0, best_clearance = -std::numeric_limits<double>::infinity();
  bool found = false;
  for (int k = 0; k <= 18 && !found; ++k) {
    const double fraction = 0.025 * k;  // dwell / pitch in [0, 0.45]
    if (fraction < min_dwell_fraction - 1e-12) continue;
    const double c = crossover_clearance(spec, make_paths(spec, true, fraction),
                                         make_paths(spec, false, fraction));
    if (c > best_clearance) best_clearance = c, best_fraction = fraction;
    if (c >= target) found = true, best_fraction = fraction, best_clearance = c;
  }
  if (best_clearance < 0) {
    std::ostringstream msg;
    msg.precision(4);
    msg << "interpenetrating yarns: the best yarn path (dwell " << best_fraction
        << " of the spacing) leaves a clearance of " << best_clearance
        << " mm between crossing yarns (warp width " << spec.warp.width_mm << " thickness "
        << spec.warp.thickness_mm << " spacing " << spec.warp.spacing_mm << "; weft width "
        << spec.weft.width_mm << " thickness " << spec.weft.thickness_mm << " spacing "
        << spec.weft.spacing_mm << " mm)";
    throw common::InputError(file, "/warp/thickness_mm", msg.str(),
                             "thicknesses small enough for the crimp the spacings allow "
                             "(reduce thickness or width, or increase spacing)");
  }
  g.dwell_fraction = best_fraction;
  g.min_clearance_mm = best_clearance;
  g.warp_paths = make_paths(spec, true, best_fraction);
  g.weft_paths = make_paths(spec, false, best_fraction);
  double top = -1e300, bottom = 1e300, slope = 0;
  const auto scan = [&](const std::vector<YarnPath>& paths, const YarnFamilySpec& f) {
    for (const auto& p : paths)
      for (int k = 0; k <= 2000; ++k) {
        const double s = p.period() * k / 2000.0;
        const double sec = std::sqrt(1 + std::pow(p.slope(s), 2));
        top = std::max(top, p.z(s) + 0.5 * f.thickness_mm * sec);
        bottom = std::min(bottom, p.z(s) - 0.5 * f.thickness_mm * sec);
        slope = std::max(slope, std::abs(p.slope(s)));
      }
  };
  scan(g.warp_paths, spec.warp);
  scan(g.weft_paths, spec.weft);
  g.thickness_mm = top - bottom;
  g.max_crimp_angle_deg = std::atan(slope) * 180 / std::numbers::pi;
  return g;
}

}  // namespace wovenform::meso
