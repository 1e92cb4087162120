#pragma once
/// Yarn-to-yarn contact (FORMULATION.md §2 "Contact"): node-to-surface, two passes (every yarn
/// is slave against the surfaces of all the others, and master for them), penalty normal law
/// with a C1 ramp over a small activation distance, Coulomb friction by an elastic predictor /
/// return map on the tangential force (a stick stiffness, then slip at mu p).
/// Candidate pairs (slave node, master quad, periodic image) come from an axis-aligned bounding
/// volume tree of the master faces in the current configuration, rebuilt after every
/// converged increment (large sliding). At every evaluation each master body (a yarn with its
/// periodic images: one tube across the cell's border) gives the node its signed distance: the
/// closest point of its candidate faces, on the side given by the normal there. Inside a face
/// that is the bilinear projection; beyond its border, the closest point of its edges, whose
/// side is taken from the normals of the faces meeting there (a face's own plane alone puts a
/// point outside a convex edge behind the other face). So the gap, and the penalty energy, stay
/// continuous when a node slides round a convex edge such as a lens tip, and when it sinks below
/// a valley between two faces where no face projects it. Behind a free border edge (an open
/// surface, as in the block tests) the projection with a 2 % tolerance past the border gives
/// the depth. The most engaged body is the contact.
/// Tangent: normal part k J^T n n^T J, on an edge the turning of the normal, friction part
/// consistent with the return map (hence unsymmetric); the curvature terms (order p / face
/// size, p the contact force) are left out.
/// Distant slaves are not re-examined at every evaluation: when every candidate of a slave is
/// clear of the force window by a distance c (in front of its plane beyond the ramp, behind it
/// beyond the depth window, or beside it beyond the search window, each with the face's warp),
/// the slave cannot have a force until the nodes have moved, relative to it, by c / L (L bounds
/// how fast those distances change with the motion of the five nodes, from the face's size and
/// shape). The relative motion since the examination is bounded by the path of the nodes'
/// fluctuation u - H X (the slave's and the fastest node of its candidate faces) and of the
/// drivers H times the pair's reference distance; until it reaches that budget the slave is
/// skipped (no force, as a full examination would find). A Newton trial far from the converged
/// state wakes the slaves it reaches. Skipping changes nothing but the projections' warm starts.
/// Within an examination the last contact's face comes first; once a face of a body projects
/// the node, the body's other faces that cannot come nearer than its hit (their distance
/// bounded from the centroid's plane, the warp and the circumradius) are passed over: the
/// valley rule is off for such a body, so only a nearer point could change its hit.
/// Smoothed master surfaces (settings.smooth_surfaces): a face whose yarn surface is a regular
/// quad grid around it (its eight neighbours, across the cell's cut as well: the images) is the
/// tensor-product Catmull-Rom patch of that 4 x 4 net instead of its bilinear quad. The patches
/// pass through the nodes and join with a continuous tangent plane, so a node sliding over a
/// yarn sees a continuous surface and normal (the faceted surface turns its normal by the facet
/// angle at each edge, and a pressed node jumps from one face's normal to the next). The gap is
/// the distance to the closest point of the patch, the force on the net's nodes -p n B_i (B_i
/// the patch weights there, which sum to one), hence the gradient of the penalty energy as on
/// the faceted surface. A face without the full net (an open surface's border) stays bilinear
/// with the edge rules above. The distant-slave bound takes the patch's distance from the
/// bilinear quad (at most 1.25/8 of the net's largest second difference along the face plus
/// 1/8 across it) into the face's warp and radius.
/// Units mm, N.
#include <array>
#include <vector>

#include "meso/mesh/hex_mesh.hpp"
#include "meso/solver/extra_form.hpp"

namespace wovenform::meso {

struct ContactSettings {
  double penalty_N_mm3 = 1e3;   ///< normal penalty per unit slave area eps_n [N/mm^3]
  /// Stiffening of the normal law with the penetration d = -g: dp/dd = k exp(d / d_s), the
  /// contact of two fibre bundles stiffening as their surface layers pack (d_s [mm]; <= 0: linear,
  /// dp/dd = k). Keeps pressed crossovers shallow with a penalty sized to the soft yarn.
  double stiffening_depth_mm = 0;
  double ramp_mm = 0.0;         ///< activation distance delta: force starts at gap delta [mm]
  double friction = 0.2;        ///< Coulomb coefficient mu [-]
  double tangential_ratio = 1.0;  ///< stick stiffness k_t = ratio * k_n [-]
  double search_margin_mm = -1;   ///< candidate distance; < 0: the mean surface edge length
  bool periodic = true;         ///< search the in-plane periodic images of the master faces
  bool two_pass = true;         ///< false: only yarns of higher index are slaves (one pass)
  /// Deeper "penetrations" are ignored (the far side of a thin yarn); < 0: a quarter of the
  /// search margin. Keep it well below the thinnest yarn section that matters.
  double max_depth_mm = -1;
  /// Stress-free start (as an initial-interference adjustment): a slave that is engaged in the
  /// reference state (gap g0 < start_gap_fraction * ramp, or penetrating when there is no ramp)
  /// gets a constant gap offset so that it starts at g = start_gap_fraction * ramp: the
  /// crossovers keep a contact stiffness k (1 - fraction) at rest (no free yarns) but carry
  /// only the force k ramp (1 - fraction)^2 / 2 instead of the pre-load of the meshed gap.
  bool stress_free_start = false;
  double start_gap_fraction = 0.95;
  /// Master faces as Catmull-Rom patches of their 4 x 4 nets where the net is complete (class
  /// comment); false: bilinear faces.
  bool smooth_surfaces = false;
};

/// Diagnostics at the converged state.
struct ContactReport {
  int candidates = 0;            ///< (slave, face, image) candidates
  int active = 0, sticking = 0, slipping = 0;
  int adjusted = 0;               ///< slaves with a stress-free-start gap offset
  double max_offset_mm = 0;       ///< largest such offset [mm]
  double max_penetration_mm = 0;  ///< max(-g) over active slave nodes, g with its offset (>= 0)
  double normal_force_N = 0;      ///< sum of the normal forces p
  double tangential_force_N = 0;  ///< sum of |t|
  double stored_energy_mJ = 0;    ///< penalty energy (normal + tangential spring)
  double dissipation_mJ = 0;      ///< cumulated frictional dissipation
  Eigen::Vector3d total_force_on_slaves = Eigen::Vector3d::Zero();  ///< sum p n + t [N]
};

class YarnContact : public ExtraForm {
 public:
  YarnContact(const HexMesh& mesh, ContactSettings settings);

  bool update(const Eigen::VectorXd& u, const DriverH& H) override;
  const std::vector<std::vector<int>>& couplings() const override;
  double evaluate(const Eigen::VectorXd& u0, const DriverH& H0, const Eigen::VectorXd& u1,
                  const DriverH& H1, bool tangent, Eigen::VectorXd& f,
                  std::vector<Eigen::Triplet<double>>& K,
                  const common::WorkSharing* sharing = nullptr) override;
  void commit() override;

  /// Adds a Gershgorin bound of the contact stiffness (normal penalty and stick spring) to the
  /// per node dof row sums `rows` (flat, 3 per node) for the current candidates [N/mm].
  void add_row_bound(Eigen::VectorXd& rows) const override;

  /// At the converged state (after commit).
  const ContactReport& report() const { return report_; }
  /// Slave examinations skipped as distant (see the class comment) and made, since the start.
  long skipped_examinations() const { return skipped_; }
  long examinations() const { return examined_; }
  const ContactSettings& settings() const { return settings_; }
  int num_slave_nodes() const { return static_cast<int>(slaves_.size()); }

  /// Normal gap of a point x to a master face (outward normal, bilinear projection) [mm], and
  /// the local coordinates. Returns false when the projection falls outside (or its
  /// Gauss-Newton iteration does not settle). The iteration starts from `start` (the last foot
  /// point of the pair: one or two iterations instead of four to six from the centre) and, when
  /// it does not settle from there, again from the centre.
  static bool project(const std::array<Eigen::Vector3d, 4>& x, const Eigen::Vector3d& p,
                      double& gap, Eigen::Vector2d& xi, Eigen::Vector3d& normal,
                      const Eigen::Vector2d& start = Eigen::Vector2d::Zero());
  /// Signed distance of a point p to the border edges of a master face [mm]: positive in
  /// front of the face (the side of its outward normal at the closest border point), negative
  /// behind; the closest point's local coordinates, the unit normal n with gap = n . (p - q);
  /// edge: the unit direction of the edge when the closest point lies inside it, zero at a
  /// corner; edges: the edge of the closest point (k: node k to k+1), and at a corner the other
  /// edge there (else -1). False for a degenerate face.
  static bool edge_gap(const std::array<Eigen::Vector3d, 4>& x, const Eigen::Vector3d& p,
                       double& gap, Eigen::Vector2d& xi, Eigen::Vector3d& normal,
                       Eigen::Vector3d& edge, std::array<int, 2>& edges);
  /// The closest point of p on the Catmull-Rom patch of a 4 x 4 net (slot (i, j) = (i + 1) +
  /// 4 (j + 1), i, j in -1..2; the face is the span of slots (0, 0), (1, 0), (1, 1), (0, 1),
  /// local coordinates in [-1, 1]^2): gap along the patch's unit normal (the orientation of the
  /// bilinear face of the same corners), local coordinates, normal. False as project().
  /// dn_dp (if given): the turning of the normal at the foot with p (the patch's curvature).
  static bool project_patch(const std::array<Eigen::Vector3d, 16>& net, const Eigen::Vector3d& p,
                            double& gap, Eigen::Vector2d& xi, Eigen::Vector3d& normal,
                            const Eigen::Vector2d& start = Eigen::Vector2d::Zero(),
                            Eigen::Matrix3d* dn_dp = nullptr);
  /// The 16 patch weights at xi (slot order of project_patch); they sum to one.
  static std::array<double, 16> patch_weights(const Eigen::Vector2d& xi);
  /// Faces that are smoothed patches (their net complete), of all faces.
  int smoothed_faces() const;

 private:
  struct Face {
    std::array<int, 4> nodes;
    int yarn;
    std::array<bool, 4> free_edge = {};  ///< edge k (node k to k+1) bounds an open surface
    std::array<int, 4> neighbour = {-1, -1, -1, -1};  ///< face across edge k (same yarn), or -1
    /// The nodes that place the surface: the 4 corners (bilinear), or the 16 of the patch's net
    /// (smooth), each at its node's position plus shift (in cell vectors: the image across the
    /// cut that continues this face).
    int net_size = 4;
    std::array<int, 16> net{};
    std::array<std::array<int, 2>, 16> net_shift{};
  };
  /// The nets of the faces whose yarn surface is a regular grid around them (smooth_surfaces).
  void build_nets(const HexMesh& mesh);
  /// A face at the displacements of the evaluation, in the cell (no periodic shift).
  struct FaceGeometry {
    std::array<Eigen::Vector3d, 4> x;  ///< corners [mm]
    Eigen::Vector3d centre;            ///< centroid [mm]
    Eigen::Vector3d normal;            ///< unit normal of the diagonals (zero if degenerate)
    double ndn = 0;                    ///< |diagonal a x diagonal b| [mm^2]
    double da = 0, db = 0;             ///< diagonal lengths [mm]
    double r2 = 0;                     ///< squared circumradius about the centroid [mm^2]
    double warp = 0;  ///< largest distance of the surface from the centroid's plane [mm]
    double dev = 0;   ///< bound of the patch's distance from the bilinear quad (0: bilinear) [mm]
    std::array<Eigen::Vector3d, 16> net;  ///< smooth faces: the net's points [mm]
  };
  /// geo_ of every face at displacements u and image vectors cx, cy (once per evaluation: each
  /// face is a candidate of about a dozen slaves). For a smooth face r2 and warp include dev.
  void face_geometry(const Eigen::VectorXd& u, const Eigen::Vector3d& cx, const Eigen::Vector3d& cy);
  struct Slave {
    int node, yarn;
    double area;  ///< tributary reference area [mm^2]
  };
  struct Candidate {
    int slave, face, sx, sy;
  };
  /// Closest point of a slave on a master face.
  struct Hit {
    int candidate = -1;
    double gap = 0;  ///< signed distance without the offset [mm]
    Eigen::Vector2d xi = Eigen::Vector2d::Zero();
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< unit, from the closest point to the slave
    bool on_border = false;  ///< on the face's border edges (normal turns with the slave)
    Eigen::Vector3d edge = Eigen::Vector3d::Zero();  ///< on_border: unit edge, zero at a corner
  };
  /// The contact of slave s at (u, shift vectors cx, cy), after face_geometry(u): the hit of the
  /// most engaged master body (rule in the class comment) whose gap with the offset is within
  /// the window; candidate -1 if none.
  /// budget (if given): the relative motion of the nodes that leaves the slave without a force
  /// (class comment); 0 when a candidate is within reach of the force window.
  Hit closest(int s, const Eigen::VectorXd& u, const Eigen::Vector3d& cx,
              const Eigen::Vector3d& cy, double* budget = nullptr) const;
  /// evaluate()'s slaves in kParts fixed parts, each listing the forces of its active slaves.
  static constexpr int kParts = 16;  // slaves differ in cost (pressed or distant): small parts
  struct SlaveForce {
    int slave, candidate;
    std::array<double, 16> N;  ///< weights of the face's net nodes at the foot point
    Eigen::Vector3d F;         ///< contact force on the slave [N]
  };
  /// The weights of face f's net nodes at xi (bilinear shape functions or patch weights).
  std::array<double, 16> weights(int f, const Eigen::Vector2d& xi) const;
  struct Part {
    std::vector<SlaveForce> forces;
    double energy = 0;
    long skipped = 0, examined = 0;
  };
  std::array<Part, kParts> parts_;
  /// What every slave of an evaluation shares: the image shift vectors at H1 [mm], |H1 - H0|.
  struct Step {
    Eigen::Vector3d cx, cy;
    double dH;
  };
  /// Slave s in evaluate() (after fluctuation_change and face_geometry): its trial state, sleep,
  /// force (into the part) and, if K, its tangent; returns its energy [mJ].
  double examine(int s, const Eigen::VectorXd& u0, const DriverH& H0, const Eigen::VectorXd& u1,
                 const DriverH& H1, const Step& step, std::vector<Eigen::Triplet<double>>* K,
                 Part& part);
  /// Change of each node's fluctuation u - H X between two states, into node_move_, and its
  /// largest value on each face, into face_move_ [mm].
  void fluctuation_change(const Eigen::VectorXd& u0, const DriverH& H0, const Eigen::VectorXd& u1,
                          const DriverH& H1);
  /// Bound of the motion of slave s relative to its candidates between the converged and the
  /// trial state (after fluctuation_change), with the pairs' reference reach [mm].
  double relative_move(int s, double reach, double dH) const;
  struct PointState {
    Eigen::Vector3d t = Eigen::Vector3d::Zero();  ///< tangential force on the slave [N]
    Eigen::Vector3d F = Eigen::Vector3d::Zero();  ///< total contact force on the slave [N]
    double energy = 0, dissipation = 0, gap = 0;
    double stiffness_factor = 1;  ///< dp/dd over the penalty at the gap (stiffening law) [-]
    bool active = false, slip = false;
  };

  ContactSettings settings_;
  std::vector<Eigen::Vector3d> X_;
  double Lx_ = 0, Ly_ = 0;
  int num_nodes_ = 0;
  std::vector<Face> faces_;
  std::vector<Slave> slaves_;
  std::vector<Candidate> candidates_;              ///< sorted by slave
  std::vector<FaceGeometry> geo_;                  ///< face_geometry of the last evaluation
  /// Last settled foot point per candidate: the start of its next projection (a cache; the
  /// foot moves little from one step to the next). Reset when the candidates change.
  mutable std::vector<Eigen::Vector2d> foot_;
  std::vector<int> first_;                         ///< candidates of slave s: [first_[s], first_[s+1])
  mutable std::vector<std::vector<int>> groups_;   ///< couplings(), built when asked for
  mutable bool groups_stale_ = true;
  mutable Eigen::VectorXd row_bound_;              ///< add_row_bound's sums, built when asked for
  mutable bool row_bound_stale_ = true;            ///< the candidates changed since
  /// Stiffness factor of each slave in row_bound_ (the committed factor when it was built;
  /// rebuilt when a slave's committed factor outgrows it by 10 %).
  mutable std::vector<double> bound_factor_;
  /// A distant slave: skipped while moved + its relative motion in the trial < budget [mm];
  /// moved sums the motions of the commits since the examination (and of the examined trial).
  struct Sleep {
    double budget = 0, moved = 0, reach = 0;
  };
  std::vector<Sleep> sleep_;
  /// Per slave: its last contact's candidate, relative to first_ (-1: none since the search),
  /// examined first by closest() (written there: one slave per thread).
  mutable std::vector<int> last_hit_;
  std::vector<double> trial_move_;             ///< relative_move of the last evaluation
  std::vector<double> node_move_, face_move_;  ///< fluctuation_change of the last evaluation
  long skipped_ = 0, examined_ = 0;
  std::vector<PointState> state_, trial_;
  std::vector<double> offset_;                     ///< gap offset per slave [mm] (stress-free start)
  ContactReport report_;
};

}  // namespace wovenform::meso
