#pragma once
// Shared pieces of the robot-backend tests: the shipped humanoid and its robot config, a standing pose and plan,
// and a lockstep rig (backend + emulator on virtual buses, with a sniffer on every bus that records what the host
// sent).
#include <algorithm>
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

/// The neutral pose with slightly bent knees, hips and ankles sharing the bend so that the feet stay flat (the sign
/// convention of the pitch axes is found by trying), lowered until the feet touch the ground.
inline VecXd standing_pose() {
  const Model& model = humanoid();
  Data<double> data(model);
  auto contact_heights = [&](const VecXd& q) {
    forward_kinematics(model, data, q);
    std::vector<double> z;
    for (int c : model.foot_contacts())
      z.push_back(point_position(data, model.contacts[c].body, model.contacts[c].p_B).z());
    return z;
  };
  VecXd best;
  double best_spread = 1e9;
  for (double hip_sign : {-1.0, 1.0}) {
    for (double ankle_sign : {-1.0, 1.0}) {
      VecXd q = neutral_configuration(model);
      for (const char* side : {"right_", "left_"}) {
        const std::string s(side);
        q[Model::q_index(model.joint_index(s + "knee"))] = kStandingKnee_rad;
        q[Model::q_index(model.joint_index(s + "hip_pitch"))] = hip_sign * kStandingKnee_rad / 2;
        q[Model::q_index(model.joint_index(s + "ankle"))] = ankle_sign * kStandingKnee_rad / 2;
      }
      const auto z = contact_heights(q);
      const double spread = *std::max_element(z.begin(), z.end()) - *std::min_element(z.begin(), z.end());
      if (spread < best_spread) {
        best_spread = spread;
        best = q;
      }
    }
  }
  const auto z = contact_heights(best);
  best[2] -= *std::min_element(z.begin(), z.end());
  return best;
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
