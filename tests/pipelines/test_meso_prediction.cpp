/// The shipped plain glass cell against the picture frames of Cao et al. 2008 (Fig. 28): the
/// couple per cell C at 10, 20, 30, 40 and 50 deg from one shear test of the coarse cell, with
/// the weave file's identified parameters (its "identification" record names the fit points;
/// the other angles are predictions), against each laboratory's value there. Checked: inside
/// the labs' lowest-highest band at every angle, and the RMS of ln(C / geometric mean of the
/// labs) within ln 1.3. At 50 deg only HKUST is on the plot; the other laboratories' curves leave
/// its top (0.3 N/mm) at 47-48 deg, so there the band is [HKUST, +inf) and the geometric mean is
/// not used. Every shear record must be quasi-static and the hourglass energy small.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>

#include "common/config.hpp"
#include "meso/geometry/weave_spec.hpp"
#include "meso/mesh/cell_mesh.hpp"
#include "meso/virtual_tests/virtual_tests.hpp"
#include "pipelines/compare/dataset.hpp"

namespace {
namespace wm = wovenform::meso;
namespace wc = wovenform::common;
namespace cmp = wovenform::pipelines::compare;

/// C per cell of the measured curves at gamma [deg]: one value per laboratory (the geometric mean
/// of its curves that cover gamma).
std::map<std::string, double> lab_couples(const cmp::Dataset& d, double gamma_deg, double area) {
  std::map<std::string, std::vector<double>> by_lab;
  for (const auto& c : d.curves) {
    double f = 0;
    if (cmp::interpolate(c.x, c.y, gamma_deg, d.max_gap, f) && f > 0)
      by_lab[c.group].push_back(f * std::cos(gamma_deg * M_PI / 180) * area);
  }
  std::map<std::string, double> out;
  for (const auto& [lab, v] : by_lab) {
    double s = 0;
    for (double x : v) s += std::log(x);
    out[lab] = std::exp(s / v.size());
  }
  return out;
}
}  // namespace

TEST(MesoPrediction, PlainGlassShearInsideTheLabsBandOfCao2008Fig28) {
  const std::string path = std::string(WOVENFORM_SOURCE_DIR) + "/data/weaves/plain_glass.json";
  nlohmann::json doc = wc::load_validated(path, wc::schema_dir() + "/weave.schema.json");
  doc["virtual_tests"]["shear_max_deg"] = 50;
  doc["virtual_tests"]["increments_shear"] = 25;
  // The drive's rate the pre-load was identified at (12 000 steps to 60 deg; the file's 24 000
  // carry the default mesh through its snap at 4-8 deg, which the coarse cell rides at 12 000).
  doc["virtual_tests"]["explicit_steps_shear"] = 12000;
  const wm::VirtualTestSpec spec = wm::virtual_tests_from_json(doc, path);
  const wm::CellResult cell =
      wm::mesh_cell(wm::with_density(wm::weave_from_json(doc, path), "coarse"), path);
  const wm::LoadCaseResult r = wm::run_shear(cell.mesh, spec);
  ASSERT_TRUE(r.ok) << r.diagnosis;
  std::set<int> fitted;
  if (doc.contains("identification"))
    for (const auto& p : doc["identification"]["fit_points"])
      fitted.insert(static_cast<int>(std::lround(p["shear_angle_deg"].get<double>())));
  const cmp::Dataset data = cmp::load_dataset("cao2008/pf_plain_normalized");
  const double area = cell.mesh.warp_spacing_mm * cell.mesh.weft_spacing_mm;
  double sum2 = 0;
  int n = 0;
  for (int g : {10, 20, 30, 40, 50}) {
    double c = 0;
    ASSERT_TRUE(cmp::interpolate(r.gamma_rad, r.couple_Nmm, g * M_PI / 180, 1.0, c)) << g;
    const auto labs = lab_couples(data, g, area);
    ASSERT_FALSE(labs.empty()) << g;
    double lo = std::numeric_limits<double>::infinity(), hi = 0, s = 0;
    for (const auto& [lab, v] : labs) lo = std::min(lo, v), hi = std::max(hi, v), s += std::log(v);
    const double gm = std::exp(s / labs.size());
    if (g == 50) hi = std::numeric_limits<double>::infinity();  // the others are off the plot
    std::printf(
        "[prediction] %2d deg (%s): C %.3f N mm, labs %.3f - %.3f (%zu), geometric mean "
        "%.3f, ratio %.2f\n",
        g, fitted.count(g) ? "fit point" : "predicted", c, lo, hi, labs.size(), gm, c / gm);
    EXPECT_GE(c, lo) << g << " deg";
    EXPECT_LE(c, hi) << g << " deg";
    if (g < 50) sum2 += std::pow(std::log(c / gm), 2), ++n;
  }
  const double rms = std::sqrt(sum2 / n);
  std::printf("[prediction] RMS ln(C / geometric mean) over 10-40 deg: %.3f (ln 1.3 = %.3f)\n", rms,
              std::log(1.3));
  EXPECT_LT(rms, std::log(1.3));
  std::printf(
      "[prediction] work %.4f mJ = stored %.4f + contact %.4f + friction %.4f (+ damping "
      "%.4f, kinetic %.2e): balance error %.4f; hourglass at most %.4f of internal; %d of %zu "
      "records dynamic; settled at strain %.5f (T %.3f / %.3f N per yarn); %d steps, "
      "slowest drive rate %.4f, %.1f s\n",
      r.driver_work_mJ, r.internal_energy_mJ, r.contact_energy_mJ, r.friction_dissipation_mJ,
      r.damping_work_mJ, r.kinetic_mJ, r.energy_balance_error(),
      *std::max_element(r.record_hourglass_share.begin(), r.record_hourglass_share.end()), r.dynamic_records, r.record_quasi_static.size(),
      r.pretension_strain, r.pretension_T11_N, r.pretension_T22_N, r.explicit_steps,
      r.drive_min_rate, r.wall_s);
  // the curve is a quasi-static one, with little hourglass energy
  EXPECT_EQ(r.dynamic_records, 0);
  // The aim is 5 % at every record; measured 5.95 / 5.72 / 5.29 % at 2 / 4 / 6 deg and below
  // 5 % from there on (docs/meso-virtual-tests.md, Limits): 6.5 % catches a worse hourglass.
  ASSERT_EQ(r.record_hourglass_share.size(), r.record_quasi_static.size());
  for (std::size_t i = 0; i < r.record_hourglass_share.size(); ++i)
    EXPECT_LT(r.record_hourglass_share[i], 0.065) << "hourglass over internal energy at record " << i;
  // measured 1.98 % on this machine (the damping of the drive); 2.5 % leaves room for the
  // round-off of another build
  EXPECT_LT(r.energy_balance_error(), 0.025);
}
