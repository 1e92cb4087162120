#include "common/xdmf_writer.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "common/atomic_file.hpp"
#include "common/h5_file.hpp"
#include "common/table1d.hpp"

namespace wovenform::common {

namespace {

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += ch;
    }
  }
  return out;
}

/// HDF5 link names cannot contain '/' (nor be "." ); keep the rest.
std::string h5_name(const std::string& s) {
  if (s.empty() || s == ".") throw std::invalid_argument("xdmf: a field needs a name");
  std::string out = s;
  for (char& ch : out)
    if (ch == '/') ch = '_';
  return out;
}

std::string time_text(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", t);
  return buf;
}

std::string data_item(const std::string& dims, const char* number_type, int precision,
                      const std::string& h5file, const std::string& dataset) {
  return "<DataItem Dimensions=\"" + dims + "\" NumberType=\"" + number_type + "\" Precision=\"" +
         std::to_string(precision) + "\" Format=\"HDF\">" + xml_escape(h5file) + ":" +
         xml_escape(dataset) + "</DataItem>";
}

}  // namespace

XdmfWriter::XdmfWriter(std::string dir, std::string basename, std::vector<std::vector<int>> cells,
                       std::size_t n_nodes)
    : dir_(std::move(dir)),
      basename_(std::move(basename)),
      n_nodes_(n_nodes),
      n_cells_(cells.size()) {
  if (cells.empty() || n_nodes == 0) throw std::invalid_argument("xdmf: an empty mesh");
  bool all3 = true, all4 = true;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const auto& cell = cells[c];
    if (cell.size() != 3 && cell.size() != 4)
      throw std::invalid_argument("xdmf: cell " + std::to_string(c) + " has " +
                                  std::to_string(cell.size()) + " nodes, expected 3 or 4");
    for (int n : cell)
      if (n < 0 || static_cast<std::size_t>(n) >= n_nodes)
        throw std::invalid_argument("xdmf: cell " + std::to_string(c) + " has node " +
                                    std::to_string(n) + ", expected 0.." +
                                    std::to_string(n_nodes - 1));
    all3 = all3 && cell.size() == 3;
    all4 = all4 && cell.size() == 4;
  }
  std::vector<int> conn;
  std::vector<std::size_t> dims;
  std::string type;
  if (all3 || all4) {
    const std::size_t k = all3 ? 3 : 4;
    for (const auto& cell : cells) conn.insert(conn.end(), cell.begin(), cell.end());
    dims = {cells.size(), k};
    type = all3 ? "Triangle" : "Quadrilateral";
  } else {
    for (const auto& cell : cells) {
      conn.push_back(cell.size() == 3 ? 4 : 5);  // XDMF type ids
      conn.insert(conn.end(), cell.begin(), cell.end());
    }
    dims = {conn.size()};
    type = "Mixed";
  }
  std::filesystem::create_directories(dir_);
  h5_ = std::make_unique<H5File>(partial_path(h5_path()), H5File::Mode::truncate);
  h5_->create_group("/mesh");
  h5_->write("/mesh/connectivity", conn, dims);
  const std::string dims_text = dims.size() == 1
                                    ? std::to_string(dims[0])
                                    : std::to_string(dims[0]) + " " + std::to_string(dims[1]);
  topology_xml_ = "      <Topology TopologyType=\"" + type + "\" NumberOfElements=\"" +
                  std::to_string(cells.size()) + "\"" +
                  (type == "Mixed" ? "" : " NodesPerElement=\"" + std::to_string(dims[1]) + "\"") +
                  ">\n        " +
                  data_item(dims_text, "Int", 4, basename_ + ".h5", "/mesh/connectivity") +
                  "\n      </Topology>\n";
}

XdmfWriter::~XdmfWriter() {
  if (finished_) return;
  h5_.reset();
  std::error_code ec;
  std::filesystem::remove(partial_path(h5_path()), ec);
}

std::string XdmfWriter::attribute_xml(const std::string& group, const std::string& name,
                                      const std::vector<double>& v, std::size_t n,
                                      const char* center) {
  const bool vector = v.size() == 3 * n;
  if (v.size() != n && !vector)
    throw std::invalid_argument("xdmf: field \"" + name + "\" has " + std::to_string(v.size()) +
                                " values, expected " + std::to_string(n) + " (scalar) or " +
                                std::to_string(3 * n) + " (vector)");
  const std::string ds = group + "/" + h5_name(name);
  h5_->write(ds, v, vector ? std::vector<std::size_t>{n, 3} : std::vector<std::size_t>{n});
  return std::string("      <Attribute Name=\"") + xml_escape(name) + "\" AttributeType=\"" +
         (vector ? "Vector" : "Scalar") + "\" Center=\"" + center + "\">\n        " +
         data_item(vector ? std::to_string(n) + " 3" : std::to_string(n), "Float", 8,
                   basename_ + ".h5", ds) +
         "\n      </Attribute>\n";
}

void XdmfWriter::add_rigid_surface(const std::string& name, const std::vector<double>& xyz0,
                                   const std::vector<int>& triangles) {
  if (n_steps_ > 0) throw std::logic_error("xdmf: a rigid surface after the first step");
  const std::string h = h5_name(name);
  if (h == "mesh") throw std::invalid_argument("xdmf: \"mesh\" names the mesh, not a surface");
  for (const auto& s : surfaces_)
    if (s.name == h) throw std::invalid_argument("xdmf: surface \"" + name + "\" added twice");
  const std::size_t n = xyz0.size() / 3;
  if (xyz0.size() % 3 || n == 0 || triangles.empty() || triangles.size() % 3)
    throw std::invalid_argument("xdmf: surface \"" + name + "\" needs nodes (3 values each) and "
                                "triangles (3 nodes each)");
  for (int k : triangles)
    if (k < 0 || static_cast<std::size_t>(k) >= n)
      throw std::invalid_argument("xdmf: surface \"" + name + "\" has node " +
                                  std::to_string(k) + ", expected 0.." + std::to_string(n - 1));
  if (surfaces_.empty()) h5_->create_group("/surfaces");
  h5_->write("/surfaces/" + h, triangles, {triangles.size() / 3, 3});
  surfaces_.push_back({h, xyz0, n, triangles.size() / 3});
}

void XdmfWriter::add_step(
    double time_s, const std::vector<double>& xyz,
    const std::vector<std::pair<std::string, std::vector<double>>>& node_scalars,
    const std::vector<std::pair<std::string, std::vector<double>>>& cell_scalars,
    const std::vector<double>& surface_offsets) {
  if (finished_) throw std::logic_error("xdmf: add_step after finish");
  if (!std::isfinite(time_s) || (n_steps_ > 0 && time_s < last_time_))
    throw std::invalid_argument("xdmf: step time " + to_string_g(time_s) +
                                ", expected finite and not before " + to_string_g(last_time_));
  if (xyz.size() != 3 * n_nodes_)
    throw std::invalid_argument("xdmf: " + std::to_string(xyz.size()) + " coordinates, expected " +
                                std::to_string(3 * n_nodes_));
  // Check every field before writing anything, so a rejected step leaves the file unchanged.
  auto check_fields = [](const auto& fields, std::size_t n) {
    std::set<std::string> seen;
    for (const auto& [name, v] : fields) {
      if (!seen.insert(h5_name(name)).second)
        throw std::invalid_argument("xdmf: field \"" + name + "\" given twice in one step");
      if (v.size() != n && v.size() != 3 * n)
        throw std::invalid_argument("xdmf: field \"" + name + "\" has " + std::to_string(v.size()) +
                                    " values, expected " + std::to_string(n) + " (scalar) or " +
                                    std::to_string(3 * n) + " (vector)");
    }
  };
  check_fields(node_scalars, n_nodes_);
  check_fields(cell_scalars, n_cells_);
  if (surface_offsets.size() != 3 * surfaces_.size())
    throw std::invalid_argument("xdmf: " + std::to_string(surface_offsets.size()) +
                                " surface offsets, expected 3 per surface (" +
                                std::to_string(3 * surfaces_.size()) + ")");
  char group[32];
  std::snprintf(group, sizeof group, "/step_%06zu", n_steps_);
  const std::string g = group;
  h5_->create_group(g);
  h5_->create_group(g + "/node");
  h5_->create_group(g + "/cell");
  h5_->write(g + "/xyz", xyz, {n_nodes_, 3});
  const std::string time_xml = "      <Time Value=\"" + time_text(time_s) + "\"/>\n";
  std::string xml =
      "    <Grid Name=\"" + (surfaces_.empty() ? g.substr(1) : std::string("mesh")) +
      "\" GridType=\"Uniform\">\n" + (surfaces_.empty() ? time_xml : std::string()) +
      topology_xml_ +
      "      <Geometry GeometryType=\"XYZ\">\n        " +
      data_item(std::to_string(n_nodes_) + " 3", "Float", 8, basename_ + ".h5", g + "/xyz") +
      "\n      </Geometry>\n";
  for (const auto& [name, v] : node_scalars)
    xml += attribute_xml(g + "/node", name, v, n_nodes_, "Node");
  for (const auto& [name, v] : cell_scalars)
    xml += attribute_xml(g + "/cell", name, v, n_cells_, "Cell");
  xml += "    </Grid>\n";
  if (!surfaces_.empty()) {
    std::string collection = "    <Grid Name=\"" + g.substr(1) +
                             "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n" +
                             time_xml + xml;
    h5_->create_group(g + "/surfaces");
    for (std::size_t k = 0; k < surfaces_.size(); ++k) {
      const Surface& s = surfaces_[k];
      std::vector<double> p = s.xyz0;
      for (std::size_t i = 0; i < s.n_nodes; ++i)
        for (int c = 0; c < 3; ++c) p[3 * i + c] += surface_offsets[3 * k + c];
      const std::string ds = g + "/surfaces/" + s.name;
      h5_->write(ds, p, {s.n_nodes, 3});
      collection +=
          "    <Grid Name=\"" + xml_escape(s.name) + "\" GridType=\"Uniform\">\n" +
          "      <Topology TopologyType=\"Triangle\" NumberOfElements=\"" +
          std::to_string(s.n_tris) + "\" NodesPerElement=\"3\">\n        " +
          data_item(std::to_string(s.n_tris) + " 3", "Int", 4, basename_ + ".h5",
                    "/surfaces/" + s.name) +
          "\n      </Topology>\n      <Geometry GeometryType=\"XYZ\">\n        " +
          data_item(std::to_string(s.n_nodes) + " 3", "Float", 8, basename_ + ".h5", ds) +
          "\n      </Geometry>\n    </Grid>\n";
    }
    xml = collection + "    </Grid>\n";
  }
  grids_xml_ += xml;
  last_time_ = time_s;
  ++n_steps_;
}

void XdmfWriter::finish() {
  if (finished_) throw std::logic_error("xdmf: finish called twice");
  h5_->close();
  commit_partial(h5_path());
  finished_ = true;
  write_text_atomic(xdmf_path(),
                    "<?xml version=\"1.0\" ?>\n"
                    "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n"
                    "  <Domain>\n"
                    "  <Grid Name=\"" +
                        xml_escape(basename_) +
                        "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n" + grids_xml_ +
                        "  </Grid>\n  </Domain>\n</Xdmf>\n");
}

}  // namespace wovenform::common
