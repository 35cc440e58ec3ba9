#pragma once
/// The actuator file (YAML, format "aakd-actuators/1"): modules (motor + gearbox), which module drives each joint,
/// and the battery. Schema: docs/actuators.md. The dynamics read gear ratios and rotor inertia from it; the motor,
/// battery and envelope models (models/actuator_model.hpp) read the rest.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "models/actuator_model.hpp"

namespace aakd {

/// One motor module (motor + its planetary gearbox), as sold/built: U10, U12.
struct ModuleSpec {
  std::string name;
  double gear_ratio = 1;              ///< module gearbox ratio (6 for U10/U12)
  double output_inertia = 0;          ///< kg·m², rotor inertia reflected to the module output (Table II)
  double rotor_transverse_ratio = 0.62;  ///< rotor transverse/spin inertia ratio (URDF-Parser rotors: 0.62–0.64)
  double mass = 0;                    ///< kg
  double max_torque = 0;              ///< N·m at the module output (Table II)
  double max_speed = 0;               ///< rad/s at the module output, at the nominal bus voltage (Table II)
  std::filesystem::path motor_file;   ///< motor + gearbox parameters (the output of `aakd fit`), resolved path
  /// Rotor inertia about its spin axis, rotor side (kg·m²).
  double rotor_inertia() const { return output_inertia / (gear_ratio * gear_ratio); }
};

/// One joint's drive: its module and the belt (or other) stage after the module.
struct JointActuator {
  std::string joint;
  std::string module;
  double belt_ratio = 1;   ///< extra reduction after the module (knee 2, ankle/elbow 1.555)
};

struct ActuatorSet {
  std::filesystem::path source;
  std::map<std::string, ModuleSpec> modules;
  std::map<std::string, MotorModule> motors;  ///< per module name, loaded from each module's motor_file
  std::vector<JointActuator> joints;   ///< in file order
  BatteryParams battery;

  const ModuleSpec& module_of(const JointActuator& j) const { return modules.at(j.module); }
  const JointActuator* find_joint(const std::string& joint) const;
};

/// Loads and validates an actuator file and the motor files it names; throws InputError naming the file, line and
/// field. A motor file whose gear ratio disagrees with its module's is an error.
ActuatorSet load_actuator_file(const std::filesystem::path& path);

/// What the planner, validator and simulator ask of the actuators, per joint (index = order of ActuatorSet::joints),
/// joint side: torque = module output × belt ratio, speed = module output ÷ belt ratio (belt efficiency 1).
class JointActuatorModel {
 public:
  explicit JointActuatorModel(const ActuatorSet& set, EnvelopeOptions options = {});

  size_t size() const { return joints_.size(); }
  const std::string& joint_name(size_t j) const { return joints_.at(j).name; }
  /// Index of a joint by name; throws InputError when the actuator file has no such joint.
  size_t index_of(const std::string& joint) const;
  const MotorModule& module(size_t j) const { return joints_.at(j).module; }
  double belt_ratio(size_t j) const { return joints_.at(j).belt_ratio; }

  /// Admissible joint torque (N·m) at joint speed q̇ (rad/s) and bus voltage (V).
  TorqueInterval torque_limits(size_t j, double qd, double bus_voltage) const;
  /// Joint speed where the largest torque reaches zero at this voltage.
  double no_load_speed(size_t j, double bus_voltage) const;
  /// The envelope sampled at joint speeds.
  SampledEnvelope envelope(size_t j, double bus_voltage, std::span<const double> joint_speeds) const;
  /// Conservative linear envelope a·τ + b·q̇ ≤ c of joint j at this voltage, over |q̇| ≤ its no-load speed.
  LinearEnvelope linear_envelope(size_t j, double bus_voltage, int samples = 201, int max_lines = 4) const;

  const BatteryParams& battery() const { return battery_; }
  /// Loaded bus voltage for joint speeds and torques (dim size()), from the paper's P = Σ q̇τ/η with regeneration
  /// returned at q̇τ·η (see bus_power).
  BusVoltage bus_voltage(std::span<const double> qd, std::span<const double> tau, double efficiency,
                         RegenPolicy regen = RegenPolicy::kChargeBattery) const;

 private:
  struct Joint {
    std::string name;
    MotorModule module;
    double belt_ratio = 1;
  };
  std::vector<Joint> joints_;
  BatteryParams battery_;
  EnvelopeOptions options_;
};

}  // namespace aakd
