#include "meso/solver/newton_solver.hpp"

#include <cmath>
#include <limits>
#include <memory>
#include <sstream>

#include "common/stopwatch.hpp"

namespace wovenform::meso {
namespace {
using common::Clock;
using common::seconds_since;

class IncrementSolver {
 public:
  IncrementSolver(MesoModel& m, const NewtonOptions& o) : model_(m), opt_(o), lin_(o.solver) {}

  /// One attempt from the converged state to load factor lambda1 with prescribed values.
  bool run(double lambda1, const Eigen::VectorXd& target, IncrementReport& rep) {
    const Eigen::VectorXd& qn = model_.q();
    const auto& pres = model_.prescribed();
    Eigen::VectorXd dq_p = Eigen::VectorXd::Zero(qn.size());
    for (size_t k = 0; k < pres.size(); ++k) dq_p[pres[k]] = target[k] - qn[pres[k]];
    lambda_ = lambda1;
    // Consistent first iteration: K_aa da = -(r_a + K_ap dq_p).
    assemble(qn, true, rep, &dq_p);
    Eigen::VectorXd delta = solve(-(active(a_.residual) + a_.K_ap_dq), rep);
    Eigen::VectorXd q = qn + dq_p;
    add_active(q, delta, 1.0);
    double norm = try_tangent(q, rep);
    reason_ = "no convergence in " + std::to_string(opt_.max_iterations) + " iterations";
    if (!std::isfinite(norm)) {  // the full first step inverts an element: back off
      norm = line_search(qn + dq_p, delta, rep, std::numeric_limits<double>::infinity(), q);
      reason_ = "an element inverts on the prescribed increment";
      if (!std::isfinite(norm)) return false;
      assemble(q, true, rep);
    }
    rep.residual_norms.push_back(norm);
    while (true) {
      const double scale =
          std::max(a_.internal_force_norm, lambda_ * model_.external_load().norm());
      if (norm <= opt_.tol_residual * scale + opt_.tol_abs) {
        q_ = q;
        residual_ = a_.residual;
        return true;
      }
      if (rep.iterations >= opt_.max_iterations) return false;
      delta = solve(-active(a_.residual), rep);
      Eigen::VectorXd q_new = q;
      add_active(q_new, delta, 1.0);
      double norm_new = try_tangent(q_new, rep);
      if (!(norm_new < (1.0 - 1e-4) * norm) && opt_.line_search_steps > 0) {
        norm_new = line_search(q, delta, rep, norm, q_new);
        if (!std::isfinite(norm_new)) {
          reason_ = "the line search found no admissible point (inverted elements)";
          return false;
        }
        assemble(q_new, true, rep);
        norm_new = active(a_.residual).norm();
      }
      q = q_new;
      norm = norm_new;
      rep.residual_norms.push_back(norm);
    }
  }
  const Eigen::VectorXd& solution() const { return q_; }
  const Eigen::VectorXd& residual() const { return residual_; }
  const std::string& reason() const { return reason_; }

 private:
  Eigen::VectorXd active(const Eigen::VectorXd& r) const {
    Eigen::VectorXd ra(model_.num_active());
    const auto& act = model_.active_index();
    for (int i = 0; i < static_cast<int>(act.size()); ++i)
      if (act[i] >= 0) ra[act[i]] = r[i];
    return ra;
  }
  void add_active(Eigen::VectorXd& q, const Eigen::VectorXd& d, double alpha) const {
    const auto& act = model_.active_index();
    for (int i = 0; i < static_cast<int>(act.size()); ++i)
      if (act[i] >= 0) q[i] += alpha * d[act[i]];
  }
  void assemble(const Eigen::VectorXd& q, bool tangent, IncrementReport& rep,
                const Eigen::VectorXd* dq_p = nullptr) {
    const auto t0 = Clock::now();
    model_.evaluate(q, lambda_, tangent, a_, dq_p);
    rep.assembly_s += seconds_since(t0);
  }
  /// Tangent evaluation at q; +inf if an element inverts.
  double try_tangent(const Eigen::VectorXd& q, IncrementReport& rep) {
    try {
      assemble(q, true, rep);
    } catch (const common::NumericalError&) {
      return std::numeric_limits<double>::infinity();
    }
    const double n = active(a_.residual).norm();
    return std::isfinite(n) ? n : std::numeric_limits<double>::infinity();
  }
  /// Backtracking on |r| along q + alpha delta (residual only); returns the best norm and point.
  double line_search(const Eigen::VectorXd& q, const Eigen::VectorXd& delta,
                     IncrementReport& rep, double norm0, Eigen::VectorXd& best_q) {
    double best = std::numeric_limits<double>::infinity(), alpha = 1.0;
    for (int s = 0; s < opt_.line_search_steps; ++s) {
      alpha *= 0.5;
      Eigen::VectorXd qt = q;
      add_active(qt, delta, alpha);
      double n = std::numeric_limits<double>::infinity();
      try {
        Assembly tmp;
        const auto t0 = Clock::now();
        model_.evaluate(qt, lambda_, false, tmp);
        rep.assembly_s += seconds_since(t0);
        n = active(tmp.residual).norm();
      } catch (const common::NumericalError&) {
      }
      if (n < best) best = n, best_q = qt;
      if (n < (1.0 - 1e-4 * alpha) * norm0) break;
    }
    return best;
  }
  Eigen::VectorXd solve(const Eigen::VectorXd& rhs, IncrementReport& rep) {
    ++rep.iterations;
    if (rhs.size() == 0) return rhs;  // everything prescribed
    // The pattern is built at the first assembly that needs it and again when the contact
    // pairs change it: analyse anew after either.
    if (model_.pattern_version() != pattern_version_) {
      pattern_version_ = model_.pattern_version();
      analyzed_ = lu_analyzed_ = false;
    }
    auto t0 = Clock::now();
    bool done = false;
    if (lin_.kind() == LinearSolverKind::cholmod && !fallback_) {
      const Eigen::SparseMatrix<double> Kt = a_.K.transpose();
      Ks_ = 0.5 * (a_.K + Kt);
      if (!analyzed_) lin_.analyze(Ks_), analyzed_ = true;
      try {
        lin_.factorize(Ks_);
        done = true;
      } catch (const common::NumericalError&) {
        // The symmetric part of the hypoelastic tangent of a tensioned yarn is indefinite (its
        // skew part ~ sigma11 dwarfs the transverse moduli): switch to the exact tangent.
        fallback_ = true;
      }
    }
    if (!done) {
      SparseSolver& lu = lin_.kind() == LinearSolverKind::umfpack ? lin_ : umfpack();
      if (!lu_analyzed_) lu.analyze(a_.K), lu_analyzed_ = true;
      lu.factorize(a_.K);
    }
    rep.linear_solver = done ? "cholmod" : "umfpack";
    rep.factorization_s += seconds_since(t0);
    t0 = Clock::now();
    Eigen::VectorXd x = rep.linear_solver == "cholmod" || !umf_ ? lin_.solve(rhs) : umf_->solve(rhs);
    rep.solve_s += seconds_since(t0);
    return x;
  }

  SparseSolver& umfpack() {
    if (!umf_) umf_ = std::make_unique<SparseSolver>(LinearSolverKind::umfpack);
    return *umf_;
  }

  MesoModel& model_;
  NewtonOptions opt_;
  SparseSolver lin_;
  std::unique_ptr<SparseSolver> umf_;
  bool analyzed_ = false, lu_analyzed_ = false, fallback_ = false;
  Assembly a_;
  Eigen::SparseMatrix<double> Ks_;
  Eigen::VectorXd q_, residual_;
  std::string reason_;
  double lambda_ = 0;
  int pattern_version_ = -1;
};
}  // namespace

std::vector<IncrementReport> solve_newton(
    MesoModel& model, const PrescribedPath& path, const NewtonOptions& opt,
    const std::function<void(const IncrementReport&)>& on_increment) {
  if (opt.increments < 1 || opt.max_iterations < 1 || !(opt.tol_residual > 0))
    throw common::InputError("solver", "newton", "increments/max_iterations/tol_residual",
                             ">= 1, >= 1, > 0");
  IncrementSolver inc(model, opt);
  std::vector<IncrementReport> reports;
  const double base = 1.0 / opt.increments;
  double lambda = 0.0, step = base;
  int cutbacks = 0;
  while (lambda < 1.0 - 1e-12) {
    step = std::min(step, 1.0 - lambda);
    IncrementReport rep;
    rep.increment = static_cast<int>(reports.size()) + 1;
    rep.step = step;
    rep.load_factor = lambda + step;
    rep.cutbacks = cutbacks;
    const auto t0 = Clock::now();
    Eigen::VectorXd target = path(lambda + step);
    if (target.size() != model.num_user_prescribed())
      throw common::InputError("solver", "load path", std::to_string(target.size()) + " values",
                               std::to_string(model.num_user_prescribed()) + " prescribed values");
    target.conservativeResize(static_cast<Eigen::Index>(model.prescribed().size()));
    target.tail(target.size() - model.num_user_prescribed()).setZero();
    bool ok = false;
    std::string why = "no convergence in " + std::to_string(opt.max_iterations) + " iterations";
    try {
      ok = inc.run(lambda + step, target, rep);
      if (!ok) why = inc.reason();
    } catch (const common::NumericalError& e) {
      why = e.what();
    }
    rep.wall_s = seconds_since(t0);
    rep.converged = ok;
    if (ok) {
      model.commit(inc.solution(), inc.residual());
      lambda += step;
      cutbacks = 0;
      reports.push_back(rep);
      if (on_increment) on_increment(rep);
      if (rep.cutbacks == 0) step = std::min(base, step * 2.0);  // grow after a clean one
    } else {
      if (on_increment) on_increment(rep);
      if (++cutbacks > opt.max_cutbacks || step < 1e-9) {
        std::ostringstream msg;
        msg << "meso Newton: increment " << rep.increment << " (load factor " << lambda << " -> "
            << lambda + step << ") did not converge after " << opt.max_cutbacks
            << " cut-backs: " << why << "; residual history [N]:";
        for (double r : rep.residual_norms) msg << ' ' << r;
        msg << "; last converged load factor " << lambda << " kept";
        throw NoConvergence(msg.str(), rep, lambda);
      }
      step *= 0.5;
    }
  }
  return reports;
}

}  // namespace wovenform::meso

namespace wovenform::meso {
int meso_exit_code(const std::exception& e) {
  if (dynamic_cast<const common::InputError*>(&e)) return common::exit_bad_input;
  if (dynamic_cast<const common::NumericalError*>(&e)) return common::exit_numerical;
  return common::exit_other;
}
}  // namespace wovenform::meso
