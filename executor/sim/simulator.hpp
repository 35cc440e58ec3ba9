#pragma once
/// The simulator core: floating-base multibody dynamics with rotors (models/dynamics.hpp), rigid contact with
/// Coulomb friction at the impulse level, and the actuators (torque-speed envelope, battery droop, friction, stops)
/// in the loop at every step. docs/simulator.md describes the physics, its stabilisation and its measured accuracy.
///
///   Simulator sim(model, actuators, config);
///   sim.reset(q0, v0);
///   std::vector<JointCommand> commands(model.n_joints);
///   for (...) { /* controller fills commands */ sim.step(commands); }
///
/// One step (semi-implicit Euler on the configuration manifold):
///   1. drivers: τ_req = τ_ff + Kp(q_des − q) + Kd(q̇_des − q̇); motors: τ_m = clamp(τ_req, envelope(q̇, V_bus));
///   2. M (CRBA, rotors included) and C v + g (RNEA) from one kinematics pass, M = LᵀL with the tree's sparsity
///      (executor/sim/tree_cholesky.hpp), v_free = v + dt M⁻¹(τ − C v − g);
///   3. constraint rows: contact points near a surface, joint stops near a limit, joint Coulomb friction;
///      Delassus G = J M⁻¹ Jᵀ = YᵀY with Y = L⁻ᵀJᵀ (never formed); impulses λ by projected Gauss–Seidel on Y
///      (executor/sim/contact_solver.hpp);
///   4. v⁺ = v_free + M⁻¹ Jᵀ λ = v_free + L⁻¹(Yλ);  q⁺ = integrate(q, v⁺ dt);
///   5. bus voltage for the next step from the motors' power (the paper's droop law).
#include <limits>
#include <span>
#include <vector>

#include "executor/controller.hpp"
#include "executor/sim/contact_solver.hpp"
#include "executor/sim/sim_config.hpp"
#include "executor/sim/tree_cholesky.hpp"
#include "models/actuators.hpp"
#include "models/dynamics.hpp"

namespace aakd {

/// What the last step did (every field refers to that step).
struct StepReport {
  VecXd tau_request;    ///< dim n: torque the drivers asked of the motors (PD law), N·m
  VecXd tau_min;        ///< dim n: lower end of the torque-speed envelope at the step's speed and bus voltage
  VecXd tau_max;        ///< dim n: upper end
  VecXd tau_motor;      ///< dim n: the motors' torque after the envelope
  VecXd tau_friction;   ///< dim n: joint friction torque on the joint (Coulomb + viscous; opposes motion)
  VecXd tau_actuator;   ///< dim n: tau_motor + tau_friction, the torque the actuator delivered to its joint
  VecXd tau_stop;       ///< dim n: torque from the joint-limit stops
  VecXd vdot;           ///< dim nv: (v⁺ − v) / dt
  std::vector<Vec3d> contact_p_W;     ///< per model contact: position at the start of the step, world (m)
  std::vector<Vec3d> contact_f_W;     ///< per model contact: mean force on the robot over the step, world (N)
  std::vector<double> contact_normal_force_N;  ///< per model contact: normal component of that force
  std::vector<double> contact_distance_m;      ///< per model contact: signed distance at the start of the step
  double bus_voltage_V = 0;   ///< the voltage the envelope used in this step
  double bus_power_W = 0;     ///< bus power drawn in this step (negative: regeneration)
  BusState bus_state = BusState::kNominal;
  double max_penetration_m = 0;  ///< deepest contact point at the start of the step (0 when none penetrates)
  int active_contacts = 0;       ///< contact points in the solver
  int constraint_rows = 0;       ///< all rows in the solver
  PgsResult solver;
};

class Simulator {
 public:
  /// `model` must outlive the simulator. `actuators` must name every joint of the model.
  Simulator(const Model& model, const ActuatorSet& actuators, SimConfig config = {});

  /// Sets the state (q dim nq, v dim nv) and clock, and forgets warm starts; the bus returns to open circuit.
  void reset(const VecXd& q, const VecXd& v, double time_s = 0);
  /// Advances one time step with the given driver commands (dim n, model joint order).
  void step(std::span<const JointCommand> commands);
  /// An external force (N, world axes) at the centre of mass, applied at every step until changed (a push: it
  /// changes the linear momentum only). It enters the dynamics, so the IMU's accelerometer measures it.
  void set_com_force_W(const Vec3d& force_W) { com_force_W_ = force_W; }

  const VecXd& q() const { return q_; }
  const VecXd& v() const { return v_; }
  double time() const { return time_; }
  double time_step() const { return config_.time_step_s; }
  double bus_voltage() const { return bus_voltage_; }
  const StepReport& report() const { return report_; }
  const Model& model() const { return model_; }
  const SimConfig& config() const { return config_; }
  /// Indices (into model.contacts) of the points the simulator checks against the terrain.
  const std::vector<int>& contact_points() const { return contact_points_; }
  /// Kinetic energy ½ vᵀ M(q) v of the current state (rotors included), J.
  double kinetic_energy();

 private:
  /// Joint j's torque-speed envelope at speed qd and the current bus voltage (torque_limits of actuators_).
  TorqueInterval envelope(int j, double qd);
  void apply_actuators(std::span<const JointCommand> commands);
  void build_constraints();
  /// problem_.Y = L⁻ᵀJᵀ and problem_.b = J v_free − target from the Jacobian columns build_constraints wrote.
  void factor_delassus();
  void update_battery();

  /// The saturated motor torque at one q-axis current, remembered: below the voltage-limited speed the current limit
  /// bounds i_q, so the same two currents recur step after step and the saturation law's logs and exps are skipped.
  struct MotorTorqueMemo {
    double i_q = std::numeric_limits<double>::quiet_NaN();  ///< NaN: nothing remembered (equals no current)
    double torque_Nm = 0;
    double operator()(const MotorParams& motor, double current);
  };

  const Model& model_;
  SimConfig config_;
  JointActuatorModel actuators_;
  std::vector<size_t> actuator_index_;   ///< model joint j → JointActuatorModel index
  VecXd coulomb_Nm_, viscous_Nms_;       ///< dim n: joint-side friction of each drive
  std::vector<int> contact_points_;
  std::vector<MotorTorqueMemo> memo_lo_, memo_hi_;  ///< per joint: motor torque at the envelope's two currents

  // State.
  VecXd q_, v_;
  double time_ = 0;
  double bus_voltage_ = 0;

  // Workspaces (preallocated; resized only when the number of constraint rows changes).
  Data<double> data_;
  Data<double> com_data_;  ///< J_com for com_force_W_ (data_ keeps the step's kinematics)
  Vec3d com_force_W_ = Vec3d::Zero();
  TreeCholesky factor_;  ///< M = LᵀL
  VecXd tau_, v_free_, v_next_, dv_;
  Mat3X<double> J_point_;
  std::vector<int> row_leaf_;  ///< per row: the deepest dof its Jacobian row reaches
  /// Per dof: the base, its joint ancestors and itself as segments, where a Jacobian row (and its column of
  /// Y = L⁻ᵀJᵀ) with that leaf can be nonzero.
  std::vector<std::vector<ConstraintProblem::Segment>> dof_support_;
  VecXd target_;   ///< rows: wanted constraint velocity
  VecXd lambda_;
  ConstraintProblem problem_;  ///< problem_.Y holds Jᵀ until factor_delassus turns it into L⁻ᵀJᵀ
  PgsWorkspace pgs_;
  /// Which contact / joint each row block stands for (to carry warm starts and report forces).
  std::vector<int> row_contact_;        ///< per contact block: model contact index
  std::vector<Mat3d> row_frame_;        ///< per contact block: columns n, t1, t2 (world)
  enum class JointRow { Friction, LowerStop, UpperStop };
  std::vector<std::pair<int, JointRow>> row_joint_;  ///< per scalar row: joint and kind
  std::vector<Vec3d> warm_contact_;     ///< per model contact: impulse (n, t1, t2) of the last step
  VecXd warm_friction_, warm_lower_, warm_upper_;  ///< per joint
  std::vector<double> qd_actuator_, tau_actuator_order_;  ///< actuator-order buffers for the battery model
  StepReport report_;
};

}  // namespace aakd
