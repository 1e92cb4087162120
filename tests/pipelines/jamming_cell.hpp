#pragma once
/// The plain cell with the paper's crushing law, a fixed stiff contact penalty, the drive at a
/// fixed rate and no settling step: its shear jams at 10-15 deg (the faceted surfaces cost
/// pressures far above the yarn's transverse modulus). The failure and flag paths are tested on
/// it.
#include <nlohmann/json.hpp>

namespace wovenform::test {

/// Edits a weave document (the shipped plain_glass.json) into the jamming cell.
inline void make_jamming_cell(nlohmann::json& j) {
  j["material"] = {{"E1_MPa", 3.5e4}, {"transverse_law", "crushing"},
                   {"E_eps_MPa", 10}, {"E0_crush_MPa", 3.5e4},
                   {"q", 1},          {"r", 2},
                   {"G_MPa", 5},      {"nu", 0}};
  j.erase("element");
  j["contact"] = {{"friction", 0.2}, {"penalty_N_mm3", 1e4}, {"stiffening_depth_thickness", 0}};
  j["virtual_tests"]["explicit_adaptive_rate"] = false;
  j["virtual_tests"]["shear_pretension_N_mm"] = 0;
}

}  // namespace wovenform::test
