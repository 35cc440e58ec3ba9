#pragma once
/// State estimation for the controllers (reference/wbic-mpc.md §5, Cheetah's linear Kalman filter with the toe and
/// heel points): orientation and angular velocity straight from the IMU; base position and velocity, and the world
/// positions of the foot contact points, from a Kalman filter that integrates the accelerometer and corrects with
/// leg kinematics.
///
///   state x = [p_WB (3), v_WB (3, world), p_i (3 per foot point, world)]
///   predict: p ← p + v dt + ½ a dt², v ← v + a dt, a = R_WB·accel_B + g; points constant (random walk, small in
///            contact, large in the air)
///   measure: p_i − p = R_WB p_i,B(q_joint)                    every point, every tick (leg kinematics)
///            v = −(foot point velocity with the base still)   points in contact (they do not slide)
///            p_i,z = ground height                            points in contact
///
/// The contact flags come from the debounced foot switches. The filter knows the ground height; it does not know xy,
/// so the xy estimate is anchored only by where the feet were put down.
///
/// A point's no-slip rows are gated on their velocity innovation (Mahalanobis, velocity_gate_chi2): the debounce and
/// the switches' latency keep a point flagged for a few ticks after it has left the ground, and a leaving foot moves
/// at metres per second relative to the base. Ungated, those ticks set the flight's velocity: spin180 with the ground
/// 1.3 cm low (the touchdown-shift perturbation) lifted off with a lateral velocity estimate of +0.76 m/s against a
/// true −0.03, the feet were placed for it and the robot fell over its left foot. A rejected point is also freed
/// (swing noise) on that tick, so that its kinematics row does not drag the base along. A point rejected for more than
/// max_rejected_ticks in a row is accepted again, so that an estimate that has really drifted is pulled back.
#include <vector>

#include "executor/controller.hpp"
#include "models/dynamics.hpp"
#include "models/terrain.hpp"

namespace aakd {

struct StateEstimatorSettings {
  double position_noise_m_sqrt_s = 0.01;      ///< base position random walk (m/√s)
  double acceleration_noise_mps2_sqrt_s = 1.0;  ///< accelerometer noise density (m/s²·√s)
  double stance_point_noise_m_sqrt_s = 0.005; ///< random walk of a point in contact (m/√s)
  double swing_point_noise_m_sqrt_s = 10.0;   ///< of a point in the air: effectively free (m/√s)
  double kinematics_noise_m = 0.005;          ///< leg-kinematics position measurement (m)
  double stance_velocity_noise_mps = 0.05;    ///< no-slip velocity measurement (m/s)
  double height_noise_m = 0.005;              ///< point-on-the-ground measurement (m)
  double initial_position_std_m = 0.05;
  double initial_velocity_std_mps = 0.5;
  /// The surfaces a stance point stands on: its height measurement is the terrain's height under its estimate.
  Terrain terrain;
  /// χ²(3) bound on a point's velocity innovation yᵀS⁻¹y above which its no-slip rows are skipped (16.27: p = 0.999).
  double velocity_gate_chi2 = 16.27;
  /// Ticks a point may be rejected in a row before it is accepted regardless (20 ms at 500 Hz; longer than the
  /// debounce plus the switch latency at liftoff).
  int max_rejected_ticks = 10;
};

class StateEstimator {
 public:
  StateEstimator(const Model& model, StateEstimatorSettings settings = {});

  /// Starts from a base-position guess (world) and velocity guess (world) at the given readings.
  void reset(const SensorReadings& readings, const Vec3d& p_WB_guess, const Vec3d& v_WB_guess);
  /// One tick of dt seconds with the readings and the debounced contact flags (model.foot_contacts() order).
  void update(const SensorReadings& readings, const std::vector<bool>& contact, double dt_s);

  /// The estimated configuration (dim nq) and velocity (dim nv, base twist in base coordinates).
  const VecXd& q() const { return q_; }
  const VecXd& v() const { return v_; }
  Vec3d position_W() const { return x_.head<3>(); }
  Vec3d velocity_W() const { return x_.segment<3>(3); }
  /// Estimated world position of foot point i.
  Vec3d point_W(int i) const { return x_.segment<3>(6 + 3 * i); }
  const MatXd& covariance() const { return P_; }
  /// No-slip measurements skipped by the gate since reset (all points).
  long long rejected_velocity_measurements() const { return rejected_total_; }

 private:
  /// Kinematics with the base at the origin: R_WB p_i,B and the point velocities with the base at rest.
  void leg_kinematics(const SensorReadings& readings);
  void write_outputs(const SensorReadings& readings);

  const Model& model_;
  StateEstimatorSettings settings_;
  std::vector<int> points_;
  Data<double> data_;
  VecXd q_, v_, q_local_, v_local_;
  std::vector<Vec3d> rel_W_, rel_velocity_W_;
  std::vector<bool> measured_;      ///< per point: its no-slip rows are in this tick's measurement
  std::vector<int> rejected_ticks_;  ///< per point: consecutive ticks its no-slip rows were gated out
  long long rejected_total_ = 0;
  VecXd x_;
  MatXd P_, F_, Q_, FP_, P_sym_;
  MatXd H_, HP_, Kt_, S_, R_;  ///< sized for every measurement row; a tick uses their top rows
  VecXd z_, y_;
};

}  // namespace aakd
