#include "pipelines/xdmf_tools.hpp"

#include <algorithm>
#include <cmath>

#include "macro/tools/tool_surface.hpp"

namespace wovenform::pipelines {

void add_tool_surfaces(common::XdmfWriter& xdmf, const std::vector<macro::Tool>& tools,
                       const std::vector<macro::Vec3>& blank) {
  macro::Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const auto& p : blank) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  const double diag = macro::norm(hi - lo), size = std::clamp(diag / 100, 0.5, 5.0);
  for (const auto& t : tools) {
    const double travel = t.motion.kind == macro::ToolMotion::Kind::displacement
                              ? std::abs(t.motion.amplitude)
                              : t.motion.kind == macro::ToolMotion::Kind::force ? 0.5 * diag : 0;
    const macro::Vec3 a = t.motion.axis;
    const macro::Vec3 w{0.1 * diag + travel * std::abs(a.x), 0.1 * diag + travel * std::abs(a.y),
                        0.1 * diag + travel * std::abs(a.z)};
    const macro::SurfaceMesh sm = macro::tool_surface(t.shape, {lo - w, hi + w}, size);
    std::vector<double> xyz;
    for (const auto& p : sm.nodes) xyz.insert(xyz.end(), {p.x, p.y, p.z});
    std::vector<int> tris;
    for (const auto& tr : sm.tris) tris.insert(tris.end(), tr.begin(), tr.end());
    xdmf.add_rigid_surface(t.name, xyz, tris);
  }
}

std::vector<double> tool_offsets(const std::vector<macro::Tool>& tools,
                                 const std::vector<double>& displacement_mm) {
  std::vector<double> out;
  for (std::size_t i = 0; i < tools.size(); ++i) {
    const macro::Vec3 o = displacement_mm[i] * tools[i].motion.axis;
    out.insert(out.end(), {o.x, o.y, o.z});
  }
  return out;
}

}  // namespace wovenform::pipelines
