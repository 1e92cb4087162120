#include "macro/materials/woven_material.hpp"

#include <algorithm>

namespace wovenform::macro {

double WovenMaterial::max_tension_stiffness_N_per_mm() const {
  double k1, k2;
  if (tension_kind == TensionKind::linear) {
    k1 = linear.max_tangent_1();
    k2 = linear.max_tangent_2();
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
  return tension_kind == TensionKind::linear ? linear.t11(e1, e2) : table_tension().t11(e1, e2);
}
double WovenMaterial::tension_weft(double e1, double e2) const {
  return tension_kind == TensionKind::linear ? linear.t22(e1, e2) : table_tension().t22(e1, e2);
}

}  // namespace wovenform::macro
