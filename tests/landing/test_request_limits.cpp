// The landing controller's torque requests (feed-forward + the driver's PD at the encoder readings) stay inside the
// drivers' torque-speed envelope at the measured joint speed and bus voltage, not only inside the rated torque: at
// speed the envelope closes (back-EMF), and a request beyond it is a saturated motor.
#include <gtest/gtest.h>

#include "executor/landing/landing_controller.hpp"
#include "executor/sim/sensors.hpp"
#include "executor/sim/simulator.hpp"
#include "landing_test_models.hpp"

namespace aakd {
namespace {

using testing::crouched_configuration;
using testing::landing_humanoid;
using testing::landing_humanoid_actuators;
using testing::landing_posture;

/// Flight (no plan) with the knees 0.9 rad short of the landing posture and moving toward it (motoring) at the speed
/// where the knee's envelope is down to 40 % of its rated torque: the flight PD (150 N·m/rad, 2 N·m·s/rad) asks more.
struct FastKnees {
  const Model& model = landing_humanoid();
  Simulator sim{model, landing_humanoid_actuators(), SimConfig{}};
  SensorModel sensors{model, SimConfig{}.sensors, SimConfig{}.time_step_s, 1};
  SensorReadings readings;
  LandingTarget target{landing_posture(model), 0, 0};
  std::vector<JointCommand> commands = std::vector<JointCommand>(static_cast<size_t>(model.n_joints));
  const JointActuatorModel envelope{landing_humanoid_actuators(), EnvelopeOptions{.friction = false}};

  FastKnees() {
    VecXd q = crouched_configuration(model, 0.3);
    sim.reset(q, VecXd::Zero(model.nv));
    const int knee = model.joint_index("right_knee");
    const size_t a = envelope.index_of("right_knee");
    double speed = 0;
    constexpr double kSpeedStep_radps = 0.25, kEnvelopeFraction = 0.4;
    while (envelope.torque_limits(a, speed, sim.bus_voltage()).max > kEnvelopeFraction * model.limits[knee].effort) {
      speed += kSpeedStep_radps;
    }
    VecXd v = VecXd::Zero(model.nv);
    for (const char* name : {"right_knee", "left_knee"}) {
      const int j = model.joint_index(name);
      q[Model::q_index(j)] = 0.1;
      v[Model::v_index(j)] = speed;
    }
    sim.reset(q, v);
    sensors.record(sim);
    sensors.read(readings);
  }
};

TEST(LandingRequests, StayInsideTheEnvelopeAtSpeed) {
  FastKnees s;
  LandingController controller(s.model, nullptr, s.target, s.sim.q().head<3>(), Vec3d::Zero());
  controller.set_actuators(landing_humanoid_actuators());
  controller.start(s.readings);
  controller.update(s.readings, s.commands);
  for (const char* knee : {"right_knee", "left_knee"}) {
    const int j = s.model.joint_index(knee);
    const double qd = s.readings.qd_joint[j];
    const TorqueInterval limits = s.envelope.torque_limits(s.envelope.index_of(knee), qd, s.readings.bus_voltage_V);
    ASSERT_TRUE(limits.controllable);
    const double request = driver_torque(s.commands[static_cast<size_t>(j)], s.readings.q_joint[j], qd);
    EXPECT_LE(request, limits.max) << knee;
    EXPECT_GE(request, limits.min) << knee;
    // Pushed against the envelope, not left far inside it (the margin is 1 % of the rated torque).
    EXPECT_GT(request, limits.max - 0.02 * s.model.limits[j].effort) << knee;
  }
}

TEST(LandingRequests, WithoutActuatorsOnlyTheRatedTorqueBinds) {
  FastKnees s;
  LandingController controller(s.model, nullptr, s.target, s.sim.q().head<3>(), Vec3d::Zero());
  controller.start(s.readings);
  controller.update(s.readings, s.commands);
  const int j = s.model.joint_index("right_knee");
  const double qd = s.readings.qd_joint[j];
  const double request = driver_torque(s.commands[static_cast<size_t>(j)], s.readings.q_joint[j], qd);
  EXPECT_LE(std::abs(request), s.model.limits[j].effort);
  EXPECT_GT(request, s.envelope.torque_limits(s.envelope.index_of("right_knee"), qd, s.readings.bus_voltage_V).max);
}

}  // namespace
}  // namespace aakd
