// The landing MPC: its predicted states obey its own discrete dynamics, its forces obey the pyramid, it pulls the
// CoM and orientation to the reference, and the reference follows the paper's rules.
#include <gtest/gtest.h>

#include "executor/landing/landing_mpc.hpp"
#include "models/error.hpp"

namespace aakd {
namespace {

constexpr double kMass_kg = 25.0;
constexpr double kMu = 0.6;

/// Two feet 0.2 m apart in y, toe 0.1 m ahead of the ankle and heel 0.05 m behind, on z = 0.
std::vector<Vec3d> foot_points() {
  return {Vec3d(0.10, -0.1, 0), Vec3d(-0.05, -0.1, 0), Vec3d(0.10, 0.1, 0), Vec3d(-0.05, 0.1, 0)};
}

LandingMpcInput touchdown_input(const LandingMpcSettings& settings) {
  LandingMpcInput in;
  in.contact_p_W = foot_points();
  in.in_contact.assign(4, true);
  in.inertia_W = Vec3d(1.2, 1.0, 0.4).asDiagonal();
  in.x0.head<3>() = Vec3d(0.05, 0.2, 0.1);          // tilted
  in.x0.segment<3>(3) = Vec3d(0.05, 0.02, 0.55);     // CoM ahead of the feet centre
  in.x0.segment<3>(6) = Vec3d(0.3, 1.0, -0.2);      // still rotating
  in.x0.segment<3>(9) = Vec3d(0.3, 0.0, -1.5);      // falling
  in.reference = landing_reference(in.contact_p_W, 0.55, Vec3d(0, 0.1, 0.1), settings);
  return in;
}

TEST(LandingMpc, PredictedStatesObeyItsDynamicsAndForcesTheCone) {
  LandingMpcSettings settings;
  settings.friction_coefficient = kMu;
  LandingMpc mpc(kMass_kg, 4, settings);
  const MpcQpSolution& sol = mpc.solve(touchdown_input(settings));
  ASSERT_TRUE(sol.solved()) << to_string(sol.status);
  const MpcQpProblem& p = mpc.problem();
  for (int k = 0; k < settings.horizon; ++k) {
    const VecXd predicted = p.A[k] * sol.states.col(k) + p.B[k] * sol.forces.col(k) + p.d[k];
    // Round-off of the condensed recursion on states of size ~1 over 15 steps.
    EXPECT_LT((sol.states.col(k + 1) - predicted).cwiseAbs().maxCoeff(), 1e-9) << "step " << k;
    for (int i = 0; i < 4; ++i) {
      const Vec3d f = sol.forces.block<3, 1>(3 * i, k);
      EXPECT_GE(f.z(), -1e-7);
      EXPECT_LE(std::abs(f.x()), kMu * f.z() + 1e-7);
      EXPECT_LE(std::abs(f.y()), kMu * f.z() + 1e-7);
      EXPECT_LE(f.z(), settings.max_normal_force_N + 1e-7);
    }
  }
  // The ZOH model agrees with a fine integration of the continuous one over the first step (exactness check).
  const Vec3d F = sol.forces.col(0).reshaped(3, 4).rowwise().sum();
  const Vec3d v0 = sol.states.col(0).segment<3>(9), p0 = sol.states.col(0).segment<3>(3);
  const Vec3d a = F / kMass_kg + Vec3d(0, 0, -9.81);
  const double dt = settings.dt_s;
  EXPECT_LT((sol.states.col(1).segment<3>(3) - (p0 + v0 * dt + 0.5 * a * dt * dt)).norm(), 1e-9);
}

TEST(LandingMpc, PullsTheCoMAndOrientationToTheReference) {
  LandingMpcSettings settings;
  LandingMpc mpc(kMass_kg, 4, settings);
  const LandingMpcInput in = touchdown_input(settings);
  const MpcQpSolution& sol = mpc.solve(in);
  ASSERT_TRUE(sol.solved());
  const int N = settings.horizon;
  const Vec3d com_end = sol.states.col(N).segment<3>(3);
  // Over 1.5 s the 1.5 m/s fall is absorbed and the CoM brought within 1 cm of the reference.
  EXPECT_LT((com_end - in.reference.com_W).norm(), 0.01) << com_end.transpose();
  EXPECT_LT(sol.states.col(N).segment<3>(9).norm(), 0.05);
  EXPECT_LT(sol.states.col(N).head<3>().norm(), 0.02);  // orientation error to the reference
  EXPECT_LT((mpc.predicted_state(in.time_s + N * settings.dt_s).head<3>() - in.reference.rpy).norm(), 0.02);
  EXPECT_LT(sol.states.col(N).segment<3>(6).norm(), 0.05);
  // The error shrinks: it is smaller at the end than at the start (a pull, not a drift).
  EXPECT_LT((com_end - in.reference.com_W).norm(), 0.5 * (in.x0.segment<3>(3) - in.reference.com_W).norm());
  // Standing still at the end: the ground carries the weight.
  EXPECT_NEAR(sol.forces.col(N - 1).reshaped(3, 4).row(2).sum(), kMass_kg * 9.81, 0.05 * kMass_kg * 9.81);
}

TEST(LandingMpc, PredictionIsSampledInTime) {
  LandingMpcSettings settings;
  LandingMpc mpc(kMass_kg, 4, settings);
  LandingMpcInput in = touchdown_input(settings);
  in.time_s = 2.0;
  const MpcQpSolution& sol = mpc.solve(in);
  ASSERT_TRUE(mpc.has_prediction());
  // Positions and velocities straight from the solution; the orientation converted from the error coordinates.
  EXPECT_LT((mpc.predicted_state(2.0) - in.x0).norm(), 1e-12);
  EXPECT_LT((mpc.predicted_state(2.15).tail<9>() - 0.5 * (sol.states.col(1) + sol.states.col(2)).tail(9)).norm(),
            1e-12);
  const Mat3d R_ref = rotation_of_roll_pitch_yaw(in.reference.rpy);
  const Vec3d e_mid = 0.5 * (sol.states.col(1) + sol.states.col(2)).head<3>();
  EXPECT_LT((mpc.predicted_state(2.15).head<3>() - roll_pitch_yaw_of(Mat3d(R_ref * so3_exp<double>(e_mid)))).norm(),
            1e-12);
  EXPECT_LT((mpc.predicted_state(99.0).tail<9>() - sol.states.col(settings.horizon).tail(9)).norm(), 1e-12);
  for (int i = 0; i < 4; ++i) {
    EXPECT_LT((mpc.predicted_force(2.15, i) - sol.forces.col(1).segment<3>(3 * i)).norm(), 1e-12);
  }
}

TEST(LandingMpc, ContactsOffCarryNoForce) {
  LandingMpcSettings settings;
  LandingMpc mpc(kMass_kg, 4, settings);
  LandingMpcInput in = touchdown_input(settings);
  in.in_contact = {true, true, false, false};  // one foot down
  const MpcQpSolution& sol = mpc.solve(in);
  ASSERT_TRUE(sol.solved());
  EXPECT_EQ(sol.forces.bottomRows(6).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT(sol.forces.topRows(6).cwiseAbs().maxCoeff(), 10.0);
}

TEST(LandingMpc, ReferenceFollowsThePaper) {
  LandingMpcSettings settings;
  const LandingReference ref = landing_reference(foot_points(), 0.6, Vec3d(0.1, 1.2, -0.3), settings);
  EXPECT_NEAR(ref.com_W.x(), 0.025, 1e-12);  // centre of the four points
  EXPECT_NEAR(ref.com_W.y(), 0.0, 1e-12);
  EXPECT_NEAR(ref.com_W.z(), 0.65, 1e-12);   // +0.05 m over the landing CoM height
  EXPECT_NEAR(ref.rpy.y(), 0.8, 1e-12);      // pitch clamped
  EXPECT_NEAR(ref.rpy.x(), 0.1, 1e-12);
  EXPECT_NEAR(ref.rpy.z(), -0.3, 1e-12);
  EXPECT_NEAR(landing_reference(foot_points(), 0.6, Vec3d(0, -1.0, 0), settings).rpy.y(), -0.8, 1e-12);
}

TEST(LandingMpc, HeadingIsTheYawOfTheMotionsPlaneThroughAFlip) {
  // Turning about the body's y axis (a flip) or x axis (a cartwheel) at heading ψ: the heading stays ψ all the way
  // round, where the roll-pitch-yaw yaw turns to ψ + π past vertical.
  for (const double psi : {0.0, 0.7, -2.5}) {
    for (double angle = -3.1; angle <= 3.1; angle += 0.1) {
      const Mat3d yaw = Eigen::AngleAxisd(psi, Vec3d::UnitZ()).toRotationMatrix();
      const Mat3d flip = yaw * Eigen::AngleAxisd(angle, Vec3d::UnitY()).toRotationMatrix();
      const Mat3d cartwheel = yaw * Eigen::AngleAxisd(angle, Vec3d::UnitX()).toRotationMatrix();
      EXPECT_NEAR(std::remainder(heading_of(flip) - psi, 2 * M_PI), 0, 1e-9) << angle;
      EXPECT_NEAR(std::remainder(heading_of(cartwheel) - psi, 2 * M_PI), 0, 1e-9) << angle;
    }
  }
  const Mat3d past_vertical = Eigen::AngleAxisd(2.0, Vec3d::UnitY()).toRotationMatrix();
  EXPECT_NEAR(std::abs(roll_pitch_yaw_of(past_vertical).z()), M_PI, 1e-9);  // what the placement used to read
}

TEST(LandingMpc, OrientationHelpersAreConsistent) {
  const Vec3d rpy(0.2, -0.4, 1.1);
  EXPECT_LT((roll_pitch_yaw_of(rotation_of_roll_pitch_yaw(rpy)) - rpy).norm(), 1e-12);
  // J_r⁻¹(e) R₀ᵀ maps ω_W to ė for e = log(R_refᵀR): central difference along R(t) = exp([ω]× t) R₀, at a small,
  // a large and a near-π error (where the closed form has to stay finite).
  const Vec3d omega(0.3, -0.7, 0.5);
  const double h = 1e-6;
  const Mat3d R_ref = rotation_of_roll_pitch_yaw(Vec3d(0.05, -0.1, 0.3));
  for (const Vec3d& e0 : {Vec3d(1e-6, 0, 0), Vec3d(0.4, -1.2, 0.3), Vec3d(0, 3.1, 0)}) {
    const Mat3d R0 = R_ref * so3_exp<double>(e0);
    auto error_at = [&](double t) { return so3_log<double>(Mat3d(R_ref.transpose() * so3_exp<double>(Vec3d(omega * t)) * R0)); };
    const Vec3d rate = (error_at(h) - error_at(-h)) / (2 * h);
    EXPECT_LT((rate - so3_right_jacobian_inverse(e0) * R0.transpose() * omega).norm(), 1e-7) << e0.transpose();
  }
}

TEST(LandingMpc, RejectsWrongContactCount) {
  LandingMpc mpc(kMass_kg, 4);
  LandingMpcInput in = touchdown_input(LandingMpcSettings{});
  in.contact_p_W.pop_back();
  EXPECT_THROW(mpc.solve(in), InputError);
}

}  // namespace
}  // namespace aakd
