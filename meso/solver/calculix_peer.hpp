#pragma once
/// CalculiX (ccx 2.20) as a peer of the meso solver: the same hexahedra written as C3D8 with a
/// linear orthotropic material (*ELASTIC, TYPE=ORTHO: St. Venant-Kirchhoff under NLGEOM), the
/// same prescribed displacements, and the .dat results read back.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "meso/materials/yarn_fibre_frame.hpp"
#include "meso/mesh/hex_mesh.hpp"

namespace wovenform::meso {

struct NodalBc {
  int node;      ///< 0-based
  int dof;       ///< 0, 1, 2
  double value;  ///< prescribed displacement at the end of the step [mm]
};

struct CalculixCase {
  const HexMesh* mesh = nullptr;
  YarnParams material;              ///< E0_crush must be 0 (linear orthotropic)
  std::vector<NodalBc> bcs;
  std::vector<int> reaction_nodes;  ///< node set whose total reaction force is printed
  int increments = 10;              ///< fixed increments of the static step
};

/// Writes DIR/NAME.inp (fibres along e1 of every element must be the global x axis, the
/// material axes of ccx being the global ones). Throws InputError otherwise.
void write_calculix_inp(const CalculixCase& c, const std::string& dir, const std::string& name);

struct CalculixResult {
  Eigen::VectorXd u;                    ///< nodal displacements (3 per node) at the end [mm]
  Eigen::Vector3d reaction_total{0, 0, 0};  ///< total reaction on reaction_nodes [N]
  double wall_s = 0;                    ///< wall time of ccx
  int exit_code = 0;
};

/// True when `ccx` is on PATH.
bool calculix_available();
/// Runs `ccx -i NAME` in DIR with OMP_NUM_THREADS=threads and reads DIR/NAME.dat.
/// Throws NumericalError if ccx fails or prints no result.
CalculixResult run_calculix(const std::string& dir, const std::string& name, int num_nodes,
                            int threads = 1);

}  // namespace wovenform::meso

#include "meso/elements/hex8.hpp"
#include "meso/solver/sparse_solver.hpp"

namespace wovenform::meso {

/// The shared peer case: a yarn-like block 10 x 2 x 1 mm (fibres along x, linear orthotropic,
/// E1 = 1e4, E2 = E3 = 100, G = 20 MPa), x = 0 face clamped, x = 10 face moved by
/// (0.01, 0, 0.4) mm: a 0.1 % stretch plus a transverse end displacement that rotates the
/// fibres by ~0.04 rad, so that a large part of the transverse reaction is tension stiffening
/// (geometric). The strains stay small on purpose: ccx's ORTHO law is St. Venant-Kirchhoff
/// (S = C:E), ours is hypoelastic with a logarithmic fibre strain; the two differ by about
/// 2.6 eps11 in the fibre force (1.1 % at a fibre strain of 0.33 %, measured).
struct PeerComparison {
  int dofs = 0;
  double ours_wall_s = 0, ccx_wall_s = 0;
  double max_u_diff_rel = 0;            ///< max_n |u_ours - u_ccx| / max_n |u_ccx|
  Eigen::Vector3d reaction_ours{0, 0, 0}, reaction_ccx{0, 0, 0};  ///< on the moved face [N]
  double reaction_diff_rel = 0;         ///< |R_ours - R_ccx| / |R_ccx|
  double reaction_z_diff_rel = 0;       ///< on the transverse component alone
  int increments = 0, iterations = 0;
};
PeerComparison compare_with_calculix(int nx, int ny, int nz, const std::string& workdir,
                                     HexIntegration integration, LinearSolverKind solver);

}  // namespace wovenform::meso
