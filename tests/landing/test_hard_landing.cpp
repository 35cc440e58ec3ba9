// Hard landings, the regression for issue 6: the humanoid arriving the way the lateral jump's plan arrives
// (~1.8 m/s down, 0.4 m/s sideways) must land and stand by every landing criterion. Before the foot placement and the
// foot-level support set (docs/landing.md) this fell on its side ('left_hand_contact') within 1 s.
//
// The criteria themselves are the landing criteria (LandingCriteria{}: 2 s after touchdown |roll|, |pitch| < 0.2 rad,
// base height within 5 cm of standing, only feet touched, no foot point slid > 5 cm, torque requests inside the
// envelope); they are not loosened here. The extra margins asserted below come from the measured runs, with room
// for other seeds and small model changes:
//   - final |roll|, |pitch| < 0.05 rad (measured ≤ 0.018 sideways, ≤ 0.022 diagonal): a landing that only just
//     passes 0.2 rad is not the controller this test protects;
//   - foot slide < 2 cm (measured 1–3 mm; the lateral jump slides 3 mm): the support set keeps the feet planted.
// No extra torque margin: the hip ab/ad reaches 93 % of its envelope in the sideways drop (it was 118 % before), so
// only the criterion's 100 % is asserted.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <string>

#include "executor/landing/sim_execution.hpp"
#include "executor/sim/sensors.hpp"
#include "executor/sim/sim_log.hpp"
#include "executor/sim/simulator.hpp"
#include "trajectories/trajectory_io.hpp"
#include "landing_test_models.hpp"

namespace aakd {
namespace {

using testing::crouched_configuration;
using testing::landing_humanoid;
using testing::landing_humanoid_actuators;
using testing::landing_posture;

/// The release: the feet this far above the floor, falling at this speed, moving sideways. Touchdown then comes
/// after the phase machine's min_flight_s (contacts are ignored that long after the controller starts in flight)
/// at √(v₀² + 2 g h) = 1.80 m/s (the simulator log: 1.7–1.8 m/s at first contact, 0.06 s; the CoM keeps its
/// 0.4 m/s sideways, the torso slows to 0.27 m/s while the legs swing out to the placement).
constexpr double kReleaseClearance_m = 0.092;
constexpr double kReleaseFallSpeed_mps = 1.2;
constexpr double kSidewaysSpeed_mps = 0.4;  ///< the lateral jump's touchdown velocity, sideways
constexpr double kDiagonalSpeed_mps = 0.3;  ///< per horizontal axis
constexpr double kMaxTilt_rad = 0.05;
constexpr double kMaxSlide_m = 0.02;
constexpr double kTimeout_s = 1.0;  ///< until touchdown
constexpr double kReleaseToTouchdown_s = 0.06;  ///< first contact after the release (the log)
/// The largest pitch rate at the release the landing stands up from in either sense (measured: +2 rad/s stands,
/// −2 falls backwards); a flip arrives with 12–14 rad/s (docs/landing.md, "Session 9").
constexpr double kLandablePitchRate_radps = 1.0;
constexpr double kSpinYawRate_radps = 6.5;  ///< the AAKD spin's yaw rate at touchdown
constexpr double kSlipperiestFloorMu = 0.6;  ///< the campaign's floor friction is drawn from [0.6, 1.0]
constexpr double kMaxYawTurnedBack_rad = 0.1;
constexpr double kFastDiagonalSpeed_mps = 0.5;       ///< per horizontal axis, with the spin's yaw rate
constexpr double kMaxSpinningDiagonalSlide_m = 0.04;  ///< measured 3.3 cm (the criterion's 5 cm is for the campaign)

/// Sensor noise of the noisy case (the drop test's): the controllers see only the estimate.
SimConfig noisy_config() {
  SimConfig config;
  config.sensors.encoder_velocity.noise_std = 0.02;
  config.sensors.imu_orientation.noise_std = 2e-3;
  config.sensors.imu_gyro.noise_std = 0.01;
  config.sensors.imu_accel.noise_std = 0.1;
  return config;
}

/// `yaw_rate_radps`, `pitch_rate_radps`: the base's angular velocity about z and y at the release (a pitching release
/// starts pitched back by half the turn it makes before touchdown); `log`: where to log the run (none if empty).
ExecutionOutcome hard_drop(const Vec3d& horizontal_velocity_W, const SimConfig& config, unsigned seed,
                           double yaw_rate_radps = 0, const LandingControllerSettings& settings = {},
                           const std::filesystem::path& log_path = {}, double pitch_rate_radps = 0) {
  const Model& model = landing_humanoid();
  Simulator sim(model, landing_humanoid_actuators(), config);
  VecXd q0 = crouched_configuration(model, kReleaseClearance_m);
  const Mat3d R0 = Eigen::AngleAxisd(-0.5 * pitch_rate_radps * kReleaseToTouchdown_s, Vec3d::UnitY()).toRotationMatrix();
  q0.segment<4>(3) = rotation_to_quaternion(R0);
  const Vec3d v0_W = horizontal_velocity_W + Vec3d(0, 0, -kReleaseFallSpeed_mps);
  VecXd v0 = VecXd::Zero(model.nv);
  v0.segment<3>(3) = R0.transpose() * v0_W;
  v0.head<3>() = R0.transpose() * Vec3d(0, pitch_rate_radps, yaw_rate_radps);
  sim.reset(q0, v0);
  SensorModel sensors(model, config.sensors, config.time_step_s, seed);
  const LandingTarget target{landing_posture(model), 0, 0};
  LandingController controller(model, nullptr, target, q0.head<3>(), v0_W, settings);
  std::optional<SimLogWriter> log;
  if (!log_path.empty()) log.emplace(log_path, sim, "test_landing_hard", std::map<std::string, std::string>{});
  const ExecutionOutcome out = run_sim_execution(sim, sensors, controller, target, LandingCriteria{}, kTimeout_s,
                                                 log ? &*log : nullptr);
  if (log) log->finish({});
  std::cout << "hard drop at (" << horizontal_velocity_W.transpose() << ") m/s: " << out.reason << "; roll "
            << out.final_roll_rad << " pitch " << out.final_pitch_rad << " height " << out.base_height_m
            << " (nominal " << out.nominal_height_m << ") slide " << out.max_slide_m << "\n";
  return out;
}

void expect_stands(const ExecutionOutcome& out) {
  ASSERT_TRUE(out.landed);
  EXPECT_TRUE(out.standing) << out.reason;
  EXPECT_LT(std::abs(out.final_roll_rad), kMaxTilt_rad);
  EXPECT_LT(std::abs(out.final_pitch_rad), kMaxTilt_rad);
  EXPECT_LT(out.max_slide_m, kMaxSlide_m);
  EXPECT_EQ(out.events.wbic_failures, 0);
  EXPECT_EQ(out.events.mpc_failures, 0);
}

TEST(HardLanding, SidewaysDropAtJumpSpeedLandsAndStands) {
  expect_stands(hard_drop(Vec3d(0, kSidewaysSpeed_mps, 0), SimConfig{}, 1));
}

TEST(HardLanding, PitchingDropLandsAndStands) {
  for (const double rate : {kLandablePitchRate_radps, -kLandablePitchRate_radps}) {
    expect_stands(hard_drop(Vec3d::Zero(), SimConfig{}, 4, 0, {}, {}, rate));
  }
}

TEST(HardLanding, DiagonalDropWithNoisySensorsLandsAndStands) {
  // Backwards and sideways at once (the same horizontal speed, 0.42 m/s), the estimator fed noisy sensors.
  expect_stands(hard_drop(Vec3d(-kDiagonalSpeed_mps, kDiagonalSpeed_mps, 0), noisy_config(), 2));
}

/// How far the yaw turns back after the landing has stopped it: the largest yaw reached after touchdown less the
/// final yaw (the yaw rate is positive).
double yaw_turned_back_rad(const std::filesystem::path& log_path, double touchdown_s) {
  const Trajectory log = read_trajectory(log_path);
  double peak = -1e9, last = 0;
  for (int k = 0; k < log.samples(); ++k) {
    if (log.time[k] < touchdown_s) continue;
    last = roll_pitch_yaw_of(base_rotation<double>(VecXd(log.q.row(k).transpose()))).z();
    peak = std::max(peak, last);
  }
  return peak - last;
}

TEST(HardLanding, SpinningDropStopsItsYawWithoutTurningBack) {
  // The AAKD spin's touchdown (falling 1.8 m/s with 6.5 rad/s of yaw left) on the campaign's slipperiest floor.
  // With the MPC's reference at the touchdown yaw the landing stopped the yaw 0.33 rad further on and turned it back
  // 0.28 rad (measured); with the reference where the yaw comes to rest it turns back 0.03 rad.
  SimConfig config = noisy_config();
  config.terrain.friction = kSlipperiestFloorMu;
  const std::filesystem::path log_path = std::filesystem::path(::testing::TempDir()) / "aakd_spinning_drop.csv";
  std::filesystem::remove(log_path);
  std::filesystem::remove(std::filesystem::path(log_path).replace_extension(".meta.json"));
  const ExecutionOutcome out = hard_drop(Vec3d::Zero(), config, 3, kSpinYawRate_radps, {}, log_path);
  expect_stands(out);
  EXPECT_LT(yaw_turned_back_rad(log_path, out.touchdown_s), kMaxYawTurnedBack_rad);
}

TEST(HardLanding, SpinningDiagonalDropOnTheSlipperiestFloorKeepsItsFeet) {
  // Stopping the yaw and 0.7 m/s of horizontal velocity at once asks the feet for more friction than the floor
  // has at the pyramid's corners (√2 μ): with the controllers' μ at the floor's 0.6 a foot slid 5.4 cm (measured),
  // with the margin (0.5) 3.3 cm.
  SimConfig config = noisy_config();
  config.terrain.friction = kSlipperiestFloorMu;
  const ExecutionOutcome out =
      hard_drop(Vec3d(-kFastDiagonalSpeed_mps, kFastDiagonalSpeed_mps, 0), config, 3, kSpinYawRate_radps);
  ASSERT_TRUE(out.landed);
  EXPECT_TRUE(out.standing) << out.reason;
  EXPECT_LT(out.max_slide_m, kMaxSpinningDiagonalSlide_m);
}

}  // namespace
}  // namespace aakd
