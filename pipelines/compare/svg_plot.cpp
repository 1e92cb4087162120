#include "pipelines/compare/svg_plot.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace wovenform::pipelines::compare {
namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

std::string tick_text(double v, double step) {
  if (std::abs(v) < 1e-12 * std::max(1.0, step)) v = 0;
  char b[32];
  const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  if (std::abs(v) >= 1e5 || (v != 0 && std::abs(v) < 1e-4))
    std::snprintf(b, sizeof b, "%.3g", v);
  else
    std::snprintf(b, sizeof b, "%.*f", std::min(decimals, 6), v);
  return b;
}

}  // namespace

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&') o += "&amp;";
    else if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

SvgSeries line_series(std::string label, std::vector<double> x, std::vector<double> y,
                      std::string color, double width, std::string dash) {
  SvgSeries s;
  s.label = std::move(label);
  s.x = std::move(x);
  s.y = std::move(y);
  s.color = std::move(color);
  s.width = width;
  s.dash = std::move(dash);
  return s;
}

std::string palette(int i) {
  static const char* const colours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                        "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  return colours[((i % 10) + 10) % 10];
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!(hi > lo)) hi = lo + 1;
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double f : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (f * mag >= raw) {
      step = f * mag;
      break;
    }
  std::vector<double> t;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step) t.push_back(v);
  return t;
}

std::string SvgPlot::render(int width, int height) const {
  const double left = 78, right = 230, top = 34, bottom = 56;
  const double pw = width - left - right, ph = height - top - bottom;
  auto tx = [&](double v) { return log_x ? std::log10(v) : v; };
  auto ty = [&](double v) { return log_y ? std::log10(v) : v; };
  auto ok_x = [&](double v) { return std::isfinite(v) && (!log_x || v > 0); };
  auto ok_y = [&](double v) { return std::isfinite(v) && (!log_y || v > 0); };

  // Data limits (in transformed coordinates).
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
  auto take = [&](double x, double y) {
    if (!ok_x(x) || !ok_y(y)) return;
    xlo = std::min(xlo, tx(x));
    xhi = std::max(xhi, tx(x));
    ylo = std::min(ylo, ty(y));
    yhi = std::max(yhi, ty(y));
  };
  for (const auto& s : series)
    for (std::size_t i = 0; i < s.x.size(); ++i) take(s.x[i], s.y[i]);
  for (const auto& b : bands)
    for (std::size_t i = 0; i < b.x.size(); ++i) {
      take(b.x[i], b.lo[i]);
      take(b.x[i], b.hi[i]);
    }
  if (!std::isfinite(xlo)) xlo = 0, xhi = 1, ylo = 0, yhi = 1;
  if (!log_y && ylo >= 0) ylo = 0;
  if (!log_x && xlo >= 0 && xlo < 0.2 * (xhi - xlo)) xlo = 0;
  if (std::isfinite(x_min)) xlo = tx(x_min);
  if (std::isfinite(x_max)) xhi = tx(x_max);
  if (std::isfinite(y_min)) ylo = ty(y_min);
  if (std::isfinite(y_max)) yhi = ty(y_max);
  if (!(xhi > xlo)) xhi = xlo + 1;
  if (!(yhi > ylo)) yhi = ylo + (ylo == 0 ? 1 : std::abs(ylo) * 0.1);
  std::vector<double> xt, yt;
  if (log_x) {
    xlo = std::floor(xlo), xhi = std::ceil(xhi);
    for (double v = xlo; v <= xhi + 1e-9; v += 1) xt.push_back(v);
  } else {
    xt = nice_ticks(xlo, xhi);
    const double st = xt.size() > 1 ? xt[1] - xt[0] : 1;
    if (!std::isfinite(x_min)) xlo = std::floor(xlo / st + 1e-9) * st;
    if (!std::isfinite(x_max)) xhi = std::ceil(xhi / st - 1e-9) * st;
    xt = nice_ticks(xlo, xhi);
  }
  if (log_y) {
    ylo = std::floor(ylo), yhi = std::ceil(yhi);
    if (yhi == ylo) yhi += 1;
    for (double v = ylo; v <= yhi + 1e-9; v += 1) yt.push_back(v);
  } else {
    yt = nice_ticks(ylo, yhi);
    const double st = yt.size() > 1 ? yt[1] - yt[0] : 1;
    if (!std::isfinite(y_min)) ylo = std::floor(ylo / st + 1e-9) * st;
    if (!std::isfinite(y_max)) yhi = std::ceil(yhi / st - 1e-9) * st;
    yt = nice_ticks(ylo, yhi);
  }
  auto px = [&](double x) { return left + (tx(x) - xlo) / (xhi - xlo) * pw; };
  auto py = [&](double y) { return top + ph - (ty(y) - ylo) / (yhi - ylo) * ph; };
  auto inside = [&](double x, double y) {
    return ok_x(x) && ok_y(y) && tx(x) >= xlo - 1e-9 && tx(x) <= xhi + 1e-9;
  };

  static std::atomic<int> counter{0};  // clip-path ids must be unique within one HTML page
  const std::string clip = "plotarea" + std::to_string(++counter);
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
    << "\" viewBox=\"0 0 " << width << " " << height
    << "\" font-family=\"DejaVu Sans, Arial, sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<defs><clipPath id=\"" << clip << "\"><rect x=\"" << num(left) << "\" y=\"" << num(top)
    << "\" width=\"" << num(pw) << "\" height=\"" << num(ph) << "\"/></clipPath></defs>\n";
  if (!title.empty())
    o << "<text x=\"" << num(left + pw / 2) << "\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">"
      << xml_escape(title) << "</text>\n";
  // Grid and ticks.
  for (double v : xt) {
    const double x = left + (v - xlo) / (xhi - xlo) * pw;
    o << "<line x1=\"" << num(x) << "\" y1=\"" << num(top) << "\" x2=\"" << num(x) << "\" y2=\""
      << num(top + ph) << "\" stroke=\"#e4e4e4\"/>\n"
      << "<line x1=\"" << num(x) << "\" y1=\"" << num(top + ph) << "\" x2=\"" << num(x) << "\" y2=\""
      << num(top + ph + 5) << "\" stroke=\"black\"/>\n"
      << "<text x=\"" << num(x) << "\" y=\"" << num(top + ph + 18) << "\" text-anchor=\"middle\">"
      << (log_x ? tick_text(std::pow(10.0, v), std::pow(10.0, v)) : tick_text(v, xt.size() > 1 ? xt[1] - xt[0] : 1))
      << "</text>\n";
  }
  for (double v : yt) {
    const double y = top + ph - (v - ylo) / (yhi - ylo) * ph;
    o << "<line x1=\"" << num(left) << "\" y1=\"" << num(y) << "\" x2=\"" << num(left + pw) << "\" y2=\""
      << num(y) << "\" stroke=\"#e4e4e4\"/>\n"
      << "<line x1=\"" << num(left - 5) << "\" y1=\"" << num(y) << "\" x2=\"" << num(left) << "\" y2=\""
      << num(y) << "\" stroke=\"black\"/>\n"
      << "<text x=\"" << num(left - 8) << "\" y=\"" << num(y + 4) << "\" text-anchor=\"end\">"
      << (log_y ? tick_text(std::pow(10.0, v), std::pow(10.0, v)) : tick_text(v, yt.size() > 1 ? yt[1] - yt[0] : 1))
      << "</text>\n";
  }
  // Bands, then series, clipped to the plot area.
  o << "<g clip-path=\"url(#" << clip << ")\">\n";
  for (const auto& b : bands) {
    std::size_t i = 0;
    while (i < b.x.size()) {
      std::size_t j = i;
      while (j + 1 < b.x.size() && b.x[j + 1] - b.x[j] <= b.max_gap) ++j;
      if (j > i) {
        o << "<polygon fill=\"" << b.color << "\" fill-opacity=\"0.45\" stroke=\"none\" points=\"";
        for (std::size_t k = i; k <= j; ++k) o << num(px(b.x[k])) << "," << num(py(b.hi[k])) << " ";
        for (std::size_t k = j + 1; k-- > i;) o << num(px(b.x[k])) << "," << num(py(b.lo[k])) << " ";
        o << "\"/>\n";
      }
      i = j + 1;
    }
  }
  for (const auto& s : series) {
    if (s.markers) {
      for (std::size_t i = 0; i < s.x.size(); ++i)
        if (inside(s.x[i], s.y[i]))
          o << "<circle cx=\"" << num(px(s.x[i])) << "\" cy=\"" << num(py(s.y[i])) << "\" r=\"3.5\" fill=\""
            << s.color << "\"/>\n";
      continue;
    }
    std::string pts;
    auto flush = [&] {
      if (std::count(pts.begin(), pts.end(), ' ') >= 2)
        o << "<polyline fill=\"none\" stroke=\"" << s.color << "\" stroke-width=\"" << s.width
          << "\" stroke-linejoin=\"round\"" << (s.dash.empty() ? "" : " stroke-dasharray=\"" + s.dash + "\"")
          << " points=\"" << pts << "\"/>\n";
      pts.clear();
    };
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!ok_x(s.x[i]) || !ok_y(s.y[i]) || (i > 0 && s.x[i] - s.x[i - 1] > s.max_gap)) flush();
      if (!ok_x(s.x[i]) || !ok_y(s.y[i])) continue;
      pts += num(px(s.x[i])) + "," + num(py(s.y[i])) + " ";
    }
    flush();
  }
  o << "</g>\n";
  // Frame and axis labels.
  o << "<rect x=\"" << num(left) << "\" y=\"" << num(top) << "\" width=\"" << num(pw) << "\" height=\""
    << num(ph) << "\" fill=\"none\" stroke=\"black\"/>\n"
    << "<text x=\"" << num(left + pw / 2) << "\" y=\"" << num(height - 14) << "\" text-anchor=\"middle\">"
    << xml_escape(x_label) << "</text>\n"
    << "<text transform=\"translate(18," << num(top + ph / 2) << ") rotate(-90)\" text-anchor=\"middle\">"
    << xml_escape(y_label) << "</text>\n";
  // Legend, right of the plot.
  double ly = top + 8;
  const double lx = left + pw + 16;
  for (const auto& b : bands) {
    if (b.label.empty()) continue;
    o << "<rect x=\"" << num(lx) << "\" y=\"" << num(ly - 6) << "\" width=\"26\" height=\"10\" fill=\"" << b.color
      << "\" fill-opacity=\"0.45\"/>\n<text x=\"" << num(lx + 32) << "\" y=\"" << num(ly + 4) << "\">"
      << xml_escape(b.label) << "</text>\n";
    ly += 18;
  }
  for (const auto& s : series) {
    if (s.label.empty()) continue;
    if (s.markers)
      o << "<circle cx=\"" << num(lx + 13) << "\" cy=\"" << num(ly) << "\" r=\"3.5\" fill=\"" << s.color << "\"/>\n";
    else
      o << "<line x1=\"" << num(lx) << "\" y1=\"" << num(ly) << "\" x2=\"" << num(lx + 26) << "\" y2=\"" << num(ly)
        << "\" stroke=\"" << s.color << "\" stroke-width=\"" << s.width << "\""
        << (s.dash.empty() ? "" : " stroke-dasharray=\"" + s.dash + "\"") << "/>\n";
    o << "<text x=\"" << num(lx + 32) << "\" y=\"" << num(ly + 4) << "\">" << xml_escape(s.label) << "</text>\n";
    ly += 18;
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace wovenform::pipelines::compare
