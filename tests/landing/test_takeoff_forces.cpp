// The takeoff reads the plan's contact forces as the planner's backward-Euler knots define them: knot k's force acts
// over (t_{k−1}, t_k], so a tick just after a knot takes the next knot's force, not an interpolation that reaches it
// half a knot late. Over the push-off the takeoff WBIC's base-acceleration weight falls so that the QP leaves those
// forces where the plan put them; in the crouch it stays high, where the CoM feedback acts through them. Over the
// push-off the first task is the plan's centroidal angular momentum instead of the torso's orientation.
#include <gtest/gtest.h>

#include <cmath>

#include "executor/landing/landing_controller.hpp"
#include "executor/sim/sensors.hpp"
#include "executor/sim/simulator.hpp"
#include "landing_test_models.hpp"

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

/// A standing plan in the crouched posture: takeoff over [0, 0.2] s, then flight; its centroidal k_y ramps up over
/// the last stance knots as a flip's would.
struct MomentumPlan {
  static constexpr double kKnot_s = 0.025;
  static constexpr int kStanceKnots = 9, kKnots = 12;  // knots 0..8 stance (liftoff at 0.2 s), 9..11 flight
  const Model& model = testing::landing_humanoid();
  const VecXd q0 = testing::crouched_configuration(model, 0);
  Trajectory plan = testing::still_plan(model, q0, kKnots, kStanceKnots, kKnot_s);

  MomentumPlan() {
    for (int k = kStanceKnots - 3; k < kKnots; ++k) {  // k_y 0 → 6 N·m·s over the last three stance knots
      const int ramp = std::min(k, kStanceKnots - 1) - (kStanceKnots - 4);
      plan.h_G(k, 1) = 2.0 * ramp;
      if (k < kStanceKnots) plan.hdot_G(k, 1) = 2.0 / kKnot_s;
    }
  }
};

/// The sensors of the robot standing still in the plan's first configuration (time 0).
SensorReadings standing_readings(const MomentumPlan& p) {
  Simulator sim(p.model, testing::landing_humanoid_actuators(), SimConfig{});
  sim.reset(p.q0, VecXd::Zero(p.model.nv));
  SensorModel sensors(p.model, SimConfig{}.sensors, SimConfig{}.time_step_s, 1);
  SensorReadings readings;
  sensors.record(sim);
  sensors.read(readings);
  return readings;
}

/// The controller's phase and WBIC command at plan time t (one tick from a standing start at t = 0).
struct TakeoffTick {
  ExecutionPhase phase;
  WbicCommand command;
};
TakeoffTick takeoff_tick(const MomentumPlan& p, double t, const LandingControllerSettings& settings,
                         VecXd* q_estimate = nullptr) {
  SensorReadings readings = standing_readings(p);
  LandingController controller(p.model, &p.plan, landing_target_of(p.plan), p.q0.head<3>(), Vec3d::Zero(), settings);
  std::vector<JointCommand> commands(static_cast<size_t>(p.model.n_joints));
  controller.start(readings);
  readings.time_s = t;
  controller.update(readings, commands);
  if (q_estimate != nullptr) *q_estimate = controller.q_estimate();
  return {controller.phase(), controller.wbic_command()};
}

WbicCommand takeoff_command(const MomentumPlan& p, double t, const LandingControllerSettings& settings,
                            VecXd* q_estimate = nullptr) {
  const TakeoffTick tick = takeoff_tick(p, t, settings, q_estimate);
  EXPECT_EQ(tick.phase, ExecutionPhase::Takeoff);
  return tick.command;
}

TEST(TakeoffMomentum, PushOffTracksThePlansCentroidalMomentum) {
  const MomentumPlan p;
  const LandingControllerSettings settings;
  const double liftoff_s = (MomentumPlan::kStanceKnots - 1) * MomentumPlan::kKnot_s;
  const double start_s = takeoff_pushoff_start_s(settings, liftoff_s);
  // In the crouch: the torso's orientation, no momentum task.
  const WbicCommand crouch = takeoff_command(p, 0.5 * start_s, settings);
  EXPECT_TRUE(crouch.track_orientation);
  EXPECT_FALSE(crouch.track_centroidal);
  // In the push-off, halfway through the last knot: ω̄ = I_CM⁻¹ k(t) with k interpolated (5 N·m·s), its rate the
  // force knot's I_CM⁻¹ k̇ (80 N·m), at the controller's estimate of q.
  const double t = liftoff_s - 0.5 * MomentumPlan::kKnot_s;
  ASSERT_GT(t, start_s);
  VecXd q;
  const WbicCommand push = takeoff_command(p, t, settings, &q);
  EXPECT_FALSE(push.track_orientation);
  ASSERT_TRUE(push.track_centroidal);
  Data<double> data(p.model);
  centroidal_momentum_matrix(p.model, data, q);
  const Mat3d I = data.I_G.topLeftCorner<3, 3>();
  EXPECT_LT((I * push.centroidal_omega_W_des - Vec3d(0, 5, 0)).norm(), 1e-9);
  EXPECT_LT((I * push.centroidal_omegadot_W_des - Vec3d(0, 2.0 / MomentumPlan::kKnot_s, 0)).norm(), 1e-9);
  // Turned off, the push-off keeps the orientation task.
  LandingControllerSettings off = settings;
  off.takeoff_pushoff_momentum = false;
  const WbicCommand kept = takeoff_command(p, t, off);
  EXPECT_TRUE(kept.track_orientation);
  EXPECT_FALSE(kept.track_centroidal);
}

TEST(TakeoffMomentum, AnUnfinishedPushOffGoesOnPastTheLiftoff) {
  // 10 ms after the plan's liftoff the robot (standing still, feet down) has none of the plan's 6 N·m·s: the takeoff
  // goes on, at the liftoff's references (the momentum task's target is k at liftoff).
  const MomentumPlan p;
  LandingControllerSettings settings;
  const double liftoff_s = (MomentumPlan::kStanceKnots - 1) * MomentumPlan::kKnot_s;
  const double t = liftoff_s + 0.01;
  ASSERT_LT(t, liftoff_s + settings.phases.max_pushoff_extension_s);
  VecXd q;
  const TakeoffTick late = takeoff_tick(p, t, settings, &q);
  ASSERT_EQ(late.phase, ExecutionPhase::Takeoff);
  ASSERT_TRUE(late.command.track_centroidal);
  Data<double> data(p.model);
  centroidal_momentum_matrix(p.model, data, q);
  EXPECT_LT((data.I_G.topLeftCorner<3, 3>() * late.command.centroidal_omega_W_des - Vec3d(0, 6, 0)).norm(), 1e-9);
  // A plan whose liftoff momentum is below the threshold switches by the clock.
  settings.pushoff_extension_momentum_Nms = 7;
  EXPECT_EQ(takeoff_tick(p, t, settings).phase, ExecutionPhase::Flight);
  // Past the longest extension, flight.
  settings.pushoff_extension_momentum_Nms = 5;
  EXPECT_EQ(takeoff_tick(p, liftoff_s + settings.phases.max_pushoff_extension_s + 0.002, settings).phase,
            ExecutionPhase::Flight);
}

TEST(TakeoffMomentum, TheFlightRunsThePlansFlightFromTheRunsLiftoff) {
  // The plan's flight swings an arm joint 0.1 rad per knot. After a push-off extension the flight's first reference
  // for it is the plan's at its liftoff, not the plan's at the late clock (which is 1.3 knots into the swing).
  MomentumPlan p;
  const int arm = [&] {
    for (int j = 0; j < p.model.n_joints; ++j) {
      if (p.model.joint_names[j].find("shoulder") != std::string::npos) return j;
    }
    return -1;
  }();
  ASSERT_GE(arm, 0);
  const double liftoff_q = p.q0[Model::q_index(arm)];
  for (int k = MomentumPlan::kStanceKnots; k < MomentumPlan::kKnots; ++k) {
    p.plan.q(k, Model::q_index(arm)) = liftoff_q + 0.1 * (k - MomentumPlan::kStanceKnots + 1);
  }
  const double liftoff_s = (MomentumPlan::kStanceKnots - 1) * MomentumPlan::kKnot_s;
  const auto first_flight_reference = [&](double pushoff_momentum_Nms) {
    LandingControllerSettings settings;
    settings.pushoff_extension_momentum_Nms = pushoff_momentum_Nms;
    SensorReadings readings = standing_readings(p);
    LandingController controller(p.model, &p.plan, landing_target_of(p.plan), p.q0.head<3>(), Vec3d::Zero(),
                                 settings);
    std::vector<JointCommand> commands(static_cast<size_t>(p.model.n_joints));
    controller.start(readings);
    std::fill(readings.foot_contact.begin(), readings.foot_contact.end(), true);  // standing: every switch closed
    const double give_up_s = liftoff_s + 2 * settings.phases.max_pushoff_extension_s;
    for (double t = 0; controller.phase() != ExecutionPhase::Flight && t < give_up_s; t += settings.period_s) {
      readings.time_s = t;
      controller.update(readings, commands);
    }
    EXPECT_EQ(controller.phase(), ExecutionPhase::Flight);
    return std::pair{controller.events().liftoff_s, commands[static_cast<size_t>(arm)].q_des};
  };
  // Standing still the robot never gains the plan's 6 N·m·s: the takeoff goes on for the longest extension.
  const LandingControllerSettings defaults;
  const auto [late_s, late_q] = first_flight_reference(5);
  EXPECT_GT(late_s, liftoff_s + defaults.phases.max_pushoff_extension_s - 1e-9);
  EXPECT_NEAR(late_q, liftoff_q, 1e-9);
  // Without the extension the flight begins on the tick after the plan's liftoff, a fraction of a knot into it.
  const auto [clock_s, clock_q] = first_flight_reference(7);
  EXPECT_LT(clock_s, liftoff_s + defaults.period_s + 1e-9);
  EXPECT_NEAR(clock_q, liftoff_q, 0.1 * (clock_s - liftoff_s) / MomentumPlan::kKnot_s + 1e-9);
}

}  // namespace
}  // namespace aakd
