#include "meso/solver/calculix_peer.hpp"

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "common/errors.hpp"
#include "common/stopwatch.hpp"

namespace wovenform::meso {

void write_calculix_inp(const CalculixCase& c, const std::string& dir, const std::string& name) {
  if (!c.mesh) throw common::InputError("calculix case", "mesh", "null", "a mesh");
  if (c.material.E0_crush != 0)
    throw common::InputError("calculix case", "material/E0_crush",
                             std::to_string(c.material.E0_crush), "0 (linear orthotropic peer)");
  for (const Eigen::Vector3d& f : c.mesh->hex_fibre_dir)
    if ((f.normalized() - Eigen::Vector3d::UnitX()).norm() > 1e-12)
      throw common::InputError("calculix case", "hex_fibre_dir", "a fibre not along x",
                               "fibres along the global x axis");
  std::ofstream out(dir + "/" + name + ".inp");
  if (!out) throw common::InputError(dir + "/" + name + ".inp", "", "unwritable", "a writable file");
  out.precision(17);
  out << "** wovenform meso peer case\n*NODE, NSET=NALL\n";
  for (size_t n = 0; n < c.mesh->nodes.size(); ++n) {
    const Eigen::Vector3d& x = c.mesh->nodes[n];
    out << n + 1 << ", " << x.x() << ", " << x.y() << ", " << x.z() << "\n";
  }
  out << "*ELEMENT, TYPE=C3D8, ELSET=EALL\n";  // C3D8 node order = VTK hexahedron order
  for (size_t e = 0; e < c.mesh->hexes.size(); ++e) {
    out << e + 1;
    for (int a = 0; a < 8; ++a) out << ", " << c.mesh->hexes[e][a] + 1;
    out << "\n";
  }
  out << "*NSET, NSET=RNODES\n";
  for (size_t k = 0; k < c.reaction_nodes.size(); ++k)
    out << c.reaction_nodes[k] + 1 << ((k % 8 == 7 || k + 1 == c.reaction_nodes.size()) ? "\n" : ", ");
  const YarnParams& p = c.material;
  const Eigen::Matrix3d Cn = detail::normal_stiffness<double>(p, p.E_eps, p.E_eps);
  out << "*MATERIAL, NAME=YARN\n*ELASTIC, TYPE=ORTHO\n"
      << Cn(0, 0) << ", " << Cn(0, 1) << ", " << Cn(1, 1) << ", " << Cn(0, 2) << ", " << Cn(1, 2)
      << ", " << Cn(2, 2) << ", " << p.G12 << ", " << p.G13 << ",\n"
      << p.G23 << ", 0.\n";
  out << "*SOLID SECTION, ELSET=EALL, MATERIAL=YARN\n";
  out << "*STEP, NLGEOM, INC=1000\n*STATIC, DIRECT\n" << 1.0 / c.increments << ", 1.0\n";
  out << "*BOUNDARY\n";
  for (const NodalBc& b : c.bcs)
    out << b.node + 1 << ", " << b.dof + 1 << ", " << b.dof + 1 << ", " << b.value << "\n";
  out << "*NODE PRINT, NSET=NALL\nU\n*NODE PRINT, NSET=RNODES, TOTALS=ONLY\nRF\n*END STEP\n";
}

bool calculix_available() { return std::system("command -v ccx > /dev/null 2>&1") == 0; }

CalculixResult run_calculix(const std::string& dir, const std::string& name, int num_nodes,
                            int threads) {
  CalculixResult r;
  const std::string cmd = "cd '" + dir + "' && OMP_NUM_THREADS=" + std::to_string(threads) +
                          " CCX_NPROC_STIFFNESS=" + std::to_string(threads) + " ccx -i " + name +
                          " > " + name + ".log 2>&1";
  const auto t0 = common::Clock::now();
  r.exit_code = std::system(cmd.c_str());
  r.wall_s = common::seconds_since(t0);
  std::ifstream dat(dir + "/" + name + ".dat");
  if (r.exit_code != 0 || !dat)
    throw common::NumericalError("ccx failed (exit " + std::to_string(r.exit_code) + "), see " +
                                 dir + "/" + name + ".log");
  // Keep the last block of each kind (one per increment).
  r.u = Eigen::VectorXd::Zero(3 * num_nodes);
  std::string line;
  enum { none, disp, force } mode = none;
  bool got_u = false, got_f = false;
  while (std::getline(dat, line)) {
    if (line.find("displacements") != std::string::npos) { mode = disp; got_u = true; continue; }
    if (line.find("total force") != std::string::npos) { mode = force; got_f = true; continue; }
    std::istringstream s(line);
    if (mode == disp) {
      int n;
      double a, b, c;
      if (s >> n >> a >> b >> c) r.u.segment<3>(3 * (n - 1)) = Eigen::Vector3d(a, b, c);
    } else if (mode == force) {
      double a, b, c;
      if (s >> a >> b >> c) r.reaction_total = Eigen::Vector3d(a, b, c), mode = none;
    }
  }
  if (!got_u || !got_f)
    throw common::NumericalError("ccx printed no displacements/reactions in " + dir + "/" + name +
                                 ".dat (did it converge? see the .log)");
  return r;
}

}  // namespace wovenform::meso

#include <filesystem>

#include "meso/mesh/structured_block.hpp"
#include "meso/solver/newton_solver.hpp"

namespace wovenform::meso {

PeerComparison compare_with_calculix(int nx, int ny, int nz, const std::string& workdir,
                                     HexIntegration integration, LinearSolverKind solver) {
  BlockSpec spec;
  spec.size = {10, 2, 1};
  spec.nx = nx, spec.ny = ny, spec.nz = nz;
  const HexMesh mesh = make_structured_block(spec);
  YarnParams mat;
  mat.E1 = 1.0e4;
  mat.E_eps = 100.0;
  mat.E0_crush = 0.0;
  mat.nu12 = mat.nu13 = 0.3;
  mat.nu23 = 0.2;
  mat.G12 = mat.G13 = mat.G23 = 20.0;
  const Eigen::Vector3d end(0.01, 0.0, 0.4);
  std::vector<NodalBc> bcs;
  std::vector<int> moved;
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j) {
      for (int d = 0; d < 3; ++d) {
        bcs.push_back({block_node(spec, 0, j, k), d, 0.0});
        bcs.push_back({block_node(spec, nx, j, k), d, end[d]});
      }
      moved.push_back(block_node(spec, nx, j, k));
    }
  PeerComparison out;
  out.dofs = 3 * static_cast<int>(mesh.nodes.size());
  // Ours.
  auto prescribe = [&](const DofMap& d) {
    std::vector<int> p;
    for (const NodalBc& b : bcs) p.push_back(d.node_dof(b.node, b.dof));
    return p;
  };
  MesoModel model(mesh, {mat}, Hex8Settings{integration, YarnFrame::fibre, -1.0}, false,
                  prescribe);
  NewtonOptions opt;
  opt.increments = 10;
  opt.solver = solver;
  const auto t0 = common::Clock::now();
  const auto reps = solve_newton(model, [&](double l) {
    Eigen::VectorXd v(bcs.size());
    for (size_t k = 0; k < bcs.size(); ++k) v[k] = l * bcs[k].value;
    return v;
  }, opt);
  out.ours_wall_s = common::seconds_since(t0);
  out.increments = static_cast<int>(reps.size());
  for (const auto& r : reps) out.iterations += r.iterations;
  const Eigen::VectorXd u = model.displacements();
  for (int n : moved)
    for (int d = 0; d < 3; ++d) out.reaction_ours[d] += model.reactions()[model.dofs().node_dof(n, d)];
  // CalculiX.
  std::filesystem::create_directories(workdir);
  CalculixCase c;
  c.mesh = &mesh;
  c.material = mat;
  c.bcs = bcs;
  c.reaction_nodes = moved;
  c.increments = 10;
  write_calculix_inp(c, workdir, "peer");
  const CalculixResult r = run_calculix(workdir, "peer", static_cast<int>(mesh.nodes.size()));
  out.ccx_wall_s = r.wall_s;
  out.reaction_ccx = r.reaction_total;
  double umax = 0, dmax = 0;
  for (size_t n = 0; n < mesh.nodes.size(); ++n) {
    umax = std::max(umax, r.u.segment<3>(3 * n).norm());
    dmax = std::max(dmax, (u.segment<3>(3 * n) - r.u.segment<3>(3 * n)).norm());
  }
  out.max_u_diff_rel = dmax / umax;
  out.reaction_diff_rel = (out.reaction_ours - out.reaction_ccx).norm() / out.reaction_ccx.norm();
  out.reaction_z_diff_rel =
      std::abs(out.reaction_ours.z() - out.reaction_ccx.z()) / std::abs(out.reaction_ccx.z());
  return out;
}

}  // namespace wovenform::meso
