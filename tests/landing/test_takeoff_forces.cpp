// The takeoff reads the plan's contact forces as the planner's backward-Euler knots define them: knot k's force acts
// over (t_{k−1}, t_k], so a tick just after a knot takes the next knot's force, not an interpolation that reaches it
// half a knot late. Over the push-off the takeoff WBIC's base-acceleration weight falls so that the QP leaves those
// forces where the plan put them; in the crouch it stays high, where the CoM feedback acts through them.
#include <gtest/gtest.h>

#include <cmath>

#include "executor/landing/landing_controller.hpp"

namespace aakd {
namespace {

Trajectory knots(std::initializer_list<double> times) {
  Trajectory plan;
  plan.time.resize(static_cast<int>(times.size()));
  int k = 0;
  for (double t : times) plan.time[k++] = t;
  return plan;
}

TEST(TakeoffForces, KnotHoldsOverTheIntervalBeforeIt) {
  constexpr double kKnot_s = 0.025, kTick_s = 0.002;
  const Trajectory plan = knots({0.1, 0.1 + kKnot_s, 0.1 + 2 * kKnot_s});
  EXPECT_EQ(plan_force_knot(plan, 0.1), 0);  // the first knot at its own time
  EXPECT_EQ(plan_force_knot(plan, 0.1 + kTick_s), 1);
  EXPECT_EQ(plan_force_knot(plan, 0.1 + kKnot_s), 1);
  EXPECT_EQ(plan_force_knot(plan, 0.1 + kKnot_s + kTick_s), 2);
  EXPECT_EQ(plan_force_knot(plan, 0.1 + 2 * kKnot_s), 2);  // the last knot
}

TEST(TakeoffForces, BaseWeightFallsOnlyOverThePushOff) {
  const LandingControllerSettings settings;
  constexpr double kLiftoff_s = 0.35;
  const double crouch = settings.wbic.weight_floating_base, push_off = settings.takeoff_pushoff_weight;
  const double start_s = kLiftoff_s - settings.takeoff_pushoff_lead_s;
  ASSERT_LT(push_off, crouch);
  EXPECT_DOUBLE_EQ(takeoff_base_weight(settings, kLiftoff_s, 0.0), crouch);
  EXPECT_DOUBLE_EQ(takeoff_base_weight(settings, kLiftoff_s, start_s), crouch);
  EXPECT_NEAR(takeoff_base_weight(settings, kLiftoff_s, start_s + 0.5 * settings.takeoff_pushoff_ramp_s),
              std::sqrt(crouch * push_off), 1e-9);  // geometric ramp
  EXPECT_NEAR(takeoff_base_weight(settings, kLiftoff_s, start_s + settings.takeoff_pushoff_ramp_s), push_off, 1e-9);
  EXPECT_DOUBLE_EQ(takeoff_base_weight(settings, kLiftoff_s, kLiftoff_s + 0.03), push_off);  // feet still down
}

}  // namespace
}  // namespace aakd
