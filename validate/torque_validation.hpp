#pragma once
/// The torque validator behind `aakd validate`: every joint's torque against its torque-speed envelope at the bus
/// voltage of that sample (battery droop from the total power), for plans and execution logs. docs/validate.md.
///
///   const TorqueValidation r = validate_torques(model, actuators, traj);
///   r.ok();                    // no violation beyond the tolerance
///   r.joints[j].worst_margin_Nm, r.joints[j].violations   // per joint, model order
///
/// Which torques are judged (`verdict_tau`):
///  - plans: the exact joint torques of the paper's eq. (joint-torque), τ = S_j (rnea(q, v, v̇) − Σ J_c,iᵀ f_i),
///    with the model's rotor inertia and the plan's contact forces at the model's contact points;
///  - logs: the torques in the log's `tau` channel (what the actuators produced); the inverse-dynamics torques are
///    computed beside them for comparison when the log has v̇ and contact forces.
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "models/actuator_model.hpp"
#include "trajectories/trajectory.hpp"

namespace aakd {

struct Model;
class JointActuatorModel;

/// A torque is a violation when it lies beyond its envelope by more than max(kAbs, kRel·|limit|). 0.5 N·m is about
/// the dyno fit's torque residual (0.38 N·m RMS at the module output, docs/actuators.md) with room for the belt;
/// 1 % covers the identified torque constant and saturation at peak torque. Anything within it is below what the
/// actuator model can tell apart.
inline constexpr double kViolationToleranceAbs_Nm = 0.5;
inline constexpr double kViolationToleranceRel = 0.01;
/// A discretization gap (TorqueValidation::max_discretization_gap_Nm) beyond this gets a note: ten times the violation
/// tolerance, where the sampling, not the actuator model, decides the verdict.
inline constexpr double kDiscretizationNote_Nm = 5.0;

struct TorqueValidationOptions {
  double tolerance_abs_Nm = kViolationToleranceAbs_Nm;
  double tolerance_rel = kViolationToleranceRel;
  double motor_efficiency = kDefaultMotorEfficiency;
  RegenPolicy regen = RegenPolicy::kChargeBattery;
  bool battery_droop = true;  ///< false: every sample at the battery's open-circuit voltage
};

/// A run of consecutive samples where one joint violates its envelope.
struct ViolationInterval {
  int first_sample = 0, last_sample = 0;  ///< inclusive
  double start_s = 0, end_s = 0;          ///< times of the first and last violating samples
  double worst_excess_Nm = 0;             ///< largest |τ| beyond the limit (> tolerance)
  int worst_sample = 0;
};

/// One joint's summary over the trajectory (model joint order).
struct JointValidation {
  std::string joint;
  size_t actuator = 0;            ///< index in the JointActuatorModel
  double worst_margin_Nm = 0;     ///< min over samples of the distance to the nearer limit (negative: outside)
  int worst_sample = 0;
  double worst_time_s = 0;
  double worst_speed_rad_s = 0;
  double worst_voltage_V = 0;
  double worst_torque_Nm = 0;
  double worst_limit_Nm = 0;      ///< the limit it was closest to (or beyond)
  double max_abs_torque_Nm = 0;
  double max_abs_speed_rad_s = 0;
  /// Exact vs the paper's approximation −S_j Σ J_cᵀ f, max over samples (NaN when the exact torque is unavailable).
  double max_approximation_error_Nm = 0;
  std::vector<ViolationInterval> violations;
};

struct TorqueValidation {
  TrajectoryKind kind = TrajectoryKind::Plan;
  TorqueValidationOptions options;
  /// Per sample, N × n (model joint order) unless stated.
  Eigen::VectorXd time;
  SampleMatrix exact_tau;       ///< eq. (joint-torque); 0 × 0 when the trajectory lacks v̇ or contact forces (logs)
  SampleMatrix approx_tau;      ///< eq. (joint-torque-approx): −S_j Σ J_cᵀ f; 0 × 0 without contact forces
  SampleMatrix file_tau;        ///< the trajectory's `tau` channel (plans: the planner's torques); 0 × 0 if absent
  SampleMatrix verdict_tau;     ///< what is judged: exact_tau for plans, file_tau for logs
  SampleMatrix speed;           ///< q̇, rad/s
  SampleMatrix tau_min, tau_max;  ///< envelope at (q̇, bus voltage), N·m
  SampleMatrix margin;          ///< min(τ − τ_min, τ_max − τ), N·m (negative: outside)
  Eigen::VectorXd bus_power_W;  ///< from verdict_tau and q̇ (bus_power)
  Eigen::VectorXd bus_voltage_V;
  std::vector<BusState> bus_state;
  /// Base rows of rnea − Σ J_cᵀ f (the wrench the base would need): ~0 for a dynamically consistent trajectory.
  /// Max over samples of its force (N) and moment (N·m) norms; NaN without exact torques.
  double max_base_residual_force_N = 0;
  double max_base_residual_moment_Nm = 0;
  /// Plans: how much the exact torques depend on the time resolution. The largest |τ_knot − τ_mid| over joints and
  /// samples k ≥ 1, with τ_mid the inverse dynamics at the interval's midpoint (q_{k−1} ⊕ v_k Δt/2, (v_{k−1} + v_k)/2,
  /// (v_k − v_{k−1})/Δt, the sample's forces): the two agree where the samples resolve the motion and part where
  /// they do not (a flip's 25 ms push-off: ~50 N·m at liftoff), and there the verdict rests on the discretization.
  /// NaN for logs and single samples.
  double max_discretization_gap_Nm = 0;
  int discretization_gap_sample = 0;
  int discretization_gap_joint = 0;  ///< model joint index
  /// Largest distance between a contact's `contact_p_W` and the model's contact point at q, over samples where its
  /// force is non-zero (m); NaN without contact channels.
  double max_contact_position_error_m = 0;
  double min_voltage_V = 0;
  int min_voltage_sample = 0;
  /// Samples whose power the battery cannot deliver (BusState::kPowerUnattainable): a violation in itself.
  std::vector<int> unattainable_power_samples;
  /// Log samples with a non-finite joint rate or judged torque: no limits, not judged (noted).
  std::vector<int> unjudged_samples;
  std::vector<JointValidation> joints;
  std::vector<std::string> notes;  ///< what could not be computed and why

  int violation_count() const;     ///< number of violation intervals over all joints
  bool ok() const { return violation_count() == 0 && unattainable_power_samples.empty(); }
  /// The joint with the smallest worst margin.
  const JointValidation& worst_joint() const;
};

/// Validates a trajectory already checked against `model` (check_robot / read_trajectory(path, model)).
/// Needs q and v; plans also need v̇ and contact forces (a plan without them cannot be judged: InputError naming
/// `context` and the missing channel). Every model joint must have an actuator (InputError otherwise).
TorqueValidation validate_torques(const Model& model, const JointActuatorModel& actuators, const Trajectory& traj,
                                  const TorqueValidationOptions& options = {}, const std::string& context = "trajectory");

/// The tolerance for a limit: max(abs, rel·|limit|).
double violation_tolerance(const TorqueValidationOptions& options, double limit_Nm);

}  // namespace aakd
