// The landing controller's 500 Hz tick allocates no heap memory once its workspaces have their sizes: on the robot
// the tick runs under SCHED_FIFO with the memory locked, where an allocation can take a page fault or a lock. Every
// malloc of the test binary (operator new and Eigen's dynamic matrices alike) is counted while a tick runs; the first
// tick of a phase and a tick whose contact set changed may size workspaces, every other tick must allocate nothing.
// Before (session 9): 83 allocations per landing tick, 10 in flight.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "executor/landing/landing_controller.hpp"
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
  int previous_phase = -1;
  std::vector<int> previous_contacts;
  double next_tick_s = sim.time();
  const double slack_s = 0.5 * sim.time_step();
  while (sim.time() < duration_s) {
    if (sim.time() + slack_s >= next_tick_s) {
      sensors.read(readings);
      g_mallocs = 0;
      g_counting = true;
      controller.update(readings, commands);
      g_counting = false;
      const int phase = static_cast<int>(controller.phase());
      const std::vector<int>& contacts = controller.wbic_command().contacts;
      if (phase == previous_phase && contacts == previous_contacts) {
        EXPECT_EQ(g_mallocs, 0) << "t = " << readings.time_s << " s, " << to_string(controller.phase());
      }
      ++ticks[static_cast<size_t>(phase)];
      previous_phase = phase;
      previous_contacts = contacts;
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

}  // namespace
}  // namespace aakd
