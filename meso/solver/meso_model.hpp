#pragma once
/// The discrete meso problem: hexahedra of a HexMesh with one yarn law per yarn, the dof map
/// (periodic constraints or none), the prescribed reduced dofs, and the converged state.
/// Assembly goes into a sparsity pattern built once (active x active reduced dofs).
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <array>
#include <functional>
#include <memory>
#include <vector>

#include "common/work_sharing.hpp"
#include "meso/constraints/periodic_constraints.hpp"
#include "meso/elements/hex8.hpp"
#include "meso/mesh/hex_mesh.hpp"
#include "meso/solver/extra_form.hpp"

namespace wovenform::meso {

struct Assembly {
  Eigen::VectorXd residual;            ///< T^T (f_int - f_ext), all reduced dofs [N]
  Eigen::SparseMatrix<double> K;       ///< active x active tangent (full pattern) [N/mm]
  Eigen::VectorXd K_ap_dq;             ///< K_ap dq_p on active rows, when requested [N]
  double internal_force_norm = 0;      ///< |T^T f_int| over all reduced dofs [N]
};

class MesoModel {
 public:
  /// materials: one per yarn of the mesh (or one for all). prescribed: reduced dofs that the
  /// load path controls (fixed for the life of the model, the pattern depends on them).
  MesoModel(const HexMesh& mesh, std::vector<YarnParams> materials, Hex8Settings settings,
            bool periodic, std::vector<int> prescribed_dofs);
  MesoModel(const HexMesh& mesh, std::vector<YarnParams> materials, Hex8Settings settings,
            bool periodic, const std::function<std::vector<int>(const DofMap&)>& prescribe);

  const HexMesh& mesh() const { return mesh_; }
  const DofMap& dofs() const { return dofs_; }
  const Hex8Settings& settings() const { return settings_; }
  int num_active() const { return num_active_; }
  const std::vector<int>& active_index() const { return active_; }  ///< -1 if prescribed
  const std::vector<int>& prescribed() const { return prescribed_; }
  /// The prescribed dofs given by the caller (without the idle drivers of a non-periodic model).
  int num_user_prescribed() const { return num_user_prescribed_; }

  /// Converged reduced dofs q_n and nodal displacements u_n = T q_n (flat, 3 per node).
  const Eigen::VectorXd& q() const { return q_; }
  const Eigen::VectorXd& displacements() const { return u_; }
  /// External reduced load vector at full load (scaled by the load factor), default zero.
  Eigen::VectorXd& external_load() { return f_ext_; }

  /// Evaluates at the trial q1 from the converged state. With tangent, fills a.K (pattern
  /// values) and, when dq_p is given, a.K_ap_dq. Keeps the trial element state.
  void evaluate(const Eigen::VectorXd& q1, double load_factor, bool tangent, Assembly& a,
                const Eigen::VectorXd* dq_p = nullptr);
  /// Accepts the last evaluated trial state as converged at q1, with its residual T^T(f_int -
  /// f_ext) over all reduced dofs (the reactions at the prescribed ones).
  /// update_forms = false keeps the forms' couplings (contact pairs) until update_forms().
  void commit(const Eigen::VectorXd& q1, const Eigen::VectorXd& residual,
              bool update_forms = true);
  /// Re-searches the forms' couplings from the converged state (large sliding).
  void update_forms();

  /// Gershgorin bound of the tangent at the converged state: per node dof (flat, 3 per node)
  /// sum_e sum_j |K^e_ij| plus the forms' bounds [N/mm]. For explicit stability (mass scaling).
  Eigen::VectorXd stiffness_row_bound() const { return element_row_bound() + form_row_bound(); }
  /// The hexahedra's part of it (a tangent evaluation of every element) [N/mm]. Keeps each
  /// element's rows and its stiffest transverse modulus for update_stiffened_rows.
  Eigen::VectorXd element_row_bound() const;
  /// Between two element_row_bound calls a section can stiffen many times over (a crossover
  /// compacted by a jolt: K (Vf / Vf0)^n, or the crushing law's E(eps)), faster than the
  /// fictitious mass follows. Elements whose largest transverse tangent modulus at the converged
  /// state has grown by more than `growth` since their rows were taken get a new tangent, and
  /// their rows in `rows` (element_row_bound's vector) are replaced, in element order. Cheap: the
  /// yarn law's moduli at each point, a tangent only where one grew. Returns the number of
  /// elements renewed.
  int update_stiffened_rows(Eigen::VectorXd& rows, double growth) const;
  /// The forms' part of it for their current couplings (cheap: contact candidates) [N/mm].
  Eigen::VectorXd form_row_bound() const;
  /// Residual over all reduced dofs at the converged state: reactions at prescribed dofs [N].
  const Eigen::VectorXd& reactions() const { return reactions_; }

  /// Cauchy stress [MPa] at the converged state, per element and point: entry
  /// e * hex8_points(settings().integration) + p.
  const std::vector<Eigen::Matrix3d>& stresses() const { return sigma_; }
  double internal_energy() const { return internal_energy_; }  ///< [mJ], incl. hourglass
  double hourglass_energy() const { return hourglass_energy_; }  ///< [mJ]
  /// Element volumes at the converged state are not tracked; reference volumes [mm^3].
  double reference_volume(int e) const { return refs_[e].volume; }
  /// Sum of the trial values of the last evaluation (for diagnostics).
  double trial_hourglass_energy() const { return trial_hg_; }

  /// Adds a term to the residual (contact); its couplings join the pattern. The form is
  /// updated from the current converged state first.
  void add_form(std::shared_ptr<ExtraForm> form);
  /// Incremented whenever the sparsity pattern is rebuilt (the solver then re-analyses). The
  /// pattern is built at the first evaluation with a tangent after a change of the couplings.
  int pattern_version() const { return pattern_version_; }
  /// Energy stored in the forms at the converged state [mJ] (contact penalty energy).
  double form_energy() const { return form_energy_; }
  /// Drivers H at the reduced dofs q.
  DriverH drivers(const Eigen::VectorXd& q) const;
  /// Threads lent by the loop over the load cases (common::WorkSharing): an evaluation without
  /// tangent and element_row_bound run their element loops in kChunks fixed parts on them
  /// (parts summed in order: the same results on any number of threads), and the contact its
  /// slaves.
  void share_work(const common::WorkSharing* sharing) { sharing_ = sharing; }
  static constexpr int kChunks = 4;

 private:
  /// The elements' dof terms (once, at construction).
  void build_terms();
  /// The sparsity pattern and each element's positions in it; called by evaluate() with a
  /// tangent when pattern_stale_ (set at construction, add_form and a change of couplings).
  void build_pattern();
  struct Term { int local; int reduced; double coef; };
  const common::WorkSharing* sharing_ = nullptr;
  std::array<Eigen::VectorXd, kChunks> fint_part_;  // evaluate()'s per-part element forces
  HexMesh mesh_;
  std::vector<YarnParams> materials_;
  Hex8Settings settings_;
  DofMap dofs_;
  std::vector<int> prescribed_;
  std::vector<int> active_;
  int num_active_ = 0;
  int num_user_prescribed_ = 0;
  std::vector<Hex8Reference> refs_;
  std::vector<std::vector<Term>> terms_;      // per element
  std::vector<std::vector<int>> positions_;   // per element, terms x terms, -1 if not active
  Eigen::SparseMatrix<double> pattern_;
  Eigen::VectorXd q_, f_ext_, reactions_;
  Eigen::VectorXd u_;                          // T q_, kept with q_
  Eigen::VectorXd u1_, fint_, fg_;             // evaluate()'s buffers
  std::vector<Eigen::Triplet<double>> kg_;
  // Per element and point, the element's points consecutive (the explicit step streams them).
  std::vector<YarnPointState> state_, trial_;
  /// element_row_bound's rows per element (24 each) and largest transverse modulus [N/mm, MPa].
  mutable std::vector<Vec24> element_rows_;
  mutable std::vector<double> rows_modulus_;
  /// Row sums |K^e_ij| of element e's tangent at the converged state u (res: scratch) [N/mm].
  Vec24 tangent_rows(int e, const Eigen::VectorXd& u, Hex8Result& res) const;
  /// The yarn law of element e (one for all, or its yarn's).
  const YarnParams& material(int e) const {
    return materials_.size() == 1 ? materials_[0] : materials_[mesh_.hex_yarn[e]];
  }
  /// Largest transverse tangent modulus over element e's points at the converged state [MPa].
  double transverse_modulus(int e) const;
  std::vector<Eigen::Matrix3d> sigma_, trial_sigma_;
  std::vector<double> trial_work_, trial_hg_e_;
  double internal_energy_ = 0, hourglass_energy_ = 0, trial_hg_ = 0, work_elastic_ = 0;
  std::vector<std::shared_ptr<ExtraForm>> forms_;
  /// Reduced terms of a generalized dof (node dof or driver), without allocation.
  const std::vector<DofTerm>& generalized_terms(int g) const;
  std::vector<std::vector<DofTerm>> driver_terms_;  // the 6 drivers, one term each
  int pattern_version_ = 0;
  bool pattern_stale_ = true;
  double form_energy_ = 0, trial_form_energy_ = 0;
};

}  // namespace wovenform::meso
