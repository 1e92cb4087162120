#include "macro/tools/rigid_surface.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <unordered_map>

#include "common/errors.hpp"
#include "common/table1d.hpp"

namespace wovenform::macro {

namespace {
Vec3 unit(Vec3 v) {
  const double n = norm(v);
  return n > 0 ? (1.0 / n) * v : Vec3{0, 0, 1};
}

/// Signed distance to the quadrant {u <= 0, v <= 0} and its gradient (du, dv).
double quadrant_distance(double u, double v, double& du, double& dv) {
  if (u > 0 && v > 0) {
    const double d = std::sqrt(u * u + v * v);
    du = u / d;
    dv = v / d;
    return d;
  }
  if (u > v) {
    du = 1;
    dv = 0;
    return u;
  }
  du = 0;
  dv = 1;
  return v;
}
}  // namespace

double rounded_rect_distance(const RoundedRect& r, double x, double y, double& gx, double& gy) {
  const double qx = std::abs(x) - (r.a - r.rc), qy = std::abs(y) - (r.b - r.rc);
  double d;
  if (qx > 0 && qy > 0) {
    const double L = std::sqrt(qx * qx + qy * qy);
    gx = qx / L;
    gy = qy / L;
    d = L - r.rc;
  } else if (qx > qy) {
    gx = 1;
    gy = 0;
    d = qx - r.rc;
  } else {
    gx = 0;
    gy = 1;
    d = qy - r.rc;
  }
  if (x < 0) gx = -gx;
  if (y < 0) gy = -gy;
  return d;
}

SurfacePoint closest(const PlaneShape& s, Vec3 x) { return {dot(x - s.point, s.normal), s.normal}; }

SurfacePoint closest(const SphereShape& s, Vec3 x) {
  const Vec3 r = x - s.center;
  return {norm(r) - s.radius, unit(r)};
}

SurfacePoint closest(const CylinderShape& s, Vec3 x) {
  const Vec3 r = x - s.point;
  const Vec3 radial = r - dot(r, s.axis) * s.axis;
  return {norm(radial) - s.radius, unit(radial)};
}

SurfacePoint closest(const HemispherePunchShape& s, Vec3 x) {
  const Vec3 r = x - s.center;
  const double t = dot(r, s.axis);
  const Vec3 radial = t > 0 ? r - t * s.axis : r;
  return {norm(radial) - s.radius, unit(radial)};
}

SurfacePoint closest(const RoundedBoxPunchShape& s, Vec3 x) {
  double gx, gy;
  const double sd = rounded_rect_distance(s.rect, x.x - s.bottom.x, x.y - s.bottom.y, gx, gy);
  const double h = s.up_sign * (x.z - s.bottom.z);  // height above the bottom face
  // solid = points within rp of the quadrant {sd <= -rp, h >= rp}
  double du, dv;
  const double d = quadrant_distance(sd + s.rp, s.rp - h, du, dv) - s.rp;
  return {d, unit(Vec3{du * gx, du * gy, -dv * s.up_sign})};
}

SurfacePoint closest(const DieOpeningShape& s, Vec3 x) {
  double gx, gy;
  const double sd = rounded_rect_distance(s.rect, x.x - s.top.x, x.y - s.top.y, gx, gy);
  const double h = s.up_sign * (x.z - s.top.z);  // height above the face
  // solid = points within rf of the quadrant {sd >= rf, h <= -rf}
  double du, dv;
  const double d = quadrant_distance(s.rf - sd, h + s.rf, du, dv) - s.rf;
  return {d, unit(Vec3{-du * gx, -du * gy, dv * s.up_sign})};
}

// ---------------------------------------------------------------- triangulated surfaces
struct TriangulatedShape::Bvh {
  struct Node {
    Vec3 lo, hi;
    int left = -1, right = -1;  // children, or -1 for a leaf
    int first = 0, count = 0;   // triangles (indices into order) of a leaf
  };
  std::vector<Node> nodes;
  std::vector<int> order;
  std::vector<Vec3> normal;  // per triangle
};

namespace {
using Bvh = TriangulatedShape::Bvh;

Vec3 vmin(Vec3 a, Vec3 b) { return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)}; }
Vec3 vmax(Vec3 a, Vec3 b) { return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)}; }

int build(Bvh& t, const std::vector<Vec3>& c, const TriangulatedShape& s, int first, int count) {
  Bvh::Node n;
  n.lo = {1e300, 1e300, 1e300};
  n.hi = {-1e300, -1e300, -1e300};
  for (int i = first; i < first + count; ++i)
    for (int k : s.tris[static_cast<std::size_t>(t.order[static_cast<std::size_t>(i)])]) {
      n.lo = vmin(n.lo, s.nodes[static_cast<std::size_t>(k)]);
      n.hi = vmax(n.hi, s.nodes[static_cast<std::size_t>(k)]);
    }
  const int id = static_cast<int>(t.nodes.size());
  t.nodes.push_back(n);
  if (count <= 4) {
    t.nodes[static_cast<std::size_t>(id)].first = first;
    t.nodes[static_cast<std::size_t>(id)].count = count;
    return id;
  }
  const Vec3 ext = n.hi - n.lo;
  const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
  auto key = [&](int tri) {
    const Vec3& p = c[static_cast<std::size_t>(tri)];
    return axis == 0 ? p.x : (axis == 1 ? p.y : p.z);
  };
  auto b = t.order.begin() + first, m = b + count / 2, e = b + count;
  std::nth_element(b, m, e, [&](int i, int j) { return key(i) < key(j); });
  const int left = build(t, c, s, first, count / 2);
  const int right = build(t, c, s, first + count / 2, count - count / 2);
  t.nodes[static_cast<std::size_t>(id)].left = left;
  t.nodes[static_cast<std::size_t>(id)].right = right;
  return id;
}

/// Closest point on triangle abc to p (Voronoi regions of the vertices, edges and face).
Vec3 closest_on_triangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double den = 1.0 / (va + vb + vc);
  return a + (vb * den) * ab + (vc * den) * ac;
}

double box_distance2(Vec3 p, Vec3 lo, Vec3 hi) {
  const double dx = std::max({lo.x - p.x, 0.0, p.x - hi.x});
  const double dy = std::max({lo.y - p.y, 0.0, p.y - hi.y});
  const double dz = std::max({lo.z - p.z, 0.0, p.z - hi.z});
  return dx * dx + dy * dy + dz * dz;
}
}  // namespace

TriangulatedShape make_triangulated(std::vector<Vec3> nodes, std::vector<std::array<int, 3>> tris,
                                    double search_radius_mm, const std::string& what) {
  if (tris.empty()) throw common::InputError(what + ": no triangles, expected a triangulated surface");
  TriangulatedShape s;
  s.nodes = std::move(nodes);
  s.tris = std::move(tris);
  s.search_radius_mm = search_radius_mm;
  auto t = std::make_shared<Bvh>();
  std::vector<Vec3> centroid(s.tris.size());
  t->normal.resize(s.tris.size());
  for (std::size_t i = 0; i < s.tris.size(); ++i) {
    for (int k : s.tris[i])
      if (k < 0 || static_cast<std::size_t>(k) >= s.nodes.size())
        throw common::InputError(what + ": triangle " + std::to_string(i) + " refers to node " +
                                 std::to_string(k) + ", expected a node index below " +
                                 std::to_string(s.nodes.size()));
    const Vec3 a = s.nodes[static_cast<std::size_t>(s.tris[i][0])], b = s.nodes[static_cast<std::size_t>(s.tris[i][1])],
               c = s.nodes[static_cast<std::size_t>(s.tris[i][2])];
    centroid[i] = (1.0 / 3) * (a + b + c);
    t->normal[i] = unit(cross(b - a, c - a));
  }
  t->order.resize(s.tris.size());
  for (std::size_t i = 0; i < t->order.size(); ++i) t->order[i] = static_cast<int>(i);
  build(*t, centroid, s, 0, static_cast<int>(s.tris.size()));
  s.bvh = t;
  return s;
}

SurfacePoint closest(const TriangulatedShape& s, Vec3 x) {
  const Bvh& t = *s.bvh;
  double best = s.search_radius_mm * s.search_radius_mm;
  int best_tri = -1;
  Vec3 best_point{0, 0, 0};
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Bvh::Node& n = t.nodes[static_cast<std::size_t>(stack[--top])];
    if (box_distance2(x, n.lo, n.hi) > best) continue;
    if (n.left < 0) {
      for (int i = n.first; i < n.first + n.count; ++i) {
        const int tri = t.order[static_cast<std::size_t>(i)];
        const auto& v = s.tris[static_cast<std::size_t>(tri)];
        const Vec3 q = closest_on_triangle(x, s.nodes[static_cast<std::size_t>(v[0])],
                                           s.nodes[static_cast<std::size_t>(v[1])], s.nodes[static_cast<std::size_t>(v[2])]);
        const Vec3 dq = x - q;
        const double d2 = dot(dq, dq);
        if (d2 < best) {
          best = d2;
          best_tri = tri;
          best_point = q;
        }
      }
    } else if (top + 2 <= 128) {
      stack[top++] = n.left;
      stack[top++] = n.right;
    }
  }
  if (best_tri < 0) return {std::numeric_limits<double>::infinity(), {0, 0, 1}};
  const Vec3 nrm = t.normal[static_cast<std::size_t>(best_tri)];
  const double side = dot(x - best_point, nrm);
  return {side >= 0 ? std::sqrt(best) : -std::sqrt(best), nrm};
}

// ---------------------------------------------------------------- readers
TriangulatedShape read_stl(const std::string& path, double search_radius_mm) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw common::InputError(path + ": cannot open, expected a readable STL file");
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<Vec3> nodes;
  std::vector<std::array<int, 3>> tris;
  const bool ascii = content.rfind("solid", 0) == 0 && content.find("facet") != std::string::npos;
  if (ascii) {
    std::istringstream s(content);
    std::string line;
    int lineno = 0;
    std::vector<Vec3> facet;
    while (std::getline(s, line)) {
      ++lineno;
      std::istringstream ls(line);
      std::string w;
      ls >> w;
      if (w == "vertex") {
        Vec3 p;
        if (!(ls >> p.x >> p.y >> p.z))
          throw common::InputError(path + ": line " + std::to_string(lineno) + ": got \"" + line + "\", expected vertex x y z");
        facet.push_back(p);
      } else if (w == "endfacet") {
        if (facet.size() != 3)
          throw common::InputError(path + ": line " + std::to_string(lineno) + ": facet with " + std::to_string(facet.size()) + " vertices, expected 3");
        const int b = static_cast<int>(nodes.size());
        nodes.insert(nodes.end(), facet.begin(), facet.end());
        tris.push_back({b, b + 1, b + 2});
        facet.clear();
      }
    }
  } else {
    if (content.size() < 84) throw common::InputError(path + ": " + std::to_string(content.size()) + " bytes, expected a binary STL (>= 84 bytes)");
    std::uint32_t n;
    std::memcpy(&n, content.data() + 80, 4);
    if (content.size() < 84 + 50ull * n)
      throw common::InputError(path + ": binary STL announces " + std::to_string(n) + " triangles but holds " +
                               std::to_string((content.size() - 84) / 50) + ", expected a complete file");
    for (std::uint32_t i = 0; i < n; ++i) {
      const char* p = content.data() + 84 + 50ull * i + 12;
      const int b = static_cast<int>(nodes.size());
      for (int k = 0; k < 3; ++k) {
        float v[3];
        std::memcpy(v, p + 12 * k, 12);
        nodes.push_back({v[0], v[1], v[2]});
      }
      tris.push_back({b, b + 1, b + 2});
    }
  }
  return make_triangulated(std::move(nodes), std::move(tris), search_radius_mm, path);
}

TriangulatedShape read_msh_triangles(const std::string& path, double search_radius_mm) {
  std::ifstream in(path);
  if (!in) throw common::InputError(path + ": cannot open, expected a readable gmsh .msh file");
  std::string line;
  int lineno = 0;
  std::vector<Vec3> nodes;
  std::vector<long> tags;
  std::vector<std::array<long, 3>> tri_tags;
  auto fail = [&](const std::string& expected) {
    throw common::InputError(path + ": line " + std::to_string(lineno) + ": got \"" + line.substr(0, 60) + "\", expected " + expected);
  };
  while (std::getline(in, line)) {
    ++lineno;
    if (line.rfind("$MeshFormat", 0) == 0) {
      std::getline(in, line);
      ++lineno;
      if (line.rfind("4.1", 0) != 0) fail("gmsh MSH format 4.1 ASCII");
    } else if (line.rfind("$Nodes", 0) == 0) {
      std::getline(in, line);
      ++lineno;
      long nblocks, total, mn, mx;
      if (!(std::istringstream(line) >> nblocks >> total >> mn >> mx)) fail("numEntityBlocks numNodes minNodeTag maxNodeTag");
      for (long bI = 0; bI < nblocks; ++bI) {
        std::getline(in, line);
        ++lineno;
        int dim, ent, param;
        long n;
        if (!(std::istringstream(line) >> dim >> ent >> param >> n)) fail("entityDim entityTag parametric numNodesInBlock");
        std::vector<long> bt(static_cast<std::size_t>(n));
        for (long i = 0; i < n; ++i) {
          std::getline(in, line);
          ++lineno;
          bt[static_cast<std::size_t>(i)] = std::stol(line);
        }
        for (long i = 0; i < n; ++i) {
          std::getline(in, line);
          ++lineno;
          Vec3 p;
          if (!(std::istringstream(line) >> p.x >> p.y >> p.z)) fail("x y z");
          nodes.push_back(p);
          tags.push_back(bt[static_cast<std::size_t>(i)]);
        }
      }
    } else if (line.rfind("$Elements", 0) == 0) {
      std::getline(in, line);
      ++lineno;
      long nblocks, total, mn, mx;
      if (!(std::istringstream(line) >> nblocks >> total >> mn >> mx)) fail("numEntityBlocks numElements minTag maxTag");
      for (long bI = 0; bI < nblocks; ++bI) {
        std::getline(in, line);
        ++lineno;
        int dim, ent, type;
        long n;
        if (!(std::istringstream(line) >> dim >> ent >> type >> n)) fail("entityDim entityTag elementType numElementsInBlock");
        for (long i = 0; i < n; ++i) {
          std::getline(in, line);
          ++lineno;
          if (type == 2) {
            long tag, a, b, c;
            if (!(std::istringstream(line) >> tag >> a >> b >> c)) fail("tag n1 n2 n3 of a triangle");
            tri_tags.push_back({a, b, c});
          }
        }
      }
    }
  }
  std::vector<std::array<int, 3>> tris;
  std::unordered_map<long, int> index;
  for (std::size_t i = 0; i < tags.size(); ++i) index[tags[i]] = static_cast<int>(i);
  for (const auto& t : tri_tags) {
    std::array<int, 3> v{};
    for (int k = 0; k < 3; ++k) {
      auto it = index.find(t[static_cast<std::size_t>(k)]);
      if (it == index.end()) throw common::InputError(path + ": triangle refers to node tag " + std::to_string(t[static_cast<std::size_t>(k)]) + ", expected a tag listed in $Nodes");
      v[static_cast<std::size_t>(k)] = it->second;
    }
    tris.push_back(v);
  }
  return make_triangulated(std::move(nodes), std::move(tris), search_radius_mm, path);
}

}  // namespace wovenform::macro
