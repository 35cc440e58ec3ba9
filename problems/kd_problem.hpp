#pragma once
/// The kino-dynamic (KD) and actuation-aware kino-dynamic (AAKD) trajectory optimisations of the paper
/// ("Kino-Dynamic Planning"), built on the generic NLP layer (optimizer/).
///
/// Decision variables per knot k (one variable set per group, knot-major inside the set):
///   q_k     (nv)    configuration in a chart around the reference: [δθ (base rotation, body frame, rad),
///                   p_WB (m, world), joint angles]; the base orientation is R_ref,k · exp(δθ), singularity-free
///                   through flips because the chart centre follows the reference rotation
///   v_k     (nv)    [ω_B, v_B, q̇] (base frame)
///   r, ṙ, r̈ (3 each) CoM position, velocity, acceleration (world)
///   h, ḣ    (3 each) centroidal angular momentum and its rate (world axes, about the CoM)
///   c_i, f_i (3 per foot contact) contact positions and forces (world)
///   τ̃       (AAKD) the approximate joint torques, one per (knot, joint) with a torque model, in units of the
///                   joint's torque limit at standstill: the envelope bounds them, an equality ties them to the model
/// Constraint sets (each a class in kd_constraints.cpp): centroidal dynamics, kinematic agreement (r = CoM(q),
/// c_i = FK_i(q), h = A_CAM(q) v), backward-Euler integration, stationary stance contacts, linearised friction
/// pyramid, terrain (bounds), terminal set (bounds) and, for AAKD, the torque model τ̃ = τ/s and the actuator
/// envelope on τ̃, with the approximate torques τ ≈ −Sⱼ Σ J_c,iᵀ f_i with leg Jacobians linearised in hip yaw,
/// hip ab/ad and ankle (plus, with actuator_inertia, M v̇ + h: linearised at stance knots, exact at flight knots).
#include <memory>
#include <string>
#include <vector>

#include "models/actuators.hpp"
#include "models/model.hpp"
#include "optimizer/ipopt_solver.hpp"
#include "optimizer/nlp_problem.hpp"
#include "problems/motion_spec.hpp"
#include "trajectories/trajectory.hpp"

namespace aakd {

/// The contact schedule on the knot grid and the reference motion of the motion selector.
struct KnotPlan {
  int num_knots = 0;
  double dt = 0;
  std::vector<int> contacts;                  ///< model.contacts indices of the foot contacts (dim n_c)
  std::vector<int> phase_of_knot;             ///< index into spec.phases; knot k > 0 takes the phase of (t_{k−1}, t_k]
  std::vector<std::vector<char>> stance;      ///< [k][i]: contact i carries force at knot k
  // Reference (motion selector): interpolation of the initial and terminal states; also the initial guess.
  std::vector<VecXd> q_ref;                   ///< dim nq per knot; its base orientation is the chart centre
  std::vector<VecXd> v_ref;                   ///< dim nv
  std::vector<Vec3d> com_ref, com_vel_ref, com_acc_ref, h_ref, hdot_ref;
  std::vector<VecXd> contact_p_ref, contact_f_ref;  ///< dim 3 n_c
  VecXd q_initial;                            ///< standing on the terrain, dim nq
  Mat3d R_terminal;                           ///< target base orientation at touchdown
};

/// Builds the schedule and reference; throws InputError when the spec does not fit the model (unknown joint or
/// contact name, a phase layout the selector cannot interpolate).
KnotPlan make_knot_plan(const Model& model, const MotionSpec& spec);

/// Per leg: the joints from the base to the foot and the foot's contacts (for the AAKD torque map).
struct LegChain {
  std::string foot;
  std::vector<int> joints;         ///< joint indices, base to foot
  std::vector<char> linearised;    ///< per joint: hip yaw, hip ab/ad and ankle are linearised (paper)
  std::vector<int> contact_slots;  ///< indices into KnotPlan::contacts
};
std::vector<LegChain> leg_chains(const Model& model, const KnotPlan& plan);

/// Handles of the NLP's variable sets (one set per group, knot-major).
struct KdVariables {
  VariableId q, v, com, com_vel, com_acc, h, hdot, contact_p, contact_f;
  VariableId tau;  ///< AAKD only: one per torque_pairs entry, in units of the joint's torque scale
};

/// A joint at a knot whose approximate torque AAKD bounds (kd_constraints.hpp, torque_pairs).
/// Backward Euler applies knot k's force and acceleration over the whole interval (t_{k−1}, t_k], so a stance knot's
/// torques can also be bounded at the interval's start: the configuration and velocity of knot k − 1. Without that,
/// a push-off can end each interval in a stretched leg that carries its force cheaply (motion-spec.md).
struct TorquePair {
  int knot;                ///< whose force and v̇ the torque carries
  int joint;
  int configuration_knot;  ///< whose configuration and velocity: knot, or knot − 1 at an interval's start
};

/// Where the AAKD torque model is linearised, per knot: the leg Jacobians in hip yaw, hip ab/ad and ankle, and the
/// inertial term M(q̄) v̇ + h(q̄, v̄) of stance knots (flight knots use the exact M(q) v̇ + h(q, v)). The first solve
/// uses the reference (the paper); refinement rounds the last solution.
struct TorqueLinearisation {
  std::vector<VecXd> q;  ///< dim nq each
  std::vector<VecXd> v;  ///< dim nv each
};

/// What AAKD's refinement (plan_motion) feeds into the next solve, per knot.
struct TorqueModelCorrection {
  TorqueLinearisation linearisation;
  std::vector<double> bus_voltage_V;  ///< bus voltage of each knot's envelope
};

/// The assembled NLP with handles to its variable sets.
class KdProblem {
 public:
  /// `actuators` (and `bus_voltage_V`) are used for AAKD; pass nullptr for KD. `correction` (AAKD, optional)
  /// replaces the uniform voltage and the zero torque offsets.
  KdProblem(const Model& model, const MotionSpec& spec, const JointActuatorModel* actuators, double bus_voltage_V,
            const TorqueModelCorrection* correction = nullptr);

  Problem& nlp() { return nlp_; }
  const Problem& nlp() const { return nlp_; }
  const KnotPlan& knots() const { return plan_; }
  const std::vector<LegChain>& legs() const { return legs_; }

  const KdVariables& ids() const { return ids_; }

  /// The configuration (dim nq) of knot k from the chart coordinates x_q (dim nv).
  VecXd configuration(int k, const Eigen::Ref<const VecXd>& x_q) const;

  /// The approximate (paper eq. τ ≈ −Sⱼ Σ Jᵀ f, linearised) leg joint torques at knot k for chart coordinates x_q and
  /// the contact forces (dim 3 n_c); joints not on a leg get 0. dim n.
  VecXd approximate_torques(int k, const VecXd& x_q, const VecXd& forces) const;

  /// A trajectory of the solution (or any point x): one sample per knot.
  Trajectory to_trajectory(const Eigen::VectorXd& x, const TrajectoryMetadata& metadata) const;

  const TorqueLinearisation& linearisation() const { return linearisation_; }
  /// AAKD: what each torque variable stands for, and each joint's unit of them (N·m); empty for KD.
  const std::vector<TorquePair>& torque_pairs() const { return torque_pairs_; }
  const VecXd& torque_scale() const { return torque_scale_; }

  /// Sets the initial point to x with the torque variables (AAKD) at the torque model's value there.
  void start_from(const VecXd& x);

 private:
  const Model& model_;
  const MotionSpec& spec_;
  KnotPlan plan_;
  std::vector<LegChain> legs_;
  TorqueLinearisation linearisation_;  // read by the actuator rows at every evaluation
  std::vector<TorquePair> torque_pairs_;  // AAKD: what the torque variables stand for
  VecXd torque_scale_;                    // AAKD: the unit of each joint's torque variables (N·m), dim n
  Problem nlp_;
  KdVariables ids_;
};

/// One solve of the AAKD refinement (the first is the paper's single solve), for the record: where its torque model
/// missed the exact inverse dynamics most and how far the solution moved from the previous one.
struct RefinementRound {
  double model_error_Nm = 0;     ///< max over knots and joints of |exact inverse dynamics − the model's τ|
  int worst_knot = -1;           ///< where that maximum sits
  int worst_joint = -1;          ///< model joint index
  double base_force_N = 0;       ///< max over stance knots k > 0 of |the exact base force the forces leave unexplained|
  double base_moment_Nm = 0;     ///< and of the moment (about the base origin)
  double max_joint_step_rad = 0; ///< max |Δq| of a joint angle from the previous solution (0 for the first solve)
  double min_bus_voltage_V = 0;  ///< lowest envelope voltage this solve used
  int iterations = 0;            ///< Ipopt iterations of this solve
  double wall_time_s = 0;        ///< and its wall time
};

struct PlanResult {
  SolveResult solve;       ///< the last solve; iterations and wall_time_s summed over the refinement rounds
  Trajectory trajectory;   ///< filled when the solve succeeded
  int refinement_rounds = 0;         ///< AAKD re-solves with a corrected torque model (spec.solver.torque_refinements)
  double torque_model_error_Nm = 0;  ///< max over knots and joints of |exact inverse dynamics − the plan's tau|
  std::vector<RefinementRound> rounds;  ///< AAKD: the first solve, then one entry per refinement round that solved
  std::string refinement_failure;       ///< the summary of a refinement round that did not solve ("" if none)
};

/// Solves the spec's planning problem. `progress` is called once per Ipopt iteration.
PlanResult plan_motion(const Model& model, const MotionSpec& spec, const ActuatorSet& actuators,
                       const ProgressCallback& progress = {});

}  // namespace aakd
