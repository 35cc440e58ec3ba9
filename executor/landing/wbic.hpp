#pragma once
/// Whole-body impulse control (Kim et al. 2019, Cheetah-Software's WBIC; reference/wbic-mpc.md §1) with the MIT
/// Humanoid's task set (paper, "Task Setup of Whole-Body Impulse Control"). One tick:
///
///   1. kinematic null-space prioritisation (plain pseudo-inverses) → joint position and velocity commands;
///   2. acceleration prioritisation with dynamically consistent inverses J̄ = M⁻¹Jᵀ(JM⁻¹Jᵀ)⁺, starting from the
///      contact constraint J_c q̈ = −J̇_c v → q̈_cmd;
///   3. a QP over floating-base acceleration and reaction-force corrections z = [δ_fb (6); δ_f (3 n_c)]:
///        min ½ W_fb‖δ_fb‖² + ½ W_rf‖δ_f‖²
///        s.t. floating-base rows of  M (q̈_cmd + [δ_fb; 0]) + h = J_cᵀ (f_des + δ_f)
///             friction pyramid and 0 ≤ f_z ≤ f_z,max on f_des + δ_f, per contact point;
///             optionally τ_min ≤ τ_j ≤ τ_max for the joints a contact force acts on (τ_j affine in z), so that
///             a leg at its torque limit sheds load to the others instead of being clipped by its driver (a
///             departure from Cheetah's WBIC, which leaves the limits to the drivers); without them if infeasible;
///   4. τ = joint rows of M q̈ + h − J_cᵀ f (full inverse dynamics); the driver's joint PD runs on top.
///
/// Tasks, each optional, in priority order: body orientation → CoM position → centroidal angular velocity
/// (J_CM = I_CM⁻¹ A_CM, velocity tracking only) → joint posture. The landing uses orientation → CoM → posture (or
/// the paper's orientation → CM → posture: LandingMiddleTask), the takeoff orientation → CoM → posture.
/// Rank-deficient contact sets (toe + heel of one foot: 6 rows, 5 independent)
/// are handled by thresholded pseudo-inverses (eigenvalues below a relative threshold are dropped), never by a
/// Cholesky of J M⁻¹ Jᵀ. The CM task enters the velocity recursion of stage 1 but not the position one: a position
/// error has no meaning for momentum (reference/wbic-mpc.md §6, option b).
///
/// Frames: contact forces are world-frame forces exerted by the ground on the robot; ω targets are world frame.
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "models/dynamics.hpp"
#include "optimizer/qp_dense.hpp"

namespace aakd {

/// The most rows a WBIC task or the stacked contacts may have (3 per foot contact point; the posture task one per
/// joint): the bound of its projections' fixed-capacity matrices.
inline constexpr int kMaxProjectionRows = 24;
/// The most velocity coordinates (nv) a model may have for the WBIC: with it every workspace whose size follows the
/// contact set has a compile-time capacity, so that a touchdown or a heel lifting resizes it in place (before: 58
/// heap allocations on the touchdown tick, session 9).
inline constexpr int kMaxVelocities = 32;
/// The most contact points of one tick, and their forces (3 × points, in the object: a new contact set allocates
/// nothing).
inline constexpr int kMaxContactPoints = kMaxProjectionRows / 3;
using ContactForces = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxContactPoints>;
/// A per-joint vector of the command, in the object (a command switching it between empty and n allocates nothing).
using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxVelocities, 1>;

struct WbicGains {
  double kp_orientation = 100, kd_orientation = 20;  ///< 1/s², 1/s (acceleration-level task gains)
  double kp_com = 100, kd_com = 20;                  ///< 1/s², 1/s
  double kd_centroidal = 10;                         ///< 1/s: ω̄ tracking only (no orientation term)
  double kp_posture = 100, kd_posture = 20;          ///< 1/s², 1/s
  double kp_joint = 40, kd_joint = 2;                ///< N·m/rad, N·m·s/rad: the driver's PD on top
};

struct WbicSettings {
  WbicGains gains;
  /// W_fb, on δ_fb in (m/s², rad/s²)². Cheetah's 0.1 against W_rf = 1 on newtons makes the QP give up the task
  /// accelerations rather than move a force (1 m/s² of base acceleration costs 0.1, the 25 N that would produce it on
  /// a 25 kg robot 625): the commanded (q̈, f) then violate the contact constraint, and in the drop test the humanoid
  /// tipped over its toes within 2 s. At 1000 the forces absorb the task corrections and it stands (docs/landing.md).
  double weight_floating_base = 1000;
  double weight_reaction_force = 1.0; ///< W_rf, on δ_f in N²
  /// μ of the friction pyramid, a margin below the floor's worst case (the campaign's 0.6): the pyramid's corners
  /// reach √2 μ, and stopping the spin's yaw saturated the feet. Spin campaign (50 trials, seeds 0–49 · 100–149, with
  /// the MPC at the same μ and the yaw reference's lead): 0.42 / 0.45 / 0.5 / 0.55 / 0.6 gave 92 · 94 / 90 · 92 /
  /// 96 · 96 / 98 · 94 / 94 · 92 %; WBIC 0.5 with MPC 0.6: 96 · 96, MPC 0.5 with WBIC 0.6: 96 · 92 %.
  double friction_coefficient = 0.5;
  double max_normal_force_N = 1500;   ///< f_z,max per contact point
  /// Relative eigenvalue threshold of the pseudo-inverses: eigenvalues of J Jᵀ (or J M⁻¹ Jᵀ) below this fraction of
  /// the largest count as zero. Toe + heel dependence leaves ~1e-16; a genuine direction is far above 1e-9.
  double pinv_relative_threshold = 1e-9;
};

/// The references of one tick. Sizes: contacts and f_des_W agree; joint vectors dim n.
struct WbicCommand {
  std::vector<int> contacts;     ///< model.contacts indices of the points in contact
  ContactForces f_des_W;         ///< 3 × contacts: desired reaction forces (world, on the robot), e.g. the MPC's

  bool track_orientation = true;
  Mat3d R_WB_des = Mat3d::Identity();
  Vec3d omega_W_des = Vec3d::Zero();      ///< torso angular velocity, world
  Vec3d omegadot_W_des = Vec3d::Zero();

  bool track_com = false;
  Vec3d com_W_des = Vec3d::Zero();
  Vec3d comdot_W_des = Vec3d::Zero();
  Vec3d comddot_W_des = Vec3d::Zero();

  bool track_centroidal = false;
  Vec3d centroidal_omega_W_des = Vec3d::Zero();    ///< average angular velocity I_CM⁻¹ k_G, world
  Vec3d centroidal_omegadot_W_des = Vec3d::Zero();

  bool track_posture = true;
  JointVector q_joint_des, qd_joint_des, qdd_joint_des;  ///< dim n (qd, qdd may be empty: zero)

  /// N·m, dim n, or empty (none): bounds on the feed-forward torque of every joint a contact force acts on (the
  /// legs in stance). The QP then moves forces and base acceleration to keep those torques inside them, instead of
  /// the drivers clipping each joint on its own; if it cannot, it solves without them (WbicOutput::torque_bounded).
  JointVector tau_min, tau_max;
};

struct WbicOutput {
  VecXd tau_ff;        ///< dim n: feed-forward joint torques, N·m
  VecXd q_joint_cmd;   ///< dim n: joint position command of the kinematic stage, rad
  VecXd qd_joint_cmd;  ///< dim n: joint velocity command, rad/s
  VecXd qdd_cmd;       ///< dim nv: task-prioritised acceleration before the QP correction
  VecXd qdd;           ///< dim nv: after the QP (q̈_cmd + [δ_fb; 0])
  ContactForces f_W;   ///< 3 × contacts: reaction forces after the QP correction (world)
  QpStatus qp_status = QpStatus::NumericalError;
  bool torque_bounded = false;  ///< the solution keeps the command's torque bounds
  bool solved() const { return qp_status == QpStatus::Solved; }
};


/// Preallocated WBIC for one model; compute() is the 500 Hz tick and allocates nothing, whatever its task and contact
/// sets (workspaces sized at construction or with compile-time capacities).
class Wbic {
 public:
  Wbic(const Model& model, WbicSettings settings = {});

  /// One tick at the (estimated) state q (dim nq), v (dim nv). Throws InputError on inconsistent command sizes.
  /// When the QP fails, the output carries its status and the torques of the unconstrained command (f = f_des).
  const WbicOutput& compute(const VecXd& q, const VecXd& v, const WbicCommand& command);

  const WbicOutput& output() const { return out_; }
  const WbicSettings& settings() const { return settings_; }
  WbicSettings& settings() { return settings_; }
  /// A matrix or vector of at most Rows × Cols entries, stored in the object (resizing within them allocates nothing).
  template <int Rows, int Cols>
  using CappedMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, Rows, Cols>;
  template <int Rows>
  using CappedVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, Rows, 1>;
  using RowsByVelocities = CappedMatrix<kMaxProjectionRows, kMaxVelocities>;  ///< a task's or the contacts' rows × nv
  using VelocitiesByRows = CappedMatrix<kMaxVelocities, kMaxProjectionRows>;  ///< nv × rows
  using RowsVector = CappedVector<kMaxProjectionRows>;

  /// The stacked contact Jacobian of the last tick (3·contacts × nv), for tests.
  const RowsByVelocities& contact_jacobian() const { return J_c_; }
  const MatXd& mass_matrix() const { return data_.M; }
  const VecXd& nonlinear_effects() const { return data_.nle; }

 private:
  struct Task {
    RowsByVelocities J;  ///< m × nv
    RowsVector Jdot_v;   ///< m
    RowsVector error;    ///< m, kinematic position error (unused when !in_position_stage)
    RowsVector xd_des;   ///< m
    RowsVector xdd_cmd;  ///< m
    bool in_position_stage = true;
  };
  void build_tasks(const VecXd& q, const VecXd& v, const WbicCommand& command);
  void kinematic_stage(const VecXd& q, const VecXd& v);
  void acceleration_stage(const VecXd& v);
  void solve_qp(const WbicCommand& command);
  /// One QP, with or without the torque rows of torque_rows_; false when it does not solve.
  bool solve_qp_rows(const WbicCommand& command, bool with_torque_rows);

  /// S of a projection: bounded at compile time, so that its eigen-decomposition (whose Householder workspace
  /// Eigen creates in every compute()) lives in the object instead of on the heap.
  using ProjectionMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxProjectionRows,
                                         kMaxProjectionRows>;
  /// The workspace of one null-space projection (the contacts' or a task's, in either stage). Each projection of a
  /// tick has its own, so that their sizes, which differ, stay put from tick to tick and nothing is reallocated.
  struct Projection {
    ProjectionMatrix S, S_pinv, V_scaled;  ///< V_scaled: S's eigenvectors over their eigenvalues
    Eigen::SelfAdjointEigenSolver<ProjectionMatrix> eig;
    RowsByVelocities Jpre;
    VelocitiesByRows Jbar, MinvJt;
    RowsVector rhs;  ///< the task's right-hand side before J̄
  };
  /// The QP over z = [δ_fb; δ_f] (DenseQp's fields, with capacities for every contact point and torque row).
  static constexpr int kFloatingBase = 6;            ///< the base's velocity coordinates (ω, v)
  static constexpr int kFrictionRowsPerContact = 5;  ///< f_z bounds, ±x and ±y pyramid faces (two-sided rows)
  static constexpr int kMaxQpVariables = kFloatingBase + kMaxProjectionRows;
  static constexpr int kMaxQpInequalities = kFrictionRowsPerContact * kMaxContactPoints + kMaxVelocities;
  struct QpWorkspace {
    CappedMatrix<kMaxQpVariables, kMaxQpVariables> H;
    CappedVector<kMaxQpVariables> g;
    CappedMatrix<kFloatingBase, kMaxQpVariables> A_eq;
    CappedVector<kFloatingBase> b_eq;
    CappedMatrix<kMaxQpInequalities, kMaxQpVariables> C;
    CappedVector<kMaxQpInequalities> l, u;
    void resize(int variables, int inequalities);
    DenseQpView view() const { return {H, g, A_eq, b_eq, C, l, u}; }
  };
  Projection& next_projection() { return projections_[static_cast<std::size_t>(projection_count_++)]; }
  /// Pseudo-inverse of the symmetric positive semidefinite p.S into p.S_pinv (thresholded eigen-decomposition).
  void pinv_psd(Projection& p);
  /// N ← N (I − J̄ J_pre): the null space below the projection p.
  void descend_null_space(const Projection& p);

  const Model& model_;
  WbicSettings settings_;
  Data<double> data_;
  Eigen::LLT<MatXd> llt_;
  MatXd M_inv_, N_, N_next_, N_step_, I_nv_;  // nv × nv: sized once
  RowsByVelocities J_c_;
  RowsVector Jc_dot_v_;
  VecXd dq_, qd_cmd_, qdd_;
  Mat3X<double> J_point_;
  std::vector<Task> tasks_;
  int task_count_ = 0;
  std::vector<Projection> projections_;  ///< the contacts' and each task's, in both stages
  int projection_count_ = 0;             ///< used this tick
  RowsVector f_des_;                     ///< dim 3·contacts: the command's forces, stacked
  VecXd tau_;                            ///< dim nv: the inverse dynamics of the result
  DenseQpSolver qp_;
  QpWorkspace qp_problem_;
  std::vector<int> torque_rows_;  ///< joints whose torque bounds enter the QP this tick
  VecXd tau_uncorrected_;         ///< dim n: joint torques of the command before the QP's correction
  int max_contacts_;
  WbicOutput out_;
};

/// Orientation error of the orientation task: the world-frame rotation vector taking R_WB to R_WB_des.
Vec3d orientation_error_W(const Mat3d& R_WB_des, const Mat3d& R_WB);

}  // namespace aakd
