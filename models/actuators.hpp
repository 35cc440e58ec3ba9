#pragma once
/// The actuator file (YAML, format "aakd-actuators/1"): modules (motor + gearbox), which module drives each joint,
/// and the battery. Schema: docs/actuators.md. The dynamics read gear ratios and rotor inertia from it; the motor,
/// battery and envelope models (models/actuator_model.hpp) read the rest.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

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
  std::vector<JointActuator> joints;   ///< in file order

  const ModuleSpec& module_of(const JointActuator& j) const { return modules.at(j.module); }
  const JointActuator* find_joint(const std::string& joint) const;
};

/// Loads and validates an actuator file; throws InputError naming the file, line and field.
ActuatorSet load_actuator_file(const std::filesystem::path& path);

}  // namespace aakd
