// The phase machine and the foot-switch debounce: a glitch changes nothing, touchdown needs debounced contacts on
// every foot (or one foot for a while), contacts at liftoff are ignored, takeoff ends by the plan's clock (or, with the
// push-off unfinished, when the feet leave, up to a limit), and a plan without a flight lands at its end.
#include <gtest/gtest.h>

#include "executor/landing/phase_machine.hpp"
#include "models/error.hpp"

namespace aakd {
namespace {

constexpr double kTick_s = 0.002;
const std::vector<int> kFootOfPoint = {0, 0, 1, 1};  // right toe, right heel, left toe, left heel

TEST(ContactDebouncer, IgnoresGlitchesAndFollowsHeldReadings) {
  ContactDebouncer d(2, 3);
  d.update({true, false});
  d.update({true, false});
  EXPECT_FALSE(d.state()[0]);  // two closed readings: not yet
  d.update({false, false});    // the run is broken
  d.update({true, false});
  d.update({true, false});
  EXPECT_FALSE(d.state()[0]);
  d.update({true, false});
  EXPECT_TRUE(d.state()[0]);   // three in a row
  d.update({false, true});     // a single open glitch does not open it
  d.update({true, false});
  EXPECT_TRUE(d.state()[0]);
  EXPECT_FALSE(d.state()[1]);
  EXPECT_THROW(ContactDebouncer(2, 0), InputError);
}

PhaseMachine flight_machine() { return PhaseMachine(kFootOfPoint, PhaseMachineSettings{}, ExecutionPhase::Flight, 0, 0); }

TEST(PhaseMachine, TouchdownNeedsEveryFootDebounced) {
  PhaseMachine m = flight_machine();
  double t = 0.1;
  // One toe bouncing every other tick never lands.
  for (int k = 0; k < 20; ++k, t += kTick_s) m.update(t, {k % 2 == 0, false, false, false});
  EXPECT_EQ(m.phase(), ExecutionPhase::Flight);
  // Right toe and left heel held: lands after the debounce (3 ticks), on that tick.
  int ticks = 0;
  while (m.phase() == ExecutionPhase::Flight && ticks < 10) {
    m.update(t, {true, false, false, true});
    t += kTick_s;
    ++ticks;
  }
  EXPECT_EQ(m.phase(), ExecutionPhase::Landing);
  EXPECT_EQ(ticks, PhaseMachineSettings{}.debounce_ticks);
  EXPECT_TRUE(m.touchdown_now());
  m.update(t, {true, true, true, true});
  EXPECT_FALSE(m.touchdown_now());
}

TEST(PhaseMachine, OneFootAloneLandsAfterTheTimeout) {
  PhaseMachineSettings s;
  PhaseMachine m(kFootOfPoint, s, ExecutionPhase::Flight, 0, 0);
  double t = 0.1;
  int ticks = 0;
  while (m.phase() == ExecutionPhase::Flight && ticks < 100) {
    m.update(t, {true, true, false, false});
    t += kTick_s;
    ++ticks;
  }
  EXPECT_EQ(m.phase(), ExecutionPhase::Landing);
  // Debounce, then the timeout (both in ticks, ±1 for the rounding of the timeout).
  const int expected = s.debounce_ticks + static_cast<int>(s.single_foot_timeout_s / kTick_s);
  EXPECT_NEAR(ticks, expected, 1);
}

TEST(PhaseMachine, ContactsRightAfterLiftoffAreIgnored) {
  PhaseMachine m(kFootOfPoint, PhaseMachineSettings{}, ExecutionPhase::Takeoff, 0, 0.3);
  double t = 0;
  for (; t < 0.3 - 1e-9; t += kTick_s) EXPECT_EQ(m.update(t, {true, true, true, true}), ExecutionPhase::Takeoff);
  EXPECT_EQ(m.update(0.3, {true, true, true, true}), ExecutionPhase::Flight);  // by the plan's clock
  // The toes still touch for 40 ms after the planned liftoff: no landing.
  for (t = 0.3 + kTick_s; t < 0.34; t += kTick_s) EXPECT_EQ(m.update(t, {true, false, true, false}), ExecutionPhase::Flight);
  for (; t < 0.5; t += kTick_s) m.update(t, {false, false, false, false});
  EXPECT_EQ(m.phase(), ExecutionPhase::Flight);
  for (int k = 0; k < 3; ++k, t += kTick_s) m.update(t, {true, true, true, true});
  EXPECT_EQ(m.phase(), ExecutionPhase::Landing);
  EXPECT_NEAR(m.touchdown_time_s(), t - kTick_s, 1e-12);
}

TEST(PhaseMachine, AnUnfinishedPushOffKeepsTheTakeoffWhileAFootIsDown) {
  PhaseMachineSettings s;
  constexpr double kLiftoff_s = 0.3;
  const std::vector<bool> down = {true, true, true, true}, toe = {true, false, false, false}, up(4, false);
  // Pushing with a foot down: the takeoff outlasts the plan's liftoff by max_pushoff_extension_s, no more.
  {
    PhaseMachine m(kFootOfPoint, s, ExecutionPhase::Takeoff, 0, kLiftoff_s);
    double t = kLiftoff_s;
    for (; t < kLiftoff_s + s.max_pushoff_extension_s - 1e-9; t += kTick_s) {
      EXPECT_EQ(m.update(t, t < kLiftoff_s + 0.01 ? down : toe, true), ExecutionPhase::Takeoff) << t;
    }
    EXPECT_EQ(m.update(t, toe, true), ExecutionPhase::Flight);
  }
  // The feet leave (debounced): flight, pushing or not.
  {
    PhaseMachine m(kFootOfPoint, s, ExecutionPhase::Takeoff, 0, kLiftoff_s);
    double t = kLiftoff_s;
    int ticks = 0;
    while (m.update(t, up, true) == ExecutionPhase::Takeoff && ticks < 100) {
      t += kTick_s;
      ++ticks;
    }
    EXPECT_EQ(ticks, s.debounce_ticks - 1);  // the debounced switches open on the third reading
  }
  // Not pushing: flight at the plan's liftoff, feet down or not.
  PhaseMachine m(kFootOfPoint, s, ExecutionPhase::Takeoff, 0, kLiftoff_s);
  EXPECT_EQ(m.update(kLiftoff_s, down, false), ExecutionPhase::Flight);
}

TEST(PhaseMachine, APlanThatNeverLeavesTheGroundGoesFromTakeoffToLanding) {
  // A standing plan's end is no liftoff: a flight phase there would swing the loaded legs to a foot placement (the
  // robot jumped 0.24 m and fell). The machine lands at the plan's end instead, with the touchdown marked.
  PhaseMachine m(kFootOfPoint, PhaseMachineSettings{}, ExecutionPhase::Takeoff, 0, 0.3, /*plan_has_flight=*/false);
  double t = 0;
  for (; t < 0.3 - 1e-9; t += kTick_s) EXPECT_EQ(m.update(t, {true, true, true, true}), ExecutionPhase::Takeoff);
  EXPECT_EQ(m.update(0.3, {true, true, true, true}), ExecutionPhase::Landing);
  EXPECT_TRUE(m.touchdown_now());
  EXPECT_NEAR(m.touchdown_time_s(), 0.3, 1e-12);
  EXPECT_EQ(m.update(0.3 + kTick_s, {true, true, true, true}), ExecutionPhase::Landing);
  EXPECT_FALSE(m.touchdown_now());
}

TEST(PhaseMachine, StandsAfterSettling) {
  PhaseMachineSettings s;
  PhaseMachine m(kFootOfPoint, s, ExecutionPhase::Flight, 0, 0);
  double t = 0.1;
  while (m.phase() == ExecutionPhase::Flight) m.update(t += kTick_s, {true, true, true, true});
  const double touchdown = m.touchdown_time_s();
  while (m.phase() == ExecutionPhase::Landing) m.update(t += kTick_s, {true, true, true, true});
  EXPECT_EQ(m.phase(), ExecutionPhase::Standing);
  EXPECT_NEAR(t - touchdown, s.settle_s, kTick_s + 1e-9);
}

}  // namespace
}  // namespace aakd
