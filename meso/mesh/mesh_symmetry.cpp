#include "meso/mesh/mesh_symmetry.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <unordered_set>

namespace wovenform::meso {
namespace {

/// Points on a grid of spacing h, in-plane coordinates wrapped into the periods.
class PointSet {
 public:
  PointSet(double L, Eigen::Vector2d origin, double h, double tol)
      : L_(L), origin_(origin), h_(h), tol_(tol) {}
  void insert(const Eigen::Vector3d& p, int tag) { keys_.insert(key(p, tag, 0, 0, 0)); }
  /// Whether a point within the tolerance is in the set (the neighbouring grid cells included).
  bool contains(const Eigen::Vector3d& p, int tag) const {
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j)
        for (int k = -1; k <= 1; ++k)
          if (keys_.count(key(p, tag, i, j, k))) return true;
    return false;
  }

 private:
  struct Key {
    long i, j, k;
    int tag;
    bool operator==(const Key& o) const { return i == o.i && j == o.j && k == o.k && tag == o.tag; }
  };
  struct Hash {
    size_t operator()(const Key& k) const {
      return static_cast<size_t>(k.i * 73856093L ^ k.j * 19349663L ^ k.k * 83492791L ^ k.tag);
    }
  };
  double wrap(double x, double o) const {
    double u = (x - o) / L_;
    u -= std::floor(u);
    if ((1 - u) * L_ < tol_) u = 0;  // on the far border: the near one
    return u * L_;
  }
  Key key(const Eigen::Vector3d& p, int tag, int di, int dj, int dk) const {
    const long n = std::lround(L_ / h_);
    auto cell = [&](double v) { return static_cast<long>(std::floor(v / h_)); };
    // the far border's cells wrap onto the near one's
    return {((cell(wrap(p.x(), origin_.x())) + di) % n + n) % n,
            ((cell(wrap(p.y(), origin_.y())) + dj) % n + n) % n, cell(p.z()) + dk, tag};
  }
  double L_;
  Eigen::Vector2d origin_;
  double h_, tol_;
  std::unordered_set<Key, Hash> keys_;
};

}  // namespace

bool warp_weft_mirror(const HexMesh& mesh, double tol) {
  const double L = mesh.cell_x_mm;
  if (mesh.nodes.empty() || mesh.hexes.empty() || mesh.hex_yarn.size() != mesh.hexes.size() ||
      !(L > 0) || std::abs(mesh.cell_y_mm - L) > tol)
    return false;
  if (std::abs(mesh.warp_spacing_mm - mesh.weft_spacing_mm) > tol) return false;
  Eigen::Vector3d lo = mesh.nodes[0], hi = lo;
  for (const auto& x : mesh.nodes) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  const double h = 10 * tol;
  // Nodes (tag 0) and centroids tagged by family (1 warp, 2 weft).
  PointSet set(L, lo.head<2>(), h, tol);
  std::vector<Eigen::Vector3d> centroid(mesh.hexes.size());
  std::vector<int> family(mesh.hexes.size());
  for (const auto& x : mesh.nodes) set.insert(x, 0);
  for (size_t e = 0; e < mesh.hexes.size(); ++e) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int n : mesh.hexes[e]) c += mesh.nodes[n];
    centroid[e] = c / 8;
    const int y = mesh.hex_yarn[e];
    if (y < 0 || y >= static_cast<int>(mesh.yarns.size())) return false;
    family[e] = mesh.yarns[y].family == YarnFamily::warp ? 1 : 2;
    set.insert(centroid[e], family[e]);
  }
  // The lowest node (then the first in x, y) must land on a node at the image's height.
  int n0 = 0;
  for (int n = 1; n < static_cast<int>(mesh.nodes.size()); ++n) {
    const auto &a = mesh.nodes[n], &b = mesh.nodes[n0];
    if (std::make_tuple(a.z(), a.x(), a.y()) < std::make_tuple(b.z(), b.x(), b.y())) n0 = n;
  }
  for (int s = 0; s < 8; ++s) {
    const double sx = s & 1 ? -1 : 1, sy = s & 2 ? -1 : 1, sz = s & 4 ? -1 : 1;
    const double cz = sz > 0 ? 0.0 : lo.z() + hi.z();  // z -> -z keeps the cell's height
    auto image0 = [&](const Eigen::Vector3d& x) {
      return Eigen::Vector3d(sx * x.y(), sy * x.x(), sz * x.z() + cz);
    };
    const Eigen::Vector3d p0 = image0(mesh.nodes[n0]);
    for (const auto& m : mesh.nodes) {
      if (std::abs(m.z() - p0.z()) > tol) continue;
      const Eigen::Vector3d shift(m.x() - p0.x(), m.y() - p0.y(), 0.0);
      bool all = true;
      for (size_t n = 0; n < mesh.nodes.size() && all; ++n)
        all = set.contains(image0(mesh.nodes[n]) + shift, 0);
      for (size_t e = 0; e < mesh.hexes.size() && all; ++e)
        all = set.contains(image0(centroid[e]) + shift, 3 - family[e]);
      if (all) return true;
    }
  }
  return false;
}

}  // namespace wovenform::meso
