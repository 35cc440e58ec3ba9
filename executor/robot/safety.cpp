#include "executor/robot/safety.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "models/error.hpp"

namespace aakd {

std::string_view to_string(SafetyState state) { return kSafetyStateNames[static_cast<int>(state)]; }

std::string_view to_string(StopReason reason) {
  switch (reason) {
    case StopReason::kNone: return "none";
    case StopReason::kCompleted: return "completed";
    case StopReason::kPreflightFailed: return "pre-flight failed";
    case StopReason::kMissedReplies: return "missed replies";
    case StopReason::kStaleData: return "stale data";
    case StopReason::kOverruns: return "loop overruns";
    case StopReason::kLimitExceeded: return "limit exceeded";
    case StopReason::kSignal: return "signal";
    case StopReason::kEStop: return "e-stop";
  }
  return "unknown";
}

namespace {

/// Clamps x into [lo, hi]; sets `flag` in `flags` when it moved.
void clamp_into(double& x, double lo, double hi, std::uint32_t flag, std::uint32_t& flags) {
  const double c = std::clamp(x, lo, hi);
  if (c != x) flags |= flag;
  x = c;
}

/// Replaces a non-finite field by `safe`.
bool replace_non_finite(double& x, double safe) {
  if (std::isfinite(x)) return false;
  x = safe;
  return true;
}

}  // namespace

std::uint32_t limit_command(JointCommand& c, const JointSafetyLimits& l, double q, double qd) {
  std::uint32_t flags = kLimitNone;
  if (!std::isfinite(c.q_des)) {  // no target: switch the position term off rather than pull towards a guess
    c.q_des = 0.5 * (l.lower_rad + l.upper_rad);
    c.kp = 0;
    flags |= kLimitNonFinite;
  }
  if (replace_non_finite(c.qd_des, 0) | replace_non_finite(c.kp, 0) | replace_non_finite(c.kd, 0) |
      replace_non_finite(c.tau_ff, 0))
    flags |= kLimitNonFinite;
  clamp_into(c.q_des, l.lower_rad, l.upper_rad, kLimitPosition, flags);
  clamp_into(c.qd_des, -l.velocity_radps, l.velocity_radps, kLimitVelocity, flags);
  clamp_into(c.tau_ff, -l.feedforward_Nm, l.feedforward_Nm, kLimitTorque, flags);
  clamp_into(c.kp, 0, l.kp_max, kLimitGain, flags);
  clamp_into(c.kd, 0, l.kd_max, kLimitGain, flags);
  const double pd = c.kp * (c.q_des - q) + c.kd * (c.qd_des - qd);
  const double tau = std::clamp(pd + c.tau_ff, -l.torque_Nm, l.torque_Nm);
  if (tau != pd + c.tau_ff) {
    flags |= kLimitTorque;
    c.tau_ff = tau - pd;
    if (std::abs(c.tau_ff) > l.feedforward_Nm) {
      // τ_ff cannot cancel the excess: the PD term alone is beyond tau ± feedforward, so this scale is in [0, 1).
      c.tau_ff = std::clamp(c.tau_ff, -l.feedforward_Nm, l.feedforward_Nm);
      const double scale = (tau - c.tau_ff) / pd;
      c.kp *= scale;
      c.kd *= scale;
      flags |= kLimitGain;
    }
  }
  return flags;
}

std::optional<std::string> check_measured_state(const RobotConfig& config, const Eigen::VectorXd& q,
                                                const Eigen::VectorXd& qd) {
  const SafetySettings& s = config.safety;
  const double widen = s.position_margin_rad + s.position_trip_margin_rad;
  for (std::size_t j = 0; j < config.motors.size(); ++j) {
    const JointSafetyLimits& l = config.limits[j];
    const auto i = static_cast<Eigen::Index>(j);
    if (!(q[i] >= l.lower_rad - widen && q[i] <= l.upper_rad + widen))
      return fmt::format("joint '{}' at {:.3f} rad, beyond its trip range [{:.3f}, {:.3f}]", config.motors[j].joint,
                         q[i], l.lower_rad - widen, l.upper_rad + widen);
    if (!(std::abs(qd[i]) <= s.over_speed_factor * l.velocity_radps))
      return fmt::format("joint '{}' at {:.2f} rad/s, above {:.2f} rad/s", config.motors[j].joint, qd[i],
                         s.over_speed_factor * l.velocity_radps);
  }
  return std::nullopt;
}

// ---- watchdog ----

Watchdog::Watchdog(const std::vector<std::string>& motor_names, int max_missed_ticks, int max_consecutive_overruns)
    : names_(motor_names), max_missed_(max_missed_ticks), max_overruns_(max_consecutive_overruns),
      missed_(motor_names.size(), 0) {
  AAKD_DEMAND(max_missed_ticks >= 1 && max_consecutive_overruns >= 1, "watchdog: thresholds must be >= 1");
}

std::optional<WatchdogTrip> Watchdog::end_tick(const std::vector<bool>& replied, bool overrun) {
  AAKD_DEMAND(replied.size() == missed_.size(), "watchdog: one reply flag per motor");
  std::optional<WatchdogTrip> trip;
  for (std::size_t i = 0; i < missed_.size(); ++i) {
    if (replied[i]) {
      missed_[i] = 0;
      continue;
    }
    ++missed_total_;
    if (++missed_[i] >= max_missed_ && !trip)
      trip = WatchdogTrip{StopReason::kMissedReplies, static_cast<int>(i),
                          fmt::format("motor of joint '{}' missed {} replies in a row", names_[i], missed_[i])};
  }
  overruns_in_a_row_ = overrun ? overruns_in_a_row_ + 1 : 0;
  if (!trip && overruns_in_a_row_ >= max_overruns_)
    trip = WatchdogTrip{StopReason::kOverruns, -1, fmt::format("{} loop overruns in a row", overruns_in_a_row_)};
  return trip;
}

// ---- pre-flight and ramp ----

std::vector<std::string> preflight_problems(const RobotConfig& config, std::span<const PreflightReading> readings,
                                            const Eigen::VectorXd& start_pose) {
  AAKD_DEMAND(readings.size() == config.motors.size() &&
                  start_pose.size() == static_cast<Eigen::Index>(readings.size()),
              "preflight: one reading and one start angle per joint");
  const SafetySettings& s = config.safety;
  std::vector<std::string> problems;
  std::vector<double> voltages;
  for (std::size_t j = 0; j < readings.size(); ++j) {
    const PreflightReading& r = readings[j];
    const JointMotor& m = config.motors[j];
    const std::string bus = config.buses[m.bus].name;
    if (!r.replied) {
      problems.push_back(fmt::format("joint '{}': no reply from motor {} on bus '{}'", m.joint, m.motor_id, bus));
      continue;
    }
    const JointSafetyLimits& l = config.limits[j];
    // The model's limits (the commanded range widened by the margin) plus the trip margin, as while running: a
    // joint resting on its stop reads a little beyond it (encoder quantum, calibration).
    const double widen = s.position_margin_rad + s.position_trip_margin_rad;
    const double lower = l.lower_rad - widen, upper = l.upper_rad + widen;
    if (!(r.q_joint >= lower && r.q_joint <= upper))
      problems.push_back(fmt::format("joint '{}': at {:.3f} rad, outside its limits [{:.3f}, {:.3f}] (check "
                                     "zero_offset_rad and direction)", m.joint, r.q_joint, lower, upper));
    const double distance = std::abs(r.q_joint - start_pose[static_cast<Eigen::Index>(j)]);
    if (!(distance <= s.start_pose_tolerance_rad))
      problems.push_back(fmt::format("joint '{}': at {:.3f} rad, {:.3f} rad from the plan's start {:.3f} rad "
                                     "(tolerance {:.3f})", m.joint, r.q_joint, distance,
                                     start_pose[static_cast<Eigen::Index>(j)], s.start_pose_tolerance_rad));
    if (r.bus_voltage) voltages.push_back(*r.bus_voltage);
  }
  if (!voltages.empty()) {
    std::nth_element(voltages.begin(), voltages.begin() + voltages.size() / 2, voltages.end());
    const double median = voltages[voltages.size() / 2];
    if (!(median >= s.min_bus_voltage_V && median <= s.max_bus_voltage_V))
      problems.push_back(fmt::format("bus voltage {:.1f} V (median of the motors' reports), expected {:.1f} … "
                                     "{:.1f} V", median, s.min_bus_voltage_V, s.max_bus_voltage_V));
  }
  return problems;
}

JointCommand ramp_command(double q_from, double q_to, double t_s, const SafetySettings& s) {
  const double u = std::clamp(t_s / s.ramp_duration_s, 0.0, 1.0);
  const double blend = u * u * (3 - 2 * u);  // smoothstep
  const double blend_rate = 6 * u * (1 - u) / s.ramp_duration_s;
  JointCommand c;
  c.q_des = q_from + blend * (q_to - q_from);
  c.qd_des = blend_rate * (q_to - q_from);
  c.kp = u * s.ramp_kp;
  c.kd = u * s.ramp_kd;
  return c;
}

JointCommand damping_command(const SafetySettings& s) {
  JointCommand c;
  c.kd = s.damping_kd_Nms;
  return c;
}

// ---- state machine ----

SafetySupervisor::SafetySupervisor(const SafetySettings& settings)
    : settings_(settings), stop_time_s_(std::numeric_limits<double>::quiet_NaN()) {}

void SafetySupervisor::enter(SafetyState state, double now_s) {
  state_ = state;
  state_since_s_ = now_s;
  motor_off_ticks_ = 0;
}

void SafetySupervisor::begin(double now_s) { enter(SafetyState::kPreflight, now_s); }

void SafetySupervisor::preflight_passed(double now_s) {
  if (state_ == SafetyState::kPreflight) enter(SafetyState::kRamp, now_s);
}

void SafetySupervisor::stop(StopReason reason, const std::string& detail, double now_s) {
  if (state_ != SafetyState::kPreflight && state_ != SafetyState::kRamp && state_ != SafetyState::kRunning) return;
  reason_ = reason;
  detail_ = detail;
  stop_time_s_ = now_s;
  enter(state_ == SafetyState::kPreflight ? SafetyState::kMotorOff : SafetyState::kDamping, now_s);
}

void SafetySupervisor::advance(double now_s) {
  switch (state_) {
    case SafetyState::kPreflight:
      if (time_in_state(now_s) > settings_.preflight_timeout_s)
        stop(StopReason::kPreflightFailed, "no pre-flight decision within the timeout", now_s);
      break;
    case SafetyState::kRamp:
      if (time_in_state(now_s) >= settings_.ramp_duration_s) enter(SafetyState::kRunning, now_s);
      break;
    case SafetyState::kRunning: break;
    case SafetyState::kDamping:
      if (time_in_state(now_s) >= settings_.damping_duration_s) enter(SafetyState::kMotorOff, now_s);
      break;
    case SafetyState::kMotorOff:
      if (motor_off_ticks_ >= settings_.motor_off_repeats) enter(SafetyState::kDone, now_s);
      break;
    case SafetyState::kDone: break;
  }
}

}  // namespace aakd
