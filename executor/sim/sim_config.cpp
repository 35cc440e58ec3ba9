#include "executor/sim/sim_config.hpp"

#include <cmath>

#include "models/yaml.hpp"

namespace aakd {

namespace {

void demand_positive(YamlMap& map, const std::string& key, double value) {
  if (!(value > 0) || !std::isfinite(value)) {
    throw InputError(map.where(key) + "expected a number > 0, got " + std::to_string(value));
  }
}

void demand_non_negative(YamlMap& map, const std::string& key, double value) {
  if (!(value >= 0) || !std::isfinite(value)) {
    throw InputError(map.where(key) + "expected a number >= 0, got " + std::to_string(value));
  }
}

double read_non_negative(YamlMap& map, const std::string& key, double fallback) {
  const double value = map.get(key, fallback);
  demand_non_negative(map, key, value);
  return value;
}

ContactSettings parse_contact(YamlMap& map) {
  ContactSettings c;
  c.slop_m = read_non_negative(map, "slop_m", c.slop_m);
  c.correction_rate = read_non_negative(map, "correction_rate", c.correction_rate);
  if (c.correction_rate > 1) {
    throw InputError(map.where("correction_rate") + "expected a fraction in [0, 1], got " +
                     std::to_string(c.correction_rate));
  }
  c.max_correction_speed_mps = read_non_negative(map, "max_correction_speed_mps", c.max_correction_speed_mps);
  c.restitution = read_non_negative(map, "restitution", c.restitution);
  if (c.restitution > 1) {
    throw InputError(map.where("restitution") + "expected a coefficient in [0, 1], got " +
                     std::to_string(c.restitution));
  }
  c.restitution_threshold_mps = read_non_negative(map, "restitution_threshold_mps", c.restitution_threshold_mps);
  c.activation_margin_m = read_non_negative(map, "activation_margin_m", c.activation_margin_m);
  c.max_iterations = map.get("max_iterations", c.max_iterations);
  if (c.max_iterations < 1) {
    throw InputError(map.where("max_iterations") + "expected an integer >= 1, got " +
                     std::to_string(c.max_iterations));
  }
  c.tolerance_Ns = map.get("tolerance_Ns", c.tolerance_Ns);
  demand_positive(map, "tolerance_Ns", c.tolerance_Ns);
  c.collision_points = map.get("collision_points", c.collision_points);
  map.finish();
  return c;
}

RegenPolicy parse_regen(YamlMap& map, const std::string& key, RegenPolicy fallback) {
  const auto text = map.optional<std::string>(key);
  if (!text) return fallback;
  if (*text == "charge_battery") return RegenPolicy::kChargeBattery;
  if (*text == "dissipate") return RegenPolicy::kDissipate;
  throw InputError(map.where(key) + "expected 'charge_battery' or 'dissipate', got '" + *text + "'");
}

ActuatorSettings parse_actuators(YamlMap& map) {
  ActuatorSettings a;
  a.torque_speed_limits = map.get("torque_speed_limits", a.torque_speed_limits);
  a.battery_droop = map.get("battery_droop", a.battery_droop);
  a.joint_friction = map.get("joint_friction", a.joint_friction);
  a.position_limits = map.get("position_limits", a.position_limits);
  a.motor_efficiency = map.get("motor_efficiency", a.motor_efficiency);
  if (!(a.motor_efficiency > 0 && a.motor_efficiency <= 1)) {
    throw InputError(map.where("motor_efficiency") + "expected an efficiency in (0, 1], got " +
                     std::to_string(a.motor_efficiency));
  }
  a.regen = parse_regen(map, "regen", a.regen);
  a.stop_margin_rad = read_non_negative(map, "stop_margin_rad", a.stop_margin_rad);
  map.finish();
  return a;
}

SensorNoise parse_noise(YamlMap& parent, const std::string& key) {
  SensorNoise n;
  if (!parent.has(key)) return n;
  YamlMap map = parent.map(key);
  n.noise_std = read_non_negative(map, "noise_std", n.noise_std);
  n.bias = map.get("bias", n.bias);
  n.latency_s = read_non_negative(map, "latency_s", n.latency_s);
  map.finish();
  return n;
}

SensorSettings parse_sensors(YamlMap& map) {
  SensorSettings s;
  s.encoder_position = parse_noise(map, "encoder_position");
  s.encoder_velocity = parse_noise(map, "encoder_velocity");
  s.imu_orientation = parse_noise(map, "imu_orientation");
  s.imu_gyro = parse_noise(map, "imu_gyro");
  s.imu_accel = parse_noise(map, "imu_accel");
  s.contact_switch = parse_noise(map, "contact_switch");
  s.contact_force_threshold_N = read_non_negative(map, "contact_force_threshold_N", s.contact_force_threshold_N);
  map.finish();
  return s;
}

}  // namespace

SimConfig parse_sim_config(YamlMap& root) {
  SimConfig config;
  config.time_step_s = root.get("time_step_s", config.time_step_s);
  demand_positive(root, "time_step_s", config.time_step_s);
  if (root.has("terrain")) {
    YamlMap terrain = root.map("terrain");
    config.terrain = parse_terrain(terrain);
  }
  if (root.has("contact")) {
    YamlMap contact = root.map("contact");
    config.contact = parse_contact(contact);
  }
  if (root.has("actuators")) {
    YamlMap actuators = root.map("actuators");
    config.actuators = parse_actuators(actuators);
  }
  if (root.has("sensors")) {
    YamlMap sensors = root.map("sensors");
    config.sensors = parse_sensors(sensors);
  }
  root.finish();
  return config;
}

SimConfig load_sim_config(const std::filesystem::path& path) {
  const YamlFile file = load_yaml_file(path);
  YamlMap root(file.root, file.path, "");
  return parse_sim_config(root);
}

}  // namespace aakd
