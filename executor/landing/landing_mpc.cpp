#include "executor/landing/landing_mpc.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "models/error.hpp"

namespace aakd {

namespace {

constexpr int kStateSize = 12;
const Vec3d kGravity_W(0, 0, -9.81);
/// Below this rotation angle J_r⁻¹'s coefficient is taken from its series (1/12 + θ²/720; the closed form
/// cancels catastrophically near 0).
constexpr double kSmallAngle_rad = 1e-4;

}  // namespace

Vec3d roll_pitch_yaw_of(const Mat3d& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

double heading_of(const Mat3d& R) {
  const Vec3d x = R.col(0), y = R.col(1);
  return std::abs(x.z()) <= std::abs(y.z()) ? std::atan2(x.y(), x.x()) : std::atan2(-y.x(), y.y());
}

Mat3d rotation_of_roll_pitch_yaw(const Vec3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vec3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vec3d::UnitX()))
      .toRotationMatrix();
}

Mat3d so3_right_jacobian_inverse(const Vec3d& e) {
  // J_r⁻¹ = I + ½[e]× + c(θ)[e]×², c = (1 − (θ/2)·cot(θ/2)) / θ²; written with sin and 1 − cos it stays finite at π.
  const double theta = e.norm();
  const double c = theta < kSmallAngle_rad ? 1.0 / 12.0 + theta * theta / 720.0
                                           : (1.0 - theta * std::sin(theta) / (2.0 * (1.0 - std::cos(theta)))) /
                                                 (theta * theta);
  const Mat3d E = skew<double>(e);
  return Mat3d::Identity() + 0.5 * E + c * E * E;
}

LandingReference landing_reference(const std::vector<Vec3d>& foot_points_W, double com_height_at_landing_m,
                                   const Vec3d& landing_rpy, const LandingMpcSettings& settings) {
  AAKD_DEMAND(!foot_points_W.empty(), "landing_reference: no foot points");
  Vec3d centre = Vec3d::Zero();
  for (const Vec3d& p : foot_points_W) centre += p;
  centre /= static_cast<double>(foot_points_W.size());
  LandingReference ref;
  ref.com_W = Vec3d(centre.x(), centre.y(), com_height_at_landing_m + settings.height_offset_m);
  ref.rpy = landing_rpy;
  ref.rpy.y() = std::clamp(ref.rpy.y(), -settings.max_reference_pitch_rad, settings.max_reference_pitch_rad);
  return ref;
}

LandingMpc::LandingMpc(double mass_kg, int contact_count, LandingMpcSettings settings)
    : mass_(mass_kg),
      contact_count_(contact_count),
      settings_(settings),
      problem_(MpcQpDimensions{kStateSize, contact_count, settings.horizon}),
      solver_(MpcQpDimensions{kStateSize, contact_count, settings.horizon}) {
  if (!(mass_kg > 0)) throw InputError("LandingMpc: mass: expected > 0 kg, got " + std::to_string(mass_kg));
  if (!(settings.dt_s > 0)) throw InputError("LandingMpc: dt_s: expected > 0, got " + std::to_string(settings.dt_s));
  problem_.Q = settings.state_weights.asDiagonal();
  problem_.R = settings.force_weight * MatXd::Identity(3 * contact_count, 3 * contact_count);
  problem_.friction_coefficient = settings.friction_coefficient;
  problem_.max_normal_force_N = settings.max_normal_force_N;
  states_.resize(kStateSize, settings.horizon + 1);
  forces_.resize(3 * contact_count, settings.horizon);
}

const MpcQpSolution& LandingMpc::solve(const LandingMpcInput& in) {
  const int n = contact_count_, N = settings_.horizon;
  if (static_cast<int>(in.contact_p_W.size()) != n || static_cast<int>(in.in_contact.size()) != n) {
    throw InputError("LandingMpc: expected " + std::to_string(n) + " contact points and flags, got " +
                     std::to_string(in.contact_p_W.size()) + " and " + std::to_string(in.in_contact.size()));
  }
  const double dt = settings_.dt_s, half_dt2 = 0.5 * dt * dt;
  const Mat3d R0 = rotation_of_roll_pitch_yaw(in.x0.head<3>());
  const Mat3d R_ref = rotation_of_roll_pitch_yaw(in.reference.rpy);
  const Vec3d e0 = so3_log<double>(Mat3d(R_ref.transpose() * R0));
  const Mat3d T = so3_right_jacobian_inverse(e0) * R0.transpose();  // ė = T ω_W
  const Mat3d I_inv = in.inertia_W.inverse();
  const Vec3d p_com = in.x0.segment<3>(3);

  // x_{k+1} = A x_k + B f_k + d (exact zero-order hold of the chain of integrators), the same at every step.
  MatXd& A = problem_.A[0];
  A.setIdentity();
  A.block<3, 3>(0, 6) = T * dt;
  A.block<3, 3>(3, 9) = Mat3d::Identity() * dt;
  MatXd& B = problem_.B[0];
  B.setZero();
  for (int i = 0; i < n; ++i) {
    const Mat3d angular = I_inv * skew<double>(Vec3d(in.contact_p_W[i] - p_com));  // ω̇ per unit force
    B.block<3, 3>(0, 3 * i) = half_dt2 * T * angular;
    B.block<3, 3>(3, 3 * i) = (half_dt2 / mass_) * Mat3d::Identity();
    B.block<3, 3>(6, 3 * i) = dt * angular;
    B.block<3, 3>(9, 3 * i) = (dt / mass_) * Mat3d::Identity();
  }
  VecXd& d = problem_.d[0];
  d.setZero();
  d.segment<3>(3) = half_dt2 * kGravity_W;
  d.segment<3>(9) = dt * kGravity_W;

  Vec12d x_ref = Vec12d::Zero();  // e_ref = 0: the reference orientation itself
  x_ref.segment<3>(3) = in.reference.com_W;
  for (int k = 0; k < N; ++k) {
    if (k > 0) {
      problem_.A[k] = A;
      problem_.B[k] = B;
      problem_.d[k] = d;
    }
    problem_.x_ref.col(k) = x_ref;
    for (int i = 0; i < n; ++i) problem_.in_contact(i, k) = in.in_contact[i];
  }
  problem_.x0 = in.x0;
  problem_.x0.head<3>() = e0;
  const MpcQpSolution& solution = solver_.solve(problem_);
  if (solution.solved()) {
    states_ = solution.states;
    forces_ = solution.forces;
    R_ref_ = R_ref;
    solve_time_s_ = in.time_s;
    has_prediction_ = true;
  }
  return solution;
}

Vec12d LandingMpc::predicted_state(double time_s) const {
  AAKD_DEMAND(has_prediction_, "LandingMpc::predicted_state before a successful solve");
  const int N = settings_.horizon;
  const double s = std::clamp((time_s - solve_time_s_) / settings_.dt_s, 0.0, static_cast<double>(N));
  const int k = std::min(static_cast<int>(s), N - 1);
  const double a = s - k;
  Vec12d x = (1 - a) * states_.col(k) + a * states_.col(k + 1);
  x.head<3>() = roll_pitch_yaw_of(Mat3d(R_ref_ * so3_exp<double>(Vec3d(x.head<3>()))));
  return x;
}

Vec3d LandingMpc::predicted_force(double time_s, int contact) const {
  AAKD_DEMAND(has_prediction_, "LandingMpc::predicted_force before a successful solve");
  AAKD_DEMAND(contact >= 0 && contact < contact_count_, "LandingMpc::predicted_force: no such contact");
  const int N = settings_.horizon;
  const int k = std::clamp(static_cast<int>(std::floor((time_s - solve_time_s_) / settings_.dt_s)), 0, N - 1);
  return forces_.block<3, 1>(3 * contact, k);
}

}  // namespace aakd
