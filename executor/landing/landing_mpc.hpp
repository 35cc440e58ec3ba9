#pragma once
/// The landing MPC (paper, "Landing Model-Predictive Control"): a lumped-mass model of the whole robot with
/// Euler-angle orientation, linear time-invariant over the horizon, solved as a condensed QP (optimizer/qp_mpc.hpp).
///
///   x = [Θ (roll, pitch, yaw; ZYX), p (CoM, world), ω (world), ṗ (world)]   (12)
///   f = [f_1 … f_n] world-frame forces on the robot at the foot contact points (3 n)
///   Θ̇ = T(Θ₀) ω        (Euler-rate map frozen at the solve's orientation: the paper's "R₀ fixed")
///   ω̇ = I_W⁻¹ Σ r_i × f_i,   I_W = R₀ I_B R₀ᵀ (the centroidal inertia at the solve), ω × Iω dropped
///   p̈ = Σ f_i / m + g,       r_i = p_i − p_CoM frozen at the solve (feet in contact do not move)
///
/// Discretisation: exact zero-order hold on the forces (the model is a chain of integrators, so the exact discrete
/// model adds the ½dt² terms to the paper's explicit Euler; at dt = 0.1 s the difference is ~5 cm of CoM drop per
/// step under gravity). Cost Σ ‖x_{k+1} − x_ref‖²_Q + ‖f_k‖²_R; friction pyramid and 0 ≤ f_z ≤ f_max per point.
/// The whole predicted trajectory (states and forces) is kept: WBIC reads the predicted orientation and angular
/// velocity at every tick, and the forces of the current interval (zero-order hold).
#include <vector>

#include "models/spatial.hpp"
#include "optimizer/qp_mpc.hpp"

namespace aakd {

using Vec12d = Eigen::Matrix<double, 12, 1>;

struct LandingMpcSettings {
  double dt_s = 0.1;      ///< paper: 0.1 s
  int horizon = 15;       ///< paper: 15 steps (1.5 s)
  /// Diagonal of Q in the state order [Θ, p, ω, ṗ]: units 1/rad², 1/m², s²/rad², s²/m².
  Vec12d state_weights = (Vec12d() << 200, 200, 20, 100, 100, 500, 1, 1, 1, 20, 20, 20).finished();
  double force_weight = 1e-5;          ///< R = force_weight · I, 1/N²
  double friction_coefficient = 0.6;   ///< μ of the pyramid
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
/// T(Θ) with Θ̇ = T ω_W for ZYX angles (singular at |pitch| = π/2; callers stay away from it).
Mat3d euler_rate_map(const Vec3d& rpy);

/// What the MPC knows at a solve.
struct LandingMpcInput {
  Vec12d x0 = Vec12d::Zero();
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
  /// The predicted state at controller time t (linear between steps, clamped to the horizon).
  Vec12d predicted_state(double time_s) const;
  /// The predicted forces of the interval containing t (3 × contact_count; zero-order hold).
  Mat3X<double> predicted_forces(double time_s) const;

  const MpcQpProblem& problem() const { return problem_; }
  const MpcQpSolution& solution() const { return solver_.solution(); }
  const LandingMpcSettings& settings() const { return settings_; }

 private:
  double mass_;
  int contact_count_;
  LandingMpcSettings settings_;
  MpcQpProblem problem_;
  MpcQpSolver solver_;
  Eigen::MatrixXd states_, forces_;  ///< the kept prediction (12 × N+1, 3n × N)
  double solve_time_s_ = 0;
  bool has_prediction_ = false;
};

}  // namespace aakd
