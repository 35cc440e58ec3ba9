#include "models/actuators.hpp"

#include <cmath>

#include "models/error.hpp"
#include "models/io.hpp"
#include "models/motor_file.hpp"
#include "models/yaml.hpp"

namespace aakd {

namespace {

constexpr const char* kActuatorFormat = "aakd-actuators/1";
constexpr double kGearRatioTolerance = 1e-6;  ///< relative; both files state the same nominal ratio

double positive(YamlMap& m, const std::string& key) {
  const double value = m.require<double>(key);
  if (!(value > 0)) throw InputError(m.where(key) + "expected a positive number, got " + std::to_string(value));
  return value;
}

ModuleSpec parse_module(YamlMap m, const std::string& name, const std::filesystem::path& file) {
  ModuleSpec spec;
  spec.name = name;
  spec.gear_ratio = positive(m, "gear_ratio");
  spec.output_inertia = positive(m, "output_inertia_kgm2");
  spec.rotor_transverse_ratio = m.get("rotor_transverse_ratio", spec.rotor_transverse_ratio);
  if (!(spec.rotor_transverse_ratio > 0)) throw InputError(m.where("rotor_transverse_ratio") + "expected > 0");
  spec.mass = positive(m, "mass_kg");
  spec.max_torque = positive(m, "max_torque_Nm");
  spec.max_speed = positive(m, "max_speed_rad_s");
  spec.motor_file = resolve_beside(file, m.require<std::string>("motor_file"));
  m.finish();
  return spec;
}

BatteryParams parse_battery(YamlMap m) {
  BatteryParams b;
  b.open_circuit_voltage_V = positive(m, "open_circuit_voltage_V");
  b.internal_resistance_ohm = m.require<double>("internal_resistance_ohm");
  if (!(b.internal_resistance_ohm >= 0)) {
    throw InputError(m.where("internal_resistance_ohm") + "expected a number >= 0, got " +
                     std::to_string(b.internal_resistance_ohm));
  }
  b.capacity_Ah = positive(m, "capacity_Ah");
  b.min_voltage_fraction = m.require<double>("min_voltage_fraction");
  if (!(b.min_voltage_fraction >= 0.5 && b.min_voltage_fraction < 1)) {
    // Below 50 % the loaded-voltage equation has no solution at all (V_fin >= V_init/2 always), and the paper's
    // battery would be damaged.
    throw InputError(m.where("min_voltage_fraction") + "expected a fraction in [0.5, 1), got " +
                     std::to_string(b.min_voltage_fraction));
  }
  m.finish();
  return b;
}

}  // namespace

const JointActuator* ActuatorSet::find_joint(const std::string& joint) const {
  for (const auto& j : joints) {
    if (j.joint == joint) return &j;
  }
  return nullptr;
}

ActuatorSet load_actuator_file(const std::filesystem::path& path) {
  const YamlFile file = load_yaml_file(path);
  YamlMap root(file.root, path, "");
  const std::string format = root.require<std::string>("format");
  if (format != kActuatorFormat) {
    throw InputError(root.where("format") + "expected '" + kActuatorFormat + "', got '" + format + "'");
  }
  ActuatorSet set;
  set.source = path;
  YamlMap modules = root.map("modules");
  for (const std::string& name : modules.keys()) set.modules[name] = parse_module(modules.map(name), name, path);
  modules.finish();
  YamlMap joints = root.map("joints");
  for (const std::string& name : joints.keys()) {
    YamlMap j = joints.map(name);
    JointActuator ja;
    ja.joint = name;
    ja.module = j.require<std::string>("module");
    if (!set.modules.count(ja.module)) {
      throw InputError(j.where("module") + "unknown module '" + ja.module + "' (not under 'modules')");
    }
    ja.belt_ratio = j.get("belt_ratio", 1.0);
    if (!(ja.belt_ratio > 0)) throw InputError(j.where("belt_ratio") + "expected a positive number");
    j.finish();
    set.joints.push_back(ja);
  }
  joints.finish();
  set.battery = parse_battery(root.map("battery"));
  root.finish();
  for (const auto& [name, spec] : set.modules) {
    MotorModule motor = load_motor_file(spec.motor_file).module;
    if (std::abs(motor.gearbox.ratio - spec.gear_ratio) > kGearRatioTolerance * spec.gear_ratio) {
      throw InputError(spec.motor_file.string() + ": gearbox.ratio: " + std::to_string(motor.gearbox.ratio) +
                       " disagrees with module '" + name + "' gear_ratio " + std::to_string(spec.gear_ratio) +
                       " in " + path.string());
    }
    motor.name = name;
    set.motors[name] = motor;
  }
  return set;
}

JointActuatorModel::JointActuatorModel(const ActuatorSet& set, EnvelopeOptions options)
    : battery_(set.battery), options_(options) {
  for (const JointActuator& ja : set.joints) {
    auto it = set.motors.find(ja.module);
    AAKD_DEMAND(it != set.motors.end(), "actuator set has no motor model for module '" + ja.module + "'");
    joints_.push_back({ja.joint, it->second, ja.belt_ratio});
  }
}

size_t JointActuatorModel::index_of(const std::string& joint) const {
  for (size_t j = 0; j < joints_.size(); ++j) {
    if (joints_[j].name == joint) return j;
  }
  throw InputError("actuator file: no joint named '" + joint + "'");
}

TorqueInterval JointActuatorModel::torque_limits(size_t j, double qd, double bus_voltage) const {
  const Joint& jt = joints_.at(j);
  TorqueInterval t = module_torque_limits(jt.module, qd * jt.belt_ratio, bus_voltage, options_);
  t.min *= jt.belt_ratio;
  t.max *= jt.belt_ratio;
  return t;
}

double JointActuatorModel::no_load_speed(size_t j, double bus_voltage) const {
  return aakd::no_load_speed(joints_.at(j).module, bus_voltage, options_) / joints_.at(j).belt_ratio;
}

SampledEnvelope JointActuatorModel::envelope(size_t j, double bus_voltage, std::span<const double> joint_speeds) const {
  SampledEnvelope env;
  for (double qd : joint_speeds) {
    const TorqueInterval t = torque_limits(j, qd, bus_voltage);
    if (!t.controllable) continue;
    env.speed.push_back(qd);
    env.min_torque.push_back(t.min);
    env.max_torque.push_back(t.max);
  }
  return env;
}

LinearEnvelope JointActuatorModel::linear_envelope(size_t j, double bus_voltage, int samples, int max_lines) const {
  return fit_linear_envelope([&](double qd) { return torque_limits(j, qd, bus_voltage); },
                             no_load_speed(j, bus_voltage), samples, max_lines);
}

BusVoltage JointActuatorModel::bus_voltage(std::span<const double> qd, std::span<const double> tau, double efficiency,
                                           RegenPolicy regen) const {
  AAKD_DEMAND(qd.size() == joints_.size() && tau.size() == joints_.size(), "bus_voltage: expected one value per joint");
  return aakd::bus_voltage(battery_, bus_power(qd, tau, efficiency, regen));
}

}  // namespace aakd
