#include "pipelines/compare/comparison.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>

#include "common/errors.hpp"
#include "common/table1d.hpp"

namespace wovenform::pipelines::compare {
namespace {

constexpr double deg = std::numbers::pi / 180.0;

std::string range_text(double a, double b, const std::string& unit) {
  std::string r = "[";  // appended piecewise: g++ 12 warns (-Wrestrict) on "[" + std::string
  r += common::to_string_g(a);
  r += ", ";
  r += common::to_string_g(b);
  r += "] ";
  r += unit;
  return r;
}

/// lo, lo + step, ..., and hi itself.
std::vector<double> grid(double lo, double hi, double step) {
  std::vector<double> g;
  const int n = static_cast<int>(std::floor((hi - lo) / step + 1e-9));
  for (int k = 0; k <= n; ++k) g.push_back(lo + k * step);
  if (hi - g.back() > 1e-9 * std::max(1.0, std::abs(hi))) g.push_back(hi);
  return g;
}

std::pair<double, double> shear_range_deg(const common::MaterialTables& t, double max_deg) {
  const double lo = std::max(0.0, t.c_Nmm.x0() / deg);
  const double hi = std::min(max_deg, t.c_Nmm.x_last() / deg);
  if (!(hi > lo))
    throw common::InputError("tables", "/shear/gamma_rad",
                             range_text(t.c_Nmm.x0() / deg, t.c_Nmm.x_last() / deg, "deg"),
                             "a shear table covering part of [0, " + common::to_string_g(max_deg) +
                                 "] deg");
  if (!(t.warp_spacing_mm > 0) || !(t.weft_spacing_mm > 0))
    throw common::InputError("tables", "warp_spacing_mm, weft_spacing_mm",
                             common::to_string_g(t.warp_spacing_mm) + ", " +
                                 common::to_string_g(t.weft_spacing_mm),
                             "yarn spacings > 0 mm");
  return {lo, hi};
}

}  // namespace

ModelCurve model_normalized_shear_force(const common::MaterialTables& t, double max_deg,
                                        double step_deg) {
  const auto [lo, hi] = shear_range_deg(t, max_deg);
  const double area = t.warp_spacing_mm * t.weft_spacing_mm;
  ModelCurve m;
  m.label = "tables: C/(p1 p2 cos gamma)";
  for (double g : grid(lo, hi, step_deg)) {
    m.x.push_back(g);
    m.y.push_back(t.c_Nmm(g * deg) / (area * std::cos(g * deg)));
  }
  return m;
}

ModelCurve model_bias_extension_force(const common::MaterialTables& t, double width_mm,
                                      double length_mm, double max_deg, int n) {
  if (!(width_mm > 0) || !(length_mm >= 2 * width_mm))
    throw common::InputError("bias-extension specimen", "W x H",
                             common::to_string_g(width_mm) + " x " + common::to_string_g(length_mm),
                             "W > 0 and H >= 2 W mm");
  const auto [g_lo, g_hi] = shear_range_deg(t, max_deg);
  const double area = t.warp_spacing_mm * t.weft_spacing_mm;
  const double W = width_mm, H = length_mm, L0 = H - W;
  const double a_c = (2 * H * W - 3 * W * W) / 2, a_b = W * W;
  // Eq. 13 inverted: theta = (90 deg - gamma)/2, delta = sqrt(2) L0 cos(theta) - L0.
  auto delta_of = [&](double g_deg) {
    return std::sqrt(2.0) * L0 * std::cos((90.0 - g_deg) / 2 * deg) - L0;
  };
  const double d_lo = delta_of(g_lo), d_hi = delta_of(g_hi);
  ModelCurve m;
  m.label = "tables, ideal kinematics " + common::to_string_g(W) + " x " + common::to_string_g(H);
  for (int k = 0; k < n; ++k) {
    const double d = d_lo + (d_hi - d_lo) * k / (n - 1);
    const double c = std::clamp((L0 + d) / (std::sqrt(2.0) * L0), -1.0, 1.0);
    const double theta = std::acos(c);
    const double g = std::numbers::pi / 2 - 2 * theta;  // rad, zone C
    const double dg_dd = std::sqrt(2.0) / (L0 * std::sin(theta));
    const double cs_c = t.c_Nmm(g) / area, cs_b = t.c_Nmm(g / 2) / area;
    m.x.push_back(d);
    m.y.push_back(cs_c * a_c * dg_dd + cs_b * a_b * dg_dd / 2);
  }
  return m;
}

ModelCurve model_warp_tension(const common::MaterialTables& t, double ratio) {
  ModelCurve m;
  m.label = "T11, eps22 = " + common::to_string_g(ratio) + " eps11";
  const double lo = std::max(0.0, t.t11_N.x0());
  const double hi = t.t11_N.x0() + t.t11_N.dx() * (t.t11_N.nx() - 1);
  if (!(hi > lo)) return m;
  for (double e : grid(lo, hi, (hi - lo) / 200)) {
    m.x.push_back(e);
    m.y.push_back(t.t11_N(e, ratio * e));
  }
  return m;
}

CurveError curve_error(const ModelCurve& model, const std::vector<double>& x,
                       const std::vector<double>& y, double max_gap, double step) {
  CurveError e;
  if (model.x.size() < 2 || x.size() < 2) return e;
  const double lo = std::max(model.x.front(), x.front());
  const double hi = std::min(model.x.back(), x.back());
  if (!(hi > lo)) return e;
  double sum2 = 0, sum = 0, ref2 = 0;
  for (double xi : grid(lo, hi, step)) {
    double ym = 0, yr = 0;
    if (!interpolate(x, y, xi, max_gap, yr)) continue;
    if (!interpolate(model.x, model.y, xi, std::numeric_limits<double>::infinity(), ym)) continue;
    const double diff = ym - yr;
    sum += diff;
    sum2 += diff * diff;
    ref2 += yr * yr;
    if (std::abs(diff) > e.max_abs || e.n == 0) {
      e.max_abs = std::abs(diff);
      e.x_at_max = xi;
    }
    ++e.n;
  }
  if (e.n == 0) return e;
  e.overlap = true;
  e.x_min = lo;
  e.x_max = hi;
  e.rms = std::sqrt(sum2 / e.n);
  e.mean = sum / e.n;
  e.rms_relative = ref2 > 0 ? e.rms / std::sqrt(ref2 / e.n) : 0;
  return e;
}

Comparison compare_dataset(const Dataset& d, const std::function<ModelCurve(const Curve&)>& model_for,
                           bool same_model) {
  Comparison c;
  c.dataset_name = d.name;
  c.quantity = d.quantity;
  c.x_column = d.x_column;
  c.x_unit = d.x_unit;
  c.y_quantity = d.y_quantity;
  c.y_unit = d.y_unit;
  for (const auto& curve : d.curves) {
    if (!same_model || c.models.empty()) c.models.push_back(model_for(curve));
    c.model_of_curve.push_back(static_cast<int>(c.models.size()) - 1);
    auto e = curve_error(c.models.back(), curve.x, curve.y, d.max_gap);
    e.label = curve.label;
    e.group = curve.group;
    if (e.overlap) {
      ++c.n_overlapping;
      c.rms += e.rms * e.rms;
      if (e.max_abs >= c.max_abs) {
        c.max_abs = e.max_abs;
        c.max_abs_curve = e.label;
      }
    }
    c.curves.push_back(e);
  }
  if (c.n_overlapping == 0) {
    double dlo = d.curves.front().x.front(), dhi = d.curves.front().x.back();
    for (const auto& curve : d.curves) {
      dlo = std::min(dlo, curve.x.front());
      dhi = std::max(dhi, curve.x.back());
    }
    const auto& m = c.models.front();
    const std::string mr = m.x.size() >= 2 ? range_text(m.x.front(), m.x.back(), d.x_unit) : "nothing";
    throw common::InputError(d.file, d.x_column, "data covering " + range_text(dlo, dhi, d.x_unit),
                             "a common range with the model, which covers " + mr);
  }
  c.rms = std::sqrt(c.rms / c.n_overlapping);
  if (!c.models.empty()) c.model_label = c.models.front().label;

  // The spread between laboratories, where at least two cover x.
  if (!same_model) {
    c.spread.reason = "the model differs per specimen; no common band";
  } else {
    const auto& m = c.models.front();
    for (double xi : grid(m.x.front(), m.x.back(), comparison_step)) {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo, ym = 0;
      std::set<std::string> labs;
      for (const auto& curve : d.curves) {
        double v = 0;
        if (!interpolate(curve.x, curve.y, xi, d.max_gap, v)) continue;
        labs.insert(curve.group);
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
      if (labs.size() < 2) continue;
      interpolate(m.x, m.y, xi, std::numeric_limits<double>::infinity(), ym);
      const int in = ym >= lo && ym <= hi ? 1 : 0;
      c.spread.x.push_back(xi);
      c.spread.lo.push_back(lo);
      c.spread.hi.push_back(hi);
      c.spread.inside.push_back(in);
      c.spread.n_inside += in;
    }
    c.spread.available = !c.spread.x.empty();
    if (c.spread.available)
      c.spread.fraction_inside = static_cast<double>(c.spread.n_inside) / c.spread.x.size();
    else
      c.spread.reason = "fewer than 2 laboratories cover any point of the model's range";
  }
  return c;
}

Comparison compare_tables(const common::MaterialTables& t, const Dataset& d,
                          const std::string& model_label) {
  Comparison c;
  if (d.quantity == Quantity::normalized_shear_force) {
    const auto m = model_normalized_shear_force(t);
    c = compare_dataset(d, [&](const Curve&) { return m; }, true);
  } else {
    c = compare_dataset(
        d,
        [&](const Curve& curve) {
          if (!(curve.width_mm > 0))
            throw common::InputError(d.file, "series '" + curve.label + "'", "no specimen size",
                                     "specimen_width_mm and specimen_length_mm");
          return model_bias_extension_force(t, curve.width_mm, curve.length_mm);
        },
        false);
  }
  c.model_label = model_label;
  return c;
}

Comparison compare_curve(const std::vector<double>& gamma_deg,
                         const std::vector<double>& fnorm_N_per_mm, const Dataset& d,
                         const std::string& model_label) {
  const std::string what = "simulated curve '" + model_label + "'";
  if (d.quantity != Quantity::normalized_shear_force)
    throw common::InputError(d.file, "quantity", d.y_quantity + " [" + d.y_unit + "] against " + d.x_column,
                             "a normalized shear force [N/mm] against shear_angle_deg dataset");
  if (gamma_deg.size() != fnorm_N_per_mm.size() || gamma_deg.size() < 2)
    throw common::InputError(what, "size",
                             std::to_string(gamma_deg.size()) + " angles, " +
                                 std::to_string(fnorm_N_per_mm.size()) + " forces",
                             "equal lengths >= 2");
  common::check_finite(gamma_deg, what + " shear_angle_deg");
  common::check_finite(fnorm_N_per_mm, what + " fnorm_N_per_mm");
  common::check_strictly_increasing(gamma_deg, what + " shear_angle_deg");
  if (gamma_deg.front() <= -90 || gamma_deg.back() >= 90)
    throw common::InputError(what, "shear_angle_deg",
                             range_text(gamma_deg.front(), gamma_deg.back(), "deg"),
                             "angles in degrees within (-90, 90)");
  ModelCurve m{model_label, gamma_deg, fnorm_N_per_mm};
  auto c = compare_dataset(d, [&](const Curve&) { return m; }, true);
  c.model_label = model_label;
  return c;
}

}  // namespace wovenform::pipelines::compare
