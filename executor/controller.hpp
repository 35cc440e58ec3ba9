#pragma once
/// The controller interface shared by every backend: the simulator (executor/sim/) and the robot over CAN run the
/// same Controller objects. A controller sees only sensor readings (never the true state, never simulator types)
/// and returns one command per joint, which the motor drivers turn into torque with their PD law
///
///   τ = τ_ff + Kp·(q_des − q) + Kd·(q̇_des − q̇)
///
/// evaluated at the driver's rate with the driver's own encoder readings, then limited by the actuator.
/// The backend calls update() every period_s() seconds (of backend time) and holds the commands in between.
#include <span>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace aakd {

/// The torso IMU: orientation, gyro and accelerometer, all in the IMU (base) frame B.
struct ImuReading {
  Eigen::Vector4d quat_WB{1, 0, 0, 0};          ///< orientation (w, x, y, z), rotating B into world coordinates
  Eigen::Vector3d omega_B = Eigen::Vector3d::Zero();  ///< angular velocity, rad/s, base coordinates
  /// Specific force (what an accelerometer measures: acceleration minus gravity), m/s², base coordinates.
  /// At rest it reads +9.81 along the world up axis expressed in B.
  Eigen::Vector3d accel_B = Eigen::Vector3d::Zero();
};

/// Everything a controller may read in one tick.
struct SensorReadings {
  double time_s = 0;                     ///< backend clock (s) when the readings were taken
  Eigen::VectorXd q_joint;               ///< encoder angles, rad, dim n (model joint order)
  Eigen::VectorXd qd_joint;              ///< encoder rates, rad/s, dim n
  ImuReading imu;
  /// Foot contact switches, dim = number of foot contacts, in Model::foot_contacts() order (toes and heels).
  std::vector<bool> foot_contact;
  double bus_voltage_V = 0;              ///< battery bus voltage as the drivers report it
};

/// One joint's command to its motor driver. Zero gains give pure feed-forward torque.
struct JointCommand {
  double tau_ff = 0;   ///< N·m, feed-forward torque
  double q_des = 0;    ///< rad
  double qd_des = 0;   ///< rad/s
  double kp = 0;       ///< N·m/rad
  double kd = 0;       ///< N·m·s/rad
};

/// The driver's PD law for one joint at encoder readings (q, q̇): the torque it asks of the motor (before limits).
inline double driver_torque(const JointCommand& c, double q, double qd) {
  return c.tau_ff + c.kp * (c.q_des - q) + c.kd * (c.qd_des - qd);
}

/// Default controller rate: the paper's WBIC runs at 500 Hz.
inline constexpr double kDefaultControlPeriod_s = 0.002;

class Controller {
 public:
  virtual ~Controller() = default;

  /// Seconds between update() calls (the backend honours it to within one of its own steps).
  virtual double period_s() const { return kDefaultControlPeriod_s; }
  /// Short name for logs and messages ("replay", "landing").
  virtual std::string name() const = 0;
  /// Called once before the first update, with the first readings.
  virtual void start(const SensorReadings& /*readings*/) {}
  /// One control tick: reads `readings`, writes one command per joint into `commands` (dim n, model joint order;
  /// the backend keeps the previous commands there, so a controller may update only some of them).
  virtual void update(const SensorReadings& readings, std::span<JointCommand> commands) = 0;
  /// True once the controller has nothing more to do (the backend may stop early).
  virtual bool finished() const { return false; }
};

}  // namespace aakd
