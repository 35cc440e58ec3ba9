#include "executor/robot/robot_config.hpp"

#include <cmath>
#include <map>
#include <set>

#include "executor/can/imu.hpp"
#include "models/error.hpp"
#include "models/yaml.hpp"

namespace aakd {

namespace {

constexpr const char* kRobotFormat = "aakd-robot/1";
constexpr int kMinFifoPriority = 1;
constexpr int kMaxFifoPriority = 99;

std::uint32_t read_can_id(YamlMap& map, const std::string& key, std::uint32_t fallback, bool required) {
  const long long id = required ? map.require<long long>(key) : map.get<long long>(key, fallback);
  if (id < 1 || id > static_cast<long long>(CanFrame::kMaxStandardId))
    throw InputError(map.where(key) + "expected a standard CAN id 1…2047, got " + std::to_string(id));
  return static_cast<std::uint32_t>(id);
}

double read_positive(YamlMap& map, const std::string& key, double fallback) {
  const double value = map.get<double>(key, fallback);
  if (!(value > 0) || !std::isfinite(value))
    throw InputError(map.where(key) + "expected a finite number > 0, got " + std::to_string(value));
  return value;
}

double read_non_negative(YamlMap& map, const std::string& key, double fallback) {
  const double value = map.get<double>(key, fallback);
  if (!(value >= 0) || !std::isfinite(value))
    throw InputError(map.where(key) + "expected a finite number >= 0, got " + std::to_string(value));
  return value;
}

int read_count(YamlMap& map, const std::string& key, int fallback, int minimum) {
  const int value = map.get<int>(key, fallback);
  if (value < minimum)
    throw InputError(map.where(key) + "expected an integer >= " + std::to_string(minimum) + ", got " +
                     std::to_string(value));
  return value;
}

std::size_t bus_index(YamlMap& map, const std::string& key, const std::vector<BusConfig>& buses) {
  const auto name = map.require<std::string>(key);
  for (std::size_t b = 0; b < buses.size(); ++b)
    if (buses[b].name == name) return b;
  std::string known;
  for (const BusConfig& bus : buses) known += (known.empty() ? "" : ", ") + bus.name;
  throw InputError(map.where(key) + "expected one of the buses (" + known + "), got '" + name + "'");
}

std::vector<BusConfig> read_buses(YamlMap& root) {
  YamlMap section = root.map("buses");
  std::vector<BusConfig> buses;
  for (const std::string& name : section.keys()) {
    YamlMap m = section.map(name);
    BusConfig bus;
    bus.name = name;
    const auto interface = m.require<std::string>("interface");
    if (interface == "slcan") bus.interface = BusInterface::kSlcan;
    else if (interface == "socketcan") bus.interface = BusInterface::kSocketCan;
    else throw InputError(m.where("interface") + "expected slcan or socketcan, got '" + interface + "'");
    bus.device = m.require<std::string>("device");
    bus.bitrate = m.get<int>("bitrate", bus.bitrate);
    if (bus.bitrate <= 0) throw InputError(m.where("bitrate") + "expected a bit rate > 0");
    m.finish();
    buses.push_back(bus);
  }
  if (buses.empty()) throw InputError(section.where() + "expected at least one bus");
  return buses;
}

std::map<std::string, MotorProtocol> read_motor_types(YamlMap& root) {
  YamlMap section = root.map("motor_types");
  std::map<std::string, MotorProtocol> types;
  for (const std::string& name : section.keys()) {
    YamlMap m = section.map(name);
    MotorProtocol protocol = read_motor_protocol(m);
    // CubeMars replies carry current, not torque: the backend would need the torque constant to report τ.
    if (protocol.firmware == DriverFirmware::kCubeMars)
      throw InputError(m.where("firmware") + "expected spine or katz_stm32 (replies in N·m); cubemars replies "
                       "report current and are not supported by the robot backend");
    types.emplace(name, protocol);
  }
  return types;
}

void read_safety(YamlMap& root, SafetySettings& s) {
  if (!root.has("safety")) return;
  YamlMap m = root.map("safety");
  s.position_margin_rad = read_non_negative(m, "position_margin_rad", s.position_margin_rad);
  s.position_trip_margin_rad = read_non_negative(m, "position_trip_margin_rad", s.position_trip_margin_rad);
  s.over_speed_factor = read_positive(m, "over_speed_factor", s.over_speed_factor);
  s.max_missed_ticks = read_count(m, "max_missed_ticks", s.max_missed_ticks, 1);
  s.max_consecutive_overruns = read_count(m, "max_consecutive_overruns", s.max_consecutive_overruns, 1);
  s.resend_fraction = read_non_negative(m, "resend_fraction", s.resend_fraction);
  if (s.resend_fraction >= 1) throw InputError(m.where("resend_fraction") + "expected a fraction in [0, 1)");
  s.damping_kd_Nms = read_non_negative(m, "damping_kd_Nms", s.damping_kd_Nms);
  s.damping_duration_s = read_non_negative(m, "damping_duration_s", s.damping_duration_s);
  s.motor_off_repeats = read_count(m, "motor_off_repeats", s.motor_off_repeats, 1);
  s.preflight_timeout_s = read_positive(m, "preflight_timeout_s", s.preflight_timeout_s);
  s.start_pose_tolerance_rad = read_positive(m, "start_pose_tolerance_rad", s.start_pose_tolerance_rad);
  s.min_bus_voltage_V = read_non_negative(m, "min_bus_voltage_V", s.min_bus_voltage_V);
  s.max_bus_voltage_V = read_positive(m, "max_bus_voltage_V", s.max_bus_voltage_V);
  if (s.min_bus_voltage_V >= s.max_bus_voltage_V)
    throw InputError(m.where("max_bus_voltage_V") + "expected more than min_bus_voltage_V");
  s.ramp_duration_s = read_positive(m, "ramp_duration_s", s.ramp_duration_s);
  s.ramp_kp = read_non_negative(m, "ramp_kp", s.ramp_kp);
  s.ramp_kd = read_non_negative(m, "ramp_kd", s.ramp_kd);
  m.finish();
}

void read_realtime(YamlMap& root, RealtimeSettings& r) {
  if (!root.has("realtime")) return;
  YamlMap m = root.map("realtime");
  r.sched_fifo = m.get<bool>("sched_fifo", r.sched_fifo);
  r.priority = m.get<int>("priority", r.priority);
  if (r.priority < kMinFifoPriority || r.priority > kMaxFifoPriority)
    throw InputError(m.where("priority") + "expected a SCHED_FIFO priority 1…99, got " + std::to_string(r.priority));
  r.lock_memory = m.get<bool>("lock_memory", r.lock_memory);
  m.finish();
}

/// A joint's motor entry, checked against the model's limits and the protocol's position range.
JointMotor read_joint(YamlMap& m, const std::string& joint, int joint_index, const std::vector<BusConfig>& buses,
                      const std::map<std::string, MotorProtocol>& types) {
  JointMotor motor;
  motor.joint = joint;
  motor.joint_index = joint_index;
  motor.bus = bus_index(m, "bus", buses);
  motor.motor_id = read_can_id(m, "id", 1, true);
  motor.motor_type = m.require<std::string>("type");
  const auto type = types.find(motor.motor_type);
  if (type == types.end()) {
    std::string known;
    for (const auto& [name, p] : types) known += (known.empty() ? "" : ", ") + name;
    throw InputError(m.where("type") + "expected one of motor_types (" + known + "), got '" + motor.motor_type + "'");
  }
  motor.protocol = type->second;
  motor.direction = m.get<double>("direction", 1.0);
  if (motor.direction != 1.0 && motor.direction != -1.0)
    throw InputError(m.where("direction") + "expected 1 or -1, got " + std::to_string(motor.direction));
  motor.zero_offset_rad = m.get<double>("zero_offset_rad", 0.0);
  if (!std::isfinite(motor.zero_offset_rad)) throw InputError(m.where("zero_offset_rad") + "expected a finite angle");
  motor.belt_ratio = read_positive(m, "belt_ratio", 1.0);
  m.finish();
  return motor;
}

JointSafetyLimits joint_limits(const JointMotor& motor, const JointLimits& model_limits, double margin_rad,
                               const YamlMap& where) {
  const MotorRanges& r = motor.protocol.ranges;
  // Both ends of the joint range must be representable on the motor side, or a command near a limit would be
  // clamped by the codec to another angle.
  for (double q : {model_limits.lower, model_limits.upper}) {
    const double p = motor_position(motor, q);
    if (p < r.position_rad.min || p > r.position_rad.max)
      throw InputError(where.where(motor.joint) + "joint limit " + std::to_string(q) + " rad is motor angle " +
                       std::to_string(p) + " rad, outside the protocol's position range [" +
                       std::to_string(r.position_rad.min) + ", " + std::to_string(r.position_rad.max) +
                       "] (check zero_offset_rad, belt_ratio and the motor type's position range)");
  }
  JointSafetyLimits l;
  l.lower_rad = model_limits.lower + margin_rad;
  l.upper_rad = model_limits.upper - margin_rad;
  if (l.lower_rad > l.upper_rad)
    throw InputError(where.where(motor.joint) + "safety.position_margin_rad leaves no range for this joint");
  const double b = motor.belt_ratio;
  const double protocol_speed = std::min(-r.velocity_radps.min, r.velocity_radps.max) / b;
  const double protocol_torque = std::min(-r.torque_Nm.min, r.torque_Nm.max) * b;
  l.velocity_radps = model_limits.velocity > 0 ? std::min(model_limits.velocity, protocol_speed) : protocol_speed;
  l.torque_Nm = model_limits.effort > 0 ? std::min(model_limits.effort, protocol_torque) : protocol_torque;
  l.kp_max = r.kp_Nm_per_rad.max * b * b;
  l.kd_max = r.kd_Nms_per_rad.max * b * b;
  l.feedforward_Nm = protocol_torque;
  return l;
}

RobotConfig parse(const YamlFile& file, const Model& model) {
  YamlMap root(file.root, file.path, "");
  RobotConfig config;
  config.file = file.path;
  const auto format = root.require<std::string>("format");
  if (format != kRobotFormat)
    throw InputError(root.where("format") + "expected " + kRobotFormat + ", got '" + format + "'");
  config.name = root.require<std::string>("name");
  if (config.name != model.name)
    throw InputError(root.where("name") + "expected the model's robot '" + model.name + "', got '" + config.name + "'");
  config.model_urdf = file.path.parent_path() / root.require<std::string>("model");
  config.control_period_s = read_positive(root, "control_period_s", config.control_period_s);
  read_safety(root, config.safety);
  read_realtime(root, config.realtime);
  config.buses = read_buses(root);
  const auto types = read_motor_types(root);

  // Ids taken on each bus, to find collisions: motor ids, master ids, IMU and contact-switch ids.
  std::vector<std::map<std::uint32_t, std::string>> taken(config.buses.size());
  auto claim = [&](std::size_t bus, std::uint32_t id, const std::string& what, const YamlMap& map,
                   const std::string& key) {
    auto [it, inserted] = taken[bus].emplace(id, what);
    if (!inserted && it->second != what)
      throw InputError(map.where(key) + "CAN id " + std::to_string(id) + " on bus '" + config.buses[bus].name +
                       "' is already used by " + it->second);
  };

  if (root.has("imu")) {
    YamlMap m = root.map("imu");
    config.imu.present = true;
    config.imu.bus = bus_index(m, "bus", config.buses);
    config.imu.base_id = read_can_id(m, "base_id", kImuDefaultBaseId, false);
    if (config.imu.base_id + 2 > CanFrame::kMaxStandardId)
      throw InputError(m.where("base_id") + "expected base_id + 2 <= 2047");
    for (std::uint32_t k = 0; k < 3; ++k) claim(config.imu.bus, config.imu.base_id + k, "the IMU", m, "base_id");
    m.finish();
  }
  if (root.has("contact_switches")) {
    YamlMap m = root.map("contact_switches");
    config.contacts.present = true;
    config.contacts.bus = bus_index(m, "bus", config.buses);
    config.contacts.id = read_can_id(m, "id", config.contacts.id, false);
    claim(config.contacts.bus, config.contacts.id, "the contact switches", m, "id");
    m.finish();
  }

  YamlMap joints = root.map("joints");
  config.motors.resize(model.n_joints);
  config.limits.resize(model.n_joints);
  std::vector<bool> mapped(model.n_joints, false);
  for (const std::string& joint : joints.keys()) {
    const int j = model.joint_index(joint);
    if (j < 0) throw InputError(joints.where(joint) + "no joint '" + joint + "' in the model '" + model.name + "'");
    YamlMap m = joints.map(joint);
    JointMotor motor = read_joint(m, joint, j, config.buses, types);
    claim(motor.bus, motor.motor_id, "joint '" + joint + "'", m, "id");
    config.limits[j] = joint_limits(motor, model.limits[j], config.safety.position_margin_rad, joints);
    config.motors[j] = std::move(motor);
    mapped[j] = true;
  }
  for (int j = 0; j < model.n_joints; ++j)
    if (!mapped[j]) throw InputError(joints.where() + "model joint '" + model.joint_names[j] + "' has no motor");
  // A master id must not also be some motor's id on the same bus (checked after all motors are in).
  for (const JointMotor& m : config.motors) {
    auto it = taken[m.bus].find(m.protocol.master_id);
    if (it != taken[m.bus].end())
      throw InputError(joints.where(m.joint) + "master id " + std::to_string(m.protocol.master_id) +
                       " of motor type '" + m.motor_type + "' is used on bus '" + config.buses[m.bus].name + "' by " +
                       it->second);
  }
  root.finish();
  return config;
}

}  // namespace

std::filesystem::path robot_config_model_path(const std::filesystem::path& file) {
  const YamlFile yaml = load_yaml_file(file);
  if (!yaml.root["model"] || !yaml.root["model"].IsScalar())
    throw InputError(file.string() + ":1: model: missing required field 'model' (the robot's URDF)");
  return file.parent_path() / yaml.root["model"].as<std::string>();
}

RobotConfig load_robot_config(const std::filesystem::path& file, const Model& model) {
  return parse(load_yaml_file(file), model);
}

RobotConfig parse_robot_config(const std::string& yaml_text, const std::string& name, const Model& model) {
  return parse(parse_yaml_text(yaml_text, name), model);
}

CanFrame contact_switch_frame(const std::vector<bool>& closed, std::uint32_t id) {
  AAKD_DEMAND(closed.size() <= 8 * CanFrame::kMaxDataLength, "contact switches: at most 64 per frame");
  CanFrame f;
  f.id = id;
  f.dlc = static_cast<std::uint8_t>((closed.size() + 7) / 8);
  for (std::size_t i = 0; i < closed.size(); ++i)
    if (closed[i]) f.data[i / 8] = static_cast<std::uint8_t>(f.data[i / 8] | (1u << (i % 8)));
  return f;
}

bool decode_contact_switch_frame(const CanFrame& frame, std::vector<bool>& closed) {
  if (frame.extended || frame.remote || frame.dlc != (closed.size() + 7) / 8) return false;
  for (std::size_t i = 0; i < closed.size(); ++i) closed[i] = (frame.data[i / 8] >> (i % 8)) & 1u;
  return true;
}

MotorCommand to_motor_command(const JointMotor& m, const JointCommand& c) {
  const double b2 = m.belt_ratio * m.belt_ratio;
  return {motor_position(m, c.q_des), motor_velocity(m, c.qd_des), c.kp / b2, c.kd / b2, motor_torque(m, c.tau_ff)};
}

JointCommand to_joint_command(const JointMotor& m, const MotorCommand& c) {
  const double b2 = m.belt_ratio * m.belt_ratio;
  JointCommand j;
  j.q_des = joint_position(m, c.position_rad);
  j.qd_des = joint_velocity(m, c.velocity_radps);
  j.kp = c.kp_Nm_per_rad * b2;
  j.kd = c.kd_Nms_per_rad * b2;
  j.tau_ff = joint_torque(m, c.torque_ff_Nm);
  return j;
}

}  // namespace aakd
