#include "meso/mesh/structured_block.hpp"

#include <string>

#include "common/errors.hpp"

namespace wovenform::meso {

HexMesh make_structured_block(const BlockSpec& s) {
  if (s.nx < 1 || s.ny < 1 || s.nz < 1)
    throw common::InputError("structured block", "n", std::to_string(s.nx) + "x" +
                             std::to_string(s.ny) + "x" + std::to_string(s.nz), ">= 1 per direction");
  if (!(s.size.minCoeff() > 0))
    throw common::InputError("structured block", "size", "a non-positive edge", "> 0 mm");
  HexMesh m;
  for (int k = 0; k <= s.nz; ++k)
    for (int j = 0; j <= s.ny; ++j)
      for (int i = 0; i <= s.nx; ++i)
        m.nodes.push_back(s.origin + Eigen::Vector3d(s.size.x() * i / s.nx, s.size.y() * j / s.ny,
                                                     s.size.z() * k / s.nz));
  for (int k = 0; k < s.nz; ++k)
    for (int j = 0; j < s.ny; ++j)
      for (int i = 0; i < s.nx; ++i) {
        m.hexes.push_back({block_node(s, i, j, k), block_node(s, i + 1, j, k),
                           block_node(s, i + 1, j + 1, k), block_node(s, i, j + 1, k),
                           block_node(s, i, j, k + 1), block_node(s, i + 1, j, k + 1),
                           block_node(s, i + 1, j + 1, k + 1), block_node(s, i, j + 1, k + 1)});
        m.hex_yarn.push_back(0);
        m.hex_fibre_dir.push_back(s.fibre.normalized());
        m.hex_transverse.push_back(s.transverse.normalized());
      }
  m.yarns.push_back({"warp_0", YarnFamily::warp});
  // Every node on +x or +y is paired once with its image at the start of the period.
  for (int k = 0; k <= s.nz; ++k)
    for (int j = 0; j <= s.ny; ++j)
      for (int i = 0; i <= s.nx; ++i) {
        const int sx = i == s.nx ? 1 : 0, sy = j == s.ny ? 1 : 0;
        if (sx || sy)
          m.periodic.push_back({block_node(s, i, j, k), block_node(s, sx ? 0 : i, sy ? 0 : j, k),
                                sx, sy});
      }
  m.cell_x_mm = s.size.x();
  m.cell_y_mm = s.size.y();
  m.warp_spacing_mm = s.size.y();
  m.weft_spacing_mm = s.size.x();
  return m;
}

}  // namespace wovenform::meso
