#include "models/actuators.hpp"

#include "models/error.hpp"
#include "models/io.hpp"
#include "models/yaml.hpp"

namespace aakd {

namespace {

constexpr const char* kActuatorFormat = "aakd-actuators/1";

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
  root.node("battery");  // parsed by the battery model (models/actuator_model.hpp)
  root.finish();
  return set;
}

}  // namespace aakd
