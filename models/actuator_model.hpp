#pragma once
/// Steady-state model of one motor module (PMSM + planetary gearbox + output friction) and of the battery that feeds
/// all of them: the paper's "Actuator and Battery Dynamic Model", made exact where the paper simplifies.
/// Derivations, the default U10/U12 numbers and how the two voltage equations differ: docs/actuators.md.
///
/// Sign convention: positive torque and positive speed point the same way, so q̇·τ > 0 is motoring (power flows
/// from the battery to the load) and q̇·τ < 0 is braking (regeneration). Currents are amplitude-invariant dq
/// currents (the peak phase current), so the electromagnetic torque is 3/2·p·λ·i_q and copper loss 3/2·R_s·|i|².
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace aakd {

/// Electrical and magnetic parameters of the motor (rotor side of the gearbox).
struct MotorParams {
  int pole_pairs = 21;                  ///< p; not identifiable from a torque dyno, only scales L terms via ω_e = p·ω
  double flux_linkage_Wb = 0;           ///< λ, permanent-magnet flux linkage
  double phase_resistance_ohm = 0;      ///< R_s, per phase (line-to-neutral)
  double d_inductance_H = 0;            ///< L_d
  double q_inductance_H = 0;            ///< L_q
  /// Asymptote of the smooth saturation law τ = τ_lin / (1 + |τ_lin/τ_sat|^s)^(1/s), motor side, N·m.
  /// Infinity means no magnetic saturation.
  double saturation_torque_Nm = std::numeric_limits<double>::infinity();
  double saturation_sharpness = 4;      ///< s in the law above; larger is a sharper knee
  double max_phase_current_A = 0;       ///< drive limit on |i_s| = √(i_d² + i_q²)
  /// Largest stator voltage magnitude per volt of bus: 1/√3 for space-vector PWM in its linear range.
  double modulation_limit = 0.5773502691896258;

  /// Torque constant k_t = 3/2·p·λ (N·m/A, motor side), before saturation.
  double torque_constant() const { return 1.5 * pole_pairs * flux_linkage_Wb; }
};

struct GearboxParams {
  double ratio = 1;          ///< N: motor speed / output speed
  double efficiency = 1;     ///< η: τ_out = η·N·τ_m when motoring, N·τ_m/η when back-driven
  double max_torque_Nm = std::numeric_limits<double>::infinity();  ///< mechanical limit at the output
};

/// Friction at the module output: τ_f = b·ω + f_c·sgn(ω).
struct FrictionParams {
  double coulomb_Nm = 0;
  double viscous_Nms = 0;    ///< N·m·s/rad
};

/// One motor module: what a motor file (models/motor_file.hpp) holds.
struct MotorModule {
  std::string name;
  MotorParams motor;
  GearboxParams gearbox;
  FrictionParams friction;
};

/// Which steady-state voltage equation bounds the current.
enum class VoltageModel {
  kExactDq,          ///< |v_dq| with v_d = R i_d − ω_e L_q i_q, v_q = R i_q + ω_e (L_d i_d + λ)
  kPaperSimplified,  ///< the paper's V_s² = (R i_s)² + ω_e²((L_q i_q)² + (λ + L_d i_d)²): no motoring/braking asymmetry
};

struct EnvelopeOptions {
  VoltageModel voltage_model = VoltageModel::kExactDq;
  bool field_weakening = false;  ///< allow i_d < 0 to extend the envelope at speed (costs copper loss)
  bool friction = true;          ///< subtract output friction (off: the torque the gearbox delivers)
};

/// Admissible output torque at one speed: [min, max], N·m. `controllable` is false when no current satisfies the
/// voltage and current limits (far beyond the no-load speed); then min = max = the torque at zero current.
struct TorqueInterval {
  double min = 0;
  double max = 0;
  bool controllable = true;
};

// ---- building blocks, templated on the scalar so the fit (ceres::Jet) runs through the same formulas ----

/// Smooth magnetic saturation: τ_lin / (1 + |τ_lin/τ_sat|^s)^(1/s). Odd, monotone, slope 1 at 0, → ±τ_sat.
template <class T, class P>
T saturate_torque(const T& tau_linear, const P& tau_saturation, const P& sharpness) {
  using std::abs;
  using std::exp;
  using std::log;
  if (tau_linear == T(0)) return tau_linear;  // log(0) below; the limit is 0
  // (1 + rⁿ)^(1/n) through exp/log: two fewer transcendentals than two pow() calls on Jets (the fit's hot loop).
  const T log_ratio = log(abs(tau_linear) / tau_saturation);
  return tau_linear / exp(log(T(1) + exp(sharpness * log_ratio)) / sharpness);
}

/// Gearbox output torque for motor torque τ_m at output speed ω: η·N·τ_m when the motor drives (τ_m·ω ≥ 0, which
/// includes stall, the conservative side), N·τ_m/η when the load back-drives it. Continuous in τ_m.
template <class T, class P>
T gearbox_output_torque(const T& tau_motor, double omega_out, const P& ratio, const P& efficiency) {
  const bool motoring = tau_motor * omega_out >= T(0);
  return motoring ? efficiency * ratio * tau_motor : ratio * tau_motor / efficiency;
}

/// Output friction torque (opposes motion; zero at standstill).
template <class P>
P friction_torque(double omega_out, const P& coulomb, const P& viscous) {
  const double sign = omega_out > 0 ? 1.0 : (omega_out < 0 ? -1.0 : 0.0);
  return viscous * omega_out + coulomb * sign;
}

// ---- the module model ----

/// Electromagnetic motor torque (motor side, saturated) for dq currents, including reluctance torque when L_d ≠ L_q.
double motor_torque(const MotorParams& m, double i_q, double i_d = 0);
/// Output torque measured at the module's shaft for dq currents at output speed ω (friction included).
double module_output_torque(const MotorModule& module, double i_q, double i_d, double omega_out);
/// Stator voltage magnitude needed to hold dq currents at motor speed ω_m (rad/s, mechanical).
double stator_voltage(const MotorParams& m, double i_q, double i_d, double omega_motor, VoltageModel model);
/// Electrical power drawn from the bus (W) for dq currents at motor speed: copper loss + electromagnetic power.
double electrical_power(const MotorParams& m, double i_q, double i_d, double omega_motor);

/// Range of i_q (A) the drive can hold with the given i_d at motor speed ω_m and bus voltage: the voltage ellipse
/// intersected with the current circle. Empty (lo > hi) when none.
struct CurrentInterval {
  double lo = 0;
  double hi = 0;
  bool empty() const { return lo > hi; }
};
CurrentInterval admissible_q_current(const MotorParams& m, double i_d, double omega_motor, double bus_voltage,
                                     VoltageModel model);

/// The admissible output torque at (output speed, bus voltage): the torque-speed envelope, all four quadrants.
TorqueInterval module_torque_limits(const MotorModule& module, double omega_out, double bus_voltage,
                                    const EnvelopeOptions& options = {});

/// Output speed (> 0) where the largest admissible torque reaches zero: the no-load speed at this voltage.
double no_load_speed(const MotorModule& module, double bus_voltage, const EnvelopeOptions& options = {});

/// The envelope sampled at `speeds` (output side).
struct SampledEnvelope {
  std::vector<double> speed;      ///< rad/s
  std::vector<double> min_torque; ///< N·m
  std::vector<double> max_torque; ///< N·m
};
SampledEnvelope sample_envelope(const MotorModule& module, double bus_voltage, std::span<const double> speeds,
                                const EnvelopeOptions& options = {});

/// A conservative linear approximation of a torque-speed envelope for the planner: rows a·τ + b·q̇ ≤ c.
/// It holds a torque cap per sign, up to `max_lines` sloped lines per sign (chords of the exact limit) and the speed
/// bound; every (q̇, τ) it admits for |q̇| ≤ max_speed is inside the exact envelope on the sampling grid.
struct LinearTorqueSpeedRow {
  double a = 0;  ///< coefficient of τ
  double b = 0;  ///< coefficient of q̇
  double c = 0;
};
struct LinearEnvelope {
  std::vector<LinearTorqueSpeedRow> rows;
  double max_speed = 0;      ///< rad/s: |q̇| bound included in the rows (the no-load speed)
  double max_error_Nm = 0;   ///< largest gap between the exact torque limit and the linear one, over |q̇| ≤ max_speed
};
/// Builds the linear envelope from a torque-limit function on [−max_speed, max_speed], sampled at `samples` points.
/// The limit function must be point-symmetric (min(−ω) = −max(ω)), which the module model is.
template <class LimitFn>
LinearEnvelope fit_linear_envelope(const LimitFn& limits, double max_speed, int samples = 201, int max_lines = 4);
/// True when (q̇, τ) satisfies every row (within `slack`).
bool satisfies(const LinearEnvelope& envelope, double qd, double tau, double slack = 0);

// ---- battery ----

/// The battery section of the actuator file.
struct BatteryParams {
  double open_circuit_voltage_V = 60;
  double internal_resistance_ohm = 0;
  double capacity_Ah = 3;
  double min_voltage_fraction = 0.5;  ///< the bus never goes below this fraction of open circuit (paper: 50 %)
};

/// What happens to braking power on the bus.
enum class RegenPolicy {
  kChargeBattery,  ///< net negative bus power flows back into the battery (the voltage rises)
  kDissipate,      ///< a brake resistor dumps it: the battery sees at most zero power
};

/// The paper's η in P = Σ q̇τ/η ("estimated from stator resistance"): the validator's, the planner's and the
/// simulator's default.
inline constexpr double kDefaultMotorEfficiency = 0.9;

/// Bus power (W) from per-joint mechanical powers q̇ᵢτᵢ: motoring joints draw q̇τ/η, braking joints return q̇τ·η
/// (the paper's q̇τ/η applied to regeneration would return more than the mechanical power). Joints share the bus,
/// so braking joints feed motoring ones before anything reaches the battery.
double bus_power(std::span<const double> joint_speeds, std::span<const double> joint_torques, double efficiency,
                 RegenPolicy regen = RegenPolicy::kChargeBattery);

enum class BusState {
  kNominal,            ///< V_fin = ½(V_init + √(V_init² − 4·P·R_b)) above the floor
  kAtMinimum,          ///< the solution lies below the floor: the voltage is clamped to the floor
  kPowerUnattainable,  ///< P > V_init²/(4·R_b): no real solution; the battery cannot deliver it (voltage at floor)
};
struct BusVoltage {
  double voltage_V = 0;
  BusState state = BusState::kNominal;
  double current_A = 0;  ///< battery current (negative while charging)
};
/// Loaded bus voltage for a bus power draw (negative = charging).
BusVoltage bus_voltage(const BatteryParams& battery, double bus_power_W);
const char* to_string(BusState state);

// ---- template implementation ----

template <class LimitFn>
LinearEnvelope fit_linear_envelope(const LimitFn& limits, double max_speed, int samples, int max_lines) {
  std::vector<double> w(samples), hi(samples);
  for (int k = 0; k < samples; ++k) {
    w[k] = -max_speed + 2 * max_speed * k / (samples - 1);
    hi[k] = limits(w[k]).max;
  }
  // The model jumps at standstill (Coulomb friction, gearbox motoring/back-driven): take the lower one-sided limit
  // there, so that no line passes above the curve just beside zero.
  for (int k = 0; k < samples; ++k) {
    if (std::abs(w[k]) > 1e-12 * max_speed) continue;
    w[k] = 0;
    const double eps = 1e-9 * max_speed;
    hi[k] = std::min({hi[k], limits(eps).max, limits(-eps).max});
  }
  double cap = -std::numeric_limits<double>::infinity();
  for (double h : hi) cap = std::max(cap, h);
  // Lines τ = c − s·ω through consecutive breakpoints of the sampled upper limit (chords), refined greedily where
  // the gap is largest. The minimum of chords lies under a concave curve; where the curve is not concave (the step
  // at standstill), each line is lowered until the minimum is under every sample: conservative on the grid.
  std::vector<int> breaks = {0, samples - 1};
  std::vector<LinearTorqueSpeedRow> lines;
  std::vector<double> bound(samples);
  auto evaluate = [&] {
    for (int k = 0; k < samples; ++k) {
      bound[k] = cap;
      for (const auto& l : lines) bound[k] = std::min(bound[k], l.c - l.b * w[k]);
    }
  };
  while (true) {
    lines.clear();
    for (size_t i = 0; i + 1 < breaks.size(); ++i) {
      const int a = breaks[i], b = breaks[i + 1];
      const double s = -(hi[b] - hi[a]) / (w[b] - w[a]);
      lines.push_back({1, s, hi[a] + s * w[a]});
    }
    // Lower the active line wherever the minimum pokes above a sample (the cap never does: it is the maximum).
    // Each pass fixes every violating sample with its active line; lowering a line can only lower the minimum.
    for (int pass = 0; pass < samples; ++pass) {
      evaluate();
      bool violated = false;
      for (int k = 0; k < samples; ++k) {
        if (bound[k] <= hi[k]) continue;
        for (auto& l : lines) {
          if (l.c - l.b * w[k] == bound[k]) l.c -= bound[k] - hi[k];
        }
        violated = true;
      }
      if (!violated) break;
    }
    evaluate();
    int worst = 0;
    for (int k = 0; k < samples; ++k) {
      if (hi[k] - bound[k] > hi[worst] - bound[worst]) worst = k;
    }
    if (static_cast<int>(lines.size()) >= max_lines || std::count(breaks.begin(), breaks.end(), worst)) break;
    breaks.insert(std::upper_bound(breaks.begin(), breaks.end(), worst), worst);
  }
  LinearEnvelope env;
  env.max_speed = max_speed;
  env.rows.push_back({1, 0, cap});
  env.rows.push_back({-1, 0, cap});
  // Point symmetry: min(ω) = −max(−ω), so each lower row mirrors an upper one.
  for (const auto& l : lines) {
    env.rows.push_back(l);
    env.rows.push_back({-1, -l.b, l.c});
  }
  env.rows.push_back({0, 1, max_speed});
  env.rows.push_back({0, -1, max_speed});
  for (int k = 0; k < samples; ++k) env.max_error_Nm = std::max(env.max_error_Nm, hi[k] - bound[k]);
  return env;
}

}  // namespace aakd
