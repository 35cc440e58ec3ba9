// The robot configuration: the shipped file loads and maps every joint; joint <-> motor conversions agree with the
// drivers' PD law; each kind of bad input names the file, the line and the field.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <regex>
#include <sstream>

#include "models/error.hpp"
#include "models/io.hpp"
#include "robot_test_support.hpp"

namespace aakd {
namespace {

using robot_test::humanoid;
using testing::HasSubstr;

std::string shipped_text() { return read_text_file(robot_test::robot_config_path()); }

/// The shipped config with one line's text replaced (the original must occur exactly once).
std::string with(const std::string& from, const std::string& to) {
  std::string text = shipped_text();
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

/// The InputError message for `text`, checked to start with "robot.yaml:LINE:".
std::string error_of(const std::string& text) {
  try {
    parse_robot_config(text, "cfg/robot.yaml", humanoid());
  } catch (const InputError& e) {
    EXPECT_TRUE(std::regex_search(e.what(), std::regex("^cfg/robot\\.yaml:[0-9]+: "))) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error";
  return "";
}

TEST(RobotConfig, ShippedConfigMapsEveryJointOnce) {
  const RobotConfig config = load_robot_config(robot_test::robot_config_path(), humanoid());
  ASSERT_EQ(config.motors.size(), static_cast<std::size_t>(humanoid().n_joints));
  EXPECT_EQ(config.buses.size(), 4u);
  for (int j = 0; j < humanoid().n_joints; ++j) {
    EXPECT_EQ(config.motors[j].joint, humanoid().joint_names[j]);
    EXPECT_EQ(config.motors[j].joint_index, j);
  }
  const JointMotor& knee = config.motors[humanoid().joint_index("right_knee")];
  EXPECT_EQ(config.buses[knee.bus].name, "right_leg");
  EXPECT_EQ(knee.motor_id, 4u);
  EXPECT_EQ(knee.belt_ratio, 2);
  EXPECT_EQ(knee.protocol.firmware, DriverFirmware::kKatzStm32);
  EXPECT_EQ(knee.protocol.ranges.torque_Nm.max, 72);
  // Knee torque limit: the URDF's 136 N m is below the protocol's 72 x 2 = 144 N m.
  EXPECT_EQ(config.limits[humanoid().joint_index("right_knee")].torque_Nm, 136);
  EXPECT_EQ(config.model_urdf.filename(), "mit_humanoid.urdf");
  EXPECT_TRUE(config.imu.present);
  EXPECT_TRUE(config.contacts.present);
}

TEST(RobotConfig, MotorSideCommandGivesTheSameJointTorque) {
  // For any command and state, the motor's PD law on motor-side values, taken through the belt, must equal the
  // joint-side PD law: that is what the kp / b^2 scaling and the signs are for.
  const RobotConfig config = load_robot_config(robot_test::robot_config_path(), humanoid());
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const JointMotor& m : config.motors) {
    for (int trial = 0; trial < 20; ++trial) {
      const JointCommand c{10 * u(rng), 0.5 + 0.5 * u(rng), 3 * u(rng), 100 + 50 * u(rng), 2 + u(rng)};
      const double q = 0.5 + 0.5 * u(rng), qd = 2 * u(rng);
      const MotorCommand mc = to_motor_command(m, c);
      const double tau_motor = mc.torque_ff_Nm + mc.kp_Nm_per_rad * (mc.position_rad - motor_position(m, q)) +
                               mc.kd_Nms_per_rad * (mc.velocity_radps - motor_velocity(m, qd));
      // Relative 1e-12: the two sides differ only by rounding in a handful of multiplications.
      EXPECT_NEAR(joint_torque(m, tau_motor), driver_torque(c, q, qd), 1e-12 * (1 + std::abs(driver_torque(c, q, qd))))
          << m.joint;
      const JointCommand back = to_joint_command(m, mc);
      EXPECT_NEAR(back.q_des, c.q_des, 1e-12);
      EXPECT_NEAR(back.kp, c.kp, 1e-12 * c.kp);
      EXPECT_NEAR(joint_position(m, motor_position(m, q)), q, 1e-12);
    }
  }
}

TEST(RobotConfig, ContactSwitchFrameRoundTrips) {
  std::vector<bool> closed = {true, false, false, true};
  const CanFrame f = contact_switch_frame(closed, 0x110);
  EXPECT_EQ(f.dlc, 1);
  EXPECT_EQ(f.data[0], 0x09);
  std::vector<bool> back(4, false);
  ASSERT_TRUE(decode_contact_switch_frame(f, back));
  EXPECT_EQ(back, closed);
  std::vector<bool> nine(9, false);
  EXPECT_FALSE(decode_contact_switch_frame(f, nine));  // 9 feet need 2 bytes
}

TEST(RobotConfig, ErrorsNameFileLineAndField) {
  EXPECT_THAT(error_of(with("format: aakd-robot/1", "format: aakd-robot/9")),
              HasSubstr("format: expected aakd-robot/1, got 'aakd-robot/9'"));
  EXPECT_THAT(error_of(with("name: mit_humanoid", "name: cheetah")), HasSubstr("expected the model's robot"));
  EXPECT_THAT(error_of(with("  left_elbow:           {bus: left_arm, id: 3, type: u10, direction: 1, "
                            "zero_offset_rad: -1.1, belt_ratio: 1.555}\n", "")),
              HasSubstr("model joint 'left_elbow' has no motor"));
  EXPECT_THAT(error_of(with("  left_elbow:  ", "  left_elbw:   ")), HasSubstr("no joint 'left_elbw' in the model"));
  EXPECT_THAT(error_of(with("right_ankle:          {bus: right_leg, id: 5",
                            "right_ankle:          {bus: right_leg, id: 4")),
              HasSubstr("CAN id 4 on bus 'right_leg' is already used by joint 'right_knee'"));
  EXPECT_THAT(error_of(with("right_ankle:          {bus: right_leg", "right_ankle:          {bus: right_foot")),
              HasSubstr("expected one of the buses (right_leg, left_leg, right_arm, left_arm), got 'right_foot'"));
  EXPECT_THAT(error_of(with("id: 5, type: u10, direction: 1, belt_ratio: 1.555}\n  left_hip_yaw",
                            "id: 5, type: u11, direction: 1, belt_ratio: 1.555}\n  left_hip_yaw")),
              HasSubstr("joints.right_ankle.type: expected one of motor_types (u10, u12), got 'u11'"));
  EXPECT_THAT(error_of(with("right_hip_yaw:        {bus: right_leg, id: 1, type: u10, direction: 1}",
                            "right_hip_yaw:        {bus: right_leg, id: 1, type: u10, direction: 2}")),
              HasSubstr("joints.right_hip_yaw.direction: expected 1 or -1"));
  EXPECT_THAT(error_of(with("zero_offset_rad: 1.1, belt_ratio: 2}\n  right_ankle",
                            "zero_offset_rad: 1.1, belt_ratio: 0}\n  right_ankle")),
              HasSubstr("joints.right_knee.belt_ratio: expected a finite number > 0"));
  // A zero offset that puts the knee's range outside ±12.5 rad on the motor side.
  EXPECT_THAT(error_of(with("zero_offset_rad: 1.1, belt_ratio: 2}\n  right_ankle",
                            "zero_offset_rad: 8, belt_ratio: 2}\n  right_ankle")),
              HasSubstr("outside the protocol's position range"));
  EXPECT_THAT(error_of(with("imu: {bus: left_arm, base_id: 256}", "imu: {bus: left_arm, base_id: 1}")),
              HasSubstr("is already used by the IMU"));
  EXPECT_THAT(error_of(with("    torque: [-72, 72]", "    torque: [-72, 72]\n    master_id: 3")),
              HasSubstr("master id 3 of motor type 'u12' is used on bus"));
  EXPECT_THAT(error_of(with("  motor_off_repeats: 3", "  motor_off_repeats: 3\n  speed_of_light: 1")),
              HasSubstr("unknown field 'safety.speed_of_light'"));
  EXPECT_THAT(error_of(with("  priority: 80", "  priority: 100")), HasSubstr("expected a SCHED_FIFO priority 1…99"));
  EXPECT_THAT(error_of(with("firmware: katz_stm32\n    torque: [-72, 72]",
                            "firmware: cubemars\n    reply_effort: [-40, 40]\n    torque: [-72, 72]")),
              HasSubstr("cubemars replies report current"));
}

}  // namespace
}  // namespace aakd
