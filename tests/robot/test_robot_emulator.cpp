// The backend and the motor-board emulator in lockstep over virtual buses, with the replay controller: the robot
// stands still; with 2 % of the replies dropped it still does; a motor that stops answering mid-run is detected
// within 3 ticks and the run ends in damping then motor-off with the log complete up to there; garbage frames are
// counted and ignored; a driver caps its torque at its current limit.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "executor/replay_controller.hpp"
#include "executor/sim/simulator.hpp"
#include "robot_test_support.hpp"
#include "trajectories/trajectory_io.hpp"

namespace aakd {
namespace {

using robot_test::humanoid;
using testing::HasSubstr;

/// Standing: the base may settle this much (m) on its feet (contact slop, knee compliance under kp = 150 N m/rad).
constexpr double kStandHeightTolerance_m = 0.02;
/// Standing: base tilt (rad) at the end of the controlled part.
constexpr double kStandTiltTolerance_rad = 0.05;

struct EmulatedRun {
  RobotRunResult result;
  EmulatorSummary emulator;
  VecXd q_at_stop;  ///< the simulated robot when the host began its stop (damping)
  std::filesystem::path log;
};

EmulatedRun run_emulated(const std::string& name, const EmulatorFaults& faults, double duration_s = 1.0) {
  const RobotConfig config = robot_test::test_config();
  const VecXd q0 = robot_test::standing_pose();
  const Trajectory plan = robot_test::hold_plan(q0, 10);
  ReplayController controller(plan);
  robot_test::LockstepRig rig(config);
  EmulatorOptions eo;
  eo.q0 = q0;
  eo.faults = faults;
  MotorBoardEmulator emulator(config, humanoid(), robot_test::humanoid_actuators(), eo);
  EmulatedRun run;
  run.log = std::filesystem::temp_directory_path() / ("aakd_test_robot_emulator_" + name + ".csv");
  std::filesystem::remove(run.log);
  std::filesystem::remove(metadata_path(run.log));
  RobotRunOptions options;
  options.start_pose = q0.tail(humanoid().n_joints);
  options.duration_s = duration_s;
  options.log_path = run.log;
  RobotBackend backend(config, humanoid(), rig.host, controller, options);
  bool stopped = false;
  run.result = run_lockstep(backend, rig.host, config.control_period_s, [&](double t) {
    serve_emulator_once(emulator, rig.device, t);
    if (!stopped && (backend.state() == SafetyState::kDamping || backend.state() == SafetyState::kMotorOff)) {
      stopped = true;
      run.q_at_stop = emulator.simulator().q();
    }
  }, 10000);
  run.emulator = emulator.summary();
  return run;
}

void expect_stood(const EmulatedRun& run, const VecXd& q0) {
  EXPECT_FALSE(run.emulator.fell) << run.emulator.fall_contact << " at " << run.emulator.fall_time_s;
  ASSERT_EQ(run.q_at_stop.size(), q0.size());
  EXPECT_NEAR(run.q_at_stop[2], q0[2], kStandHeightTolerance_m);
  const Eigen::Quaterniond quat(run.q_at_stop[3], run.q_at_stop[4], run.q_at_stop[5], run.q_at_stop[6]);
  const double tilt = std::acos(std::clamp((quat.toRotationMatrix() * Vec3d::UnitZ()).z(), -1.0, 1.0));
  EXPECT_LT(tilt, kStandTiltTolerance_rad);
}

TEST(RobotEmulator, StandsStillForASecondAndTheLogValidates) {
  const EmulatedRun run = run_emulated("stand", {});
  EXPECT_TRUE(run.result.completed()) << to_string(run.result.reason) << ": " << run.result.detail;
  EXPECT_EQ(run.result.missed_replies, 0u);
  EXPECT_EQ(run.result.garbage_frames, 0u);
  EXPECT_TRUE(run.emulator.engaged);
  EXPECT_TRUE(run.emulator.released);
  // Released by the first damping frames (kp = 0, τ_ff = 0 as decoded), not only by exit-motor-mode a second later:
  // the emulator's fall criterion stops at the release.
  EXPECT_NEAR(run.emulator.released_at_s, run.result.stop_time_s, 1e-9);
  EXPECT_EQ(run.emulator.motors_in_motor_mode, 0);  // every motor got exit-motor-mode
  expect_stood(run, robot_test::standing_pose());
  // The log reads back against the model, complete, one row per tick, phases in order.
  const Trajectory log = read_trajectory(run.log, humanoid());
  EXPECT_TRUE(log.metadata.complete);
  EXPECT_EQ(log.samples(), run.result.ticks);
  EXPECT_EQ(log.phase_name(0), "preflight");
  int running = 0;
  for (int k = 0; k < log.samples(); ++k) running += log.phase_name(k) == "running";
  EXPECT_NEAR(running * 0.002, 1.0, 0.004);
  // Measured knee angle while running: the replay target within 0.05 rad (gravity sag under kp 150 N m/rad).
  const Eigen::VectorXd knee = log.column("q/right_knee");
  for (int k = 0; k < log.samples(); ++k)
    if (log.phase_name(k) == "running") {
      EXPECT_NEAR(knee[k], robot_test::kStandingKnee_rad, 0.05) << k;
    }
}

TEST(RobotEmulator, TwoPercentDroppedRepliesAreTolerated) {
  EmulatorFaults faults;
  faults.drop_rate = 0.02;
  faults.seed = 5;
  const EmulatedRun run = run_emulated("drops", faults);
  EXPECT_TRUE(run.result.completed()) << to_string(run.result.reason) << ": " << run.result.detail;
  EXPECT_GT(run.emulator.replies_dropped, 100u);  // ~2 % of ~25000 replies: the fault really fired
  EXPECT_GT(run.result.resent_commands, 0u);
  expect_stood(run, robot_test::standing_pose());
}

TEST(RobotEmulator, SilentMotorEndsInDampingThenMotorOffWithACompleteLog) {
  EmulatorFaults faults;
  faults.silent_joint = "right_hip_pitch";
  faults.silent_after_s = 0.6;  // in the running phase
  const EmulatedRun run = run_emulated("silent", faults);
  EXPECT_EQ(run.result.reason, StopReason::kMissedReplies);
  EXPECT_THAT(run.result.detail, HasSubstr("'right_hip_pitch' missed 3 replies"));
  // The emulator goes silent at the first frame at or after 0.6 s: the tick at 0.600 (virtual clock).
  EXPECT_GT(run.result.stop_time_s, 0.6);
  EXPECT_LE(run.result.stop_time_s, 0.6 + 3 * 0.002 + 1e-9);
  EXPECT_EQ(run.result.final_state, SafetyState::kDone);
  EXPECT_EQ(run.emulator.motors_in_motor_mode, 0);
  const Trajectory log = read_trajectory(run.log, humanoid());
  EXPECT_TRUE(log.metadata.complete);
  EXPECT_EQ(log.samples(), run.result.ticks);
  EXPECT_EQ(log.metadata.notes.at("end"), "missed replies");
  EXPECT_EQ(log.phase_name(log.samples() - 1), "done");
}

TEST(RobotEmulator, GarbageFramesAreCountedAndIgnored) {
  EmulatorFaults faults;
  faults.garbage_rate = 0.01;
  faults.seed = 9;
  const EmulatedRun run = run_emulated("garbage", faults);
  EXPECT_TRUE(run.result.completed()) << to_string(run.result.reason) << ": " << run.result.detail;
  EXPECT_GT(run.emulator.garbage_sent, 50u);  // ~1 % of ~11000 replies
  EXPECT_EQ(run.result.garbage_frames, run.emulator.garbage_sent);  // every one seen, none taken for a reply
  expect_stood(run, robot_test::standing_pose());
}

// The firmware's current loop caps the PD law's torque at I_MAX, i.e. at the protocol's torque range: the emulated
// driver hands the physics no more (a reply then never saturates its torque field either).
TEST(RobotEmulator, ADriverCapsItsTorqueAtItsCurrentLimit) {
  const RobotConfig config = robot_test::test_config();
  EmulatorOptions eo;
  eo.q0 = robot_test::standing_pose();
  eo.gantry = false;
  MotorBoardEmulator emulator(config, humanoid(), robot_test::humanoid_actuators(), eo);
  const int j = humanoid().joint_index("right_shoulder_pitch");
  const JointMotor& m = config.motors[static_cast<std::size_t>(j)];
  emulator.on_frame(m.bus, make_special_frame(SpecialCommand::kEnterMotorMode, m.motor_id), 0);
  JointCommand pull;  // 1 rad away at kp 100: the PD law asks 100 N·m of a driver flashed for ±36 N·m
  pull.q_des = eo.q0[Model::q_index(j)] + 1.0;
  pull.kp = 100;
  emulator.on_frame(m.bus, encode_command(to_motor_command(m, pull), m.protocol.ranges, m.motor_id).frame, 0);
  emulator.advance_to(0.001);
  EXPECT_DOUBLE_EQ(emulator.simulator().report().tau_request[j], joint_torque(m, m.protocol.ranges.torque_Nm.max));
}

}  // namespace
}  // namespace aakd
