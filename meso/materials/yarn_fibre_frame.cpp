#include "meso/materials/yarn_fibre_frame.hpp"

#include <cmath>
#include <string>

namespace wovenform::meso {
namespace {
void require(bool ok, const char* name, double value, const char* expected) {
  if (!ok) throw common::InputError("yarn material", name, std::to_string(value), expected);
}
}  // namespace

void YarnParams::validate() const {
  require(E1 > 0, "E1", E1, "> 0 MPa");
  if (transverse == TransverseLaw::modes) {
    require(K_comp > 0, "K_comp", K_comp, "> 0 MPa");
    require(comp_exponent >= 0, "comp_exponent", comp_exponent, ">= 0");
    require(G12 > 0, "G12", G12, "> 0 MPa");
    require(G13 > 0, "G13", G13, "> 0 MPa");
    require(G23 > 0, "G23", G23, "> 0 MPa");
    require(E0_crush == 0, "E0_crush", E0_crush, "0 with the modes law (crushing law only)");
    require(nu12 == 0 && nu13 == 0 && nu23 == 0, "nu", nu12 + nu13 + nu23,
            "0 with the modes law (no Poisson coupling)");
    return;
  }
  require(E_eps > 0, "E_eps", E_eps, "> 0 MPa");
  require(E0_crush >= 0, "E0_crush", E0_crush, ">= 0 MPa");
  require(q >= 1, "q", q, ">= 1 (the crushing law must be differentiable in eps11)");
  require(r >= 1, "r", r, ">= 1");
  require(G12 > 0, "G12", G12, "> 0 MPa");
  require(G13 > 0, "G13", G13, "> 0 MPa");
  require(G23 > 0, "G23", G23, "> 0 MPa");
  require(std::abs(nu23) < 1, "nu23", nu23, "|nu23| < 1");
  require(nu12 * nu12 < E1 / E_eps, "nu12", nu12, "nu12^2 < E1/E_eps");
  require(nu13 * nu13 < E1 / E_eps, "nu13", nu13, "nu13^2 < E1/E_eps");
  // Positive definite normal block at the initial moduli.
  const double det = detail::det3<double>(detail::normal_stiffness<double>(*this, E_eps, E_eps));
  require(det > 0, "nu12/nu13/nu23", det, "a positive definite orthotropic stiffness");
}

YarnModuli yarn_tangent_moduli(const YarnParams& p, const Eigen::Matrix3d& e) {
  YarnModuli m;
  m.G = Eigen::Vector3d(p.G23, p.G13, p.G12);
  if (p.transverse == TransverseLaw::modes) {
    // d p / d eA of modes_stress: K, or K exp(-n eA) while compacted
    const double eA = e(1, 1) + e(2, 2);
    const double K =
        p.comp_exponent > 0 && eA < 0 ? p.K_comp * std::exp(-p.comp_exponent * eA) : p.K_comp;
    m.Cn << p.E1, 0, 0, 0, K + p.G23, K - p.G23, 0, K - p.G23, K + p.G23;
    return m;
  }
  m.Cn = detail::normal_stiffness<double>(p, detail::crushing_modulus<double>(p, e(0, 0), e(1, 1)),
                                          detail::crushing_modulus<double>(p, e(0, 0), e(2, 2)));
  return m;
}

double modes_energy(const YarnParams& p, const Eigen::Matrix3d& e) {
  const double eA = e(1, 1) + e(2, 2), n = p.comp_exponent;
  const double phi = n > 0 && eA < 0 ? p.K_comp * (eA / n + (std::exp(-n * eA) - 1) / (n * n))
                                     : 0.5 * p.K_comp * eA * eA;
  const double d = e(1, 1) - e(2, 2);
  return 0.5 * p.E1 * e(0, 0) * e(0, 0) + phi + p.G23 * (0.5 * d * d + 2 * e(1, 2) * e(1, 2)) +
         2 * p.G12 * e(0, 1) * e(0, 1) + 2 * p.G13 * e(0, 2) * e(0, 2);
}

TransverseLaw transverse_law_from_string(const std::string& name) {
  if (name == "crushing") return TransverseLaw::crushing;
  if (name == "modes") return TransverseLaw::modes;
  throw common::InputError("yarn material", "transverse_law", "\"" + name + "\"",
                           "\"crushing\" (paper eq. 3.1) or \"modes\"");
}

std::string to_string(TransverseLaw law) {
  return law == TransverseLaw::modes ? "modes" : "crushing";
}

YarnFrame yarn_frame_from_string(const std::string& name) {
  if (name == "fibre") return YarnFrame::fibre;
  if (name == "green_naghdi") return YarnFrame::green_naghdi;
  if (name == "jaumann") return YarnFrame::jaumann;
  throw common::InputError("yarn material", "frame", "\"" + name + "\"",
                           "one of \"fibre\", \"green_naghdi\", \"jaumann\"");
}

std::string to_string(YarnFrame frame) {
  switch (frame) {
    case YarnFrame::fibre: return "fibre";
    case YarnFrame::green_naghdi: return "green_naghdi";
    case YarnFrame::jaumann: return "jaumann";
  }
  return "?";
}

}  // namespace wovenform::meso
