// End to end over real pseudo-terminals: the emulator answers as SLCAN adapters (device role) on four ptys, one per
// bus, in its own thread and in real time; the backend opens them as SLCAN hosts and runs the replay controller at
// 500 Hz on CLOCK_MONOTONIC. The robot must stand, the run must end in motor-off, and the loop's timing statistics
// are printed (docs/benchmarks.md records them).
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <iostream>
#include <thread>

#include <fmt/format.h>

#include "executor/can/slcan.hpp"
#include "executor/replay_controller.hpp"
#include "executor/robot/rt_loop.hpp"
#include "executor/sim/simulator.hpp"
#include "robot_test_support.hpp"
#include "trajectories/trajectory_io.hpp"

namespace aakd {
namespace {

using robot_test::humanoid;

struct PtyRun {
  RobotRunResult result;
  EmulatorSummary emulator;
};

PtyRun run_over_ptys(const EmulatorFaults& faults, const std::string& name) {
  RobotConfig config = robot_test::test_config();
  config.realtime.lock_memory = false;  // MCL_FUTURE in a test process could starve later allocations
  const VecXd q0 = robot_test::standing_pose();
  const Trajectory plan = robot_test::hold_plan(q0, 10);
  ReplayController controller(plan);

  std::vector<PseudoTerminal> ptys;
  CanBusGroup device;
  for (std::size_t b = 0; b < config.buses.size(); ++b) {
    ptys.push_back(open_pseudo_terminal());
    device.add(std::make_unique<SlcanDevice>(std::move(ptys.back().master)));
  }
  EmulatorOptions eo;
  eo.q0 = q0;
  eo.faults = faults;
  MotorBoardEmulator emulator(config, humanoid(), robot_test::humanoid_actuators(), eo);
  std::atomic<bool> stop{false};
  // The emulator stands for the motor boards, which answer within microseconds: on a loaded machine it needs
  // SCHED_FIFO too (below the loop's priority), or its replies come late. Refused: the test runs without it.
  std::thread emulator_thread([&] {
    RealtimeSettings rt;
    rt.priority = config.realtime.priority - 1;
    rt.lock_memory = false;
    apply_realtime_settings(rt);
    serve_emulator(emulator, device, [&] { return stop.load(); });
  });

  PtyRun run;
  try {
    CanBusGroup host;
    for (const PseudoTerminal& pty : ptys) host.add(SlcanHost::open(pty.slave_path));
    RobotRunOptions options;
    options.start_pose = q0.tail(humanoid().n_joints);
    options.duration_s = 1.0;
    options.handle_signals = false;
    options.log_path = std::filesystem::temp_directory_path() / ("aakd_test_robot_e2e_" + name + ".csv");
    std::filesystem::remove(options.log_path);
    std::filesystem::remove(metadata_path(options.log_path));
    run.result = run_on_robot(config, humanoid(), host, controller, options);
    // The log reads back against the model.
    const Trajectory log = read_trajectory(options.log_path, humanoid());
    EXPECT_EQ(log.samples(), run.result.ticks);
  } catch (...) {
    stop = true;
    emulator_thread.join();
    throw;
  }
  stop = true;
  emulator_thread.join();
  run.emulator = emulator.summary();
  const TickTimingSummary& t = run.result.timing;
  std::cout << fmt::format("{}: {} ticks, wake latency median {:.1f} us p99 {:.1f} us worst {:.1f} us; tick work "
                           "median {:.1f} us p99 {:.1f} us worst {:.1f} us; overruns {} ({} periods); resent {}; "
                           "missed {}; garbage {}; SCHED_FIFO {}\n",
                           name, t.ticks, 1e6 * t.latency_median_s, 1e6 * t.latency_p99_s, 1e6 * t.latency_worst_s,
                           1e6 * t.work_median_s, 1e6 * t.work_p99_s, 1e6 * t.work_worst_s, t.overruns,
                           t.missed_periods, run.result.resent_commands, run.result.missed_replies,
                           run.result.garbage_frames, run.result.realtime.sched_fifo ? "on" : "off");
  for (const std::string& note : run.result.realtime.notes) std::cout << "  note: " << note << "\n";
  return run;
}

TEST(RobotE2E, StandsOverSlcanPtys) {
  const PtyRun run = run_over_ptys({}, "stand");
  EXPECT_TRUE(run.result.completed()) << to_string(run.result.reason) << ": " << run.result.detail;
  EXPECT_FALSE(run.emulator.fell) << run.emulator.fall_contact;
  EXPECT_EQ(run.emulator.motors_in_motor_mode, 0);
  EXPECT_EQ(run.result.garbage_frames, 0u);
}

TEST(RobotE2E, StandsWithDropsDelaysAndGarbageOverSlcanPtys) {
  EmulatorFaults faults;
  faults.drop_rate = 0.02;
  faults.garbage_rate = 0.01;
  faults.reply_delay_s = 0.0003;  // 0.3 ms: within the 2 ms reply window
  faults.seed = 3;
  const PtyRun run = run_over_ptys(faults, "faults");
  EXPECT_TRUE(run.result.completed()) << to_string(run.result.reason) << ": " << run.result.detail;
  EXPECT_FALSE(run.emulator.fell) << run.emulator.fall_contact;
  EXPECT_GT(run.emulator.replies_dropped, 0u);
  // Garbage sent after the host's last tick may still be in a pty when it stops reading: at most a few frames.
  EXPECT_LE(run.result.garbage_frames, run.emulator.garbage_sent);
  EXPECT_GE(run.result.garbage_frames + 16, run.emulator.garbage_sent);
}

TEST(RobotE2E, SilentMotorOverSlcanPtysEndsInMotorOff) {
  EmulatorFaults faults;
  faults.silent_joint = "left_knee";
  faults.silent_after_s = 0.5;  // emulator clock; the host's ramp ends at about 0.2 s
  const PtyRun run = run_over_ptys(faults, "silent");
  EXPECT_EQ(run.result.reason, StopReason::kMissedReplies) << run.result.detail;
  EXPECT_EQ(run.result.final_state, SafetyState::kDone);
  EXPECT_FALSE(run.emulator.fell) << run.emulator.fall_contact;
  // The silent motor still listens (only its replies are lost), so it takes exit-motor-mode like the others.
  EXPECT_EQ(run.emulator.motors_in_motor_mode, 0);
}

}  // namespace
}  // namespace aakd
