#pragma once
/// A motion spec (YAML, format "aakd-motion/1"; schema in docs/motion-spec.md): the robot, the contact schedule,
/// the initial posture, the terminal set, terrain, weights and solver options of one AAKD/KD planning problem.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "models/spatial.hpp"
#include "models/terrain.hpp"

namespace aakd {

enum class PlannerKind { KD, AAKD };
const char* to_string(PlannerKind kind);

struct PhaseSpec {
  std::string name;                    ///< e.g. "takeoff", "flight"
  double duration_s = 0;
  std::vector<std::string> contacts;   ///< foot contacts in stance during the phase (empty: flight)
};

/// Weights of the reference-tracking cost Σ_k ‖X_k − X_ref,k‖²_Q, one per variable group (units: 1/unit²).
struct TrackingWeights {
  double base_position = 10;
  double base_orientation = 10;
  double joint_position = 1;
  double base_velocity = 0.01;
  double joint_velocity = 0.01;
  double com_position = 10;
  double com_velocity = 0.1;
  double com_acceleration = 1e-4;
  double angular_momentum = 0.01;
  double angular_momentum_rate = 1e-4;
  double contact_position = 1;
  double contact_force = 1e-5;
};

struct PlannerSolverOptions {
  int max_iterations = 500;
  double tolerance = 1e-4;                 ///< Ipopt scaled NLP error
  double constraint_tolerance = 1e-4;      ///< absolute, in constraint units
  double max_wall_time_s = 120;
  /// Stall exit (IpoptOptions::stall_*): feasible to constraint_tolerance / 10 and the objective moving by less than
  /// stall_objective_change (relative) per iteration, for stall_iterations in a row. 0 iterations: off.
  int stall_iterations = 15;
  double stall_objective_change = 1e-6;
  bool exact_hessian = true;               ///< every term's exact Hessian (false: Ipopt's L-BFGS); docs/motion-spec.md
  bool adaptive_barrier = true;            ///< Ipopt's adaptive μ update (fewer iterations on these problems)
  int limited_memory_history = 6;          ///< L-BFGS pairs kept (Ipopt's default 6)
  /// AAKD: re-solves (warm-started) with the torque model corrected by the gap to the exact inverse dynamics at the
  /// last solution, until that gap is below torque_model_tolerance_Nm on every joint and knot.
  int torque_refinements = 8;
  double torque_model_tolerance_Nm = 1.0;
  /// Threads evaluating the NLP's terms (Problem::set_threads; the iterates do not depend on it); 0: one per core.
  int threads = 0;
};

struct MotionSpec {
  std::filesystem::path file;              ///< where it was read from ("" for text specs)
  std::string text;                        ///< the YAML text (recorded in the plan's metadata)
  std::string name;
  std::filesystem::path robot;             ///< robot URDF, resolved against the spec's folder
  PlannerKind planner = PlannerKind::AAKD;
  /// AAKD torque model: true adds M(q̄) v̇ + h(q̄, v̄) (q̄, v̄: the reference, or the last solution when refining) to
  /// the paper's −SᵀJᵀf at stance knots, uses the exact M(q) v̇ + h(q, v) at flight knots, and bounds every joint at
  /// every knot (docs/motion-spec.md); false is the paper's formulation.
  bool actuator_inertia = true;
  /// AAKD: bound each stance knot's torques at the start of its interval too (TorquePair).
  bool interval_start_torques = false;
  double knot_dt_s = 0.025;                ///< knot spacing (s)
  std::vector<PhaseSpec> phases;

  // Initial state: standing still on the terrain.
  Eigen::Vector2d initial_base_xy = Eigen::Vector2d::Zero();  ///< m, world
  double initial_base_yaw = 0;                                ///< rad
  std::map<std::string, double> initial_posture;              ///< rad, joints not named are 0

  // Terminal set, at touchdown (the last knot).
  Vec3d rotation_axis_W = Vec3d::UnitY();  ///< unit axis of the net rotation, world
  double rotation_angle = 0;               ///< rad, net rotation about rotation_axis_W from the initial orientation
  double orientation_tolerance = 0.1;      ///< rad, |log(R_target⁻¹ R)| per component
  Eigen::Vector2d displacement_xy = Eigen::Vector2d::Zero();  ///< m, CoM xy displacement at touchdown
  double displacement_tolerance = 0.05;    ///< m, per axis
  std::map<std::string, double> landing_posture;  ///< rad, joints not named take their initial value
  double posture_tolerance = 0.2;          ///< rad, per joint at touchdown
  /// Angular momentum about the centre of the feet along rotation_axis_W (world y without a rotation) at touchdown,
  /// [lower, upper] N·m·s; off when lower > upper (the default). What the body keeps about its feet once the impact
  /// has stopped them.
  Eigen::Vector2d touchdown_pivot_Nms{1, -1};
  bool has_touchdown_pivot() const { return touchdown_pivot_Nms[0] <= touchdown_pivot_Nms[1]; }
  double touchdown_foot_speed_mps = 0;     ///< m/s, the feet's horizontal speed per axis at touchdown (0: free)

  Terrain terrain;
  double friction_margin = 1.0 / 1.41421356237;  ///< planner μ = terrain μ × margin (inscribed pyramid)
  /// Each point of a planted foot carries at least this share of the foot's normal load (0: off): the centre of
  /// pressure stays that far (as a fraction of the foot's length) inside its toe and heel.
  double foot_pressure_share = 0;
  /// N, the least normal force of every stance point: a plan that unloads its feet (a crouch in free fall) leaves
  /// the robot's feet free to lift or rock at the first tracking error.
  double min_normal_force_N = 0;
  double planning_bus_voltage_V = 0;       ///< bus voltage for the AAKD envelope; 0 = the battery's open circuit
  /// AAKD plans each joint within this fraction of its envelope torque at every speed, in (0, 1]: headroom for the
  /// controller's feedback (a plan on the envelope leaves none); `aakd validate` still judges the full envelope.
  double planning_torque_fraction = 1.0;
  /// The base moves in the vertical plane through its start along the world x axis and turns about the world y
  /// axis only (roll, yaw and lateral position held); the joints stay free, so the plan can still balance the
  /// robot's own asymmetry (the torso's CoM sits 4.8 mm left of the mid-plane). For flips and forward jumps, whose
  /// solver otherwise finds plans that yaw and roll (front flip: k_x 3.1 N·m·s at liftoff, one heel at a time).
  bool sagittal_base = false;
  TrackingWeights weights;
  PlannerSolverOptions solver;

  double total_duration() const;
  int num_knots() const;                   ///< knots at 0, dt, ..., total (the last at touchdown)
};

/// Reads and validates a motion spec; throws InputError naming the file, line and field.
MotionSpec load_motion_spec(const std::filesystem::path& path);
/// From YAML text; `name` stands for the file, `base_dir` resolves the robot path.
MotionSpec parse_motion_spec(const std::string& text, const std::string& name, const std::filesystem::path& base);

}  // namespace aakd
