#include "common/material_tables.hpp"

#include <cmath>

#include "common/errors.hpp"

namespace wovenform::common {

namespace {
void check_tension(const Table2D& t, bool along_x, const std::string& what) {
  check_non_negative(t.values(), what);
  for (int i = 0; i < t.nx(); ++i)
    for (int j = 0; j < t.ny(); ++j) {
      const int pi = along_x ? i - 1 : i, pj = along_x ? j : j - 1;
      if (pi < 0 || pj < 0) continue;
      if (t.at(i, j) < t.at(pi, pj))
        throw InputError(what + ": value at strain index (" + std::to_string(i) + ", " +
                         std::to_string(j) + ") = " + to_string_g(t.at(i, j)) +
                         " is below its neighbour at lower own strain = " +
                         to_string_g(t.at(pi, pj)) + ", expected tension non-decreasing in " +
                         (along_x ? "warp" : "weft") + " strain");
    }
}
}  // namespace

void check_material_tables(const MaterialTables& t, const std::string& what) {
  if (!(t.warp_spacing_mm > 0) || !std::isfinite(t.warp_spacing_mm))
    throw InputError(what + ": warp_spacing_mm = " + to_string_g(t.warp_spacing_mm) +
                     ", expected a finite value > 0");
  if (!(t.weft_spacing_mm > 0) || !std::isfinite(t.weft_spacing_mm))
    throw InputError(what + ": weft_spacing_mm = " + to_string_g(t.weft_spacing_mm) +
                     ", expected a finite value > 0");
  check_tension(t.t11_N, true, what + " T11");
  check_tension(t.t22_N, false, what + " T22");
  const auto& c = t.c_Nmm.values();
  const auto g = t.c_Nmm.grid();
  for (std::size_t i = 1; i < c.size(); ++i)
    if (g[i - 1] >= 0.0 && c[i] < c[i - 1])
      throw InputError(what + " C(gamma): value [" + std::to_string(i) + "] = " + to_string_g(c[i]) +
                       " below value [" + std::to_string(i - 1) + "] = " + to_string_g(c[i - 1]) +
                       ", expected C non-decreasing in gamma >= 0");
}

}  // namespace wovenform::common
