#include "pipelines/identify/identify.hpp"

#include <omp.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <nlopt.hpp>
#include <sstream>

#include "common/atomic_file.hpp"
#include "common/config.hpp"
#include "common/csv.hpp"
#include "common/directory_lock.hpp"
#include "common/errors.hpp"
#include "common/mpi_ranks.hpp"
#include "common/stopwatch.hpp"
#include "common/table1d.hpp"
#include "common/work_sharing.hpp"
#include "meso/geometry/weave_spec.hpp"
#include "meso/mesh/cell_mesh.hpp"
#include "meso/virtual_tests/load_case_record.hpp"
#include "meso/virtual_tests/virtual_tests.hpp"

namespace wovenform::pipelines {
namespace {

using common::to_string_g;
using json = nlohmann::json;

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
/// Largest shear_max_deg of the weave schema [deg].
constexpr double shear_limit_deg = 75;
/// A model couple <= 0 counts as this fraction of the target.
constexpr double couple_floor = 1e-3;

std::string now_iso() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

std::string fmt(double v, int digits = 4) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

/// A schema node with a "#/..." $ref followed (the weave schema refers to definitions).
const json& resolve_ref(const json& root, const json& node) {
  if (!node.is_object() || !node.contains("$ref")) return node;
  const std::string ref = node["$ref"];
  if (ref.rfind("#", 0) != 0) throw std::logic_error("weave schema: $ref " + ref + " is not local");
  return resolve_ref(root, root.at(json::json_pointer(ref.substr(1))));
}

/// Properties of the schema's top-level object `object` ("material", "contact").
const json& schema_properties(const json& schema, const std::string& object) {
  static const json none = json::object();
  const json& props = schema.at("properties");
  if (!props.contains(object)) return none;
  const json& o = resolve_ref(schema, props[object]);
  return o.contains("properties") ? o["properties"] : none;
}

/// "LO:HI" -> the two numbers; false when malformed.
bool parse_bounds(const std::string& s, double& lo, double& hi) {
  const auto colon = s.find(':');
  if (colon == std::string::npos) return false;
  auto num = [](const std::string& t, double& v) {
    if (t.empty()) return false;
    char* end = nullptr;
    v = std::strtod(t.c_str(), &end);
    return end == t.c_str() + t.size() && std::isfinite(v);
  };
  return num(s.substr(0, colon), lo) && num(s.substr(colon + 1), hi);
}

double to_unit(const FitParameter& p, double x) {
  return p.log_scale ? std::log(x / p.lower) / std::log(p.upper / p.lower)
                     : (x - p.lower) / (p.upper - p.lower);
}
double from_unit(const FitParameter& p, double u) {
  u = std::clamp(u, 0.0, 1.0);
  return p.log_scale ? p.lower * std::pow(p.upper / p.lower, u) : p.lower + u * (p.upper - p.lower);
}

std::string result_name(nlopt::result r) {
  const char* s = nlopt_result_to_string(static_cast<nlopt_result>(r));
  return s ? s : "UNKNOWN";
}

std::string point_column(double deg) { return "C_Nmm_at_" + to_string_g(deg) + "deg"; }

}  // namespace

std::vector<FitTarget> fit_targets(const compare::Dataset& data,
                                   const std::vector<double>& points_deg, double warp_spacing_mm,
                                   double weft_spacing_mm) {
  const std::string where = data.name == data.file ? data.name : data.name + " (" + data.file + ")";
  if (data.quantity != compare::Quantity::normalized_shear_force ||
      !(data.test.empty() || data.test == "picture_frame" || data.test == "bias_extension"))
    throw common::InputError(
        where + ": --data: a dataset of " + data.y_quantity + " [" + data.y_unit + "] against " +
        data.x_column + (data.test.empty() ? "" : " (" + data.test + ")") +
        ", expected a normalized shear force [N/mm] against shear_angle_deg (picture_frame or "
        "bias_extension)");
  std::vector<FitTarget> out;
  for (const double deg : points_deg) {
    FitTarget t;
    t.gamma_deg = deg;
    std::vector<std::string> order;
    std::map<std::string, std::pair<double, int>> lab;  // sum of ln F, curves
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& c : data.curves) {
      lo = std::min(lo, c.x.front());
      hi = std::max(hi, c.x.back());
      double f = 0;
      if (!compare::interpolate(c.x, c.y, deg, data.max_gap, f)) continue;
      if (!(f > 0)) {
        ++t.curves_skipped_non_positive;
        continue;
      }
      if (!lab.count(c.group)) order.push_back(c.group);
      lab[c.group].first += std::log(f);
      lab[c.group].second += 1;
    }
    if (order.empty())
      throw common::InputError(
          where + ": --points: " + to_string_g(deg) + " deg is covered by no curve" +
          (t.curves_skipped_non_positive > 0
               ? " with a positive value (" + std::to_string(t.curves_skipped_non_positive) +
                     " give F_norm <= 0 there)"
               : " (the curves span " + to_string_g(lo) + " .. " + to_string_g(hi) +
                     " deg, gaps over " + to_string_g(data.max_gap) + " deg not bridged)") +
          "; expected fit points inside the measured range");
    double ln_sum = 0;
    for (const auto& g : order) {
      const double ln_f = lab[g].first / lab[g].second;
      t.labs.push_back(g);
      t.lab_f_norm_N_mm.push_back(std::exp(ln_f));
      t.lab_curves.push_back(lab[g].second);
      ln_sum += ln_f;
    }
    t.f_norm_N_mm = std::exp(ln_sum / static_cast<double>(order.size()));
    t.couple_Nmm = t.f_norm_N_mm * std::cos(deg * M_PI / 180) * warp_spacing_mm * weft_spacing_mm;
    out.push_back(std::move(t));
  }
  return out;
}

bool fit_error(const ModelCurve& curve, const std::vector<FitTarget>& targets, double& error,
               std::vector<double>& couple_Nmm, std::string& diagnosis) {
  couple_Nmm.assign(targets.size(), nan);
  double sum = 0;
  for (std::size_t k = 0; k < targets.size(); ++k) {
    double g = targets[k].gamma_deg * M_PI / 180;
    const auto& x = curve.gamma_rad;
    // The last record of a ramp to exactly this angle may miss it by round-off.
    if (!x.empty() && g > x.back() && g <= x.back() * (1 + 1e-9)) g = x.back();
    double c = 0;
    if (curve.gamma_rad.size() < 2 ||
        !compare::interpolate(x, curve.couple_Nmm, g, std::numeric_limits<double>::infinity(), c)) {
      diagnosis = "the model curve (" +
                  (x.empty() ? std::string("no records")
                             : to_string_g(x.front() * 180 / M_PI) + " .. " +
                                   to_string_g(x.back() * 180 / M_PI) + " deg") +
                  ") does not reach the fit point " + to_string_g(targets[k].gamma_deg) + " deg";
      return false;
    }
    couple_Nmm[k] = c;
    const double r =
        std::log(std::max(c, couple_floor * targets[k].couple_Nmm) / targets[k].couple_Nmm);
    sum += r * r;
  }
  error = std::sqrt(sum / static_cast<double>(targets.size()));
  return true;
}

namespace {
/// ln(C_model / C_target) at each point, a model couple <= 0 taken as couple_floor of the target.
Eigen::VectorXd log_ratios(const std::vector<double>& couple_Nmm,
                           const std::vector<FitTarget>& targets) {
  Eigen::VectorXd r(static_cast<Eigen::Index>(targets.size()));
  for (std::size_t k = 0; k < targets.size(); ++k)
    r[static_cast<Eigen::Index>(k)] = std::log(
        std::max(couple_Nmm[k], couple_floor * targets[k].couple_Nmm) / targets[k].couple_Nmm);
  return r;
}

/// One evaluation at the unit variables u: its error, and its residuals (ok) or none (failed);
/// with `given`, the model's curve computed elsewhere (a batch) in `given_wall_s`.
using UnitEvaluation =
    std::function<double(const std::vector<double>& u, Eigen::VectorXd& r, bool& ok,
                         const ModelCurve* given, double given_wall_s)>;
/// Several points at once (FitOptions::batch_model through the unit map): their curves and the
/// wall time of each; empty when there is no batch model.
using UnitBatch = std::function<std::vector<std::pair<ModelCurve, double>>(
    const std::vector<std::vector<double>>& u)>;

/// Levenberg-Marquardt on the residuals in the unit variables, within [0, 1] (a parameter at a
/// bound that the step would push out is held there). The Jacobian by forward differences of
/// step h (away from a bound; the other side when the model fails), recomputed after every
/// accepted step, except the column of a parameter that the last step held at its bound (kept:
/// its sign is checked again with the new residuals). Stops when the error is below ftol_rms,
/// when the step that would lower the sum of squares is below xtol in every variable, or at
/// max_evals. Keeps the last Jacobian and the evaluation it was taken at.
void levenberg_marquardt(std::vector<double> u, const std::vector<double>& h,
                         const std::vector<double>& xtol, const FitOptions& o,
                         const UnitEvaluation& evaluate, const UnitBatch& batch, FitResult& res,
                         Eigen::MatrixXd& jacobian) {
  const auto n = static_cast<Eigen::Index>(u.size());
  const int budget = std::max(o.max_evals, 1);
  auto used = [&] { return static_cast<int>(res.evaluations.size()); };
  Eigen::VectorXd r;
  bool ok = false;
  evaluate(u, r, ok, nullptr, 0);  // the first: throws when it fails
  const Eigen::Index m = r.size();
  double ss = r.squaredNorm(), lambda = 1e-3;
  int base = used();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m, n);
  std::vector<bool> at_bound(static_cast<std::size_t>(n), false);  // held by the last step
  res.stop_reason = "MAXEVAL_REACHED";
  while (used() < budget) {
    if (std::sqrt(ss / static_cast<double>(m)) < o.ftol_rms) {
      res.stop_reason = "FTOL_REACHED";
      return;
    }
    // The differences' points, computed at once when there is a batch model (MPI ranks).
    std::vector<Eigen::Index> cols;
    std::vector<std::vector<double>> points;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (at_bound[static_cast<std::size_t>(i)]) continue;
      if (used() + static_cast<int>(points.size()) >= budget) break;
      std::vector<double> ui = u;
      ui[i] += u[i] + h[i] <= 1 ? h[i] : -h[i];
      cols.push_back(i);
      points.push_back(std::move(ui));
    }
    std::vector<std::pair<ModelCurve, double>> computed;
    if (batch && points.size() > 1) computed = batch(points);
    for (std::size_t c = 0; c < cols.size(); ++c) {
      const Eigen::Index i = cols[c];
      if (used() >= budget) return;
      double step = points[c][i] - u[i];
      std::vector<double> ui = points[c];
      Eigen::VectorXd ri;
      bool oki = false;
      if (c < computed.size())
        evaluate(ui, ri, oki, &computed[c].first, computed[c].second);
      else
        evaluate(ui, ri, oki, nullptr, 0);
      if (!oki && u[i] - step >= 0 && u[i] - step <= 1 && used() < budget) {
        step = -step;
        ui[i] = u[i] + step;
        evaluate(ui, ri, oki, nullptr, 0);
      }
      J.col(i) = oki ? Eigen::VectorXd((ri - r) / step) : Eigen::VectorXd::Zero(m);
    }
    jacobian = J;
    res.jacobian_at = base;
    const Eigen::MatrixXd A = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    while (true) {
      if (used() >= budget) return;
      Eigen::MatrixXd M = A;
      Eigen::VectorXd rhs = -g;
      for (Eigen::Index i = 0; i < n; ++i) {
        M(i, i) += lambda * std::max(A(i, i), 1e-12);
        const bool bound = (u[i] <= 0 && g[i] > 0) || (u[i] >= 1 && g[i] < 0);
        at_bound[static_cast<std::size_t>(i)] = bound;
        if (bound || A(i, i) == 0) {
          M.row(i).setZero();
          M.col(i).setZero();
          M(i, i) = 1;
          rhs[i] = 0;
        }
      }
      const Eigen::VectorXd delta = M.ldlt().solve(rhs);
      std::vector<double> ut = u;
      bool moves = false;
      for (Eigen::Index i = 0; i < n; ++i) {
        ut[i] = std::clamp(u[i] + delta[i], 0.0, 1.0);
        moves = moves || std::abs(ut[i] - u[i]) >= xtol[i];
      }
      if (!moves) {
        res.stop_reason = "XTOL_REACHED";
        return;
      }
      Eigen::VectorXd rt;
      bool okt = false;
      evaluate(ut, rt, okt, nullptr, 0);
      if (okt && rt.squaredNorm() < ss) {
        u = ut, r = rt, ss = rt.squaredNorm(), base = used();
        lambda = std::max(0.3 * lambda, 1e-9);
        break;
      }
      lambda = std::max(10 * lambda, 1e-3);
    }
  }
}
}  // namespace

FitResult fit_parameters(const std::vector<FitParameter>& params,
                         const std::vector<FitTarget>& targets, const ShearModel& model,
                         const FitOptions& o) {
  const auto t0 = common::Clock::now();
  const unsigned n = static_cast<unsigned>(params.size());
  if (n == 0 || targets.empty()) throw std::invalid_argument("fit_parameters: nothing to fit");
  FitResult res;
  res.method = o.method;
  std::vector<double> u0(n), lb(n, 0.0), ub(n, 1.0), xtol(n), h(n), dlnx_du(n);
  for (unsigned i = 0; i < n; ++i) {
    const auto& p = params[i];
    u0[i] = std::clamp(to_unit(p, p.initial), 0.0, 1.0);
    // A relative change of the parameter, in the unit variable (for a linear parameter relative
    // to its initial value, or to the range when that is 0).
    const double scale = p.log_scale ? 1.0 / std::log(p.upper / p.lower)
                                     : (p.initial != 0 ? std::abs(p.initial) : p.upper - p.lower) /
                                           (p.upper - p.lower);
    xtol[i] = o.xtol_rel * scale;
    h[i] = std::min(o.fd_step_rel * scale, 0.5);
    dlnx_du[i] = 1 / scale;  // d ln x / du (linear: at the initial value)
  }
  auto values_of = [&](const std::vector<double>& u) {
    std::vector<double> v;
    for (unsigned i = 0; i < n; ++i)  // the start exactly as given, not through the unit map
      v.push_back(u[i] == u0[i] ? params[i].initial : from_unit(params[i], u[i]));
    return v;
  };
  auto evaluate = [&](const std::vector<double>& u, Eigen::VectorXd& r, bool& ok,
                      const ModelCurve* given, double given_wall_s) -> double {
    Evaluation e;
    e.index = static_cast<int>(res.evaluations.size()) + 1;
    e.values = values_of(u);
    const auto te = common::Clock::now();
    const ModelCurve curve = given ? *given : model(e.values);
    e.ok = curve.ok;
    e.diagnosis = curve.diagnosis;
    if (curve.ok) {
      e.ok = fit_error(curve, targets, e.error, e.couple_Nmm, e.diagnosis);
    } else if (std::string reach; fit_error(curve, targets, e.error, e.couple_Nmm, reach)) {
      e.ok = true;  // failed beyond the points: the records up to them stand
      e.stopped_past_points = "stopped at " + to_string_g(curve.gamma_rad.back() * 180 / M_PI) +
                              " deg: " + curve.diagnosis;
      e.diagnosis.clear();
    }
    if (!e.ok) {
      e.error = o.failure_error;
      e.couple_Nmm.assign(targets.size(), nan);
      if (e.diagnosis.empty()) e.diagnosis = "the model failed";
    }
    e.wall_s = given ? given_wall_s : common::seconds_since(te);
    res.evaluations.push_back(e);
    if (e.ok && (res.best == 0 || e.error < res.error)) {
      res.best = e.index;
      res.error = e.error;
      res.values = e.values;
      res.couple_Nmm = e.couple_Nmm;
      res.best_curve = curve;
    }
    if (o.on_evaluation) o.on_evaluation(e);
    if (!e.ok && e.index == 1)
      throw common::NumericalError("the first evaluation failed: " + e.diagnosis);
    ok = e.ok;
    if (ok) r = log_ratios(e.couple_Nmm, targets);
    return e.error;
  };

  if (o.method == FitMethod::levenberg_marquardt) {
    Eigen::MatrixXd J;
    UnitBatch batch;
    if (o.batch_model)
      batch = [&](const std::vector<std::vector<double>>& us) {
        std::vector<std::vector<double>> vs;
        for (const auto& u : us) vs.push_back(values_of(u));
        return o.batch_model(vs);
      };
    levenberg_marquardt(u0, h, xtol, o, evaluate, batch, res, J);
    if (J.size() > 0) {
      // In ln x: d r / d ln x = (d r / du) / (d ln x / du).
      for (unsigned i = 0; i < n; ++i) J.col(i) /= dlnx_du[i];
      res.elasticity.assign(targets.size(), std::vector<double>(n));
      for (std::size_t k = 0; k < targets.size(); ++k)
        for (unsigned i = 0; i < n; ++i)
          res.elasticity[k][i] = J(static_cast<Eigen::Index>(k), i);
      // Scatter of sigma in every ln C_k (independent) -> covariance sigma^2 (J^T J)^-1 of ln x.
      const Eigen::MatrixXd A = J.transpose() * J;
      Eigen::FullPivLU<Eigen::MatrixXd> lu(A);
      if (lu.rank() == static_cast<Eigen::Index>(n)) {
        const Eigen::MatrixXd C = lu.inverse();
        res.scatter_per_scatter.resize(n);
        res.correlation.assign(n, std::vector<double>(n));
        for (unsigned i = 0; i < n; ++i) {
          res.scatter_per_scatter[i] = std::sqrt(std::max(C(i, i), 0.0));
          for (unsigned j = 0; j < n; ++j)
            res.correlation[i][j] = C(i, j) / std::sqrt(C(i, i) * C(j, j));
        }
      }
    }
    res.wall_s = common::seconds_since(t0);
    return res;
  }

  // NLopt's C++ wrapper swallows exceptions: keep ours and stop the optimizer.
  // BOBYQA minimizes the mean square of the log ratios, not their RMS: its quadratic model is
  // then exact for residuals linear in the parameters, where the RMS is a cone about a zero
  // residual that the model fits badly (a long valley crossed in small steps).
  std::exception_ptr model_error;
  auto objective = [&](const std::vector<double>& u) -> double {
    try {
      Eigen::VectorXd r;
      bool ok = false;
      const double rms = evaluate(u, r, ok, nullptr, 0);
      return rms * rms;
    } catch (...) {
      model_error = std::current_exception();
      throw nlopt::forced_stop();
    }
  };
  nlopt::opt opt(nlopt::LN_BOBYQA, n);
  opt.set_lower_bounds(lb);
  opt.set_upper_bounds(ub);
  opt.set_xtol_abs(xtol);
  opt.set_maxeval(std::max(o.max_evals, 1));
  using Objective = decltype(objective);
  opt.set_min_objective([](const std::vector<double>& u, std::vector<double>&,
                           void* data) { return (*static_cast<Objective*>(data))(u); },
                        &objective);
  std::vector<double> u = u0;
  double f = 0;
  try {
    res.stop_reason = result_name(opt.optimize(u, f));
  } catch (const nlopt::roundoff_limited&) {
    res.stop_reason = "ROUNDOFF_LIMITED";
  } catch (const nlopt::forced_stop&) {
    if (model_error) std::rethrow_exception(model_error);
    res.stop_reason = "FORCED_STOP";
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    if (model_error) std::rethrow_exception(model_error);
    if (res.best == 0) throw;
    res.stop_reason = std::string("FAILURE (") + e.what() + ")";
  }
  res.wall_s = common::seconds_since(t0);
  return res;
}

FitMethod fit_method_from_string(const std::string& name) {
  if (name == "lm") return FitMethod::levenberg_marquardt;
  if (name == "bobyqa") return FitMethod::bobyqa;
  throw common::InputError("--optimizer: " + name + "; expected lm or bobyqa");
}
std::string to_string(FitMethod method) {
  return method == FitMethod::levenberg_marquardt ? "lm" : "bobyqa";
}

std::vector<FitParameter> resolve_fit_parameters(const json& weave, const json& schema,
                                                 const std::vector<std::string>& names,
                                                 const std::vector<std::string>& bounds,
                                                 const std::string& file) {
  if (names.empty())
    throw common::InputError(file +
                             ": --fit: no parameter named; expected NAME[,NAME...], keys "
                             "of /material or /contact");
  if (!bounds.empty() && bounds.size() != names.size())
    throw common::InputError(
        file + ": --bounds: " + std::to_string(bounds.size()) + " ranges for " +
        std::to_string(names.size()) +
        " --fit parameters; expected one LO:HI per parameter, in the order of --fit");
  // Names alone are looked up in the fabric's parameters; a test condition of the virtual tests
  // (virtual_tests/shear_pretension_N_mm, the picture frame's settling) only by its explicit form.
  const std::vector<std::string> objects = {"material", "contact"};
  const std::vector<std::string> explicit_objects = {"material", "contact", "virtual_tests"};
  std::vector<FitParameter> out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::string name = names[i];
    if (!name.empty() && name[0] == '/') name.erase(0, 1);
    std::vector<std::string> look = objects;
    std::string key = name;
    if (const auto slash = name.find('/'); slash != std::string::npos) {
      const std::string obj = name.substr(0, slash);
      key = name.substr(slash + 1);
      if (std::find(explicit_objects.begin(), explicit_objects.end(), obj) ==
          explicit_objects.end())
        throw common::InputError(file + ": --fit: \"" + names[i] + "\": /" + obj +
                                 " is not fitted; expected a key of /material or /contact (or "
                                 "virtual_tests/KEY)");
      look = {obj};
    }
    FitParameter p;
    const json* prop = nullptr;
    for (const auto& obj : look) {
      const json& props = schema_properties(schema, obj);
      if (!key.empty() && props.contains(key)) {
        prop = &resolve_ref(schema, props[key]);
        p.pointer = "/" + obj + "/" + key;
        break;
      }
    }
    if (!prop) {
      std::string keys;
      for (const auto& obj : look)
        for (auto it = schema_properties(schema, obj).begin();
             it != schema_properties(schema, obj).end(); ++it)
          keys += (keys.empty() ? "" : ", ") + obj + "/" + it.key();
      std::string where;
      for (const auto& obj : look) where += (where.empty() ? "/" : " or /") + obj;
      throw common::InputError(file + ": --fit: \"" + names[i] + "\" is not a key of " + where +
                               " (data/schemas/weave.schema.json: " + keys + ")");
    }
    p.name = key;
    for (const auto& q : out)
      if (q.pointer == p.pointer)
        throw common::InputError(file + ": --fit: " + p.pointer + " named twice");
    if (prop->value("type", std::string()) != "number")
      throw common::InputError(file + ": --fit: " + p.pointer + " is of type " +
                               prop->value("type", std::string("?")) +
                               "; expected a parameter of type number");
    const json::json_pointer ptr(p.pointer);
    if (!weave.contains(ptr) || !weave[ptr].is_number())
      throw common::InputError(file, p.pointer, weave.contains(ptr) ? weave[ptr].dump() : "nothing",
                               "a number to start the fit from (--fit " + names[i] + ")");
    p.initial = weave[ptr].get<double>();
    // The schema's limits: [min, max], an exclusive end open.
    const double inf = std::numeric_limits<double>::infinity();
    double min = -inf, max = inf;
    bool min_open = false, max_open = false;
    if (prop->contains("minimum")) min = (*prop)["minimum"];
    if (prop->contains("exclusiveMinimum") && (*prop)["exclusiveMinimum"].get<double>() >= min)
      min = (*prop)["exclusiveMinimum"], min_open = true;
    if (prop->contains("maximum")) max = (*prop)["maximum"];
    if (prop->contains("exclusiveMaximum") && (*prop)["exclusiveMaximum"].get<double>() <= max)
      max = (*prop)["exclusiveMaximum"], max_open = true;
    const std::string limits = std::string(min_open || std::isinf(min) ? "(" : "[") +
                               to_string_g(min) + ", " + to_string_g(max) +
                               (max_open || std::isinf(max) ? ")" : "]");
    if (!bounds.empty()) {
      if (!parse_bounds(bounds[i], p.lower, p.upper))
        throw common::InputError(file + ": --bounds: \"" + bounds[i] + "\" for " + p.pointer +
                                 ": expected LO:HI, two finite numbers");
      if (!(p.lower < p.upper))
        throw common::InputError(file + ": --bounds: " + bounds[i] + " for " + p.pointer +
                                 ": LO = " + to_string_g(p.lower) +
                                 " >= HI = " + to_string_g(p.upper) + "; expected LO < HI");
      const bool below = min_open ? p.lower <= min : p.lower < min;
      const bool above = max_open ? p.upper >= max : p.upper > max;
      if (below || above)
        throw common::InputError(file + ": --bounds: " + bounds[i] + " for " + p.pointer +
                                 " leaves the schema's range " + limits +
                                 "; expected bounds inside it");
    } else {
      p.lower = std::min(p.initial / 10, p.initial * 10);
      p.upper = std::max(p.initial / 10, p.initial * 10);
      // Clipped to the schema; an open end is kept out of the range by a hair.
      if (p.lower < min || (min_open && p.lower <= min))
        p.lower = min_open ? min + 1e-9 * std::max(1.0, std::abs(min)) : min;
      if (p.upper > max || (max_open && p.upper >= max))
        p.upper = max_open ? max - 1e-9 * std::max(1.0, std::abs(max)) : max;
      if (!(p.lower < p.upper))
        throw common::InputError(
            file + ": --bounds: the default bounds of " + p.pointer + " ([x0 / 10, 10 x0] in " +
            limits + ", x0 = " + to_string_g(p.initial) + ") are [" + to_string_g(p.lower) + ", " +
            to_string_g(p.upper) + "], empty; expected --bounds LO:HI for it");
    }
    if (p.initial < p.lower || p.initial > p.upper)
      throw common::InputError(file + ": --bounds: " + to_string_g(p.lower) + ":" +
                               to_string_g(p.upper) + " for " + p.pointer + " excludes its value " +
                               to_string_g(p.initial) +
                               " in the weave (the start of the fit); "
                               "expected LO <= " +
                               to_string_g(p.initial) + " <= HI");
    p.log_scale = p.lower > 0;
    out.push_back(p);
  }
  return out;
}

namespace {

/// The shear case on `threads` threads: the calling thread runs it, the others serve its
/// explicit steps (common::WorkSharing; the same result on any number of threads).
meso::LoadCaseResult shear_case(const meso::HexMesh& mesh, const meso::VirtualTestSpec& spec,
                                int threads) {
  if (threads <= 1) return meso::run_shear(mesh, spec);
  meso::LoadCaseResult r;
  std::exception_ptr error;
  common::WorkSharing sharing;
#pragma omp parallel num_threads(threads)
  {
    if (omp_get_thread_num() == 0) {
      try {
        r = meso::run_shear(mesh, spec, {}, &sharing);
      } catch (...) {
        error = std::current_exception();
      }
      sharing.stop();
    } else {
      sharing.serve();
    }
  }
  if (error) std::rethrow_exception(error);
  return r;
}

/// The meso shear test of the weave document with the parameters set at their pointers,
/// re-validated through the schema (InputError on a value it rejects); its explicit steps scaled
/// from the file's elements between crossovers to the meshed ones (meso::scale_explicit_steps).
ShearModel meso_shear_model(const json& doc, const json& schema,
                            const std::vector<FitParameter>& params, const meso::HexMesh& mesh,
                            const std::string& file, int threads, double steps_factor) {
  return [&doc, &schema, &params, &mesh, file, threads, steps_factor](const std::vector<double>& x) {
    json d = doc;
    std::string with;
    for (std::size_t i = 0; i < params.size(); ++i) {
      d[json::json_pointer(params[i].pointer)] = x[i];
      with += (with.empty() ? "" : ", ") + params[i].pointer + " = " + to_string_g(x[i]);
    }
    const json v = common::validate(d, schema, file + " (identify: " + with + ")");
    meso::VirtualTestSpec spec = meso::virtual_tests_from_json(v, file);
    meso::scale_explicit_steps(spec, steps_factor);
    ModelCurve c;
    try {
      const meso::LoadCaseResult r = shear_case(mesh, spec, threads);
      c.ok = r.ok;
      c.diagnosis = r.diagnosis;
      c.gamma_rad = r.gamma_rad;
      c.couple_Nmm = r.couple_Nmm;
      c.quasi_static = r.record_quasi_static;
      c.kinetic_share = r.record_kinetic_share;
      c.damping_share = r.record_damping_share;
      c.hourglass_share = r.record_hourglass_share;
    } catch (const common::InputError&) {
      throw;
    } catch (const std::exception& e) {
      c.ok = false;
      c.diagnosis = e.what();
    }
    return c;
  };
}

void write_evaluations_csv(const std::string& path, const std::vector<FitParameter>& params,
                           const std::vector<FitTarget>& targets,
                           const std::vector<Evaluation>& evals) {
  std::vector<std::string> cols = {"evaluation"};
  for (const auto& p : params) cols.push_back(p.name);
  cols.push_back("error");
  for (const auto& t : targets) cols.push_back(point_column(t.gamma_deg));
  cols.push_back("wall_s");
  common::CsvWriter w(path, cols, 10);
  for (const auto& e : evals) {
    std::vector<double> row = {static_cast<double>(e.index)};
    row.insert(row.end(), e.values.begin(), e.values.end());
    row.push_back(e.error);
    row.insert(row.end(), e.couple_Nmm.begin(), e.couple_Nmm.end());
    row.push_back(e.wall_s);
    w.row(row);
  }
  w.commit();
}

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

}  // namespace

namespace {
/// identify on MPI ranks: rank 0 runs the fit and sends the other ranks parameter vectors to
/// evaluate (each Jacobian's differences at once); their curves come back exact (hexadecimal
/// doubles), so the fit is the one process's, evaluation for evaluation.
constexpr int eval_request_tag = 21, eval_reply_tag = 22;

json curve_message(const ModelCurve& c, double wall_s) {
  json q = json::array();
  for (const bool b : c.quasi_static) q.push_back(b);
  return {{"ok", c.ok},
          {"diagnosis", c.diagnosis},
          {"gamma_rad", meso::exact_doubles_text(c.gamma_rad)},
          {"couple_Nmm", meso::exact_doubles_text(c.couple_Nmm)},
          {"quasi_static", q},
          {"kinetic_share", meso::exact_doubles_text(c.kinetic_share)},
          {"damping_share", meso::exact_doubles_text(c.damping_share)},
          {"hourglass_share", meso::exact_doubles_text(c.hourglass_share)},
          {"wall_s", meso::exact_double_text(wall_s)}};
}
ModelCurve curve_from_message(const json& j, double& wall_s) {
  const char* what = "MPI rank message";
  auto numbers = [&](const char* key) {
    return meso::exact_doubles_from_text(j.at(key), what, std::string("/") + key);
  };
  ModelCurve c;
  c.ok = j.at("ok").get<bool>();
  c.diagnosis = j.at("diagnosis").get<std::string>();
  c.gamma_rad = numbers("gamma_rad");
  c.couple_Nmm = numbers("couple_Nmm");
  for (const auto& b : j.at("quasi_static")) c.quasi_static.push_back(b.get<bool>());
  c.kinetic_share = numbers("kinetic_share");
  c.damping_share = numbers("damping_share");
  c.hourglass_share = numbers("hourglass_share");
  wall_s = meso::exact_double_from_text(j.at("wall_s"), what, "/wall_s");
  return c;
}

/// The other ranks' loop: evaluate what rank 0 sends until it says stop.
void serve_model_evaluations(const ShearModel& model) {
  while (true) {
    int from = -1;
    std::string text;
    if (!common::ranks::receive(eval_request_tag, common::ranks::timeout_s(), from, text))
      throw common::NumericalError("identify: no word from MPI rank 0 within " +
                                   to_string_g(common::ranks::timeout_s()) + " s");
    if (text == "stop") break;
    const auto t = common::Clock::now();
    json reply;
    try {
      const ModelCurve c = model(meso::exact_doubles_from_text(json::parse(text).at("values"),
                                                               "MPI rank message", "/values"));
      reply = curve_message(c, common::seconds_since(t));
    } catch (const common::NumericalError& e) {
      reply = {{"numerical_error", e.what()}};
    } catch (const std::exception& e) {
      reply = {{"error", e.what()}};
    }
    common::ranks::send(0, eval_reply_tag, reply.dump());
  }
  common::ranks::mark_others_done();
}

/// Rank 0: the points at once, one on each rank (the first here), in rounds of the ranks.
std::vector<std::pair<ModelCurve, double>> evaluate_on_ranks(
    const ShearModel& model, const std::vector<std::vector<double>>& points) {
  const int n_ranks = common::ranks::size();
  std::vector<std::pair<ModelCurve, double>> out(points.size());
  for (std::size_t first = 0; first < points.size(); first += static_cast<std::size_t>(n_ranks)) {
    const std::size_t last = std::min(points.size(), first + static_cast<std::size_t>(n_ranks));
    for (std::size_t k = first + 1; k < last; ++k)
      common::ranks::send(static_cast<int>(k - first), eval_request_tag,
                          json{{"values", meso::exact_doubles_text(points[k])}}.dump());
    const auto t = common::Clock::now();
    out[first].first = model(points[first]);
    out[first].second = common::seconds_since(t);
    for (std::size_t got = first + 1; got < last; ++got) {
      int from = -1;
      std::string text;
      if (!common::ranks::receive(eval_reply_tag, common::ranks::timeout_s(), from, text))
        throw common::NumericalError("identify: an evaluation of MPI rank(s) 1.." +
                                     std::to_string(last - first - 1) + " did not come within " +
                                     to_string_g(common::ranks::timeout_s()) +
                                     " s (WOVENFORM_RANK_TIMEOUT_S): a rank was killed or hangs");
      const json j = json::parse(text);
      if (j.contains("numerical_error"))
        throw common::NumericalError(j["numerical_error"].get<std::string>());
      if (j.contains("error")) throw std::runtime_error(j["error"].get<std::string>());
      const std::size_t k = first + static_cast<std::size_t>(from);
      out[k].first = curve_from_message(j, out[k].second);
    }
  }
  return out;
}

/// Rank 0 after the fit: the other ranks' loops end.
void stop_model_servers() {
  if (common::ranks::size() < 2) return;
  for (int r = 1; r < common::ranks::size(); ++r)
    common::ranks::send(r, eval_request_tag, "stop");
  common::ranks::mark_others_done();
}

/// The fit's sensitivity (Levenberg-Marquardt's last Jacobian) for the summaries; null without.
json sensitivity_json(const FitResult& fit, const std::vector<FitParameter>& params,
                      const std::vector<FitTarget>& targets) {
  if (fit.elasticity.empty()) return nullptr;
  json j;
  j["about_evaluation"] = fit.jacobian_at;
  j["description"] =
      "d ln(C_model / C_target) / d ln x at each fit point (a linear parameter: per relative "
      "change of its initial value); a scatter of 1 % in every C (independent) gives "
      "percent_per_percent_scatter % in the parameter; correlation of the parameters' errors "
      "(close to +-1: the curve does not tell them apart)";
  json d = json::object(), per = json::object();
  for (std::size_t i = 0; i < params.size(); ++i) {
    json col = json::array();
    for (std::size_t k = 0; k < targets.size(); ++k) col.push_back(fit.elasticity[k][i]);
    d[params[i].name] = col;
    if (!fit.scatter_per_scatter.empty()) per[params[i].name] = fit.scatter_per_scatter[i];
  }
  json pts = json::array();
  for (const auto& t : targets) pts.push_back(t.gamma_deg);
  j["points_deg"] = pts;
  j["d_ln_C_d_ln_x"] = d;
  if (!fit.scatter_per_scatter.empty()) {
    j["percent_per_percent_scatter"] = per;
    j["correlation"] = fit.correlation;
  } else {
    j["percent_per_percent_scatter"] = "not determined: J^T J is singular";
  }
  return j;
}
}  // namespace

json run_identify(const std::string& weave_path, const std::string& out_dir,
                  const IdentifyOptions& o) {
  namespace wm = wovenform::meso;
  const auto t0 = common::Clock::now();
  const std::string schema_path = common::schema_dir() + "/weave.schema.json";
  const json schema = common::parse_json_file(schema_path);
  const json raw = common::parse_json_file(weave_path);
  json doc = common::validate(raw, schema, weave_path);

  // Everything the command line names is checked before any solve.
  const auto params = resolve_fit_parameters(doc, schema, o.fit, o.bounds, weave_path);
  const FitMethod fit_method = fit_method_from_string(o.optimizer);
  if (o.points_deg.empty())
    throw common::InputError(weave_path + ": --points: no fit point; expected DEG[,DEG...]");
  for (std::size_t k = 0; k < o.points_deg.size(); ++k) {
    const double g = o.points_deg[k];
    if (!(std::isfinite(g) && g > 0))
      throw common::InputError("--points: " + to_string_g(g) +
                               " deg; expected shear angles > 0 deg");
    for (std::size_t j = 0; j < k; ++j)
      if (o.points_deg[j] == g)
        throw common::InputError("--points: " + to_string_g(g) + " deg given twice");
  }
  const compare::Dataset data = compare::load_dataset(o.data);
  const double p_warp = doc.at("warp").at("spacing_mm"), p_weft = doc.at("weft").at("spacing_mm");
  const auto targets = fit_targets(data, o.points_deg, p_warp, p_weft);
  const double top = *std::max_element(o.points_deg.begin(), o.points_deg.end());
  if (top > shear_limit_deg)
    throw common::InputError(data.name + ": --points: " + to_string_g(top) +
                             " deg; expected fit points up to " + to_string_g(shear_limit_deg) +
                             " deg (the largest /virtual_tests/shear_max_deg of the schema)");

  // One shear test to just above the largest point, records every ~2 deg, the weave's loading
  // rate (ramp steps per degree) unless --shear-steps says otherwise.
  json& vt_in = doc["virtual_tests"];
  const double shear_max = std::min(shear_limit_deg, 5 * (std::floor(top / 5 + 1e-9) + 1));
  const int increments = std::max(1, static_cast<int>(std::lround(shear_max / 2)));
  const int steps =
      o.shear_steps > 0
          ? o.shear_steps
          : std::clamp(
                static_cast<int>(std::lround(vt_in.at("explicit_steps_shear").get<double>() *
                                             shear_max / vt_in.at("shear_max_deg").get<double>())),
                100, 10000000);
  vt_in["shear_max_deg"] = shear_max;
  vt_in["increments_shear"] = increments;
  vt_in["explicit_steps_shear"] = steps;
  // The adaptive drive's rate changes are decisions (a quarter of the rate when a window's
  // damping passes a threshold): C jumps with them by up to 5 % between parameters 2 % apart.
  if (o.drive == "fixed") vt_in["explicit_adaptive_rate"] = false;
  doc = common::validate(doc, schema, weave_path + " (identify's shear settings)");
  const json& vt = doc.at("virtual_tests");
  const bool stop_mode = vt.at("explicit_shear_when_dynamic") == "stop";
  const std::string method = vt.at("method");

  const wm::WeaveSpec file_weave = wm::weave_from_json(doc, weave_path);
  const wm::WeaveSpec weave = wm::with_density(file_weave, o.density);
  const double steps_factor = wm::explicit_steps_factor(
      file_weave.mesh.elements_between_crossovers, weave.mesh.elements_between_crossovers);
  (void)wm::virtual_tests_from_json(doc, weave_path);  // its own checks, before the mesh
  const wm::CellResult cell = wm::mesh_cell(weave, weave_path);
  if (!(cell.checks.min_scaled_jacobian > 0.2 && cell.checks.periodic_complete))
    throw common::InputError(weave_path, "/mesh", "a cell that fails the mesh checks",
                             "a valid cell (run `wovenform mesh` for cell.json)");
  const ShearModel model =
      meso_shear_model(doc, schema, params, cell.mesh, weave_path, o.threads, steps_factor);
  // Under mpirun the other ranks evaluate what rank 0 sends them, and write nothing.
  if (!common::ranks::root()) {
    serve_model_evaluations(model);
    return json();
  }
  const common::DirectoryLock lock(out_dir);  // one run per directory (a second one exits 2)

  if (!o.quiet) {
    std::printf(
        "identify: %s (%s): %d nodes, %d hexahedra; shear to %s deg, %d records, %s "
        "on %d thread(s)\n",
        weave.name.c_str(), o.density.c_str(), cell.checks.nodes, cell.checks.hexahedra,
        to_string_g(shear_max).c_str(), increments,
        method == "newton"
            ? "newton"
            : (std::to_string(std::lround(steps * steps_factor)) + " explicit steps, " + o.drive +
               " drive")
                  .c_str(),
        o.threads);
    for (const auto& p : params)
      std::printf("  fit %s = %s in [%s, %s] (%s)\n", p.pointer.c_str(),
                  to_string_g(p.initial).c_str(), to_string_g(p.lower).c_str(),
                  to_string_g(p.upper).c_str(), p.log_scale ? "log" : "linear");
    for (const auto& t : targets)
      std::printf("  target at %s deg: F_norm %s N/mm (%zu labs) -> C %s N mm per cell\n",
                  to_string_g(t.gamma_deg).c_str(), fmt(t.f_norm_N_mm).c_str(), t.labs.size(),
                  fmt(t.couple_Nmm).c_str());
    std::fflush(stdout);
  }

  std::vector<Evaluation> evals;
  FitOptions fo;
  fo.max_evals = o.max_evals;
  fo.method = fit_method;
  if (common::ranks::size() > 1)
    fo.batch_model = [&model](const std::vector<std::vector<double>>& points) {
      return evaluate_on_ranks(model, points);
    };
  fo.on_evaluation = [&](const Evaluation& e) {
    evals.push_back(e);
    write_evaluations_csv(out_dir + "/evaluations.csv", params, targets, evals);
    if (o.quiet) return;
    std::string line = "  eval " + std::to_string(e.index);
    for (std::size_t i = 0; i < params.size(); ++i)
      line += "  " + params[i].name + " " + fmt(e.values[i], 6);
    line += "  error " + fmt(e.error);
    if (e.ok) {
      line += "  C";
      for (std::size_t k = 0; k < targets.size(); ++k)
        line.append(" ").append(fmt(e.couple_Nmm[k])).append(" @").append(
            to_string_g(targets[k].gamma_deg));
      line += " deg [N mm]";
      if (!e.stopped_past_points.empty()) line += " (the shear " + e.stopped_past_points + ")";
    } else {
      line += " (failed: " + e.diagnosis + ")";
    }
    // Elapsed, and at most what the evaluation budget leaves at the mean time per evaluation
    // (the optimizer usually stops well before the budget).
    const double elapsed = common::seconds_since(t0);
    const int left = std::max(fo.max_evals - static_cast<int>(evals.size()), 0);
    char wall[128];
    std::snprintf(wall, sizeof wall, "  %.1f s (run %s, at most ~%s left)", e.wall_s,
                  common::format_duration(elapsed).c_str(),
                  common::format_duration(elapsed / evals.size() * left).c_str());
    std::printf("%s%s\n", line.c_str(), wall);
    std::fflush(stdout);
  };

  json summary;
  summary["input"] = weave_path;
  // the weave the evaluations start from: validated, defaults and identify's shear settings in
  summary["effective_input"] = doc;
  summary["dataset"] = data.name;
  summary["density"] = o.density;
  summary["drive"] = o.drive;
  summary["explicit_steps_factor"] = steps_factor;
  auto write_failed = [&](const std::string& diagnosis) {
    summary["status"] = "failed";
    summary["diagnosis"] = diagnosis;
    summary["evaluations"] = evals.size();
    summary["wall_time_s"] = common::seconds_since(t0);
    common::write_text_atomic(out_dir + "/summary.json", summary.dump(2) + "\n");
  };
  FitResult fit;
  try {
    fit = fit_parameters(params, targets, model, fo);
    stop_model_servers();
  } catch (const common::NumericalError& e) {
    std::string msg = std::string("identify: ") + e.what();
    if (stop_mode && method != "newton")
      msg +=
          " (with /virtual_tests/explicit_shear_when_dynamic \"flag\" the shear goes on "
          "past a snap, its dynamic records marked; or fit below the angle it reached)";
    write_failed(msg);
    throw common::NumericalError(msg + " (" + out_dir + "/summary.json)");
  } catch (const std::exception& e) {
    write_failed(e.what());
    throw;
  }

  // identified_weave.json: the input as written, the identified values at their pointers.
  json identified = raw;
  json ident;
  ident["dataset"] = data.name;
  ident["dataset_title"] = data.title;
  ident["dataset_file"] = data.file;
  ident["test"] = data.test.empty() ? "unknown (user file)" : data.test;
  ident["target"] =
      "per fit point: geometric mean over the laboratories (each the geometric mean of its "
      "curves) of F_norm, C = F_norm cos(gamma) p_warp p_weft per crossover cell";
  ident["objective"] =
      "least squares of ln(C_model / C_target) over the fit points; error: their RMS";
  ident["fit_points"] = json::array();
  for (std::size_t k = 0; k < targets.size(); ++k) {
    const auto& t = targets[k];
    json labs = json::object();
    for (std::size_t l = 0; l < t.labs.size(); ++l)
      labs[t.labs[l]] = {{"F_norm_N_per_mm", t.lab_f_norm_N_mm[l]}, {"curves", t.lab_curves[l]}};
    ident["fit_points"].push_back({{"shear_angle_deg", t.gamma_deg},
                                   {"target_F_norm_N_per_mm", t.f_norm_N_mm},
                                   {"target_C_Nmm", t.couple_Nmm},
                                   {"model_C_Nmm", number_or_null(fit.couple_Nmm[k])},
                                   {"laboratories", labs}});
  }
  ident["parameters"] = json::array();
  json bounds = json::object(), values = json::object(), at_bound = json::object();
  for (std::size_t i = 0; i < params.size(); ++i) {
    const auto& p = params[i];
    identified[json::json_pointer(p.pointer)] = fit.values[i];
    json pj = {{"name", p.name},
               {"pointer", p.pointer},
               {"initial", p.initial},
               {"identified", fit.values[i]},
               {"scale", p.log_scale ? "log" : "linear"}};
    // A value on its bound is the bound's, not the data's: the data ask for one beyond it.
    const double tol = 1e-9 * (p.upper - p.lower);
    if (fit.values[i] <= p.lower + tol) at_bound[p.name] = "lower";
    if (fit.values[i] >= p.upper - tol) at_bound[p.name] = "upper";
    if (at_bound.contains(p.name)) pj["at_bound"] = at_bound[p.name];
    ident["parameters"].push_back(pj);
    bounds[p.pointer] = {p.lower, p.upper};
    values[p.name] = fit.values[i];
  }
  ident["bounds"] = bounds;
  ident["error"] = fit.error;
  ident["best_evaluation"] = fit.best;
  ident["evaluations"] = fit.evaluations.size();
  json failed = json::array();
  for (const auto& e : fit.evaluations)
    if (!e.ok) failed.push_back({{"evaluation", e.index}, {"diagnosis", e.diagnosis}});
  ident["failed_evaluations"] = failed;
  json partial = json::array();
  for (const auto& e : fit.evaluations)
    if (!e.stopped_past_points.empty())
      partial.push_back({{"evaluation", e.index}, {"shear", e.stopped_past_points}});
  if (!partial.empty()) ident["evaluations_stopped_past_the_points"] = partial;
  ident["wall_time_s"] = common::seconds_since(t0);
  ident["density"] = o.density;
  ident["drive"] = o.drive;
  if (fit_method == FitMethod::levenberg_marquardt) {
    ident["optimizer"] =
        "Levenberg-Marquardt on the log ratios (Jacobian by forward differences of " +
        to_string_g(100 * fo.fd_step_rel) +
        " % of each parameter; bounded; log-scaled parameters in ln x)";
  } else {
    int major = 0, minor = 0, bugfix = 0;
    nlopt::version(major, minor, bugfix);
    ident["optimizer"] = "NLopt " + std::to_string(major) + "." + std::to_string(minor) + "." +
                         std::to_string(bugfix) +
                         " LN_BOBYQA on the mean square of the log ratios (bounded, "
                         "derivative-free; log-scaled parameters in ln x)";
  }
  ident["stopping"] = {
      {"reason", fit.stop_reason}, {"max_evals", o.max_evals}, {"xtol_rel", fo.xtol_rel}};
  const json sensitivity = sensitivity_json(fit, params, targets);
  if (!sensitivity.is_null()) ident["sensitivity"] = sensitivity;
  ident["shear_test"] = {{"shear_max_deg", shear_max},
                         {"increments_shear", increments},
                         {"explicit_steps_shear", steps},
                         {"method", method},
                         {"explicit_shear_when_dynamic", vt.at("explicit_shear_when_dynamic")},
                         {"threads", o.threads}};
  ident["input"] = weave_path;
  ident["version"] = WOVENFORM_VERSION;
  ident["date"] = now_iso();
  identified["identification"] = ident;
  const std::string out_weave = out_dir + "/identified_weave.json";
  (void)common::validate(identified, schema, out_weave);  // it must load as a weave
  common::write_text_atomic(out_weave, identified.dump(2) + "\n");

  summary["status"] = "ok";
  summary["wall_time_s"] = common::seconds_since(t0);
  summary["evaluations"] = fit.evaluations.size();
  summary["failed_evaluations"] = failed.size();
  summary["identified"] = values;
  summary["error"] = fit.error;
  summary["best_evaluation"] = fit.best;
  {  // the best evaluation's curve, record by record, with its quasi-static and hourglass figures
    const ModelCurve& c = fit.best_curve;
    json records = json::array();
    int dynamic = 0;
    double hg_max = 0;
    // The figures belong to the explicit records, the last of the curve's states (the first
    // state, the settled cell at 0 deg, has none), as in the meso summary.
    const std::size_t nrec = std::min(c.quasi_static.size(), c.gamma_rad.size());
    const std::size_t off = c.gamma_rad.size() - nrec;
    for (std::size_t i = 0; i < c.gamma_rad.size(); ++i) {
      json r = {{"shear_angle_deg", c.gamma_rad[i] * 180 / M_PI}, {"C_Nmm", c.couple_Nmm[i]}};
      if (i >= off) {
        const std::size_t k = i - off;
        r["quasi_static"] = static_cast<bool>(c.quasi_static[k]);
        dynamic += !c.quasi_static[k];
        if (k < c.kinetic_share.size()) r["kinetic_to_stored"] = c.kinetic_share[k];
        if (k < c.damping_share.size()) r["damping_share"] = c.damping_share[k];
        if (k < c.hourglass_share.size()) {
          r["hourglass_over_internal"] = c.hourglass_share[k];
          hg_max = std::max(hg_max, c.hourglass_share[k]);
        }
      }
      records.push_back(r);
    }
    summary["best_curve"] = {{"records", records},
                             {"records_not_quasi_static", dynamic},
                             {"hourglass_over_internal_max", hg_max}};
  }
  summary["stop_reason"] = fit.stop_reason;
  summary["at_bound"] = at_bound;
  summary["optimizer"] = to_string(fit_method);
  if (!sensitivity.is_null()) summary["sensitivity"] = sensitivity;
  summary["outputs"] = {"identified_weave.json", "evaluations.csv", "summary.json"};
  common::write_text_atomic(out_dir + "/summary.json", summary.dump(2) + "\n");
  if (!o.quiet) {
    std::string line = "identify: " + std::to_string(fit.evaluations.size()) + " evaluations (" +
                       fit.stop_reason + "), best " + std::to_string(fit.best) + ":";
    for (std::size_t i = 0; i < params.size(); ++i)
      line += " " + params[i].name + " " + fmt(fit.values[i], 6);
    line += ", error " + fmt(fit.error) + ", " +
            common::format_duration(summary["wall_time_s"].get<double>()) + " -> " + out_dir;
    std::printf("%s\n", line.c_str());
    if (!fit.scatter_per_scatter.empty()) {
      line = "identify: about evaluation " + std::to_string(fit.jacobian_at) +
             ", a 1 % scatter in C at the points gives";
      for (std::size_t i = 0; i < params.size(); ++i)
        line += std::string(i ? ", " : " ") + params[i].name + " +-" +
                fmt(fit.scatter_per_scatter[i], 3) + " %";
      if (params.size() == 2)
        line += "; correlation of the two " + fmt(fit.correlation[0][1], 3);
      std::printf("%s\n", line.c_str());
    }
    for (auto it = at_bound.begin(); it != at_bound.end(); ++it)
      std::printf("identify: %s ended on its %s bound: the data ask for a value beyond it (widen "
                  "the bounds, or hold the parameter and fit the others)\n",
                  it.key().c_str(), it.value().get<std::string>().c_str());
  }
  return summary;
}

}  // namespace wovenform::pipelines
