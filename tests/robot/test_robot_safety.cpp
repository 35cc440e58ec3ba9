// The safety layer: limits before encoding, the watchdog, pre-flight, the soft ramp, the state machine, and the
// backend's safe stop over virtual buses with ideal motors (no physics): a silent motor is detected within 3 ticks,
// and what is then sent is damping for damping_duration_s, then exit-motor-mode, then nothing; the same on SIGINT.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <csignal>
#include <cmath>
#include <filesystem>
#include <limits>

#include "executor/can/imu.hpp"
#include "executor/replay_controller.hpp"
#include "executor/robot/rt_loop.hpp"
#include "executor/robot/safety.hpp"
#include "robot_test_support.hpp"
#include "trajectories/trajectory_io.hpp"

namespace aakd {
namespace {

using robot_test::humanoid;
using testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Range [-1, 2] rad, 10 rad/s, torque 30 N·m, kp ≤ 400, kd ≤ 8, |τ_ff| ≤ 36 N·m (the protocol's range).
JointSafetyLimits test_limits() { return {-1.0, 2.0, 10.0, 30.0, 400.0, 8.0, 36.0}; }

TEST(Limits, ClampEveryFieldAndFlagIt) {
  JointCommand c{50, 3, -20, 500, 9};
  // Measured at the clamped targets, so the PD term is zero and the torque is τ_ff's alone.
  const std::uint32_t flags = limit_command(c, test_limits(), 2.0, -10.0);
  EXPECT_EQ(flags, kLimitPosition | kLimitVelocity | kLimitTorque | kLimitGain);
  EXPECT_EQ(c.q_des, 2.0);
  EXPECT_EQ(c.qd_des, -10.0);
  EXPECT_EQ(c.tau_ff, 30.0);
  EXPECT_EQ(c.kp, 400.0);
  EXPECT_EQ(c.kd, 8.0);
  JointCommand inside{1, 0.5, 1, 10, 1};
  EXPECT_EQ(limit_command(inside, test_limits(), 0.5, 1.0), kLimitNone);
  EXPECT_EQ(inside.q_des, 0.5);
}

// The driver applies kp·(q_des − q) + kd·(q̇_des − q̇) + τ_ff: the bound is on that torque at the measured state.
TEST(Limits, TheDriversPdTorqueAtTheMeasuredStateStaysWithinTheBound) {
  const double q = 0.5, qd = -2.0;
  JointCommand c{0, 1.0, 0, 100, 2};  // PD term 100 · 0.5 + 2 · 2 = 54 N·m
  EXPECT_EQ(limit_command(c, test_limits(), q, qd), kLimitTorque);
  EXPECT_DOUBLE_EQ(driver_torque(c, q, qd), 30.0);
  EXPECT_DOUBLE_EQ(c.tau_ff, -24.0);
  EXPECT_EQ(c.kp, 100.0);  // the gains stay: τ_ff alone brings it back
  JointCommand down{0, 0.0, 0, 100, 2};  // −50 + 4 = −46 N·m
  limit_command(down, test_limits(), q, qd);
  EXPECT_DOUBLE_EQ(driver_torque(down, q, qd), -30.0);
}

// A controller that keeps its torque inside the bound with a τ_ff beyond it (cancelling a large PD term) is obeyed.
TEST(Limits, AFeedForwardThatCancelsPartOfThePdTermIsKept) {
  JointCommand c{-34, 1.0, 0, 120, 0};  // 120 · 0.5 − 34 = 26 N·m
  EXPECT_EQ(limit_command(c, test_limits(), 0.5, 0.0), kLimitNone);
  EXPECT_EQ(c.tau_ff, -34.0);
  EXPECT_DOUBLE_EQ(driver_torque(c, 0.5, 0.0), 26.0);
}

// When even the largest τ_ff cannot cancel the excess, the gains are softened so that the torque is at the bound.
TEST(Limits, GainsSoftenWhenTheFeedForwardCannotCancelTheExcess) {
  JointCommand c{0, 1.5, 0, 400, 8};  // 400 · 1.5 + 8 · 5 = 640 N·m
  EXPECT_EQ(limit_command(c, test_limits(), 0.0, -5.0), kLimitTorque | kLimitGain);
  EXPECT_EQ(c.tau_ff, -36.0);
  EXPECT_NEAR(driver_torque(c, 0.0, -5.0), 30.0, 1e-12);
  EXPECT_NEAR(c.kp / c.kd, 400.0 / 8.0, 1e-12);  // both by the same factor: the same damping ratio
  EXPECT_GT(c.kp, 0.0);
}

TEST(Limits, NonFiniteFieldsBecomeHarmless) {
  JointCommand c{kNaN, kNaN, kNaN, 100, kNaN};
  EXPECT_TRUE(limit_command(c, test_limits(), 0.0, 0.0) & kLimitNonFinite);
  EXPECT_EQ(c.kp, 0.0);  // no target: no stiffness either
  EXPECT_EQ(c.tau_ff, 0.0);
  EXPECT_EQ(c.qd_des, 0.0);
  EXPECT_EQ(c.kd, 0.0);
  EXPECT_TRUE(std::isfinite(c.q_des));
}

TEST(Watchdog, SilentMotorTripsOnItsThirdMissedTick) {
  Watchdog dog({"a", "b"}, 3, 3);
  EXPECT_FALSE(dog.end_tick({true, true}, false));
  EXPECT_FALSE(dog.end_tick({true, false}, false));
  EXPECT_FALSE(dog.end_tick({true, false}, false));
  const auto trip = dog.end_tick({true, false}, false);
  ASSERT_TRUE(trip);
  EXPECT_EQ(trip->reason, StopReason::kMissedReplies);
  EXPECT_EQ(trip->motor, 1);
  EXPECT_THAT(trip->detail, HasSubstr("'b' missed 3 replies"));
}

TEST(Watchdog, IsolatedMissesAndOverrunsDoNotTrip) {
  Watchdog dog({"a"}, 3, 3);
  for (int k = 0; k < 98; ++k) EXPECT_FALSE(dog.end_tick({k % 3 != 0}, k % 3 == 0));  // every third tick missed
  EXPECT_EQ(dog.missed_total(), 33u);
  EXPECT_FALSE(dog.end_tick({true}, true));
  EXPECT_FALSE(dog.end_tick({true}, true));
  const auto trip = dog.end_tick({true}, true);
  ASSERT_TRUE(trip);
  EXPECT_EQ(trip->reason, StopReason::kOverruns);
}

TEST(Preflight, ReportsEachProblem) {
  const RobotConfig config = robot_test::test_config();
  const int n = humanoid().n_joints;
  const Eigen::VectorXd start = robot_test::standing_pose().tail(n);
  std::vector<PreflightReading> ok(n);
  for (int j = 0; j < n; ++j) ok[j] = {true, start[j], 40.0};
  EXPECT_TRUE(preflight_problems(config, ok, start).empty());

  auto bad = ok;
  const int knee = humanoid().joint_index("left_knee");
  const int elbow = humanoid().joint_index("right_elbow");
  const int yaw = humanoid().joint_index("right_hip_yaw");
  bad[knee].replied = false;
  bad[elbow].q_joint = 1.5;  // beyond its upper limit 0.2
  bad[yaw].q_joint = start[yaw] + 0.8;
  for (auto& r : bad) r.bus_voltage = 12.0;
  const auto problems = preflight_problems(config, bad, start);
  ASSERT_EQ(problems.size(), 5u);  // silent knee; elbow beyond limits and far from start; yaw far; voltage
  EXPECT_THAT(problems[0], HasSubstr("'right_hip_yaw': at"));
  EXPECT_THAT(problems[1], HasSubstr("'left_knee': no reply from motor 4 on bus 'left_leg'"));
  EXPECT_THAT(problems[2], HasSubstr("'right_elbow': at 1.500 rad, outside its limits"));
  EXPECT_THAT(problems[4], HasSubstr("bus voltage 12.0 V"));
}

TEST(Ramp, StartsSoftEndsAtTheTargetAndItsRateIsTheDerivative) {
  SafetySettings s;
  s.ramp_duration_s = 2;
  const JointCommand start = ramp_command(0.3, 1.3, 0, s);
  EXPECT_EQ(start.q_des, 0.3);
  EXPECT_EQ(start.qd_des, 0.0);
  EXPECT_EQ(start.kp, 0.0);
  const JointCommand end = ramp_command(0.3, 1.3, 2.5, s);
  EXPECT_EQ(end.q_des, 1.3);
  EXPECT_EQ(end.qd_des, 0.0);
  EXPECT_EQ(end.kp, s.ramp_kp);
  EXPECT_EQ(end.kd, s.ramp_kd);
  // qd_des is the analytic derivative of q_des: central differences, h = 1e-5 s, error O(h^2) ~ 1e-10.
  for (double t : {0.1, 0.7, 1.0, 1.9}) {
    const double h = 1e-5;
    const double fd = (ramp_command(0.3, 1.3, t + h, s).q_des - ramp_command(0.3, 1.3, t - h, s).q_des) / (2 * h);
    EXPECT_NEAR(ramp_command(0.3, 1.3, t, s).qd_des, fd, 1e-8) << t;
  }
}

TEST(Supervisor, FaultGoesThroughDampingToMotorOff) {
  SafetySettings s;
  s.ramp_duration_s = 1;
  s.damping_duration_s = 0.5;
  s.motor_off_repeats = 3;
  SafetySupervisor sup(s);
  sup.begin(0);
  sup.preflight_passed(0.01);
  EXPECT_EQ(sup.state(), SafetyState::kRamp);
  sup.advance(1.02);
  EXPECT_EQ(sup.state(), SafetyState::kRunning);
  sup.stop(StopReason::kMissedReplies, "x", 1.5);
  sup.stop(StopReason::kSignal, "y", 1.6);  // the first reason is kept
  EXPECT_EQ(sup.state(), SafetyState::kDamping);
  EXPECT_EQ(sup.reason(), StopReason::kMissedReplies);
  sup.advance(1.99);
  EXPECT_EQ(sup.state(), SafetyState::kDamping);
  sup.advance(2.0);
  EXPECT_EQ(sup.state(), SafetyState::kMotorOff);
  for (int k = 0; k < 3; ++k) {
    sup.advance(2.0 + 0.002 * k);
    EXPECT_EQ(sup.state(), SafetyState::kMotorOff);
    sup.motor_off_sent();
  }
  sup.advance(2.01);
  EXPECT_EQ(sup.state(), SafetyState::kDone);
}

TEST(Supervisor, PreflightFailureSkipsDamping) {
  SafetySupervisor sup(SafetySettings{});
  sup.begin(0);
  sup.stop(StopReason::kPreflightFailed, "far from start", 0.004);
  EXPECT_EQ(sup.state(), SafetyState::kMotorOff);
  SafetySupervisor timeout(SafetySettings{});
  timeout.begin(0);
  timeout.advance(0.2);  // past preflight_timeout_s = 0.1 without a decision
  EXPECT_EQ(timeout.state(), SafetyState::kMotorOff);
  EXPECT_EQ(timeout.reason(), StopReason::kPreflightFailed);
}

/// Ideal motors for the backend tests: each reply reports the commanded position (so the robot "follows" exactly),
/// plus a level IMU and closed foot switches every tick. A motor or the IMU can be silenced from a time on.
struct IdealRobot {
  IdealRobot(const RobotConfig& config, robot_test::LockstepRig& rig, const Eigen::VectorXd& start)
      : config(config), rig(rig), p(config.motors.size()) {
    for (std::size_t j = 0; j < p.size(); ++j) p[j] = motor_position(config.motors[j], start[static_cast<int>(j)]);
  }
  void serve(double t) {
    rig.sniff(t, config);
    if (t != last_t) {
      last_t = t;
      if (t < imu_silent_after) {
        ImuSample level;
        level.a_B = Eigen::Vector3d(0, 0, 9.81);
        for (const CanFrame& f : encode_imu_frames(level, seq++, config.imu.base_id))
          rig.device.bus(config.imu.bus).send(f);
      }
      rig.device.bus(config.contacts.bus)
          .send(contact_switch_frame(std::vector<bool>(humanoid().foot_contacts().size(), true), config.contacts.id));
    }
    while (auto r = rig.device.receive_any(std::chrono::microseconds::zero())) {
      for (std::size_t j = 0; j < config.motors.size(); ++j) {
        const JointMotor& m = config.motors[j];
        if (m.bus != r->bus || m.motor_id != r->frame.id) continue;
        if (auto c = decode_command(r->frame, m.protocol.ranges)) p[j] = c->position_rad;
        if (static_cast<int>(j) == silent_motor && t >= silent_after) continue;
        MotorReply reply;
        reply.motor_id = static_cast<std::uint8_t>(m.motor_id);
        reply.position_rad = p[j];
        reply.voltage_V = 40;
        rig.device.bus(r->bus).send(encode_reply(reply, m.protocol));
      }
    }
  }
  const RobotConfig& config;
  robot_test::LockstepRig& rig;
  std::vector<double> p;
  int silent_motor = -1;
  double silent_after = 1e9;
  double imu_silent_after = 1e9;
  double last_t = -1;
  std::uint8_t seq = 0;
};

struct SafeStopRun {
  RobotRunResult result;
  std::vector<robot_test::SentFrame> sent;
};

/// Runs the replay controller holding the start pose on ideal motors, with an optional fault.
SafeStopRun run_ideal(const RobotConfig& config, const std::function<void(IdealRobot&)>& fault,
                      const std::function<std::optional<StopReason>(double)>& external = {},
                      const std::filesystem::path& log = {}) {
  const Eigen::VectorXd q0 = robot_test::standing_pose();
  const Trajectory plan = robot_test::hold_plan(q0, 10);
  ReplayController controller(plan);
  robot_test::LockstepRig rig(config);
  RobotRunOptions options;
  options.start_pose = q0.tail(humanoid().n_joints);
  options.duration_s = 1.0;
  options.log_path = log;
  RobotBackend backend(config, humanoid(), rig.host, controller, options);
  IdealRobot robot(config, rig, options.start_pose);
  fault(robot);
  SafeStopRun run;
  run.result = run_lockstep(backend, rig.host, config.control_period_s, [&](double t) { robot.serve(t); }, 5000,
                            external);
  rig.sniff(1e9, config);
  run.sent = rig.sent;
  return run;
}

/// Checks that from `from_s` on the host sent damping commands to every motor for damping_duration_s, then
/// exit-motor-mode motor_off_repeats times per motor, and nothing after.
void expect_damping_then_motor_off(const RobotConfig& config, const SafeStopRun& run, double from_s) {
  const std::size_t n = config.motors.size();
  std::size_t damping = 0, off = 0;
  double last_damping_t = -1, first_off_t = 1e9, last_off_t = -1;
  for (const robot_test::SentFrame& s : run.sent) {
    if (s.t_s < from_s) continue;
    int j = -1;
    for (std::size_t k = 0; k < n; ++k)
      if (config.motors[k].bus == s.bus && config.motors[k].motor_id == s.frame.id) j = static_cast<int>(k);
    ASSERT_GE(j, 0);
    if (auto special = special_command_of(s.frame)) {
      EXPECT_EQ(*special, SpecialCommand::kExitMotorMode);
      ++off;
      first_off_t = std::min(first_off_t, s.t_s);
      last_off_t = s.t_s;
      continue;
    }
    const auto c = decode_command(s.frame, config.motors[j].protocol.ranges);
    ASSERT_TRUE(c);
    const JointCommand jc = to_joint_command(config.motors[j], *c);
    EXPECT_EQ(c->kp_Nm_per_rad, 0.0) << "t = " << s.t_s;
    // kd is quantised over 0..5 N m s/rad in 4095 steps on the motor side, times belt^2 on the joint side.
    EXPECT_NEAR(jc.kd, config.safety.damping_kd_Nms, 5.0 / 4095 * 4) << config.motors[j].joint;
    EXPECT_NEAR(jc.tau_ff, 0.0, 0.05);  // zero torque code 2047 decodes to -0.009 N m (x belt ratio)
    EXPECT_LT(s.t_s, first_off_t);
    ++damping;
    last_damping_t = s.t_s;
  }
  // Damping on every tick of damping_duration_s (resends of lost replies may add a few frames).
  const auto ticks = static_cast<std::size_t>(std::lround(config.safety.damping_duration_s / config.control_period_s));
  EXPECT_GE(damping, ticks * n);
  EXPECT_NEAR(last_damping_t - from_s, config.safety.damping_duration_s, 1.5 * config.control_period_s);
  EXPECT_GE(off, static_cast<std::size_t>(config.safety.motor_off_repeats) * n);
  EXPECT_NEAR(last_off_t - first_off_t, (config.safety.motor_off_repeats - 1) * config.control_period_s, 1e-9);
}

TEST(BackendSafety, SilentMotorIsDetectedWithinThreeTicksThenDampingThenMotorOff) {
  const RobotConfig config = robot_test::test_config();
  const double period = config.control_period_s;
  const double silent_after = 0.5;  // s: in the running phase (ramp 0.2 s)
  const auto log = std::filesystem::temp_directory_path() / "aakd_test_robot_safety_silent.csv";
  std::filesystem::remove(log);
  std::filesystem::remove(metadata_path(log));
  const SafeStopRun run = run_ideal(config, [&](IdealRobot& r) {
    r.silent_motor = humanoid().joint_index("left_knee");
    r.silent_after = silent_after;
  }, {}, log);
  EXPECT_EQ(run.result.reason, StopReason::kMissedReplies);
  EXPECT_THAT(run.result.detail, HasSubstr("'left_knee' missed 3 replies"));
  EXPECT_EQ(run.result.final_state, SafetyState::kDone);
  // Silent from the tick at 0.5 s: replies missing in ticks 0.500, 0.502, 0.504; the stop starts at 0.506 at latest.
  EXPECT_GT(run.result.stop_time_s, silent_after);
  EXPECT_LE(run.result.stop_time_s, silent_after + 3 * period + 1e-9);
  expect_damping_then_motor_off(config, run, run.result.stop_time_s);
  // The log holds every tick up to the end and says how it ended.
  const Trajectory t = read_trajectory(log);
  EXPECT_TRUE(t.metadata.complete);
  EXPECT_EQ(t.samples(), run.result.ticks);
  EXPECT_EQ(t.metadata.notes.at("end"), "missed replies");
  EXPECT_EQ(t.phase_name(t.samples() - 1), "done");
  const Eigen::VectorXd missed = t.column("reply/missed/left_knee");
  EXPECT_EQ(missed.maxCoeff(), 3);
}

TEST(BackendSafety, SigintStartsTheSameSafeStop) {
  const RobotConfig config = robot_test::test_config();
  StopSignals signals;
  const double at = 0.4;
  const SafeStopRun run = run_ideal(config, [](IdealRobot&) {}, [&](double t) -> std::optional<StopReason> {
    if (t >= at && !signals.requested()) std::raise(SIGINT);  // the handler only sets the flag
    if (signals.requested()) return StopReason::kSignal;
    return std::nullopt;
  });
  EXPECT_EQ(signals.signal_number(), SIGINT);
  EXPECT_EQ(run.result.reason, StopReason::kSignal);
  EXPECT_NEAR(run.result.stop_time_s, at, 1e-9);
  expect_damping_then_motor_off(config, run, at);
}

TEST(BackendSafety, StaleImuStops) {
  const RobotConfig config = robot_test::test_config();
  const SafeStopRun run = run_ideal(config, [](IdealRobot& r) { r.imu_silent_after = 0.6; });
  EXPECT_EQ(run.result.reason, StopReason::kStaleData);
  EXPECT_THAT(run.result.detail, HasSubstr("no IMU sample"));
  EXPECT_LE(run.result.stop_time_s, 0.6 + 4 * config.control_period_s + 1e-9);
}

TEST(BackendSafety, PreflightFailureNeverEngagesTheMotors) {
  const RobotConfig config = robot_test::test_config();
  const int elbow = humanoid().joint_index("left_elbow");
  const SafeStopRun run = run_ideal(config, [&](IdealRobot& r) {
    r.p[elbow] = motor_position(config.motors[elbow], -2.0);  // 2 rad from the start pose
  });
  EXPECT_EQ(run.result.reason, StopReason::kPreflightFailed);
  ASSERT_EQ(run.result.preflight_problems.size(), 1u);
  EXPECT_THAT(run.result.preflight_problems[0], HasSubstr("'left_elbow': at -2.000 rad"));
  for (const robot_test::SentFrame& s : run.sent) {
    if (special_command_of(s.frame)) continue;
    for (const JointMotor& m : config.motors) {
      if (m.bus != s.bus || m.motor_id != s.frame.id) continue;
      EXPECT_EQ(decode_command(s.frame, m.protocol.ranges)->kp_Nm_per_rad, 0.0);
    }
  }
  EXPECT_EQ(run.result.final_state, SafetyState::kDone);
}

TEST(BackendSafety, CompletedRunEndsInDampingThenMotorOff) {
  const RobotConfig config = robot_test::test_config();
  const SafeStopRun run = run_ideal(config, [](IdealRobot&) {});
  EXPECT_TRUE(run.result.completed()) << run.result.detail;
  EXPECT_EQ(run.result.missed_replies, 0u);
  // Ramp 0.2 s + 1 s of running (within a tick).
  EXPECT_NEAR(run.result.stop_time_s, 1.2, 2 * config.control_period_s);
  expect_damping_then_motor_off(config, run, run.result.stop_time_s);
}

}  // namespace
}  // namespace aakd
