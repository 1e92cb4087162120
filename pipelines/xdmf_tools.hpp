#pragma once
/// The rigid tools in a result.xdmf: their surfaces (macro/tools/tool_surface.hpp) beside the
/// blank, placed at each output step.
#include <vector>

#include "common/xdmf_writer.hpp"
#include "macro/tools/tool.hpp"

namespace wovenform::pipelines {

/// Adds each tool's surface to `xdmf`, triangulated over the part of space the blank can reach
/// in the tool's own coordinates: the box of `blank` widened by a tenth of its diagonal, and
/// along the tool's motion by its stroke (half the diagonal for a force-driven tool).
void add_tool_surfaces(common::XdmfWriter& xdmf, const std::vector<macro::Tool>& tools,
                       const std::vector<macro::Vec3>& blank);

/// The tools' translations for XdmfWriter::add_step: each tool's displacement along its axis.
std::vector<double> tool_offsets(const std::vector<macro::Tool>& tools,
                                 const std::vector<double>& displacement_mm);

}  // namespace wovenform::pipelines
