#pragma once
/// Time series for ParaView: XDMF 3 (XML) + HDF5 heavy data (BUILD-NOTES.md "Output for ParaView").
///
/// HDF5 layout of basename.h5: /mesh/connectivity (int; n_cells x 3 or x 4 for a pure mesh, or
/// the XDMF "Mixed" stream: per cell its type id 4 = triangle or 5 = quadrilateral, then its
/// nodes), /step_NNNNNN/xyz (n_nodes x 3, mm), /step_NNNNNN/node/<name>, /step_NNNNNN/cell/<name>.
/// Both files are written under ".partial" names and renamed by finish(): the .h5 first, then
/// the .xdmf, so a finished-looking .xdmf always has its data. Without finish() (an exception
/// unwinds) nothing is left; to keep the last good state after a NumericalError, call finish()
/// in the handler.
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace wovenform::common {

class H5File;

class XdmfWriter {
 public:
  /// Mesh of quads and/or triangles (mixed allowed: a cell with 3 nodes is a triangle, 4 a quad),
  /// 0-based nodes in VTK order (counter-clockwise). std::invalid_argument on other cells or
  /// node ids out of range.
  XdmfWriter(std::string dir, std::string basename, std::vector<std::vector<int>> cells,
             std::size_t n_nodes);
  XdmfWriter(const XdmfWriter&) = delete;
  XdmfWriter& operator=(const XdmfWriter&) = delete;
  ~XdmfWriter();

  /// A rigid surface shown beside the mesh (a tool): its triangles (0-based, counter-clockwise
  /// seen from outside) and nodes (n x 3, row-major, mm) at zero translation. Each step then
  /// places it by a translation, and the step becomes a spatial collection: the mesh (grid
  /// "mesh") and one grid per surface, by name. Before the first step only; names unique.
  void add_rigid_surface(const std::string& name, const std::vector<double>& xyz0,
                         const std::vector<int>& triangles);

  /// One output step: positions (n_nodes x 3, row-major, mm), named node fields and cell fields
  /// (scalar: size n; vector: size 3n, row-major, components = 3), and the translation of each
  /// rigid surface (3 per surface, in the order added). Times must not decrease.
  void add_step(double time_s, const std::vector<double>& xyz,
                const std::vector<std::pair<std::string, std::vector<double>>>& node_scalars,
                const std::vector<std::pair<std::string, std::vector<double>>>& cell_scalars,
                const std::vector<double>& surface_offsets = {});

  /// Writes basename.xdmf (temporal collection) next to basename.h5; both only appear complete
  /// (atomic rename at finish). Call once.
  void finish();

  std::size_t steps() const { return n_steps_; }
  std::string xdmf_path() const { return dir_ + "/" + basename_ + ".xdmf"; }
  std::string h5_path() const { return dir_ + "/" + basename_ + ".h5"; }

 private:
  std::string attribute_xml(const std::string& group, const std::string& name,
                            const std::vector<double>& v, std::size_t n, const char* center);

  std::string dir_, basename_;
  std::size_t n_nodes_, n_cells_;
  std::unique_ptr<H5File> h5_;
  std::string topology_xml_;
  struct Surface {
    std::string name;
    std::vector<double> xyz0;
    std::size_t n_nodes, n_tris;
  };
  std::vector<Surface> surfaces_;
  std::string grids_xml_;
  std::size_t n_steps_ = 0;
  double last_time_ = 0;
  bool finished_ = false;
};

}  // namespace wovenform::common
