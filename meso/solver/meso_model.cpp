#include "meso/solver/meso_model.hpp"

#include <algorithm>
#include <functional>
#include <string>

#include "common/errors.hpp"

namespace wovenform::meso {

MesoModel::MesoModel(const HexMesh& mesh, std::vector<YarnParams> materials,
                     Hex8Settings settings, bool periodic,
                     const std::function<std::vector<int>(const DofMap&)>& prescribe)
    : MesoModel(mesh, materials, settings, periodic,
                prescribe(DofMap(mesh, periodic))) {}

MesoModel::MesoModel(const HexMesh& mesh, std::vector<YarnParams> materials,
                     Hex8Settings settings, bool periodic, std::vector<int> prescribed_dofs)
    : mesh_(mesh), materials_(std::move(materials)), settings_(settings), dofs_(mesh, periodic),
      prescribed_(std::move(prescribed_dofs)) {
  const int ne = static_cast<int>(mesh_.hexes.size());
  if (ne == 0) throw common::InputError("hex mesh", "hexes", "0 elements", "at least one");
  if (mesh_.hex_fibre_dir.size() != mesh_.hexes.size() ||
      mesh_.hex_transverse.size() != mesh_.hexes.size())
    throw common::InputError("hex mesh", "hex_fibre_dir", "sizes that differ from hexes",
                             "one fibre and one transverse direction per hexahedron");
  if (materials_.empty())
    throw common::InputError("meso model", "materials", "none", "one yarn law per yarn");
  for (const YarnParams& p : materials_) p.validate();
  for (int e = 0; e < ne; ++e) {
    const int y = mesh_.hex_yarn.empty() ? 0 : mesh_.hex_yarn[e];
    if (materials_.size() > 1 && (y < 0 || y >= static_cast<int>(materials_.size())))
      throw common::InputError("hex mesh", "hex_yarn/" + std::to_string(e), std::to_string(y),
                               "a yarn index with a material");
    Nodes8 X;
    for (int a = 0; a < 8; ++a) {
      const int n = mesh_.hexes[e][a];
      if (n < 0 || n >= static_cast<int>(mesh_.nodes.size()))
        throw common::InputError("hex mesh", "hexes/" + std::to_string(e), std::to_string(n),
                                 "a valid node index");
      X.col(a) = mesh_.nodes[n];
    }
    refs_.push_back(make_hex8_reference(X, mesh_.hex_fibre_dir[e], mesh_.hex_transverse[e]));
  }
  num_user_prescribed_ = static_cast<int>(prescribed_.size());
  if (!periodic)  // the drivers act on nothing: keep them out of the system
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 2; ++j) prescribed_.push_back(dofs_.driver(i, j));
  active_.assign(dofs_.num_reduced(), 0);
  for (int r : prescribed_) {
    if (r >= 0 && r < dofs_.num_reduced() && active_[r] == -1)
      throw common::InputError("meso model", "prescribed", std::to_string(r), "each dof once");
    if (r < 0 || r >= dofs_.num_reduced())
      throw common::InputError("meso model", "prescribed", std::to_string(r), "a reduced dof");
    active_[r] = -1;
  }
  for (int& a : active_)
    if (a == 0) a = num_active_++;
  q_ = Eigen::VectorXd::Zero(dofs_.num_reduced());
  u_ = Eigen::VectorXd::Zero(3 * dofs_.num_nodes());
  f_ext_ = Eigen::VectorXd::Zero(dofs_.num_reduced());
  reactions_ = f_ext_;
  const size_t points = static_cast<size_t>(ne) * hex8_points(settings_.integration);
  state_.assign(points, {});
  trial_ = state_;
  sigma_.assign(points, Eigen::Matrix3d::Zero());
  trial_sigma_ = sigma_;
  trial_work_.assign(ne, 0.0);
  trial_hg_e_.assign(ne, 0.0);
  for (int d = 0; d < 6; ++d) driver_terms_.push_back({DofTerm{dofs_.driver(d % 3, d / 3), 1.0}});
  build_terms();
}

void MesoModel::build_terms() {
  const int ne = static_cast<int>(mesh_.hexes.size());
  terms_.assign(ne, {});
  for (int e = 0; e < ne; ++e) {
    auto& t = terms_[e];
    for (int a = 0; a < 8; ++a)
      for (int i = 0; i < 3; ++i)
        for (const DofTerm& d : dofs_.terms(mesh_.hexes[e][a], i))
          t.push_back({3 * a + i, d.reduced, d.coef});
  }
}

void MesoModel::build_pattern() {
  const int ne = static_cast<int>(mesh_.hexes.size());
  pattern_stale_ = false;
  std::vector<Eigen::Triplet<double>> trip;
  for (const auto& form : forms_)
    for (const auto& group : form->couplings()) {
      std::vector<int> red;
      for (int g : group)
        for (const DofTerm& d : generalized_terms(g))
          if (active_[d.reduced] >= 0) red.push_back(active_[d.reduced]);
      for (int r : red)
        for (int c : red) trip.emplace_back(r, c, 0.0);
    }
  for (int e = 0; e < ne; ++e)
    for (const Term& r : terms_[e])
      for (const Term& c : terms_[e])
        if (active_[r.reduced] >= 0 && active_[c.reduced] >= 0)
          trip.emplace_back(active_[r.reduced], active_[c.reduced], 0.0);
  pattern_.resize(num_active_, num_active_);
  pattern_.setFromTriplets(trip.begin(), trip.end());
  pattern_.makeCompressed();
  ++pattern_version_;
  positions_.resize(ne);
  const int* outer = pattern_.outerIndexPtr();
  const int* inner = pattern_.innerIndexPtr();
  for (int e = 0; e < ne; ++e) {
    const auto& t = terms_[e];
    auto& pos = positions_[e];
    pos.assign(t.size() * t.size(), -1);
    for (size_t c = 0; c < t.size(); ++c) {
      const int col = active_[t[c].reduced];
      if (col < 0) continue;
      for (size_t r = 0; r < t.size(); ++r) {
        const int row = active_[t[r].reduced];
        if (row < 0) continue;
        const int* p = std::lower_bound(inner + outer[col], inner + outer[col + 1], row);
        pos[r * t.size() + c] = static_cast<int>(p - inner);
      }
    }
  }
}

void MesoModel::evaluate(const Eigen::VectorXd& q1, double load_factor, bool tangent,
                         Assembly& a, const Eigen::VectorXd* dq_p) {
  // Buffers kept from step to step: an explicit step allocates nothing of the model's size.
  dofs_.expand(q1, u1_);
  const Eigen::VectorXd& u0 = u_, &u1 = u1_;
  const int ne = static_cast<int>(mesh_.hexes.size());
  Eigen::VectorXd& fint = fint_;
  fint.setZero(dofs_.num_reduced());
  if (tangent) {
    if (pattern_stale_) build_pattern();
    a.K = pattern_;
    std::fill(a.K.valuePtr(), a.K.valuePtr() + a.K.nonZeros(), 0.0);
    if (dq_p) a.K_ap_dq = Eigen::VectorXd::Zero(num_active_);
  }
  double* vals = tangent ? a.K.valuePtr() : nullptr;
  const int points = hex8_points(settings_.integration);
  // The elements in kChunks fixed parts, each into its own force buffer, summed in order: the
  // same forces on any number of threads. A tangent is assembled on one thread.
  std::array<double, kChunks> hg{};
  const common::WorkSharing* sharing = tangent ? nullptr : sharing_;
  auto chunk = [&](int c) {
    Eigen::VectorXd& part = fint_part_[c];
    part.setZero(dofs_.num_reduced());
    Hex8Result res;
    for (int e = c * ne / kChunks; e < (c + 1) * ne / kChunks; ++e) {
      Nodes8 ue0, ue1;
      for (int k = 0; k < 8; ++k) {
        const int n = mesh_.hexes[e][k];
        ue0.col(k) = u0.segment<3>(3 * n);
        ue1.col(k) = u1.segment<3>(3 * n);
      }
      const YarnParams& mat = material(e);
      const size_t at = static_cast<size_t>(e) * points;
      hex8_evaluate(refs_[e], settings_, mat, ue0, ue1, &state_[at], tangent, res);
      std::copy_n(res.state.begin(), points, trial_.begin() + at);  // the element's points only
      std::copy_n(res.sigma.begin(), points, trial_sigma_.begin() + at);
      trial_work_[e] = res.work_increment;
      trial_hg_e_[e] = res.hourglass_energy;
      hg[c] += res.hourglass_energy;
      const auto& t = terms_[e];
      for (const Term& r : t) part[r.reduced] += r.coef * res.f[r.local];
      if (tangent) {
        const auto& pos = positions_[e];
        const size_t nt = t.size();
        for (size_t col = 0; col < nt; ++col)
          for (size_t r = 0; r < nt; ++r) {
            const int p = pos[r * nt + col];
            if (p >= 0) vals[p] += t[r].coef * t[col].coef * res.K(t[r].local, t[col].local);
          }
        if (dq_p)
          for (size_t col = 0; col < nt; ++col) {
            if (active_[t[col].reduced] >= 0) continue;
            const double dqc = (*dq_p)[t[col].reduced] * t[col].coef;
            if (dqc == 0.0) continue;
            for (size_t r = 0; r < nt; ++r) {
              const int row = active_[t[r].reduced];
              if (row >= 0) a.K_ap_dq[row] += t[r].coef * res.K(t[r].local, t[col].local) * dqc;
            }
          }
      }
    }
  };
  common::run_parts(sharing, kChunks, chunk);
  trial_hg_ = 0;
  for (int c = 0; c < kChunks; ++c) {
    fint += fint_part_[c];
    trial_hg_ += hg[c];
  }
  trial_form_energy_ = 0;
  if (!forms_.empty()) {
    const DriverH H0 = drivers(q_), H1 = drivers(q1);
    const int nn = dofs_.num_nodes();
    Eigen::VectorXd& fg = fg_;
    fg.setZero(3 * nn + 6);
    std::vector<Eigen::Triplet<double>>& kg = kg_;
    kg.clear();
    for (const auto& form : forms_)
      trial_form_energy_ += form->evaluate(u0, H0, u1, H1, tangent, fg, kg, sharing);
    for (int g = 0; g < 3 * nn + 6; ++g)
      if (fg[g] != 0.0)
        for (const DofTerm& d : generalized_terms(g)) fint[d.reduced] += d.coef * fg[g];
    if (tangent)
      for (const auto& t : kg)
        for (const DofTerm& r : generalized_terms(t.row())) {
          const int row = active_[r.reduced];
          if (row < 0) continue;
          for (const DofTerm& c : generalized_terms(t.col())) {
            const int col = active_[c.reduced];
            const double v = r.coef * c.coef * t.value();
            if (col >= 0)
              a.K.coeffRef(row, col) += v;
            else if (dq_p)
              a.K_ap_dq[row] += v * (*dq_p)[c.reduced];
          }
        }
  }
  a.internal_force_norm = fint.norm();
  a.residual = fint - load_factor * f_ext_;
}

const std::vector<DofTerm>& MesoModel::generalized_terms(int g) const {
  const int nn = dofs_.num_nodes();
  if (g < 3 * nn) return dofs_.terms(g / 3, g % 3);
  return driver_terms_[g - 3 * nn];
}

DriverH MesoModel::drivers(const Eigen::VectorXd& q) const {
  DriverH H;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 3; ++i) H(i, j) = q[dofs_.driver(i, j)];
  return H;
}

void MesoModel::add_form(std::shared_ptr<ExtraForm> form) {
  form->update(displacements(), drivers(q_));
  forms_.push_back(std::move(form));
  pattern_stale_ = true;
  Assembly a;
  evaluate(q_, 0.0, false, a);  // energy of the form at the converged state
  form_energy_ = trial_form_energy_;
}

void MesoModel::commit(const Eigen::VectorXd& q1, const Eigen::VectorXd& residual,
                       bool update_forms) {
  q_ = q1;
  dofs_.expand(q1, u_);
  reactions_ = residual;
  // evaluate() rewrites every element's trial entry: swapping is enough (no copy per step).
  std::swap(state_, trial_);
  std::swap(sigma_, trial_sigma_);
  for (double w : trial_work_) work_elastic_ += w;
  hourglass_energy_ = trial_hg_;
  internal_energy_ = work_elastic_ + hourglass_energy_;
  form_energy_ = trial_form_energy_;
  for (const auto& form : forms_) form->commit();
  if (update_forms) this->update_forms();
}

void MesoModel::update_forms() {
  if (forms_.empty()) return;
  const Eigen::VectorXd& u = displacements();
  const DriverH H = drivers(q_);
  bool changed = false;
  for (const auto& form : forms_) changed = form->update(u, H) || changed;
  if (changed) pattern_stale_ = true;
}

double MesoModel::transverse_modulus(int e) const {
  const int points = hex8_points(settings_.integration);
  const YarnParams& mat = material(e);
  double m = 0;
  for (int p = 0; p < points; ++p) {
    const YarnModuli t = yarn_tangent_moduli(mat, state_[static_cast<size_t>(e) * points + p].eps_k);
    m = std::max({m, t.Cn.bottomRightCorner<2, 2>().cwiseAbs().maxCoeff(), t.G.maxCoeff()});
  }
  return m;
}

Vec24 MesoModel::tangent_rows(int e, const Eigen::VectorXd& u, Hex8Result& res) const {
  const int points = hex8_points(settings_.integration);
  Nodes8 ue;
  for (int k = 0; k < 8; ++k) ue.col(k) = u.segment<3>(3 * mesh_.hexes[e][k]);
  const YarnParams& mat = material(e);
  hex8_evaluate(refs_[e], settings_, mat, ue, ue, &state_[static_cast<size_t>(e) * points], true,
                res);
  Vec24 r;
  for (int j = 0; j < 24; ++j) r(j) = res.K.row(j).cwiseAbs().sum();
  return r;
}

Eigen::VectorXd MesoModel::element_row_bound() const {
  const Eigen::VectorXd& u = displacements();
  const int ne = static_cast<int>(mesh_.hexes.size());
  element_rows_.resize(ne);
  rows_modulus_.resize(ne);
  // A tangent of every element (automatic differentiation), in kChunks parts summed in order.
  std::array<Eigen::VectorXd, kChunks> part;
  auto chunk = [&](int c) {
    Eigen::VectorXd& rows = part[c];
    rows.setZero(u.size());
    Hex8Result res;
    for (int e = c * ne / kChunks; e < (c + 1) * ne / kChunks; ++e) {
      element_rows_[e] = tangent_rows(e, u, res);
      rows_modulus_[e] = transverse_modulus(e);
      for (int a = 0; a < 8; ++a)
        for (int i = 0; i < 3; ++i) rows[3 * mesh_.hexes[e][a] + i] += element_rows_[e](3 * a + i);
    }
  };
  common::run_parts(sharing_, kChunks, chunk);
  Eigen::VectorXd rows = part[0];
  for (int c = 1; c < kChunks; ++c) rows += part[c];
  return rows;
}

int MesoModel::update_stiffened_rows(Eigen::VectorXd& rows, double growth) const {
  const int ne = static_cast<int>(mesh_.hexes.size());
  if (static_cast<int>(rows_modulus_.size()) != ne) return 0;  // no element_row_bound yet
  const Eigen::VectorXd& u = displacements();
  std::array<std::vector<std::pair<int, Vec24>>, kChunks> renewed;
  auto chunk = [&](int c) {
    renewed[c].clear();
    Hex8Result res;
    for (int e = c * ne / kChunks; e < (c + 1) * ne / kChunks; ++e) {
      const double m = transverse_modulus(e);
      if (!(m > growth * rows_modulus_[e])) continue;
      const Vec24 r = tangent_rows(e, u, res);
      renewed[c].emplace_back(e, r);
      rows_modulus_[e] = m;
    }
  };
  common::run_parts(sharing_, kChunks, chunk);
  int n = 0;
  for (const auto& list : renewed)
    for (const auto& [e, r] : list) {
      for (int a = 0; a < 8; ++a)
        for (int i = 0; i < 3; ++i)
          rows[3 * mesh_.hexes[e][a] + i] += r(3 * a + i) - element_rows_[e](3 * a + i);
      element_rows_[e] = r;
      ++n;
    }
  return n;
}

Eigen::VectorXd MesoModel::form_row_bound() const {
  Eigen::VectorXd rows = Eigen::VectorXd::Zero(3 * mesh_.nodes.size());
  for (const auto& form : forms_) form->add_row_bound(rows);
  return rows;
}

}  // namespace wovenform::meso
