// CalculiX side by side: the same yarn-like block, mesh, material and prescribed displacements
// (large rotation, small strain); displacements and reactions must agree within 1 %.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "meso/solver/calculix_peer.hpp"

using namespace wovenform::meso;

TEST(CalculixPeer, YarnBlockAgreesWithinOnePercent) {
  if (!calculix_available())
    GTEST_SKIP() << "ccx (Debian package calculix-ccx) is not on PATH; scripts/install-deps.sh "
                    "installs it";
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("wovenform_ccx_" + std::to_string(::getpid())))
          .string();
  const PeerComparison c =
      compare_with_calculix(20, 4, 2, dir, HexIntegration::full, LinearSolverKind::umfpack);
  std::printf("[calculix peer %d dof] ours %.3f s (%d increments, %d iterations), ccx %.3f s\n"
              "  R ours = (%.5f, %.5f, %.5f) N, R ccx = (%.5f, %.5f, %.5f) N\n"
              "  max |du| / max |u| = %.2e, |dR| / |R| = %.2e, |dRz| / |Rz| = %.2e\n",
              c.dofs, c.ours_wall_s, c.increments, c.iterations, c.ccx_wall_s,
              c.reaction_ours.x(), c.reaction_ours.y(), c.reaction_ours.z(), c.reaction_ccx.x(),
              c.reaction_ccx.y(), c.reaction_ccx.z(), c.max_u_diff_rel, c.reaction_diff_rel,
              c.reaction_z_diff_rel);
  EXPECT_LT(c.max_u_diff_rel, 0.01);
  EXPECT_LT(c.reaction_diff_rel, 0.01);
  EXPECT_LT(c.reaction_z_diff_rel, 0.01);
  std::filesystem::remove_all(dir);
}
