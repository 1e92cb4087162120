#include "macro/materials/woven_material.hpp"

#include <algorithm>

namespace wovenform::macro {

double WovenMaterial::max_tension_stiffness_N_per_mm() const {
  double k1, k2;
  if (tension_kind == TensionKind::linear) {
    k1 = linear.max_tangent_1();
    k2 = linear.max_tangent_2();
  } else if (tension_kind == TensionKind::potential) {
    k1 = potential->max_row_tangent_1();
    k2 = potential->max_row_tangent_2();
  } else {
    const auto t = table_tension();
    k1 = t.max_tangent_1();
    k2 = t.max_tangent_2();
  }
  return std::max(k1 / warp_spacing_mm, k2 / weft_spacing_mm);
}

double WovenMaterial::shear_couple(double g) const {
  return shear_kind == ShearKind::polynomial ? polynomial(g) : table_shear()(g);
}
double WovenMaterial::tension_warp(double e1, double e2) const {
  switch (tension_kind) {
    case TensionKind::linear: return linear.t11(e1, e2);
    case TensionKind::table: return table_tension().t11(e1, e2);
    case TensionKind::potential: return potential->tensions(e1, e2).t11;
  }
  return 0;
}
double WovenMaterial::tension_weft(double e1, double e2) const {
  switch (tension_kind) {
    case TensionKind::linear: return linear.t22(e1, e2);
    case TensionKind::table: return table_tension().t22(e1, e2);
    case TensionKind::potential: return potential->tensions(e1, e2).t22;
  }
  return 0;
}

void WovenMaterial::use_tension_potential(const std::string& what) {
  potential = std::make_shared<const common::TensionPotential>(tables.t11_N, tables.t22_N, warp_spacing_mm,
                                                               weft_spacing_mm, what);
  tension_kind = TensionKind::potential;
}

}  // namespace wovenform::macro
