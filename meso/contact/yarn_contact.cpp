#include "meso/contact/yarn_contact.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <string>

#include "common/errors.hpp"
#include "common/work_sharing.hpp"

namespace wovenform::meso {
namespace {

/// Axis-aligned bounding volume tree over boxes (median split on the longest axis).
class BoxTree {
 public:
  void build(std::vector<Eigen::AlignedBox3d> boxes) {
    boxes_ = std::move(boxes);
    order_.resize(boxes_.size());
    std::iota(order_.begin(), order_.end(), 0);
    nodes_.clear();
    if (!boxes_.empty()) build_node(0, static_cast<int>(order_.size()));
  }
  /// Indices of the boxes that contain p.
  void query(const Eigen::Vector3d& p, std::vector<int>& out) const {
    if (nodes_.empty()) return;
    int stack[128], top = 0;
    stack[top++] = 0;
    while (top) {
      const Node& n = nodes_[stack[--top]];
      if (!n.box.contains(p)) continue;
      if (n.left < 0) {
        for (int k = n.begin; k < n.end; ++k)
          if (boxes_[order_[k]].contains(p)) out.push_back(order_[k]);
      } else {
        stack[top++] = n.left;
        stack[top++] = n.right;
      }
    }
  }

 private:
  struct Node {
    Eigen::AlignedBox3d box;
    int begin, end, left = -1, right = -1;
  };
  int build_node(int b, int e) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back({Eigen::AlignedBox3d(), b, e});
    Eigen::AlignedBox3d box;
    for (int k = b; k < e; ++k) box.extend(boxes_[order_[k]]);
    nodes_[id].box = box;
    if (e - b > 8) {
      int axis;
      box.sizes().maxCoeff(&axis);
      const int m = (b + e) / 2;
      std::nth_element(order_.begin() + b, order_.begin() + m, order_.begin() + e,
                       [&](int i, int j) {
                         return boxes_[i].center()[axis] < boxes_[j].center()[axis];
                       });
      const int l = build_node(b, m);
      const int r = build_node(m, e);
      nodes_[id].left = l;
      nodes_[id].right = r;
    }
    return id;
  }
  std::vector<Eigen::AlignedBox3d> boxes_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

Eigen::Vector4d shape(const Eigen::Vector2d& xi) {
  const double a = xi[0], b = xi[1];
  return 0.25 * Eigen::Vector4d((1 - a) * (1 - b), (1 + a) * (1 - b), (1 + a) * (1 + b),
                                (1 - a) * (1 + b));
}

/// Catmull-Rom weights of the span between points 0 and 1 of four (-1, 0, 1, 2) at local
/// coordinate x in [-1, 1] (t = (x + 1) / 2), with their first and second derivatives in x.
void catmull_rom(double x, double b[4], double db[4], double ddb[4]) {
  const double t = 0.5 * (x + 1), t2 = t * t, t3 = t2 * t;
  b[0] = 0.5 * (-t + 2 * t2 - t3);
  b[1] = 0.5 * (2 - 5 * t2 + 3 * t3);
  b[2] = 0.5 * (t + 4 * t2 - 3 * t3);
  b[3] = 0.5 * (-t2 + t3);
  db[0] = 0.25 * (-1 + 4 * t - 3 * t2);
  db[1] = 0.25 * (-10 * t + 9 * t2);
  db[2] = 0.25 * (1 + 8 * t - 9 * t2);
  db[3] = 0.25 * (-2 * t + 3 * t2);
  ddb[0] = 0.125 * (4 - 6 * t);
  ddb[1] = 0.125 * (-10 + 18 * t);
  ddb[2] = 0.125 * (8 - 18 * t);
  ddb[3] = 0.125 * (-2 + 6 * t);
}

/// A point of a master surface with its first and second derivatives in the local coordinates.
struct SurfacePoint {
  Eigen::Vector3d x, ta, tb, taa, tbb, tab;
};

/// The foot point of p on a surface evaluated by at(xi, point): Newton for the stationary point
/// of |p - x(a, b)|^2, Gauss-Newton where the Newton matrix is not positive definite (far from a
/// warped face). On a warped face seen from afar it may not settle in a few iterations: an
/// unsettled xi is no projection (it once gave a node 0.34 mm from a face a "gap" of -0.03 mm, a
/// penetration out of nothing). The iteration starts from `start` (the pair's last foot point)
/// and, when it does not settle from there, again from the centre. Then the unit normal
/// ta x tb, the gap along it, and (if dn_dp) the turning of the normal with p: the foot moves
/// as dxi = A^-1 T^T dp (A the Newton matrix, T = [ta tb]) and the normal with the foot as
/// n_a = (I - n n^T)(ta_a x tb + ta x tb_a) / |ta x tb|. True when the foot lies within the
/// face's [-1, 1]^2 or a little beyond (2 %: a node on the border of a master surface does not
/// switch in and out of contact between iterations).
template <class At>
bool foot_point(const At& at, const Eigen::Vector3d& p, const Eigen::Vector2d& start,
                Eigen::Vector2d& xi, SurfacePoint& s, double& gap, Eigen::Vector3d& normal,
                Eigen::Matrix3d* dn_dp) {
  auto iterate = [&](const Eigen::Vector2d& from) {
    xi = from;
    for (int it = 0; it < 20; ++it) {
      at(xi, s);
      const Eigen::Vector3d d = p - s.x;
      const double g00 = s.ta.dot(s.ta), g11 = s.tb.dot(s.tb);
      double a00 = g00 - s.taa.dot(d), a11 = g11 - s.tbb.dot(d), a01 = s.ta.dot(s.tb) - s.tab.dot(d);
      const double r0 = s.ta.dot(d), r1 = s.tb.dot(d);
      double det = a00 * a11 - a01 * a01;
      const bool newton = a00 > 0 && det > 1e-12 * g00 * g11;
      if (!newton) a00 = g00, a11 = g11, a01 = s.ta.dot(s.tb), det = a00 * a11 - a01 * a01;
      const Eigen::Vector2d step((a11 * r0 - a01 * r1) / det, (a00 * r1 - a01 * r0) / det);
      if (!step.allFinite()) return false;
      xi += step;
      if (xi.cwiseAbs().maxCoeff() > 3) return false;  // the foot is far beyond the face
      // Newton converges quadratically: after a step s the error is of order s^2 (the face's
      // warp over its size times s^2 at most), so a step below 1e-5 leaves less than the 1e-10
      // that Gauss-Newton, linear, must reach step by step. From the last foot (warm start) one
      // step is then usually enough.
      if (step.norm() < (newton ? 1e-5 : 1e-10)) return true;
    }
    return false;
  };
  if (!iterate(start) && (start.isZero() || !iterate(Eigen::Vector2d::Zero()))) {
    xi.setZero();  // no foot point: the next projection of the pair starts from the centre
    return false;
  }
  at(xi, s);
  normal = s.ta.cross(s.tb);
  const double nn = normal.norm();
  if (!(nn > 0)) return false;
  normal /= nn;
  const Eigen::Vector3d d = p - s.x;
  gap = normal.dot(d);
  if (dn_dp) {
    Eigen::Matrix2d A;
    A << s.ta.dot(s.ta) - s.taa.dot(d), s.ta.dot(s.tb) - s.tab.dot(d),
        s.ta.dot(s.tb) - s.tab.dot(d), s.tb.dot(s.tb) - s.tbb.dot(d);
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - normal * normal.transpose();
    Eigen::Matrix<double, 3, 2> dn, T;
    dn.col(0) = P * (s.taa.cross(s.tb) + s.ta.cross(s.tab)) / nn;
    dn.col(1) = P * (s.tab.cross(s.tb) + s.ta.cross(s.tbb)) / nn;
    T << s.ta, s.tb;
    *dn_dp = dn * A.inverse() * T.transpose();
  }
  const double tol = 0.02;
  return std::abs(xi[0]) <= 1 + tol && std::abs(xi[1]) <= 1 + tol;
}

/// Largest sum of the absolute patch weights (1 + t (1 - t) per direction, at t = 1/2).
constexpr double kPatchWeightSum = 1.5625;

/// Normal penalty law with a C1 ramp of width delta: force p(g) >= 0 [N], dp/dg, energy [mJ].
/// Penetrations d = -g > 0 beyond the ramp: p = k (delta / 2 + d) (ds <= 0), or, stiffening,
/// p = k (delta / 2 + ds (exp(d / ds) - 1)) (dp/dd = k exp(d / ds), C1 with the ramp at g = 0).
void normal_law(double k, double delta, double ds, double g, double& p, double& dp, double& w) {
  if (delta <= 0 && ds <= 0) {
    p = g < 0 ? -k * g : 0.0;
    dp = g < 0 ? -k : 0.0;
    w = g < 0 ? 0.5 * k * g * g : 0.0;
    return;
  }
  if (g >= delta) {
    p = dp = w = 0;
  } else if (g >= 0) {
    p = k * (delta - g) * (delta - g) / (2 * delta);
    dp = -k * (delta - g) / delta;
    w = k * std::pow(delta - g, 3) / (6 * delta);
  } else if (ds > 0) {
    const double d = -g, ex = std::exp(std::min(d / ds, 50.0));
    p = k * (0.5 * delta + ds * (ex - 1));
    dp = -k * ex;
    w = k * (delta * delta / 6 + 0.5 * delta * d + ds * ds * (ex - 1) - ds * d);
  } else {
    p = k * (-g + 0.5 * delta);
    dp = -k;
    w = k * (delta * delta / 6 + 0.5 * g * g - 0.5 * g * delta);
  }
}
}  // namespace

bool YarnContact::project(const std::array<Eigen::Vector3d, 4>& x, const Eigen::Vector3d& p,
                          double& gap, Eigen::Vector2d& xi, Eigen::Vector3d& normal,
                          const Eigen::Vector2d& start) {
  // The bilinear face x(a, b) = c0 + a c1 + b c2 + a b c3: tangents c1 + b c3, c2 + a c3, and
  // the only second derivative x_ab = c3.
  const Eigen::Vector3d c0 = 0.25 * (x[0] + x[1] + x[2] + x[3]);
  const Eigen::Vector3d c1 = 0.25 * (-x[0] + x[1] + x[2] - x[3]);
  const Eigen::Vector3d c2 = 0.25 * (-x[0] - x[1] + x[2] + x[3]);
  const Eigen::Vector3d c3 = 0.25 * (x[0] - x[1] + x[2] - x[3]);
  auto at = [&](const Eigen::Vector2d& q, SurfacePoint& s) {
    s.ta = c1 + q[1] * c3;
    s.tb = c2 + q[0] * c3;
    s.x = c0 + q[0] * c1 + q[1] * s.tb;
    s.taa.setZero(), s.tbb.setZero(), s.tab = c3;
  };
  SurfacePoint s;
  return foot_point(at, p, start, xi, s, gap, normal, nullptr);
}

std::array<double, 16> YarnContact::patch_weights(const Eigen::Vector2d& xi) {
  double ba[4], da[4], dda[4], bb[4], db[4], ddb[4];
  catmull_rom(xi[0], ba, da, dda);
  catmull_rom(xi[1], bb, db, ddb);
  std::array<double, 16> w;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) w[i + 4 * j] = ba[i] * bb[j];
  return w;
}

bool YarnContact::project_patch(const std::array<Eigen::Vector3d, 16>& net,
                                const Eigen::Vector3d& p, double& gap, Eigen::Vector2d& xi,
                                Eigen::Vector3d& normal, const Eigen::Vector2d& start,
                                Eigen::Matrix3d* dn_dp) {
  auto at = [&](const Eigen::Vector2d& q, SurfacePoint& s) {
    double ba[4], da[4], dda[4], bb[4], db[4], ddb[4];
    catmull_rom(q[0], ba, da, dda);
    catmull_rom(q[1], bb, db, ddb);
    s.x.setZero(), s.ta.setZero(), s.tb.setZero(), s.taa.setZero(), s.tbb.setZero(),
        s.tab.setZero();
    for (int j = 0; j < 4; ++j) {
      Eigen::Vector3d r = Eigen::Vector3d::Zero(), ra = r, raa = r;  // row j at q[0]
      for (int i = 0; i < 4; ++i) {
        const Eigen::Vector3d& x = net[i + 4 * j];
        r += ba[i] * x, ra += da[i] * x, raa += dda[i] * x;
      }
      s.x += bb[j] * r, s.ta += bb[j] * ra, s.tb += db[j] * r;
      s.taa += bb[j] * raa, s.tbb += ddb[j] * r, s.tab += db[j] * ra;
    }
  };
  SurfacePoint s;
  return foot_point(at, p, start, xi, s, gap, normal, dn_dp);
}

bool YarnContact::edge_gap(const std::array<Eigen::Vector3d, 4>& x, const Eigen::Vector3d& p,
                           double& gap, Eigen::Vector2d& xi, Eigen::Vector3d& normal,
                           Eigen::Vector3d& edge, std::array<int, 2>& edges) {
  // The edges of a bilinear face are straight: edge k runs from node k to node k+1, and its
  // parameter t in [0, 1] maps to the local coordinates below.
  double best = 1e300, t_best = 0;
  int k_best = -1;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d e = x[(k + 1) % 4] - x[k];
    const double ee = e.squaredNorm();
    const double t = ee > 0 ? std::clamp((p - x[k]).dot(e) / ee, 0.0, 1.0) : 0.0;
    const double d2 = (p - x[k] - t * e).squaredNorm();
    if (d2 < best) best = d2, t_best = t, k_best = k;
  }
  if (k_best < 0) return false;
  const double t = t_best;
  edge.setZero();
  edges = {k_best, -1};
  if (t > 0 && t < 1)
    edge = (x[(k_best + 1) % 4] - x[k_best]).normalized();
  else  // a corner: node k_best (t = 0, also on edge k_best - 1) or k_best + 1 (edge k_best + 1)
    edges[1] = t == 0 ? (k_best + 3) % 4 : (k_best + 1) % 4;
  switch (k_best) {
    case 0: xi = {-1 + 2 * t, -1}; break;
    case 1: xi = {1, -1 + 2 * t}; break;
    case 2: xi = {1 - 2 * t, 1}; break;
    default: xi = {-1, 1 - 2 * t}; break;
  }
  const double a = xi[0], b = xi[1];
  const Eigen::Vector4d Na(-0.25 * (1 - b), 0.25 * (1 - b), 0.25 * (1 + b), -0.25 * (1 + b));
  const Eigen::Vector4d Nb(-0.25 * (1 - a), -0.25 * (1 + a), 0.25 * (1 + a), 0.25 * (1 - a));
  const Eigen::Vector4d N = shape(xi);
  Eigen::Vector3d q = Eigen::Vector3d::Zero(), ta = q, tb = q;
  for (int j = 0; j < 4; ++j) q += N[j] * x[j], ta += Na[j] * x[j], tb += Nb[j] * x[j];
  Eigen::Vector3d n_face = ta.cross(tb);
  if (!(n_face.norm() > 0)) return false;
  n_face.normalize();
  const Eigen::Vector3d d = p - q;
  const double side = d.dot(n_face) > 0 ? 1.0 : -1.0;  // in front of the face, or behind it
  const double dist = d.norm();
  gap = side * dist;
  normal = dist > 1e-12 * std::sqrt(ta.squaredNorm() + tb.squaredNorm())
               ? Eigen::Vector3d(side * d / dist)
               : n_face;
  return true;
}

YarnContact::YarnContact(const HexMesh& mesh, ContactSettings s)
    : settings_(s), X_(mesh.nodes), Lx_(mesh.cell_x_mm), Ly_(mesh.cell_y_mm),
      num_nodes_(static_cast<int>(mesh.nodes.size())) {
  if (!(s.penalty_N_mm3 > 0) || !(s.friction >= 0) || !(s.ramp_mm >= 0) ||
      !(s.tangential_ratio > 0) || !(s.start_gap_fraction >= 0 && s.start_gap_fraction <= 1))
    throw common::InputError("contact", "settings",
                             "penalty " + std::to_string(s.penalty_N_mm3) + ", friction " +
                                 std::to_string(s.friction),
                             "penalty > 0, friction >= 0, ramp >= 0, tangential ratio > 0");
  if (mesh.yarn_surface.size() < 2)
    throw common::InputError("contact", "yarn_surface", std::to_string(mesh.yarn_surface.size()),
                             "surfaces of at least two yarns");
  std::vector<double> area(mesh.nodes.size(), 0.0);
  std::vector<int> yarn_of(mesh.nodes.size(), -1);
  double edge_sum = 0;
  int edges = 0;
  for (int y = 0; y < static_cast<int>(mesh.yarn_surface.size()); ++y)
    for (const SurfaceQuad& q : mesh.yarn_surface[y]) {
      faces_.push_back({q.nodes, y, {}, {-1, -1, -1, -1}});
      const Eigen::Vector3d &a = X_[q.nodes[0]], &b = X_[q.nodes[1]], &c = X_[q.nodes[2]],
                            &d = X_[q.nodes[3]];
      const double A = 0.5 * (c - a).cross(d - b).norm();
      for (int k = 0; k < 4; ++k) {
        area[q.nodes[k]] += 0.25 * A;
        yarn_of[q.nodes[k]] = y;
        edge_sum += (X_[q.nodes[k]] - X_[q.nodes[(k + 1) % 4]]).norm();
        ++edges;
      }
    }
  for (int n = 0; n < static_cast<int>(area.size()); ++n)
    if (area[n] > 0) slaves_.push_back({n, yarn_of[n], area[n]});
  // Neighbours across each edge (the other face of the same yarn on it), and free border edges:
  // on no other face and not on the cell's cut (where the yarn continues in its image).
  std::vector<char> on_cut(mesh.nodes.size(), 0);
  for (const PeriodicPair& pp : mesh.periodic) on_cut[pp.node] = on_cut[pp.image] = 1;
  std::map<std::pair<int, int>, std::vector<int>> edge_faces;
  auto key = [](int a, int b) { return std::make_pair(std::min(a, b), std::max(a, b)); };
  for (int i = 0; i < static_cast<int>(faces_.size()); ++i)
    for (int k = 0; k < 4; ++k)
      edge_faces[key(faces_[i].nodes[k], faces_[i].nodes[(k + 1) % 4])].push_back(i);
  for (int i = 0; i < static_cast<int>(faces_.size()); ++i)
    for (int k = 0; k < 4; ++k) {
      Face& f = faces_[i];
      const int a = f.nodes[k], b = f.nodes[(k + 1) % 4];
      const std::vector<int>& on = edge_faces[key(a, b)];
      f.neighbour[k] = -1;
      for (int j : on)
        if (j != i && faces_[j].yarn == f.yarn) f.neighbour[k] = j;
      f.free_edge[k] = f.neighbour[k] < 0 && !(on_cut[a] && on_cut[b]);
    }
  for (Face& f : faces_)
    for (int k = 0; k < 4; ++k) f.net[k] = f.nodes[k];
  if (settings_.smooth_surfaces) build_nets(mesh);
  if (settings_.search_margin_mm < 0) settings_.search_margin_mm = edge_sum / std::max(edges, 1);
  if (settings_.max_depth_mm < 0) settings_.max_depth_mm = 0.25 * settings_.search_margin_mm;
  state_.assign(slaves_.size(), {});
  trial_ = state_;
  sleep_.assign(slaves_.size(), {});
  last_hit_.assign(slaves_.size(), -1);
}

void YarnContact::build_nets(const HexMesh& mesh) {
  // Periodic images are one vertex of a yarn's surface: rep[n] the class's first node, off[n]
  // the cell vectors from it (X[n] = X[rep] + off Lx, Ly). X[image] = X[node] - shift.
  const int nn = num_nodes_;
  std::vector<std::vector<std::pair<int, std::array<int, 2>>>> link(nn);
  for (const PeriodicPair& pp : mesh.periodic) {
    link[pp.node].push_back({pp.image, {-pp.shift_x, -pp.shift_y}});
    link[pp.image].push_back({pp.node, {pp.shift_x, pp.shift_y}});
  }
  std::vector<int> rep(nn, -1);
  std::vector<std::array<int, 2>> off(nn, {0, 0});
  for (int n0 = 0; n0 < nn; ++n0) {
    if (rep[n0] >= 0) continue;
    std::vector<int> todo{n0};
    rep[n0] = n0;
    while (!todo.empty()) {
      const int n = todo.back();
      todo.pop_back();
      for (const auto& [m, s] : link[n])
        if (rep[m] < 0) rep[m] = n0, off[m] = {off[n][0] + s[0], off[n][1] + s[1]}, todo.push_back(m);
    }
  }
  // Faces at each vertex, and the face on each edge, of the same yarn (vertices as classes).
  std::map<std::pair<int, int>, std::vector<int>> at_vertex;  // (yarn, rep) -> faces
  for (int i = 0; i < static_cast<int>(faces_.size()); ++i)
    for (int k = 0; k < 4; ++k) at_vertex[{faces_[i].yarn, rep[faces_[i].nodes[k]]}].push_back(i);
  auto pos = [&](int g, int v) {  // position of vertex v in face g, or -1
    for (int m = 0; m < 4; ++m)
      if (rep[faces_[g].nodes[m]] == v) return m;
    return -1;
  };
  struct Slot {
    int node = -1;
    std::array<int, 2> shift{};
  };
  for (int i = 0; i < static_cast<int>(faces_.size()); ++i) {
    Face& f = faces_[i];
    std::array<int, 4> v;
    for (int k = 0; k < 4; ++k) v[k] = rep[f.nodes[k]];
    // A face's nodes in f's frame: its node plus the cell vectors that bring its copy of a
    // shared vertex onto f's.
    auto frame = [&](int g, int vertex, int k) -> std::array<int, 2> {
      const int n = faces_[g].nodes[pos(g, vertex)];
      return {off[f.nodes[k]][0] - off[n][0], off[f.nodes[k]][1] - off[n][1]};
    };
    // Four distinct vertices, each with four faces.
    bool regular = v[0] != v[1] && v[1] != v[2] && v[2] != v[3] && v[0] != v[2] &&
                   v[1] != v[3] && v[0] != v[3];
    std::array<const std::vector<int>*, 4> ring{};
    for (int k = 0; k < 4 && regular; ++k) {
      ring[k] = &at_vertex[{f.yarn, v[k]}];
      regular = ring[k]->size() == 4;
    }
    if (!regular) continue;
    // The other face on edge k (vertices k, k+1).
    std::array<int, 4> across{-1, -1, -1, -1};
    for (int k = 0; k < 4 && regular; ++k) {
      for (int g : *ring[k])
        if (g != i && pos(g, v[(k + 1) % 4]) >= 0) across[k] = across[k] < 0 ? g : -2;
      regular = across[k] >= 0;
    }
    if (!regular) continue;
    std::array<Slot, 16> net;
    auto slot = [&](int a, int b) -> Slot& { return net[(a + 1) + 4 * (b + 1)]; };
    // Node of face g next to vertex a that is not vertex b, in f's frame (k: a is f's node k).
    auto beside = [&](int g, int k, int b) {
      const int m = pos(g, v[k]);
      for (int step : {1, 3}) {
        const int n = faces_[g].nodes[(m + step) % 4];
        if (rep[n] != b) return Slot{n, frame(g, v[k], k)};
      }
      return Slot{};
    };
    const int c[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};  // grid position of node k
    for (int k = 0; k < 4; ++k) slot(c[k][0], c[k][1]) = Slot{f.nodes[k], {0, 0}};
    slot(0, -1) = beside(across[0], 0, v[1]), slot(1, -1) = beside(across[0], 1, v[0]);
    slot(2, 0) = beside(across[1], 1, v[2]), slot(2, 1) = beside(across[1], 2, v[1]);
    slot(1, 2) = beside(across[2], 2, v[3]), slot(0, 2) = beside(across[2], 3, v[2]);
    slot(-1, 1) = beside(across[3], 3, v[0]), slot(-1, 0) = beside(across[3], 0, v[3]);
    // The diagonal face at node k (the fourth face there) and its node opposite the vertex; it
    // must continue both neighbours (its nodes beside the vertex are theirs).
    const int diag[4][2] = {{-1, -1}, {2, -1}, {2, 2}, {-1, 2}};
    for (int k = 0; k < 4 && regular; ++k) {
      const int e0 = across[k], e1 = across[(k + 3) % 4];
      int d = -1;
      for (int g : *ring[k])
        if (g != i && g != e0 && g != e1) d = g;
      regular = d >= 0;
      if (!regular) break;
      const int m = pos(d, v[k]);
      const int nb1 = rep[faces_[d].nodes[(m + 1) % 4]], nb3 = rep[faces_[d].nodes[(m + 3) % 4]];
      const int s0 = rep[beside(e0, k, v[(k + 1) % 4]).node];
      const int s1 = rep[beside(e1, k, v[(k + 3) % 4]).node];
      regular = (nb1 == s0 && nb3 == s1) || (nb1 == s1 && nb3 == s0);
      slot(diag[k][0], diag[k][1]) = Slot{faces_[d].nodes[(m + 2) % 4], frame(d, v[k], k)};
    }
    for (const Slot& q : net) regular = regular && q.node >= 0;
    if (!regular) continue;
    f.net_size = 16;
    for (int q = 0; q < 16; ++q) f.net[q] = net[q].node, f.net_shift[q] = net[q].shift;
  }
}

int YarnContact::smoothed_faces() const {
  int n = 0;
  for (const Face& f : faces_) n += f.net_size == 16;
  return n;
}

std::array<double, 16> YarnContact::weights(int f, const Eigen::Vector2d& xi) const {
  if (faces_[f].net_size == 16) return patch_weights(xi);
  std::array<double, 16> w{};
  const Eigen::Vector4d N = shape(xi);
  for (int k = 0; k < 4; ++k) w[k] = N[k];
  return w;
}

bool YarnContact::update(const Eigen::VectorXd& u, const DriverH& H) {
  auto x = [&](int n) -> Eigen::Vector3d { return X_[n] + u.segment<3>(3 * n); };
  const Eigen::Vector3d cx = Lx_ * (Eigen::Vector3d::UnitX() + H.col(0));
  const Eigen::Vector3d cy = Ly_ * (Eigen::Vector3d::UnitY() + H.col(1));
  // The patches' distance from their quads widens their boxes; the first search's stress-free
  // start projects the slaves.
  const bool first_search = offset_.empty();
  if (settings_.smooth_surfaces || (first_search && settings_.stress_free_start))
    face_geometry(u, cx, cy);
  const double m = settings_.search_margin_mm + settings_.ramp_mm;
  std::vector<Eigen::AlignedBox3d> boxes;
  boxes.reserve(faces_.size());
  for (size_t f = 0; f < faces_.size(); ++f) {
    Eigen::AlignedBox3d b;
    for (int n : faces_[f].nodes) b.extend(x(n));
    const double dev = settings_.smooth_surfaces ? geo_[f].dev : 0.0;
    b.min().array() -= m + dev;
    b.max().array() += m + dev;
    boxes.push_back(b);
  }
  BoxTree tree;
  tree.build(std::move(boxes));
  const int range = settings_.periodic ? 1 : 0;
  std::vector<Candidate> cand;
  std::vector<int> hits;
  for (int s = 0; s < static_cast<int>(slaves_.size()); ++s) {
    const Eigen::Vector3d p = x(slaves_[s].node);
    for (int sx = -range; sx <= range; ++sx)
      for (int sy = -range; sy <= range; ++sy) {
        hits.clear();
        tree.query(p - sx * cx - sy * cy, hits);
        std::sort(hits.begin(), hits.end());
        for (int f : hits)
          if (settings_.two_pass ? faces_[f].yarn != slaves_[s].yarn
                                 : faces_[f].yarn < slaves_[s].yarn)
            cand.push_back({s, f, sx, sy});
      }
  }
  const auto same = [](const Candidate& a, const Candidate& b) {
    return a.slave == b.slave && a.face == b.face && a.sx == b.sx && a.sy == b.sy;
  };
  const bool changed = first_.size() != slaves_.size() + 1 || cand.size() != candidates_.size() ||
                       !std::equal(cand.begin(), cand.end(), candidates_.begin(), same);
  if (!changed) return false;
  // Slaves whose candidates are unchanged keep their projections' warm starts and their sleep.
  std::vector<int> first(slaves_.size() + 1, 0);
  for (const Candidate& c : cand) ++first[c.slave + 1];
  for (size_t k = 0; k < slaves_.size(); ++k) first[k + 1] += first[k];
  std::vector<Eigen::Vector2d> foot(cand.size(), Eigen::Vector2d::Zero());
  for (size_t k = 0; k < slaves_.size(); ++k) {
    const int n_new = first[k + 1] - first[k];
    const bool kept = first_.size() == first.size() && first_[k + 1] - first_[k] == n_new &&
                      std::equal(cand.begin() + first[k], cand.begin() + first[k + 1],
                                 candidates_.begin() + first_[k], same);
    if (kept)
      std::copy(foot_.begin() + first_[k], foot_.begin() + first_[k + 1], foot.begin() + first[k]);
    else
      sleep_[k] = Sleep{}, last_hit_[k] = -1;
  }
  candidates_ = std::move(cand);
  first_ = std::move(first);
  foot_ = std::move(foot);
  groups_stale_ = row_bound_stale_ = true;
  report_.candidates = static_cast<int>(candidates_.size());
  if (first_search) {  // the reference state
    offset_.assign(slaves_.size(), 0.0);
    if (settings_.stress_free_start) {
      const double g_start = settings_.start_gap_fraction * settings_.ramp_mm;
      for (int s = 0; s < static_cast<int>(slaves_.size()); ++s) {
        const Hit hit = closest(s, u, cx, cy);
        if (hit.candidate >= 0 && hit.gap < g_start) {
          offset_[s] = g_start - hit.gap;
          ++report_.adjusted;
          report_.max_offset_mm = std::max(report_.max_offset_mm, offset_[s]);
        }
      }
    }
  }
  return true;
}

const std::vector<std::vector<int>>& YarnContact::couplings() const {
  if (!groups_stale_) return groups_;
  groups_.clear();
  for (const Candidate& c : candidates_) {
    std::vector<int> g;
    const int ns = slaves_[c.slave].node;
    for (int i = 0; i < 3; ++i) g.push_back(3 * ns + i);
    const Face& F = faces_[c.face];
    bool hx = c.sx != 0, hy = c.sy != 0;
    for (int q = 0; q < F.net_size; ++q) {
      for (int i = 0; i < 3; ++i) g.push_back(3 * F.net[q] + i);
      hx = hx || F.net_shift[q][0] != 0, hy = hy || F.net_shift[q][1] != 0;
    }
    for (int i = 0; i < 3; ++i) {
      if (hx) g.push_back(3 * num_nodes_ + i);
      if (hy) g.push_back(3 * num_nodes_ + 3 + i);
    }
    groups_.push_back(std::move(g));
  }
  groups_stale_ = false;
  return groups_;
}

void YarnContact::fluctuation_change(const Eigen::VectorXd& u0, const DriverH& H0,
                                     const Eigen::VectorXd& u1, const DriverH& H1) {
  const DriverH dH = H1 - H0;
  node_move_.resize(num_nodes_);
  for (int n = 0; n < num_nodes_; ++n)
    node_move_[n] =
        (u1.segment<3>(3 * n) - u0.segment<3>(3 * n) - dH * X_[n].head<2>()).norm();
  face_move_.resize(faces_.size());
  for (size_t f = 0; f < faces_.size(); ++f) {
    double m = 0;
    for (int q = 0; q < faces_[f].net_size; ++q) m = std::max(m, node_move_[faces_[f].net[q]]);
    face_move_[f] = m;
  }
}

double YarnContact::relative_move(int s, double reach, double dH) const {
  double m = 0;
  for (int c = first_[s]; c < first_[s + 1]; ++c) m = std::max(m, face_move_[candidates_[c].face]);
  return node_move_[slaves_[s].node] + m + reach * dH;
}

void YarnContact::face_geometry(const Eigen::VectorXd& u, const Eigen::Vector3d& cx,
                                const Eigen::Vector3d& cy) {
  geo_.resize(faces_.size());
  for (size_t f = 0; f < faces_.size(); ++f) {
    FaceGeometry& g = geo_[f];
    const Face& F = faces_[f];
    for (int k = 0; k < 4; ++k) {
      const int n = F.nodes[k];
      g.x[k] = X_[n] + u.segment<3>(3 * n);
    }
    g.dev = 0;
    if (F.net_size == 16) {
      for (int q = 0; q < 16; ++q) {
        const int n = F.net[q];
        g.net[q] = X_[n] + u.segment<3>(3 * n) + F.net_shift[q][0] * cx + F.net_shift[q][1] * cy;
      }
      // Distance of the patch from the bilinear quad (class comment): the second differences
      // along a (rows j = -1..2) and along b (columns i = 0, 1).
      double da = 0, db = 0;
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 2; ++i)
          da = std::max(da, (g.net[i + 4 * j] - 2 * g.net[i + 1 + 4 * j] + g.net[i + 2 + 4 * j])
                                .norm());
      for (int i = 1; i < 3; ++i)
        for (int j = 0; j < 2; ++j)
          db = std::max(db, (g.net[i + 4 * j] - 2 * g.net[i + 4 * j + 4] + g.net[i + 4 * j + 8])
                                .norm());
      g.dev = 1.25 / 8 * da + db / 8;
    }
    g.centre = 0.25 * (g.x[0] + g.x[1] + g.x[2] + g.x[3]);
    const Eigen::Vector3d a = g.x[2] - g.x[0], b = g.x[3] - g.x[1];
    g.da = a.norm();
    g.db = b.norm();
    g.normal = a.cross(b);
    g.ndn = g.normal.norm();
    g.r2 = g.warp = 0;
    if (!(g.ndn > 0)) {
      g.normal.setZero();
      continue;
    }
    g.normal /= g.ndn;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d e = g.x[k] - g.centre;
      g.r2 = std::max(g.r2, e.squaredNorm());
      g.warp = std::max(g.warp, std::abs(g.normal.dot(e)));
    }
    g.warp += g.dev;
    if (g.dev > 0) g.r2 = std::pow(std::sqrt(g.r2) + g.dev, 2);
  }
}

YarnContact::Hit YarnContact::closest(int s, const Eigen::VectorXd& u, const Eigen::Vector3d& cx,
                                      const Eigen::Vector3d& cy, double* budget) const {
  const int ns = slaves_[s].node;
  const Eigen::Vector3d p_cell = X_[ns] + u.segment<3>(3 * ns);
  const double off = offset_.empty() ? 0.0 : offset_[s];
  // Per master body (a yarn with its periodic images: one tube, whose faces continue across the
  // cell's border into the next image): the nearest of the faces' projections and of the edge
  // points in front; below a valley (no face projects the node), the nearest edge point behind
  // when it is nearer than those. Rule and reasons in the class comment.
  struct Body {
    int yarn;
    Hit hit;              ///< nearest of the projections and the edges in front
    Hit valley;           ///< nearest edge point behind, on an edge the body continues across
    double blocked = 1e300;  ///< nearest edge point behind a free border edge (side unknown)
    double front = 1e300;    ///< nearest point in front of a face, inside the window or not
    bool projected = false;  ///< some face projects the node (inside it)
  };
  Body bodies[8];
  int nb = 0;
  const double window = settings_.ramp_mm + settings_.search_margin_mm;
  // The motion budget (class comment): the smallest over the candidates of its clearance over
  // the rate L at which the clearance can shrink.
  double clear = 1e300;
  const double depth_window = std::max(settings_.max_depth_mm, settings_.ramp_mm);
  const double side_window = depth_window + off;
  auto visit = [&](int c) {
    const Candidate& cd = candidates_[c];
    // The face in the cell and the node shifted back by the image's vector: gaps, local
    // coordinates and normals do not change under the translation.
    const FaceGeometry& G = geo_[cd.face];
    const std::array<Eigen::Vector3d, 4>& xm = G.x;
    const Eigen::Vector3d p = p_cell - cd.sx * cx - cd.sy * cy;
    // Cheap rejection before the bilinear projection: the plane through the centroid with the
    // normal of the diagonals gives the gap within the face's warp w, and the face lies within
    // the circumradius r of the centroid.
    const Eigen::Vector3d& nd = G.normal;
    const double ndn = G.ndn;
    // The node from the centroid: along the normal and in the plane (used again below).
    const Eigen::Vector3d dc = p - G.centre;
    const double d_normal = nd.dot(dc);
    const double in_plane2 = std::max(dc.squaredNorm() - d_normal * d_normal, 0.0);
    if (!(ndn > 0)) clear = 0;
    if (ndn > 0) {
      const double r2 = G.r2, w = G.warp;
      const double g_est = d_normal + off, slack = 2 * w + 0.05 * std::sqrt(r2);
      if (budget && clear > 0) {
        // Clear in front of the plane beyond the ramp (every point of the face, warp included,
        // is farther: no force, and the node is in front of every candidate: no valley), behind
        // it beyond the depth window, or beside it beyond the depth window (a point that far is
        // no penetration and no edge point of a valley that could be one).
        const double in_plane = std::sqrt(in_plane2);
        const double r = std::sqrt(r2);
        const double margin =
            std::max({g_est - slack - settings_.ramp_mm, -(g_est + slack) - depth_window,
                      in_plane - 1.1 * r - slack - side_window});
        // Rate of change per unit relative motion of each node: the normal turns by at most
        // kappa per mm (its diagonals change by twice the motion, the unit vector by twice the
        // relative change of a x b), dc moves by 1, the warp and the radius by 2 each; 10 % for
        // the second-order terms, which the cap at 5 % of the shorter diagonal keeps below that.
        // A patch's distance from its quad (in w and r) grows by at most 1.125 per unit motion
        // of its net's nodes (each second difference by 4), and the margin by 3.15 times that.
        const double da = G.da, db = G.db;
        const double kappa = 4 * (da + db) / ndn;
        const double patch = faces_[cd.face].net_size == 16 ? 3.6 : 0.0;
        const double L = 1.1 * (7.3 + patch + kappa * (2 * dc.norm() + 2 * r));
        clear = margin > 0 ? std::min({clear, margin / L, 0.05 * std::min(da, db)}) : 0.0;
      }
      if (g_est - slack >= window || g_est + slack < -settings_.max_depth_mm) return;
      // beyond the border: an edge point in front within the window, or one behind within
      // the depth window, lies at most sqrt(window^2 - g^2) farther out in the plane
      const double lim = g_est >= 0 ? window : settings_.max_depth_mm;
      const double g_lo = std::max(std::abs(g_est) - slack, 0.0);
      const double reach =
          1.1 * std::sqrt(r2) + std::sqrt(std::max(lim * lim - g_lo * g_lo, 0.0)) + slack;
      if (in_plane2 > reach * reach) return;
    }
    const int yarn = faces_[cd.face].yarn;
    int b = 0;
    while (b < nb && bodies[b].yarn != yarn) ++b;
    // A body that projects the node (no valley rule) only takes a nearer point: a face none of
    // whose points (within the projection's 2 % tolerance: 1.0404 times the corners' spread)
    // comes nearer than the body's hit changes nothing.
    if (b < nb && bodies[b].projected && bodies[b].hit.candidate >= 0 && ndn > 0) {
      const double gn = std::max(std::abs(d_normal) - 1.0404 * G.warp, 0.0);
      const double gi = std::max(std::sqrt(in_plane2) - 1.0404 * std::sqrt(G.r2), 0.0);
      const double near = bodies[b].hit.gap;
      if (gn * gn + gi * gi > near * near) return;
    }
    Hit h;
    h.candidate = c;
    const bool smooth = faces_[cd.face].net_size == 16;
    const bool inside = smooth ? project_patch(G.net, p, h.gap, h.xi, h.normal, foot_[c])
                               : project(xm, p, h.gap, h.xi, h.normal, foot_[c]);
    foot_[c] = h.xi;
    if (b == nb) {
      if (nb == 8) return;  // more yarns than a crossing can hold: keep the first ones
      bodies[nb++] = Body{yarn, Hit{}, Hit{}};
    }
    Body& B = bodies[b];
    // (1e-9: a node on a shared border, e.g. matching meshes, stays with the face projection.)
    const bool strictly = inside && h.xi.cwiseAbs().maxCoeff() <= 1 + 1e-9;
    B.projected = B.projected || strictly;
    // Beyond a patch's border the next patch, whose surface continues this one's, projects it.
    if (smooth && !strictly) return;
    if (!strictly) {
      Hit e = h;
      std::array<int, 2> ek;
      const Face& F = faces_[cd.face];
      if (edge_gap(xm, p, e.gap, e.xi, e.normal, e.edge, ek)) {
        e.on_border = true;
        // The side of an edge point: the sum of the normals of the faces that meet there (the
        // face's own plane alone puts a point outside a convex edge behind the other face, and
        // one inside a concave edge in front of it).
        Eigen::Vector3d nsum = nd;
        for (int k : ek)
          if (k >= 0 && F.neighbour[k] >= 0) nsum += geo_[F.neighbour[k]].normal;
        const double d = std::abs(e.gap);
        if (d > 0) {
          const Eigen::Vector3d r = (e.gap > 0 ? 1.0 : -1.0) * d * e.normal;  // p - q
          const double side = r.dot(nsum) > 0 ? 1.0 : -1.0;
          e.gap = side * d;
          e.normal = side * r / d;
        }
        if (e.gap >= 0) {
          h = e;  // in front beyond the border: the closest edge point
          B.front = std::min(B.front, e.gap);
        } else {
          // Behind a free border (an open surface): the tolerant projection, else the point
          // only blocks farther ones. Behind an edge the body continues across: the neighbour
          // face projects the node, or it lies below a valley (then this edge point).
          if (!(F.free_edge[ek[0]] || (ek[1] >= 0 && F.free_edge[ek[1]]))) {
            if (B.valley.candidate < 0 || -e.gap < -B.valley.gap) B.valley = e;
            return;
          }
          if (!(inside && h.gap < 0)) {
            B.blocked = std::min(B.blocked, -e.gap);
            return;
          }
        }
      } else if (!(inside && h.gap < 0)) {
        return;
      }
    }
    if (h.gap >= 0) B.front = std::min(B.front, h.gap);
    const double ge = h.gap + off;
    if (ge >= window || ge < -settings_.max_depth_mm) return;
    if (B.hit.candidate < 0 || std::abs(h.gap) < std::abs(B.hit.gap)) B.hit = h;
  };
  // The last contact's candidate first: its body then projects the node and the faces that
  // cannot come nearer are passed over (see visit).
  const int last = first_[s] + last_hit_[s];
  if (last_hit_[s] >= 0 && last < first_[s + 1]) visit(last);
  for (int c = first_[s]; c < first_[s + 1]; ++c)
    if (c != last || last_hit_[s] < 0) visit(c);
  if (budget) *budget = first_[s] == first_[s + 1] ? 1e300 : clear;
  Hit best;
  for (int b = 0; b < nb; ++b) {
    Body& B = bodies[b];
    // Below a valley between two faces no face projects the node: then the nearest edge point
    // behind, when it is nearer than any point in front (the same edge point seen from the two
    // faces of a convex edge, one with the node behind, is outside) and than a free border
    // (the node may be outside an open surface).
    const double depth = -B.valley.gap;
    if (!B.projected && B.valley.candidate >= 0 && depth < (1 - 1e-9) * B.front &&
        depth < B.blocked && depth - off <= settings_.max_depth_mm)
      B.hit = B.valley;
    if (B.hit.candidate >= 0 && (best.candidate < 0 || B.hit.gap < best.gap)) best = B.hit;
  }
  if (best.candidate >= 0) last_hit_[s] = best.candidate - first_[s];
  return best;
}

double YarnContact::evaluate(const Eigen::VectorXd& u0, const DriverH& H0,
                             const Eigen::VectorXd& u1, const DriverH& H1, bool tangent,
                             Eigen::VectorXd& f, std::vector<Eigen::Triplet<double>>& K,
                             const common::WorkSharing* sharing) {
  fluctuation_change(u0, H0, u1, H1);
  const Step step{Lx_ * (Eigen::Vector3d::UnitX() + H1.col(0)),
                  Ly_ * (Eigen::Vector3d::UnitY() + H1.col(1)), (H1 - H0).norm()};
  face_geometry(u1, step.cx, step.cy);
  trial_move_.assign(slaves_.size(), 0.0);
  // The slaves in kParts fixed parts, on the lent threads (none with a tangent). Each part
  // lists its forces; they are added in the slaves' order, as on one thread.
  const int n = static_cast<int>(slaves_.size());
  auto part = [&](int c) {
    Part& P = parts_[c];
    P.forces.clear();
    P.energy = 0;
    P.skipped = P.examined = 0;
    for (int s = c * n / kParts; s < (c + 1) * n / kParts; ++s)
      P.energy += examine(s, u0, H0, u1, H1, step, tangent ? &K : nullptr, P);
  };
  common::run_parts(tangent ? nullptr : sharing, kParts, part);
  double energy = 0;
  for (const Part& P : parts_) {
    for (const SlaveForce& sf : P.forces) {
      f.segment<3>(3 * slaves_[sf.slave].node) -= sf.F;  // -J^T F, J = dr/d(dofs of the pair)
      const Candidate& cd = candidates_[sf.candidate];
      const Face& F = faces_[cd.face];
      // r = x_s - sx cx - sy cy - sum_q N_q (x_q + shift_q . (cx, cy)): on the drivers
      // (dcx/dH_0 = Lx) the image's and the net points' shifts.
      double sx = cd.sx, sy = cd.sy;
      for (int q = 0; q < F.net_size; ++q) {
        f.segment<3>(3 * F.net[q]) += sf.N[q] * sf.F;
        sx += sf.N[q] * F.net_shift[q][0], sy += sf.N[q] * F.net_shift[q][1];
      }
      if (sx != 0) f.segment<3>(3 * num_nodes_) += sx * Lx_ * sf.F;
      if (sy != 0) f.segment<3>(3 * num_nodes_ + 3) += sy * Ly_ * sf.F;
    }
    energy += P.energy;
    skipped_ += P.skipped;
    examined_ += P.examined;
  }
  return energy;
}

double YarnContact::examine(int s, const Eigen::VectorXd& u0, const DriverH& H0,
                            const Eigen::VectorXd& u1, const DriverH& H1, const Step& step,
                            std::vector<Eigen::Triplet<double>>* K, Part& part) {
  const double mu = settings_.friction, delta = settings_.ramp_mm;
  const Eigen::Vector3d &cx1 = step.cx, &cy1 = step.cy;
  const double dH = step.dH;
  using Mat = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 57>;
  PointState& st = trial_[s];
  const PointState& old = state_[s];
  st = PointState{};
  Sleep& z = sleep_[s];
  if (z.budget > 0) {
    trial_move_[s] = relative_move(s, z.reach, dH);
    if (z.moved + trial_move_[s] < z.budget) {
      ++part.skipped;
      return 0;
    }
  }
  ++part.examined;
  const int ns = slaves_[s].node;
  double budget = 0;
  const Hit hit = closest(s, u1, cx1, cy1, &budget);
  z = Sleep{};
  if (budget > 0) {
    // Reference in-plane reach of the pairs: the drivers move a master node relative to the
    // slave by dH times it.
    double reach = 0;
    for (int c = first_[s]; c < first_[s + 1]; ++c) {
      const Candidate& cd = candidates_[c];
      const Face& F = faces_[cd.face];
      for (int q = 0; q < F.net_size; ++q) {
        const Eigen::Vector2d S((cd.sx - F.net_shift[q][0]) * Lx_, (cd.sy - F.net_shift[q][1]) * Ly_);
        reach = std::max(reach, ((X_[ns] - X_[F.net[q]]).head<2>() - S).norm());
      }
    }
    trial_move_[s] = relative_move(s, reach, dH);
    z = Sleep{budget, trial_move_[s], reach};
  }
  if (hit.candidate < 0) return 0;
  const double best_gap = hit.gap + offset_[s];
  if (best_gap >= delta) return 0;
  const Candidate& cd = candidates_[hit.candidate];
  const Face& face = faces_[cd.face];
  const std::array<double, 16> N = weights(cd.face, hit.xi);
  // r = x_s - sum N_q (x_q + shift_q . (cx, cy)) - sx cx - sy cy (cx = Lx (e_x + H e_x), cy
  // likewise): its increment at the fixed projection point; sx, sy the drivers' coefficients.
  Eigen::Vector3d dr = u1.segment<3>(3 * ns) - u0.segment<3>(3 * ns);
  double sx = cd.sx, sy = cd.sy;
  for (int q = 0; q < face.net_size; ++q) {
    const int m = face.net[q];
    dr -= N[q] * (u1.segment<3>(3 * m) - u0.segment<3>(3 * m));
    sx += N[q] * face.net_shift[q][0], sy += N[q] * face.net_shift[q][1];
  }
  if (sx != 0) dr -= sx * Lx_ * (H1.col(0) - H0.col(0));
  if (sy != 0) dr -= sy * Ly_ * (H1.col(1) - H0.col(1));
  const double kn = settings_.penalty_N_mm3 * slaves_[s].area;
  const double kt = settings_.tangential_ratio * kn;
  double pn, dpn, wn;
  normal_law(kn, delta, settings_.stiffening_depth_mm, best_gap, pn, dpn, wn);
  st.stiffness_factor = std::max(1.0, -dpn / kn);
  const Eigen::Vector3d& n = hit.normal;
  const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - n * n.transpose();
  const Eigen::Vector3d t_tr = P * old.t - kt * (P * dr);
  const double tn = t_tr.norm();
  Eigen::Vector3d t = t_tr;
  Eigen::Matrix3d dt_dr = -kt * P;  // dt/dr for stick
  Eigen::RowVector3d dp_dr = dpn * n.transpose();
  Eigen::Vector3d dt_dp = Eigen::Vector3d::Zero();
  if (tn > mu * pn || mu * pn == 0) {  // slip: return to the cone (no cone: no stick)
    const Eigen::Vector3d d = tn > 0 ? Eigen::Vector3d(t_tr / tn) : Eigen::Vector3d::Zero();
    t = mu * pn * d;
    dt_dr = (mu * pn / std::max(tn, 1e-300)) * (Eigen::Matrix3d::Identity() - d * d.transpose()) *
            (-kt * P);
    dt_dp = mu * d;
    st.slip = true;
    st.dissipation = mu * pn * (tn - mu * pn) / kt;
  }
  const Eigen::Vector3d F = pn * n + t;  // force of the contact on the slave [N]
  st.active = true;
  st.t = t;
  st.F = F;
  st.gap = best_gap;
  st.energy = wn + t.squaredNorm() / (2 * kt);
  part.forces.push_back({s, hit.candidate, N, F});
  if (K) {
    // Generalized dofs of the pair and J (a net node may come twice: its entries add up).
    std::array<int, 57> dofs;
    int nd = 0;
    for (int i = 0; i < 3; ++i) dofs[nd++] = 3 * ns + i;
    for (int q = 0; q < face.net_size; ++q)
      for (int i = 0; i < 3; ++i) dofs[nd++] = 3 * face.net[q] + i;
    const int nd0 = nd;
    if (sx != 0)
      for (int i = 0; i < 3; ++i) dofs[nd++] = 3 * num_nodes_ + i;
    if (sy != 0)
      for (int i = 0; i < 3; ++i) dofs[nd++] = 3 * num_nodes_ + 3 + i;
    Mat J = Mat::Zero(3, nd);
    J.block<3, 3>(0, 0).setIdentity();
    for (int q = 0; q < face.net_size; ++q)
      J.block<3, 3>(0, 3 + 3 * q) = -N[q] * Eigen::Matrix3d::Identity();
    int col = nd0;
    if (sx != 0) J.block<3, 3>(0, col) = -sx * Lx_ * Eigen::Matrix3d::Identity(), col += 3;
    if (sy != 0) J.block<3, 3>(0, col) = -sy * Ly_ * Eigen::Matrix3d::Identity();
    Eigen::Matrix3d dF = n * dp_dr + dt_dr + dt_dp * dp_dr;
    // On a border edge the normal is (x_s - q) / g (g signed: negative below a valley) and
    // turns with the slave (q slides along the edge, or stays at a corner):
    // p dn/dr = p (I - n n^T - e e^T) / g.
    if (hit.on_border && std::abs(hit.gap) > 1e-12)
      dF += (pn / hit.gap) * (Eigen::Matrix3d::Identity() - n * n.transpose() -
                              hit.edge * hit.edge.transpose());
    // On a patch the normal turns with the slave as the patch curves under it.
    if (face.net_size == 16) {
      const Eigen::Vector3d p = X_[ns] + u1.segment<3>(3 * ns) - cd.sx * cx1 - cd.sy * cy1;
      double g;
      Eigen::Vector2d xi;
      Eigen::Vector3d nn;
      Eigen::Matrix3d dn_dp;
      if (project_patch(geo_[cd.face].net, p, g, xi, nn, hit.xi, &dn_dp)) dF += pn * dn_dp;
    }
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 57, 57> Ke =
        -J.transpose() * dF * J;
    for (int a = 0; a < nd; ++a)
      for (int b = 0; b < nd; ++b)
        if (Ke(a, b) != 0.0) K->emplace_back(dofs[a], dofs[b], Ke(a, b));
  }
  return st.energy;
}

void YarnContact::add_row_bound(Eigen::VectorXd& rows) const {
  // |dF/dr| <= (1 + k_t / k_n) sqrt(3) k_n per component row; r = x_s - sum N_a x_a with
  // |N_a| <= 1 and sum |N_a| <= W (1 bilinear, 1.5625 on a patch, whose weights can be
  // negative) gives at most (1 + W) |dF/dr| on the slave row and on each master row.
  // The sums depend on the candidates only: kept until the next search changes them.
  // With the stiffening law the normal stiffness of a slave is k times its committed factor: the
  // sums take each factor with a reserve of 1.5 and are rebuilt when a factor comes within 10 %
  // of the one they were built for.
  const int ns = static_cast<int>(slaves_.size());
  const double reserve = settings_.stiffening_depth_mm > 0 ? 1.5 : 1.0;
  bool outgrown = bound_factor_.size() != slaves_.size();
  for (int s = 0; s < ns && !outgrown; ++s)
    outgrown = reserve > 1 && 1.1 * state_[s].stiffness_factor > bound_factor_[s];
  if (row_bound_stale_ || outgrown || row_bound_.size() != rows.size()) {
    row_bound_.setZero(rows.size());
    bound_factor_.resize(slaves_.size());
    const double W = settings_.smooth_surfaces ? kPatchWeightSum : 1.0;  // max sum |N_q|
    const double c = (1 + W) * std::sqrt(3.0) * (1 + settings_.tangential_ratio);
    std::vector<int> seen;
    for (int s = 0; s < ns; ++s) {
      bound_factor_[s] = reserve * state_[s].stiffness_factor;
      const double k = c * settings_.penalty_N_mm3 * slaves_[s].area * bound_factor_[s];
      seen.assign(1, slaves_[s].node);
      for (int q = first_[s]; q < first_[s + 1]; ++q) {
        const Face& F = faces_[candidates_[q].face];
        for (int m = 0; m < F.net_size; ++m) seen.push_back(F.net[m]);
      }
      std::sort(seen.begin(), seen.end());
      seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
      for (int n : seen) row_bound_.segment<3>(3 * n).array() += k;
    }
    row_bound_stale_ = false;
  }
  rows += row_bound_;
}

void YarnContact::commit() {
  ContactReport r;
  r.candidates = static_cast<int>(candidates_.size());
  r.dissipation_mJ = report_.dissipation_mJ;
  r.adjusted = report_.adjusted;
  r.max_offset_mm = report_.max_offset_mm;
  for (size_t s = 0; s < trial_.size(); ++s) {
    const PointState& st = trial_[s];
    if (!st.active) continue;
    ++r.active;
    ++(st.slip ? r.slipping : r.sticking);
    r.max_penetration_mm = std::max(r.max_penetration_mm, -st.gap);
    r.normal_force_N += (st.F - st.t).norm();
    r.tangential_force_N += st.t.norm();
    r.stored_energy_mJ += st.energy;
    r.dissipation_mJ += st.dissipation;
    r.total_force_on_slaves += st.F;
  }
  state_ = trial_;
  report_ = r;
  if (trial_move_.size() == sleep_.size())
    for (size_t s = 0; s < sleep_.size(); ++s)
      if (sleep_[s].budget > 0) sleep_[s].moved += trial_move_[s];
}

}  // namespace wovenform::meso
