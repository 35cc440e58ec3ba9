#include "executor/landing/sim_execution.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "executor/sim/sensors.hpp"
#include "executor/sim/sim_log.hpp"
#include "executor/sim/simulator.hpp"

namespace aakd {

namespace {

/// Envelope limits below this (N·m) are treated as zero-width (the ratio would be meaningless).
constexpr double kMinLimit_Nm = 1e-6;
/// Relative slack of the torque criterion: a request moved exactly onto a limit can land a rounding error above it
/// (1 + 2e-16); a real excess is far larger.
constexpr double kTorqueRatioRounding = 1e-9;

}  // namespace

double nominal_standing_height(const Model& model, const LandingTarget& target, double ground_m) {
  VecXd q = neutral_configuration(model);
  q.segment<4>(3) = rotation_to_quaternion(rotation_of_roll_pitch_yaw(Vec3d(target.roll_rad, target.pitch_rad, 0)));
  q.tail(model.n_joints) = target.joints;
  Data<double> data(model);
  forward_kinematics(model, data, q);
  double lowest = std::numeric_limits<double>::infinity();
  for (int c : model.foot_contacts()) {
    lowest = std::min(lowest, point_position(data, model.contacts[c].body, model.contacts[c].p_B).z());
  }
  return ground_m - lowest;
}

ExecutionOutcome run_sim_execution(Simulator& sim, SensorModel& sensors, LandingController& controller,
                                   const LandingTarget& target, const LandingCriteria& criteria,
                                   double max_duration_s, SimLogWriter* log, const Push& push) {
  const Model& model = sim.model();
  const double dt = sim.time_step();
  const std::vector<int> points = model.foot_contacts();
  std::vector<JointCommand> commands(model.n_joints);
  SensorReadings readings;
  ExecutionOutcome out;
  out.peak_torque_ratio.assign(model.n_joints, 0.0);

  sensors.record(sim);
  sensors.read(readings);
  controller.start(readings);
  if (log) log->append(sim, commands, readings);
  const double start = sim.time();
  double next_control = start, end = start + max_duration_s;
  const double slack = 0.5 * dt;  // a period that is a multiple of dt is honoured exactly despite rounding
  std::vector<Vec3d> touchdown_p(points.size());
  std::vector<bool> touched(points.size(), false);
  // The push's force over a whole number of steps, so that its impulse is exact.
  const int push_steps = push.time_s < 0 ? 0 : std::max(1, static_cast<int>(std::lround(push.duration_s / dt)));
  int pushed_steps = 0;
  while (sim.time() + slack < end) {
    const bool pushing = pushed_steps < push_steps && sim.time() + slack >= push.time_s;
    if (pushing) sim.set_com_force_W(push.impulse_Ns_W / (push_steps * dt));
    if (sim.time() + slack >= next_control) {
      sensors.read(readings);
      controller.update(readings, commands);
      next_control += controller.period_s();
      if (!out.landed && controller.events().touchdown_s >= 0) {
        out.landed = true;
        out.touchdown_s = controller.events().touchdown_s;
        end = sim.time() + criteria.settle_s;  // judged settle_s after touchdown
      }
    }
    sim.step(commands);
    if (pushing && ++pushed_steps == push_steps) sim.set_com_force_W(Vec3d::Zero());
    sensors.record(sim);
    if (log) log->append(sim, commands, readings);
    const StepReport& r = sim.report();
    if (((r.tau_request - r.tau_motor).array().abs() > 1e-9).any()) ++out.saturated_steps;
    for (int j = 0; j < model.n_joints; ++j) {
      const double limit = r.tau_request[j] >= 0 ? r.tau_max[j] : -r.tau_min[j];
      const double ratio = limit > kMinLimit_Nm ? std::abs(r.tau_request[j]) / limit : 0.0;
      out.peak_torque_ratio[j] = std::max(out.peak_torque_ratio[j], ratio);
    }
    for (int c : sim.contact_points()) {
      if (out.non_foot_contact.empty() && model.contacts[c].role == ContactRole::Collision &&
          r.contact_normal_force_N[c] > 0) {
        out.non_foot_contact = model.contacts[c].name;
      }
    }
    if (out.landed) {
      for (size_t i = 0; i < points.size(); ++i) {
        const Vec3d& p = r.contact_p_W[points[i]];
        if (!touched[i] && r.contact_normal_force_N[points[i]] > 0) {
          touched[i] = true;
          touchdown_p[i] = p;
        }
        if (touched[i]) out.max_slide_m = std::max(out.max_slide_m, (p - touchdown_p[i]).head<2>().norm());
      }
    }
  }
  out.judged_at_s = sim.time();
  const Vec3d rpy = roll_pitch_yaw_of(base_rotation<double>(sim.q()));
  out.final_roll_rad = rpy.x();
  out.final_pitch_rad = rpy.y();
  out.base_height_m = sim.q()[2];
  // Standing on whatever surface is under the robot then (the back flip lands on the floor beside its platform).
  out.nominal_height_m =
      nominal_standing_height(model, target, sim.config().terrain.height_at(sim.q()[0], sim.q()[1]));
  out.events = controller.events();
  out.timings = controller.timings();

  const double worst_ratio = *std::max_element(out.peak_torque_ratio.begin(), out.peak_torque_ratio.end());
  if (!out.landed) {
    out.reason = "never landed: no touchdown detected by the foot switches";
  } else if (!out.non_foot_contact.empty()) {
    out.reason = "fell: '" + out.non_foot_contact + "' touched the ground";
  } else if (std::abs(rpy.x()) >= criteria.max_tilt_rad || std::abs(rpy.y()) >= criteria.max_tilt_rad) {
    out.reason = fmt::format("not upright: roll {:+.3f}, pitch {:+.3f} rad (limit {:.2f})", rpy.x(), rpy.y(),
                             criteria.max_tilt_rad);
  } else if (std::abs(out.base_height_m - out.nominal_height_m) > criteria.height_tolerance_m) {
    out.reason = fmt::format("base height {:.3f} m, nominal {:.3f} m (tolerance {:.2f})", out.base_height_m,
                             out.nominal_height_m, criteria.height_tolerance_m);
  } else if (out.max_slide_m > criteria.max_slide_m) {
    out.reason = fmt::format("a foot slid {:.3f} m (limit {:.2f})", out.max_slide_m, criteria.max_slide_m);
  } else if (worst_ratio > criteria.max_torque_ratio * (1 + kTorqueRatioRounding)) {
    out.reason = fmt::format("torque request {:.0f} % of the envelope", 100 * worst_ratio);
  } else {
    out.standing = true;
    out.reason = "landed and standing";
  }
  return out;
}

TimingStats timing_stats(std::vector<double> samples) {
  TimingStats s;
  s.count = samples.size();
  if (samples.empty()) return s;
  std::sort(samples.begin(), samples.end());
  s.median = samples[samples.size() / 2];
  s.p99 = samples[std::min(samples.size() - 1, samples.size() * 99 / 100)];
  s.max = samples.back();
  return s;
}

}  // namespace aakd
