#pragma once
/// Simulated sensors: joint encoders, the torso IMU and the foot contact switches, each with optional Gaussian
/// noise, a constant bias and a latency (SensorSettings), drawn from one std::mt19937 seeded by the caller, so a run
/// is reproducible from its seed.
///
///   reading(t) = truth(t − latency) + bias + N(0, σ²)
///
/// The IMU sits at the base frame origin with the base axes. Its accelerometer measures specific force:
/// R_WBᵀ (a_W − g) of the base origin, so at rest it reads +9.81 m/s² along world up in base coordinates.
/// Contact switches close when a foot contact's normal force exceeds contact_force_threshold_N.
#include <random>
#include <vector>

#include "executor/controller.hpp"
#include "executor/sim/sim_config.hpp"
#include "models/model.hpp"

namespace aakd {

class Simulator;

class SensorModel {
 public:
  SensorModel(const Model& model, const SensorSettings& settings, double time_step_s, unsigned seed);

  /// Records the simulator's true state after a step (call once per step, and once after reset).
  void record(const Simulator& sim);
  /// The readings a controller sees now: each channel delayed by its latency, then biased and noised.
  void read(SensorReadings& out);

 private:
  struct Truth {
    double time_s = 0;
    VecXd q_joint, qd_joint;
    ImuReading imu;
    std::vector<bool> foot_contact;
    double bus_voltage_V = 0;
  };
  const Truth& delayed(int latency_steps) const;
  double noise(const SensorNoise& n);

  const Model& model_;
  SensorSettings settings_;
  std::vector<int> foot_contacts_;
  int lat_encoder_q_, lat_encoder_qd_, lat_orientation_, lat_gyro_, lat_accel_, lat_contact_;
  std::vector<Truth> history_;   ///< ring buffer of the last max-latency + 1 steps
  long long recorded_ = 0;       ///< how many steps were recorded
  std::mt19937 rng_;
  std::normal_distribution<double> unit_normal_{0.0, 1.0};
};

}  // namespace aakd
