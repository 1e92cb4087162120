/// `wovenform mesh WEAVE.json [-o DIR] [--density coarse|default|fine]`: unit-cell geometry and
/// all-hexahedral periodic mesh; writes cell.msh, cell.inp, cell.json, cell.png in DIR.
#include <filesystem>
#include <iostream>
#include <sstream>

#include "common/atomic_file.hpp"
#include "common/directory_lock.hpp"
#include "common/errors.hpp"
#include "common/stopwatch.hpp"
#include "meso/geometry/weave_spec.hpp"
#include "meso/geometry/yarn_geometry.hpp"
#include "meso/mesh/cell_io.hpp"
#include "meso/mesh/cell_mesh.hpp"
#include "meso/mesh/cell_picture.hpp"

#include "pipelines/commands.hpp"

namespace wovenform::pipelines {

void add_mesh_command(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string weave, out = "out/mesh", density = "default";
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("mesh", "unit-cell geometry and hexahedral periodic mesh of a weave");
  cmd->add_option("weave", opt->weave, "weave description (data/weaves/*.json)")->required();
  add_output_option(*cmd, opt->out);
  cmd->add_option("--density", opt->density, "mesh density: coarse, default (as in the file), fine")
      ->check(CLI::IsMember({"coarse", "default", "fine"}));
  cmd->callback([opt, &global] {
    namespace wm = wovenform::meso;
    const auto t0 = common::Clock::now();
    const auto spec = wm::with_density(wm::load_weave(opt->weave), opt->density);
    const auto cell = wm::mesh_cell(spec, opt->weave);
    const auto& [geometry, mesh, checks, fit] = cell;
    const double mesh_s = common::seconds_since(t0);
    const common::DirectoryLock lock(opt->out);  // one run per directory (a second one exits 2)
    // The checks of the issue; a cell that fails them is reported in cell.json, never written.
    const bool ok = wm::cell_passes(checks);
    if (ok) {
      wm::write_cell_msh(mesh, opt->out + "/cell.msh");
      wm::write_cell_inp(mesh, opt->out + "/cell.inp");
      wm::write_cell_png(mesh, opt->out + "/cell.png");
    }
    auto j = wm::cell_json(mesh, geometry, checks);
    j["status"] = ok ? "ok" : "failed_checks";
    j["section_fit"] = fit.to_json();
    j["input"] = opt->weave;
    j["density"] = opt->density;
    j["mesh_time_s"] = mesh_s;
    j["wall_time_s"] = common::seconds_since(t0);
    common::write_text_atomic(opt->out + "/cell.json", j.dump(2) + "\n");
    if (!global.quiet)
      std::cout << "mesh: " << checks.nodes << " nodes, " << checks.hexahedra
                << " hexahedra, min scaled Jacobian " << checks.min_scaled_jacobian
                << ", min gap " << checks.min_gap_mm << " mm, volume error "
                << checks.max_volume_error << ", periodic "
                << (checks.periodic_complete ? "complete" : "INCOMPLETE") << " -> " << opt->out
                << "\n";
    if (!ok && checks.min_gap_mm < 0) {
      // The sections as given collide at their spacings: the input, not the mesher.
      std::ostringstream what;
      what << "yarns " << checks.min_gap_where << " interpenetrate by " << -checks.min_gap_mm
           << " mm (max crimp " << checks.max_crimp_angle_deg << " deg); cell.json in " << opt->out;
      const std::string hint = wm::feasibility_hint(spec, opt->weave);
      throw common::InputError(opt->weave, "/warp/thickness_mm", what.str(),
                               hint.empty() ? "thinner or narrower yarns, or wider spacings"
                                            : hint + ", or thinner yarns by hand");
    }
    if (!ok)
      throw common::NumericalError(
          "mesh checks failed (need min scaled Jacobian > 0.2, min gap >= 0, volume error < 1 %, "
          "complete periodic pairs); see " + opt->out + "/cell.json");
  });
}

}  // namespace wovenform::pipelines
