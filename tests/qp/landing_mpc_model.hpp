#pragma once
/// The paper's landing-MPC model (lumped mass, Euler angles, R₀ fixed over the horizon) filled into an MpcQpProblem,
/// with a humanoid-sized landing scenario. Shared by the QP tests and bench/bench_qp.cpp; the controller's own
/// builder lives in executor/.
#include <Eigen/Geometry>
#include <array>

#include "optimizer/qp_mpc.hpp"

namespace aakd::test {

/// Lumped-mass figures of a ~21 kg humanoid (DESIGN.md); the inertia is a plausible torso-dominated guess.
struct LandingModel {
  double mass_kg = 21.0;
  Eigen::Vector3d inertia_diag_B{0.7, 0.6, 0.25};  // kg·m², body frame
  double dt_s = 0.1;
  double gravity_mps2 = 9.81;
};

/// State index blocks of x = [Θ, p, ω, ṗ].
constexpr int kTheta = 0, kPos = 3, kOmega = 6, kVel = 9;

/// Paper eq. for A, B, ĝ: Θ⁺ = Θ + R₀ω Δt, p⁺ = p + ṗΔt, ω⁺ = ω + I_G⁻¹ Σ[r_i]× f_i Δt, ṗ⁺ = ṗ + Σ f_i Δt/m + g Δt.
/// r_W: contact positions relative to the CoM, world frame. The same A, B, d at every step (LTI).
inline void fill_landing_dynamics(const LandingModel& model, const Eigen::Matrix3d& R0,
                                  const std::array<Eigen::Vector3d, 4>& r_W, MpcQpProblem& problem) {
  const double dt = model.dt_s;
  const Eigen::Matrix3d I_G = R0 * model.inertia_diag_B.asDiagonal() * R0.transpose();
  const Eigen::Matrix3d I_G_inv = I_G.inverse();
  for (int k = 0; k < problem.dims.horizon; ++k) {
    Eigen::MatrixXd& A = problem.A[k];
    Eigen::MatrixXd& B = problem.B[k];
    A.setIdentity();
    A.block<3, 3>(kTheta, kOmega) = R0 * dt;
    A.block<3, 3>(kPos, kVel) = Eigen::Matrix3d::Identity() * dt;
    B.setZero();
    for (int i = 0; i < 4; ++i) {
      Eigen::Matrix3d r_cross;
      r_cross << 0, -r_W[i].z(), r_W[i].y(), r_W[i].z(), 0, -r_W[i].x(), -r_W[i].y(), r_W[i].x(), 0;
      B.block<3, 3>(kOmega, 3 * i) = I_G_inv * r_cross * dt;
      B.block<3, 3>(kVel, 3 * i) = Eigen::Matrix3d::Identity() * dt / model.mass_kg;
    }
    problem.d[k].setZero();
    problem.d[k](kVel + 2) = -model.gravity_mps2 * dt;
  }
}

/// Touch-down after a jump: pitched 0.3 rad, pitching on at 1 rad/s, falling at 1.2 m/s and drifting forward.
/// The reference holds the CoM over the centre of the four contacts, 0.05 m above the landing height, upright.
inline MpcQpProblem landing_problem(const LandingModel& model = {}) {
  MpcQpProblem p(MpcQpDimensions{12, 4, 15});
  const Eigen::Vector3d com_W(0.0, 0.0, 0.55);
  const std::array<Eigen::Vector3d, 4> feet_W = {Eigen::Vector3d(0.10, 0.10, 0.0), Eigen::Vector3d(-0.06, 0.10, 0.0),
                                                  Eigen::Vector3d(0.10, -0.10, 0.0),
                                                  Eigen::Vector3d(-0.06, -0.10, 0.0)};
  std::array<Eigen::Vector3d, 4> r_W;
  Eigen::Vector3d centre_W = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    r_W[i] = feet_W[i] - com_W;
    centre_W += feet_W[i] / 4.0;
  }
  const Eigen::Matrix3d R0 = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  fill_landing_dynamics(model, R0, r_W, p);
  p.x0 << 0.0, 0.3, 0.0, com_W, 0.0, 1.0, 0.0, 0.4, 0.0, -1.2;
  for (int k = 0; k < 15; ++k) {
    p.x_ref.col(k).setZero();
    p.x_ref.col(k).segment<3>(kPos) << centre_W.x(), centre_W.y(), com_W.z() + 0.05;
  }
  Eigen::VectorXd q(12);
  q << 20, 20, 20, 50, 50, 100, 1, 1, 1, 5, 5, 5;
  p.Q = q.asDiagonal();
  p.R = 1e-4 * Eigen::MatrixXd::Identity(12, 12);
  p.friction_coefficient = 0.5;
  p.max_normal_force_N = 400.0;
  return p;
}

}  // namespace aakd::test
