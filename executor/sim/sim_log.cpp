#include "executor/sim/sim_log.hpp"

#include "executor/sim/simulator.hpp"
#include "trajectories/trajectory_io.hpp"

namespace aakd {

namespace {

struct JointChannel {
  const char* prefix;
  const char* unit;
  const char* description;
};

constexpr JointChannel kCommandChannels[] = {
    {"cmd/tau_ff/", "N*m", "feed-forward torque command"},
    {"cmd/q_des/", "rad", "desired joint angle"},
    {"cmd/qd_des/", "rad/s", "desired joint rate"},
    {"cmd/kp/", "N*m/rad", "driver stiffness"},
    {"cmd/kd/", "N*m*s/rad", "driver damping"},
};

constexpr JointChannel kActuatorChannels[] = {
    {"act/tau_request/", "N*m", "torque the driver PD law asked of the motor"},
    {"act/tau_min/", "N*m", "lower end of the torque-speed envelope at the bus voltage"},
    {"act/tau_max/", "N*m", "upper end of the torque-speed envelope at the bus voltage"},
    {"act/tau_motor/", "N*m", "motor torque after the envelope"},
    {"act/tau_friction/", "N*m", "joint friction torque (Coulomb + viscous)"},
    {"act/tau_stop/", "N*m", "joint-limit stop torque"},
};

constexpr const char* kImuChannels[][3] = {
    {"sensor/imu/qw", "", "IMU orientation quaternion w"},   {"sensor/imu/qx", "", "IMU orientation quaternion x"},
    {"sensor/imu/qy", "", "IMU orientation quaternion y"},   {"sensor/imu/qz", "", "IMU orientation quaternion z"},
    {"sensor/imu/wx", "rad/s", "gyro x, base frame"},        {"sensor/imu/wy", "rad/s", "gyro y, base frame"},
    {"sensor/imu/wz", "rad/s", "gyro z, base frame"},        {"sensor/imu/ax", "m/s^2", "specific force x, base"},
    {"sensor/imu/ay", "m/s^2", "specific force y, base"},    {"sensor/imu/az", "m/s^2", "specific force z, base"},
};

TrajectoryMetadata log_metadata(const Simulator& sim, const std::string& producer,
                                const std::map<std::string, std::string>& notes) {
  const Model& model = sim.model();
  TrajectoryMetadata m = metadata_for(model, TrajectoryKind::Log);
  m.contact_names.clear();
  for (int c : sim.contact_points()) m.contact_names.push_back(model.contacts[c].name);
  m.phase_names = {"sim"};
  m.producer = producer;
  m.notes = notes;
  m.notes["tau"] = "torque each simulated actuator delivered to its joint: motor torque after the torque-speed "
                   "envelope at the bus voltage, plus joint friction (act/tau_motor + act/tau_friction)";
  m.notes["time_step_s"] = std::to_string(sim.time_step());
  auto add = [&](std::string name, std::string unit, std::string description) {
    m.extra_channels.push_back({std::move(name), std::move(unit), std::move(description)});
  };
  for (const JointChannel& ch : kCommandChannels) {
    for (const std::string& j : model.joint_names) add(ch.prefix + j, ch.unit, ch.description);
  }
  for (const JointChannel& ch : kActuatorChannels) {
    for (const std::string& j : model.joint_names) add(ch.prefix + j, ch.unit, ch.description);
  }
  add("bus/voltage", "V", "battery bus voltage the envelope used in this step");
  add("bus/power", "W", "bus power drawn (negative: regeneration)");
  for (const std::string& j : model.joint_names) add("sensor/q/" + j, "rad", "encoder angle as the controller saw it");
  for (const std::string& j : model.joint_names) add("sensor/qd/" + j, "rad/s", "encoder rate as the controller saw it");
  for (const auto& ch : kImuChannels) add(ch[0], ch[1], ch[2]);
  for (int c : model.foot_contacts()) add("sensor/contact/" + model.contacts[c].name, "", "contact switch (0/1)");
  add("sim/max_penetration", "m", "deepest contact point penetration at the start of the step");
  add("sim/solver_iterations", "", "projected Gauss-Seidel sweeps");
  add("sim/active_contacts", "", "contact points in the solver");
  return m;
}

}  // namespace

SimLogWriter::SimLogWriter(const std::filesystem::path& csv_path, const Simulator& sim, const std::string& producer,
                           const std::map<std::string, std::string>& notes)
    : contact_points_(sim.contact_points()), data_(sim.model()) {
  ChannelSet channels;
  channels.v = channels.vdot = channels.tau = true;
  channels.contact_active = channels.contact_p_W = channels.contact_f_W = true;
  // The CoM and momentum the landing is judged by, beside the plan's own (the report plots both).
  channels.com_p_W = channels.com_v_W = channels.h_G = true;
  channels.extra = true;
  TrajectoryMetadata metadata = log_metadata(sim, producer, notes);
  const Model& model = sim.model();
  const int nc = static_cast<int>(contact_points_.size());
  sample_.q.resize(model.nq);
  sample_.v.resize(model.nv);
  sample_.vdot.resize(model.nv);
  sample_.tau.resize(model.n_joints);
  sample_.contact_active.resize(nc);
  sample_.contact_p_W.resize(3 * nc);
  sample_.contact_f_W.resize(3 * nc);
  sample_.com_p_W.resize(3);
  sample_.com_v_W.resize(3);
  sample_.h_G.resize(6);
  sample_.extra.resize(static_cast<int>(metadata.extra_channels.size()));
  writer_ = std::make_unique<TrajectoryLogWriter>(csv_path, std::move(metadata), channels);
}

SimLogWriter::~SimLogWriter() = default;

void SimLogWriter::append(const Simulator& sim, std::span<const JointCommand> commands,
                          const SensorReadings& readings) {
  const Model& model = sim.model();
  const StepReport& r = sim.report();
  const int n = model.n_joints;
  sample_.time = sim.time();
  sample_.phase = 0;
  sample_.q = sim.q();
  sample_.v = sim.v();
  sample_.vdot = r.vdot;
  sample_.tau = r.tau_actuator;
  centroidal_dynamics(model, data_, sim.q(), sim.v());
  sample_.com_p_W = data_.com;
  sample_.h_G = data_.h_G;
  sample_.com_v_W = data_.h_G.tail<3>() / model.total_mass();
  for (std::size_t k = 0; k < contact_points_.size(); ++k) {
    const int c = contact_points_[k];
    sample_.contact_active[k] = r.contact_normal_force_N[c] > 0 ? 1 : 0;
    sample_.contact_p_W.segment<3>(3 * k) = r.contact_p_W[c];
    sample_.contact_f_W.segment<3>(3 * k) = r.contact_f_W[c];
  }
  int i = 0;
  for (int j = 0; j < n; ++j) sample_.extra[i++] = commands[j].tau_ff;
  for (int j = 0; j < n; ++j) sample_.extra[i++] = commands[j].q_des;
  for (int j = 0; j < n; ++j) sample_.extra[i++] = commands[j].qd_des;
  for (int j = 0; j < n; ++j) sample_.extra[i++] = commands[j].kp;
  for (int j = 0; j < n; ++j) sample_.extra[i++] = commands[j].kd;
  for (const VecXd* channel : {&r.tau_request, &r.tau_min, &r.tau_max, &r.tau_motor, &r.tau_friction, &r.tau_stop}) {
    for (int j = 0; j < n; ++j) sample_.extra[i++] = (*channel)[j];
  }
  sample_.extra[i++] = r.bus_voltage_V;
  sample_.extra[i++] = r.bus_power_W;
  for (int j = 0; j < n; ++j) sample_.extra[i++] = readings.q_joint[j];
  for (int j = 0; j < n; ++j) sample_.extra[i++] = readings.qd_joint[j];
  for (int k = 0; k < 4; ++k) sample_.extra[i++] = readings.imu.quat_WB[k];
  for (int k = 0; k < 3; ++k) sample_.extra[i++] = readings.imu.omega_B[k];
  for (int k = 0; k < 3; ++k) sample_.extra[i++] = readings.imu.accel_B[k];
  for (bool closed : readings.foot_contact) sample_.extra[i++] = closed ? 1.0 : 0.0;
  sample_.extra[i++] = r.max_penetration_m;
  sample_.extra[i++] = r.solver.iterations;
  sample_.extra[i++] = r.active_contacts;
  AAKD_DEMAND(i == sample_.extra.size(), "sim log: extra channel count mismatch");
  writer_->append(sample_);
}

void SimLogWriter::finish(const std::map<std::string, std::string>& notes) { writer_->finish(notes); }

}  // namespace aakd
