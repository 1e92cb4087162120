#include "pipelines/field_picture.hpp"

#include <algorithm>
#include <cmath>

#include "common/png_image.hpp"
#include "common/table1d.hpp"

namespace wovenform::pipelines {

using macro::Vec3;

void write_field_png(const std::string& path, const std::vector<Vec3>& x,
                     const std::vector<std::array<int, 4>>& quads,
                     const std::vector<std::array<int, 3>>& tris, const std::vector<double>& value,
                     const PictureSpec& spec) {
  common::Image img(spec.width, spec.height, {255, 255, 255});
  // view basis: eye direction d (from the scene towards the viewer), right r, up u
  Vec3 d = spec.top_view ? Vec3{0, 0, 1} : Vec3{0.55, -0.75, 0.85};
  d = (1.0 / macro::norm(d)) * d;
  Vec3 r = spec.top_view ? Vec3{1, 0, 0} : macro::cross(Vec3{0, 0, 1}, d);
  r = (1.0 / macro::norm(r)) * r;
  const Vec3 u = macro::cross(d, r);
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const Vec3& p : x) {
    xmin = std::min(xmin, macro::dot(p, r));
    xmax = std::max(xmax, macro::dot(p, r));
    ymin = std::min(ymin, macro::dot(p, u));
    ymax = std::max(ymax, macro::dot(p, u));
  }
  const int left = 30, top = 70, plot_w = spec.width - 200, plot_h = spec.height - 110;
  const double scale = std::min(plot_w / std::max(xmax - xmin, 1e-9), plot_h / std::max(ymax - ymin, 1e-9));
  const double ox = left + 0.5 * (plot_w - scale * (xmax - xmin)), oy = top + 0.5 * (plot_h - scale * (ymax - ymin));
  auto px = [&](Vec3 p, double& sx, double& sy, double& depth) {
    sx = ox + scale * (macro::dot(p, r) - xmin);
    sy = oy + scale * (ymax - macro::dot(p, u));
    depth = -macro::dot(p, d);
  };
  double vmin = spec.vmin, vmax = spec.vmax;
  if (!(vmax > vmin)) {
    vmin = 1e300;
    vmax = -1e300;
    for (double v : value) {
      vmin = std::min(vmin, v);
      vmax = std::max(vmax, v);
    }
    if (!(vmax > vmin)) vmax = vmin + 1;
  }
  const Vec3 light = (1.0 / std::sqrt(3.0)) * Vec3{0.3 + 0.5, -0.6, 1.2};
  auto draw = [&](const int* n, int k, double v) {
    const Vec3 a = x[static_cast<std::size_t>(n[0])], b = x[static_cast<std::size_t>(n[1])],
               c = x[static_cast<std::size_t>(n[k - 1])];
    Vec3 nr = macro::cross(b - a, c - a);
    const double ln = macro::norm(nr);
    const double shade = ln > 0 ? 0.55 + 0.45 * std::abs(macro::dot((1.0 / ln) * nr, light)) / macro::norm(light) : 1.0;
    common::Rgb col = common::colormap(std::clamp((v - vmin) / (vmax - vmin), 0.0, 1.0));
    col = {static_cast<unsigned char>(col.r * shade), static_cast<unsigned char>(col.g * shade),
           static_cast<unsigned char>(col.b * shade)};
    const common::Rgb cs[3] = {col, col, col};
    for (int t = 1; t + 1 < k; ++t) {
      double sx[3], sy[3], dz[3];
      px(x[static_cast<std::size_t>(n[0])], sx[0], sy[0], dz[0]);
      px(x[static_cast<std::size_t>(n[t])], sx[1], sy[1], dz[1]);
      px(x[static_cast<std::size_t>(n[t + 1])], sx[2], sy[2], dz[2]);
      img.triangle(sx, sy, dz, cs);
    }
  };
  for (std::size_t e = 0; e < quads.size(); ++e) draw(quads[e].data(), 4, value[e]);
  for (std::size_t e = 0; e < tris.size(); ++e) draw(tris[e].data(), 3, value[quads.size() + e]);
  img.text(left, 20, spec.title, {0, 0, 0}, 2);
  common::colorbar(img, spec.width - 150, top + 20, 140, plot_h - 60, vmin, vmax, spec.bar_title);
  img.write_png(path);
}

}  // namespace wovenform::pipelines
