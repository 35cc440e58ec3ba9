#pragma once
// Shared pieces of the robot-backend tests: the shipped humanoid and its robot config, a standing pose and plan,
// and a lockstep rig (backend + emulator on virtual buses, with a sniffer on every bus that records what the host
// sent).
#include <memory>
#include <string>
#include <vector>

#include "executor/can/mit_protocol.hpp"
#include "executor/can/virtual_bus.hpp"
#include "executor/robot/emulator.hpp"
#include "executor/robot/robot_backend.hpp"
#include "executor/robot/robot_config.hpp"
#include "models/configuration.hpp"
#include "models/dynamics.hpp"
#include "models/urdf_loader.hpp"
#include "trajectories/trajectory.hpp"

namespace aakd::robot_test {

inline std::string source_path(const std::string& relative) { return std::string(AAKD_SOURCE_DIR) + "/" + relative; }
inline std::string robot_config_path() { return source_path("models/robots/mit_humanoid.robot.yaml"); }

inline const Model& humanoid() {
  static const Model model = load_model(source_path("models/robots/mit_humanoid.urdf"));
  return model;
}
inline const ActuatorSet& humanoid_actuators() {
  static const ActuatorSet set = load_actuator_file(source_path("models/robots/mit_humanoid.actuators.yaml"));
  return set;
}

/// The shipped config with a short ramp and damping, so the tests stay fast.
inline RobotConfig test_config() {
  RobotConfig config = load_robot_config(robot_config_path(), humanoid());
  config.safety.ramp_duration_s = 0.2;
  config.safety.damping_duration_s = 0.2;
  return config;
}

/// Knees bent this much (rad): inside the commanded range (the knee's lower limit is 0, the margin 0.02).
constexpr double kStandingKnee_rad = 0.05;

/// The neutral pose with slightly bent knees, lowered until the lowest foot contact touches the ground.
inline VecXd standing_pose() {
  const Model& model = humanoid();
  VecXd q = neutral_configuration(model);
  q[Model::q_index(model.joint_index("right_knee"))] = kStandingKnee_rad;
  q[Model::q_index(model.joint_index("left_knee"))] = kStandingKnee_rad;
  Data<double> data(model);
  forward_kinematics(model, data, q);
  double lowest = 1e9;
  for (int c : model.foot_contacts())
    lowest = std::min(lowest, point_position(data, model.contacts[c].body, model.contacts[c].p_B).z());
  q[2] -= lowest;
  return q;
}

/// A plan that holds `q` from t = 0 to `duration_s` (joints only matter to the replay controller).
inline Trajectory hold_plan(const VecXd& q, double duration_s) {
  Trajectory plan = make_trajectory(metadata_for(humanoid(), TrajectoryKind::Plan), 2, ChannelSet{});
  plan.time << 0, duration_s;
  plan.q.row(0) = q.transpose();
  plan.q.row(1) = q.transpose();
  return plan;
}

/// A frame the host sent, as a sniffer on its bus saw it.
struct SentFrame {
  double t_s = 0;
  std::size_t bus = 0;
  CanFrame frame;
};

/// Host, emulator and sniffer endpoints on one virtual bus per configured bus.
struct LockstepRig {
  explicit LockstepRig(const RobotConfig& config) {
    for (const BusConfig& b : config.buses) {
      buses.emplace_back(b.name);
      host.add(buses.back().connect("host"));
      device.add(buses.back().connect("emulator"));
      sniffers.push_back(buses.back().connect("sniffer"));
    }
  }
  /// Moves what the host sent since the last call into `sent` (the sniffers also hear the emulator: skipped).
  void sniff(double t_s, const RobotConfig& config) {
    for (std::size_t b = 0; b < sniffers.size(); ++b) {
      while (auto f = sniffers[b]->receive(std::chrono::microseconds::zero())) {
        bool to_motor = false;
        for (const JointMotor& m : config.motors) to_motor |= m.bus == b && f->id == m.motor_id && f->dlc == 8;
        if (to_motor) sent.push_back({t_s, b, *f});
      }
    }
  }
  std::vector<VirtualBus> buses;
  CanBusGroup host, device;
  std::vector<std::unique_ptr<VirtualBusEndpoint>> sniffers;
  std::vector<SentFrame> sent;
};

}  // namespace aakd::robot_test
