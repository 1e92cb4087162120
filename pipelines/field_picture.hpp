#pragma once
/// A picture of a scalar field on the deformed fabric: oblique orthographic view, z-buffer,
/// flat colour per element shaded by its tilt, colour bar. Written by the program itself (PNG).
#include <array>
#include <string>
#include <vector>

#include "macro/elements/woven_kernel.hpp"

namespace wovenform::pipelines {

struct PictureSpec {
  std::string title;        ///< e.g. "square box: shear angle after 40 mm"
  std::string bar_title;    ///< e.g. "shear angle (deg)"
  double vmin = 0, vmax = 0;  ///< colour range; vmin == vmax: from the data
  bool top_view = false;    ///< look straight down (-z) instead of the oblique view
  int width = 1000, height = 800;
};

void write_field_png(const std::string& path, const std::vector<macro::Vec3>& x,
                     const std::vector<std::array<int, 4>>& quads,
                     const std::vector<std::array<int, 3>>& tris, const std::vector<double>& value,
                     const PictureSpec& spec);

}  // namespace wovenform::pipelines
