// The takeoff reads the plan's contact forces as the planner's backward-Euler knots define them: knot k's force acts
// over (t_{k−1}, t_k], so a tick just after a knot takes the next knot's force, not an interpolation that reaches it
// half a knot late.
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace aakd
