#pragma once
/// Shared by the element tests: the tangent of hex8_evaluate by central differences of its force.
#include "meso/elements/hex8.hpp"

namespace wovenform::meso::test {

/// df/du_{n+1} at u1 from (u_n, state_n) by central differences with step h [N/mm].
inline Mat24 hex8_fd_tangent(const Hex8Reference& ref, const Hex8Settings& set,
                             const YarnParams& mat, const Nodes8& u_n, const Nodes8& u1,
                             const YarnPointState* state_n, double h = 1e-6) {
  Mat24 K;
  for (int c = 0; c < 24; ++c) {
    Nodes8 up = u1, um = u1;
    up(c % 3, c / 3) += h;
    um(c % 3, c / 3) -= h;
    Hex8Result rp, rm;
    hex8_evaluate(ref, set, mat, u_n, up, state_n, false, rp);
    hex8_evaluate(ref, set, mat, u_n, um, state_n, false, rm);
    K.col(c) = (rp.f - rm.f) / (2 * h);
  }
  return K;
}

}  // namespace wovenform::meso::test
