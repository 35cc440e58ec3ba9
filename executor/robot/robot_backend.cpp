#include "executor/robot/robot_backend.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <ostream>
#include <system_error>

#include "executor/can/slcan.hpp"
#include "executor/can/socketcan.hpp"
#include "executor/can/virtual_bus.hpp"
#include "models/error.hpp"
#include "trajectories/trajectory_io.hpp"

namespace aakd {

namespace {

/// Per-joint extra log channels, in this order.
constexpr int kExtraPerJoint = 7;
/// Global extra log channels after the per-joint ones, in this order.
enum GlobalChannel : int { kLoopLatency = 0, kLoopMissed, kBusVoltage, kGarbage, kResent, kLimitFlags, kImuAge,
                           kGlobalChannels };
/// Staleness allowance on top of max_missed_ticks periods (fraction of a period), so that a sample exactly
/// max_missed_ticks periods old is not stale through rounding.
constexpr double kStaleSlackPeriods = 0.5;
/// Voltage the dry run's ideal motors report (V; inside every plausible range, below the Katz byte's 40 V top).
constexpr double kDryRunVoltage_V = 39;

std::vector<ExtraChannel> extra_channels(const Model& model) {
  std::vector<ExtraChannel> extra;
  for (const std::string& j : model.joint_names) {
    extra.push_back({"cmd/tau_ff/" + j, "N*m", "feed-forward torque sent (joint side, after the limits)"});
    extra.push_back({"cmd/q_des/" + j, "rad", "position target sent (joint side, after the limits)"});
    extra.push_back({"cmd/qd_des/" + j, "rad/s", "velocity target sent (joint side)"});
    extra.push_back({"cmd/kp/" + j, "N*m/rad", "position gain sent (joint side)"});
    extra.push_back({"cmd/kd/" + j, "N*m*s/rad", "velocity gain sent (joint side)"});
    extra.push_back({"reply/age/" + j, "s", "time since this motor's last reply (the reply's timestamp = t - age)"});
    extra.push_back({"reply/missed/" + j, "", "ticks in a row without a reply from this motor"});
  }
  extra.push_back({"loop/latency", "s", "wake-up latency of this tick after its deadline"});
  extra.push_back({"loop/missed_periods", "", "deadlines skipped before this tick (overrun)"});
  extra.push_back({"bus/voltage", "V", "median bus voltage the motors report"});
  extra.push_back({"can/garbage", "", "frames counted as garbage so far"});
  extra.push_back({"can/resent", "", "commands resent so far"});
  extra.push_back({"safety/limit_flags", "", "LimitFlag bits of the limits applied in this tick"});
  extra.push_back({"imu/age", "s", "time since the last complete IMU sample"});
  return extra;
}

/// Ticks a run can take at most: pre-flight, ramp, the run (10 s when it has no fixed duration), damping,
/// motor-off, and one more second.
int max_run_ticks(const RobotConfig& config, const RobotRunOptions& options) {
  const SafetySettings& s = config.safety;
  constexpr double kOpenEndedRun_s = 10;
  const double seconds = s.preflight_timeout_s + s.ramp_duration_s +
                         (options.duration_s > 0 ? options.duration_s : kOpenEndedRun_s) + s.damping_duration_s + 1;
  return static_cast<int>(std::ceil(seconds / config.control_period_s)) + s.motor_off_repeats;
}

std::string hex_bytes(const CanFrame& f) {
  std::string s;
  for (int i = 0; i < f.dlc; ++i) s += fmt::format("{}{:02X}", i ? " " : "", f.data[i]);
  return s;
}

}  // namespace

RobotBackend::RobotBackend(const RobotConfig& config, const Model& model, CanBusGroup& buses, Controller& controller,
                           const RobotRunOptions& options)
    : config_(config), model_(model), buses_(buses), controller_(controller), options_(options),
      supervisor_(config.safety),
      watchdog_([&] {
        std::vector<std::string> names;
        for (const JointMotor& m : config.motors) names.push_back(m.joint);
        return names;
      }(), config.safety.max_missed_ticks, config.safety.max_consecutive_overruns),
      imu_(config.imu.base_id), n_(model.n_joints) {
  AAKD_DEMAND(static_cast<int>(config.motors.size()) == n_, "robot backend: config and model disagree on joints");
  AAKD_DEMAND(buses.size() == config.buses.size(), "robot backend: one transport per configured bus");
  if (options.start_pose.size() != n_)
    throw InputError(fmt::format("robot run: start pose has {} joint angles, the model has {} joints",
                                 options.start_pose.size(), n_));
  motor_by_id_.assign(config.buses.size(), std::vector<int>(CanFrame::kMaxStandardId + 1, -1));
  for (const JointMotor& m : config.motors) motor_by_id_[m.bus][m.motor_id] = m.joint_index;
  readings_.q_joint = Eigen::VectorXd::Zero(n_);
  readings_.qd_joint = Eigen::VectorXd::Zero(n_);
  readings_.foot_contact.assign(model.foot_contacts().size(), false);
  tau_joint_ = Eigen::VectorXd::Zero(n_);
  voltage_.assign(n_, std::nullopt);
  replied_.assign(n_, false);
  ever_replied_.assign(n_, false);
  last_reply_s_.assign(n_, 0.0);
  sent_.assign(n_, false);
  frames_.resize(n_);
  commands_.resize(n_);
  controller_commands_.resize(n_);
  ramp_from_ = Eigen::VectorXd::Zero(n_);
  voltage_scratch_.reserve(n_);

  if (!options.log_path.empty()) {
    TrajectoryMetadata meta = metadata_for(model, TrajectoryKind::Log);
    meta.phase_names.assign(std::begin(kSafetyStateNames), std::end(kSafetyStateNames));
    meta.extra_channels = extra_channels(model);
    meta.producer = options.producer;
    meta.notes = options.notes;
    meta.notes["controller"] = controller.name();
    meta.notes["robot_config"] = config.file.string();
    meta.notes["base_position"] = "not measured on the robot: logged as 0 (orientation and rate from the IMU)";
    ChannelSet channels;
    channels.v = true;
    channels.tau = true;
    channels.contact_active = config.contacts.present;
    channels.extra = true;
    log_ = std::make_unique<TrajectoryLogWriter>(options.log_path, std::move(meta), channels);
    log_sample_.q = Eigen::VectorXd::Zero(model.nq);
    log_sample_.v = Eigen::VectorXd::Zero(model.nv);
    log_sample_.tau = Eigen::VectorXd::Zero(n_);
    if (config.contacts.present)
      log_sample_.contact_active = Eigen::VectorXi::Zero(static_cast<Eigen::Index>(model.foot_contacts().size()));
    log_sample_.extra = Eigen::VectorXd::Zero(kExtraPerJoint * n_ + kGlobalChannels);
  }
}

RobotBackend::~RobotBackend() = default;

void RobotBackend::begin(double now_s) {
  begin_s_ = now_s;
  supervisor_.begin(0);
  first_tick_ = true;
}

void RobotBackend::tick(double now_s, int missed_periods, std::optional<StopReason> external_stop,
                        double wake_latency_s) {
  const double t = now_s - begin_s_;
  if (!first_tick_) close_tick(missed_periods > 0, t);
  first_tick_ = false;
  if (external_stop) supervisor_.stop(*external_stop, std::string(to_string(*external_stop)) + " requested", t);
  decide(t);
  log_tick(t, wake_latency_s, missed_periods);
  ++ticks_;
}

void RobotBackend::close_tick(bool overrun, double t) {
  const SafetyState state = supervisor_.state();
  if (state != SafetyState::kRamp && state != SafetyState::kRunning) return;
  const double period = config_.control_period_s;
  if (auto trip = watchdog_.end_tick(replied_, overrun)) {
    supervisor_.stop(trip->reason, trip->detail, t);
    return;
  }
  const double stale_after = (config_.safety.max_missed_ticks + kStaleSlackPeriods) * period;
  if (config_.imu.present && t - last_imu_s_ > stale_after) {
    supervisor_.stop(StopReason::kStaleData, fmt::format("no IMU sample for {:.1f} ms", 1e3 * (t - last_imu_s_)), t);
    return;
  }
  if (config_.contacts.present && t - last_contacts_s_ > stale_after) {
    supervisor_.stop(StopReason::kStaleData,
                     fmt::format("no contact-switch frame for {:.1f} ms", 1e3 * (t - last_contacts_s_)), t);
    return;
  }
  if (auto problem = check_measured_state(config_, readings_.q_joint, readings_.qd_joint))
    supervisor_.stop(StopReason::kLimitExceeded, *problem, t);
}

void RobotBackend::decide(double t) {
  readings_.time_s = t;
  std::vector<double>& volts = voltage_scratch_;
  volts.clear();
  for (const auto& v : voltage_)
    if (v) volts.push_back(*v);
  if (!volts.empty()) {
    std::nth_element(volts.begin(), volts.begin() + volts.size() / 2, volts.end());
    readings_.bus_voltage_V = volts[volts.size() / 2];
  }
  const SafetySettings& s = config_.safety;

  if (supervisor_.state() == SafetyState::kPreflight && ticks_ > 0) {
    const bool all_in = std::all_of(ever_replied_.begin(), ever_replied_.end(), [](bool b) { return b; });
    if (all_in || supervisor_.time_in_state(t) >= s.preflight_timeout_s) {
      std::vector<PreflightReading> pre(n_);
      for (int j = 0; j < n_; ++j) pre[j] = {ever_replied_[j], readings_.q_joint[j], voltage_[j]};
      preflight_problems_ = preflight_problems(config_, pre, options_.start_pose);
      if (preflight_problems_.empty()) {
        supervisor_.preflight_passed(t);
        ramp_from_ = readings_.q_joint;
      } else {
        std::string detail;
        for (const std::string& p : preflight_problems_) detail += (detail.empty() ? "" : "; ") + p;
        supervisor_.stop(StopReason::kPreflightFailed, detail, t);
      }
    }
  }
  supervisor_.advance(t);

  if (supervisor_.state() == SafetyState::kRunning) {
    if (!started_controller_) {
      controller_.start(readings_);
      started_controller_ = true;
      running_since_s_ = t;
    }
    controller_.update(readings_, controller_commands_);
    running_time_s_ = t - running_since_s_;
    const bool finished = options_.stop_when_finished && controller_.finished();
    const bool elapsed = options_.duration_s > 0 && running_time_s_ >= options_.duration_s;
    if (finished || elapsed)
      supervisor_.stop(StopReason::kCompleted, finished ? "controller finished" : "duration elapsed", t);
  }

  tick_limit_flags_ = 0;
  switch (supervisor_.state()) {
    case SafetyState::kPreflight:
      if (ticks_ == 0) {
        send_special(SpecialCommand::kEnterMotorMode);
        return;
      }
      // Zero torque while waiting: keeps every driver's CAN timeout fed and its replies coming.
      for (int j = 0; j < n_; ++j) commands_[j] = JointCommand{0, readings_.q_joint[j], 0, 0, 0};
      break;
    case SafetyState::kRamp:
      for (int j = 0; j < n_; ++j)
        commands_[j] = ramp_command(ramp_from_[j], options_.start_pose[j], supervisor_.time_in_state(t), s);
      break;
    case SafetyState::kRunning: commands_ = controller_commands_; break;
    case SafetyState::kDamping:
      for (int j = 0; j < n_; ++j) {
        commands_[j] = damping_command(s);
        commands_[j].q_des = readings_.q_joint[j];  // unused at kp = 0; the measured angle keeps the limits quiet
      }
      break;
    case SafetyState::kMotorOff:
      send_special(SpecialCommand::kExitMotorMode);
      supervisor_.motor_off_sent();
      return;
    case SafetyState::kDone:
      std::fill(sent_.begin(), sent_.end(), false);
      replies_pending_ = 0;
      return;
  }
  for (int j = 0; j < n_; ++j) {
    const std::uint32_t flags = limit_command(commands_[j], config_.limits[j], readings_.q_joint[j],
                                              readings_.qd_joint[j]);
    if (flags != kLimitNone) {
      ++limited_count_;
      tick_limit_flags_ |= flags;
    }
    const JointMotor& m = config_.motors[j];
    frames_[j] = encode_command(to_motor_command(m, commands_[j]), m.protocol.ranges, m.motor_id).frame;
  }
  send_commands();
}

void RobotBackend::send_commands() {
  replies_pending_ = 0;
  resent_ = false;
  for (int j = 0; j < n_; ++j) {
    replied_[j] = false;
    sent_[j] = true;
    ++replies_pending_;
    try {
      buses_.bus(config_.motors[j].bus).send(frames_[j]);  // a refused frame shows up as a missing reply
    } catch (const std::system_error&) {
      // A failed adapter: the motors behind it stop replying and the watchdog stops the run; nothing else to do.
    }
  }
}

void RobotBackend::send_special(SpecialCommand command) {
  for (int j = 0; j < n_; ++j) frames_[j] = make_special_frame(command, config_.motors[j].motor_id);
  send_commands();
}

void RobotBackend::resend_missing() {
  if (resent_) return;
  resent_ = true;
  for (int j = 0; j < n_; ++j) {
    if (!sent_[j] || replied_[j]) continue;
    ++resent_count_;
    try {
      buses_.bus(config_.motors[j].bus).send(frames_[j]);
    } catch (const std::system_error&) {
    }
  }
}

void RobotBackend::on_frame(std::size_t bus, const CanFrame& frame, double now_s) {
  const double t = now_s - begin_s_;
  if (config_.imu.present && bus == config_.imu.bus && imu_.is_imu_frame(frame)) {
    if (auto sample = imu_.on_frame(frame, t)) {
      const Eigen::Quaterniond& q = sample->q_WB;
      readings_.imu.quat_WB = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
      readings_.imu.omega_B = sample->omega_B;
      readings_.imu.accel_B = sample->a_B;
      last_imu_s_ = t;
    }
    return;
  }
  if (config_.contacts.present && bus == config_.contacts.bus && frame.id == config_.contacts.id) {
    if (decode_contact_switch_frame(frame, readings_.foot_contact)) last_contacts_s_ = t;
    else ++garbage_;
    return;
  }
  const int j = (!frame.extended && !frame.remote && frame.dlc >= 1) ? motor_by_id_[bus][frame.data[0]] : -1;
  const std::optional<MotorReply> reply = j >= 0 ? decode_reply(frame, config_.motors[j].protocol) : std::nullopt;
  if (!reply) {
    ++garbage_;
    return;
  }
  const JointMotor& m = config_.motors[j];
  readings_.q_joint[j] = joint_position(m, reply->position_rad);
  readings_.qd_joint[j] = joint_velocity(m, reply->velocity_radps);
  tau_joint_[j] = joint_torque(m, reply->effort);
  voltage_[j] = reply->voltage_V;
  ever_replied_[j] = true;
  last_reply_s_[j] = t;
  if (sent_[j] && !replied_[j]) {
    replied_[j] = true;
    --replies_pending_;
  }
}

std::uint64_t RobotBackend::transport_garbage() const {
  std::uint64_t g = 0;
  for (std::size_t b = 0; b < buses_.size(); ++b) g += buses_.bus(b).statistics().garbage;
  return g;
}

void RobotBackend::log_tick(double t, double wake_latency_s, int missed_periods) {
  if (!log_) return;
  static_assert(kExtraPerJoint == 7, "extra_channels() writes seven channels per joint");
  TrajectorySample& s = log_sample_;  // sized once in the constructor: no allocation per tick
  s.time = t;
  s.phase = static_cast<int>(supervisor_.state());
  s.q.segment<4>(3) = readings_.imu.quat_WB;
  s.q.tail(n_) = readings_.q_joint;
  s.v.head<3>() = readings_.imu.omega_B;
  s.v.tail(n_) = readings_.qd_joint;
  s.tau = tau_joint_;
  for (std::size_t i = 0; i < readings_.foot_contact.size() && config_.contacts.present; ++i)
    s.contact_active[static_cast<Eigen::Index>(i)] = readings_.foot_contact[i] ? 1 : 0;
  // Ticks that sent special frames (enter / exit motor mode) or nothing log zero commands.
  const SafetyState state = supervisor_.state();
  const bool sent_command = state != SafetyState::kMotorOff && state != SafetyState::kDone &&
                            !(state == SafetyState::kPreflight && ticks_ == 0);
  for (int j = 0; j < n_; ++j) {
    const JointCommand& c = commands_[j];
    double* e = s.extra.data() + kExtraPerJoint * j;
    e[0] = sent_command ? c.tau_ff : 0;
    e[1] = sent_command ? c.q_des : 0;
    e[2] = sent_command ? c.qd_des : 0;
    e[3] = sent_command ? c.kp : 0;
    e[4] = sent_command ? c.kd : 0;
    e[5] = t - last_reply_s_[j];
    e[6] = watchdog_.missed_in_a_row(j);
  }
  double* g = s.extra.data() + kExtraPerJoint * n_;
  g[kLoopLatency] = wake_latency_s;
  g[kLoopMissed] = missed_periods;
  g[kBusVoltage] = readings_.bus_voltage_V;
  g[kGarbage] = static_cast<double>(garbage_ + transport_garbage());
  g[kResent] = static_cast<double>(resent_count_);
  g[kLimitFlags] = tick_limit_flags_;
  g[kImuAge] = t - last_imu_s_;
  log_->append(s);
}

RobotRunResult RobotBackend::finish() {
  RobotRunResult r;
  r.reason = supervisor_.reason();
  r.detail = supervisor_.detail();
  r.preflight_problems = preflight_problems_;
  r.final_state = supervisor_.state();
  r.stop_time_s = supervisor_.stop_time();
  r.running_time_s = running_time_s_;
  r.ticks = ticks_;
  r.garbage_frames = garbage_ + transport_garbage();
  r.missed_replies = watchdog_.missed_total();
  r.resent_commands = resent_count_;
  r.limited_commands = limited_count_;
  if (log_) {
    r.log_samples = log_->samples_written();
    log_->finish({{"end", std::string(to_string(r.reason))},
                  {"end_detail", r.detail},
                  {"final_state", std::string(to_string(r.final_state))},
                  {"stop_time_s", fmt::format("{:.4f}", r.stop_time_s)},
                  {"garbage_frames", std::to_string(r.garbage_frames)},
                  {"missed_replies", std::to_string(r.missed_replies)},
                  {"resent_commands", std::to_string(r.resent_commands)}});
    log_.reset();
  }
  return r;
}

// ---- drivers ----

CanBusGroup open_robot_buses(const RobotConfig& config) {
  CanBusGroup group;
  for (const BusConfig& bus : config.buses) {
    try {
      if (bus.interface == BusInterface::kSlcan) {
        SlcanHostOptions o;
        o.bitrate = bus.bitrate;
        group.add(SlcanHost::open(bus.device, o));
      } else {
        group.add(SocketCanTransport::open(bus.device));
      }
    } catch (const InputError& e) {
      throw InputError(config.file.string() + ": buses." + bus.name + ": " + e.what());
    }
  }
  return group;
}

RobotRunResult run_on_robot(const RobotConfig& config, const Model& model, CanBusGroup& buses, Controller& controller,
                            const RobotRunOptions& options) {
  const double period = config.control_period_s;
  const SafetySettings& s = config.safety;
  // Room for a whole run's timing samples, so that the loop does not allocate for them.
  TickStatistics stats(static_cast<std::size_t>(max_run_ticks(config, options)));
  std::optional<StopSignals> signals;
  if (options.handle_signals) signals.emplace();
  RobotBackend backend(config, model, buses, controller, options);
  const RealtimeStatus realtime = apply_realtime_settings(config.realtime);

  const double start = monotonic_now_s();
  PeriodicDeadlines deadlines(start, period);
  backend.begin(start);
  while (!backend.done()) {
    const PeriodicDeadlines::Wake wake = deadlines.wait_next();
    const double work_start = monotonic_now_s();
    while (auto r = buses.receive_any(std::chrono::microseconds::zero()))
      backend.on_frame(r->bus, r->frame, monotonic_now_s());
    std::optional<StopReason> external;
    if (signals && signals->requested()) external = StopReason::kSignal;
    else if (options.estop && options.estop()) external = StopReason::kEStop;
    backend.tick(work_start, wake.missed_periods, external, wake.latency_s);
    // Reply window: up to the next deadline; a resend at resend_fraction of the period.
    const double resend_at = wake.deadline_s + s.resend_fraction * period;
    const double window_end = deadlines.next_deadline_s();
    bool resent = s.resend_fraction <= 0;
    double now = monotonic_now_s();
    while (!backend.replies_complete() && now < window_end) {
      const double until = resent ? window_end : std::min(resend_at, window_end);
      const auto timeout = std::chrono::microseconds(static_cast<long long>(std::max(0.0, until - now) * 1e6));
      if (auto r = buses.receive_any(timeout)) backend.on_frame(r->bus, r->frame, monotonic_now_s());
      now = monotonic_now_s();
      if (!resent && now >= resend_at && !backend.replies_complete()) {
        backend.resend_missing();
        resent = true;
      }
      if (signals && signals->requested()) break;  // handled at the next tick, without waiting out the window
    }
    stats.add(wake.latency_s, monotonic_now_s() - work_start, wake.missed_periods);
  }
  RobotRunResult result = backend.finish();
  result.timing = stats.summary();
  result.realtime = realtime;
  return result;
}

RobotRunResult run_on_robot(const RobotConfig& config, const Model& model, Controller& controller,
                            const RobotRunOptions& options) {
  CanBusGroup buses = open_robot_buses(config);
  return run_on_robot(config, model, buses, controller, options);
}

RobotRunResult run_lockstep(RobotBackend& backend, CanBusGroup& host_buses, double period_s,
                            const std::function<void(double)>& serve, int max_ticks,
                            const std::function<std::optional<StopReason>(double)>& external_stop) {
  auto drain = [&](double t) {
    while (auto r = host_buses.receive_any(std::chrono::microseconds::zero())) backend.on_frame(r->bus, r->frame, t);
  };
  backend.begin(0);
  for (int k = 0; k < max_ticks && !backend.done(); ++k) {
    const double t = k * period_s;
    serve(t);
    drain(t);
    backend.tick(t, 0, external_stop ? external_stop(t) : std::nullopt);
    serve(t);
    drain(t);
    if (!backend.replies_complete()) {
      backend.resend_missing();
      serve(t);
      drain(t);
    }
  }
  return backend.finish();
}

RobotRunResult dry_run_on_robot(const RobotConfig& config, const Model& model, Controller& controller,
                                const RobotRunOptions& options, std::ostream& out, int print_every) {
  // Ideal motors on virtual buses: each reply reports the last commanded position and velocity.
  CanBusGroup host;
  std::vector<std::unique_ptr<VirtualBusEndpoint>> motors;
  std::vector<VirtualBus> buses;
  for (const BusConfig& b : config.buses) {
    buses.emplace_back("dry-run:" + b.name);
    host.add(buses.back().connect("host"));
    motors.push_back(buses.back().connect("motors"));
  }
  std::vector<double> p_motor(config.motors.size()), v_motor(config.motors.size(), 0.0);
  for (std::size_t j = 0; j < config.motors.size(); ++j)
    p_motor[j] = motor_position(config.motors[j], options.start_pose[static_cast<Eigen::Index>(j)]);
  RobotBackend backend(config, model, host, controller, options);
  int tick = -1;
  std::string last_state;
  double last_t = -1;
  auto serve = [&](double t) {
    const bool new_tick = t != last_t;
    if (new_tick) ++tick;
    last_t = t;
    const std::string state(to_string(backend.state()));
    const bool print = tick % std::max(print_every, 1) == 0 || state != last_state;
    last_state = state;
    if (new_tick && config.imu.present) {  // a level robot at rest
      ImuSample level;
      level.a_B = Eigen::Vector3d(0, 0, -model.gravity.z());
      for (const CanFrame& f : encode_imu_frames(level, static_cast<std::uint8_t>(tick), config.imu.base_id))
        motors[config.imu.bus]->send(f);
    }
    if (new_tick && config.contacts.present)  // every foot on the ground
      motors[config.contacts.bus]->send(contact_switch_frame(std::vector<bool>(model.foot_contacts().size(), true),
                                                             config.contacts.id));
    for (std::size_t b = 0; b < motors.size(); ++b) {
      while (auto f = motors[b]->receive(std::chrono::microseconds::zero())) {
        int j = -1;
        for (std::size_t k = 0; k < config.motors.size(); ++k)
          if (config.motors[k].bus == b && config.motors[k].motor_id == f->id) j = static_cast<int>(k);
        if (j < 0) continue;
        const JointMotor& m = config.motors[j];
        std::string meaning;
        if (auto special = special_command_of(*f)) {
          meaning = *special == SpecialCommand::kEnterMotorMode ? "enter motor mode"
                    : *special == SpecialCommand::kExitMotorMode ? "exit motor mode" : "set zero";
        } else if (auto c = decode_command(*f, m.protocol.ranges)) {
          const JointCommand jc = to_joint_command(m, *c);
          meaning = fmt::format("q_des {:+.4f} rad, qd_des {:+.3f} rad/s, kp {:.2f}, kd {:.3f}, tau_ff {:+.3f} N*m",
                                jc.q_des, jc.qd_des, jc.kp, jc.kd, jc.tau_ff);
          p_motor[j] = c->position_rad;
          v_motor[j] = c->velocity_radps;
        }
        if (print)
          out << fmt::format("t={:.3f} {:<9} {} id {:3d} [{}] {}  {}: {}\n", t, state, config.buses[b].name, f->id,
                             f->dlc, hex_bytes(*f), m.joint, meaning);
        MotorReply reply;
        reply.motor_id = static_cast<std::uint8_t>(m.motor_id);
        reply.position_rad = p_motor[j];
        reply.velocity_radps = v_motor[j];
        reply.voltage_V = kDryRunVoltage_V;
        motors[b]->send(encode_reply(reply, m.protocol));
      }
    }
  };
  return run_lockstep(backend, host, config.control_period_s, serve, max_run_ticks(config, options), {});
}

}  // namespace aakd
