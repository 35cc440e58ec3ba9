#pragma once
/// The simulator's configuration: a plain struct with documented defaults. A config file is optional; every field
/// has a default that works for the MIT Humanoid. Schema (YAML, every section and field optional):
///
///   time_step_s: 0.001
///   terrain: {ground_height: 0, friction: 0.8, boxes: [...]}        # models/terrain.hpp
///   contact:   {slop_m, correction_rate, max_correction_speed_mps, restitution, activation_margin_m,
///               max_iterations, tolerance_Ns, collision_points}
///   actuators: {torque_speed_limits, battery_droop, joint_friction, position_limits, motor_efficiency, regen,
///               stop_margin_rad}
///   sensors:   {encoder_position, encoder_velocity, imu_orientation, imu_gyro, imu_accel, contact_switch:
///               {noise_std, bias, latency_s}, contact_force_threshold_N}
///
/// Units: SI. docs/simulator.md explains what each setting does to the physics.
#include <filesystem>

#include "models/actuator_model.hpp"
#include "models/terrain.hpp"

namespace aakd {

class YamlMap;

/// Rigid contact at the velocity (impulse) level: docs/simulator.md "Contact model".
struct ContactSettings {
  /// Penetration (m) left uncorrected, so that resting contacts do not jitter between touching and not.
  double slop_m = 1e-4;
  /// Fraction of the penetration beyond the slop removed in one step by a separating velocity bias (Baumgarte on
  /// velocity; 0 disables, 1 removes it in one step).
  double correction_rate = 0.2;
  /// Cap on that bias (m/s), so a deep penetration is pushed out gently, not launched.
  double max_correction_speed_mps = 0.5;
  /// Newton restitution: the separating normal speed after an impact is restitution × the approach speed.
  double restitution = 0;
  /// Approach speed (m/s) below which restitution is ignored (resting contact does not bounce).
  double restitution_threshold_mps = 0.2;
  /// Points closer than this (m) to a surface, plus how far they can move in one step, enter the solver.
  double activation_margin_m = 2e-3;
  /// Projected Gauss–Seidel sweeps per step, at most.
  int max_iterations = 200;
  /// PGS stops when no impulse changes by more than this in a sweep (N·s; 1e-7 N·s is 1e-4 N at 1 kHz).
  double tolerance_Ns = 1e-7;
  /// Include the collision points (knees, hands, elbows, head, torso corners) and not only the feet.
  bool collision_points = true;
};

/// The actuators in the loop: docs/simulator.md "Actuator loop".
struct ActuatorSettings {
  bool torque_speed_limits = true;  ///< clamp to the envelope at the current speed and bus voltage
  bool battery_droop = true;        ///< bus voltage from the battery model (off: open-circuit voltage)
  bool joint_friction = true;       ///< Coulomb + viscous friction of each module and belt
  bool position_limits = true;      ///< URDF joint limits as rigid stops
  double motor_efficiency = 0.9;    ///< η in the paper's P = Σ q̇τ/η
  RegenPolicy regen = RegenPolicy::kChargeBattery;
  /// A joint closer than this (rad) to a limit, plus what it can travel in a step, gets a stop constraint.
  double stop_margin_rad = 1e-3;
};

/// One sensor channel's imperfections: reading = truth(t − latency) + bias + N(0, noise_std²).
struct SensorNoise {
  double noise_std = 0;   ///< in the channel's unit
  double bias = 0;        ///< in the channel's unit, added to every component
  double latency_s = 0;   ///< rounded to whole simulation steps
};

struct SensorSettings {
  SensorNoise encoder_position;   ///< rad
  SensorNoise encoder_velocity;   ///< rad/s
  SensorNoise imu_orientation;    ///< rad (a small rotation about a random axis; bias: about the IMU x axis)
  SensorNoise imu_gyro;           ///< rad/s
  SensorNoise imu_accel;          ///< m/s²
  SensorNoise contact_switch;     ///< latency only (noise and bias do not apply to a switch)
  double contact_force_threshold_N = 5;  ///< a foot switch closes when the normal force exceeds this
};

struct SimConfig {
  double time_step_s = 0.001;   ///< s; 1 kHz like the MIT Cheetah simulator's dynamics_dt
  Terrain terrain;
  ContactSettings contact;
  ActuatorSettings actuators;
  SensorSettings sensors;
};

/// Reads a simulator config; throws InputError naming file, line and field on bad or unknown fields.
SimConfig load_sim_config(const std::filesystem::path& path);
/// Reads the config fields from an already opened map (the root of a config file).
SimConfig parse_sim_config(YamlMap& root);

}  // namespace aakd
