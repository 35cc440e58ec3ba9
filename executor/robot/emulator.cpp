#include "executor/robot/emulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "executor/can/imu.hpp"
#include "executor/robot/rt_loop.hpp"
#include "executor/sim/sensors.hpp"
#include "executor/sim/simulator.hpp"
#include "models/error.hpp"

namespace aakd {

namespace {

/// The physics steps while the next step ends no later than the target time, within half a step.
constexpr double kStepSlack = 0.5;
/// serve_emulator waits at most this long for a frame before it looks at the physics and the stop flag (s).
constexpr double kMaxIdleWait_s = 1e-3;

}  // namespace

MotorBoardEmulator::MotorBoardEmulator(const RobotConfig& config, const Model& model, const ActuatorSet& actuators,
                                       EmulatorOptions options)
    : config_(config), model_(model), options_(std::move(options)),
      motors_(model.n_joints), sim_commands_(model.n_joints), rng_(options_.faults.seed) {
  if (options_.q0.size() != model.nq)
    throw InputError("emulator: initial configuration has " + std::to_string(options_.q0.size()) +
                     " entries, expected nq = " + std::to_string(model.nq));
  const Eigen::VectorXd v0 = options_.v0.size() == model.nv ? options_.v0 : Eigen::VectorXd::Zero(model.nv);
  sim_ = std::make_unique<Simulator>(model, actuators, options_.sim);
  sim_->reset(options_.q0, v0, 0);
  sensors_ = std::make_unique<SensorModel>(model, options_.sim.sensors, options_.sim.time_step_s,
                                           static_cast<unsigned>(options_.faults.seed));
  sensors_->record(*sim_);
  motor_by_id_.assign(config.buses.size(), std::vector<int>(CanFrame::kMaxStandardId + 1, -1));
  id_used_.assign(config.buses.size(), std::vector<bool>(CanFrame::kMaxStandardId + 1, false));
  for (const JointMotor& m : config.motors) {
    motor_by_id_[m.bus][m.motor_id] = m.joint_index;
    id_used_[m.bus][m.motor_id] = true;
    id_used_[m.bus][m.protocol.master_id] = true;
  }
  if (config.imu.present)
    for (std::uint32_t k = 0; k < 3; ++k) id_used_[config.imu.bus][config.imu.base_id + k] = true;
  if (config.contacts.present) id_used_[config.contacts.bus][config.contacts.id] = true;
  summary_.on_gantry = options_.gantry;
  if (!options_.faults.silent_joint.empty()) {
    silent_motor_ = model.joint_index(options_.faults.silent_joint);
    if (silent_motor_ < 0)
      throw InputError("emulator: silent joint '" + options_.faults.silent_joint + "' is not a joint of the model");
  }
}

MotorBoardEmulator::~MotorBoardEmulator() = default;

void MotorBoardEmulator::queue(std::size_t bus, const CanFrame& frame, double due_s) {
  // Stable insertion: frames due at the same time leave in the order they were queued.
  const auto at = std::upper_bound(queue_.begin(), queue_.end(), due_s,
                                   [](double t, const auto& entry) { return t < entry.first; });
  queue_.insert(at, {due_s, BusFrame{bus, frame}});
}

CanFrame MotorBoardEmulator::garbage_frame(std::size_t bus) {
  std::uniform_int_distribution<std::uint32_t> id(1, CanFrame::kMaxStandardId);
  std::uniform_int_distribution<int> dlc(0, CanFrame::kMaxDataLength);
  std::uniform_int_distribution<int> byte(0, 255);
  CanFrame f;
  do f.id = id(rng_);
  while (id_used_[bus][f.id]);  // a frame with a node's id would not be garbage but a (corrupt) message
  f.dlc = static_cast<std::uint8_t>(dlc(rng_));
  for (int i = 0; i < f.dlc; ++i) f.data[i] = static_cast<std::uint8_t>(byte(rng_));
  return f;
}

void MotorBoardEmulator::on_frame(std::size_t bus, const CanFrame& frame, double now_s) {
  ++summary_.frames_received;
  const int j = (bus < motor_by_id_.size() && !frame.extended && !frame.remote && frame.id <= CanFrame::kMaxStandardId)
                    ? motor_by_id_[bus][frame.id] : -1;
  if (j < 0) {
    ++summary_.ignored_frames;
    return;
  }
  const JointMotor& m = config_.motors[j];
  Motor& motor = motors_[j];
  if (auto special = special_command_of(frame)) {
    ++summary_.special_frames;
    if (*special == SpecialCommand::kEnterMotorMode) motor.motor_mode = true;
    if (*special == SpecialCommand::kExitMotorMode) motor.motor_mode = false;
    // kSetZero would store a new zero in the driver's flash (menu mode only); the emulator keeps its zero.
  } else if (auto command = decode_command(frame, m.protocol.ranges)) {
    ++summary_.commands;
    motor.command = to_joint_command(m, *command);
    motor.last_command_s = now_s;
    if (motor.motor_mode && motor.command.kp > 0) summary_.engaged = true;
  } else {
    ++summary_.ignored_frames;
    return;  // not a DLC-8 frame: the firmware ignores it
  }
  summary_.motors_in_motor_mode =
      static_cast<int>(std::count_if(motors_.begin(), motors_.end(), [](const Motor& x) { return x.motor_mode; }));
  update_release(now_s);
  if (summary_.on_gantry) {
    const double release_kp = kGantryReleaseFraction * config_.safety.ramp_kp;
    if (std::all_of(motors_.begin(), motors_.end(),
                    [&](const Motor& x) { return x.motor_mode && x.command.kp >= release_kp; })) {
      summary_.on_gantry = false;
      summary_.gantry_release_s = now_s;
      sim_offset_s_ = now_s - sim_->time();
    }
  }

  // The Katz firmware replies to every frame it takes, with its state at that moment.
  const EmulatorFaults& faults = options_.faults;
  if (j == silent_motor_ && now_s >= faults.silent_after_s) {
    ++summary_.replies_silenced;
    return;
  }
  std::uniform_real_distribution<double> u(0, 1);
  if (u(rng_) < faults.drop_rate) {
    ++summary_.replies_dropped;
    return;
  }
  const Eigen::Index qi = Model::q_index(j), vi = Model::v_index(j);
  const StepReport& report = sim_->report();
  MotorReply reply;
  reply.motor_id = static_cast<std::uint8_t>(m.motor_id);
  reply.position_rad = motor_position(m, sim_->q()[qi]);
  reply.velocity_radps = motor_velocity(m, sim_->v()[vi]);
  reply.effort = report.tau_motor.size() == model_.n_joints ? motor_torque(m, report.tau_motor[j]) : 0.0;
  reply.voltage_V = sim_->bus_voltage();
  queue(bus, encode_reply(reply, m.protocol), now_s + faults.reply_delay_s);
  ++summary_.replies_sent;
  if (u(rng_) < faults.garbage_rate) {
    queue(bus, garbage_frame(bus), now_s + faults.reply_delay_s);
    ++summary_.garbage_sent;
  }
}

void MotorBoardEmulator::update_release(double now_s) {
  if (!summary_.engaged || summary_.released) return;
  bool all_released = true;
  for (std::size_t j = 0; j < motors_.size(); ++j) {
    const Motor& x = motors_[j];
    // The codec truncates, so a commanded zero decodes up to one quantum away from it (τ_ff 0 → −0.009 N·m).
    const JointMotor& m = config_.motors[j];
    const double b2 = m.belt_ratio * m.belt_ratio;
    const bool no_stiffness = x.command.kp <= quantum(m.protocol.ranges.kp_Nm_per_rad, kGainBits) * b2;
    const bool no_torque =
        std::abs(x.command.tau_ff) <= quantum(m.protocol.ranges.torque_Nm, kTorqueBits) * m.belt_ratio;
    all_released = all_released && (!x.motor_mode || (no_stiffness && no_torque));
  }
  if (all_released) {
    summary_.released = true;
    summary_.released_at_s = now_s;
  }
}

void MotorBoardEmulator::queue_sensor_frames(double now_s) {
  SensorReadings readings;
  sensors_->read(readings);
  const double due = now_s + options_.faults.reply_delay_s;
  if (config_.imu.present) {
    ImuSample sample;
    const Eigen::Vector4d& q = readings.imu.quat_WB;
    sample.q_WB = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    sample.omega_B = readings.imu.omega_B;
    sample.a_B = readings.imu.accel_B;
    for (const CanFrame& f : encode_imu_frames(sample, imu_sequence_++, config_.imu.base_id))
      queue(config_.imu.bus, f, due);
  }
  if (config_.contacts.present)
    queue(config_.contacts.bus, contact_switch_frame(readings.foot_contact, config_.contacts.id), due);
}

JointCommand MotorBoardEmulator::driver_output(int j, const JointCommand& command) const {
  const JointMotor& m = config_.motors[static_cast<std::size_t>(j)];
  const double tau = driver_torque(command, sim_->q()[Model::q_index(j)], sim_->v()[Model::v_index(j)]);
  const ValueRange limit = m.protocol.ranges.torque_Nm;  // motor side
  JointCommand out;
  out.tau_ff = joint_torque(m, std::clamp(motor_torque(m, tau), limit.min, limit.max));
  return out;
}

void MotorBoardEmulator::advance_to(double t_s) {
  if (summary_.on_gantry) {  // held still: time passes, the sensors keep reporting the held state
    while (next_sensor_s_ <= t_s) {
      queue_sensor_frames(next_sensor_s_);
      next_sensor_s_ += options_.sensor_period_s;
    }
    summary_.time_s = t_s;
    return;
  }
  const double dt = sim_->time_step();
  while (sim_offset_s_ + sim_->time() + (1 - kStepSlack) * dt <= t_s) {
    const double now = sim_offset_s_ + sim_->time();
    for (std::size_t j = 0; j < motors_.size(); ++j) {
      const Motor& m = motors_[j];
      // Out of motor mode, or past the CAN timeout, the driver applies no torque.
      const bool active = m.motor_mode && now - m.last_command_s <= options_.can_timeout_s;
      sim_commands_[j] = active ? driver_output(static_cast<int>(j), m.command) : JointCommand{};
    }
    sim_->step(sim_commands_);
    sensors_->record(*sim_);
    if (!summary_.fell && !summary_.released) {
      const StepReport& r = sim_->report();
      for (int c : sim_->contact_points()) {
        if (model_.contacts[c].role == ContactRole::Collision && r.contact_normal_force_N[c] > 0) {
          summary_.fell = true;
          summary_.fall_contact = model_.contacts[c].name;
          summary_.fall_time_s = sim_offset_s_ + sim_->time();
          break;
        }
      }
    }
    const double after = sim_offset_s_ + sim_->time();
    if (after + kStepSlack * dt >= next_sensor_s_) {
      queue_sensor_frames(after);
      next_sensor_s_ += options_.sensor_period_s;
    }
  }
  summary_.time_s = sim_offset_s_ + sim_->time();
}

void MotorBoardEmulator::take_due(double now_s, std::vector<BusFrame>& out) {
  std::size_t k = 0;
  while (k < queue_.size() && queue_[k].first <= now_s) out.push_back(queue_[k++].second);
  queue_.erase(queue_.begin(), queue_.begin() + static_cast<std::ptrdiff_t>(k));
}

double MotorBoardEmulator::next_due_s() const {
  return queue_.empty() ? std::numeric_limits<double>::infinity() : queue_.front().first;
}

namespace {

void send_due(MotorBoardEmulator& emulator, CanBusGroup& buses, double t_s,
              std::vector<MotorBoardEmulator::BusFrame>& scratch) {
  scratch.clear();
  emulator.take_due(t_s, scratch);
  for (const auto& f : scratch) buses.bus(f.bus).send(f.frame);  // a refused frame is a lost frame
}

}  // namespace

void serve_emulator_once(MotorBoardEmulator& emulator, CanBusGroup& device_buses, double t_s) {
  std::vector<MotorBoardEmulator::BusFrame> scratch;
  emulator.advance_to(t_s);
  while (auto r = device_buses.receive_any(std::chrono::microseconds::zero()))
    emulator.on_frame(r->bus, r->frame, t_s);
  send_due(emulator, device_buses, t_s, scratch);
}

void serve_emulator(MotorBoardEmulator& emulator, CanBusGroup& device_buses, const std::function<bool()>& stop) {
  std::vector<MotorBoardEmulator::BusFrame> scratch;
  const double start = monotonic_now_s();
  const double dt = emulator.simulator().time_step();
  while (!stop()) {
    double t = monotonic_now_s() - start;
    // Frames first, then at most one physics step: the drivers answer within microseconds, the physics can wait.
    while (auto r = device_buses.receive_any(std::chrono::microseconds::zero())) emulator.on_frame(r->bus, r->frame, t);
    send_due(emulator, device_buses, t, scratch);
    emulator.advance_to(std::min(t, emulator.summary().time_s + dt));
    send_due(emulator, device_buses, t, scratch);
    const double next_step = t + dt;  // physics steps and sensor frames come at about this pace
    const double wait = std::clamp(std::min(next_step, emulator.next_due_s()) - t, 0.0, kMaxIdleWait_s);
    if (auto r = device_buses.receive_any(std::chrono::microseconds(static_cast<long long>(wait * 1e6)))) {
      t = monotonic_now_s() - start;
      emulator.on_frame(r->bus, r->frame, t);
      // Answer at once, then take whatever else is already there, before the physics runs again.
      while (auto more = device_buses.receive_any(std::chrono::microseconds::zero()))
        emulator.on_frame(more->bus, more->frame, t);
      send_due(emulator, device_buses, t, scratch);
    }
  }
}

}  // namespace aakd
