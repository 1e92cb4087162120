#pragma once
/// Wrinkle indicator. The woven element has no bending stiffness (paper section 2), so a wrinkle
/// shows as a fold between neighbouring elements. Indicator of an element: the largest angle
/// [deg] between its normal and the normals of the elements sharing an edge with it. Against a
/// tool of radius R an element of size h turns by about h/R rad (10.7 deg for h = 1.5 mm on the
/// 8 mm punch radius), so a threshold of 30 deg separates folds from draped curvature.
#include <array>
#include <vector>

#include "macro/elements/woven_kernel.hpp"

namespace wovenform::macro {

/// Edge neighbours per element (quads first, then triangles), built once.
std::vector<std::vector<int>> element_neighbours(const std::vector<std::array<int, 4>>& quads,
                                                 const std::vector<std::array<int, 3>>& tris);

/// Per element indicator [deg] at positions x.
std::vector<double> wrinkle_indicator_deg(const std::vector<Vec3>& x,
                                          const std::vector<std::array<int, 4>>& quads,
                                          const std::vector<std::array<int, 3>>& tris,
                                          const std::vector<std::vector<int>>& neighbours);

/// Unit normal of each element at positions x.
std::vector<Vec3> element_normals(const std::vector<Vec3>& x, const std::vector<std::array<int, 4>>& quads,
                                  const std::vector<std::array<int, 3>>& tris);

}  // namespace wovenform::macro
