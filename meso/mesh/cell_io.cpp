#include "meso/mesh/cell_io.hpp"

#include <gmsh.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "common/atomic_file.hpp"
#include "common/errors.hpp"

namespace wovenform::meso {
namespace {

/// One gmsh session per call: initialise quietly, abort-on-error off (BUILD-NOTES.md), finalise.
class GmshSession {
 public:
  GmshSession() {
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("General.AbortOnError", 1);
    gmsh::logger::start();
  }
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;
  ~GmshSession() {
    try {
      gmsh::logger::stop();
      gmsh::finalize();
    } catch (...) {
    }
  }
  /// The last gmsh error message, if any.
  static std::string last_error() {
    std::vector<std::string> log;
    gmsh::logger::get(log);
    std::string err;
    for (const auto& l : log)
      if (l.find("Error") != std::string::npos) err = l;
    return err;
  }
};

std::vector<std::size_t> face_nodes(const std::array<int, 8>& h, std::initializer_list<int> local) {
  std::vector<std::size_t> out;
  for (int l : local) out.push_back(static_cast<std::size_t>(h[l]) + 1);
  return out;
}

/// End faces of each yarn: quads (as gmsh tags) at the - and + periodic boundary.
void end_faces(const HexMesh& m, std::vector<std::vector<std::size_t>>& minus,
               std::vector<std::vector<std::size_t>>& plus) {
  std::vector<char> is_node(m.nodes.size(), 0), is_image(m.nodes.size(), 0);
  for (const auto& p : m.periodic) is_node[p.node] = 1, is_image[p.image] = 1;
  minus.assign(m.yarns.size(), {});
  plus.assign(m.yarns.size(), {});
  for (std::size_t h = 0; h < m.hexes.size(); ++h) {
    const auto& e = m.hexes[h];
    const int y = m.hex_yarn[h];
    if (is_image[e[0]] && is_image[e[1]] && is_image[e[2]] && is_image[e[3]]) {
      const auto f = face_nodes(e, {0, 3, 2, 1});  // outward: against the sweep
      minus[y].insert(minus[y].end(), f.begin(), f.end());
    }
    if (is_node[e[4]] && is_node[e[5]] && is_node[e[6]] && is_node[e[7]]) {
      const auto f = face_nodes(e, {4, 5, 6, 7});
      plus[y].insert(plus[y].end(), f.begin(), f.end());
    }
  }
}

std::string upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::toupper(c); });
  return s;
}

}  // namespace

void write_cell_msh(const HexMesh& m, const std::string& path) {
  const std::string partial = path + ".partial.msh";  // gmsh picks the format from the extension
  try {
    GmshSession session;
    gmsh::model::add("wovenform_cell");
    std::vector<std::vector<std::size_t>> minus, plus;
    end_faces(m, minus, plus);
    const int ny = static_cast<int>(m.yarns.size());
    // node ownership: the yarn of the first hexahedron using it
    std::vector<int> owner(m.nodes.size(), -1);
    for (std::size_t h = 0; h < m.hexes.size(); ++h)
      for (int n : m.hexes[h])
        if (owner[n] < 0) owner[n] = m.hex_yarn[h];
    std::size_t element_tag = 1;
    std::vector<std::vector<std::size_t>> hex_tags(ny), hex_nodes(ny);
    for (std::size_t h = 0; h < m.hexes.size(); ++h) {
      const int y = m.hex_yarn[h];
      hex_tags[y].push_back(element_tag++);
      for (int n : m.hexes[h]) hex_nodes[y].push_back(static_cast<std::size_t>(n) + 1);
    }
    for (int y = 0; y < ny; ++y) {
      const int vol = y + 1, lateral = 100 + y + 1, lo = 200 + y + 1, hi = 300 + y + 1;
      gmsh::model::addDiscreteEntity(3, vol);
      gmsh::model::addDiscreteEntity(2, lateral);
      gmsh::model::addDiscreteEntity(2, lo);
      gmsh::model::addDiscreteEntity(2, hi);
      std::vector<std::size_t> tags;
      std::vector<double> xyz;
      for (std::size_t n = 0; n < m.nodes.size(); ++n)
        if (owner[n] == y) {
          tags.push_back(n + 1);
          xyz.insert(xyz.end(), {m.nodes[n].x(), m.nodes[n].y(), m.nodes[n].z()});
        }
      gmsh::model::mesh::addNodes(3, vol, tags, xyz);
      gmsh::model::mesh::addElementsByType(vol, 5, hex_tags[y], hex_nodes[y]);
      const auto quads = [&](int entity, const std::vector<std::size_t>& nodes) {
        std::vector<std::size_t> et;
        for (std::size_t k = 0; k < nodes.size() / 4; ++k) et.push_back(element_tag++);
        gmsh::model::mesh::addElementsByType(entity, 3, et, nodes);
      };
      std::vector<std::size_t> lat;
      for (const auto& q : m.yarn_surface[y])
        for (int n : q.nodes) lat.push_back(static_cast<std::size_t>(n) + 1);
      quads(lateral, lat);
      quads(lo, minus[y]);
      quads(hi, plus[y]);
      const std::string& name = m.yarns[y].name;
      const bool warp = m.yarns[y].family == YarnFamily::warp;
      gmsh::model::setPhysicalName(3, gmsh::model::addPhysicalGroup(3, {vol}, vol), name);
      gmsh::model::setPhysicalName(2, gmsh::model::addPhysicalGroup(2, {lateral}, lateral),
                                   name + "_surface");
      gmsh::model::setPhysicalName(2, gmsh::model::addPhysicalGroup(2, {lo}, lo),
                                   name + (warp ? "_xmin" : "_ymin"));
      gmsh::model::setPhysicalName(2, gmsh::model::addPhysicalGroup(2, {hi}, hi),
                                   name + (warp ? "_xmax" : "_ymax"));
    }
    gmsh::option::setNumber("Mesh.MshFileVersion", 4.1);
    gmsh::option::setNumber("Mesh.Binary", 0);
    gmsh::write(partial);
  } catch (const std::string& e) {
    std::filesystem::remove(partial);
    throw common::NumericalError("gmsh could not write " + path + ": " + e);
  }
  std::filesystem::rename(partial, path);
}

HexMesh read_cell_msh(const std::string& path) {
  HexMesh m;
  try {
    GmshSession session;
    gmsh::open(path);
    std::vector<std::size_t> tags;
    std::vector<double> xyz, para;
    gmsh::model::mesh::getNodes(tags, xyz, para, -1, -1, false, false);
    std::map<std::size_t, int> index;
    std::vector<std::size_t> order(tags.size());
    for (std::size_t k = 0; k < tags.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return tags[a] < tags[b]; });
    for (std::size_t k : order) {
      index[tags[k]] = static_cast<int>(m.nodes.size());
      m.nodes.emplace_back(xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]);
    }
    gmsh::vectorpair vols;
    gmsh::model::getPhysicalGroups(vols, 3);
    std::map<std::string, int> yarn_of;
    for (const auto& [dim, tag] : vols) {
      std::string name;
      gmsh::model::getPhysicalName(dim, tag, name);
      const int y = static_cast<int>(m.yarns.size());
      yarn_of[name] = y;
      m.yarns.push_back({name, name.rfind("weft", 0) == 0 ? YarnFamily::weft : YarnFamily::warp});
      std::vector<int> ents;
      gmsh::model::getEntitiesForPhysicalGroup(dim, tag, ents);
      for (int ent : ents) {
        std::vector<std::size_t> et, en;
        gmsh::model::mesh::getElementsByType(5, et, en, ent);
        for (std::size_t k = 0; k < et.size(); ++k) {
          std::array<int, 8> h;
          for (int a = 0; a < 8; ++a) h[a] = index.at(en[8 * k + a]);
          m.hexes.push_back(h);
          m.hex_yarn.push_back(y);
        }
      }
    }
    if (m.hexes.empty()) throw common::InputError(path + ": no yarn volume with hexahedra");
    // faces -> hexahedron
    std::map<std::array<int, 4>, int> face_hex;
    static constexpr int faces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                        {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
    for (std::size_t h = 0; h < m.hexes.size(); ++h)
      for (const auto& f : faces) {
        std::array<int, 4> key{m.hexes[h][f[0]], m.hexes[h][f[1]], m.hexes[h][f[2]], m.hexes[h][f[3]]};
        std::sort(key.begin(), key.end());
        face_hex[key] = static_cast<int>(h);
      }
    m.yarn_surface.assign(m.yarns.size(), {});
    gmsh::vectorpair surfs;
    gmsh::model::getPhysicalGroups(surfs, 2);
    std::vector<std::pair<std::vector<int>, std::vector<int>>> ends(m.yarns.size());  // (min, max)
    for (const auto& [dim, tag] : surfs) {
      std::string name;
      gmsh::model::getPhysicalName(dim, tag, name);
      const auto cut = name.rfind('_');
      const std::string yarn = name.substr(0, cut), what = name.substr(cut + 1);
      if (!yarn_of.count(yarn)) continue;
      const int y = yarn_of[yarn];
      std::vector<int> ents;
      gmsh::model::getEntitiesForPhysicalGroup(dim, tag, ents);
      for (int ent : ents) {
        std::vector<std::size_t> et, en;
        gmsh::model::mesh::getElementsByType(3, et, en, ent);
        for (std::size_t k = 0; k < et.size(); ++k) {
          std::array<int, 4> q;
          for (int a = 0; a < 4; ++a) q[a] = index.at(en[4 * k + a]);
          if (what == "surface") {
            auto key = q;
            std::sort(key.begin(), key.end());
            m.yarn_surface[y].push_back({q, face_hex.at(key)});
          } else {
            auto& list = (what == "xmin" || what == "ymin") ? ends[y].first : ends[y].second;
            list.insert(list.end(), q.begin(), q.end());
          }
        }
      }
    }
    // periodic pairs: match end-face nodes by their in-plane transverse coordinate and z
    double lx = 0, ly = 0;
    for (std::size_t y = 0; y < m.yarns.size(); ++y) {
      auto& [lo, hi] = ends[y];
      std::sort(lo.begin(), lo.end());
      lo.erase(std::unique(lo.begin(), lo.end()), lo.end());
      std::sort(hi.begin(), hi.end());
      hi.erase(std::unique(hi.begin(), hi.end()), hi.end());
      const bool warp = m.yarns[y].family == YarnFamily::warp;
      const int axis = warp ? 0 : 1, across = warp ? 1 : 0;
      for (int n : hi) {
        int best = -1;
        double d = 1e300;
        for (int o : lo) {
          const double e = std::hypot(m.nodes[n][across] - m.nodes[o][across], m.nodes[n].z() - m.nodes[o].z());
          if (e < d) d = e, best = o;
        }
        if (best < 0 || d > 1e-9) throw common::InputError(path + ": unmatched periodic node " + std::to_string(n + 1));
        const double period = m.nodes[n][axis] - m.nodes[best][axis];
        (warp ? lx : ly) = period;
        m.periodic.push_back({n, best, warp ? 1 : 0, warp ? 0 : 1});
      }
    }
    m.cell_x_mm = lx;
    m.cell_y_mm = ly;
    int n_warp = 0, n_weft = 0;
    for (const auto& y : m.yarns) (y.family == YarnFamily::warp ? n_warp : n_weft)++;
    m.warp_spacing_mm = n_warp ? ly / n_warp : 0;
    m.weft_spacing_mm = n_weft ? lx / n_weft : 0;
    for (std::size_t h = 0; h < m.hexes.size(); ++h) {
      Eigen::Vector3d bottom = Eigen::Vector3d::Zero(), top = Eigen::Vector3d::Zero();
      for (int a = 0; a < 4; ++a) bottom += m.nodes[m.hexes[h][a]], top += m.nodes[m.hexes[h][a + 4]];
      const Eigen::Vector3d e1 = (top - bottom).normalized();
      const Eigen::Vector3d ref = m.yarns[m.hex_yarn[h]].family == YarnFamily::warp
                                      ? Eigen::Vector3d(0, 1, 0) : Eigen::Vector3d(-1, 0, 0);
      m.hex_fibre_dir.push_back(e1);
      m.hex_transverse.push_back((ref - ref.dot(e1) * e1).normalized());
    }
  } catch (const std::string& e) {
    throw common::InputError(path + ": gmsh cannot read it: " + e);
  }
  return m;
}

void write_cell_inp(const HexMesh& m, const std::string& path) {
  common::AtomicOfstream file(path);
  auto& o = file.stream();
  o.precision(12);
  o << "*HEADING\nwovenform unit cell: " << m.yarns.size() << " yarns, " << m.nodes.size()
    << " nodes, " << m.hexes.size() << " C3D8R; units mm\n*NODE\n";
  for (std::size_t n = 0; n < m.nodes.size(); ++n)
    o << n + 1 << ", " << m.nodes[n].x() << ", " << m.nodes[n].y() << ", " << m.nodes[n].z() << "\n";
  const auto list = [&](const std::vector<int>& ids) {
    for (std::size_t k = 0; k < ids.size(); ++k)
      o << ids[k] + 1 << ((k + 1) % 16 == 0 || k + 1 == ids.size() ? "\n" : ", ");
  };
  for (std::size_t y = 0; y < m.yarns.size(); ++y) {
    o << "*ELEMENT, TYPE=C3D8R, ELSET=" << upper(m.yarns[y].name) << "\n";
    for (std::size_t h = 0; h < m.hexes.size(); ++h)
      if (m.hex_yarn[h] == static_cast<int>(y)) {
        o << h + 1;
        for (int n : m.hexes[h]) o << ", " << n + 1;
        o << "\n";
      }
  }
  static constexpr int faces[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                      {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};  // S1..S6
  for (std::size_t y = 0; y < m.yarns.size(); ++y) {
    std::set<int> nodes;
    std::map<int, std::vector<int>> by_face;
    for (const auto& q : m.yarn_surface[y]) {
      nodes.insert(q.nodes.begin(), q.nodes.end());
      std::array<int, 4> key = q.nodes;
      std::sort(key.begin(), key.end());
      for (int f = 0; f < 6; ++f) {
        std::array<int, 4> k2;
        for (int a = 0; a < 4; ++a) k2[a] = m.hexes[q.hex][faces[f][a]];
        std::sort(k2.begin(), k2.end());
        if (k2 == key) by_face[f].push_back(q.hex);
      }
    }
    const std::string name = upper(m.yarns[y].name) + "_SURFACE";
    o << "*NSET, NSET=" << name << "\n";
    list(std::vector<int>(nodes.begin(), nodes.end()));
    for (const auto& [f, hexes] : by_face) {
      o << "*ELSET, ELSET=" << name << "_S" << f + 1 << "\n";
      list(hexes);
    }
    o << "*SURFACE, NAME=" << name << ", TYPE=ELEMENT\n";
    for (const auto& [f, hexes] : by_face) o << name << "_S" << f + 1 << ", S" << f + 1 << "\n";
  }
  for (int dir = 0; dir < 2; ++dir) {
    std::vector<int> plus, minus;
    for (const auto& p : m.periodic)
      if ((dir == 0 ? p.shift_x : p.shift_y) == 1) plus.push_back(p.node), minus.push_back(p.image);
    if (plus.empty()) continue;
    const std::string axis = dir == 0 ? "X" : "Y";
    o << "** periodic pairs along " << axis << ": k-th node of PLUS maps to k-th node of MINUS\n";
    o << "*NSET, NSET=PERIODIC_" << axis << "_PLUS, UNSORTED\n";
    list(plus);
    o << "*NSET, NSET=PERIODIC_" << axis << "_MINUS, UNSORTED\n";
    list(minus);
  }
  file.commit();
}

}  // namespace wovenform::meso
