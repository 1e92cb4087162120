#include "macro/post/wrinkle.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

namespace wovenform::macro {

std::vector<std::vector<int>> element_neighbours(const std::vector<std::array<int, 4>>& quads,
                                                 const std::vector<std::array<int, 3>>& tris) {
  std::map<std::pair<int, int>, std::vector<int>> edges;
  auto add = [&](int e, const int* n, int k) {
    for (int i = 0; i < k; ++i) {
      const int a = n[i], b = n[(i + 1) % k];
      edges[{std::min(a, b), std::max(a, b)}].push_back(e);
    }
  };
  for (std::size_t e = 0; e < quads.size(); ++e) add(static_cast<int>(e), quads[e].data(), 4);
  for (std::size_t e = 0; e < tris.size(); ++e) add(static_cast<int>(quads.size() + e), tris[e].data(), 3);
  std::vector<std::vector<int>> nb(quads.size() + tris.size());
  for (const auto& [edge, els] : edges)
    for (int a : els)
      for (int b : els)
        if (a != b) nb[static_cast<std::size_t>(a)].push_back(b);
  return nb;
}

std::vector<Vec3> element_normals(const std::vector<Vec3>& x, const std::vector<std::array<int, 4>>& quads,
                                  const std::vector<std::array<int, 3>>& tris) {
  std::vector<Vec3> n;
  n.reserve(quads.size() + tris.size());
  auto unit = [](Vec3 v) {
    const double l = norm(v);
    return l > 0 ? (1.0 / l) * v : Vec3{0, 0, 1};
  };
  for (const auto& q : quads)
    n.push_back(unit(cross(x[static_cast<std::size_t>(q[2])] - x[static_cast<std::size_t>(q[0])],
                           x[static_cast<std::size_t>(q[3])] - x[static_cast<std::size_t>(q[1])])));
  for (const auto& t : tris)
    n.push_back(unit(cross(x[static_cast<std::size_t>(t[1])] - x[static_cast<std::size_t>(t[0])],
                           x[static_cast<std::size_t>(t[2])] - x[static_cast<std::size_t>(t[0])])));
  return n;
}

std::vector<double> wrinkle_indicator_deg(const std::vector<Vec3>& x, const std::vector<std::array<int, 4>>& quads,
                                          const std::vector<std::array<int, 3>>& tris,
                                          const std::vector<std::vector<int>>& neighbours) {
  const std::vector<Vec3> n = element_normals(x, quads, tris);
  std::vector<double> w(n.size(), 0.0);
  for (std::size_t e = 0; e < n.size(); ++e)
    for (int o : neighbours[e]) {
      const double c = std::clamp(dot(n[e], n[static_cast<std::size_t>(o)]), -1.0, 1.0);
      w[e] = std::max(w[e], std::acos(c) * 180 / std::numbers::pi);
    }
  return w;
}

}  // namespace wovenform::macro
