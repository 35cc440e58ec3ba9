// The landing controller's 500 Hz tick allocates no heap memory once its workspaces have their sizes, and neither
// does the robot backend's tick around it: on the robot the tick runs under SCHED_FIFO with the memory locked, where
// an allocation can take a page fault or a lock. Every malloc of the test binary (operator new and Eigen's dynamic
// matrices alike) is counted while a tick runs, and every tick must allocate nothing: the first of a phase and the
// touchdown too (the WBIC's workspaces have compile-time capacities, the rest are sized at construction). Session 9:
// 83 allocations per landing tick and 10 per flight tick before, then 65 on the touchdown tick and 11 on the first
// flight tick; session 10: none.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "executor/can/imu.hpp"
#include "executor/can/mit_protocol.hpp"
#include "executor/can/serial_port.hpp"
#include "executor/can/slcan.hpp"
#include "executor/can/virtual_bus.hpp"
#include "executor/landing/landing_controller.hpp"
#include "executor/robot/robot_backend.hpp"
#include "executor/robot/robot_config.hpp"
#include "executor/sim/sensors.hpp"
#include "executor/sim/simulator.hpp"
#include "landing_test_models.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define AAKD_COUNTS_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define AAKD_COUNTS_MALLOC 0
#endif
#endif
#ifndef AAKD_COUNTS_MALLOC
#define AAKD_COUNTS_MALLOC 1
#endif

namespace {
bool g_counting = false;
long g_mallocs = 0;
}  // namespace

#if AAKD_COUNTS_MALLOC
// glibc lets the program interpose malloc; __libc_malloc is the allocator behind it.
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* malloc(std::size_t size) {
  if (g_counting) ++g_mallocs;
  return __libc_malloc(size);
}
#endif

namespace aakd {
namespace {

using testing::crouched_configuration;
using testing::landing_humanoid;
using testing::landing_humanoid_actuators;
using testing::landing_posture;

/// Runs `controller` on `sim` for `duration_s` and checks every tick's allocations; returns the ticks per phase.
std::vector<int> expect_quiet_ticks(Simulator& sim, LandingController& controller, double duration_s) {
  const Model& model = sim.model();
  SimConfig config;
  SensorModel sensors(model, config.sensors, config.time_step_s, 1);
  std::vector<JointCommand> commands(static_cast<size_t>(model.n_joints));
  SensorReadings readings;
  sensors.record(sim);
  sensors.read(readings);
  controller.start(readings);
  std::vector<int> ticks(4, 0);
  double next_tick_s = sim.time();
  const double slack_s = 0.5 * sim.time_step();
  while (sim.time() < duration_s) {
    if (sim.time() + slack_s >= next_tick_s) {
      sensors.read(readings);
      g_mallocs = 0;
      g_counting = true;
      controller.update(readings, commands);
      g_counting = false;
      EXPECT_EQ(g_mallocs, 0) << "t = " << readings.time_s << " s, " << to_string(controller.phase());
      ++ticks[static_cast<size_t>(controller.phase())];
      next_tick_s += controller.period_s();
    }
    sim.step(commands);
    sensors.record(sim);
  }
  return ticks;
}

TEST(TickAllocations, DropFlightLandingAndStandingAllocateNothing) {
  if (!AAKD_COUNTS_MALLOC) GTEST_SKIP() << "AddressSanitizer owns malloc";
  const Model& model = landing_humanoid();
  Simulator sim(model, landing_humanoid_actuators(), SimConfig{});
  constexpr double kClearance_m = 0.092, kFallSpeed_mps = 1.2;
  const VecXd q0 = crouched_configuration(model, kClearance_m);
  VecXd v0 = VecXd::Zero(model.nv);
  v0[5] = -kFallSpeed_mps;  // upright: the base frame's z is the world's
  sim.reset(q0, v0);
  LandingController controller(model, nullptr, LandingTarget{landing_posture(model), 0, 0}, q0.head<3>(),
                               Vec3d(0, 0, -kFallSpeed_mps));
  controller.set_actuators(landing_humanoid_actuators());
  const std::vector<int> ticks = expect_quiet_ticks(sim, controller, 2.5);
  EXPECT_GT(ticks[static_cast<int>(ExecutionPhase::Flight)], 10);
  EXPECT_GT(ticks[static_cast<int>(ExecutionPhase::Landing)], 400);
  EXPECT_GT(ticks[static_cast<int>(ExecutionPhase::Standing)], 400);
}

TEST(TickAllocations, TakeoffOfAPlanAllocatesNothing) {
  if (!AAKD_COUNTS_MALLOC) GTEST_SKIP() << "AddressSanitizer owns malloc";
  const Model& model = landing_humanoid();
  Simulator sim(model, landing_humanoid_actuators(), SimConfig{});
  const VecXd q0 = crouched_configuration(model, 0);
  sim.reset(q0, VecXd::Zero(model.nv));
  constexpr int kKnots = 41, kStanceKnots = 41;
  constexpr double kKnot_s = 0.025;  // 1 s of standing plan: takeoff, then landing at its end
  const Trajectory plan = testing::still_plan(model, q0, kKnots, kStanceKnots, kKnot_s);
  LandingController controller(model, &plan, landing_target_of(plan), q0.head<3>(), Vec3d::Zero());
  controller.set_actuators(landing_humanoid_actuators());
  const std::vector<int> ticks = expect_quiet_ticks(sim, controller, 1.5);
  EXPECT_GT(ticks[static_cast<int>(ExecutionPhase::Takeoff)], 400);
}

TEST(TickAllocations, TheRobotBackendsTickAndFramesAllocateNothing) {
  // The backend with the landing controller holding a standing plan, on virtual buses answered by ideal motors
  // (each reply reports the commanded position), a level IMU and closed foot switches; the log is written. Counted:
  // the backend's tick and its handling of every received frame, once the safety state has held for a tick.
  if (!AAKD_COUNTS_MALLOC) GTEST_SKIP() << "AddressSanitizer owns malloc";
  const Model& model = landing_humanoid();
  const RobotConfig config =
      load_robot_config(std::string(AAKD_SOURCE_DIR) + "/models/robots/mit_humanoid.robot.yaml", model);
  const VecXd q0 = crouched_configuration(model, 0);
  constexpr int kKnots = 41;
  constexpr double kKnot_s = 0.025;
  const Trajectory plan = testing::still_plan(model, q0, kKnots, kKnots, kKnot_s);
  LandingController controller(model, &plan, landing_target_of(plan), q0.head<3>(), Vec3d::Zero());
  CanBusGroup host;
  std::vector<VirtualBus> buses;
  buses.reserve(config.buses.size());
  std::vector<std::unique_ptr<VirtualBusEndpoint>> motors;
  for (const BusConfig& b : config.buses) {
    buses.emplace_back(b.name);
    host.add(buses.back().connect("host"));
    motors.push_back(buses.back().connect("motors"));
  }
  RobotRunOptions options;
  options.start_pose = q0.tail(model.n_joints);
  options.duration_s = 1.0;
  options.handle_signals = false;
  options.log_path = std::filesystem::path(::testing::TempDir()) / "aakd_tick_allocations_robot.csv";
  std::filesystem::remove(options.log_path);
  std::filesystem::remove(std::filesystem::path(options.log_path).replace_extension(".meta.json"));
  std::vector<double> position(config.motors.size());
  for (std::size_t j = 0; j < config.motors.size(); ++j) {
    position[j] = motor_position(config.motors[j], options.start_pose[static_cast<Eigen::Index>(j)]);
  }
  RobotBackend backend(config, model, host, controller, options);
  const auto serve_motors = [&](int tick) {
    ImuSample level;
    level.a_B = Vec3d(0, 0, -model.gravity.z());
    for (const CanFrame& f : encode_imu_frames(level, static_cast<std::uint8_t>(tick), config.imu.base_id)) {
      motors[config.imu.bus]->send(f);
    }
    motors[config.contacts.bus]->send(
        contact_switch_frame(std::vector<bool>(model.foot_contacts().size(), true), config.contacts.id));
    for (std::size_t b = 0; b < motors.size(); ++b) {
      while (auto f = motors[b]->receive(std::chrono::microseconds::zero())) {
        for (std::size_t j = 0; j < config.motors.size(); ++j) {
          const JointMotor& m = config.motors[j];
          if (m.bus != b || m.motor_id != f->id) continue;
          if (auto c = decode_command(*f, m.protocol.ranges)) position[j] = c->position_rad;
          MotorReply reply;
          reply.motor_id = static_cast<std::uint8_t>(m.motor_id);
          reply.position_rad = position[j];
          reply.voltage_V = 0.5 * (config.safety.min_bus_voltage_V + config.safety.max_bus_voltage_V);
          motors[b]->send(encode_reply(reply, m.protocol));
        }
      }
    }
  };
  // Each iteration's mallocs (the frames before and after the tick, and the tick), counted when neither it nor the
  // iteration before changed the safety state or the controller's phase and contacts: the backend's pre-flight (14),
  // the first ticks of the ramp (6), of the controller (5: its start reserves the timing record) and of the damping
  // (2) size their workspaces; the controller's own ticks allocate nothing (the tests above).
  long iteration_mallocs = 0, counted_mallocs = 0;
  const auto counted = [&](auto&& call) {
    g_mallocs = 0;
    g_counting = true;
    call();
    g_counting = false;
    iteration_mallocs += g_mallocs;
  };
  const auto drain = [&](double t) {
    while (auto r = host.receive_any(std::chrono::microseconds::zero())) {
      counted([&] { backend.on_frame(r->bus, r->frame, t); });
    }
  };
  backend.begin(0);
  int steady_ticks = 0, unchanged_iterations = 0;
  SafetyState previous = backend.state();
  ExecutionPhase previous_phase = controller.phase();
  std::vector<int> previous_contacts;
  for (int k = 0; !backend.done() && k < 5000; ++k) {
    const double t = k * config.control_period_s;
    iteration_mallocs = 0;
    serve_motors(k);
    drain(t);
    counted([&] { backend.tick(t, 0, std::nullopt); });
    serve_motors(k);
    drain(t);
    const bool unchanged = backend.state() == previous && controller.phase() == previous_phase &&
                           controller.wbic_command().contacts == previous_contacts;
    unchanged_iterations = unchanged ? unchanged_iterations + 1 : 0;
    if (unchanged_iterations >= 2) {
      counted_mallocs += iteration_mallocs;
      ++steady_ticks;
    }
    previous = backend.state();
    previous_phase = controller.phase();
    previous_contacts = controller.wbic_command().contacts;
  }
  const RobotRunResult result = backend.finish();
  EXPECT_TRUE(result.completed()) << to_string(result.reason) << ": " << result.detail;
  EXPECT_GT(steady_ticks, 1000);
  EXPECT_EQ(counted_mallocs, 0);
}

TEST(TickAllocations, SlcanFramesAllocateNothing) {
  // A 500 Hz tick's worth of traffic over SLCAN on a pty, both roles in this thread: the host sends one command per
  // motor, the emulated adapter takes them (answering each with its z) and sends one reply per motor back. After the
  // first ticks (which size the buffers) formatting, writing, reading and splitting the lines allocate nothing.
  if (!AAKD_COUNTS_MALLOC) GTEST_SKIP() << "AddressSanitizer owns malloc";
  constexpr int kMotors = 16, kTicks = 200, kWarmUpTicks = 5;
  constexpr std::chrono::milliseconds kPatience{2000};
  PseudoTerminal pty = open_pseudo_terminal();
  SlcanDevice adapter(std::move(pty.master));
  SlcanHost host(SerialPort::open(pty.slave_path, 115200), SlcanHostOptions{.require_open_ack = false});
  while (!adapter.is_open() && adapter.receive(std::chrono::milliseconds(20))) {
  }
  ASSERT_TRUE(adapter.is_open());
  const MotorProtocol protocol = spine_protocol();
  long steady_mallocs = 0;
  for (int tick = 0; tick < kTicks; ++tick) {
    g_mallocs = 0;
    g_counting = tick >= kWarmUpTicks;
    for (int m = 1; m <= kMotors; ++m) {
      ASSERT_TRUE(host.send(encode_command({0.1 * m, 0.0, 20.0, 0.5, 1.0}, protocol.ranges, m).frame));
    }
    for (int received = 0; received < kMotors; ++received) ASSERT_TRUE(adapter.receive(kPatience)) << received;
    for (int m = 1; m <= kMotors; ++m) {
      MotorReply reply;
      reply.motor_id = static_cast<std::uint8_t>(m);
      reply.position_rad = 0.1 * m;
      ASSERT_TRUE(adapter.send(encode_reply(reply, protocol)));
    }
    for (int received = 0; received < kMotors; ++received) ASSERT_TRUE(host.receive(kPatience)) << received;
    g_counting = false;
    steady_mallocs += g_mallocs;
  }
  EXPECT_EQ(steady_mallocs, 0);
  EXPECT_EQ(host.statistics().frames_received, static_cast<std::size_t>(kMotors * kTicks));
  EXPECT_EQ(adapter.statistics().frames_received, static_cast<std::size_t>(kMotors * kTicks));
  EXPECT_EQ(host.statistics().garbage, 0u);
}

}  // namespace
}  // namespace aakd
