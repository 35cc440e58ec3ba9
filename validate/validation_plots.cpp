#include "validate/validation_plots.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "models/actuators.hpp"
#include "models/error.hpp"
#include "models/io.hpp"
#include "models/svg_plot.hpp"

namespace aakd {

namespace {

constexpr int kEnvelopeSamples = 241;
/// The torque-speed panel spans this much beyond the larger of the no-load speed and the fastest sample.
constexpr double kSpeedAxisMargin = 1.1;
constexpr char kJudgedColor[] = "#1f77b4";
constexpr char kCompareColor[] = "#ff7f0e";
constexpr char kApproxColor[] = "#2ca02c";
constexpr char kLimitColor[] = "#222222";
constexpr char kLowVoltageColor[] = "#9467bd";
constexpr char kViolationColor[] = "#d62728";
constexpr char kPhaseColor[] = "#bbbbbb";
constexpr double kPointRadius_px = 2.0;
/// The low-voltage envelope is drawn only when the droop is visible at this scale (V).
constexpr double kVisibleDroop_V = 0.5;

SvgPanel panel(std::string title, std::string x_label, std::string y_label) {
  SvgPanel p;
  p.title = std::move(title);
  p.x_label = std::move(x_label);
  p.y_label = std::move(y_label);
  return p;
}

SvgSeries line(std::string label, std::vector<double> x, std::vector<double> y, const char* color,
               double width_px = 1.5) {
  SvgSeries s;
  s.label = std::move(label);
  s.x = std::move(x);
  s.y = std::move(y);
  s.color = color;
  s.width = width_px;
  return s;
}

/// Dots, filled by the caller.
SvgSeries dots(std::string label, const char* color, double radius_px) {
  SvgSeries s;
  s.label = std::move(label);
  s.style = SeriesStyle::kScatter;
  s.color = color;
  s.width = radius_px;
  return s;
}

std::vector<double> to_vector(const Eigen::Ref<const Eigen::VectorXd>& x) { return {x.data(), x.data() + x.size()}; }

std::string fixed(double x, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << x;
  return s.str();
}

/// Vertical lines at every phase change, spanning [lo, hi], labelled with the phase entered.
void add_phase_changes(const Trajectory& traj, double lo, double hi, SvgPanel& panel) {
  for (int k = 1; k < traj.samples(); ++k) {
    if (traj.phase[k] == traj.phase[k - 1]) continue;
    panel.series.push_back(line("→ " + traj.phase_name(k) + " (" + fixed(traj.time[k], 3) + " s)",
                                {traj.time[k], traj.time[k]}, {lo, hi}, kPhaseColor, 1.0));
  }
}

SvgPanel torque_time_panel(const Trajectory& traj, const TorqueValidation& r, int j) {
  const bool plan = r.kind == TrajectoryKind::Plan;
  const JointValidation& jv = r.joints[j];
  SvgPanel p = panel(jv.joint + ": torque against the envelope at (q̇, bus voltage)", "time (s)", "torque (N·m)");
  const std::vector<double> t = to_vector(r.time);
  p.series.push_back(line("limits", t, to_vector(r.tau_max.col(j)), kLimitColor));
  p.series.push_back(line("", t, to_vector(r.tau_min.col(j)), kLimitColor));
  if (plan && r.file_tau.size()) {
    p.series.push_back(line("planner τ (file)", t, to_vector(r.file_tau.col(j)), kCompareColor));
  }
  if (!plan && r.exact_tau.size()) {
    p.series.push_back(line("inverse dynamics τ", t, to_vector(r.exact_tau.col(j)), kCompareColor));
  }
  if (r.approx_tau.size()) {
    p.series.push_back(line("−SΣJᵀf (approx.)", t, to_vector(r.approx_tau.col(j)), kApproxColor, 1.0));
  }
  p.series.push_back(line(plan ? "exact τ (inverse dynamics)" : "τ (log)", t, to_vector(r.verdict_tau.col(j)),
                          kJudgedColor, 2.0));
  SvgSeries bad = dots("violation", kViolationColor, kPointRadius_px + 1);
  for (const ViolationInterval& iv : jv.violations) {
    for (int k = iv.first_sample; k <= iv.last_sample; ++k) {
      bad.x.push_back(r.time[k]);
      bad.y.push_back(r.verdict_tau(k, j));
    }
  }
  if (!bad.x.empty()) p.series.push_back(std::move(bad));
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const SvgSeries& s : p.series) {
    for (double y : s.y) {
      if (!std::isfinite(y)) continue;
      lo = std::min(lo, y);
      hi = std::max(hi, y);
    }
  }
  if (std::isfinite(lo)) add_phase_changes(traj, lo, hi, p);
  return p;
}

SvgPanel torque_speed_panel(const JointActuatorModel& actuators, const TorqueValidation& r, int j) {
  const JointValidation& jv = r.joints[j];
  const double v_open = actuators.battery().open_circuit_voltage_V;
  const double w_max = kSpeedAxisMargin * std::max(actuators.no_load_speed(jv.actuator, v_open), jv.max_abs_speed_rad_s);
  std::vector<double> speeds(kEnvelopeSamples);
  for (int i = 0; i < kEnvelopeSamples; ++i) speeds[i] = -w_max + 2 * w_max * i / (kEnvelopeSamples - 1);
  SvgPanel p = panel(jv.joint + ": torque-speed plane", "joint speed (rad/s)", "torque (N·m)");
  auto add_envelope = [&](double volts, const char* color) {
    const SampledEnvelope env = actuators.envelope(jv.actuator, volts, speeds);
    p.series.push_back(line("envelope at " + fixed(volts, 1) + " V", env.speed, env.max_torque, color));
    p.series.push_back(line("", env.speed, env.min_torque, color));
  };
  add_envelope(v_open, kLimitColor);
  if (r.min_voltage_V < v_open - kVisibleDroop_V) add_envelope(r.min_voltage_V, kLowVoltageColor);
  SvgSeries samples = dots("samples", kJudgedColor, kPointRadius_px);
  samples.x = to_vector(r.speed.col(j));
  samples.y = to_vector(r.verdict_tau.col(j));
  p.series.push_back(std::move(samples));
  SvgSeries bad = dots("violation", kViolationColor, kPointRadius_px + 1);
  for (const ViolationInterval& iv : jv.violations) {
    for (int k = iv.first_sample; k <= iv.last_sample; ++k) {
      bad.x.push_back(r.speed(k, j));
      bad.y.push_back(r.verdict_tau(k, j));
    }
  }
  if (!bad.x.empty()) p.series.push_back(std::move(bad));
  return p;
}

}  // namespace

std::string joint_validation_svg(const JointActuatorModel& actuators, const Trajectory& traj,
                                 const TorqueValidation& result, int j) {
  AAKD_DEMAND(j >= 0 && j < static_cast<int>(result.joints.size()), "joint_validation_svg: joint out of range");
  return render_svg({torque_time_panel(traj, result, j), torque_speed_panel(actuators, result, j)});
}

std::vector<std::filesystem::path> write_validation_plots(const JointActuatorModel& actuators, const Trajectory& traj,
                                                          const TorqueValidation& result,
                                                          const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir.string() + ": cannot create the plot folder: " + ec.message());
  std::vector<std::filesystem::path> written;
  for (int j = 0; j < static_cast<int>(result.joints.size()); ++j) {
    const std::filesystem::path path = dir / (result.joints[j].joint + ".svg");
    write_file_atomically(path, joint_validation_svg(actuators, traj, result, j));
    written.push_back(path);
  }
  return written;
}

}  // namespace aakd
