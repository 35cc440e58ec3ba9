#pragma once
/// Streams a simulation run to a trajectory log (docs/trajectory-format.md), one row per logged step.
///
/// Standard channels: q, v, vdot, tau (the torque each actuator really delivered to its joint: the motor torque after
/// the torque-speed envelope plus joint friction), contact flags, positions and forces of every contact point the
/// simulator checks (feet and collision points), CoM position.
/// Extra channels (units in the sidecar):
///   cmd/{tau_ff,q_des,qd_des,kp,kd}/<joint>          the controller's commands
///   act/{tau_request,tau_min,tau_max,tau_motor,tau_friction,tau_stop}/<joint>   the actuator loop
///   bus/voltage, bus/power                           the battery bus
///   sensor/q/<joint>, sensor/qd/<joint>, sensor/imu/{qw,qx,qy,qz,wx,wy,wz,ax,ay,az}, sensor/contact/<foot contact>
///   sim/max_penetration, sim/solver_iterations, sim/active_contacts
#include <filesystem>
#include <map>
#include <memory>
#include <span>
#include <string>

#include "executor/controller.hpp"
#include "models/dynamics.hpp"
#include "trajectories/trajectory.hpp"

namespace aakd {

class Simulator;
class TrajectoryLogWriter;

class SimLogWriter {
 public:
  /// Creates the log (csv_path must end in .csv and must not exist). `producer` goes into the sidecar.
  SimLogWriter(const std::filesystem::path& csv_path, const Simulator& sim, const std::string& producer,
               const std::map<std::string, std::string>& notes);
  ~SimLogWriter();

  /// Appends the simulator's current state with the commands it ran and the readings the controller saw.
  void append(const Simulator& sim, std::span<const JointCommand> commands, const SensorReadings& readings);
  /// Marks the log complete, with notes such as the end reason and the summary.
  void finish(const std::map<std::string, std::string>& notes);

 private:
  std::unique_ptr<TrajectoryLogWriter> writer_;
  TrajectorySample sample_;
  std::vector<int> contact_points_;
  Data<double> data_;  ///< for the CoM and centroidal momentum channels
};

}  // namespace aakd
