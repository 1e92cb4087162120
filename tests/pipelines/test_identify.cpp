// `wovenform identify`: the fit on an analytic model C(gamma) = a tan(gamma)^b (recovers a and b
// from their own curve), the targets from laboratory curves (geometric means), a failing model
// (penalty, or exit 3 on the first evaluation), bad command lines (exit 2 naming the file and
// the option) and a short real run on the coarse plain cell.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "common/config.hpp"
#include "common/csv.hpp"
#include "common/errors.hpp"
#include "pipelines/compare/dataset.hpp"
#include "pipelines/identify/identify.hpp"
#include "jamming_cell.hpp"

namespace {
namespace fs = std::filesystem;
namespace wp = wovenform::pipelines;

/// A scratch directory of the running test's own.
std::string tmp_dir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path d =
      fs::temp_directory_path() / ("wovenform_test_identify_" + name + "_" +
                                   (info ? info->name() : "x") + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

/// Runs the binary with `args`; stdout discarded, stderr returned in err_text.
int run(const std::string& args, std::string& err_text) {
  const std::string err = tmp_dir("err") + "/stderr.txt";
  const int s = std::system(
      (std::string(WOVENFORM_BINARY) + " --quiet --threads 1 " + args + " >/dev/null 2>" + err)
          .c_str());
  std::ifstream in(err);
  std::stringstream ss;
  ss << in.rdbuf();
  err_text = ss.str();
  return WIFEXITED(s) ? WEXITSTATUS(s) : -1;
}

const std::string plain_glass = std::string(WOVENFORM_SOURCE_DIR) + "/data/weaves/plain_glass.json";

/// C(gamma) = a tan(gamma)^b [N mm], recorded every degree from 0 to 60.
wp::ModelCurve power_tan(double a, double b) {
  wp::ModelCurve c;
  for (int d = 0; d <= 60; ++d) {
    const double g = d * M_PI / 180;
    c.gamma_rad.push_back(g);
    c.couple_Nmm.push_back(a * std::pow(std::tan(g), b));
  }
  return c;
}

std::vector<wp::FitTarget> targets_of(const wp::ModelCurve& c, const std::vector<double>& deg) {
  std::vector<wp::FitTarget> t;
  for (const double d : deg) {
    wp::FitTarget x;
    x.gamma_deg = d;
    x.couple_Nmm = c.couple_Nmm[static_cast<std::size_t>(d)];
    t.push_back(x);
  }
  return t;
}

wp::FitParameter parameter(const std::string& name, double x0, double lo, double hi) {
  wp::FitParameter p;
  p.name = name;
  p.pointer = "/material/" + name;
  p.initial = x0;
  p.lower = lo;
  p.upper = hi;
  p.log_scale = lo > 0;
  return p;
}
}  // namespace

TEST(IdentifyFit, RecoversTheParametersOfAnAnalyticCurve) {
  const double a = 2.0, b = 1.5;  // N mm, -
  const auto targets = targets_of(power_tan(a, b), {10, 20, 30, 40, 50});
  const std::vector<wp::FitParameter> params = {parameter("a", 1.0, 0.1, 10),
                                                parameter("b", 1.0, 0.3, 4)};
  int calls = 0;
  wp::FitOptions o;
  o.max_evals = 200;
  o.on_evaluation = [&](const wp::Evaluation&) { ++calls; };
  const wp::FitResult r = wp::fit_parameters(
      params, targets, [](const std::vector<double>& x) { return power_tan(x[0], x[1]); }, o);
  ASSERT_EQ(r.values.size(), 2u);
  EXPECT_NEAR(r.values[0] / a, 1.0, 0.02) << r.stop_reason;
  EXPECT_NEAR(r.values[1] / b, 1.0, 0.02) << r.stop_reason;
  EXPECT_LT(r.error, 0.01);
  EXPECT_EQ(calls, static_cast<int>(r.evaluations.size()));
  EXPECT_LE(r.evaluations.size(), 200u);
  // The first evaluation is the start as given.
  EXPECT_EQ(r.evaluations.front().values, (std::vector<double>{1.0, 1.0}));
  EXPECT_GT(r.evaluations.front().error, 0.1);
}

/// C(gamma) = p tan(gamma)^0.8 (1 + k tan(gamma)^3) [N mm]: a pre-load p that scales the
/// whole curve and a stiffening k felt mostly at large angles, as the meso cell's pre-load and
/// compaction modulus are; every 0.5 deg from 0 to 60.
wp::ModelCurve preload_stiffening(double p, double k) {
  wp::ModelCurve c;
  for (int i = 0; i <= 120; ++i) {
    const double t = std::tan(i * 0.5 * M_PI / 180);
    c.gamma_rad.push_back(i * 0.5 * M_PI / 180);
    c.couple_Nmm.push_back(p * std::pow(t, 0.8) * (1 + k * t * t * t));
  }
  return c;
}

TEST(IdentifyFit, CrossesALongValleyOfTwoCorrelatedParameters) {
  // Start 0.5x / 2x away, as the recovery study on the meso cell; four points 10-40 deg. The
  // RMS objective's cone about the zero residual stopped BOBYQA in this valley (k 8.7 % off after
  // 21 evaluations); on the mean square it reaches it (5e-5 after 29), Levenberg-Marquardt on
  // the residuals in 15.
  const double p = 0.95, k = 0.1;
  std::vector<wp::FitTarget> targets;
  const wp::ModelCurve truth = preload_stiffening(p, k);
  for (const double d : {10.0, 20.0, 30.0, 40.0}) {
    wp::FitTarget x;
    x.gamma_deg = d;
    x.couple_Nmm = truth.couple_Nmm[static_cast<std::size_t>(2 * d)];
    targets.push_back(x);
  }
  const std::vector<wp::FitParameter> params = {parameter("p", 0.5 * p, 0.2, 3),
                                                parameter("k", 2 * k, 0.03, 0.3)};
  for (const auto method : {wp::FitMethod::bobyqa, wp::FitMethod::levenberg_marquardt}) {
    wp::FitOptions o;
    o.method = method;
    o.max_evals = 40;
    const wp::FitResult r = wp::fit_parameters(
        params, targets,
        [](const std::vector<double>& x) { return preload_stiffening(x[0], x[1]); }, o);
    EXPECT_NEAR(r.values[0] / p, 1.0, 0.005) << to_string(method) << " " << r.stop_reason;
    EXPECT_NEAR(r.values[1] / k, 1.0, 0.005) << to_string(method) << " " << r.stop_reason;
  }
}

TEST(IdentifyFit, AFailedModelGetsThePenaltyUnlessItIsTheFirst) {
  const auto targets = targets_of(power_tan(2.0, 1.5), {20, 40});
  const std::vector<wp::FitParameter> params = {parameter("a", 1.0, 0.1, 10)};
  auto model = [](const std::vector<double>& x) {
    wp::ModelCurve c = power_tan(x[0], 1.5);
    if (x[0] > 3) {  // jammed at 15 deg, before the first point
      c.ok = false, c.diagnosis = "jammed";
      c.gamma_rad.resize(16), c.couple_Nmm.resize(16);
    }
    return c;
  };
  wp::FitOptions o;
  o.method = wp::FitMethod::bobyqa;
  o.max_evals = 30;
  const wp::FitResult r = wp::fit_parameters(params, targets, model, o);
  int failed = 0;
  for (const auto& e : r.evaluations)
    if (!e.ok) {
      ++failed;
      EXPECT_EQ(e.error, o.failure_error);
      EXPECT_EQ(e.diagnosis, "jammed");
    }
  EXPECT_GT(failed, 0);  // BOBYQA's first step from the middle of [0.1, 10] in ln a: a = 10^0.5 > 3
  EXPECT_NEAR(r.values[0], 2.0, 0.04);

  // Started where the model fails: a numerical error with the model's diagnosis.
  const std::vector<wp::FitParameter> bad = {parameter("a", 5.0, 0.1, 10)};
  try {
    wp::fit_parameters(bad, targets, model, o);
    ADD_FAILURE() << "no NumericalError";
  } catch (const wovenform::common::NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("jammed"), std::string::npos) << e.what();
  }
}

/// Levenberg-Marquardt: a forward difference that lands where the model fails is taken on the
/// other side, with the penalty recorded, and the fit goes on.
TEST(IdentifyFit, ADifferenceWhereTheModelFailsIsTakenOnTheOtherSide) {
  const auto targets = targets_of(power_tan(2.0, 1.5), {20, 40});
  const std::vector<wp::FitParameter> params = {parameter("a", 1.0, 0.1, 10)};
  auto model = [](const std::vector<double>& x) {
    wp::ModelCurve c = power_tan(x[0], 1.5);
    if (x[0] > 1.05 && x[0] < 1.15) {  // a + 10 % from 1: jammed at 15 deg
      c.ok = false, c.diagnosis = "jammed";
      c.gamma_rad.resize(16), c.couple_Nmm.resize(16);
    }
    return c;
  };
  wp::FitOptions o;
  o.max_evals = 30;
  const wp::FitResult r = wp::fit_parameters(params, targets, model, o);
  ASSERT_GE(r.evaluations.size(), 3u);
  EXPECT_FALSE(r.evaluations[1].ok);
  EXPECT_EQ(r.evaluations[1].error, o.failure_error);
  EXPECT_NEAR(r.evaluations[2].values[0], std::exp(-0.1), 1e-12);  // the other side, in ln a
  EXPECT_NEAR(r.values[0], 2.0, 0.01) << r.stop_reason;
}

/// C(gamma) = p tan(gamma)^0.8 (1 + k tan(gamma)^1.5) [N mm], every 0.5 deg: with k = 0.3,
/// d ln C / d ln k = 0.02 / 0.06 / 0.12 / 0.19 at 10 / 20 / 30 / 40 deg, as the meso cell's
/// compaction modulus (0.13 / 0.17 / 0.25 / 0.25) beside its pre-load (0.4-0.5).
wp::ModelCurve preload_hardening(double p, double k) {
  wp::ModelCurve c = preload_stiffening(p, 0);
  for (std::size_t i = 0; i < c.gamma_rad.size(); ++i)
    c.couple_Nmm[i] *= 1 + k * std::pow(std::tan(c.gamma_rad[i]), 1.5);
  return c;
}

/// Levenberg-Marquardt through a model that scatters by +-0.3 % (deterministic in the
/// parameters, as the meso cell's contact events are): a correlated pair within 2 %, and its
/// sensitivity says how correlated they are.
TEST(IdentifyFit, LeastSquaresSeeThroughAModelThatScatters) {
  const double p = 0.95, k = 0.3;
  const wp::ModelCurve truth = preload_hardening(p, k);
  std::vector<wp::FitTarget> targets;
  for (const double d : {10.0, 20.0, 30.0, 40.0}) {
    wp::FitTarget x;
    x.gamma_deg = d;
    x.couple_Nmm = truth.couple_Nmm[static_cast<std::size_t>(2 * d)];
    targets.push_back(x);
  }
  auto model = [](const std::vector<double>& x) {
    wp::ModelCurve c = preload_hardening(x[0], x[1]);
    const double s = std::sin(1e4 * x[0] + 3e4 * x[1]);  // a pseudo-random sign per point
    for (std::size_t i = 0; i < c.couple_Nmm.size(); ++i)
      c.couple_Nmm[i] *= 1 + 0.003 * std::sin(7.0 * static_cast<double>(i) + 1e3 * s);
    return c;
  };
  const std::vector<wp::FitParameter> params = {parameter("p", 0.5 * p, 0.2, 3),
                                                parameter("k", 2 * k, 0.09, 0.9)};
  wp::FitOptions o;
  o.max_evals = 30;
  const wp::FitResult r = wp::fit_parameters(params, targets, model, o);
  ASSERT_EQ(r.scatter_per_scatter.size(), 2u);
  ASSERT_EQ(r.elasticity.size(), 4u);
  // d ln C / d ln p = 1 at every point; d ln C / d ln k = k t^1.5 / (1 + k t^1.5): 0.02 at 10
  // deg, 0.19 at 40 (the differences see the scatter: 0.003 sqrt 2 / 0.1 = 0.04)
  EXPECT_NEAR(r.elasticity[0][0], 1.0, 0.1);
  EXPECT_LT(std::abs(r.elasticity[0][1]), 0.1);
  EXPECT_NEAR(r.elasticity[3][1], 0.19, 0.1);
  // The errors within three times what the sensitivity says a 0.3 % scatter gives (p 0.2 %,
  // k 2.0 % here, against 1 % and 8 % per % of scatter), and the pair correlated.
  EXPECT_LT(std::abs(std::log(r.values[0] / p)), 3 * 0.003 * r.scatter_per_scatter[0]);
  EXPECT_LT(std::abs(std::log(r.values[1] / k)), 3 * 0.003 * r.scatter_per_scatter[1]);
  EXPECT_GT(std::abs(r.correlation[0][1]), 0.5);
  EXPECT_LE(r.evaluations.size(), 30u);
}

/// Levenberg-Marquardt: a parameter that the data push beyond its bound is held there, its
/// difference not taken again, while the other one is fitted.
TEST(IdentifyFit, AParameterHeldAtItsBoundCostsNoMoreEvaluations) {
  const auto targets = targets_of(power_tan(2.0, 1.5), {10, 20, 30, 40, 50});
  const std::vector<wp::FitParameter> params = {parameter("a", 1.0, 0.1, 1.5),
                                                parameter("b", 1.0, 0.3, 4)};
  wp::FitOptions o;
  o.max_evals = 60;
  const wp::FitResult r = wp::fit_parameters(
      params, targets, [](const std::vector<double>& x) { return power_tan(x[0], x[1]); }, o);
  EXPECT_DOUBLE_EQ(r.values[0], 1.5) << r.stop_reason;
  std::size_t first = 0;  // the first evaluation at the bound
  while (first < r.evaluations.size() && r.evaluations[first].values[0] != 1.5) ++first;
  ASSERT_LT(first, r.evaluations.size());
  int off_bound = 0;
  for (std::size_t k = first + 1; k < r.evaluations.size(); ++k)
    off_bound += r.evaluations[k].values[0] != 1.5;
  EXPECT_LE(off_bound, 1) << r.evaluations.size() << " evaluations, " << r.stop_reason;
  EXPECT_LT(r.evaluations.size(), 30u) << r.stop_reason;
}

/// A batch model (what the MPI ranks provide) gets each Jacobian's differences at once, and the
/// fit is the one of the model called point by point, evaluation for evaluation.
TEST(IdentifyFit, ABatchModelGivesTheFitOfTheModelOneByOne) {
  const auto targets = targets_of(power_tan(2.0, 1.5), {10, 20, 30, 40});
  const std::vector<wp::FitParameter> params = {parameter("a", 1.0, 0.1, 10),
                                                parameter("b", 1.0, 0.3, 4)};
  auto model = [](const std::vector<double>& x) { return power_tan(x[0], x[1]); };
  wp::FitOptions o;
  o.max_evals = 40;
  const wp::FitResult one = wp::fit_parameters(params, targets, model, o);
  int batches = 0;
  o.batch_model = [&](const std::vector<std::vector<double>>& points) {
    ++batches;
    EXPECT_EQ(points.size(), 2u);
    std::vector<std::pair<wp::ModelCurve, double>> out;
    for (const auto& p : points) out.emplace_back(model(p), 0.5);
    return out;
  };
  const wp::FitResult batched = wp::fit_parameters(params, targets, model, o);
  EXPECT_GT(batches, 2);
  ASSERT_EQ(one.evaluations.size(), batched.evaluations.size());
  for (std::size_t k = 0; k < one.evaluations.size(); ++k) {
    EXPECT_EQ(one.evaluations[k].values, batched.evaluations[k].values) << k;
    EXPECT_EQ(one.evaluations[k].error, batched.evaluations[k].error) << k;
  }
  EXPECT_EQ(one.values, batched.values);
}

/// A model that stops past the last fit point (a ramp to well beyond it, as on a fine cell) is
/// used up to there, and says where and why it stopped.
TEST(IdentifyFit, AModelThatStopsPastThePointsIsUsedUpToThem) {
  const auto targets = targets_of(power_tan(2.0, 1.5), {20, 40});
  const std::vector<wp::FitParameter> params = {parameter("a", 1.0, 0.1, 10)};
  auto model = [](const std::vector<double>& x) {
    wp::ModelCurve c = power_tan(x[0], 1.5);
    c.ok = false, c.diagnosis = "ramp budget";
    c.gamma_rad.resize(44), c.couple_Nmm.resize(44);  // to 43 deg
    return c;
  };
  wp::FitOptions o;
  o.max_evals = 30;
  const wp::FitResult r = wp::fit_parameters(params, targets, model, o);
  for (const auto& e : r.evaluations) {
    EXPECT_TRUE(e.ok);
    EXPECT_EQ(e.stopped_past_points, "stopped at 43 deg: ramp budget");
  }
  EXPECT_NEAR(r.values[0], 2.0, 0.04);
}

TEST(IdentifyTargets, GeometricMeanOverTheLaboratoriesOfTheirCurves) {
  const std::string d = tmp_dir("targets");
  const std::string csv = d + "/curves.csv";
  {
    // Straight lines through 0, sampled every 2 deg to 40 deg (the dataset bridges gaps <= 3 deg).
    std::ofstream f(csv);
    f << "legend_label,group,shear_angle_deg,value,unit\n";
    const std::vector<std::pair<std::string, double>> curves = {
        {"A 1,A", 0.2}, {"A 2,A", 0.8}, {"B,B", 0.1}, {"C,C", -0.1}};  // F_norm at 40 deg
    for (const auto& [label, f40] : curves)
      for (int a = 0; a <= 40; a += 2) f << label << ',' << a << ',' << f40 * a / 40 << ",N/mm\n";
  }
  // At 20 deg: A 0.1 and 0.4, B 0.05, C negative (not used).
  const auto data = wp::compare::load_dataset(csv);
  const auto t = wp::fit_targets(data, {20}, 5.0, 4.0);
  ASSERT_EQ(t.size(), 1u);
  ASSERT_EQ(t[0].labs.size(), 2u);
  EXPECT_NEAR(t[0].lab_f_norm_N_mm[0], 0.2, 1e-12);  // sqrt(0.1 x 0.4)
  EXPECT_EQ(t[0].lab_curves[0], 2);
  EXPECT_NEAR(t[0].f_norm_N_mm, 0.1, 1e-12);  // sqrt(0.2 x 0.05)
  EXPECT_EQ(t[0].curves_skipped_non_positive, 1);
  EXPECT_NEAR(t[0].couple_Nmm, 0.1 * std::cos(20 * M_PI / 180) * 20, 1e-12);
  // Past every curve: bad input naming the dataset and the point.
  try {
    wp::fit_targets(data, {20, 45}, 5.0, 4.0);
    ADD_FAILURE() << "no InputError";
  } catch (const wovenform::common::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(csv), std::string::npos) << m;
    EXPECT_NE(m.find("45 deg"), std::string::npos) << m;
  }
}

TEST(IdentifyCommand, UnknownParameterIsBadInput) {
  const std::string d = tmp_dir("name");
  std::string err;
  EXPECT_EQ(run("identify " + plain_glass +
                    " --data cao2008/pf_plain_normalized --fit G_MPa,Gx -o " + d + "/out",
                err),
            2);
  EXPECT_NE(err.find("plain_glass.json"), std::string::npos) << err;
  EXPECT_NE(err.find("--fit: \"Gx\" is not a key of /material or /contact"), std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(d + "/out"));
  // Neither a key of another object.
  EXPECT_EQ(
      run("identify " + plain_glass +
              " --data cao2008/pf_plain_normalized --fit mesh/elements_width -o " + d + "/out",
          err),
      2);
  EXPECT_NE(err.find("/mesh"), std::string::npos) << err;
}

TEST(IdentifyCommand, InvertedBoundsAreBadInput) {
  const std::string d = tmp_dir("bounds");
  std::string err;
  EXPECT_EQ(run("identify " + plain_glass +
                    " --data cao2008/pf_plain_normalized --fit G_MPa,friction --bounds "
                    "10:0.1,0.05:1 -o " +
                    d + "/out",
                err),
            2);
  EXPECT_NE(err.find("plain_glass.json"), std::string::npos) << err;
  EXPECT_NE(err.find("--bounds: 10:0.1 for /material/G_MPa"), std::string::npos) << err;
  // Bounds that exclude the weave's value (G_MPa 0.1) are bad input too.
  EXPECT_EQ(
      run("identify " + plain_glass +
              " --data cao2008/pf_plain_normalized --fit G_MPa --bounds 10:20 -o " + d + "/out",
          err),
      2);
  EXPECT_NE(err.find("excludes its value 0.1"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(d + "/out"));
}

TEST(IdentifyCommand, PointOutsideEveryCurveIsBadInput) {
  const std::string d = tmp_dir("point");
  std::string err;
  EXPECT_EQ(
      run("identify " + plain_glass +
              " --data cao2008/pf_plain_normalized --fit G_MPa --points 30,89 -o " + d + "/out",
          err),
      2);
  EXPECT_NE(err.find("cao2008/pf_plain_normalized"), std::string::npos) << err;
  EXPECT_NE(err.find("--points: 89 deg"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(d + "/out"));
  // A force-displacement dataset is not a shear curve.
  EXPECT_EQ(run("identify " + plain_glass +
                    " --data cao2008/be_plain_force_displacement --fit G_MPa -o " + d + "/out",
                err),
            2);
  EXPECT_NE(err.find("cao2008/be_plain_force_displacement"), std::string::npos) << err;
}

TEST(IdentifyCommand, FirstEvaluationThatFailsExits3) {
  // The plain cell with the paper's law, a fixed stiff penalty and the drive at a fixed rate, in
  // "stop" mode: the shear stops where the cell snaps (10-15 deg), before the fit point.
  const std::string d = tmp_dir("fail");
  nlohmann::json w;
  {
    std::ifstream in(plain_glass);
    w = nlohmann::json::parse(in);
  }
  wovenform::test::make_jamming_cell(w);
  const std::string jamming = d + "/jamming.json";
  std::ofstream(jamming) << w.dump(1);
  std::string err;
  ASSERT_EQ(
      run("identify " + jamming +
              " --data cao2008/pf_plain_normalized --fit friction --points 20 --density coarse"
              " --shear-steps 1000 --max-evals 3 -o " +
              d + "/out",
          err),
      3)
      << err;
  EXPECT_NE(err.find("first evaluation failed"), std::string::npos) << err;
  EXPECT_NE(err.find("explicit_shear_when_dynamic"), std::string::npos) << err;
  std::ifstream in(d + "/out/summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  EXPECT_EQ(s["status"], "failed");
  EXPECT_EQ(s["evaluations"], 1);
  // the weave the evaluations started from: identify's shear ramp in it, the defaults filled
  EXPECT_EQ(s["effective_input"]["virtual_tests"]["explicit_steps_shear"], 1000);
  EXPECT_TRUE(s["effective_input"]["virtual_tests"].contains("explicit_hold_fraction"));
  EXPECT_FALSE(fs::exists(d + "/out/identified_weave.json"));
}

TEST(IdentifyCommand, AParameterOnItsBoundIsSaid) {
  // At 4 deg the coarse cell's C is far from the labs' (0.24 N mm) and monotonic in the friction
  // over [0.2, 0.4]: the fit ends on a bound. Which one depends on the cell (the one-point
  // element's C was above and fell with the friction; the 2x2x2 points' C at the file's rate is
  // below and rises with it); what is checked is that the bound is said, and which.
  const std::string d = tmp_dir("bound");
  std::string err;
  ASSERT_EQ(run("identify " + plain_glass +
                    " --data cao2008/pf_plain_normalized --fit friction --bounds 0.2:0.4"
                    " --points 4 --density coarse --max-evals 3 -o " + d + "/out",
                err),
            0)
      << err;
  std::ifstream in(d + "/out/summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  const double f = s["identified"]["friction"].get<double>();
  ASSERT_TRUE(f == 0.2 || f == 0.4) << f;
  const std::string side = f == 0.2 ? "lower" : "upper";
  EXPECT_EQ(s["at_bound"]["friction"], side);
  const nlohmann::json v = nlohmann::json::parse(std::ifstream(d + "/out/identified_weave.json"));
  EXPECT_EQ(v["identification"]["parameters"][0]["at_bound"], side);
}

TEST(IdentifyCommand, ShortRunOnTheCoarsePlainCell) {
  // The shipped cell at the weave's loading rate: one fit point at 4 deg, so a ramp to 5 deg.
  const std::string d = tmp_dir("run");
  std::string err;
  ASSERT_EQ(run("identify " + plain_glass +
                    " --data cao2008/pf_plain_normalized --fit friction --points 4 --density coarse"
                    " --max-evals 3 -o " +
                    d + "/out",
                err),
            0)
      << err;
  const std::string out = d + "/out";
  ASSERT_TRUE(fs::exists(out + "/identified_weave.json"));
  ASSERT_TRUE(fs::exists(out + "/evaluations.csv"));
  ASSERT_TRUE(fs::exists(out + "/summary.json"));
  const nlohmann::json v = wovenform::common::load_validated(
      out + "/identified_weave.json", wovenform::common::schema_dir() + "/weave.schema.json");
  ASSERT_TRUE(v.contains("identification"));
  const auto& id = v["identification"];
  EXPECT_EQ(id["dataset"], "cao2008/pf_plain_normalized");
  EXPECT_EQ(id["evaluations"], 3);
  EXPECT_EQ(id["density"], "coarse");
  ASSERT_EQ(id["fit_points"].size(), 1u);
  EXPECT_GT(id["fit_points"][0]["target_C_Nmm"].get<double>(), 0.0);
  EXPECT_GT(id["fit_points"][0]["model_C_Nmm"].get<double>(), 0.0);
  EXPECT_EQ(v["contact"]["friction"], id["parameters"][0]["identified"]);
  const auto csv = wovenform::common::read_csv(out + "/evaluations.csv");
  EXPECT_EQ(csv.rows.size(), 3u);
  EXPECT_EQ(csv.columns, (std::vector<std::string>{"evaluation", "friction", "error",
                                                   "C_Nmm_at_4deg", "wall_s"}));
  std::ifstream in(out + "/summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  EXPECT_EQ(s["status"], "ok");
  EXPECT_EQ(s["evaluations"], 3);
  EXPECT_TRUE(s["identified"].contains("friction"));
  // The best of the three is reported.
  double best = 1e300;
  for (const auto& row : csv.rows) best = std::min(best, std::stod(row[2]));
  EXPECT_NEAR(s["error"].get<double>(), best, 1e-9 * std::max(1.0, best));
  EXPECT_EQ(s["drive"], "fixed");
  // The best evaluation's curve with its records' quasi-static and hourglass figures.
  const auto& bc = s["best_curve"];
  ASSERT_GE(bc["records"].size(), 2u);
  EXPECT_FALSE(bc["records"][0].contains("quasi_static"));  // the settled state at 0 deg
  double hg_max = 0;
  for (std::size_t i = 1; i < bc["records"].size(); ++i) {
    EXPECT_TRUE(bc["records"][i].contains("quasi_static"));
    EXPECT_GE(bc["records"][i]["hourglass_over_internal"].get<double>(), 0.0);
    hg_max = std::max(hg_max, bc["records"][i]["hourglass_over_internal"].get<double>());
  }
  EXPECT_LE(bc["records"].back()["shear_angle_deg"].get<double>(), 5.0 + 1e-9);
  // (0 with the default 2x2x2-point hexahedra: no hourglass control)
  EXPECT_EQ(bc["hourglass_over_internal_max"].get<double>(), hg_max);
}
