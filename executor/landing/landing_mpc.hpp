#pragma once
/// The landing MPC (paper, "Landing Model-Predictive Control"): a lumped-mass model of the whole robot, linear
/// time-invariant over the horizon, solved as a QP over the contact forces (optimizer/qp_mpc.hpp).
///
///   x = [e (orientation error), p (CoM, world), ω (world), ṗ (world)]   (12)
///   f = [f_1 … f_n] world-frame forces on the robot at the foot contact points (3 n)
///   R = R_ref exp([e]×)  (e: rotation vector from the reference orientation, reference body axes)
///   ė = J_r⁻¹(e₀) R₀ᵀ ω   (frozen at the solve's orientation: the paper's "R₀ fixed", Θ̇ ≈ R₀ω)
///   ω̇ = I_W⁻¹ Σ r_i × f_i,   I_W = R₀ I_B R₀ᵀ (the centroidal inertia at the solve), ω × Iω dropped
///   p̈ = Σ f_i / m + g,       r_i = p_i − p_CoM frozen at the solve (feet in contact do not move)
///
/// Orientation: the paper (after Cheetah) uses ZYX Euler angles, whose rate map T(Θ) = E(Θ)⁻¹ is singular at pitch
/// ±π/2. For a humanoid that is exactly lying on its back or front (a fallen robot, or a flip touching down late):
/// T has entries ~1e16 there and the QP cannot be solved. The error e relative to the reference has no singularity
/// within |e| ≤ π (J_r⁻¹ is bounded there), equals the Euler-angle error to first order near upright, and needs the
/// same A, B structure. Inputs and outputs stay in roll-pitch-yaw: x0 and predicted_state() carry Θ (ZYX); only
/// problem() and solution() are in the error coordinates.
///
/// Discretisation: exact zero-order hold on the forces (the model is a chain of integrators, so the exact discrete
/// model adds the ½dt² terms to the paper's explicit Euler; at dt = 0.1 s the difference is ~5 cm of CoM drop per
/// step under gravity). Cost Σ ‖x_{k+1} − x_ref‖²_Q + ‖f_k‖²_R (e_ref = 0); friction pyramid and 0 ≤ f_z ≤ f_max per
/// point. The whole predicted trajectory (states and forces) is kept: WBIC reads the predicted orientation and angular
/// velocity at every tick, and the forces of the current interval (zero-order hold).
#include <vector>

#include "models/spatial.hpp"
#include "optimizer/qp_mpc.hpp"

namespace aakd {

using Vec12d = Eigen::Matrix<double, 12, 1>;

struct LandingMpcSettings {
  double dt_s = 0.1;      ///< paper: 0.1 s
  int horizon = 15;       ///< paper: 15 steps (1.5 s)
  /// Diagonal of Q in the state order [e, p, ω, ṗ]: units 1/rad², 1/m², s²/rad², s²/m² (e's axes are the
  /// reference's body axes: roll, pitch, yaw to first order).
  Vec12d state_weights = (Vec12d() << 200, 200, 20, 100, 100, 500, 1, 1, 1, 20, 20, 20).finished();
  double force_weight = 1e-5;          ///< R = force_weight · I, 1/N²
  double friction_coefficient = 0.5;   ///< μ of the pyramid: the WBIC's (WbicSettings::friction_coefficient)
  double max_normal_force_N = 1000;    ///< f_z,max per contact point
  double height_offset_m = 0.05;       ///< reference CoM height above the CoM height at landing (paper: 0.05 m)
  double max_reference_pitch_rad = 0.8;  ///< paper: the reference pitch is clamped to 0.8 rad
};

/// The constant landing reference (velocities zero).
struct LandingReference {
  Vec3d rpy = Vec3d::Zero();
  Vec3d com_W = Vec3d::Zero();
};

/// The paper's reference: CoM over the centre of the foot contact points, height_offset above the CoM height at
/// landing; orientation from the landing posture's roll-pitch-yaw with the pitch clamped.
LandingReference landing_reference(const std::vector<Vec3d>& foot_points_W, double com_height_at_landing_m,
                                   const Vec3d& landing_rpy, const LandingMpcSettings& settings);

/// ZYX roll-pitch-yaw of R_WB = Rz(yaw) Ry(pitch) Rx(roll).
Vec3d roll_pitch_yaw_of(const Mat3d& R_WB);
Mat3d rotation_of_roll_pitch_yaw(const Vec3d& rpy);
/// The body's heading (rad about world z) from whichever of its x and y axes is nearer horizontal: the roll-pitch-yaw
/// yaw jumps by π once a flip turns the body past vertical, this stays the yaw of the motion's plane.
double heading_of(const Mat3d& R_WB);
/// J_r⁻¹(e): with R = R_ref exp([e]×) and body angular velocity ω_B, ė = J_r⁻¹(e) ω_B. Bounded for |e| ≤ π.
Mat3d so3_right_jacobian_inverse(const Vec3d& e);

/// What the MPC knows at a solve.
struct LandingMpcInput {
  Vec12d x0 = Vec12d::Zero();            ///< [Θ (roll, pitch, yaw; ZYX), p, ω, ṗ]
  Mat3d inertia_W = Mat3d::Identity();   ///< centroidal rotational inertia, world axes (kg·m²)
  std::vector<Vec3d> contact_p_W;        ///< per foot contact point (model.foot_contacts() order)
  std::vector<bool> in_contact;          ///< per point: may push over the whole horizon
  LandingReference reference;
  double time_s = 0;                     ///< the solve instant (controller clock)
};

class LandingMpc {
 public:
  LandingMpc(double mass_kg, int contact_count, LandingMpcSettings settings = {});

  /// Builds and solves the QP; keeps the prediction. Throws InputError on inconsistent sizes.
  const MpcQpSolution& solve(const LandingMpcInput& input);

  /// Whether a solve has succeeded (the prediction can be sampled).
  bool has_prediction() const { return has_prediction_; }
  /// The predicted state [Θ (ZYX), p, ω, ṗ] at controller time t (linear between steps in the error coordinates,
  /// clamped to the horizon).
  Vec12d predicted_state(double time_s) const;
  /// The predicted force of contact i (world, N) over the interval containing t (zero-order hold).
  Vec3d predicted_force(double time_s, int contact) const;

  /// The last QP and its solution, in the error coordinates x = [e, p, ω, ṗ].
  const MpcQpProblem& problem() const { return problem_; }
  const MpcQpSolution& solution() const { return solver_.solution(); }
  /// The last QP solve in the condensed QP's variables (multipliers, active sides; MpcQpSolver::qp_result()).
  const DenseQpResult& qp_result() const { return solver_.qp_result(); }
  const LandingMpcSettings& settings() const { return settings_; }

 private:
  double mass_;
  int contact_count_;
  LandingMpcSettings settings_;
  MpcQpProblem problem_;
  MpcQpSolver solver_;
  Eigen::MatrixXd states_, forces_;  ///< the kept prediction (12 × N+1 in error coordinates, 3n × N)
  Mat3d R_ref_ = Mat3d::Identity();  ///< the reference orientation of the kept prediction
  double solve_time_s_ = 0;
  bool has_prediction_ = false;
};

}  // namespace aakd
